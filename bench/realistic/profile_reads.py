"""Profile reads of a kept realistic run against the truth: for each built pair with a profile
read, the nose tip's (fdp.9.3) error in mm of a 230 mm head, split by whether the read found the
eye on the outline's face side (report.json profile.yaw_confidence > 0), with the head's error
over the unfitted model neutral's. Usage: profile_reads.py DIR (bench/run realistic --keep DIR)."""
import glob
import json
import math
import statistics
import sys


def main():
    root = sys.argv[1]
    pairs = {json.loads(l)["pair"]: json.loads(l) for l in open(root + "/pairs.jsonl")}
    rows = []
    for p in sorted(glob.glob(root + "/pair_*")):
        try:
            r = json.load(open(p + "/report.json"))
        except (OSError, ValueError):
            continue
        if not r or r.get("fallback") or not r.get("profile", {}).get("landmarks"):
            continue
        truth = json.load(open(p + "/profile.json"))
        scale = r["photos"]["profile"].get("decode_scale", 1.0)
        mm = 230.0 / truth["head_height_px"]
        tru = {l["id"]: (l["x"], l["y"]) for l in truth["landmarks"]}
        det = {l["id"]: (l["x"] / scale, l["y"] / scale) for l in r["profile"]["landmarks"]}
        if "fdp.9.3" not in det or "fdp.9.3" not in tru:
            continue
        err = math.dist(det["fdp.9.3"], tru["fdp.9.3"]) * mm
        pr = pairs[int(p[-4:])]
        ratio = pr["fitted"]["median_mm"] / pr["model_neutral"]["median_mm"]
        rows.append((err, (r["profile"].get("yaw_confidence") or 0) > 0, ratio))
    for eye in (False, True):
        sel = [x for x in rows if x[1] == eye]
        if not sel:
            continue
        bad = sum(x[0] > 20 for x in sel)
        print(f"eye {'found' if eye else 'not found'}: {len(sel)} reads, nose tip over 20 mm "
              f"off {bad}, head error / model neutral's {statistics.median(x[2] for x in sel):.3f}")


if __name__ == "__main__":
    main()

"""Summary of bench/realistic's per-pair JSONL: the headline JSON (last stdout line) and, on
stderr, build rates and medians per factor. Usage: summarise.py PAIRS.jsonl WALL_SECONDS."""
import json
import statistics
import sys


def ranks(values):
    order = sorted(range(len(values)), key=lambda i: values[i])
    r = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2.0 + 1.0  # ties share the mean rank
        i = j + 1
    return r


def pearson(x, y):
    """Pearson's r; None when either side is constant."""
    mx, my = statistics.fmean(x), statistics.fmean(y)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    return sxy / (sxx * syy) ** 0.5 if sxx > 0 and syy > 0 else None


def spearman(x, y):
    return pearson(ranks(x), ranks(y)) if len(x) >= 3 else None


def med(v):
    return round(statistics.median(v), 3) if v else None


def gross(row):
    return row["status"] == "built" and (row["fitted"]["median_mm"] > 3.0 or bool(row["implausible"]))


def factors(row):
    """Named bins of the scenario, for the per-factor table."""
    s = row["scenario"]
    f, p = s["front"], s["profile"]
    mp = min(f["megapixels"], p["megapixels"])
    hair = s["hair"]
    out = {
        "min_mp": "<1" if mp < 1 else "1-4" if mp < 4 else ">=4",
        "profile_yaw": "60-75" if p["yaw_deg"] < 75 else "75-90" if p["yaw_deg"] < 90 else "90-100",
        "greyscale": str(f["greyscale"] or p["greyscale"]),
        "front_background": f["background"],
        "profile_background": p["background"],
        "hair": "none" if not hair["enabled"] else
                ("ears_hidden" if hair["side"] < -0.02 else "ears_free"),
        "fringe": str(hair["enabled"] and hair["front_above_brows"] < 0.03),
        "beard": s["beard"]["kind"],
        "min_jpeg_quality": "<75" if min(f["jpeg_quality"], p["jpeg_quality"]) < 75 else ">=75",
        "max_abs_pitch_roll": "<6" if max(abs(f["pitch_deg"]), abs(p["pitch_deg"]), abs(f["roll_deg"]),
                                          abs(p["roll_deg"])) < 6 else ">=6",
        "min_distance_m": "<0.6" if min(f["distance_m"], p["distance_m"]) < 0.6 else ">=0.6",
    }
    return out


MIN_RECOVERY_PEOPLE = 10  # as bench/common/identity_recovery.h


def identity_recovery(built, modes=range(1, 20)):
    """Over built pairs, per identity mode: Pearson's r of stage 1's coefficient against the
    person's, and the least-squares slope of the person's on the fitted one (1: the fitted
    coefficients are calibrated, under 1: they move further than the photos justify). Returns
    the means over `modes` (mode 0 is mostly the head's size, which the cameras absorb)."""
    rows = [r for r in built if r.get("fitted_identity") and r.get("true_identity")]
    if len(rows) < MIN_RECOVERY_PEOPLE:
        return None, None
    rs, slopes = [], []
    for m in modes:
        if any(len(r["fitted_identity"]) <= m for r in rows):
            break
        f = [r["fitted_identity"][m] for r in rows]
        t = [r["true_identity"][m] for r in rows]
        rs.append(pearson(f, t) or 0.0)
        ff = sum(a * a for a in f)
        slopes.append(sum(a * b for a, b in zip(f, t)) / ff if ff > 0 else 0.0)
    if not rs:
        return None, None
    return round(statistics.fmean(rs), 3), round(statistics.fmean(slopes), 3)


def main():
    rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
    wall = float(sys.argv[2]) if len(sys.argv) > 2 else None
    built = [r for r in rows if r["status"] == "built"]
    failures, reasons = {}, {}
    for r in rows:
        if r["status"] != "built":
            code = r.get("error_code", r["status"])
            failures[code] = failures.get(code, 0) + 1
        for why in r.get("implausible", []):
            reasons[why] = reasons.get(why, 0) + 1
    table = {}
    for r in rows:
        for name, value in factors(r).items():
            t = table.setdefault(name, {}).setdefault(value, {"n": 0, "built": 0, "gross": 0, "mm": []})
            t["n"] += 1
            if r["status"] == "built":
                t["built"] += 1
                t["gross"] += int(gross(r))
                t["mm"].append(r["fitted"]["median_mm"])
    for name, values in table.items():
        for value, t in sorted(values.items()):
            print(f"factor {name:20s} {value:12s} n {t['n']:4d} built {t['built'] / t['n']:.2f} "
                  f"gross {t['gross']:3d} median {med(t['mm'])}", file=sys.stderr)
    quality = [r["quality"] for r in built]
    minus_error = [-r["fitted"]["median_mm"] for r in built]
    recovery_r, recovery_slope = identity_recovery(built)
    out = {
        "pairs": len(rows),
        "built": len(built),
        "build_rate": round(len(built) / len(rows), 3) if rows else None,
        "gross_failures": sum(1 for r in rows if gross(r)),
        "gross_rate": round(sum(1 for r in rows if gross(r)) / len(built), 3) if built else None,
        "median_mm": med([r["fitted"]["median_mm"] for r in built]),
        "template_median_mm": med([r["template"]["median_mm"] for r in built]),
        "ict_neutral_median_mm": med([r["ict_neutral_median_mm"] for r in built]),
        # The fitted identity on ICT's own topology: what the template's topology costs the fit.
        "ict_topology_fit_median_mm": med([r["ict_topology_fit_median_mm"] for r in built
                                           if "ict_topology_fit_median_mm" in r]),
        # The shape model's own neutral, unfitted (rows from before it was recorded have none).
        "model_neutral_median_mm": med([r["model_neutral"]["median_mm"] for r in built
                                        if "model_neutral" in r]),
        # Built pairs whose fitted head beats that unfitted start.
        "fit_beats_model_neutral": sum(1 for r in built if "model_neutral" in r and
                                       r["fitted"]["median_mm"] < r["model_neutral"]["median_mm"]),
        "template_median_mm_all": med([r["template"]["median_mm"] for r in rows if "template" in r]),
        "quality_error_spearman": (round(spearman(quality, minus_error), 3)
                                   if spearman(quality, minus_error) is not None else None),
        # Built pairs whose profile was read (not the front-only fallback), and of those the
        # ones whose facing is the truth's (rows from before these were recorded have neither).
        "profile_read": sum(1 for r in built if r.get("profile_read")),
        "profile_facing_correct": sum(1 for r in built if r.get("profile_facing_ok")),
        "failures_by_code": failures,
        "implausible_by_reason": reasons,
        "generation_failures": sum(1 for r in rows if r["status"] == "generation_failed"),
        # How much of the person stage 1 recovers: modes 1..19, mean r and slope (see above).
        "identity_recovery_r": recovery_r,
        "identity_recovery_slope": recovery_slope,
    }
    if out["median_mm"] is not None and out["template_median_mm"]:
        out["median_over_template"] = round(out["median_mm"] / out["template_median_mm"], 3)
    if out["median_mm"] is not None and out["model_neutral_median_mm"]:
        out["median_over_model_neutral"] = round(out["median_mm"] / out["model_neutral_median_mm"], 3)
    if wall is not None:
        out["wall_s"] = wall
    print(json.dumps(out))


if __name__ == "__main__":
    main()

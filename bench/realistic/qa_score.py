"""The quality of PipelineOptions::qa (services/pipeline.h, docs/report.md qa.quality) recomputed
from kept reports, and its Spearman against minus the true error over the built pairs: checks
a calibration on another seed's `bench/run realistic --keep DIR` without rebuilding.
Usage: qa_score.py DIR [DIR...]."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from qa_signals import load  # noqa: E402
from summarise import spearman  # noqa: E402

# PipelineOptions::qa's defaults.
INTERCEPT, PER_DEPARTURE, PER_REL, PER_EYE, PER_MOUTH = 0.75, 0.94, 3.4, 0.06, 2.5
FULL, SPAN, CONSERVATIVE = 1.1, 0.8, 0.1


def quality(rep):
    qa = rep["qa"]
    fig = qa.get("plausibility", {}).get("figures", {})
    eye = max(fig.get("eye_offset_mm", [0, 0]))
    predicted = (INTERCEPT + PER_DEPARTURE * fig.get("face_departure_mm", 0) +
                 PER_REL * qa["landmark_rms_rel_face_width"] + PER_EYE * eye +
                 PER_MOUTH * fig.get("mouth_gap", 0))
    q = min(1.0, max(0.0, 1 - (predicted - FULL) / SPAN))
    if "conservative_fit" in rep.get("fallback", {}):
        q = min(q, CONSERVATIVE)
    return q, predicted


def main():
    for d in sys.argv[1:]:
        rows = load(d)
        err = [-r["fitted"]["median_mm"] for r in rows]
        q = [quality(r["report"])[0] for r in rows]
        p = [-quality(r["report"])[1] for r in rows]
        print(f"{d}: {len(rows)} built; Spearman quality {spearman(q, err):.3f}, "
              f"predicted error {spearman(p, err):.3f}; the report's qa.quality "
              f"{spearman([r['quality'] for r in rows], err):.3f}")


if __name__ == "__main__":
    main()

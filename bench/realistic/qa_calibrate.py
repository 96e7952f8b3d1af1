"""Non-negative least-squares calibration of the QA's predicted error (QaOptions in services/pipeline.h) on
one seed's kept run: error ~ intercept + a * face departure mm + b * landmark RMS / face width
+ c * eyeball offset mm + d * mouth gap, and the quality's full / span as the predictions' 5th
and 95th percentiles. Prints the coefficients and the Spearman of the prediction against minus
the error on each DIR (the first is the calibration set, the others held out).
Usage: qa_calibrate.py CALIBRATION_DIR [HELD_OUT_DIR...]."""
import os
import sys

import numpy as np
from scipy.optimize import nnls

sys.path.insert(0, os.path.dirname(__file__))
from qa_signals import load  # noqa: E402
from summarise import spearman  # noqa: E402


def features(rep):
    qa = rep["qa"]
    fig = qa.get("plausibility", {}).get("figures", {})
    return [1.0, fig.get("face_departure_mm", 0.0), qa["landmark_rms_rel_face_width"],
            max(fig.get("eye_offset_mm", [0, 0])), fig.get("mouth_gap", 0.0)]


def main():
    calib = load(sys.argv[1])
    X = np.array([features(r["report"]) for r in calib])
    y = np.array([r["fitted"]["median_mm"] for r in calib])
    # Non-negative: each observable can only raise the predicted error (a negative weight is the
    # calibration set's noise, not a property of heads).
    coef, _ = nnls(X, y)
    pred = X @ coef
    lo, hi = np.percentile(pred, [5, 95])
    print("intercept %.2f departure %.2f landmark_rel %.2f eye %.3f mouth %.2f" % tuple(coef))
    print("quality_full_mm %.2f quality_span_mm %.2f" % (lo, hi - lo))
    for d in sys.argv[1:]:
        rows = load(d)
        p = [float(np.dot(features(r["report"]), coef)) for r in rows]
        err = [-r["fitted"]["median_mm"] for r in rows]
        print(f"{d}: {len(rows)} built; Spearman of minus the prediction "
              f"{spearman([-v for v in p], err):.3f}")


if __name__ == "__main__":
    main()

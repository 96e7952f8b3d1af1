"""How far any QA score that reads the product's own outputs could rank the true error, on kept
`bench/run realistic --keep DIR` runs. The first DIR calibrates, the others are held out.

Prints, per DIR, the Spearman against minus the true error of:
  - the shipped qa.quality;
  - a ridge regression of the error on every observable the report carries (the QA signals of
    qa_signals.py, the fitted identity and its squares, the fitted expression, the per-landmark
    fit residuals), fitted on the calibration DIR with its penalty chosen by 5-fold cross
    validation; on the calibration DIR the figure is the cross-validated one;
  - two oracles no product can have: the true identity's Mahalanobis norm (how unusual the
    person is, in the model's own units) and the unfitted model neutral's error on the same
    person (how unusual the person is, in the error's own metric).
Usage: qa_ceiling.py CALIBRATION_DIR [HELD_OUT_DIR...]."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from qa_signals import load, signals  # noqa: E402
from summarise import spearman  # noqa: E402


def residuals(rep):
    """Each landmark's fit residual over the face width, keyed by view and id."""
    qa = rep["qa"]
    width = max(1.0, float(qa.get("signals", {}).get("face_width_px") or 1.0))
    return {(r["view"], r["id"]): float(r["px"]) / width for r in qa.get("fit_residuals", [])}


def observables(rep, names, keys):
    s = signals(rep)
    row = [float(s.get(n) or 0.0) for n in names]
    ident = rep["qa"].get("signals", {}).get("identity", [])
    row += [float(c) for c in ident] + [float(c) * float(c) for c in ident]
    res = residuals(rep)
    row += [res.get(k, 0.0) for k in keys]  # a landmark the fit did not use reads 0
    return row


def design(rows, names, keys, width=None):
    """Rows padded (a head without a fitted identity) or cut to `width`, the calibration's."""
    X = [observables(r["report"], names, keys) for r in rows]
    width = width or max(len(x) for x in X)
    return np.array([(x + [0.0] * width)[:width] for x in X]), width


def ridge(X, y, lam):
    mu, sd = X.mean(0), X.std(0) + 1e-9
    Z = (X - mu) / sd
    A = Z.T @ Z + lam * np.eye(Z.shape[1])
    w = np.linalg.solve(A, Z.T @ (y - y.mean()))
    return lambda Xn: ((Xn - mu) / sd) @ w + y.mean()


def cross_validated(X, y, lam, folds=5):
    pred = np.zeros_like(y)
    idx = np.arange(len(y))
    for k in range(folds):
        test = idx % folds == k
        pred[test] = ridge(X[~test], y[~test], lam)(X[test])
    return pred


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    calib = load(sys.argv[1])
    names = sorted({k for r in calib for k in signals(r["report"])})
    keys = sorted({k for r in calib for k in residuals(r["report"])})
    X, width = design(calib, names, keys)
    y = np.array([r["fitted"]["median_mm"] for r in calib])
    lams = [10.0 ** e for e in range(-1, 5)]
    cv = {lam: spearman(list(-cross_validated(X, y, lam)), list(-y)) for lam in lams}
    best = max(lams, key=lambda lam: cv[lam])
    model = ridge(X, y, best)
    print(f"{len(names)} named signals, {width} observables; ridge penalty {best:g} "
          f"(cross-validated Spearman by penalty: "
          + ", ".join(f"{lam:g} {cv[lam]:.3f}" for lam in lams) + ")")
    for i, d in enumerate(sys.argv[1:]):
        rows = calib if i == 0 else load(d)
        err = [-r["fitted"]["median_mm"] for r in rows]
        q = [r["quality"] for r in rows]
        if i == 0:
            learned = cv[best]
        else:
            Xd, _ = design(rows, names, keys, width)
            learned = spearman(list(-model(Xd)), err)
        norm = [-math.sqrt(sum(c * c for c in r["true_identity"])) for r in rows]
        neutral = [-r["model_neutral"]["median_mm"] for r in rows]
        print(f"{d}: {len(rows)} built; qa.quality {spearman(q, err):.3f}; "
              f"ridge on every observable {learned:.3f}"
              f"{' (cross-validated)' if i == 0 else ' (held out)'}; "
              f"oracles: true identity norm {spearman(norm, err):.3f}, "
              f"model neutral's error {spearman(neutral, err):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

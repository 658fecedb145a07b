#!/usr/bin/env python3
"""Write the golden values of crates/rerl-eval/tests/golden.rs: tests/golden/sklearn.json.

Run by hand, never by CI:

    python3 -m venv /tmp/skvenv && /tmp/skvenv/bin/pip install scikit-learn scipy
    /tmp/skvenv/bin/python crates/rerl-eval/scripts/golden_sklearn.py \
        > crates/rerl-eval/tests/golden/sklearn.json

Floats are written with `repr`, which round-trips exactly, so each number in the file is the very
f64 scikit-learn produced.

Where scikit-learn's value is undefined (ROC-AUC with one class: sklearn returns NaN with a
warning; AP with no positives: sklearn returns 0.0 with a warning), `null` is written: rerl-eval
returns NaN for every undefined area. The sklearn value is kept in the case's `sklearn_notes`.
"""
import json
import warnings

import numpy as np
import scipy
import scipy.stats
import sklearn
from sklearn.metrics import auc, average_precision_score, precision_recall_curve, roc_auc_score


def num(x):
    """A JSON number in `repr`'s digits, or null for NaN (JSON has no NaN)."""
    x = float(x)
    return None if np.isnan(x) else x


def cases():
    rng = np.random.default_rng(20240611)
    c = []
    c.append(("sklearn_doc_example", [0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1]))
    c.append(("perfect_ranking", [0.9, 0.8, 0.7, 0.2, 0.1], [1, 1, 1, 0, 0]))
    c.append(("worst_ranking", [0.1, 0.2, 0.7, 0.8, 0.9], [1, 1, 1, 0, 0]))
    c.append(("all_tied_half", [0.5] * 6, [1, 0, 1, 0, 0, 0]))
    c.append(("all_tied_one_pos", [0.3] * 5, [0, 0, 0, 1, 0]))
    c.append(("constant_zero_scores", [0.0] * 7, [1, 1, 0, 0, 0, 0, 0]))
    c.append(("constant_one_scores", [1.0] * 4, [0, 1, 0, 0]))
    c.append(("binary_k1_good", [1, 1, 0, 0, 0, 1, 0, 0], [1, 1, 0, 0, 0, 0, 0, 1]))
    c.append(("binary_k1_exact", [1, 0, 1, 0, 0, 0], [1, 0, 1, 0, 0, 0]))
    c.append(("binary_k1_inverted", [0, 1, 0, 1, 1], [1, 0, 1, 0, 0]))
    c.append(("binary_k1_overgeneral", [1, 1, 1, 1, 0, 1], [1, 0, 1, 0, 0, 0]))
    c.append(("single_positive_top", [0.9, 0.5, 0.4, 0.3], [1, 0, 0, 0]))
    c.append(("single_positive_bottom", [0.9, 0.5, 0.4, 0.3], [0, 0, 0, 1]))
    c.append(("single_positive_tied_top", [0.9, 0.9, 0.9, 0.3], [0, 1, 0, 0]))
    c.append(("single_example_pos", [0.7], [1]))
    c.append(("all_positive_distinct", [0.1, 0.5, 0.3, 0.9], [1, 1, 1, 1]))
    c.append(("all_positive_tied", [0.2, 0.2, 0.2], [1, 1, 1]))
    c.append(("no_positive", [0.1, 0.5, 0.5, 0.2], [0, 0, 0, 0]))
    c.append(("ties_mixed", [0.5, 0.5, 0.2, 0.2, 0.9, 0.9, 0.1], [1, 0, 1, 0, 1, 1, 0]))
    c.append(("ties_across_groups", [3, 3, 3, 2, 2, 1, 1, 1, 0], [1, 0, 0, 1, 1, 0, 1, 0, 0]))
    c.append(("negative_scores", [-1.5, -0.2, -3.0, -0.2, -7.25], [0, 1, 0, 0, 1]))
    c.append(("large_magnitude", [1e300, -1e300, 5e-300, 0.0, 1e10], [1, 0, 1, 0, 1]))
    c.append(("two_points_pos_neg", [0.2, 0.8], [1, 0]))
    for i, (n, decimals) in enumerate([(10, None), (20, None), (30, 1), (40, None), (50, 1), (50, None), (25, 2), (50, 0)]):
        s = rng.random(n)
        if decimals is not None:
            s = np.round(s, decimals)
        y = (rng.random(n) < 0.4).astype(int)
        if y.sum() == 0:
            y[0] = 1
        if y.sum() == n:
            y[0] = 0
        tag = "dist" if decimals is None else f"round{decimals}"
        c.append((f"random_n{n}_{tag}_{i}", list(map(float, s)), list(map(int, y))))
    # Signal plus noise: a realistic classifier.
    y = (rng.random(50) < 0.3).astype(int)
    s = y * 0.8 + rng.normal(0.0, 0.6, 50)
    c.append(("random_n50_signal", list(map(float, s)), list(map(int, y))))
    return c


CURVE_CASES = {"sklearn_doc_example", "all_tied_half", "binary_k1_good", "ties_across_groups",
               "single_positive_tied_top", "all_positive_distinct", "random_n30_round1_2"}


def main():
    golden = {
        "generated_by": f"crates/rerl-eval/scripts/golden_sklearn.py with scikit-learn "
        f"{sklearn.__version__}, scipy {scipy.__version__}, numpy {np.__version__}",
        "cases": [],
        "curves": [],
    }
    for name, s, y in cases():
        s = [float(v) for v in s]
        y = [int(v) for v in y]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p, r, t = precision_recall_curve(y, s)
            ap = average_precision_score(y, s)
            trap = auc(r, p)
            roc = roc_auc_score(y, s)
        notes = []
        if sum(y) == 0:
            notes.append(f"average_precision_score = {ap!r}, auc = {trap!r} (warned)")
            ap = float("nan")
            trap = float("nan")
        if sum(y) in (0, len(y)):
            notes.append(f"roc_auc_score = {roc!r} (warned)")
        case = {"name": name, "scores": s, "labels": [bool(v) for v in y]}
        case |= {"average_precision": num(ap), "pr_auc_trapezoid": num(trap), "roc_auc": num(roc)}
        if notes:
            case["sklearn_notes"] = notes
        golden["cases"].append(case)
        if name in CURVE_CASES:
            curve = {"name": name, "scores": s, "labels": [bool(v) for v in y]}
            curve |= {"precision": [num(v) for v in p], "recall": [num(v) for v in r]}
            curve["thresholds"] = [num(v) for v in t]
            golden["curves"].append(curve)
    # `scipy.stats.t.ppf(0.975, df)`: (df, quantile).
    golden["t975"] = [
        (float(df), num(scipy.stats.t.ppf(0.975, df))) for df in list(range(1, 41)) + [60, 120]
    ]
    # `scipy.stats.t.ppf(p, df)` at other points: (p, df, quantile).
    golden["t_other"] = [
        (p, df, num(scipy.stats.t.ppf(p, df)))
        for p in [0.5, 0.6, 0.9, 0.95, 0.995, 0.9995, 0.025, 0.1]
        for df in [1.0, 2.0, 3.0, 4.5, 10.0, 30.0, 250.0, 1e6]
    ]
    print(dump(golden))


def dump(golden):
    """`golden` as JSON, one case or table row a line."""
    lines = ["{", f' "generated_by": {json.dumps(golden["generated_by"])},']
    keys = ["cases", "curves", "t975", "t_other"]
    for key in keys:
        rows = ",\n".join("  " + json.dumps(row, allow_nan=False) for row in golden[key])
        lines.append(f' "{key}": [\n{rows}\n ]' + ("," if key != keys[-1] else ""))
    lines.append("}")
    return "\n".join(lines)


if __name__ == "__main__":
    main()

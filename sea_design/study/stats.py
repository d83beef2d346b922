"""Statistics of a study: the yield's confidence interval, the spread of each figure, the drivers of each failure.

Study layer; plain numpy/scipy on the sample arrays, no I/O (the yield interval itself is calc.statistics').
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import rankdata

from sea_design.calc.statistics import CONFIDENCE, wilson_interval  # noqa: F401 (re-exported)


def describe(x: np.ndarray) -> dict[str, float | None]:
    """mean, std (n-1), 5 % and 95 % points of the finite values (None where there are none)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"mean": None, "std": None, "p05": None, "p95": None}
    p05, p95 = np.percentile(x, [5, 95])
    return {"mean": float(np.mean(x)), "std": float(np.std(x, ddof=1)) if x.size > 1 else 0.0,
            "p05": float(p05), "p95": float(p95)}


def spearman(inputs: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Spearman rank correlation of each input column with the target (0 for a constant column).

    Ties take their mean rank; rows where the target is not finite are dropped (an infinite
    margin ranks as the largest, so it is kept).
    """
    target = np.asarray(target, dtype=float)
    keep = ~np.isnan(target)
    if keep.sum() < 3:
        return np.zeros(inputs.shape[1])
    ry = rankdata(target[keep])
    out = np.zeros(inputs.shape[1])
    for j in range(inputs.shape[1]):
        rx = rankdata(inputs[keep, j])
        sx, sy = rx.std(), ry.std()
        out[j] = 0.0 if sx == 0 or sy == 0 else float(np.mean((rx - rx.mean()) * (ry - ry.mean())) / (sx * sy))
    return out


def first_order_index(x: np.ndarray, y: np.ndarray, bins: int | None = None) -> float:
    """Given-data estimate of the first-order Sobol index S = Var(E[y|x]) / Var(y), by quantile bins of x.

    The correlation ratio over ``bins`` equal-count bins (Plischke, Borgonovo & Smith 2013; Saltelli et al.
    2008, Sec. 1.2.5), less its expected value for an unrelated input, (bins - 1) / (n - 1); 0 if negative.
    Unlike a rank correlation it also sees a non-monotone effect (a margin on |a - b|).

    >>> rng = np.random.default_rng(0)
    >>> x1, x2 = rng.standard_normal((2, 20000))
    >>> round(first_order_index(x1, x1 + x2), 1), round(first_order_index(x2, x1 ** 2), 2)   # 1/2; 0
    (0.5, 0.0)
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = len(y)
    var = float(np.var(y))
    if n < 4 or var == 0 or np.ptp(x) == 0:
        return 0.0
    bins = bins or int(min(50, max(2, round(math.sqrt(n) / 2))))
    order = np.argsort(x, kind="stable")
    groups = np.array_split(y[order], bins)
    means = np.array([g.mean() for g in groups])
    counts = np.array([len(g) for g in groups])
    s = float(np.sum(counts * (means - y.mean()) ** 2) / n / var)
    return max(0.0, s - (bins - 1) / (n - 1))


def drivers(names: list[str], inputs: np.ndarray, margin: np.ndarray) -> list[tuple[str, float, float]]:
    """Inputs ranked by their first-order share of the margin: (name, share, Spearman rho), largest first.

    The margin is taken by rank (an infinite margin ranks highest), each input's first-order index
    (:func:`first_order_index`) is computed on it, and the shares are those indices normalised to sum
    to 1 over the inputs; rho gives the direction (positive: raising the input adds margin).
    """
    margin = np.asarray(margin, dtype=float)
    keep = ~np.isnan(margin)
    if keep.sum() < 4:
        return []
    y, X = rankdata(margin[keep]), inputs[keep]
    s = np.array([first_order_index(X[:, j], y) for j in range(X.shape[1])])
    rho = spearman(X, y)
    total = float(s.sum())
    if total == 0:
        return []
    order = np.argsort(-s, kind="stable")
    return [(names[j], float(s[j] / total), float(rho[j])) for j in order if s[j] > 0]

"""Statistics the calculators' users share: the confidence interval of a yield (a binomial proportion).

Calculators layer: `sea study` (study/) and `sea design`'s yield estimate (design/) both read it.
"""

from __future__ import annotations

import math

from scipy.stats import norm

#: Two-sided confidence of the yield interval.
CONFIDENCE = 0.95


def wilson_interval(passed: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927; Brown, Cai & DasGupta 2001).

    .. math:: \\frac{\\hat p + z^2/2n \\pm z\\sqrt{\\hat p(1-\\hat p)/n + z^2/4n^2}}{1 + z^2/n}

    Parameters
    ----------
    passed : int
        Samples that pass.
    n : int
        Samples.
    confidence : float
        Two-sided confidence, e.g. 0.95.

    Examples
    --------
    With no sample passing, the upper limit reduces to z^2 / (n + z^2): 3.8415 / 23.8415 for n = 20.

    >>> [round(x, 4) for x in wilson_interval(0, 20)]
    [0.0, 0.1611]
    """
    if n <= 0:
        return (0.0, 1.0)
    z = float(norm.ppf(0.5 + confidence / 2))
    p = passed / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (float(max(0.0, centre - half)), float(min(1.0, centre + half)))


__all__ = ["CONFIDENCE", "wilson_interval"]

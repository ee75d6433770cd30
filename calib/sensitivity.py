"""Student-t sensitivity of each objective to each parameter (paper Sect. 5, Eqs. 25-28, Fig. 5).

For parameter ``p`` the designs are split into a lower and an upper part of its domain (below /
at-or-above the range midpoint, as in the paper, or the sample median). With ``M``, ``S^2``, ``n``
the mean, variance (Eqs. 27-28, ``n - 1`` denominators) and count of the objective in each part,

    S_G^2 = ((n_l - 1) S_l^2 + (n_u - 1) S_u^2) / (n_l + n_u - 2)          (Eq. 26, pooled variance)
    t     = |M_l - M_u| / sqrt(S_G^2 / n_u + S_G^2 / n_l)                  (Eq. 25)

is Student's two-sample t (Student 1908) with ``n_l + n_u - 2`` degrees of freedom; its two-sided
p-value is the *significance* (the probability that the difference is due to chance). The influence
is ``1 - significance``, normalised over the parameters to sum to 1 (Fig. 5).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import stats

from calib.space import ParameterSpace


def student_t(lower: np.ndarray, upper: np.ndarray) -> tuple[float, float]:
    """Eqs. 25-28: ``(t, two-sided significance)`` of two samples; NaN if a part has fewer than 2."""
    n_l, n_u = len(lower), len(upper)
    if n_l < 2 or n_u < 2:
        return float("nan"), float("nan")
    pooled = ((n_l - 1) * np.var(lower, ddof=1) + (n_u - 1) * np.var(upper, ddof=1)) / (n_l + n_u - 2)
    spread = np.sqrt(pooled / n_u + pooled / n_l)
    if spread == 0.0:
        return float("nan"), float("nan")
    t = abs(np.mean(lower) - np.mean(upper)) / spread
    return float(t), float(2.0 * stats.t.sf(t, n_l + n_u - 2))


def sensitivity(space: ParameterSpace, X: np.ndarray, F: np.ndarray, objective_names, split: str = "midpoint") -> dict:
    """Per objective and parameter: t, significance, influence and normalised influence (Fig. 5).

    ``X`` (n, d) and ``F`` (n, m) hold successful designs only. An undefined t (a part with fewer
    than two designs, or no spread) gives significance NaN and influence 0.
    """
    result = {}
    for j, objective in enumerate(objective_names):
        rows = {}
        for i, name in enumerate(space.names):
            threshold = 0.5 * (space.lower[i] + space.upper[i]) if split == "midpoint" else np.median(X[:, i])
            upper = X[:, i] >= threshold
            t, significance = student_t(F[~upper, j], F[upper, j])
            rows[name] = {
                "t": t,
                "significance": significance,
                "n_lower": int((~upper).sum()),
                "n_upper": int(upper.sum()),
                "mean_lower": float(np.mean(F[~upper, j])) if (~upper).any() else float("nan"),
                "mean_upper": float(np.mean(F[upper, j])) if upper.any() else float("nan"),
                "influence": 0.0 if np.isnan(significance) else 1.0 - significance,
            }
        total = sum(row["influence"] for row in rows.values())
        for row in rows.values():
            row["influence_normalised"] = row["influence"] / total if total > 0 else 0.0
        result[objective] = rows
    return result


def write_sensitivity(path: str | Path, table: dict) -> None:
    """Write the table as strict JSON (NaN as null)."""
    from sphwarp.io.json_strict import write_json

    write_json(path, table)

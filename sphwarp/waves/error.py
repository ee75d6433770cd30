"""Error measure of a computed wave against theory (NumPy only)."""

from __future__ import annotations

import numpy as np


def relative_rms(computed, theory) -> float:
    """RMS(computed - theory) / RMS(theory) over the samples given.

    The normalisation of the flume's F_S and F_T (paper Eq. 23-24, made concrete in
    sphwarp.cases.flume): 0 for a perfect wave, 1 for still water, 2 for a wave in
    antiphase and sqrt(2) for one a quarter period off.
    """
    computed, theory = np.asarray(computed, dtype=float), np.asarray(theory, dtype=float)
    return float(np.sqrt(np.mean((computed - theory) ** 2)) / np.sqrt(np.mean(theory**2)))

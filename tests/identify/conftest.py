"""Synthetic identification data: the exact-delay simulator driven by a multisine, plus noise."""

from __future__ import annotations

from functools import cache

import numpy as np

import smithpred as sp

#: A thesis-like arm with a second flexible pair above the thesis's (3.1)-(3.2).
TWO_MODES = sp.FlexibleArm(K=20.0, Td=0.2, omega0=95.0, zeta0=0.15,
                           modes=((115.0, 0.22, 125.0, 0.06), (210.0, 0.1, 240.0, 0.04)))

#: The experiment of the goals: 60 s of multisine sampled at 2 ms, SNR 20 dB.
BANDS = {1: (5.0, 250.0), 2: (5.0, 400.0)}
TS = 0.002
DURATION = 60.0


def arm_with(n_modes: int) -> sp.FlexibleArm:
    return sp.FlexibleArm.thesis() if n_modes == 1 else TWO_MODES


@cache
def clean_record(n_modes: int, duration: float = DURATION) -> tuple[sp.Multisine, np.ndarray]:
    """The multisine and the noise-free velocity of the arm (exact delay, continuous input)."""
    lo, hi = BANDS[n_modes]
    ms = sp.multisine(lo, hi, duration, TS)
    y = sp.simulate(arm_with(n_modes).transfer_function(), ms.t, ms, max_step=TS / 8).y
    return ms, np.asarray(y)


def noisy(y: np.ndarray, seed: int, snr_db: float = 20.0) -> np.ndarray:
    """``y`` plus white noise with the given signal-to-noise ratio (RMS powers)."""
    rng = np.random.default_rng(seed)
    sigma = np.sqrt(np.mean(y**2)) / 10 ** (snr_db / 20)
    return y + sigma * rng.standard_normal(y.size)


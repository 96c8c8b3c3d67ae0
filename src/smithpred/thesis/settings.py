"""Grid and horizon settings of the reproduction (full run and ``--quick``).

``--quick`` changes only resolutions (frequency points, VM-map grid, output time step), never the
code path, so the quick run exercises everything the full run does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Settings"]


@dataclass(frozen=True)
class Settings:
    """Resolutions of the reproduction.

    Parameters
    ----------
    quick : bool
        Coarser grids (CI); same computations.
    """

    quick: bool = False

    @property
    def n_freq(self) -> int:
        """Points of the logarithmic frequency grids of the Bode-type plots."""
        return 300 if self.quick else 800

    def omega(self, lo: float = 1e-2, hi: float = 1e3) -> np.ndarray:
        """Logarithmic frequency grid (rad/s) from ``lo`` to ``hi``."""
        return np.logspace(np.log10(lo), np.log10(hi), self.n_freq)

    @property
    def dt(self) -> float:
        """Output time step of the simulations (s); the simulator picks its own internal step."""
        return 0.02 if self.quick else 0.01

    def time(self, t_end: float) -> np.ndarray:
        """Uniform output time grid 0..t_end."""
        n = int(round(t_end / self.dt)) + 1
        return np.linspace(0.0, t_end, n)

    @property
    def sim_tol(self) -> float:
        """``tol`` of :func:`smithpred.simulate.simulate` (relative delay-interpolation error;
        it sets the internal step)."""
        return 1e-7 if self.quick else 1e-9

    @property
    def vm_map_shape(self) -> tuple[int, int]:
        """(number of K values, number of Td values) of the VM map of Fig. 3.7."""
        return (24, 18) if self.quick else (60, 45)

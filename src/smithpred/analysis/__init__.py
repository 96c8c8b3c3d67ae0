"""Frequency-domain performance and robustness of delay loops (thesis 3.2.2, 3.3)."""

from .margins import GainCrossover, Margins, PhaseCrossover, margins
from .nyquist import NyquistData, nyquist_data
from .roots import rightmost_roots
from .stability import StabilityReport, is_stable, stability_report

__all__ = [
    "GainCrossover",
    "Margins",
    "NyquistData",
    "PhaseCrossover",
    "StabilityReport",
    "is_stable",
    "margins",
    "nyquist_data",
    "rightmost_roots",
    "stability_report",
]

"""Digital implementation: the sampled Smith predictor, exact sampled-data loops, C export."""

from .controller import DiscreteController, discretise
from .export import CExport, export_c
from .sampled import SampledLoop, sampled_loop
from .sweep import SampleTimePoint, largest_sample_time, sample_time_sweep
from .verify import Rejection, Verification, require_stable, verify

__all__ = ["CExport", "DiscreteController", "Rejection", "SampleTimePoint", "SampledLoop",
           "Verification", "discretise", "export_c", "largest_sample_time", "require_stable",
           "sample_time_sweep", "sampled_loop", "verify"]

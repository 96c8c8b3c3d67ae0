"""Digital implementation: the sampled Smith predictor, exact sampled-data loops, C export."""

from .controller import DiscreteController, discretise
from .sampled import SampledLoop, sampled_loop

__all__ = ["DiscreteController", "SampledLoop", "discretise", "sampled_loop"]

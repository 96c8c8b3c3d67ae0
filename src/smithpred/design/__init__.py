"""Controller design (2.3)-(2.6): Youla parametrisation, internal-model interpolation designs, the
Smith predictor and its velocity loop, the reference filter and the Padé implementation.

Each module lists its public names in ``__all__``; this package re-exports them all. Adding a
module: its name in the first import, its star import, and its ``__all__`` in the list at the end.
"""

from . import (
    benchmark,
    implementation,
    interpolation,
    position,
    reference,
    robust,
    smith,
    velocity,
    youla,
)
from .benchmark import *  # noqa: F403
from .implementation import *  # noqa: F403
from .interpolation import *  # noqa: F403
from .position import *  # noqa: F403
from .reference import *  # noqa: F403
from .robust import *  # noqa: F403
from .smith import *  # noqa: F403
from .velocity import *  # noqa: F403
from .youla import *  # noqa: F403

__all__ = [
    *youla.__all__,
    *interpolation.__all__,
    *velocity.__all__,
    *smith.__all__,
    *reference.__all__,
    *implementation.__all__,
    *position.__all__,
    *benchmark.__all__,
    *robust.__all__,
]

"""The old name of :mod:`uvms.simulation.kernel` (the one closed loop's kernel): the same module object."""

import sys

from uvms.simulation import kernel

sys.modules[__name__] = kernel

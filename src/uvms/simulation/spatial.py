"""The old name of :mod:`uvms.simulation.general` (the general face's module): the same module object."""

import sys

from uvms.simulation import general

sys.modules[__name__] = general

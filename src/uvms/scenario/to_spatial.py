"""The old name of :mod:`uvms.scenario.from_planar` (a planar scenario as a general one): the same module."""

import sys

from uvms.scenario import from_planar

sys.modules[__name__] = from_planar

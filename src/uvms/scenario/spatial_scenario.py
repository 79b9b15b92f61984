"""The old name of :mod:`uvms.scenario.general` (the general scenario's module): the same module object."""

import sys

from uvms.scenario import general

sys.modules[__name__] = general

"""The physics: kinematics, dynamics in water, task space. :class:`PlanarUVMS` is the entry point."""

from uvms.model.system import NQ, PlanarUVMS, TaskSpace

__all__ = ["NQ", "PlanarUVMS", "TaskSpace"]

"""A small free-floating vehicle with a one-joint arm, and synthetic logs replayed on it."""

from __future__ import annotations

import numpy as np

from uvms.identify import AttitudeLog, SpecSpace
from uvms.identify.residuals import ReplaySettings, run_log
from uvms.models import Base, Body, Inertia, Joint, ModelSpec, Water
from uvms.simulation.joint_trajectory import JointTrajectory

SETTINGS = ReplaySettings(dt=0.02, settle=3.0, start="level")
"""Coarse and short, so that a fit takes a second; the same settings make and fit the logs."""


def small_model() -> ModelSpec:
    """A 10 kg vehicle and one arm link, neutrally buoyant together.

    The vehicle's centre of buoyancy is 10 cm above its CG; the link swings about the vehicle's y
    axis, so the arm moves the CG fore and aft and the vehicle pitches.
    """
    rho = 1000.0
    m_vehicle, m_link = 10.0, 1.0
    link_volume = 0.0007
    volume = (m_vehicle + m_link) / rho - link_volume
    vehicle = Body(
        name="vehicle",
        mass=m_vehicle,
        inertia=Inertia(ixx=0.2, iyy=0.3, izz=0.3),
        volume=volume,
        cob=(0.0, 0.0, -0.1),
        added_mass=(5.0, 8.0, 8.0, 0.05, 0.08, 0.08),
        linear_damping=(10.0, 10.0, 10.0, 0.4, 0.6, 0.6),
    )
    link = Body(
        name="link",
        mass=m_link,
        inertia=Inertia(ixx=0.002, iyy=0.01, izz=0.01),
        com=(0.15, 0.0, 0.0),
        cob=(0.15, 0.0, 0.0),
        volume=link_volume,
        parent="vehicle",
        joint=Joint(type="revolute", axis=(0.0, 1.0, 0.0), xyz=(0.2, 0.0, 0.1)),
    )
    return ModelSpec(
        name="small", base=Base(body="vehicle"), bodies=(vehicle, link), water=Water(density=rho)
    )


def synthetic_log(
    spec: ModelSpec, name: str, phase: float, *, noise: float = 0.0, seed: int = 0, duration: float = 6.0
) -> AttitudeLog:
    """The link swings by ±0.8 rad; the 'measured' attitude is the replay's own, plus seeded noise [deg]."""
    t = np.arange(0.0, duration + 1e-9, 0.04)
    angle = 0.8 * np.sin(2 * np.pi * t / duration + phase) * np.sin(np.pi * t / duration) ** 2
    traj = JointTrajectory.from_samples(t, {"link": angle}, smoothing="cubic")
    level = AttitudeLog(name, traj, t, np.zeros_like(t), np.zeros_like(t))
    run = run_log(spec, level, SETTINGS)
    rng = np.random.default_rng(seed)
    roll = run.roll + noise * rng.standard_normal(t.size)
    pitch = run.pitch + noise * rng.standard_normal(t.size)
    return AttitudeLog(name, traj, t, roll, pitch)


def space() -> SpecSpace:
    return SpecSpace(small_model())

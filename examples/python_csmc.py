"""Conventional sliding-mode control in plain Python, on the compiled loop: the compiled csmc's numbers.

    s = ė + λ e,     F_μ = Λ̂ [ μ̈_d + λ ė + K sat(s, Φ) ] + N̂_μ − τ̂_dis

(uvms.controllers.csmc; Slotine & Li, *Applied Nonlinear Control*, §7.1) computed each control
period from the observation of :class:`uvms.Simulator` and run by ``uvms.simulate(scenario,
"csmc", controller=PythonCSMC())``, beside the compiled ``csmc``; every metric of the two is
compared and the largest relative difference printed, on the paper's scenario (noise on) and on
the spatial one. The sums run in the compiled law's order, so the two agree to the last bits.

python examples/python_csmc.py                 # 4 s of each scenario
UVMS_EXAMPLE_DURATION=2 python examples/python_csmc.py
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

import numpy as np

import uvms
from uvms.scenario import paper, spatial


class PythonCSMC:
    """CSMC per task axis from the observation; its gains ``K, Φ, λ`` per axis are the run's csmc gains."""

    def reset(self, sim: uvms.Simulator) -> None:
        """Take the gains of the simulator's label (``csmc``: packed ``[K, Φ, λ]`` per task axis)."""
        g = sim.run.gains
        self.K = [float(x) for x in g[:, 0]]
        self.Phi = [float(x) for x in g[:, 1]]
        self.lam = [float(x) for x in g[:, 2]]
        self.m = sim.m
        self.ds = np.ones(sim.m)  # ∂s/∂ė = 1

    def __call__(self, ob: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The command of one period: ``F_μ`` and ``s`` (for the reaching time and the observer)."""
        m = self.m
        e, ed, dd = ob["e"].tolist(), ob["e_dot"].tolist(), ob["mu_d_ddot"].tolist()
        Lam, N, tau_hat = ob["Lam"].tolist(), ob["N_mu"].tolist(), ob["tau_hat"].tolist()
        s = [0.0] * m
        acc = [0.0] * m
        for a in range(m):
            s[a] = ed[a] + self.lam[a] * e[a]
            sat = 1.0 if s[a] > self.Phi[a] else -1.0 if s[a] < -self.Phi[a] else s[a] / self.Phi[a]
            acc[a] = dd[a] + self.lam[a] * ed[a] + self.K[a] * sat
        F = [0.0] * m
        for a in range(m):
            sm = 0.0
            for b in range(m):
                sm += Lam[a][b] * acc[b]
            F[a] = sm + N[a] - tau_hat[a]
        return {"F_mu": np.array(F), "s": np.array(s), "ds": self.ds}


def numbers(metrics: Any) -> dict[str, float]:
    """Every number of a :class:`uvms.metrics.Metrics`, by name (a per-axis one as ``name[i]``)."""
    out: dict[str, float] = {}
    for f in dataclasses.fields(metrics):
        v = getattr(metrics, f.name)
        if isinstance(v, bool) or v is None or isinstance(v, str):
            continue
        if isinstance(v, tuple):
            out.update({f"{f.name}[{i}]": float(x) for i, x in enumerate(v)})
        else:
            out[f.name] = float(v)
    return out


def largest_difference(a: Any, b: Any) -> tuple[float, str]:
    """The largest relative difference of two results' metrics (NaN equal to NaN), and its metric."""
    x, y = numbers(a.metrics), numbers(b.metrics)
    assert x.keys() == y.keys()
    worst, name = 0.0, ""
    for k in x:
        if math.isnan(x[k]) and math.isnan(y[k]):
            continue
        d = abs(x[k] - y[k]) / max(abs(x[k]), abs(y[k]), 1e-300)
        if not d <= worst:
            worst, name = d, k
    return worst, name


def main() -> None:
    duration = float(os.environ.get("UVMS_EXAMPLE_DURATION", "4"))
    for name, scenario in (
        ("paper", paper(noise="zero-mean", duration=duration)),
        ("spatial", spatial(duration=duration)),
    ):
        compiled = uvms.simulate(scenario, "csmc", seed=0)
        python = uvms.simulate(scenario, "csmc", seed=0, controller=PythonCSMC())
        worst, metric = largest_difference(compiled, python)
        print(
            f"{name:8s} {duration:g} s: rms {python.metrics.rms:.6e} m "
            f"(compiled {compiled.metrics.rms:.6e}); "
            f"largest relative difference of {len(numbers(python.metrics))} metrics: {worst:.3e} "
            f"({metric or 'none'})"
        )


if __name__ == "__main__":
    main()

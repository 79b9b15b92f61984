"""What every observer shares: its fixed slots in the kernel's records, and its functions' signatures.

An observer is one module (:mod:`uvms.observers`). The kernel does not know what an observer keeps:
its configuration holds one ``obs_gains`` array and its work record one ``obs_state`` array, of the
fixed sizes below, whatever observers are registered (one registered later, from outside the
package, included: the records do not change). Each observer reads its own slots by the layout its
module documents.

- ``p`` = ``obs_gains``, ``MAX_AXES × OBS_GAIN_SLOTS`` float64: the observer's packed settings, one
  row per task axis (:func:`uvms.controllers.base.pack_axes` with ``slots=OBS_GAIN_SLOTS`` of the
  module's ``GAINS``); a scalar setting (``do``'s form and coupling) is repeated on every axis' row,
  as a controller's exponents are.
- ``x`` = ``obs_state``, ``MAX_AXES × OBS_STATE_SLOTS`` float64: the observer's state per task
  axis, zeroed at the start of every run, then set by its ``init`` and kept between periods.

Its three compiled functions (decorated with :func:`uvms._jit.jit_inline`, as the shipped ones are:
the generated dispatch then holds their code, so the kernel makes one call per observer step, whose
thirteen arrays are passed once: a second call level cost the paper's loop about 2 % of its step;
:func:`uvms._jit.jit_borrowed` works too, with that call; neither may allocate),
with ``m`` the task dimension and ``nv`` the model's velocity dimension:

- ``init(p, x, T_c, μ, μ̇, m, Λ̂, J, Y, nv)`` at the first sample;
- ``estimate(p, x, μ, μ̇, m, Λ̂, τ̂_dis)``: the estimate τ̂_dis [N; N m] the law subtracts (eq. 17),
  written into ``τ̂_dis`` (m), each sample;
- ``step(p, x, T_c, F_μ, τ̂_dis, N̂_μ, Λ̂, J, Y, μ, μ̇, s, ∂s/∂ė, m, nv, w, y)``: the state after the
  control period ``T_c`` [s], from the task force ``F_μ`` applied (after subtracting τ̂_dis).

``μ`` and ``μ̇`` are the measured task coordinates and velocities (m), ``Λ̂`` (m × m) the model's
task inertia, ``J`` (m × nv) the task Jacobian, ``Y = M̂⁻¹ Jᵀ`` (nv × m), ``N̂_μ`` (m) the model's
task-space bias, ``s`` and ``∂s/∂ė`` (m) the controller's sliding variables; ``w`` (m) and ``y``
(nv) are work arrays the observer may overwrite.
"""

from __future__ import annotations

OBS_GAIN_SLOTS = 4
"""Packed settings per task axis: ``do`` uses three (Γ_a, coupling, form), ``eso`` one (ω_a)."""

OBS_STATE_SLOTS = 8
"""Observer state per task axis: ``do`` keeps Υ_a and row a of its Γ_k (1 + MAX_AXES numbers),
``eso`` its estimate ``(μ̂, μ̂̇, f̂)`` and its discrete gains ``l`` (6). An observer that needs more
raises this number (and every kernel recompiles)."""

__all__ = ["OBS_GAIN_SLOTS", "OBS_STATE_SLOTS"]

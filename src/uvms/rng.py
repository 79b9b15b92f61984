"""A small, seedable random stream for the compiled loops: xoshiro256** and Box-Muller normals.

Each run owns its generator state (four ``uint64`` words in an array), so runs are independent,
repeatable bit for bit and safe to run side by side in parallel threads, with no global state.
The state comes from NumPy's :class:`numpy.random.SeedSequence`, which turns any seed (and any
index of a run within a sweep) into well-mixed, non-zero words.

xoshiro256** is Blackman and Vigna's generator ("Scrambled linear pseudorandom number generators",
ACM TOMS 47, 2021), period 2^256 − 1.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_borrowed

State = npt.NDArray[np.uint64]


def seed_state(seed: int | np.random.SeedSequence) -> State:
    """Four ``uint64`` state words from a seed (an ``int`` >= 0 or a ``SeedSequence``)."""
    seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    return np.asarray(seq.generate_state(4, dtype=np.uint64), dtype=np.uint64)


@jit
def _rotl(x: np.uint64, k: np.uint64) -> np.uint64:
    return (x << k) | (x >> (np.uint64(64) - k))


@jit
def next_u64(s: State) -> np.uint64:
    """Advance the state ``s`` in place and return the next 64-bit output."""
    result = _rotl(s[1] * np.uint64(5), np.uint64(7)) * np.uint64(9)
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], np.uint64(45))
    return result


@jit
def uniform(s: State) -> float:
    """A uniform number in (0, 1], from the top 53 bits of the next output."""
    return (float(next_u64(s) >> np.uint64(11)) + 1.0) * (1.0 / 9007199254740992.0)


@jit_borrowed
def normal_pair(s: State) -> tuple[float, float]:
    """Two independent standard normal numbers (Box-Muller)."""
    r = math.sqrt(-2.0 * math.log(uniform(s)))
    theta = 2.0 * math.pi * uniform(s)
    return r * math.cos(theta), r * math.sin(theta)

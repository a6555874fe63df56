"""The sensor memory: a bank of discrete Laguerre filters of the history's two signals (docs/environment.md).

A ride-control law that reads the probe's record far back (the long probe LQR reads 15 s) needs that record
in the observation in some form; a plain history of H samples grows the observation by 2 H. The memory keeps
M numbers per signal instead: the outputs of the discrete Laguerre network of pole a = exp(-dt / tau),

    L_1(z) = sqrt(1 - a^2) / (1 - a z^-1),   L_{m+1}(z) = L_m(z) (z^-1 - a) / (1 - a z^-1),

whose impulse responses are orthonormal and span, as M grows, every stable causal filter: the memory is the
coordinates of the record in that basis. The last of M channels has 97-98% of its energy within
M (1 + a) / (1 - a) steps, about 2 M tau (16 channels at tau 0.475 s and dt 0.05 s: 15 s).
Each step is the linear update m_k = A m_{k-1} + b y_k of :func:`laguerre_filters`, taken by the numpy and JAX
steps alike as one product with :func:`memory_step`. The filters start empty: at a reset the memory holds b y_0
(the samples before the episode count as zero).
"""

from __future__ import annotations

import math

import numpy as np

MAX_MEMORY_CHANNELS = 64
"""Most Laguerre channels per signal in the observation."""
MEMORY_TIME_CONSTANT_RANGE_S = (0.01, 60.0)
"""Valid time constants tau of the memory's pole, s."""


def laguerre_filters(channels: int, dt_s: float, time_constant_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A (M, M) and b (M,) of the Laguerre network's step m_k = A m_{k-1} + b y_k with M = ``channels`` and
    pole a = exp(-``dt_s`` / ``time_constant_s``) (the module docstring): A is lower triangular with a on its
    diagonal."""
    a = math.exp(-dt_s / time_constant_s)
    matrix, gain = np.zeros((channels, channels)), np.zeros(channels)
    for m in range(channels):  # m_k[m] = a m_{k-1}[m] + m_{k-1}[m-1] - a m_k[m-1]
        if m == 0:
            matrix[0, 0], gain[0] = a, math.sqrt(1 - a * a)
        else:
            matrix[m] = -a * matrix[m - 1]
            matrix[m, m] += a
            matrix[m, m - 1] += 1.0
            gain[m] = -a * gain[m - 1]
    return matrix, gain


def memory_step(channels: int, dt_s: float, time_constant_s: float) -> np.ndarray:
    """``[A, b]`` (M, M + 1) of :func:`laguerre_filters`: the step as one product,
    ``m_k = [A, b] [m_{k-1}; y_k]``, as both backends take it."""
    matrix, gain = laguerre_filters(channels, dt_s, time_constant_s)
    return np.hstack([matrix, gain[:, None]])


def laguerre_impulses(channels: int, dt_s: float, time_constant_s: float, steps: int) -> np.ndarray:
    """(steps, M) the filters' impulse responses: column m holds the memory's channel m, j steps after a unit
    sample (the basis of the laws a policy on the memory can represent, e.g. for :func:`aalc_gym.causal.basis_law`)."""
    matrix, gain = laguerre_filters(channels, dt_s, time_constant_s)
    out = np.empty((steps, channels))
    m = gain.copy()
    for j in range(steps):
        out[j] = m
        m = matrix @ m
    return out

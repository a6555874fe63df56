"""One BLAS thread for the episode set-up's small matrices.

The set-up's linear algebra is on matrices of a dozen rows (``scipy.linalg.expm`` of the discretisation, 2 x 2
inverses, products of a few rows). OpenBLAS splits some of these calls over its threads whatever their size
(``expm``'s LU solve with several right-hand sides), and waking the idle threads costs far more than the
arithmetic: an 11 x 11 ``expm`` took 20-30 ms with two threads against 0.06 ms with one, on 2 loaded cores
(``benchmarks/reset_time.py`` measures the resets). The results are the same bits: a thread count changes how
the columns are shared out, not the arithmetic of any one.

The limit uses threadpoolctl (the ``train`` extra's); without it the set-up runs on the process's BLAS threads.
"""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext
from functools import lru_cache
from typing import Any


@lru_cache(maxsize=1)
def _controller() -> Any:
    """The process's BLAS libraries under threadpoolctl (found once), or None without threadpoolctl."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:
        return None
    return ThreadpoolController().select(user_api="blas")


def one_blas_thread() -> AbstractContextManager:
    """A context in which the BLAS libraries loaded when first called run on one thread (restored after)."""
    controller = _controller()
    return nullcontext() if controller is None else controller.limit(limits=1)

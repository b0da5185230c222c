"""One BLAS thread for the numerics of small matrices.

The robust proofs, certificate maps and margins loop over thousands of operations on matrices of
a few tens of rows (D-G scalings, Hamiltonians, enclosures).  At that size OpenBLAS's threads
cost more than they give; on the 2-core machine, at a load average of 1.8, a 31-channel
:class:`~yawdamper.robust.dgsolve.DiagonalDG` solve took 2.05 s with two BLAS threads and
0.073 s with one, and in one comparison the whole-envelope proof of the scheduled design with
its declared box scaled by 1/8 went from inconclusive after 60 s to proved in 14 s (the gain
depends on the machine's load: on an idle machine it is small).  The entry points of those
computations run under :func:`one_blas_thread` (``threadpoolctl``, the limit restored on
return: a notebook's own large products keep their threads); the ``yawdamper`` command sets it
for its whole process (``design-report`` relies on those entry points, and its local workers
start with one BLAS thread, :func:`yawdamper.parallel.executor_from`).  Dask's workers already
start with one thread per BLAS (its ``distributed.nanny.pre-spawn-environ``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ParamSpec, TypeVar

from threadpoolctl import threadpool_limits

__all__ = ["one_blas_thread", "limit_process"]

P = ParamSpec("P")
R = TypeVar("R")


def one_blas_thread(fn: Callable[P, R]) -> Callable[P, R]:
    """Run ``fn`` with BLAS limited to one thread (restored afterwards; about 1 ms per call)."""

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with threadpool_limits(limits=1, user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper


def limit_process() -> None:
    """Limit BLAS to one thread for the rest of the process (the command line, the test suite)."""
    threadpool_limits(limits=1, user_api="blas")

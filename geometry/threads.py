"""When numba's parallel kernels are worth their launch cost.

A parallel region costs a thread hand-off each time; on a busy 2-core machine that is
milliseconds (the other thread waits for a time slice), more than many of our kernels take
on one thread. :func:`threads_for` runs a kernel call on the calling thread alone when its
estimated work is small. ``numba.set_num_threads`` is per calling thread, so concurrent
callers are not affected.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

import numba as nb

__all__ = ["PAR_MIN_WORK", "threads_for"]

# Work units (about 1 ns of serial time each) below which a call runs on one thread.
PAR_MIN_WORK = int(os.environ.get("ANTPATH_PAR_MIN_WORK", "20000000"))


@contextlib.contextmanager
def threads_for(work: float) -> Iterator[None]:
    """Run the enclosed numba calls on one thread when ``work`` < :data:`PAR_MIN_WORK`.

    Parameters
    ----------
    work : float
        Estimated serial cost of the enclosed calls, in ~nanoseconds.
    """
    old = nb.get_num_threads()
    if work >= PAR_MIN_WORK or old == 1:
        yield
        return
    nb.set_num_threads(1)
    try:
        yield
    finally:
        nb.set_num_threads(old)

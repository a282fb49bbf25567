"""One place that limits BLAS to a single thread.

The integrators and eigen-solvers work with many small matrix products;
multithreaded BLAS only adds overhead there (measured: small ``expm`` calls
up to 300 times slower with multithreaded OpenBLAS on a loaded machine), and
a single thread makes the floating-point reduction order, and so the
results, independent of the machine's core count.

>>> with single_threaded_blas():
...     pass
"""

from __future__ import annotations

from functools import lru_cache

from threadpoolctl import ThreadpoolController


@lru_cache(maxsize=1)
def _controller():
    # inspecting the loaded libraries costs 0.4-0.8 ms; do it once per process
    return ThreadpoolController()


def single_threaded_blas():
    """Context manager: BLAS runs on one thread inside the ``with`` block."""
    return _controller().limit(limits=1, user_api="blas")

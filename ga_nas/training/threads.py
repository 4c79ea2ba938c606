"""The threads a training computes on: torch's intra-op pool and the BLAS under numpy.

Since the Gauss-Newton grams run as a BLAS ``syrk`` through numpy (:mod:`ga_nas.training.gram`),
torch's thread count no longer covers an LM epoch: numpy's OpenBLAS starts one thread per core
unless ``OPENBLAS_NUM_THREADS`` (or ``OMP_NUM_THREADS``) said otherwise when it loaded. The run's
worker processes get one thread by their environment (``ga_nas.runner.slots.WORKER_ENV``);
a training in the command's own process (``ga-nas train``, the inline backend, an export's
retraining) gets its count here, at run time, through threadpoolctl. Measured (AMD EPYC, 2
busy cores, ``bench/results/train_blas_threads.txt``): ``ga-nas train`` of the 3-30-2 network
on the quick-start data, 50-58 ms per epoch with OpenBLAS on its default 2 threads, 11-14 ms
with 1, the same bits.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator


@contextlib.contextmanager
def compute_threads(n: int) -> Iterator[None]:
    """Compute on ``n`` threads inside the block (torch and the BLAS libraries numpy and scipy
    loaded), restoring both counts afterwards."""
    import torch
    from threadpoolctl import threadpool_limits

    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        with threadpool_limits(limits=n, user_api="blas"):
            yield
    finally:
        torch.set_num_threads(before)

"""Threads of the service's processes: BLAS on one thread."""

import numpy  # noqa: F401  (load both BLAS libraries, numpy's and scipy's, before limiting them)
import scipy.linalg  # noqa: F401
from threadpoolctl import threadpool_limits


def one_blas_thread() -> None:
    """Limit BLAS to one thread in this process (the server's and each worker's, at start-up).

    The service's matrices are small (a fit's Jacobian is about 2000 x 20), and requests
    already run side by side, so BLAS threads only contend for the cores. With OpenBLAS's
    default of one thread per core, each spinning while it waits, a diagnosis on a loaded
    2-core machine took 5 times as long (an SVD of 2000 x 17: 190 ms against 0.8 ms with one
    thread). A library user's own process is left as it is."""
    threadpool_limits(limits=1, user_api="blas")

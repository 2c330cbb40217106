"""Every test process limits BLAS to one thread, as the service's processes do
(:func:`app.api.threads.one_blas_thread`): the figures the tests measure are the service's."""

from app.api.threads import one_blas_thread

one_blas_thread()

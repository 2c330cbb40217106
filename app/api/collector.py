"""The garbage collector of the service's processes: the start-up's objects frozen."""

import gc


def freeze_start_up_objects() -> None:
    """Move every object alive now (the imported service, the built application: some 195,000)
    out of the collector's generations, for the server's and each worker's process, once
    started.

    A full collection traverses every tracked object: 115-137 ms in the server's process,
    during which its event loop answers nothing. The garbage of a flood of requests triggers
    one every few seconds, and each was a probe's p99 (117-146 ms under a flood of study
    requests while the store hung). Frozen objects are never traversed, so a full collection
    then takes well under a millisecond; they are never freed either, which objects alive for
    the whole process are not anyway.
    """
    gc.collect()  # what the start-up left as garbage is freed, not frozen
    gc.freeze()

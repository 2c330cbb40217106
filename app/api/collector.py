"""The garbage collector of the service's processes: the start-up's objects frozen."""

import gc

_frozen = False


def freeze_start_up_objects() -> None:
    """Move every object alive now (the imported service, the built application: some 195,000)
    out of the collector's generations, for the server's and each worker's process, once
    started.

    A full collection traverses every tracked object: 115-137 ms in the server's process,
    during which its event loop answers nothing. The garbage of a flood of requests triggers
    one every few seconds, and each was a probe's p99 (117-146 ms under a flood of study
    requests while the store hung). Frozen objects are never traversed, so a full collection
    then takes well under a millisecond; they are never freed either, which objects alive for
    the whole process are not anyway. Only the first call in a process freezes (an app started
    again in one process, as tests do, does not pay the 0.1 s collection again).
    """
    global _frozen
    if _frozen:
        return
    gc.collect()  # what the start-up left as garbage is freed, not frozen
    gc.freeze()
    _frozen = True

"""The lifetime of a sweep's worker processes: they end with the process that started them."""
from __future__ import annotations

import os
import sys


def die_with(parent):
    """This worker ends when the sweep's process ``parent`` does, however it ends (kill -9
    too): the kernel sends it SIGKILL (Linux's PR_SET_PDEATHSIG), and a watchdog thread checks
    the parent where that is not available. A worker left behind would idle forever, holding
    the sweep's partial file open and locked."""
    import threading
    import time

    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # (the parent died before the request could take effect)
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="wriggle-parent-watch", daemon=True).start()

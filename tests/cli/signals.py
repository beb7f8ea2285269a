"""Child-process set-up for the tests that interrupt circuitc."""

from __future__ import annotations

import signal


def default_sigint() -> None:
    """Give the child Python's usual Ctrl-C (SIGINT at its default disposition).

    A command started in the background by a non-interactive shell (``nohup``, ``cmd &``, some
    CI runners) inherits SIGINT ignored, and Python then keeps ignoring it, as a background job
    should; the tests that send SIGINT check what circuitc does when Ctrl-C reaches it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)

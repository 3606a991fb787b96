"""Test helper for the interrupt tests."""

import signal


def default_sigint() -> None:
    """In a child before exec: SIGINT back to its default. A test suite started in the
    background of a non-interactive shell inherits SIGINT ignored, and Python then installs
    no KeyboardInterrupt handler: the interrupt tests would test the shell, not ngf."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)

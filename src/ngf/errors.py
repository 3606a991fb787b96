"""Exceptions that the interfaces turn into exit codes (2: bad input, 1: no convergence)."""

from __future__ import annotations

import errno

STORAGE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM}


class InputError(ValueError):
    """One or more user-supplied values are malformed or outside their allowed ranges.

    Each problem is one line naming the field, the value and the allowed range;
    ``problems`` holds them as ``(field, value, allowed)`` (the first also as ``field``,
    ``value``, ``allowed``).
    """

    def __init__(self, field: str, value, allowed: str, more: list[tuple] = ()):
        self.field, self.value, self.allowed = field, value, allowed
        self.problems = [(field, value, allowed), *more]
        super().__init__("\n".join(f"{f} = {v!r} is not allowed: {a}" for f, v, a in self.problems))

    @property
    def lines(self) -> list[str]:
        """One line per problem."""
        return str(self).splitlines()


class ConvergenceError(RuntimeError):
    """A nonlinear solve did not converge; carries its residual history."""

    def __init__(self, message: str, residual_history: list[float] | None = None):
        self.residual_history = list(residual_history or [])
        super().__init__(message)


def is_storage_fault(exc: BaseException) -> bool:
    """A write refused by the file system (full disk, quota, read-only or forbidden folder):
    the same for every case, so a sweep stops instead of recording each case as failed."""
    return isinstance(exc, OSError) and exc.errno in STORAGE_ERRNOS


def storage_error(out, exc: OSError) -> InputError:
    """The message for a refused write: what and where, and that nothing finished is lost."""
    return InputError("--out", str(out), f"a folder that can be written: {exc.strerror or exc} ({exc.filename}); "
                      "nothing half-written is kept and finished cases stay finished: free space (or fix the "
                      "permissions) and run the same command again to resume")

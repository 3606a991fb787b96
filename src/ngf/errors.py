"""Exceptions that the interfaces turn into exit codes (2: bad input, 1: no convergence)."""

from __future__ import annotations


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

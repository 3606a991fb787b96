"""Exceptions that the interfaces turn into exit codes (2: bad input, 1: no convergence)."""

from __future__ import annotations


class InputError(ValueError):
    """A user-supplied value is malformed or outside its allowed range.

    The message names the field, the value and the allowed range, in one line.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field, self.value, self.allowed = field, value, allowed
        super().__init__(f"{field} = {value!r} is not allowed: {allowed}")


class ConvergenceError(RuntimeError):
    """A nonlinear solve did not converge; carries its residual history."""

    def __init__(self, message: str, residual_history: list[float] | None = None):
        self.residual_history = list(residual_history or [])
        super().__init__(message)

"""Normalized units and the conversions at the edges.

Inside ngf every quantity is normalized by the grain diameter ``d``, the confining pressure
``P_a`` and the grain density ``rho_s``:

=============  ==============================  ======================================
quantity       unit                            normalized name in the paper
=============  ==============================  ======================================
length         ``d``                           ``r/d``, ``L/d``
stress         ``P_a``                         ``F/(P_a D)`` for a force per depth
velocity       ``sqrt(P_a/rho_s)``             ``V sqrt(rho_s/P_a)``
fluidity       ``sqrt(P_a/rho_s)/d``           ``g d sqrt(rho_s/P_a)``
time           ``d sqrt(rho_s/P_a)``
=============  ==============================  ======================================

The model has no other scale, so normalized results do not depend on the dimensional values;
:class:`Scales` converts to and from SI only for input and output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Scales:
    """Dimensional scales: grain diameter ``d`` [m], density ``rho_s`` [kg/m^3], ``P_a`` [Pa]."""

    d: float = 1.0e-3
    rho_s: float = 2450.0
    P_a: float = 1.0e3

    @property
    def velocity(self) -> float:
        """``sqrt(P_a/rho_s)`` [m/s]."""
        return math.sqrt(self.P_a / self.rho_s)

    @property
    def time(self) -> float:
        """``d sqrt(rho_s/P_a)`` [s]."""
        return self.d / self.velocity

    @property
    def fluidity(self) -> float:
        """``sqrt(P_a/rho_s)/d`` [1/s]."""
        return self.velocity / self.d

    def to_si(self, value: float, kind: str) -> float:
        """Convert a normalized ``value`` of ``kind`` (length, stress, velocity, fluidity, time)."""
        return value * self._unit(kind)

    def from_si(self, value: float, kind: str) -> float:
        """Normalize an SI ``value`` of ``kind``."""
        return value / self._unit(kind)

    def _unit(self, kind: str) -> float:
        units = {
            "length": self.d,
            "stress": self.P_a,
            "velocity": self.velocity,
            "fluidity": self.fluidity,
            "time": self.time,
        }
        if kind not in units:
            raise ValueError(f"unknown quantity kind {kind!r}; allowed: {sorted(units)}")
        return units[kind]


def wall_speed_from_rotation(omega: float, inner_radius: float) -> float:
    """Normalized inner-wall speed ``Omega R_i sqrt(rho_s/P_a)`` from normalized ``Omega``, ``R_i``."""
    return omega * inner_radius

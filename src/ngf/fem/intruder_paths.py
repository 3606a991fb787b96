"""How a converged intruder state is reached: a facade; the code lives in :mod:`ngf.fem.paths`.

The continuation strategies of the steady intruder solver were one module; they are now the
package :mod:`ngf.fem.paths` (:mod:`~ngf.fem.paths.cap`, :mod:`~ngf.fem.paths.cold`,
:mod:`~ngf.fem.paths.walks`, :mod:`~ngf.fem.paths.creep`,
:mod:`~ngf.fem.paths.drag_at_force`). This module re-exports their public names, and the few
others committed study scripts under docs/ and benchmarks/ import from here, so those keep
working; code in ``src/`` and ``tests/`` imports from the modules themselves.

Reading a name here is reading it there. Assigning one here (a constant such as
``FIRST_FORCE_STEP``, or a function replaced for a test) would change only this facade, not
the code that reads it, so it raises ``AttributeError`` naming the module to set it in (e.g.
``ngf.fem.paths.creep.FIRST_FORCE_STEP``): a silent no-op would be a wrong study.
"""

from __future__ import annotations

import sys
import types

from .paths.cap import release_cap, restore_capped
from .paths.cold import (BETA_REJECT_FACTOR, COLD_FLUIDITY_FLOOR, FLOOR_NEWTON_FAILURES, cold_drag_solve,
                         cold_rest_solve, floor_walk, frozen_stokes_start, pressure_coupling_path)
from .paths.creep import (FIRST_FORCE_STEP, FORCE_PATH_FAILURES, REFERENCE_AMPLITUDE, REFERENCE_WALL_SPEED,
                          amplitude_path, cold_creep_solve, free_intruder_solve, off_reference, pseudo_time_to_force,
                          reference_at_force)
from .paths.drag_at_force import drag_force_solve, walk_to_force_bracket
from .paths.walks import FORCE_STEP_ITERATIONS, walk_force, walk_force_by_speed, walk_speed, walk_wall_speed

# names the old module had that committed study scripts import from it (not its own API)
from . import intruder_probes as probes  # noqa: F401
from .paths.creep import _set_amplitude  # noqa: F401
from .paths.walks import _set_wall_speed, _walk  # noqa: F401
from .pseudo_time import newton_else_pseudo_transient, solve_pseudo_transient  # noqa: F401

__all__ = [
    "BETA_REJECT_FACTOR", "COLD_FLUIDITY_FLOOR", "FIRST_FORCE_STEP", "FLOOR_NEWTON_FAILURES", "FORCE_PATH_FAILURES",
    "FORCE_STEP_ITERATIONS", "REFERENCE_AMPLITUDE", "REFERENCE_WALL_SPEED",
    "amplitude_path", "cold_creep_solve", "cold_drag_solve", "cold_rest_solve", "drag_force_solve", "floor_walk",
    "free_intruder_solve", "frozen_stokes_start", "off_reference", "pressure_coupling_path", "pseudo_time_to_force",
    "reference_at_force", "release_cap", "restore_capped", "walk_force", "walk_force_by_speed", "walk_speed",
    "walk_to_force_bracket", "walk_wall_speed",
]


from .paths import cap as _cap, cold as _cold, creep as _creep, drag_at_force as _drag_at_force, walks as _walks

_IMPORT_ORDER = (_cap, _cold, _walks, _creep, _drag_at_force)  # each imports only the ones before it


class _Facade(types.ModuleType):
    """Names are read through; assigning one raises, naming its home (module docstring)."""

    def __setattr__(self, name, value):
        raise AttributeError(f"ngf.fem.intruder_paths is a facade: set {name} in {_home(name)}, the module that "
                             "defines it")


def _home(name: str) -> str:
    """The module that defines ``name``: a function's own ``__module__``; for a constant, the
    first module in import order whose namespace holds it (a later one can only import it)."""
    defined = getattr(globals().get(name), "__module__", None)
    return defined or next((m.__name__ for m in _IMPORT_ORDER if name in vars(m)), "ngf.fem.paths")


sys.modules[__name__].__class__ = _Facade

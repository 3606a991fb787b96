"""How a converged intruder state is reached: the designed cold paths and the walks.

Cold paths start from nothing (:func:`~ngf.fem.paths.cold.cold_drag_solve`,
:func:`~ngf.fem.paths.creep.cold_creep_solve`, :func:`~ngf.fem.paths.cold.cold_rest_solve`)
through homotopies that end at the model (pressure coupling ``beta``, the nonlocal amplitude
``A``, pseudo time on the fluidity); walks continue a converged state in one parameter (force,
speed, wall speed). They only drive the problem (:mod:`ngf.fem.intruder`, which holds the
equations) through its controls, so a new strategy is a new function here and the equations
stay where they are.

One job a module, each importing only those before it in this list (no cycles):

- :mod:`.cap`: the stress-ratio cap released at a converged state, and the state at the
  base cap restored before continuation goes on (``release_cap``, ``restore_capped``);
- :mod:`.cold`: drag and rest from nothing, the wall at rest: the frozen-fluidity Stokes
  start, the pressure-coupling (``beta``) path and the fluidity-floor walk;
- :mod:`.walks`: continuation of a converged state in one parameter: force, speed, wall
  speed, and the force reached by walking the speed;
- :mod:`.creep`: creep (wall turning, force control) from the intruder-free state, with its
  fallbacks: the paper's ``A`` and wall speed first, the speed walk, pseudo time;
- :mod:`.drag_at_force`: drag at a given force: the speed chain down to a bracket, then
  false position in the speed and force control at the target.

:mod:`ngf.fem.intruder_paths` re-exports the public names for the study scripts that import
from it. A module constant (``BETA_REJECT_FACTOR``, ``FORCE_STEP_ITERATIONS``, ...) is read
from the module that defines it: to change it for a run, set it there
(``ngf.fem.paths.cold.BETA_REJECT_FACTOR = ...``), not on the facade.
"""

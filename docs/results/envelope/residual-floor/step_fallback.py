"""Lab patch shared by remedies.py (mode ptc) and paper_ptc_steps.py: every force and speed
step of a path solved by "Newton, else pseudo time from the step's start" (an experiment,
not ngf's path). ``nest``: the pseudo time's own closing Newton is backed the same way (so
pseudo time can nest, as in remedy_ptc_every_step.log); else it is plain Newton."""
from ngf.errors import ConvergenceError
from ngf.fem import intruder_paths as ip
from ngf.fem.intruder import IntruderProblem


def back_steps_by_pseudo_time(nest: bool) -> None:
    base = IntruderProblem.newton

    class NewtonElsePseudoTime:
        def __init__(self, problem, newton):
            self.problem, self.newton = problem, newton

        def solve(self, label="newton", **kw):
            step = label.startswith("F/(P_a D)") or label.startswith("V=")
            if kw or not step or (" ptc" in label and not nest):
                return self.newton.solve(label=label, **kw)
            saved = self.problem.state.vec.CreateVector()
            saved.data = self.problem.state.vec
            try:
                return self.newton.solve(label=label)
            except ConvergenceError as exc:
                self.problem.log(f"{label}: Newton failed ({exc}); pseudo time from the step's start")
                self.problem.state.vec.data = saved
                return ip.solve_pseudo_transient(self.problem, label=f"{label} ptc")

    def newton(self, form, settings=None):
        solver = base(self, form, settings)
        return NewtonElsePseudoTime(self, solver) if form is self.form() else solver

    IntruderProblem.newton = newton

"""Suite-wide set-up.

Under pytest-xdist (``-n 2`` in pyproject.toml: CI's machine has two cores) each worker runs
its solves on one thread, as a sweep worker does (:func:`ngf.sweep.ladder.pin_threads`): two
workers with NGSolve's and MKL's default of one thread per core each would put four busy
threads on two cores. Set before any test imports NumPy's or NGSolve's libraries.
"""

import os

if os.environ.get("PYTEST_XDIST_WORKER"):
    from ngf.sweep.ladder import pin_threads

    pin_threads(1)


import pytest  # noqa: E402


@pytest.fixture
def machine_code_agrees(monkeypatch):
    """``check(build_form, x)``: the form ``build_form()`` builds, once as the expression
    program and once in machine code (``realcompile``, waiting for the compiler), gives the
    same residual and Jacobian-vector product at ``x`` to 1e-12 relative (``solver.native_code``).
    Skips where NGSolve finds no C++ compiler."""
    import numpy as np

    from ngf.fem import forms

    if not forms.native_compiler():
        pytest.skip("no C++ compiler for NGSolve's machine code (ngscxx, c++) on this machine")

    def check(build_form, x):
        program = build_form()
        monkeypatch.setattr(forms, "compiled", lambda integrals, *a, **k: integrals.Compile(realcompile=True, wait=True))
        native = build_form()
        r_program, r_native, probe = x.CreateVector(), x.CreateVector(), x.CreateVector()
        program.Apply(x, r_program)
        native.Apply(x, r_native)
        assert r_program.Norm() > 0
        r_native -= r_program
        assert r_native.Norm() <= 1e-12 * r_program.Norm()
        program.AssembleLinearization(x)
        native.AssembleLinearization(x)
        probe.FV().NumPy()[:] = np.random.default_rng(0).standard_normal(len(probe))
        j_program = (program.mat * probe).Evaluate()
        assert ((native.mat * probe).Evaluate() - j_program).Norm() <= 1e-12 * j_program.Norm()
        return r_program.Norm()

    return check

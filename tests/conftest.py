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

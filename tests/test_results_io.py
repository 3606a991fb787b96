"""The I/O layer: Result files and the drag-curve summary, on synthetic records (no solve)."""

import json

import numpy as np

from ngf.results import Result, write_profile_csv
from ngf.studies.drag import point_dir, summarize


def test_result_writes_numpy_scalars_and_nan_as_null(tmp_path):
    res = Result({"converged": True, "flag": np.bool_(True), "x": np.float64(2.5)},
                 {"r_over_d": np.array([1.0, 2.0]), "fluidity": np.array([np.nan, 3.0])}, profile_key="radial_profile")
    res.write(tmp_path)
    data = json.loads((tmp_path / "result.json").read_text())
    assert data["flag"] is True and data["x"] == 2.5
    assert data["radial_profile"]["fluidity"] == [None, 3.0]
    assert not list(tmp_path.glob(".ngf-tmp-*"))  # the temporary folder is gone


def test_unconverged_result_is_never_written(tmp_path):
    res = Result({"converged": False}, {"r": np.array([1.0])})
    try:
        res.write(tmp_path / "out")
    except RuntimeError:
        pass
    assert not (tmp_path / "out" / "result.json").exists()


def _fake_point(out, speed, force):
    d = point_dir(out, speed)
    d.mkdir(parents=True)
    record = {
        "intruder_speed": -speed, "force_over_PaD": force,
        "force_checks": {"multiplier": force, "residual": force, "traction": 0.99 * force},
        "fluidity_at_intruder": speed, "max_stress_ratio": 0.4, "intruder_fluidity": "filled",
        "elements": 100, "dofs": 1000, "timings": {"total": 10.0 * speed ** -0.1},
        "config": {"material": {"mu_s": 0.3819}},
    }
    (d / "result.json").write_text(json.dumps(record))
    x, y = np.meshgrid(np.linspace(-4, 4, 11), np.linspace(-4, 4, 11))
    mu = 0.3 + 0.02 * np.exp(-(x**2 + y**2))
    write_profile_csv(d / "near_field.csv", {"x_over_d": x.ravel(), "y_over_d": y.ravel(), "stress_ratio": mu.ravel()})


def test_drag_summary_reads_results_back(tmp_path):
    speeds = [1e-3, 1e-5, 1e-7]
    forces = [3.2, 2.55, 2.41]
    for v, f in zip(speeds, forces):
        _fake_point(tmp_path, v, f)
    summary = summarize(tmp_path, speeds, 24.0)
    assert summary["critical_force_over_PaD"] == 2.41  # the slowest point
    assert summary["points"] == 3
    rows = np.genfromtxt(tmp_path / "curve.csv", delimiter=",", names=True)
    assert np.allclose(rows["force_over_PaD"], forces)
    assert (tmp_path / "fig2.png").stat().st_size > 10_000

"""The benchmark runner's contract (benchmarks/run.py): arguments, the process plan, and
the last line of a case being one JSON object with the comparison keys (on the seconds-long
`tiny` case, not a benchmark)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

import run  # noqa: E402


def test_arguments_and_plan():
    args = run.parse(["creep", "creep-warm", "--mesh", "coarse"])
    assert args.cases == ["creep", "creep-warm"] and args.mesh == "coarse"
    assert run.plan(args.cases) == ["creep-warm"]  # creep-warm runs creep as its set-up
    assert run.parse([]).cases == ["annular", "drag", "creep", "creep-warm"]
    with pytest.raises(SystemExit):
        run.parse(["nonsense"])


def test_last_line_is_the_json_record():
    env = {**os.environ, "PYTHONPATH": str(BENCH.parent / "src")}
    out = subprocess.run([sys.executable, str(BENCH / "run.py"), "tiny", "--quiet"], env=env,
                         capture_output=True, text=True, timeout=120, check=True).stdout
    rec = json.loads(out.strip().splitlines()[-1])
    for key in ("case", "wall_s", "factorizations", "ratio_to_factorization", "peak_mb", "load_average", "dofs"):
        assert key in rec
    assert rec["case"] == "tiny" and rec["factorizations"] >= 1 and rec["ratio_to_factorization"] > 1

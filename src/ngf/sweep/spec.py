"""Sweep specification: a TOML file -> validated cases grouped into continuation ladders.

.. code-block:: toml

    [sweep]
    name = "creep-quick"
    kind = "intruder"        # annular, intruder, split_bottom, incline or stopping_height
    ladder = "force"         # axis walked in order, each case warm-started from the previous
    figures = false          # per-case PNGs (off: sweeps keep result.json, profile.csv, fields)

    [base]                   # one run of that schema (ngf.config); mesh may name a preset
    wall_speed = 1e-5
    mesh = "coarse"
    geometry = { distance = 24.0 }

    [axes]                   # the product of every axis (and every [[zip]] group)
    wall_speed = [1e-5, 1e-4]
    force = { start = 1.5, stop = 2.1, num = 4 }              # inclusive; scale = "log" too
    "material.A" = { start = 1.0, stop = 2.0, step = 0.5 }    # inclusive stop

    [[zip]]                  # parameters varied together: one axis of equal-length lists
    "geometry.inner_radius" = [40.0, 60.0]
    "geometry.outer_radius" = [120.0, 180.0]

An intruder sweep may give forces relative to the critical force: ``force_ratio`` (``F/F_c``,
in ``[base]`` or on an axis) with ``critical_force`` (``F_c/(P_a D)`` of the base
configuration) in ``[sweep]`` sets ``force = force_ratio * critical_force``. Cases with a
force and the wall at rest (``wall_speed = 0``) are force control at rest
(:func:`ngf.api.drag_at_force`), decided against ``critical_force`` when it is given.

Keys are dotted paths into the run schema. Every case is the base with its axis values
set, validated by the same pydantic model as a single run (:func:`ngf.config.validate`), and
keyed by :func:`case_hash` of its full normalized configuration and the ngf version. Cases
that differ only in the ``ladder`` axis form one ladder, in the order the axis lists them
(a ladder is run by one task that keeps the warm state in memory); without ``ladder`` each
case is its own ladder. Ladders are independent and run in parallel.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydantic import BaseModel

from .. import __version__
from ..config import SWEEP_KINDS, SweepHeader, read_toml, run_from_dict, validate
from ..errors import InputError



@dataclass(frozen=True)
class Case:
    hash: str
    kind: str
    run: BaseModel
    params: dict  # axis path -> value of this case

    def label(self) -> str:
        return ", ".join(f"{k}={_fmt(v)}" for k, v in self.params.items()) or "base"


@dataclass
class Ladder:
    """An ordered list of cases run by one task (each warm-started from the previous one)."""

    id: str
    label: str
    cases: list[Case] = field(default_factory=list)
    context: dict = field(default_factory=dict)  # plain data for a custom task (a study unit)

    def payload(self, cases: list[Case] | None = None) -> dict:
        """Plain data for a worker: the cases (default all) with their positions."""
        cases = self.cases if cases is None else cases
        return {
            "ladder": self.id, "label": self.label, "context": self.context,
            "cases": [{"hash": c.hash, "kind": c.kind, "config": c.run.model_dump(mode="json"),
                       "position": self.cases.index(c), "label": c.label(), "params": c.params} for c in cases],
        }


@dataclass
class SweepSpec:
    header: SweepHeader
    ladders: list[Ladder]
    text: str = ""

    @property
    def cases(self) -> list[Case]:
        return [c for ld in self.ladders for c in ld.cases]


def case_hash(kind: str, run: BaseModel) -> str:
    """Key of a case: hash of its full normalized configuration, its kind and the ngf version."""
    blob = json.dumps({"kind": kind, "config": run.model_dump(mode="json"), "ngf_version": __version__},
                      sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def ladder_id(cases) -> str:
    """Key of a ladder: hash of its cases' keys, in order."""
    return hashlib.sha256("".join(c.hash for c in cases).encode()).hexdigest()[:12]


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep TOML file (any error is one InputError naming the field)."""
    spec = parse_spec(read_toml(path))
    spec.text = Path(path).read_text()
    return spec


def parse_spec(data: dict) -> SweepSpec:
    unknown = set(data) - {"sweep", "base", "axes", "zip"}
    if unknown:
        raise InputError("spec", sorted(unknown), "tables [sweep], [base], [axes], [[zip]]")
    try:
        header = validate(SweepHeader, data.get("sweep", {}))
    except InputError as exc:
        raise InputError(f"sweep.{exc.field}", exc.value, exc.allowed) from None
    base = data.get("base", {})
    axes = [[(key, v) for v in _values(key, spec)] for key, spec in data.get("axes", {}).items()]
    for i, group in enumerate(data.get("zip", [])):
        lists = {k: _values(k, v) for k, v in group.items()}
        if len({len(v) for v in lists.values()}) > 1:
            raise InputError(f"zip[{i}]", {k: len(v) for k, v in lists.items()}, "lists of equal length")
        axes.append([tuple(zip(lists, row)) for row in zip(*lists.values())])
    keys = list(data.get("axes", {})) + [k for g in data.get("zip", []) for k in g]
    if len(set(keys)) != len(keys):
        raise InputError("axes", keys, "each parameter on one axis only")
    if header.ladder is not None and header.ladder not in data.get("axes", {}):
        raise InputError("sweep.ladder", header.ladder, f"one of the [axes] keys {list(data.get('axes', {}))}")

    ladders: dict[tuple, Ladder] = {}
    seen = set()
    for combo in itertools.product(*axes) if axes else [()]:
        params = {}
        for item in combo:
            for key, value in (item if isinstance(item[0], tuple) else (item,)):
                params[key] = value
        run = build_run(header.kind, base, params, header.critical_force)
        h = case_hash(header.kind, run)
        if h in seen:
            raise InputError("axes", params, "distinct cases (two combinations give the same configuration)")
        seen.add(h)
        fixed = tuple((k, v) for k, v in params.items() if k != header.ladder)
        if header.ladder is None:
            fixed += (("#", h),)
        ld = ladders.get(fixed)
        if ld is None:
            label = ", ".join(f"{k}={_fmt(v)}" for k, v in fixed if k != "#") or "base"
            ld = ladders[fixed] = Ladder(id="", label=label)
        ld.cases.append(Case(h, header.kind, run, params))
    for ld in ladders.values():
        ld.id = ladder_id(ld.cases)
    return SweepSpec(header, list(ladders.values()))


def build_run(kind: str, base: dict, params: dict, critical_force: float | None = None) -> BaseModel:
    """The base with ``params`` (dotted paths) set, validated by the run schema of ``kind``.

    ``force_ratio`` (``F/F_c``, in the base or an axis) sets ``force`` to ``force_ratio *
    critical_force`` (the ``[sweep]`` table's ``F_c`` of the base configuration)."""
    data = copy.deepcopy(base)
    for key, value in params.items():
        node = data
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise InputError(key, value, f"a path into the {kind} schema ({p} is not a table)")
        node[leaf] = value
    if "force_ratio" in data:
        data["force"] = _relative_force(kind, data, critical_force)
    if isinstance(data.get("mesh"), str):  # mesh = "coarse": a preset by name
        data["mesh_preset"] = data.pop("mesh")
    data["kind"] = SWEEP_KINDS[kind]
    try:
        run = run_from_dict(data)  # the same schema, presets and defaults as a run file
        if kind == "stopping_height":
            from ..incline import check_inputs

            check_inputs(run)  # the law, the angle and the base that have a stopping height
        return run
    except InputError as exc:
        where = ", ".join(f"{k}={_fmt(v)}" for k, v in params.items())
        raise InputError(exc.field + (f" (case {where})" if where else ""), exc.value, exc.allowed) from None


def _relative_force(kind: str, data: dict, critical_force: float | None) -> float:
    """``force_ratio * critical_force``, the ratio taken out of ``data`` (it is not a run field)."""
    ratio = data.pop("force_ratio")
    if kind != "intruder":
        raise InputError("force_ratio", ratio, f"no force_ratio in a {kind} sweep (F/F_c belongs to intruder cases)")
    if critical_force is None:
        raise InputError("sweep.critical_force", None, "F_c/(P_a D) of the base configuration, given with force_ratio "
                         "(the force of a case is force_ratio * critical_force)")
    if "force" in data:
        raise InputError("force_ratio", ratio, "force or force_ratio, not both")
    if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not 0 <= ratio <= 20:
        raise InputError("force_ratio", ratio, "F/F_c, a number in [0, 20]")
    return ratio * critical_force


def _values(key: str, spec) -> list:
    """An axis: a list, or ``{start, stop, num[, scale]}`` / ``{start, stop, step}`` (inclusive)."""
    if isinstance(spec, list):
        if not spec:
            raise InputError(f"axes.{key}", spec, "a non-empty list")
        return spec
    if not isinstance(spec, dict):
        raise InputError(f"axes.{key}", spec, "a list or a range table {start, stop, num} / {start, stop, step}")
    extra = set(spec) - {"start", "stop", "num", "step", "scale"}
    if extra or "start" not in spec or "stop" not in spec or (("num" in spec) == ("step" in spec)):
        raise InputError(f"axes.{key}", spec, "{start, stop, num[, scale = 'linear'|'log']} or {start, stop, step}")
    a, b = float(spec["start"]), float(spec["stop"])
    if "step" in spec:
        step = float(spec["step"])
        if step == 0 or (b - a) / step < 0:
            raise InputError(f"axes.{key}.step", step, "non-zero, pointing from start to stop")
        n = int(np.floor((b - a) / step + 1e-9)) + 1
        return [_round(a + i * step) for i in range(n)]
    num, scale = spec["num"], spec.get("scale", "linear")
    if not isinstance(num, int) or num < 1:
        raise InputError(f"axes.{key}.num", num, "an integer >= 1")
    if scale == "log":
        if not (a > 0 and b > 0):
            raise InputError(f"axes.{key}", spec, "start, stop > 0 for scale = 'log'")
        return [_round(v) for v in np.geomspace(a, b, num)]
    if scale != "linear":
        raise InputError(f"axes.{key}.scale", scale, "'linear' or 'log'")
    return [_round(v) for v in np.linspace(a, b, num)]


def _round(v) -> float:
    """12 significant digits: a range gives 1e-05, not 9.999999999999999e-06."""
    return float(f"{float(v):.12g}")


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)

"""The Result record and its files: ``result.json``, ``profile.csv``, ``fields.vtu``.

A Result is written only for a converged solve. Files go to a temporary folder beside the
target and are moved into place one by one with ``os.replace`` (atomic on POSIX), so an
interrupted run never leaves a half-written file under its final name; ``result.json`` is
moved last, so a folder holding it holds the whole result.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import __version__
from .errors import InputError


def provenance() -> dict:
    """Versions of ngf and of the libraries behind the numbers."""
    info = {"ngf_version": __version__, "python": platform.python_version()}
    for name in ("ngsolve", "numpy", "scipy"):
        try:
            info[f"{name}_version"] = __import__(name).__version__
        except ImportError:  # pragma: no cover - ngsolve is a hard dependency of 2D runs
            info[f"{name}_version"] = None
    return info


@dataclass
class Result:
    """Scalars, a radial profile and provenance of one converged run (normalized units).

    ``writers`` maps extra file names (e.g. ``fields.vtu``) to functions that write them to a
    given path; they are called inside the temporary folder.
    """

    data: dict
    profile: dict[str, np.ndarray]
    writers: dict[str, Callable[[Path], None]] = field(default_factory=dict, repr=False)
    profile_key: str = "profile"

    def __getitem__(self, key):
        return self.data[key]

    def to_json(self) -> dict:
        out = dict(self.data)
        if self.profile:  # a result with no field (an intruder at rest) has no profile
            out[self.profile_key] = {k: _json_list(v) for k, v in self.profile.items()}
        return out

    def write(self, out_dir: str | Path, extra: dict[str, Callable[[Path], None]] | None = None) -> Path:
        """Write ``result.json``, ``profile.csv`` (if there is a profile) and every writer's file into ``out_dir``."""
        if not self.data.get("converged"):
            raise RuntimeError("refusing to write a result of a solve that did not converge")
        out_dir = Path(out_dir)
        if out_dir.exists() and not out_dir.is_dir():
            raise InputError("out", str(out_dir), "a directory path (it names an existing file)")
        out_dir.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".ngf-tmp-", dir=out_dir))
        try:
            (tmp / "result.json").write_text(json.dumps(self.to_json(), indent=1, default=_json_scalar))
            if self.profile:
                write_profile_csv(tmp / "profile.csv", self.profile)
            for name, writer in {**self.writers, **(extra or {})}.items():
                writer(tmp / name)
            for item in sorted(tmp.iterdir(), key=lambda p: p.name == "result.json"):
                os.replace(item, out_dir / item.name)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return out_dir


def _json_scalar(value):
    """NumPy scalars (bool, int, float) to Python ones for ``json.dumps``."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def _json_list(values) -> list:
    """Array to a JSON list; NaN (e.g. a point inside the intruder) becomes null."""
    return [None if v is None or not np.isfinite(v) else float(v) for v in np.asarray(values, dtype=float)]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# Results are shared files: ``mkstemp`` creates its file private (0600), so the mode a plain
# ``open`` would give (0666 less the umask) is restored before the rename. Read once, at import.
_FILE_MODE = 0o666 & ~_umask()


@contextmanager
def atomic_path(path: Path):
    """Yield a temporary path beside ``path``; on success it is renamed to ``path``.

    On any failure (including Ctrl-C) the temporary file is removed and ``path`` is
    untouched. The temporary name keeps the suffix, so writers that choose a format by it
    (``savefig``) still work.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".ngf-tmp-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def cached_case(case_dir: Path, solve, log=print, label: str | None = None) -> dict:
    """``result.json`` of ``case_dir`` if it exists, else ``solve()`` (a Result) written there;
    the result's JSON either way (studies rerun only what is missing on disk)."""
    case_dir = Path(case_dir)
    if (case_dir / "result.json").exists():
        return json.loads((case_dir / "result.json").read_text())
    log(f"reproduce: running {label or case_dir.name}")
    result = solve()
    result.write(case_dir)
    return result.to_json()


def write_profile_csv(path: Path, profile: dict[str, np.ndarray]) -> None:
    names = list(profile)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*(np.asarray(profile[n]) for n in names)):
            w.writerow([f"{v:.10g}" for v in row])


def write_curves_csv(path: Path, curves, x_name: str, y_name: str) -> None:
    """A figure's data beside its PNG: one row per point, ``curve, <x_name>, <y_name>``.

    ``curves``: ``(label, x, y)`` as the plotting functions take them.
    """
    rows = [(label, x, y) for label, xs, ys in curves for x, y in zip(np.asarray(xs), np.asarray(ys))]
    lines = [f"curve,{x_name},{y_name}"] + [f'"{label}",{x:.10g},{y:.10g}' for label, x, y in rows]
    atomic_write_text(Path(path), "\n".join(lines) + "\n")


def write_html(path: Path, markdown_text: str, title: str) -> None:
    """The Markdown report as a standalone HTML page (figures referenced by relative path)."""
    import markdown

    body = markdown.markdown(markdown_text, extensions=["tables"])
    style = "body{font-family:sans-serif;max-width:70em;margin:2em auto}table{border-collapse:collapse}" \
            "td,th{border:1px solid #bbb;padding:2px 6px}img{max-width:48%}"
    atomic_write_text(Path(path), f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>"
                                  f"<style>{style}</style></head><body>{body}</body></html>\n")


def read_velocity_profile(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a measured profile: two columns ``(r - R_i)/d, v/(Omega R_i)``.

    Blank lines and lines starting with ``#`` are skipped; the first remaining line may be a
    non-numeric header. Any other malformed line, or a file that is not readable text, is an
    InputError naming the line or the file.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("profile", str(path), "an existing CSV file")
    rows, header_seen = [], False
    try:
        with open(path, newline="") as fh:
            for lineno, row in enumerate(csv.reader(fh), start=1):
                if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                    continue
                try:
                    values = [float(c) for c in row]
                except ValueError:
                    if not rows and not header_seen:
                        header_seen = True
                        continue  # header: the first line that is neither blank nor a comment
                    raise InputError(f"{path.name} line {lineno}", ",".join(row), "two numbers") from None
                if len(values) != 2 or not all(np.isfinite(values)):
                    raise InputError(
                        f"{path.name} line {lineno}", ",".join(row), "two finite numbers: (r-R_i)/d, v/(Omega R_i)"
                    )
                rows.append(values)
    except (UnicodeDecodeError, csv.Error, OSError) as exc:
        reason = type(exc).__name__
        raise InputError("profile", str(path), f"a readable text CSV file ({reason})") from None
    if len(rows) < 3:
        raise InputError("profile", str(path), "at least 3 data rows of (r-R_i)/d, v/(Omega R_i)")
    data = np.array(rows)
    if data[:, 0].min() < 0:
        raise InputError("profile (r-R_i)/d", float(data[:, 0].min()), ">= 0 (distance from the inner wall)")
    return data[:, 0], data[:, 1]

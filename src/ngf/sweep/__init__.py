"""Parameter sweeps: a TOML specification (:mod:`.spec`), ladders of warm-started cases run
on Dask or in-process (:mod:`.runner`, :mod:`.ladder`), and an SQLite results catalog
(:mod:`.catalog`). Lower layers only: this package imports api, config and results."""

from .catalog import export_csv, status_table
from .runner import run_sweep
from .spec import case_hash, load_spec, parse_spec

__all__ = ["case_hash", "export_csv", "load_spec", "parse_spec", "run_sweep", "status_table"]

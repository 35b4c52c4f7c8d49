"""Reproductions of the two papers' figures and tables: scripts, not library code.

    python -m paper_repro all            # every experiment, default profile -> results/
    python -m paper_repro all --quick    # the short profile the tests run (<= 2 min)
    python -m paper_repro goalie --out results --backend dask --jobs 4

Each experiment module (``goalie``, ``passing``, ``table1``) exposes ``NAME``,
``PROFILES`` (``{"quick": {...}, "default": {...}}``), ``runs(profile) -> list[Run]``,
``run_one(config, seed) -> dict``, ``summarize(results, profile, out_dir) -> dict`` and
``report_section(summary) -> str``. :mod:`paper_repro.runner` runs the sweeps (parallel,
resumable, one JSON file a run); :mod:`paper_repro.report` writes ``report.md``.
``hila`` and ``soccer2d`` never import this package.
"""

from paper_repro.runner import Run, run_sweep

__all__ = ["Run", "run_sweep"]

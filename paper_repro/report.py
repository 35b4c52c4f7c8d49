"""``report.md``: how the reproduction was run, then each experiment's section.

The header says what a reader needs to trust or redo the numbers: the command, the date,
the machine, the git commit, the profile and backend, the wall time of each
experiment, and which code version computed the run records (all of them this one,
unless ``--accept-other-versions`` reused older records: then each version is listed
with its count). Each section is the experiment's own ``report_section(summary)`` (the paper's
numbers beside ours); a section that does not start with a markdown heading gets
``## <name>``.
"""

from __future__ import annotations

import os
import platform
from collections.abc import Sequence
from datetime import datetime, timezone

__all__ = ["machine_info", "now_utc", "render_report"]


def now_utc() -> str:
    """The current UTC time as ``2026-12-13T21:40:00Z``."""
    return datetime.now(timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def machine_info() -> dict:
    """Host name, OS, processor, core count and Python of this machine (JSON-able)."""
    return {
        "node": platform.node(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }


def _seconds(s: float) -> str:
    return f"{s:.1f} s" if s < 120 else f"{s:.1f} s ({s / 60:.1f} min)"


def _version_lines(header: dict) -> list[str]:
    """The "which code computed the records" lines of the header (none without the data)."""
    versions = header.get("record_versions")
    if not versions:
        return []
    current = header.get("code_version")
    labels = sorted({label for counts in versions.values() for label in counts})
    if labels == [current]:
        return ["", f"All run records were computed by this code ({current})."]
    lines = ["", ("Run records by the code version that computed them"
                  + (f" (this code: {current})" if current else "") + ":"), "",
             "| experiment | code version | records |", "| --- | --- | ---: |"]
    for name, counts in versions.items():
        for label, n in sorted(counts.items()):
            mark = "" if label == current else " **(another version)**"
            lines.append(f"| {name} | {label}{mark} | {n} |")
    return lines


def render_report(header: dict, sections: Sequence[tuple[str, str]]) -> str:
    """The markdown text of ``report.md``.

    Parameters
    ----------
    header : dict
        ``command`` (str), ``date`` (str), ``machine`` (dict from :func:`machine_info`),
        ``git`` (``{"commit", "dirty"}``, optionally ``"diff"``), ``profile`` (str), ``backend`` (str),
        ``jobs`` (int), ``total_seconds`` (float) and ``experiments``: a list of dicts with
        ``name``, ``seconds``, ``runs``, ``computed``, ``resumed``. Optional:
        ``code_version`` (str, this code's version label) and ``record_versions``
        (``{experiment: {version label: record count}}``,
        :func:`paper_repro.runner.record_provenance`).
    sections : sequence of (name, markdown)
        Each experiment's ``report_section(summary)``, in the order they ran.

    Returns
    -------
    str
        Markdown ending in a newline.
    """
    m = header["machine"]
    git = header["git"]
    commit = git.get("commit") or "unknown (no git)"
    if git.get("dirty"):
        diff = git.get("diff")
        commit += f" (with uncommitted changes {diff[:8]})" if isinstance(diff, str) else \
            " (with uncommitted changes)"
    lines = [
        "# Paper reproductions",
        "",
        f"- command: `{header['command']}`",
        f"- date: {header['date']}",
        f"- machine: {m['node']}, {m['platform']}, {m['cpus']} cores, Python {m['python']}",
        f"- git commit: {commit}",
        (f"- profile: `{header['profile']}`; backend `{header['backend']}`, "
         f"{header['jobs']} jobs"),
        f"- total wall time: {_seconds(header['total_seconds'])}",
        "",
        "| experiment | runs | computed | resumed | wall time |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for e in header["experiments"]:
        lines.append(f"| {e['name']} | {e['runs']} | {e['computed']} | {e['resumed']} | "
                     f"{_seconds(e['seconds'])} |")
    lines += _version_lines(header)
    lines += ["", ("Each run's seed, configuration, wall time and versions are in "
                   "`runs/<experiment>/<key>.json`; `summary.json` holds every summary."), ""]
    for name, text in sections:
        text = text.strip("\n")
        if not text.lstrip().startswith("#"):
            text = f"## {name}\n\n{text}"
        lines += [text, ""]
    return "\n".join(lines)

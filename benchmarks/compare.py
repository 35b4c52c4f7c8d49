"""soccer2d and hila side by side with the peers, in one invocation; JSON and a markdown table.

    python benchmarks/compare.py                               # everything, 5 runs of 2 s
    python benchmarks/compare.py --runs 5 --seconds 2 --markdown benchmarks/README.md
    python benchmarks/compare.py --only single_3v1 batch_b4096 --runs 3 --seconds 1
    python benchmarks/compare.py --repro-full                  # also time the default profile

How it measures (like with like):

* every workload runs as its own subprocess (``benchmarks/ours.py`` for ours,
  ``benchmarks/peers/<peer>/venv/bin/python benchmarks/peers/bench_<peer>.py`` for a
  peer), so the peak RSS of each process is measured alike;
* a row pairs one of our workloads with the peer workload it is compared to;
  the runs alternate, ours then the peer's, run by run (A B A B ...), with the
  seed of run ``i`` equal to ``i`` for both, so slow drift of the machine cancels in
  the ratios;
* per row: the median, min and max of ``steps_per_s`` over the runs, for both
  sides; the ratio is median(ours) / median(peer), and its min-max is over the
  ratios of the paired runs (ours run ``i`` / peer run ``i``);
* a peer whose venv is missing or does not import is skipped, with the reason in
  the JSON and the table (``benchmarks/peers/available.py`` checks);
* ``paper_repro all --quick`` is timed as a wall clock (``--repro-runs`` times, default
  1, a fresh output directory each time); ``--repro-full`` adds the default profile;
  ``--no-repro`` skips both.

``--markdown PATH`` rewrites the report at PATH; whatever follows the line
:data:`NOTES_MARKER` in the old file (hand-written notes: the profiles) is kept.

The goals (issue 6) are checked on the medians and printed under the table.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from _common import PYTHON, machine, run_json  # noqa: E402

PEERS_DIR = HERE / "peers"


@dataclass(frozen=True)
class Row:
    """One line of the table: our workload and the peer workload it is compared to (or none)."""

    ours: str
    what: str
    peer: Optional[str] = None
    peer_workload: Optional[str] = None
    num_envs: int = 1


ROWS: tuple[Row, ...] = (
    Row("single_3v1", "one 3 v 1 env, native API, 3 agents", "grf", "academy_3_vs_1_with_keeper"),
    Row("single_11v11", "one 11 v 11 env, native API, 11 agents", "grf", "11_vs_11_easy_stochastic"),
    Row("gym_3v1", "one 3 v 1 env, Gymnasium, 1 player", "grf", "academy_3_vs_1_with_keeper"),
    Row("gym_11v11", "one 11 v 11 env, Gymnasium, 1 player", "grf", "11_vs_11_easy_stochastic"),
    Row("pz_3v1", "one 3 v 1 env, PettingZoo parallel, 3 agents", "mpe", "simple_spread_v3"),
    Row("pz_11v11", "one 11 v 11 env, PettingZoo parallel, 11 agents"),
    Row("batch_b1", "batch of 1 (3 v 1)", "vmas", "football_b1", 1),
    Row("batch_b64", "batch of 64 (3 v 1)", "vmas", "football_b64", 64),
    Row("batch_b1024", "batch of 1024 (3 v 1)", "vmas", "football_b1024", 1024),
    Row("batch_b4096", "batch of 4096 (3 v 1)", "vmas", "football_b4096", 4096),
    Row("obs_raw", "one 3 v 1 env, raw obs"),
    Row("obs_simple", "one 3 v 1 env, simple obs"),
    Row("obs_minimap", "one 3 v 1 env, minimap obs (72 x 96 x 16)"),
    Row("obs_tabular", "one 3 v 1 env, tabular obs"),
    Row("grid_random", "Littman grid, one game, random", "openspiel", "markov_soccer_random"),
    Row("grid_qlearning", "Littman grid, one game, two Q-learners", "openspiel",
        "markov_soccer_qlearning"),
    Row("grid_qlearning_b64", "Littman grid, 64 games, two batched Q-learners", "openspiel",
        "markov_soccer_qlearning", 64),
    Row("q_scalar_updates", "QLearner.update, scalar (updates/s)"),
    Row("q_batched_updates", "QLearner.update, batches of 4096 (agent-updates/s)"),
    Row("hila_cycle_11", "HILA cycle steps 2, 5, 6, 7, 11 agents (cycles/s)"),
)

#: (our workload, minimum ratio ours / peer, what the goal says).
GOALS = (
    ("single_3v1", 100.0, "one 3 v 1 env >= 100x GRF's 3 v 1"),
    ("single_11v11", 50.0, "full 11 v 11 >= 50x GRF's 11 v 11"),
    ("batch_b4096", 10.0, "a batch of 4096 >= 10x VMAS football at 4096"),
    ("grid_qlearning", 10.0, "tabular Q-learning on Littman's grid >= 10x OpenSpiel's"),
)
#: Everything from this line on in an existing README is kept when the table is rewritten.
NOTES_MARKER = "<!-- notes below are kept by compare.py -->"
#: GRF's peak memory per env (MiB, ../shared/peers.md); the 4096 batch must use <= 1/10 of it in total.
GRF_MIB_PER_ENV = 155.0


def peer_status(peers: set[str]) -> dict[str, dict]:
    """``{peer: {"python", "ok", "why"}}`` from ``benchmarks/peers/available.py`` (or our own check)."""
    out: dict[str, dict] = {}
    try:
        sys.path.insert(0, str(PEERS_DIR))
        import available  # type: ignore[import-not-found]
        for p in sorted(peers):
            try:
                out[p] = available.check(p)
            except KeyError as exc:
                out[p] = {"python": None, "ok": False, "why": str(exc)}
    except ImportError:
        for p in sorted(peers):
            py = PEERS_DIR / p / "venv" / "bin" / "python"
            ok = py.exists() and (PEERS_DIR / f"bench_{p}.py").exists()
            out[p] = {"python": str(py) if py.exists() else None, "ok": ok,
                      "why": "ok" if ok else f"no venv at {py.parent.parent} or no bench_{p}.py"}
    return out


def ours_cmd(workload: str, seconds: float, seed: int) -> list[str]:
    return [PYTHON, str(HERE / "ours.py"), "--workload", workload, "--seconds", str(seconds),
            "--seed", str(seed)]


def peer_cmd(python: str, peer: str, workload: str, seconds: float, seed: int) -> list[str]:
    return [python, str(PEERS_DIR / f"bench_{peer}.py"), "--workload", workload,
            "--seconds", str(seconds), "--seed", str(seed)]


def _stats(values: list[float]) -> dict:
    if not values:
        return {"median": None, "min": None, "max": None, "n": 0}
    return {"median": statistics.median(values), "min": min(values), "max": max(values),
            "n": len(values)}


def run_row(row: Row, runs: int, seconds: float, status: dict[str, dict], log) -> dict:
    """Run one row ``runs`` times, alternating ours and the peer's; return its summary."""
    timeout = 3 * seconds + 240
    res: dict = {"ours": row.ours, "what": row.what, "peer": row.peer,
                 "peer_workload": row.peer_workload, "num_envs": row.num_envs,
                 "ours_runs": [], "peer_runs": [], "errors": []}
    peer_ok = row.peer is not None and status.get(row.peer, {}).get("ok", False)
    if row.peer is not None and not peer_ok:
        res["peer_skipped"] = status.get(row.peer, {}).get("why", "unknown peer")
    for i in range(runs):
        rec, err = run_json(ours_cmd(row.ours, seconds, i), timeout, cwd=str(ROOT))
        if rec is None:
            res["errors"].append(f"ours run {i}: {err}")
        res["ours_runs"].append(rec)
        log(f"  {row.ours} run {i}: " + (f"{rec['steps_per_s']:,.0f}/s" if rec else err))
        if peer_ok:
            cmd = peer_cmd(status[row.peer]["python"], row.peer, row.peer_workload, seconds, i)
            prec, perr = run_json(cmd, timeout, cwd=str(ROOT))
            if prec is None:
                res["errors"].append(f"{row.peer} run {i}: {perr}")
            res["peer_runs"].append(prec)
            log(f"  {row.peer}/{row.peer_workload} run {i}: "
                + (f"{prec['steps_per_s']:,.0f}/s" if prec else perr))
    ours_v = [r["steps_per_s"] for r in res["ours_runs"] if r]
    peer_v = [r["steps_per_s"] for r in res["peer_runs"] if r]
    res["ours_stats"], res["peer_stats"] = _stats(ours_v), _stats(peer_v)
    res["ours_rss_mib"] = _stats([r["peak_rss_mib"] for r in res["ours_runs"] if r])
    res["peer_rss_mib"] = _stats([r["peak_rss_mib"] for r in res["peer_runs"] if r])
    pairs = [a["steps_per_s"] / b["steps_per_s"]
             for a, b in zip(res["ours_runs"], res["peer_runs"]) if a and b and b["steps_per_s"] > 0]
    if ours_v and peer_v:
        res["ratio"] = res["ours_stats"]["median"] / res["peer_stats"]["median"]
        res["ratio_pairs"] = _stats(pairs)
    if res["peer_runs"] and res["peer_runs"][0] is not None:
        res["peer_version"] = res["peer_runs"][0].get("version")
    return res


def time_repro(profile_args: list[str], runs: int, log) -> dict:
    """Wall time of ``python -m paper_repro all <profile_args>`` in fresh output directories."""
    import subprocess
    times, errors = [], []
    for i in range(runs):
        with tempfile.TemporaryDirectory(prefix="repro-bench-") as out:
            cmd = [PYTHON, "-m", "paper_repro", "all", *profile_args, "--out", out]
            t0 = time.perf_counter()
            try:
                proc = subprocess.run(cmd, cwd=str(ROOT), capture_output=True, text=True,
                                      timeout=3600)
                ok = proc.returncode == 0
                why = "" if ok else f"exit {proc.returncode}: " + " | ".join(
                    (proc.stderr or proc.stdout).strip().splitlines()[-3:])
            except subprocess.TimeoutExpired:
                ok, why = False, "timed out after 3600 s"
            wall = time.perf_counter() - t0
        if ok:
            times.append(wall)
        else:
            errors.append(f"run {i}: {why}")
        log(f"  paper_repro all {' '.join(profile_args)} run {i}: {wall:.1f} s" + ("" if ok else f" FAILED {why}"))
    return {"command": "python -m paper_repro all " + " ".join(profile_args) + " --out DIR",
            "runs": runs, "wall_s": _stats(times), "all_s": [round(t, 2) for t in times],
            "errors": errors}


def check_goals(rows: list[dict]) -> list[dict]:
    by = {r["ours"]: r for r in rows}
    out = []
    for name, need, what in GOALS:
        r = by.get(name)
        ratio = r.get("ratio") if r else None
        out.append({"goal": what, "workload": name, "need_ratio": need,
                    "ratio": ratio, "met": None if ratio is None else ratio >= need,
                    "note": "not run" if r is None else (r.get("peer_skipped") or "")})
    b = by.get("batch_b4096")
    if b and b["ours_rss_mib"]["median"] is not None:
        runs = [x for x in b["ours_runs"] if x]
        traced = [x["traced_env_mib"] for x in runs if "traced_env_mib" in x]
        own = max(traced) if traced else None
        one = by.get("batch_b1")
        delta = (b["ours_rss_mib"]["median"] - one["ours_rss_mib"]["median"]
                 if one and one["ours_rss_mib"]["median"] is not None else None)
        out.append({"goal": f"4096-env batch <= GRF's {GRF_MIB_PER_ENV:g} MiB per env / 10 "
                            f"= {GRF_MIB_PER_ENV / 10:g} MiB in total",
                    "workload": "batch_b4096", "process_peak_rss_mib": b["ours_rss_mib"]["max"],
                    "batch_own_mib": own, "rss_minus_batch_b1_mib": delta,
                    "met": None if own is None else own <= GRF_MIB_PER_ENV / 10,
                    "note": "batch_own_mib: tracemalloc peak of a new 4096 batch over 20 steps "
                            "(its arrays and every step's outputs); rss_minus_batch_b1_mib: "
                            "median peak RSS of the batch_b4096 process minus that of batch_b1"})
    return out


def _fmt(x: Optional[float], digits: int = 0) -> str:
    if x is None:
        return "–"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    return f"{x:,.{max(digits, 1)}f}" if abs(x) < 10 else f"{x:,.1f}"


def markdown_table(rows: list[dict]) -> str:
    head = ("| workload | ours: median (min–max) /s | peer workload | peer: median (min–max) /s "
            "| ratio ours/peer (paired min–max) | peak RSS ours / peer (MiB) |\n"
            "| --- | ---: | --- | ---: | ---: | ---: |\n")
    lines = []
    for r in rows:
        o, p = r["ours_stats"], r["peer_stats"]
        ours = f"{_fmt(o['median'])} ({_fmt(o['min'])}–{_fmt(o['max'])})" if o["n"] else "failed"
        if r["peer"] is None:
            peer_name, peer, ratio = "–", "–", "–"
        elif r.get("peer_skipped"):
            peer_name = f"{r['peer']} `{r['peer_workload']}`"
            peer, ratio = f"skipped: {r['peer_skipped']}", "–"
        else:
            ver = r.get("peer_version") or ""
            label = ver if ver.startswith(r["peer"]) else f"{r['peer']} {ver}".strip()
            peer_name = f"{label} `{r['peer_workload']}`"
            peer = f"{_fmt(p['median'])} ({_fmt(p['min'])}–{_fmt(p['max'])})" if p["n"] else "failed"
            rp = r.get("ratio_pairs")
            ratio = (f"**{_fmt(r['ratio'], 1)}×** ({_fmt(rp['min'], 1)}–{_fmt(rp['max'], 1)})"
                     if r.get("ratio") else "–")
        rss = _fmt(r["ours_rss_mib"]["median"])
        if r["peer_rss_mib"]["n"]:
            rss += f" / {_fmt(r['peer_rss_mib']['median'])}"
        lines.append(f"| `{r['ours']}` {r['what']} | {ours} | {peer_name} | {peer} | {ratio} | {rss} |")
    return head + "\n".join(lines) + "\n"


def markdown_goals(goals: list[dict]) -> str:
    out = ["| goal | result | met |", "| --- | --- | --- |"]
    for g in goals:
        if "ratio" in g:
            res = f"{_fmt(g['ratio'], 1)}× (need {g['need_ratio']:g}×)" if g["ratio"] else g["note"] or "–"
        else:
            res = (f"the batch's arrays: {_fmt(g['batch_own_mib'], 1)} MiB (tracemalloc peak); "
                   f"peak RSS of the process {_fmt(g['process_peak_rss_mib'])} MiB, "
                   f"{_fmt(g['rss_minus_batch_b1_mib'], 1)} MiB above a batch of 1's")
        met = {True: "yes", False: "**no**", None: "–"}[g["met"]]
        out.append(f"| {g['goal']} | {res} | {met} |")
    return "\n".join(out) + "\n"


def markdown_report(result: dict) -> str:
    m = result["machine"]
    parts = [
        "# Benchmarks: soccer2d and hila beside the peers\n",
        "Made by `benchmarks/compare.py` (the harness; see its docstring for how it measures). "
        "Each workload runs as its own process; ours and the peer's alternate run by run "
        "(A B A B ...), so the ratios hold when the machine's speed drifts. Figures are "
        "env-steps per second (a batch of B counts B per call; the learner rows count "
        "updates or cycles), uniform random actions, resets included, after a warm-up.\n",
        f"Command: `{result['command']}`\n",
        f"Date (UTC): {result['date']}. Machine: {m['nproc']} cores, {m['cpu']}; Python "
        f"{m['python']}, numpy {m['numpy']}, numba {m['numba']}; load average (1 min) at "
        f"the start {m.get('loadavg_1m')}, at the end {result.get('loadavg_end')}. "
        f"{result['runs']} runs of {result['seconds']:g} s per workload.\n",
        "The machine is shared (other jobs ran during the measurement), so absolute figures "
        "can be low and noisy; compare the ratios, measured in alternating runs.\n",
        "## Throughput\n",
        markdown_table(result["rows"]),
        "\nOur single-env rows: the native API controls every default agent (3 in 3 v 1, 11 in "
        "the full match) and the bots play the rest; the Gymnasium rows control one player, "
        "as GRF's benchmark does (the other attackers are bots). Peers: see "
        "`benchmarks/peers/` and `../shared/peers.md`.\n",
        "## Goals (issue 6)\n",
        markdown_goals(result["goals"]),
    ]
    for key, label in (("repro_quick", "paper_repro all --quick"),
                       ("repro_full", "paper_repro all (default profile)")):
        r = result.get(key)
        if r:
            w = r["wall_s"]
            val = (f"median {w['median']:.1f} s (min {w['min']:.1f}, max {w['max']:.1f}) over "
                   f"{w['n']} run(s)" if w["n"] else "failed: " + "; ".join(r["errors"]))
            parts.append(f"\n## Wall time of `{label}`\n\n`{r['command']}`: {val}.\n")
    errs = [e for r in result["rows"] for e in r["errors"]]
    if errs:
        parts.append("\n## Errors\n\n" + "\n".join(f"- {e}" for e in errs) + "\n")
    return "\n".join(parts)


def main(argv: Optional[list[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="workloads: " + ", ".join(r.ours for r in ROWS))
    ap.add_argument("--runs", type=int, default=5, help="runs per workload and side (>= 1; 5 for the README)")
    ap.add_argument("--seconds", type=float, default=2.0, help="timed seconds per run")
    ap.add_argument("--only", nargs="+", metavar="NAME",
                    help="only these rows: our workload names or peer names (grf, vmas, ...)")
    ap.add_argument("--markdown", metavar="PATH", help="write the report (e.g. benchmarks/README.md)")
    ap.add_argument("--json", metavar="PATH", help="also write the JSON result to PATH")
    ap.add_argument("--no-repro", action="store_true", help="do not time paper_repro")
    ap.add_argument("--repro-runs", type=int, default=1, help="runs of paper_repro all --quick")
    ap.add_argument("--repro-full", action="store_true",
                    help="also time the default profile of paper_repro all (long)")
    args = ap.parse_args(argv)
    if args.runs < 1:
        ap.error("--runs must be >= 1")
    if args.seconds <= 0:
        ap.error("--seconds must be > 0")
    rows = list(ROWS)
    if args.only:
        known = {r.ours for r in ROWS} | {r.peer for r in ROWS if r.peer}
        bad = [x for x in args.only if x not in known]
        if bad:
            ap.error(f"unknown --only names {bad}; allowed: {', '.join(sorted(known))}")
        rows = [r for r in ROWS if r.ours in args.only or r.peer in args.only]

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    status = peer_status({r.peer for r in rows if r.peer})
    for p, st in status.items():
        log(f"peer {p}: {'ok' if st['ok'] else 'SKIPPED: ' + st['why']}")
    result: dict = {"command": "python benchmarks/compare.py " + " ".join(map(shlex.quote, sys.argv[1:] if argv is None else argv)),
                    "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
                    "machine": machine(), "runs": args.runs, "seconds": args.seconds,
                    "peers": status, "rows": []}
    for row in rows:
        log(f"{row.ours}" + (f" vs {row.peer}/{row.peer_workload}" if row.peer else ""))
        result["rows"].append(run_row(row, args.runs, args.seconds, status, log))
    if not args.no_repro and not args.only:
        result["repro_quick"] = time_repro(["--quick"], args.repro_runs, log)
    if args.repro_full:
        result["repro_full"] = time_repro([], 1, log)
    result["goals"] = check_goals(result["rows"])
    try:
        result["loadavg_end"] = round(os.getloadavg()[0], 2)
    except OSError:
        pass
    print(json.dumps(result, indent=1))
    print(markdown_table(result["rows"]) + "\n" + markdown_goals(result["goals"]))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    if args.markdown:
        path = Path(args.markdown)
        notes = ""
        if path.exists():
            old = path.read_text()
            if NOTES_MARKER in old:
                notes = "\n" + old[old.index(NOTES_MARKER):]
        path.write_text(markdown_report(result) + notes)


if __name__ == "__main__":
    main()

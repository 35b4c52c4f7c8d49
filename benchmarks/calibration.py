"""soccer2d beside Google Research Football on the coordination paper's drills: the calibration table.

For every cell (drill x rules x policy) it measures P(goal for), P(goal against),
P(neither), each with a Wilson 95% interval, and the mean episode length, on
soccer2d always and on GRF when GRF is built (``benchmarks/peers/setup_grf.sh``)::

    python benchmarks/calibration.py                      # soccer2d now, GRF from its records
    python benchmarks/calibration.py --grf run            # (re)measure GRF too (~1 h on 2 cores)
    python benchmarks/calibration.py --episodes 300 --out benchmarks/calibration.md

* **Drills:** ``academy_1_vs_1``, ``academy_2_vs_1``, ``academy_3_vs_1`` in the
  paper's Figure 1 layout, ``calibrated=True`` with ``soccer2d.config.GRF_PHYSICS``
  (GRF: the same layout, written by ``peers/grf_drills.py``).
* **Rules:** ``paper`` (a goal, or 400 steps; play restarts after the ball goes
  out) and ``academy`` (GRF's academy defaults: a goal, the ball out of play or
  a change of possession, 400 steps at most).
* **Policies** (``peers/calibration_policies.py``, one code for both): ``random``,
  ``scripted`` ("run and shoot") and ``builtin`` (GRF's AI / soccer2d's bots on
  the attackers).

GRF's cells are slow (about 350 steps/s), so each is measured once by
``peers/grf_calibration_run.py`` and kept as a JSON record in
``benchmarks/calibration_grf/`` (with the gfootball version, the seeds and every
episode); ``--grf run`` measures the cells that have fewer than ``--episodes``
episodes, ``--grf rerun`` all of them, ``--grf off`` ignores GRF. A cell is
*within tolerance* when every rate is within ``--rate-tol`` (0.10) of GRF's
and the mean length within ``--len-tol`` (25%) of GRF's.

Prints one JSON object (every cell, both sides, the verdicts) and writes the
Markdown table to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Optional

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "peers"))
import calibration_policies as pol  # noqa: E402
from soccer2d.config import GRF_PHYSICS  # noqa: E402

DRILLS = ("1_vs_1", "2_vs_1", "3_vs_1")
RULES = ("paper", "academy")
N_ATTACKERS = {"1_vs_1": 1, "2_vs_1": 2, "3_vs_1": 3}
GRF_PYTHON = os.path.join(HERE, "peers", "grf", "venv", "bin", "python")
GRF_RECORDS = os.path.join(HERE, "calibration_grf")
Z95 = 1.959964


def wilson(k: int, n: int) -> tuple[float, float]:
    """Wilson 95% interval of a rate ``k / n``."""
    if n <= 0:
        raise ValueError(f"n must be >= 1, got {n}")
    p = k / n
    centre = (p + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def cell_stats(goal_for: int, goal_against: int, n: int, mean_len: float) -> dict[str, Any]:
    """The rates of one cell with their intervals."""
    neither = n - goal_for - goal_against
    out: dict[str, Any] = {"n": n, "mean_len": round(mean_len, 1)}
    for name, k in (("goal_for", goal_for), ("goal_against", goal_against), ("neither", neither)):
        lo, hi = wilson(k, n)
        out[name] = round(k / n, 4)
        out[name + "_ci95"] = [round(lo, 4), round(hi, 4)]
    return out


# --- soccer2d ---------------------------------------------------------------------------------
def run_soccer2d(drill: str, rules: str, policy: str, episodes: int, seed: int,
                 on_step: Optional[Callable[[Any, np.ndarray], None]] = None) -> dict[str, Any]:
    """``episodes`` first episodes of as many envs of one batch, each env with its own stream.

    ``on_step(env, finished)``, if given, is called before every step with the env and the
    (B,) mask of envs whose first episode has ended (``calibration_trace.py`` uses it).
    """
    import soccer2d
    n_att = N_ATTACKERS[drill]
    controlled = () if policy == "builtin" else None
    env = soccer2d.make_vec(f"academy_{drill}", num_envs=episodes, seed=seed, obs="simple",
                            calibrated=True, rules=rules, controlled=controlled, **GRF_PHYSICS)
    obs, _ = env.reset()
    rng = np.random.default_rng(seed)
    n_own = int((env.geo.team == 0).sum())
    t = np.zeros(episodes, dtype=np.int64)
    length = np.zeros(episodes, dtype=np.int64)
    result = np.zeros(episodes, dtype=np.int64)        # +1 goal for, -1 against, 0 neither
    finished = np.zeros(episodes, dtype=bool)
    start = time.perf_counter()
    steps = 0
    while not finished.all():
        if on_step is not None:
            on_step(env, finished)
        if policy == "builtin":
            actions = np.zeros((episodes, 0), dtype=np.int64)
        elif policy == "random":
            actions = pol.random_actions(rng, episodes * n_att).reshape(episodes, n_att)
        else:
            rows = obs.reshape(episodes * n_att, 115)
            actions = pol.run_and_shoot(rows, np.repeat(t, n_att), n_own).reshape(episodes, n_att)
        obs, _, _, _, info = env.step(actions)
        steps += episodes
        t += 1
        done = info["done"]
        new = done & ~finished
        if new.any():
            score = info["final_score"][new]           # (B, 2): every env's score before the reset
            result[new] = np.where(score[:, 0] > 0, 1, np.where(score[:, 1] > 0, -1, 0))
            length[new] = t[new]
            finished |= new
        t[done] = 0
    wall = time.perf_counter() - start
    stats = cell_stats(int((result == 1).sum()), int((result == -1).sum()), episodes,
                       float(length.mean()))
    stats["steps_per_s"] = round(steps / wall, 1)
    return stats


# --- GRF ----------------------------------------------------------------------------------------
def grf_available() -> bool:
    if not os.path.exists(GRF_PYTHON):
        return False
    return subprocess.run([GRF_PYTHON, "-c", "import gfootball.env"], capture_output=True).returncode == 0


def grf_record_path(drill: str, rules: str, policy: str) -> str:
    return os.path.join(GRF_RECORDS, f"{drill}_{rules}_{policy}.json")


def load_grf(drill: str, rules: str, policy: str) -> Optional[dict[str, Any]]:
    """The stored GRF record of a cell (JSON only), or None."""
    path = grf_record_path(drill, rules, policy)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rec = json.load(f)
    s = rec["summary"]
    if (s.get("drill"), s.get("rules"), s.get("policy")) != (drill, rules, policy):
        raise ValueError(f"{path} holds the cell {s.get('drill')}/{s.get('rules')}/{s.get('policy')}, "
                         f"not {drill}/{rules}/{policy}")
    return rec


def grf_stats(rec: dict[str, Any]) -> dict[str, Any]:
    s = rec["summary"]
    out = cell_stats(s["goal_for"], s["goal_against"], s["episodes"], s["mean_len"])
    out.update(steps_per_s=s["steps_per_s"], gfootball=s["gfootball"], measured=s.get("measured"))
    return out


def measure_grf(drill: str, rules: str, policy: str, episodes: int, seed: int) -> None:
    """Run one GRF cell in the GRF venv; its record (rewritten every 20 episodes) is the cell's file."""
    os.makedirs(GRF_RECORDS, exist_ok=True)
    cmd = [GRF_PYTHON, os.path.join(HERE, "peers", "grf_calibration_run.py"), "--drill", drill,
           "--rules", rules, "--policy", policy, "--episodes", str(episodes), "--seed", str(seed),
           "--out", grf_record_path(drill, rules, policy)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)


def write_grf_scenarios() -> None:
    subprocess.run([GRF_PYTHON, os.path.join(HERE, "peers", "grf_drills.py")], check=True,
                   capture_output=True)


# --- the table ----------------------------------------------------------------------------------
def verdict(ours: dict[str, Any], grf: Optional[dict[str, Any]], rate_tol: float,
            len_tol: float) -> Optional[dict[str, Any]]:
    """Differences ours - GRF and whether the cell is within tolerance (None without GRF)."""
    if grf is None:
        return None
    diff = {k: round(ours[k] - grf[k], 4) for k in ("goal_for", "goal_against", "neither")}
    len_ratio = ours["mean_len"] / grf["mean_len"]
    ok = all(abs(v) <= rate_tol for v in diff.values()) and abs(len_ratio - 1) <= len_tol
    return {"diff": diff, "len_ratio": round(len_ratio, 3), "within": bool(ok)}


def total_gap(cells: list[dict[str, Any]]) -> Optional[float]:
    """One number for the whole table: the sum over the cells measured on both sides of
    ``|Δ P(goal for)| + |Δ P(goal against)| + |mean length ratio - 1|`` (None without GRF)."""
    judged = [c["verdict"] for c in cells if c["verdict"] is not None]
    if not judged:
        return None
    return round(sum(abs(v["diff"]["goal_for"]) + abs(v["diff"]["goal_against"])
                     + abs(v["len_ratio"] - 1.0) for v in judged), 3)


def _fmt(c: dict[str, Any]) -> str:
    return (f"{c['goal_for']:.2f} / {c['goal_against']:.2f} / {c['neither']:.2f} / "
            f"{c['mean_len']:.0f}")


def markdown(cells: list[dict[str, Any]], rate_tol: float, len_tol: float) -> str:
    rows = [f"Tolerance: every rate within ±{rate_tol:.2f} of GRF's, mean length within "
            f"±{len_tol:.0%}. Cells: P(goal for) / P(goal against) / P(neither) / mean length "
            "(steps); intervals are Wilson 95%.", "",
            "| drill | rules | policy | GRF (n) | soccer2d (n) | for: GRF [95%] · ours [95%] "
            "| against: GRF [95%] · ours [95%] | within |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in cells:
        o, g, v = c["soccer2d"], c.get("grf"), c.get("verdict")
        gtxt = f"{_fmt(g)} ({g['n']})" if g else "not measured"
        ci = lambda d, k: f"[{d[k + '_ci95'][0]:.2f}, {d[k + '_ci95'][1]:.2f}]"  # noqa: E731
        fo = f"{ci(g, 'goal_for')} · {ci(o, 'goal_for')}" if g else ci(o, "goal_for")
        ag = f"{ci(g, 'goal_against')} · {ci(o, 'goal_against')}" if g else ci(o, "goal_against")
        within = "—" if v is None else ("yes" if v["within"] else "**no**")
        rows.append(f"| {c['drill']} | {c['rules']} | {c['policy']} | {gtxt} | "
                    f"{_fmt(o)} ({o['n']}) | {fo} | {ag} | {within} |")
    return "\n".join(rows) + "\n"


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--drills", nargs="+", choices=DRILLS, default=list(DRILLS))
    ap.add_argument("--rules", nargs="+", choices=RULES, default=list(RULES))
    ap.add_argument("--policies", nargs="+", choices=pol.POLICIES, default=list(pol.POLICIES))
    ap.add_argument("--grf", choices=("records", "run", "rerun", "off"), default="records")
    ap.add_argument("--grf-jobs", type=int, default=2)
    ap.add_argument("--rate-tol", type=float, default=0.10)
    ap.add_argument("--len-tol", type=float, default=0.25)
    ap.add_argument("--out", default=os.path.join(HERE, "calibration.md"))
    a = ap.parse_args(argv)
    if a.episodes < 1 or a.seed < 0 or a.grf_jobs < 1:
        ap.error("--episodes and --grf-jobs must be >= 1, --seed >= 0")
    return a


def main(argv: list[str]) -> int:
    a = parse(argv)
    cells = [(d, r, p) for d in a.drills for r in a.rules for p in a.policies]
    if a.grf in ("run", "rerun"):
        if not grf_available():
            print("calibration: GRF is not built (benchmarks/peers/setup_grf.sh)", file=sys.stderr)
            return 2
        write_grf_scenarios()
        todo = [c for c in cells if a.grf == "rerun" or (load_grf(*c) or {"summary": {"episodes": 0}})
                ["summary"]["episodes"] < a.episodes]
        with ThreadPoolExecutor(a.grf_jobs) as pool:
            list(pool.map(lambda c: measure_grf(*c, a.episodes, a.seed), todo))
    out = []
    for d, r, p in cells:
        ours = run_soccer2d(d, r, p, a.episodes, a.seed)
        rec = None if a.grf == "off" else load_grf(d, r, p)
        grf = grf_stats(rec) if rec else None
        out.append({"drill": d, "rules": r, "policy": p, "soccer2d": ours, "grf": grf,
                    "verdict": verdict(ours, grf, a.rate_tol, a.len_tol)})
    judged = [c["verdict"]["within"] for c in out if c["verdict"] is not None]
    summary = {"cells": len(out), "with_grf": len(judged), "within": int(sum(judged)),
               "total_gap": total_gap(out), "rate_tol": a.rate_tol, "len_tol": a.len_tol,
               "episodes": a.episodes, "seed": a.seed}
    with open(a.out, "w") as f:
        f.write(markdown(out, a.rate_tol, a.len_tol))
        if judged:
            f.write(f"\n{summary['within']} of {len(judged)} cells within tolerance; total gap "
                    f"(sum of |Δ for| + |Δ against| + |length ratio − 1|): "
                    f"{summary['total_gap']:.2f}.\n")
    print(json.dumps({"summary": summary, "cells": out}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

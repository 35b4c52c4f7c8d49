"""PPO training throughput (env timesteps/s) of every coordination mode and drill, the setups side by side; prints JSON.

Setups (:data:`SETUPS`):

``today``
    The configuration before issue 11: GRF's ``run_ppo2.py`` defaults for everything
    Table 1 leaves open (8 envs, ``n_steps`` 128, 8 minibatches of 128) and SB3's own
    ``MlpPolicy`` (separate 2 x 64 tanh stacks for the policy and the value).
``fast``
    What ``python -m paper_repro coordination --profile paper`` trains with:
    :data:`hila.coordination.ppo_config.FAST_NUM_ENVS` envs and
    :data:`hila.coordination.ppo_config.FAST_PPO` (see there for the choice), on ppo2's
    shared ``mlp`` (:mod:`hila.coordination.ppo_net`).

``scoring``
    What ``--profile scoring`` trains with: the ``fast`` envs with
    ``paper_repro.coordination.SCORING_PPO`` (8 minibatches, learning rate 3e-4, discount
    0.993 per frame) and frame skip 4, on the GRF-modelled drills.

``today`` and ``fast`` keep the paper's Table 1 (lr 8e-5, entropy 0.01, gamma 0.993, clip
0.27); all three 4 epochs, GAE 0.95, value coefficient 0.5, max grad norm 0.5.

What is timed: ``team.learn(timesteps)`` of a freshly built team
(:func:`hila.coordination.ppo_team.build_ppo_team`), no evaluation. ``timesteps_per_s``
is env frames simulated in training (B per batched step, all N training runs for
``independent_with_bots``: the paper's and SB3's count, whatever the number of models) over
the wall time; ``timesteps_per_cpu_s`` divides the same frames by the process CPU time of
the call (``time.process_time``). On a shared machine the CPU figure is the better estimate
of what one uncontended core does; with both cores busy the wall figure drops below it.
One torch thread (``torch.set_num_threads(1)``). ``agent_samples_per_s`` counts each
model's transitions (N per frame for concurrent and parameter sharing): PPO's training
work grows with it.

Timing plan: a warm-up run of each setup (numba's and torch's first calls), then
``--repeats`` rounds; in each round every cell runs ``today`` then ``fast`` back to back,
so their ratio is measured under the same load. Reported: the median of the repeats of
each figure, the per-repeat values, and the median of the per-repeat ratios
``fast / today``. Budgets (:data:`TIMESTEPS`): whole rollouts, 8 of ``today``'s
(8 x 1024 frames) and 16 of ``fast``'s (16 x 4096), so both include their PPO updates.

``paper_profile_estimate``: the wall time of ``python -m paper_repro coordination
--profile paper`` on 2 worker processes, from the ``fast`` medians: for each run of the
profile, its frames (``timesteps`` x seeds, x N for independent) over the measured rate of
its (drill, mode), summed and halved (two workers, perfectly balanced), plus one
200-episode evaluation per run (its wall time measured once by :func:`eval_seconds`, on an
untrained 3 v 1 concurrent team). Given for both the CPU rate (the estimate for two
otherwise idle cores, one worker each) and the wall rate (for a machine as loaded as during
this measurement), and for the profile's modes and the paper's three modes only.

Run: ``python benchmarks/ppo_throughput.py`` (15-35 minutes on 2 busy cores);
``--repeats 1 --drills academy_1_vs_1 --modes concurrent`` for a quick look;
``--obs minimap`` to time the paper's minimap CNN instead (slow).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from typing import Any

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # paper_repro

from hila.coordination import MODES  # noqa: E402
from hila.coordination.ppo_config import FAST_NUM_ENVS, FAST_PPO, GRF_NUM_ENVS  # noqa: E402
from paper_repro.coordination import SCORING_FRAME_SKIP, SCORING_PPO  # noqa: E402
from paper_repro.coordination_trial import WORLDS  # noqa: E402

DRILLS = ("academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1")
#: The setups: soccer envs per batch, ``ppo_kwargs`` and the env's keywords.
SETUPS: dict[str, dict[str, Any]] = {
    "today": {"n_envs": GRF_NUM_ENVS, "ppo_kwargs": {"policy_kwargs": {}}, "env_kwargs": {}},
    "fast": {"n_envs": FAST_NUM_ENVS, "ppo_kwargs": dict(FAST_PPO), "env_kwargs": {}},
    "scoring": {"n_envs": FAST_NUM_ENVS, "ppo_kwargs": dict(SCORING_PPO),
                "env_kwargs": {**WORLDS["grf"], "frame_skip": SCORING_FRAME_SKIP}},
}
_FAST_ROLLOUT = FAST_PPO["n_steps"] * FAST_NUM_ENVS
#: Frames trained per timed run (per learner): whole rollouts of each setup.
TIMESTEPS = {"today": 8 * 128 * GRF_NUM_ENVS, "fast": 16 * _FAST_ROLLOUT,
             "scoring": 16 * _FAST_ROLLOUT * SCORING_FRAME_SKIP}
#: The minimap CNN is ~100x slower: shorter runs.
MINIMAP_TIMESTEPS = {"today": 2 * 128 * GRF_NUM_ENVS, "fast": _FAST_ROLLOUT,
                     "scoring": _FAST_ROLLOUT * SCORING_FRAME_SKIP}
SEED = 0
PAPER_TIMESTEPS_PER_S = (185, 383)
N_WORKERS = 2


def _median(xs: list[float]) -> float:
    return float(statistics.median(xs))


def time_learn(drill: str, mode: str, setup: str, obs: str, timesteps: int) -> dict[str, float]:
    """Build a team of ``setup`` and time ``team.learn(timesteps)``: frames, seconds, rates."""
    from hila.coordination.ppo_team import build_ppo_team

    cfg = SETUPS[setup]
    team = build_ppo_team(mode, drill, seed=np.random.SeedSequence(SEED), obs=obs,
                          n_envs=cfg["n_envs"], ppo_kwargs=cfg["ppo_kwargs"],
                          env_kwargs=cfg["env_kwargs"] or None)
    w0, c0 = time.perf_counter(), time.process_time()
    team.learn(timesteps)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    frames = sum(env.frames for env in team.train_envs)
    per_frame = team.n_players if mode in ("concurrent", "parameter_sharing") else 1
    return {"frames": frames, "wall_s": wall, "cpu_s": cpu, "timesteps_per_s": frames / wall,
            "timesteps_per_cpu_s": frames / cpu, "agent_samples_per_s": frames * per_frame / wall}


def eval_seconds(drill: str, mode: str, episodes: int = 200) -> float:
    """Wall seconds of the 200-episode evaluation of a fresh ``fast`` team (greedy, untrained)."""
    from hila.coordination.ppo_eval import evaluate_ppo_team
    from hila.coordination.ppo_team import build_ppo_team

    cfg = SETUPS["fast"]
    team = build_ppo_team(mode, drill, seed=np.random.SeedSequence(SEED), n_envs=cfg["n_envs"],
                          ppo_kwargs=cfg["ppo_kwargs"])
    t0 = time.perf_counter()
    evaluate_ppo_team(team, episodes, seed=0)
    return time.perf_counter() - t0


def paper_profile_estimate(rates: dict[str, dict[str, float]], eval_s: float) -> dict[str, Any]:
    """Wall-time estimate of ``--profile paper`` on :data:`N_WORKERS` processes (module docstring).

    Parameters
    ----------
    rates : dict
        ``"drill/mode"`` -> ``{"timesteps_per_s": ..., "timesteps_per_cpu_s": ...}`` of the
        fast setup.
    eval_s : float
        Seconds of one run's evaluation (and model setup).
    """
    from paper_repro.coordination import PROFILES
    from paper_repro.coordination_paper import PAPER_MODES

    prof = PROFILES["paper"]
    ppo = prof["ppo"]
    out: dict[str, Any] = {"workers": N_WORKERS, "eval_seconds_per_run": round(eval_s, 1)}
    for which, modes in (("profile_modes", ppo["modes"]), ("paper_modes", PAPER_MODES)):
        frames, runs = 0, 0
        seconds = {"cpu": 0.0, "wall": 0.0}
        missing = []
        for drill in ppo["drills"]:
            for mode in [m for m in prof.get("drill_modes", {}).get(drill, modes) if m in modes]:
                key = f"{drill}/{mode}"
                if key not in rates:
                    missing.append(key)
                    continue
                n = len(_players(drill)) if mode == "independent_with_bots" else 1
                f = int(ppo["timesteps"][drill]) * n * int(ppo["seeds"])
                frames += f
                runs += int(ppo["seeds"])
                seconds["cpu"] += f / rates[key]["timesteps_per_cpu_s"]
                seconds["wall"] += f / rates[key]["timesteps_per_s"]
        out[which] = {"modes": list(modes), "runs": runs, "frames": frames, "missing_rates": missing,
                      **{f"minutes_at_{k}_rate": round((s + runs * eval_s) / N_WORKERS / 60, 1)
                         for k, s in seconds.items()}}
    return out


def _players(drill: str) -> tuple[int, ...]:
    from hila.coordination.build import scenario_players
    return scenario_players(drill)


def main(argv: list[str] | None = None) -> dict:
    import torch

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--drills", nargs="+", default=list(DRILLS), choices=DRILLS)
    p.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    p.add_argument("--obs", default="simple", choices=("simple", "minimap"))
    p.add_argument("--setups", nargs="+", default=list(SETUPS), choices=list(SETUPS))
    args = p.parse_args(argv)
    if args.repeats < 1:
        p.error("--repeats must be >= 1")
    torch.set_num_threads(1)
    steps = TIMESTEPS if args.obs == "simple" else MINIMAP_TIMESTEPS
    load_start = os.getloadavg()[0]
    for setup in args.setups:                                   # warm-up: numba, torch
        time_learn("academy_1_vs_1", "concurrent", setup, args.obs,
                   SETUPS[setup]["n_envs"] * (128 if setup == "today" else FAST_PPO["n_steps"]))
    cells = [(d, m) for d in args.drills for m in args.modes]
    raw: dict[str, dict[str, list[dict]]] = {f"{d}/{m}": {s: [] for s in args.setups} for d, m in cells}
    for rep in range(args.repeats):
        for d, m in cells:
            for setup in args.setups:
                row = time_learn(d, m, setup, args.obs, steps[setup])
                raw[f"{d}/{m}"][setup].append(row)
                print(json.dumps({"repeat": rep, "cell": f"{d}/{m}", "setup": setup,
                                  **{k: round(v, 1) for k, v in row.items()}}), file=sys.stderr, flush=True)
    results: dict[str, Any] = {}
    for key, by_setup in raw.items():
        entry: dict[str, Any] = {}
        for setup, rows in by_setup.items():
            entry[setup] = {
                "frames": rows[0]["frames"],
                **{k: round(_median([r[k] for r in rows]), 1)
                   for k in ("timesteps_per_s", "timesteps_per_cpu_s", "agent_samples_per_s")},
                "repeats_timesteps_per_s": [round(r["timesteps_per_s"]) for r in rows],
                "repeats_timesteps_per_cpu_s": [round(r["timesteps_per_cpu_s"]) for r in rows]}
        if "today" in by_setup and "fast" in by_setup:
            for k in ("timesteps_per_s", "timesteps_per_cpu_s"):
                entry[f"ratio_{k}"] = round(_median([f[k] / t[k] for f, t in
                                                     zip(by_setup["fast"], by_setup["today"])]), 2)
        results[key] = entry
    out = {"benchmark": "ppo_throughput", "obs": args.obs, "setups": describe_setups(),
           "repeats": args.repeats, "torch_threads": torch.get_num_threads(),
           "load_average_1min": {"start": round(load_start, 2), "end": round(os.getloadavg()[0], 2)},
           "cpus": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__,
           "paper_timesteps_per_s": list(PAPER_TIMESTEPS_PER_S), "results": results}
    if "fast" in args.setups and args.obs == "simple":
        rates = {k: v["fast"] for k, v in results.items()}
        ev = _median([eval_seconds(d, m) for d, m in [("academy_3_vs_1", "concurrent")]])
        out["paper_profile_estimate"] = paper_profile_estimate(rates, ev)
    return out


def describe_setups() -> dict[str, Any]:
    """The setups as JSON: envs, ``ppo_kwargs`` (the network named, not the class)."""
    out = {}
    for name, cfg in SETUPS.items():
        kw = {k: v for k, v in cfg["ppo_kwargs"].items() if k != "policy_kwargs"}
        net = ("SB3 MlpPolicy (separate 2x64 pi / vf)" if cfg["ppo_kwargs"].get("policy_kwargs") == {}
               else "ppo2 mlp (shared 2x64)")
        out[name] = {"n_envs": cfg["n_envs"], "ppo_kwargs": kw, "network": net,
                     "env_kwargs": dict(cfg["env_kwargs"])}
    return out


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))

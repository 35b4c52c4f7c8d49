"""Soak test of soccer2d: millions of env-steps with random actions, checked at every step.

    python benchmarks/soak.py                    # 10,000,000 env-steps (the issue-7 soak)
    python benchmarks/soak.py --steps 20000      # a smoke run
    python benchmarks/soak.py --steps 10000000 --seed 0

The full match and the drills (``academy_1_vs_1``, ``academy_2_vs_1``,
``academy_3_vs_1``, ``goalie_drill``, ``passing_drill``) run side by side as
batches (auto-reset on), each taking an equal share of the env-steps, in
rounds of ``--chunk`` steps, with uniformly random actions (GRF actions,
skills, or random valid basic commands; see :data:`SCENARIOS`). After every
step the script checks, per env:

* **finite**: no NaN or inf in any float field of the world state, in the
  observations or in the rewards;
* **ball in the world**: the ball is inside the pitch plus the margin (plus the
  dribble offset: an owned ball sits in front of its owner, who may stand in
  the margin); for an env whose episode ended, the same holds for its final
  state (before the reset), unless a goal or an out of play happened on that step;
* **ball beyond a line is accounted for**: a ball beyond a line without a goal
  or an out on that step (a player standing beyond the line won it: the ball
  sits at his feet) must give a goal or an out on the next step, which starts
  the ball's path beyond the line; the number of such steps is reported, and so
  is the number of episodes that *ended* that way (e.g. a goalie-drill catch
  behind the goal line), which the next step never sees;
* **observation bounds**: every ``simple`` observation lies inside the bounds
  of :func:`soccer2d.gym_env.simple_bounds` (its observation space);
* **score = goals**: each env's score equals the goals reported by the step
  events since its episode began (and the final score of an ended episode too);
* **score = goal rewards**: in the scoring scenarios (full match, academy) the
  sum of an env's rewards over its episode equals its team's goals minus the
  goals conceded, at every step; in the goalie drill the sum of the negative
  rewards equals minus the goals conceded and a positive reward comes with a
  catch; in the passing drill rewards are 0 or 1.

Memory: the resident set size (RSS, ``/proc/self/statm``) is sampled after
every round; ``start`` is the sample after the first (warm-up) round. The run
fails if the RSS grows by more than ``--rss-bound`` MiB (default 64) between
``start`` and the end, or if the peak is more than twice that above ``start``.
The least-squares slope (MiB per million env-steps) is reported.

The JSON summary is printed on stdout; the exit status is 0 when every check
passed (``"ok": true``) and 1 otherwise. Not part of the default test run (a
``--steps 20000`` smoke run is, in ``tests/test_hostile_soccer2d.py``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import soccer2d
from soccer2d.actions import commands
from soccer2d.gym_env import simple_bounds

#: (scenario, num_envs, action_mode) of each workload.
SCENARIOS = (
    ("full_match", 64, "grf"),
    ("academy_1_vs_1", 256, "skills"),
    ("academy_2_vs_1", 256, "commands"),
    ("academy_3_vs_1", 256, "grf"),
    ("goalie_drill", 256, "grf"),
    ("passing_drill", 256, "grf"),
)
SCORING = ("full_match", "academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1")
#: Float tolerance of the "inside the lines" check (m).
LINE_TOL = 1e-6
MAX_EXAMPLES = 20


@dataclass
class Config:
    steps: int = 10_000_000
    seed: int = 0
    chunk: int = 200
    rss_bound_mib: float = 64.0
    scenarios: list = field(default_factory=lambda: [list(s) for s in SCENARIOS])


def rss_mib() -> float:
    """Resident set size of this process (MiB)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def random_commands(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """Valid random basic commands (B, N, 3): none, dash, turn, kick, catch or tackle."""
    codes = np.array([commands.NONE, commands.DASH, commands.TURN, commands.KICK,
                      commands.CATCH, commands.TACKLE])
    code = codes[rng.integers(0, codes.size, size=shape)]
    a = np.zeros(shape + (3,))
    a[..., 0] = code
    u1, u2 = rng.uniform(-1.0, 1.0, size=shape), rng.uniform(-1.0, 1.0, size=shape)
    a[..., 1] = np.where(code == commands.DASH, 100.0 * u1,
                         np.where(code == commands.TURN, 180.0 * u1,
                                  np.where(code == commands.KICK, 50.0 * (u1 + 1.0), 0.0)))
    a[..., 2] = np.where((code == commands.DASH) | (code == commands.KICK), 180.0 * u2, 0.0)
    return a


class Workload:
    """One scenario's batch, its random actions and its running invariants."""

    def __init__(self, scenario: str, num_envs: int, action_mode: str, seed: int):
        self.name, self.mode = scenario, action_mode
        self.env = env = soccer2d.make_vec(scenario, num_envs, seed=seed, action_mode=action_mode)
        self.rng = np.random.default_rng(seed)
        self.obs, _ = env.reset()
        B = env.num_envs
        self.hi = simple_bounds(env).astype(np.float32)
        self.team = int(env.agent_team[0])
        pitch, ph = env.pitch, env.physics
        self.L, self.W = pitch.half_length, pitch.half_width
        self.world_x = pitch.half_length + pitch.margin + ph.dribble_offset
        self.world_y = pitch.half_width + pitch.margin + ph.dribble_offset
        self.ep_goals = np.zeros((B, 2), dtype=np.int64)
        self.ep_reward = np.zeros(B)
        self.ep_negative = np.zeros(B)
        self.env_steps = 0
        self.seconds = 0.0
        self.counts = {"episodes": 0, "goals": 0, "outs": 0, "catches": 0, "reward_sum": 0.0}
        self.checks = {"finite": 0, "ball_in_world": 0, "ball_beyond_line_accounted": 0,
                       "obs_bounds": 0, "score_equals_goals": 0, "score_equals_goal_rewards": 0}
        self.beyond = {"steps_beyond_line_then_out_or_goal": 0, "episodes_ended_beyond_line": 0}
        self.pending = np.zeros(B, dtype=bool)  # beyond a line, no event yet
        self.violations: list[dict[str, Any]] = []
        self.n_violations = 0

    def _actions(self) -> np.ndarray:
        env = self.env
        shape = (env.num_envs, env.n_agents)
        if self.mode == "commands":
            return random_commands(self.rng, shape)
        n = np.broadcast_to(np.asarray(env.n_actions), (env.n_agents,))
        return self.rng.integers(0, n, size=shape)

    def _violate(self, kind: str, envs: np.ndarray, detail: Any) -> None:
        self.n_violations += int(envs.size)
        if len(self.violations) < MAX_EXAMPLES:
            self.violations.append({"scenario": self.name, "kind": kind,
                                    "env_step": self.env_steps, "envs": envs[:5].tolist(),
                                    "detail": detail})

    def _check_ball(self, ball: np.ndarray, event: np.ndarray, label: str) -> np.ndarray:
        """Flag balls outside the world without an event; return the mask beyond a line."""
        ax, ay = np.abs(ball[:, 0]), np.abs(ball[:, 1])
        outside_world = (ax > self.world_x + LINE_TOL) | (ay > self.world_y + LINE_TOL)
        bad = np.flatnonzero(outside_world & ~event)
        if bad.size:
            self._violate(f"ball_left_world{label}", bad, ball[bad[:3]].tolist())
        return ((ax > self.L + LINE_TOL) | (ay > self.W + LINE_TOL)) & ~event

    def step(self) -> None:
        env = self.env
        t0 = time.perf_counter()
        obs, rewards, terminated, truncated, info = env.step(self._actions())
        self.seconds += time.perf_counter() - t0
        s = env.state
        B = env.num_envs
        self.env_steps += B
        goal, out, done = info["goal"], info["out"], info["done"]
        event = (goal >= 0) | (out != 0)

        # Finite everywhere.
        arrays = [a for a in s.arrays().values() if a.dtype.kind == "f"] + [obs, rewards]
        if not all(np.isfinite(a).all() for a in arrays):
            bad = np.flatnonzero(~np.all(np.isfinite(obs.reshape(B, -1)), axis=1)
                                 | ~np.all(np.isfinite(rewards), axis=1)
                                 | ~np.isfinite(s.ball_pos).all(axis=1)
                                 | ~np.isfinite(s.pos.reshape(B, -1)).all(axis=1))
            self._violate("non_finite", bad if bad.size else np.arange(1), "NaN or inf")
        self.checks["finite"] += B

        # The ball: inside the world; beyond a line only until the next step's goal / out.
        missed = np.flatnonzero(self.pending & ~event)
        if missed.size:
            self._violate("ball_beyond_line_not_followed_by_out_or_goal", missed,
                          s.ball_pos[missed[:3]].tolist())
        self.beyond["steps_beyond_line_then_out_or_goal"] += int((self.pending & event).sum())
        self.checks["ball_beyond_line_accounted"] += int(self.pending.sum())
        self.pending = self._check_ball(s.ball_pos, np.zeros(B, dtype=bool), "") & ~done
        self.checks["ball_in_world"] += B
        ended = np.flatnonzero(done)
        if ended.size:
            beyond = self._check_ball(info["final_state"].ball_pos, event[ended], "_final_state")
            self.beyond["episodes_ended_beyond_line"] += int(beyond.sum())

        # Observations inside the observation space.
        if np.any(np.abs(obs) > self.hi):
            bad = np.flatnonzero(np.any(np.abs(obs) > self.hi, axis=(1, 2)))
            self._violate("obs_out_of_bounds", bad, float(np.abs(obs[bad[0]]).max()))
        self.checks["obs_bounds"] += B

        # Score = goals reported by the events; rewards consistent with the goals.
        for team in (0, 1):
            self.ep_goals[:, team] += goal == team
        r = rewards[:, 0].astype(np.float64)
        if env.n_agents > 1 and np.any(rewards != rewards[:, :1]):
            self._violate("agents_of_one_team_got_different_rewards",
                          np.flatnonzero(np.any(rewards != rewards[:, :1], axis=1)), None)
        self.ep_reward += r
        self.ep_negative += np.minimum(r, 0.0)
        score = s.score.copy()
        if ended.size:
            score[ended] = info["final_score"][ended]
        bad = np.flatnonzero(np.any(score != self.ep_goals, axis=1))
        if bad.size:
            self._violate("score_differs_from_goal_events", bad,
                          {"score": score[bad[0]].tolist(), "goals": self.ep_goals[bad[0]].tolist()})
        self.checks["score_equals_goals"] += B
        diff = (score[:, self.team] - score[:, 1 - self.team]).astype(np.float64)
        if self.name in SCORING:
            bad = np.flatnonzero(np.abs(self.ep_reward - diff) > 1e-6)
            if bad.size:
                self._violate("reward_sum_differs_from_goal_difference", bad,
                              {"reward_sum": float(self.ep_reward[bad[0]]), "goal_diff": float(diff[bad[0]])})
        elif self.name == "goalie_drill":
            conceded = score[:, 1 - self.team].astype(np.float64)
            bad = np.flatnonzero(np.abs(self.ep_negative + conceded) > 1e-6)
            bad = np.union1d(bad, np.flatnonzero((r > 0) & ~info["caught"]))
            if bad.size:
                self._violate("goalie_reward_differs_from_goals_and_catches", bad,
                              {"negative_sum": float(self.ep_negative[bad[0]]),
                               "conceded": float(conceded[bad[0]])})
        else:  # passing: +1 per completed pass
            bad = np.flatnonzero((r != 0.0) & (r != 1.0))
            if bad.size:
                self._violate("passing_reward_not_0_or_1", bad, float(r[bad[0]]))
        self.checks["score_equals_goal_rewards"] += B

        self.counts["goals"] += int((goal >= 0).sum())
        self.counts["outs"] += int((out != 0).sum())
        self.counts["catches"] += int(info["caught"].sum())
        self.counts["reward_sum"] += float(r.sum())
        if ended.size:
            self.counts["episodes"] += int(ended.size)
            self.ep_goals[ended] = 0
            self.ep_reward[ended] = 0.0
            self.ep_negative[ended] = 0.0

    def summary(self) -> dict[str, Any]:
        return {"num_envs": self.env.num_envs, "action_mode": self.mode,
                "env_steps": self.env_steps, "seconds_in_step": round(self.seconds, 3),
                "env_steps_per_s": round(self.env_steps / self.seconds) if self.seconds else None,
                **self.counts, **self.beyond, "checked": self.checks,
                "violations": self.n_violations}


def run(cfg: Config) -> dict[str, Any]:
    """Run the soak described by ``cfg``; return the JSON-able summary."""
    t_start = time.perf_counter()
    loads = [Workload(name, int(B), mode, cfg.seed + 1000 * i)
             for i, (name, B, mode) in enumerate(cfg.scenarios)]
    share = -(-cfg.steps // len(loads))  # env-steps per scenario (ceil)
    rss_samples: list[tuple[int, float]] = []
    rss_start = None
    rounds = 0
    while any(w.env_steps < share for w in loads):
        for w in loads:
            for _ in range(cfg.chunk):
                if w.env_steps >= share:
                    break
                w.step()
        rounds += 1
        total = sum(w.env_steps for w in loads)
        if rss_start is None:
            rss_start = rss_mib()  # after the warm-up round (JIT, first allocations)
        rss_samples.append((total, rss_mib()))
    total = sum(w.env_steps for w in loads)
    rss = np.array([m for _, m in rss_samples])
    x = np.array([n for n, _ in rss_samples], dtype=np.float64) / 1e6
    slope = float(np.polyfit(x, rss, 1)[0]) if len(x) >= 3 and np.ptp(x) > 0 else 0.0
    rss_end, rss_peak = float(rss[-1]), float(rss.max())
    memory_ok = (rss_end - rss_start <= cfg.rss_bound_mib
                 and rss_peak - rss_start <= 2 * cfg.rss_bound_mib)
    violations = sum(w.n_violations for w in loads)
    return {
        "config": asdict(cfg),
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "cpu_count": os.cpu_count(),
                    "jit": os.environ.get("SOCCER2D_NO_JIT", "") != "1"},
        "total_env_steps": total,
        "seconds": round(time.perf_counter() - t_start, 2),
        "env_steps_per_s": round(total / (time.perf_counter() - t_start)),
        "rounds": rounds,
        "scenarios": {w.name: w.summary() for w in loads},
        "violations": violations,
        "violation_examples": [v for w in loads for v in w.violations][:MAX_EXAMPLES],
        "rss_mib": {"start": round(rss_start, 1), "peak": round(rss_peak, 1),
                    "end": round(rss_end, 1), "growth": round(rss_end - rss_start, 1),
                    "slope_mib_per_million_env_steps": round(slope, 3),
                    "samples": len(rss_samples), "bound_growth": cfg.rss_bound_mib,
                    "bound_peak_over_start": 2 * cfg.rss_bound_mib},
        "memory_ok": bool(memory_ok),
        "ok": bool(violations == 0 and memory_ok and total >= cfg.steps),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=Config.steps,
                    help="total env-steps over all scenarios (default 10,000,000)")
    ap.add_argument("--seed", type=int, default=Config.seed)
    ap.add_argument("--chunk", type=int, default=Config.chunk,
                    help="steps of each batch per round (RSS is sampled after each round)")
    ap.add_argument("--rss-bound", type=float, default=Config.rss_bound_mib,
                    help="allowed RSS growth (MiB) from the first round to the end")
    args = ap.parse_args(argv)
    if args.steps < 1 or args.chunk < 1 or args.seed < 0:
        ap.error("--steps and --chunk must be >= 1 and --seed >= 0")
    cfg = Config(steps=args.steps, seed=args.seed, chunk=args.chunk, rss_bound_mib=args.rss_bound)
    summary = run(cfg)
    print(json.dumps(summary, indent=2))
    return 0 if summary["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())

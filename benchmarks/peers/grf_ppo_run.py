"""PPO with the coordination paper's constants on Google Research Football: one drill, one seed.

The reference for soccer2d's PPO runs (issue 11, item 3: "the same PPO on GRF for one
drill"). Run in the GRF venv (``setup_grf.sh``, then ``pip install torch==2.13.0
stable-baselines3``), after ``grf_drills.py`` wrote the calibration scenario files::

    benchmarks/peers/grf/venv/bin/python benchmarks/peers/grf_ppo_run.py \\
        --drill 1_vs_1 --rules paper --timesteps 250000 --seed 0 --out ppo.json

What runs, and how it matches soccer2d's ``hila.coordination.ppo.train_ppo``:

* the paper's Table 1 constants (lr 8e-5, entropy 0.01, gamma 0.993, clip 0.27) and
  GRF's ``run_ppo2.py`` defaults for the rest (``--num_envs 8``, 128 steps per env,
  4 epochs, 8 minibatches, GAE 0.95, value coefficient 0.5, gradient norm 0.5, value
  clip 0.27), SB3's ``MlpPolicy`` on ``simple115v2``, like soccer2d's ``simple``;
* the reward ``scoring,checkpoints`` (GRF's checkpoint reward), one attacker controlled
  (1 v 1; more with ``--drill``, as one centralized agent: GRF's ``MultiDiscrete``);
* each env process seeds GRF's engine per episode (``seed * 1_000_003 + 1000 * env +
  episode`` modulo 2^31 - 1; the evaluation uses seed + 10000), so a run is repeatable;
  SB3 seeds torch with ``--seed``.

It prints one JSON object and writes it to ``--out``: the training curve (mean scoring
return of the episodes ending in each of ``--curve-points`` windows), the greedy
evaluation of ``--eval-episodes`` episodes after training (goal for / against / neither)
and the steps per second.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

N_ATTACKERS = {"1_vs_1": 1, "2_vs_1": 2, "3_vs_1": 3}
PAPER = {"learning_rate": 8e-5, "ent_coef": 0.01, "gamma": 0.993, "clip_range": 0.27}
RUN_PPO2 = {"n_steps": 128, "n_epochs": 4, "gae_lambda": 0.95, "vf_coef": 0.5,
            "max_grad_norm": 0.5, "clip_range_vf": 0.27}
MINIBATCHES = 8


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drill", choices=sorted(N_ATTACKERS), default="1_vs_1")
    ap.add_argument("--rules", choices=("paper", "academy"), default="paper")
    ap.add_argument("--timesteps", type=int, default=250_000)
    ap.add_argument("--n-envs", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--curve-points", type=int, default=10)
    ap.add_argument("--eval-episodes", type=int, default=100)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if min(a.timesteps, a.n_envs, a.curve_points, a.eval_episodes) < 1 or a.seed < 0:
        ap.error("--timesteps, --n-envs, --curve-points, --eval-episodes must be >= 1, --seed >= 0")
    return a


def make_env(drill: str, rules: str, seed: int, index: int, rewards: str):
    """A function building one GRF drill as a gymnasium env (for SB3's SubprocVecEnv)."""

    def build():
        import gymnasium

        import gfootball.env as football_env

        class GRFDrill(gymnasium.Env):
            """GRF's gym env with gymnasium's reset/step; ``score`` = the episode's scoring return."""

            def __init__(self):
                n = N_ATTACKERS[drill]
                self.env = football_env.create_environment(
                    env_name=f"calib_{drill}_{rules}", representation="simple115v2", rewards=rewards,
                    render=False, number_of_left_players_agent_controls=n)
                self.n = n
                self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (115 * n,), np.float32)
                self.action_space = (gymnasium.spaces.Discrete(19) if n == 1
                                     else gymnasium.spaces.MultiDiscrete([19] * n))
                self.episode = 0
                self.score = 0.0

            def reset(self, *, seed=None, options=None):
                self.env.unwrapped._config["game_engine_random_seed"] = (
                    1_000_003 * int(seed_base) + 1000 * index + self.episode) % (2 ** 31 - 1)
                self.episode += 1
                self.score = 0.0
                return np.asarray(self.env.reset(), np.float32).reshape(-1), {}

            def step(self, action):
                act = [int(action)] if self.n == 1 else [int(x) for x in action]
                obs, reward, done, info = self.env.step(act)
                self.score += float(info.get("score_reward", 0.0))
                info = {"score": self.score} if done else {}
                return (np.asarray(obs, np.float32).reshape(-1), float(np.sum(reward)), bool(done), False,
                        info)

            def close(self):
                self.env.close()

        seed_base = seed
        return GRFDrill()

    return build


def main(argv=None) -> int:
    a = parse(argv)
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import SubprocVecEnv

    torch.set_num_threads(1)
    venv = SubprocVecEnv([make_env(a.drill, a.rules, a.seed, i, "scoring,checkpoints")
                          for i in range(a.n_envs)])
    ends: list[tuple[int, float]] = []

    class Log(BaseCallback):
        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                if done and "score" in info:
                    ends.append((int(self.num_timesteps), float(info["score"])))
            return True

    batch = RUN_PPO2["n_steps"] * a.n_envs // MINIBATCHES
    model = PPO("MlpPolicy", venv, seed=a.seed, device="cpu", verbose=0, batch_size=batch,
                **PAPER, **RUN_PPO2)
    t0 = time.perf_counter()
    model.learn(a.timesteps, callback=Log())
    train_s = time.perf_counter() - t0
    venv.close()

    edges = np.rint(np.linspace(0, a.timesteps, a.curve_points + 1)).astype(int)
    t_end = np.array([t for t, _ in ends]) if ends else np.zeros(0, int)
    score = np.array([s for _, s in ends]) if ends else np.zeros(0)
    curve = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (t_end > lo) & (t_end <= hi)
        curve.append(round(float(score[sel].mean()), 4) if sel.any() else None)

    eval_env = make_env(a.drill, a.rules, a.seed + 10_000, 0, "scoring")()
    results = []
    t1 = time.perf_counter()
    for _ in range(a.eval_episodes):
        obs, _ = eval_env.reset()
        done = False
        while not done:
            act, _ = model.predict(obs, deterministic=True)
            obs, _r, done, _t, info = eval_env.step(act)
        results.append(info["score"])
    eval_s = time.perf_counter() - t1
    eval_env.close()
    r = np.array(results)
    out = {"sim": "grf", "drill": a.drill, "rules": a.rules, "seed": a.seed, "timesteps": a.timesteps,
           "n_envs": a.n_envs, "ppo": {**PAPER, **RUN_PPO2, "batch_size": batch},
           "reward": "scoring,checkpoints", "curve_t": edges[1:].tolist(), "curve_scoring": curve,
           "train_episodes": len(ends), "train_seconds": round(train_s, 1),
           "train_steps_per_s": round(a.timesteps / train_s, 1),
           "eval": {"episodes": int(r.size), "mean": float(r.mean()), "goal_for": float((r > 0).mean()),
                    "goal_against": float((r < 0).mean()), "seconds": round(eval_s, 1)},
           "measured": time.strftime("%Y-%m-%d", time.gmtime())}
    text = json.dumps(out)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

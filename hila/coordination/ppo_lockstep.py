"""N Stable-Baselines3 PPO models stepped in lockstep over one soccer batch (concurrent learners).

SB3 has no multi-agent mode, so the concurrent mode drives the models itself,
doing for each what ``OnPolicyAlgorithm.collect_rollouts`` does for one
(SB3 2.x), over a shared ``agents``-layout :mod:`soccer2d.sb3` env whose rows
``[i::N]`` are player ``i`` in every soccer env:

1. every model ``i``, in player order, samples ``actions, values, log_probs =
   policy(obs[i::N])`` (eval mode, no gradient);
2. the joint action of all players makes one env step;
3. for each model: ``num_timesteps += B``; on an env that its time limit ended
   (``TimeLimit.truncated`` with a ``terminal_observation``) the reward gets
   ``gamma * V(terminal_observation)`` (SB3's timeout bootstrap); then
   ``rollout_buffer.add(obs, actions, rewards, episode_starts, values, log_probs)``;
4. after ``n_steps`` steps: ``compute_returns_and_advantage(V(last obs), dones)``
   and each model's own ``train()`` (PPO's clipped update on its own buffer).

Every model sees the shared team reward (the env's rewards are the team's).
The models are built without an env (as ``PPO.load`` does): spaces and
``n_envs = B`` are set before ``_setup_model()``.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

__all__ = ["make_env_free_ppo", "lockstep_rollout", "train_lockstep"]


def make_env_free_ppo(policy: str, observation_space: Any, action_space: Any, n_envs: int, *,
                      seed: int, **kwargs: Any) -> Any:
    """A ``stable_baselines3.PPO`` with spaces and ``n_envs`` but no env, ready to ``train()``.

    Its logger records nothing (no files, no output).
    """
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger

    model = PPO(policy, None, seed=seed, device="cpu", _init_setup_model=False, **kwargs)
    model.observation_space, model.action_space, model.n_envs = observation_space, action_space, n_envs
    model._setup_model()
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def _timeout_bootstrap(model: Any, rewards: np.ndarray, dones: np.ndarray,
                       infos: Sequence[dict]) -> None:
    """Add ``gamma * V(terminal_observation)`` to the rewards of time-limit ends, in place."""
    import torch as th

    idx = [k for k, d in enumerate(dones) if d and infos[k].get("terminal_observation") is not None
           and infos[k].get("TimeLimit.truncated", False)]
    if not idx:
        return
    terminal = np.stack([infos[k]["terminal_observation"] for k in idx])
    with th.no_grad():
        values = model.policy.predict_values(model.policy.obs_to_tensor(terminal)[0])
    rewards[idx] += model.gamma * values.cpu().numpy().reshape(-1).astype(rewards.dtype)


def lockstep_rollout(models: Sequence[Any], env: Any, state: dict[str, np.ndarray]) -> None:
    """Fill every model's rollout buffer with ``n_steps`` joint steps (steps 1-4 of the module doc).

    Parameters
    ----------
    models : sequence of PPO
        Model ``i`` drives player ``i``; all have the same ``n_steps`` and ``n_envs = B``.
    env : soccer2d.sb3 SB3VecEnv
        ``agents`` layout, N = ``len(models)`` players.
    state : dict
        ``obs`` (B * N, ...) the last observation and ``starts`` (B * N,) bool the
        episode starts; updated in place.
    """
    import torch as th
    from stable_baselines3.common.utils import obs_as_tensor

    N = len(models)
    n_steps = models[0].n_steps
    for m in models:
        m.policy.set_training_mode(False)
        m.rollout_buffer.reset()
    dones = state["starts"]
    for _ in range(n_steps):
        obs = state["obs"]
        sampled = []
        with th.no_grad():
            for i, m in enumerate(models):
                a, v, lp = m.policy(obs_as_tensor(np.ascontiguousarray(obs[i::N]), m.device))
                sampled.append((a.cpu().numpy(), v, lp))
        joint = np.stack([s[0] for s in sampled], axis=1).reshape(-1)      # env-major (b * N + i)
        new_obs, rewards, dones, infos = env.step(joint)
        for i, m in enumerate(models):
            m.num_timesteps += env.num_envs // N
            r_i = np.array(rewards[i::N], copy=True)
            d_i = dones[i::N]
            _timeout_bootstrap(m, r_i, d_i, infos[i::N])
            a, v, lp = sampled[i]
            m.rollout_buffer.add(np.ascontiguousarray(obs[i::N]), a.reshape(-1, 1), r_i,
                                 state["starts"][i::N], v, lp)
        state["obs"], state["starts"] = new_obs, dones
    with th.no_grad():
        for i, m in enumerate(models):
            last = m.policy.predict_values(obs_as_tensor(np.ascontiguousarray(state["obs"][i::N]),
                                                         m.device))
            m.rollout_buffer.compute_returns_and_advantage(last_values=last, dones=dones[i::N])


def train_lockstep(models: Sequence[Any], env: Any, rollouts: int) -> None:
    """Reset ``env`` and run ``rollouts`` lockstep rollouts, each followed by every model's ``train()``.

    Each model trains on ``rollouts * n_steps * B`` of its own transitions.
    """
    if len(models) != env.n_players or env.layout != "agents":
        raise ValueError(f"train_lockstep needs an 'agents' env with one player per model, got "
                         f"layout={env.layout!r} with {env.n_players} players for {len(models)} models")
    total = rollouts * models[0].n_steps * env.vec.num_envs
    state = {"obs": env.reset(), "starts": np.ones(env.num_envs, dtype=bool)}
    for _ in range(rollouts):
        lockstep_rollout(models, env, state)
        for m in models:
            m._update_current_progress_remaining(m.num_timesteps, total)
            m.train()

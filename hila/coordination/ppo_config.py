"""PPO hyperparameters of the coordination paper's runs, for Stable-Baselines3 (see :mod:`hila.coordination.ppo`).

:data:`PAPER_CONSTANTS` are the paper's Table 1. They are exactly the defaults
of GRF's ``gfootball/examples/run_ppo2.py`` (``--lr 0.00008 --ent_coef 0.01
--gamma 0.993 --cliprange 0.27``), so where the paper is silent we take that
script's other defaults and those of the ``ppo2`` it calls
(:data:`GRF_PPO2_DEFAULTS`); :func:`ppo_kwargs_for` turns them into
``stable_baselines3.PPO`` keywords.
"""

from __future__ import annotations

import inspect
from typing import Any, Optional

#: The coordination paper's Table 1.
PAPER_CONSTANTS: dict[str, float] = {"learning_rate": 8e-5, "ent_coef": 0.01, "gamma": 0.993,
                                     "clip_range": 0.27}

#: GRF's run_ppo2.py / baselines ppo2 defaults for what Table 1 leaves out.
GRF_PPO2_DEFAULTS: dict[str, Any] = {
    "n_steps": 128,          # --nsteps 128 (steps per env per update)
    "n_epochs": 4,           # --noptepochs 4
    "n_minibatches": 8,      # --nminibatches 8 -> batch_size = n_steps * n_envs / 8
    "gae_lambda": 0.95,      # ppo2 lam
    "vf_coef": 0.5,          # ppo2 vf_coef
    "max_grad_norm": 0.5,    # ppo2 max_grad_norm (run_ppo2 --grad_clip absent: the default)
    "clip_range_vf": 0.27,   # ppo2 (and Stable Baselines' PPO2) clip the value with cliprange
}
#: GRF's run_ppo2.py --num_envs.
GRF_NUM_ENVS = 8

#: Keywords of ``ppo_kwargs`` that :func:`ppo_kwargs_for` sets itself.
RESERVED = ("policy", "env", "seed", "device", "verbose", "_init_setup_model", "tensorboard_log")


def policy_name(obs: str) -> str:
    """SB3 policy for an observation: ``CnnPolicy`` for ``minimap``, ``MlpPolicy`` for vectors."""
    return "CnnPolicy" if obs == "minimap" else "MlpPolicy"


def ppo_kwargs_for(n_sb3_envs: int, ppo_kwargs: Optional[dict[str, Any]] = None) -> dict[str, Any]:
    """``stable_baselines3.PPO`` keywords: Table 1, then GRF's defaults, then ``ppo_kwargs``.

    Parameters
    ----------
    n_sb3_envs : int
        Envs the model collects from per step (B, or B * N for parameter sharing);
        the default ``batch_size`` is ``n_steps * n_sb3_envs // 8`` (GRF's 8 minibatches).
    ppo_kwargs : dict, optional
        Overrides: any ``PPO`` keyword except :data:`RESERVED`, plus ``n_minibatches``.

    Returns
    -------
    dict
        Keywords for ``PPO(policy, env, seed=..., device="cpu", **kwargs)``.
    """
    from stable_baselines3 import PPO

    if not isinstance(ppo_kwargs, (dict, type(None))):
        raise TypeError(f"ppo_kwargs must be a dict or None, got {type(ppo_kwargs).__name__}")
    extra = dict(ppo_kwargs or {})
    bad = sorted(set(extra) & set(RESERVED))
    if bad:
        raise TypeError(f"ppo_kwargs may not set {bad}: train_ppo chooses the policy from obs, builds "
                        f"the env, seeds from seed and runs on the CPU")
    allowed = set(inspect.signature(PPO.__init__).parameters) - {"self", *RESERVED} | {"n_minibatches"}
    unknown = sorted(set(extra) - allowed)
    if unknown:
        raise KeyError(f"unknown ppo_kwargs {unknown}; allowed: {sorted(allowed)}")
    kw = {**PAPER_CONSTANTS, **GRF_PPO2_DEFAULTS, **extra}
    n_minibatches = kw.pop("n_minibatches")
    if "batch_size" not in extra:
        rollout = int(kw["n_steps"]) * int(n_sb3_envs)
        if isinstance(n_minibatches, bool) or not isinstance(n_minibatches, int) or n_minibatches < 1:
            raise ValueError(f"n_minibatches must be an integer >= 1, got {n_minibatches!r}")
        kw["batch_size"] = max(2, rollout // n_minibatches)
    return kw

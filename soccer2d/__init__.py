"""soccer2d: a lightweight, vectorized numpy soccer world (continuous and grid).

>>> import soccer2d
>>> env = soccer2d.make_vec("academy_3_vs_1", num_envs=4, seed=0)
>>> obs, info = env.reset()
>>> obs.shape
(4, 3, 115)

Gymnasium IDs (``soccer2d/Academy3v1-v0``, ...) are registered on import when
gymnasium is installed; :func:`parallel_env` needs pettingzoo. The grid game
of Littman (1994) is :mod:`soccer2d.grid`.
"""

from typing import Any

from . import grid
from .config import PhysicsConfig, PitchConfig, make_config
from .env import VecEnv, make_vec
from .scenarios import SCENARIOS, Scenario, get_scenario

__version__ = "0.1.0"

try:  # Gymnasium is an optional extra.
    from .registration import register_envs as _register_envs
    _register_envs()
except ImportError:  # pragma: no cover - only without gymnasium
    pass


def parallel_env(scenario: str = "academy_3_vs_1", **config: Any):
    """A PettingZoo ``ParallelEnv``, one agent per controlled player (needs pettingzoo)."""
    from .pettingzoo_env import parallel_env as _parallel_env
    return _parallel_env(scenario, **config)


__all__ = ["VecEnv", "make_vec", "parallel_env", "grid", "SCENARIOS", "Scenario", "get_scenario",
           "PitchConfig", "PhysicsConfig", "make_config", "__version__"]

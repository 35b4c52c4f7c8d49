"""Hostile input at soccer2d's public API (issue 7): actions, configurations, mode names, seeds.

Every test draws hostile inputs with hypothesis, decides with its own oracle
(written from the documented contract) whether the input is valid, and checks
the only allowed outcomes: a valid input gives a correct step (finite state,
the action applied as given), an invalid one raises ValueError / TypeError /
KeyError naming what is allowed (:mod:`hostile_strategies`). An invalid input
that is accepted is a silent clip and fails; so does a hang (alarm guard).

The ``*_slow`` variants run the same properties with ten times the examples
(``pytest -m slow``).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import soccer2d
from soccer2d.actions import commands, grf
from soccer2d.config import (MAX_MAGNITUDE, MAX_STEPS, MIN_MAGNITUDE, PhysicsConfig, PitchConfig,
                             config_keys)
from soccer2d.controls import FIELDS, Controls
from soccer2d.env import ACTION_MODES, REWARD_MODES
from soccer2d.grid import GridSoccer
from soccer2d.gym_env import Soccer2DEnv, simple_bounds
from soccer2d.observations import OBS_NAMES

from hostile_strategies import (
    fast,
    slow,
    alarm_guard,  # noqa: F401 - a fixture, used by name
    check_outcome,
    count,
    hostile_arrays,
    in_range,
    is_integral_array,
    plain_scalars,
    counts_reporter,
)

pytestmark = pytest.mark.usefixtures("alarm_guard")


_print_counts = counts_reporter("soccer2d.")


B, N = 2, 3  # academy_3_vs_1 with its three attackers controlled
ENVS: dict[str, soccer2d.VecEnv] = {}


def vec(mode: str) -> soccer2d.VecEnv:
    """One shared batch per action mode (built once: construction is not what is tested here)."""
    if mode not in ENVS:
        ENVS[mode] = soccer2d.make_vec("academy_3_vs_1", B, seed=0, action_mode=mode)
        ENVS[mode].reset()
    return ENVS[mode]


def as_array(a):
    """The array numpy makes of ``a`` (None for a ragged sequence): the oracle's view of it."""
    try:
        return np.asarray(a)
    except ValueError:
        return None


def assert_world_finite(env: soccer2d.VecEnv, obs: np.ndarray, rewards: np.ndarray) -> None:
    for name, arr in env.state.arrays().items():
        if arr.dtype.kind == "f":
            assert np.isfinite(arr).all(), f"state.{name} is not finite"
    assert np.isfinite(obs).all() and np.isfinite(rewards).all()


# --- GRF actions ---------------------------------------------------------------------------

def _grf_property(action) -> None:
    count("soccer2d.grf_actions")
    env = vec("grf")
    arr = as_array(action)
    valid = (arr is not None and arr.shape == (B, N) and is_integral_array(arr)
             and in_range(arr, 0, grf.N_ACTIONS))
    res = check_outcome(lambda: env.step(action), valid, f"GRF action {action!r}",
                        names=("GRF",))
    if valid:
        obs, rewards, *_ , info = res
        assert_world_finite(env, obs, rewards)
        a = arr.astype(np.int64)
        # The action was applied as given: a direction action sets the sticky direction.
        is_dir = (a >= 1) & (a <= 8) & ~info["done"][:, None]
        got = env.state.sticky_dir[:, env.controlled][is_dir]
        np.testing.assert_array_equal(got, grf.DIRECTIONS[a[is_dir]])


GRF_ACTIONS = hostile_arrays((B, N), 0, grf.N_ACTIONS - 1)


@fast(250)
@given(GRF_ACTIONS)
@example(np.full((B, N), 1e300))                       # once cast to int64 before the range check
@example(np.full((B, N), 2**64 - 1, dtype=np.uint64))
@example([[0, 1], [0, 1, 2]])                          # ragged: numpy's message said nothing allowed
def test_grf_actions(action):
    _grf_property(action)


@pytest.mark.slow
@slow(250)
@given(GRF_ACTIONS)
def test_grf_actions_slow(action):
    _grf_property(action)


# --- skill actions -------------------------------------------------------------------------

def _skills_property(action) -> None:
    count("soccer2d.skill_actions")
    env = vec("skills")
    arr = as_array(action)
    n = env.n_actions[None, :]
    valid = (arr is not None and arr.shape == (B, N) and arr.dtype.kind in "iu"
             and in_range(arr, 0, n))
    res = check_outcome(lambda: env.step(action), valid, f"skill action {action!r}",
                        names=("skill",))
    if valid:
        obs, rewards, *_ = res
        assert_world_finite(env, obs, rewards)


SKILL_ACTIONS = hostile_arrays((B, N), 0, 15)


@fast(120)
@given(SKILL_ACTIONS)
def test_skill_actions(action):
    _skills_property(action)


@pytest.mark.slow
@slow(120)
@given(SKILL_ACTIONS)
def test_skill_actions_slow(action):
    _skills_property(action)


# --- basic commands ------------------------------------------------------------------------

ARG_RANGES = {  # the table of soccer2d.actions.commands, re-typed from its docstring
    0: ((0, 0), (0, 0)), 1: ((-100, 100), (-180, 180)), 2: ((-180, 180), (0, 0)),
    3: ((0, 100), (-180, 180)), 4: ((0, 0), (0, 0)), 6: ((0, 0), (0, 0)),
}


def commands_valid(arr, step: np.ndarray, L: float, W: float) -> bool:
    if arr is None or arr.shape != (B, N, 3) or arr.dtype.kind not in "iuf":
        return False
    a = arr.astype(np.float64)
    if not np.isfinite(a).all():
        return False
    for b in range(B):
        for n in range(N):
            code, x1, x2 = a[b, n]
            if code != int(code) or not 0 <= code <= 6:
                return False
            if code == 5:
                if abs(x1) > L or abs(x2) > W or step[b] != 0:
                    return False
                continue
            (lo1, hi1), (lo2, hi2) = ARG_RANGES[int(code)]
            if not (lo1 <= x1 <= hi1 and lo2 <= x2 <= hi2):
                return False
    return True


@st.composite
def command_actions(draw):
    """Mostly structured commands (a code and two arguments near their ranges), else anything."""
    if draw(st.integers(0, 3)) == 0:
        return draw(hostile_arrays((B, N, 3), -200, 200))
    codes = draw(hnp.arrays(np.float64, (B, N),
                            elements=st.one_of(st.integers(0, 6).map(float),
                                               st.sampled_from([-1.0, 7.0, 2.5, np.nan]))))
    args = draw(hnp.arrays(np.float64, (B, N, 2), elements=st.one_of(
        st.sampled_from([0.0, 0.0, 100.0, -100.0, 180.0, -180.0, 52.5, 34.0, 100.5, -180.5]),
        st.floats(-60, 60), st.floats(allow_nan=True, allow_infinity=True))))
    a = np.concatenate([codes[..., None], args], axis=-1)
    dtype = draw(st.sampled_from([np.float64, np.float32, np.int64]))
    if dtype is np.int64:
        if not np.isfinite(a).all() or np.abs(a).max() >= 2.0**62:
            return a
        a = np.round(a)
    with np.errstate(over="ignore"):  # float32 may overflow to inf: that is hostile too
        return a.astype(dtype)


def _commands_property(action, pre_steps: int) -> None:
    count("soccer2d.command_actions")
    env = vec("commands")
    env.reset(seed=0)
    for _ in range(pre_steps):
        env.step(np.zeros((B, N, 3)))
    step_before = env.state.step.copy()
    arr = as_array(action)
    valid = commands_valid(arr, step_before, env.pitch.half_length, env.pitch.half_width)
    res = check_outcome(lambda: env.step(action), valid, f"commands {action!r}",
                        names=("command", "move", "dash", "turn", "kick"))
    if valid:
        obs, rewards, *_, info = res
        assert_world_finite(env, obs, rewards)
        a = arr.astype(np.float64)
        for b, n in zip(*np.nonzero(a[..., 0] == commands.MOVE)):
            if not info["done"][b]:   # move(x, y) puts the player exactly there
                p = env.controlled[n]
                np.testing.assert_allclose(env.state.pos[b, p], a[b, n, 1:], atol=1e-9)


@fast(200)
@given(command_actions(), st.integers(0, 1))
def test_command_actions(action, pre_steps):
    _commands_property(action, pre_steps)


@pytest.mark.slow
@slow(200)
@given(command_actions(), st.integers(0, 1))
def test_command_actions_slow(action, pre_steps):
    _commands_property(action, pre_steps)


# --- low-level Controls --------------------------------------------------------------------

CORRUPTIONS = ("none", "wrong_shape", "int_dtype", "float_for_bool", "nan", "inf", "list",
               "move_norm", "face_not_unit", "kick_too_fast", "not_controls")


def _controls_property(field: str, corruption: str, scale: float) -> None:
    count("soccer2d.controls")
    env = vec("controls")
    c = Controls.idle(B, N)
    vec_field = field in ("move", "face", "kick_vel")
    valid = True
    action: object = c
    if corruption == "wrong_shape":
        setattr(c, field, np.zeros((B, N + 1) + ((2,) if vec_field else ()),
                                   dtype=getattr(c, field).dtype))
        valid = False
    elif corruption == "int_dtype":
        setattr(c, field, getattr(c, field).astype(np.int64))
        valid = False
    elif corruption == "float_for_bool" and not vec_field:
        setattr(c, field, getattr(c, field).astype(np.float64))
        valid = False
    elif corruption in ("nan", "inf") and vec_field:
        getattr(c, field)[0, 0, 0] = np.nan if corruption == "nan" else np.inf
        valid = False
    elif corruption == "list":
        setattr(c, field, getattr(c, field).tolist())
        valid = False
    elif corruption == "move_norm":
        c.move[1, 2] = [scale, 0.0]              # norm <= 1 is allowed
        valid = scale <= 1.0 + 1e-9          # (the documented tolerance of float rounding)
    elif corruption == "face_not_unit":
        c.face[0, 1] = [scale, 0.0]              # a unit vector or zero
        valid = scale == 0.0 or abs(scale - 1.0) <= 1e-6
    elif corruption == "kick_too_fast":
        speed = scale * env.physics.max_kick_speed
        c.kick[0, 0] = True
        c.kick_vel[0, 0] = [speed, 0.0]
        valid = speed <= env.physics.max_kick_speed + 1e-9
    elif corruption == "not_controls":
        action = {name: getattr(c, name) for name in FIELDS}
        valid = False
    res = check_outcome(lambda: env.step(action), valid,
                        f"Controls with {field} {corruption} (scale {scale})",
                        names=("Controls", field))
    if valid:
        obs, rewards, *_ = res
        assert_world_finite(env, obs, rewards)


@fast(150)
@example("face", "face_not_unit", 2.2250738585e-313)   # a subnormal face passed as "zero"
@given(st.sampled_from(FIELDS), st.sampled_from(CORRUPTIONS),
       st.one_of(st.sampled_from([0.0, 0.5, 1.0, 1.0 + 1e-12, 1.0 + 1e-3, 2.0, 1e6]),
                 st.floats(0.0, 3.0)))
def test_controls(field, corruption, scale):
    _controls_property(field, corruption, scale)


# --- configuration: make_config / make_vec keys ------------------------------------------------

PROBS = {"intercept_prob", "tackle_prob", "sliding_prob", "catch_prob", "dribble_tackle_factor",
         "landing_factor", "player_decay", "ball_decay", "ball_air_decay", "tackle_duel_min",
         "carry_speed_factor", "parry_factor"}
INTS = {"sliding_stun_steps", "kick_cooldown_steps"}
NON_NEGATIVE = {"kick_noise_deg", "loft_steps_per_mps", "ball_stop_speed", "sprint_tackle_factor"}
BOOLS = {"noise", "back_pass_catch", "grf_controls", "touch_to_collect"}
DEFAULTS = {**PitchConfig().__dict__, **PhysicsConfig().__dict__}


def _is_real(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def config_value_valid(key: str, v) -> bool:
    """The documented range of one configuration key (see soccer2d.config)."""
    if key in BOOLS:
        return isinstance(v, bool)
    if key in INTS:
        return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) \
            and 0 <= v <= MAX_STEPS
    if not _is_real(v) or not math.isfinite(v):
        return False
    if key in PROBS:
        return 0.0 <= v <= 1.0
    if key in NON_NEGATIVE:
        return 0.0 <= v <= MAX_MAGNITUDE
    return MIN_MAGNITUDE <= v <= MAX_MAGNITUDE


def config_valid(kw: dict) -> bool:
    keys = set(config_keys())
    if any(k not in keys for k in kw):
        return False
    if not all(config_value_valid(k, v) for k, v in kw.items()):
        return False
    c = {**DEFAULTS, **kw}
    return (c["goal_width"] < c["width"] and c["penalty_width"] < c["width"]
            and c["penalty_depth"] < c["length"] / 2 and c["top_speed"] <= c["sprint_top_speed"])


def config_values(key: str) -> st.SearchStrategy:
    default = DEFAULTS.get(key, 1.0)
    if isinstance(default, bool):
        valid = st.booleans()
    elif key in INTS:
        valid = st.one_of(st.integers(0, 20), st.just(MAX_STEPS), st.just(MAX_STEPS + 1))
    elif key in PROBS:
        valid = st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1.0 + 1e-9, -1e-9]))
    else:
        valid = st.one_of(st.floats(default * 0.5, default * 1.5),
                          st.sampled_from([MAX_MAGNITUDE, MAX_MAGNITUDE * 1.0001, MIN_MAGNITUDE,
                                           MIN_MAGNITUDE * 0.999, 5e-324, 0.0,
                                           1e300, np.float64(default), np.int64(max(1, int(default)))]))
    return st.one_of(valid, valid, plain_scalars())


UNKNOWN_KEYS = ["foo", "Length", "dt ", "n_forward", "max_kick", "seed_", ""]  # "n_forwards" is goalie_drill's own parameter


@st.composite
def config_kwargs(draw):
    keys = draw(st.lists(st.sampled_from(config_keys() + UNKNOWN_KEYS), min_size=1, max_size=3,
                         unique=True))
    return {k: draw(config_values(k)) for k in keys}


def _config_property(kw: dict, scenario: str) -> None:
    count("soccer2d.config")
    valid = config_valid(kw)
    check_outcome(lambda: soccer2d.make_config(**kw), valid, f"make_config({kw!r})",
                  names=tuple(kw))
    env = check_outcome(lambda: soccer2d.make_vec(scenario, 2, seed=1, **kw), valid,
                        f"make_vec({scenario!r}, **{kw!r})", names=tuple(kw))
    if not valid:
        return
    # No silent coercion: every key reads back as given.
    for k, v in kw.items():
        got = getattr(env.pitch, k) if k in PitchConfig.__dataclass_fields__ else getattr(env.physics, k)
        assert got == v, f"{k}: gave {v!r}, the env uses {got!r}"
    obs, _ = env.reset()
    rng = np.random.default_rng(0)
    hi = simple_bounds(env)
    for _ in range(4):
        obs, rewards, *_ = env.step(rng.integers(0, grf.N_ACTIONS, (2, env.n_agents)))
        assert_world_finite(env, obs, rewards)
        assert np.all(np.abs(obs) <= hi), "an observation left its bounds"


@fast(150)
@given(config_kwargs(), st.sampled_from(["academy_3_vs_1", "full_match", "goalie_drill"]))
@example({"length": 1e308}, "academy_3_vs_1")          # was accepted: NaN positions
@example({"max_kick_speed": 1e300}, "full_match")      # was accepted: NaN ball
@example({"kick_cooldown_steps": 10**20}, "academy_3_vs_1")  # int64 overflow: negative cooldown
@example({"dt": 5e-324}, "full_match")                 # ZeroDivisionError / NaN
@example({"length": np.int64(100)}, "academy_3_vs_1")  # a numpy int was refused
@example({"kick_noise_deg": True}, "academy_3_vs_1")   # a bool was taken for 1
@example({"dt": 6}, "passing_drill")   # a ball dribbled over the line, then kicked, stayed in
def test_config(kw, scenario):
    _config_property(kw, scenario)


@pytest.mark.slow
@slow(150)
@given(config_kwargs(), st.sampled_from(["academy_3_vs_1", "full_match", "goalie_drill",
                                         "passing_drill", "academy_1_vs_1"]))
@example({"dt": 6}, "passing_drill")  # a ball dribbled over the line, then kicked, stayed in
def test_config_slow(kw, scenario):
    _config_property(kw, scenario)


# --- make_vec arguments: num_envs, seed, time_limit, controlled, flags, mode names -----------

def _mangled_names(names):
    return st.one_of(st.sampled_from(list(names)), st.sampled_from(list(names)).map(str.upper),
                     st.sampled_from(list(names)).map(lambda s: s + " "),
                     st.sampled_from([None, 1, ["simple"], ("grf",), np.array(["raw", "simple"]),
                                      np.str_("simple"), b"grf", ""]))


ARGUMENTS = {
    "num_envs": st.one_of(st.integers(-3, 6), st.sampled_from([0, 1.0, 2.5, True, "2", None,
                                                               np.int64(3), np.float64(2.0), -(2**63)])),
    "seed": st.one_of(st.integers(-3, 2**70), plain_scalars()),
    "time_limit": st.one_of(st.integers(-2, 50), plain_scalars()),
    "controlled": st.one_of(st.lists(st.integers(-2, 6), max_size=4).map(tuple),
                            st.sampled_from([(), (0, 0), (True,), (1.0,), "01", 5, None, [0, 1],
                                             np.array([0, 2]), (np.int64(1),), ((0,),)])),
    "academy_rule": st.one_of(st.booleans(), plain_scalars()),
    "autoreset": st.one_of(st.booleans(), plain_scalars()),
    "action_mode": _mangled_names(ACTION_MODES),
    "obs": _mangled_names(OBS_NAMES),
    "rewards": _mangled_names(REWARD_MODES),
}
P = 5  # players of academy_3_vs_1


def argument_valid(name: str, v) -> bool:
    def is_int(x):
        return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))
    if name == "num_envs":
        return is_int(v) and v >= 1
    if name == "seed":
        return v is None or (is_int(v) and v >= 0)
    if name == "time_limit":  # the step counters are int64: at most 2**62
        return v is None or (is_int(v) and 1 <= v <= 2**62)
    if name == "controlled":
        if v is None:
            return True
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            return False
        items = list(v)
        return all(is_int(c) and 0 <= c < P for c in items) and len(set(map(int, items))) == len(items) \
            if all(is_int(c) for c in items) else False
    if name in ("academy_rule", "autoreset"):
        return isinstance(v, (bool, np.bool_))
    allowed = {"action_mode": ACTION_MODES, "obs": OBS_NAMES, "rewards": REWARD_MODES}[name]
    return isinstance(v, str) and v in allowed


def _valid_actions(env: soccer2d.VecEnv):
    if env.action_mode == "commands":
        return np.zeros((env.num_envs, env.n_agents, 3))
    if env.action_mode == "controls":
        return Controls.idle(env.num_envs, env.n_agents)
    return np.zeros((env.num_envs, env.n_agents), dtype=np.int64)


def _argument_property(name: str, value) -> None:
    count("soccer2d.make_vec_arguments")
    if name == "num_envs" and isinstance(value, (int, np.integer)) and value > 64:
        return  # bounded by memory, not by validation: not tried
    kw = {"num_envs": 2, name: value} if name != "num_envs" else {"num_envs": value}
    valid = argument_valid(name, value)
    env = check_outcome(lambda: soccer2d.make_vec("academy_3_vs_1", **kw), valid,
                        f"make_vec({name}={value!r})", names=(name,))
    if not valid:
        return
    if name == "num_envs":
        assert env.num_envs == value
    if name == "time_limit" and value is not None:
        assert env.time_limit == value
    obs, _ = env.reset()
    obs, rewards, *_ = env.step(_valid_actions(env))
    assert np.isfinite(np.asarray(obs, dtype=np.float64)).all() and np.isfinite(rewards).all()


@fast(200)
@given(st.sampled_from(sorted(ARGUMENTS)).flatmap(lambda k: st.tuples(st.just(k), ARGUMENTS[k])))
@example(("time_limit", True))
@example(("time_limit", np.uint64(2**64 - 1)))          # OverflowError in step
@example(("controlled", 5))                             # "'int' object is not iterable"
@example(("controlled", (True,)))
@example(("autoreset", "no"))                           # bool("no") is True
@example(("obs", np.array(["raw", "simple"])))          # "truth value ... is ambiguous"
@example(("seed", -1))                                  # accepted until the first reset
def test_make_vec_arguments(arg):
    _argument_property(*arg)


@pytest.mark.slow
@slow(200)
@given(st.sampled_from(sorted(ARGUMENTS)).flatmap(lambda k: st.tuples(st.just(k), ARGUMENTS[k])))
def test_make_vec_arguments_slow(arg):
    _argument_property(*arg)


SCENARIO_ARGS = [
    ("goalie_drill", "n_forwards", lambda v: isinstance(v, (int, np.integer))
     and not isinstance(v, (bool, np.bool_)) and 1 <= v <= 5),
    ("full_match", "length_steps", lambda v: isinstance(v, (int, np.integer))
     and not isinstance(v, (bool, np.bool_)) and 1 <= v <= 2**62),
    ("dribbling_drill", "n_defenders", lambda v: isinstance(v, (int, np.integer))
     and not isinstance(v, (bool, np.bool_)) and v in (0, 1)),
    ("kicking_drill", "keeper", lambda v: isinstance(v, (bool, np.bool_))),
]


@fast(120)
@given(st.one_of(st.sampled_from(sorted(soccer2d.SCENARIOS)), st.text(max_size=12),
                 plain_scalars()),
       st.sampled_from(range(len(SCENARIO_ARGS))), st.one_of(st.integers(-2, 7), plain_scalars()))
def test_scenario_names_and_parameters(name, which, value):
    count("soccer2d.scenarios")
    valid = isinstance(name, str) and name in soccer2d.SCENARIOS
    check_outcome(lambda: soccer2d.make_vec(name, 1), valid, f"scenario {name!r}",
                  names=("scenario",))
    scen, param, ok = SCENARIO_ARGS[which]
    env = check_outcome(lambda: soccer2d.make_vec(scen, 1, seed=0, **{param: value}), ok(value),
                        f"{scen}({param}={value!r})", names=(param,))
    if ok(value):
        env.reset()
        obs, rewards, *_ = env.step(np.zeros((1, env.n_agents), dtype=np.int64))
        assert_world_finite(env, obs, rewards)


@fast(80)
@given(st.one_of(st.integers(-3, 2**64), plain_scalars()))
@example(np.int64(3))                                   # gymnasium.error.Error from Soccer2DEnv
@example(False)                                         # GridSoccer took it as a seed
def test_reset_seeds(seed):
    count("soccer2d.reset_seeds")
    valid = seed is None or (isinstance(seed, (int, np.integer))
                             and not isinstance(seed, (bool, np.bool_)) and seed >= 0)
    env = vec("grf")
    check_outcome(lambda: env.reset(seed=seed), valid, f"reset(seed={seed!r})", names=("seed",))
    gym = Soccer2DEnv("academy_1_vs_1")
    check_outcome(lambda: gym.reset(seed=seed), valid, f"gym reset(seed={seed!r})", names=("seed",))
    pz = soccer2d.parallel_env("academy_1_vs_1")
    check_outcome(lambda: pz.reset(seed=seed), valid, f"parallel reset(seed={seed!r})",
                  names=("seed",))
    grid = GridSoccer(2)
    check_outcome(lambda: grid.reset(seed=seed), valid, f"GridSoccer.reset(seed={seed!r})",
                  names=("seed",))


# --- Gymnasium, PettingZoo and the grid game -----------------------------------------------

GYM: dict[tuple[str, int], Soccer2DEnv] = {}


def gym_env(mode: str, n_agents: int) -> Soccer2DEnv:
    key = (mode, n_agents)
    if key not in GYM:
        ctrl = (1,) if n_agents == 1 else (0, 1, 2)
        GYM[key] = Soccer2DEnv("academy_3_vs_1", action_mode=mode, controlled=ctrl)
        GYM[key].reset(seed=0)
    return GYM[key]


def discrete_valid(arr, shape, n) -> bool:
    return (arr is not None and arr.shape == shape and arr.dtype.kind != "b"
            and is_integral_array(arr) and in_range(arr, 0, n))


def box_valid(arr, shape) -> bool:
    if arr is None or arr.shape != shape or arr.dtype.kind not in "iuf":
        return False
    a = arr.astype(np.float64)
    return bool(np.isfinite(a).all() and np.all(np.abs(a) <= 1.0))


@st.composite
def gym_case(draw):
    mode = draw(st.sampled_from(["grf", "skills", "commands"]))
    n = draw(st.sampled_from([1, 3]))
    shape = ((n,) if n > 1 else ()) + ((3,) if mode == "commands" else ())
    hi = {"grf": 18, "skills": 15, "commands": 1}[mode]
    lo = -1 if mode == "commands" else 0
    if shape:
        action = draw(hostile_arrays(shape, lo, hi))
    else:
        action = draw(st.one_of(st.integers(lo - 2, hi + 2), plain_scalars(),
                                hostile_arrays((1,), lo, hi), st.integers(0, hi).map(np.int64)))
    return mode, n, action


def _gym_property(case) -> None:
    count("soccer2d.gym_actions")
    mode, n_agents, action = case
    env = gym_env(mode, n_agents)
    arr = as_array(action)
    shape = ((n_agents,) if n_agents > 1 else ()) + ((3,) if mode == "commands" else ())
    if mode == "commands":
        valid = box_valid(arr, shape)
    else:
        n = env.vec.n_actions if mode == "skills" else grf.N_ACTIONS
        n = np.broadcast_to(n, (n_agents,)) if n_agents > 1 else np.asarray(n).reshape(-1)[0]
        valid = discrete_valid(arr, shape, n)
    res = check_outcome(lambda: env.step(action), valid, f"gym {mode} action {action!r}",
                        names=("action",))
    if valid:
        obs, reward, terminated, truncated, _ = res
        assert np.isfinite(obs).all() and math.isfinite(reward)
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            env.reset()


@fast(200)
@given(gym_case())
def test_gym_actions(case):
    _gym_property(case)


@pytest.mark.slow
@slow(200)
@given(gym_case())
def test_gym_actions_slow(case):
    _gym_property(case)


PZ: dict[str, object] = {}


@fast(120)
@given(st.sampled_from(["grf", "commands"]), st.data())
def test_parallel_env_actions(mode, data):
    count("soccer2d.parallel_env_actions")
    if mode not in PZ:
        PZ[mode] = soccer2d.parallel_env("academy_3_vs_1", action_mode=mode)
        PZ[mode].reset(seed=0)
    env = PZ[mode]
    if not env.agents:
        env.reset()
    agents = list(env.agents)
    shape = (3,) if mode == "commands" else ()
    hi = 1 if mode == "commands" else 18
    lo = -1 if mode == "commands" else 0
    keys = data.draw(st.one_of(st.just(agents), st.lists(st.sampled_from(agents + ["left_9", 0]),
                                                         max_size=4, unique=True)))
    actions = {k: data.draw(hostile_arrays(shape, lo, hi) if shape else
                            st.one_of(st.integers(-2, 21), plain_scalars())) for k in keys}
    if data.draw(st.integers(0, 9)) == 0:
        actions = data.draw(st.sampled_from([list(actions.values()), None, "left_0"]))
    if isinstance(actions, dict) and sorted(map(str, actions)) == sorted(agents):
        per = [as_array(actions[a]) for a in agents]
        valid = all(box_valid(x, shape) if mode == "commands" else discrete_valid(x, (), 19)
                    for x in per)
    else:
        valid = False
    res = check_outcome(lambda: env.step(actions), valid, f"parallel actions {actions!r}",
                        names=("action", "agent"))
    if valid:
        obs, rewards, *_ = res
        assert all(np.isfinite(o).all() for o in obs.values())
        assert all(math.isfinite(r) for r in rewards.values())


GRID = {}


@fast(150)
@given(hostile_arrays((2, 2), 0, 4))
def test_grid_actions(action):
    count("soccer2d.grid_actions")
    if "env" not in GRID:
        GRID["env"] = GridSoccer(2)
        GRID["env"].reset(seed=0)
    env = GRID["env"]
    arr = as_array(action)
    valid = arr is not None and arr.shape == (2, 2) and arr.dtype.kind in "iu" and in_range(arr, 0, 5)
    res = check_outcome(lambda: env.step(action), valid, f"grid actions {action!r}",
                        names=("actions",))
    if valid:
        states, rewards, *_ = res
        assert np.all((0 <= states) & (states < env.n_states)) and np.isfinite(rewards).all()


# --- the soak script, in miniature -------------------------------------------------------------

def test_soak_smoke_run_passes_its_checks():
    """``benchmarks/soak.py --steps 20000``: every check ran on every env-step and found nothing."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = subprocess.run([sys.executable, os.path.join(root, "benchmarks", "soak.py"),
                          "--steps", "20000", "--chunk", "10"],
                         capture_output=True, text=True, timeout=300, cwd=root)
    summary = json.loads(out.stdout)
    assert out.returncode == 0, summary["violation_examples"]
    assert summary["ok"] and summary["violations"] == 0 and summary["memory_ok"]
    assert summary["total_env_steps"] >= 20000
    assert set(summary["scenarios"]) == {"full_match", "academy_1_vs_1", "academy_2_vs_1",
                                         "academy_3_vs_1", "goalie_drill", "passing_drill"}
    for name, sc in summary["scenarios"].items():
        assert sc["env_steps"] >= 20000 // 6, name
        for check in ("finite", "ball_in_world", "obs_bounds", "score_equals_goals",
                      "score_equals_goal_rewards"):
            assert sc["checked"][check] == sc["env_steps"], (name, check)
    # The drills really ran episodes (and the goals were checked against the scores).
    assert sum(sc["episodes"] for sc in summary["scenarios"].values()) > 0
    assert sum(sc["goals"] for sc in summary["scenarios"].values()) > 0
    rss = summary["rss_mib"]
    assert rss["start"] > 0 and rss["peak"] >= rss["end"] > 0

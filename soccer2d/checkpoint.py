"""Checkpoint files: one atomic ``.npz`` writer and a validating reader, plus env state.

Every checkpoint of this project (soccer2d envs, hila learners and HILA cycles,
the skill library of :mod:`hila.layers`) is written by :func:`atomic_savez` and
read by :func:`read_npz`; ``hila`` builds on this module (``soccer2d`` never
imports ``hila``). The full description is in ``docs/checkpoints.md``.

Writing (:func:`atomic_savez`)
------------------------------
Through :func:`soccer2d.atomic.atomic_open`: the arrays go to a temporary file in
the destination's directory, which is flushed and ``fsync``'ed, renamed over the
destination with ``os.replace`` (atomic on POSIX and Windows), and the directory
is ``fsync``'ed so the rename itself survives a power cut. A process killed at
any moment leaves either the old file or the new one, never a partial file (at
worst a stray ``.<name>.*.tmp`` next to it, which no reader looks at). The new
file keeps the mode of the one it replaces. Names with NUL are refused, and the
written zip directory is read back before the rename, so a file that could not
be loaded never replaces a good one.

Reading (:func:`read_npz`)
--------------------------
``np.load(..., allow_pickle=False)``: an object array (which would need
pickle) is refused with a ``ValueError``, never unpickled. A file that is not
a readable zip of ``.npy`` entries (truncated, corrupted, not an npz) raises a
``ValueError`` naming the file.

The checkpoint format (:func:`save` / :func:`load`)
----------------------------------------------------
An ``.npz`` whose entry ``__header__`` is a 0-d unicode array holding JSON::

    {"format": "<name>", "version": <int>,
     "arrays": {"<entry>": {"shape": [...], "dtype": "<numpy dtype str>"}, ...},
     "meta": {...JSON-able scalars: counters, rng states, configuration...}}

and one entry per array listed in ``"arrays"`` (and no other). :func:`load`
checks the format name, the version, that every listed array is present with
the listed shape and dtype, that no unlisted entry is present, and (when the
caller says what it expects) the shapes and dtypes it expects. Every mismatch
raises ``ValueError`` with what was expected and what was found.

Env state (:func:`env_state` / :func:`set_env_state`, :func:`save_env` / :func:`load_env`)
-------------------------------------------------------------------------------------------
A :class:`~soccer2d.env.VecEnv` is fully described by its construction
arguments plus:

==================  ========================  ==========================================
entry               shape / type              meaning
==================  ========================  ==========================================
``state.<field>``   see :mod:`soccer2d.state` every field of the WorldState, including
                                              the per-env random ``keys`` and ``counters``
``claimed``         int64 (B, 2)              checkpoints claimed (checkpoint rewards)
``done``            bool (B,)                 envs ended with autoreset off
``stack``           uint8 (B, N, H, W, 16)    minimap frame stack (only if it exists)
meta ``reset_seed``  int or null              seed the next ``reset()`` will use
meta ``needs_reset`` bool                     ``step`` refuses until ``reset()``
meta ``config``     dict                      scenario, num_envs, players, controlled,
                                              action_mode, obs, rewards, academy_rule,
                                              time_limit, autoreset, and ``pitch``,
                                              ``physics``, ``scenario_spec`` derived from
                                              the config objects (checked on load)
==================  ========================  ==========================================

Loading into an env whose configuration differs raises ``ValueError`` naming the
differing fields; a state no env can be in (an index out of range, NaN, a player
off the world: :func:`soccer2d.state_check.check_world_state`) is refused too. Build the env with the same arguments, then load: the
continued trajectory is the uninterrupted one, byte for byte (tested).
The Gymnasium env (:class:`~soccer2d.gym_env.Soccer2DEnv`) and the PettingZoo
env (:class:`~soccer2d.pettingzoo_env.Soccer2DParallelEnv`) are saved the same
way: their VecEnv's entries, plus meta ``wrapper`` (``"gymnasium"`` /
``"pettingzoo"``) and ``wrapper_state``: ``np_random`` (its bit generator state,
or null before the first reset) and ``np_random_seed`` and ``seeded`` (Gymnasium)
or the live ``agents`` (PettingZoo). A :class:`~soccer2d.grid.GridSoccer` is saved in the
same format with meta ``wrapper`` ``"grid"`` and the entries listed in
:mod:`soccer2d.grid.checkpoint` (its states, deadlines, the random numbers
drawn ahead and its Generator).
"""

from __future__ import annotations

import functools
import json
import os
import struct
import tokenize
import zipfile
import zlib
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any, Mapping, Optional

import numpy as np

from .atomic import atomic_open
from .state import WorldState
from .state_check import check_world_state

__all__ = [
    "HEADER_KEY",
    "ENV_FORMAT",
    "ENV_VERSION",
    "atomic_savez",
    "read_npz",
    "save",
    "load",
    "generator_state",
    "set_generator_state",
    "env_state",
    "set_env_state",
    "check_array",
    "check_config",
    "save_env",
    "load_env",
]

HEADER_KEY = "__header__"
ENV_FORMAT = "soccer2d.vec_env"
#: 2: the WorldState gained ``one_touch``, ``one_touch_steps`` and ``owned_team`` (issue 11).
ENV_VERSION = 2

#: What zipfile / numpy raise on damaged archives (flag bits flipped by corruption give
#: NotImplementedError "compressed patched data" or RuntimeError "encrypted", for example).
_READ_ERRORS = (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError, KeyError,
                UnicodeDecodeError, NotImplementedError, RuntimeError, OverflowError,
                struct.error, MemoryError,
                SyntaxError, tokenize.TokenError)  # a damaged .npy header fails numpy's parser


def _check_entry_name(name: Any) -> str:
    if not isinstance(name, str) or not name:
        raise ValueError(f"array names must be non-empty strings, got {name!r}")
    if "\x00" in name:
        # zipfile cuts a member name at its first NUL: such a file would save "fine" and
        # never load again.
        raise ValueError(f"array names must not contain NUL characters, got {name!r}")
    return name


def _write_npz(fh: Any, arrays: Mapping[str, np.ndarray]) -> None:
    """The ``.npz`` layout of ``np.savez`` (uncompressed zip of ``.npy`` entries).

    Written entry by entry instead of through ``np.savez(fh, **arrays)``, whose keyword
    arguments would take an array named ``file`` or ``allow_pickle`` for themselves.
    """
    with zipfile.ZipFile(fh, mode="w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, arr in arrays.items():
            with zf.open(f"{name}.npy", "w", force_zip64=True) as entry:
                np.lib.format.write_array(entry, arr, allow_pickle=False)


def atomic_savez(path: str | os.PathLike, arrays: Mapping[str, np.ndarray]) -> Path:
    """Write ``arrays`` to the ``.npz`` file ``path`` atomically (see the module docstring).

    Parameters
    ----------
    path : path-like
        Destination; must end in ``.npz``. Its directory is created if needed.
    arrays : mapping str -> numpy.ndarray
        Entries of the file: non-empty names without NUL characters. Object arrays
        are refused (they would need pickle).

    Returns
    -------
    pathlib.Path
        ``path``.

    Notes
    -----
    Before the new file replaces the old one, its zip directory is read back and
    must list exactly the entries written: a file that could not be loaded never
    replaces a good one. The new file keeps the mode of the file it replaces (a
    new one gets ``0o666`` minus the umask), see :mod:`soccer2d.atomic`.
    """
    path = Path(path)
    if path.suffix != ".npz":
        raise ValueError(f"checkpoints are .npz files, got {path.name!r}")
    arrays = {_check_entry_name(k): np.asarray(v) for k, v in arrays.items()}
    for name, arr in arrays.items():
        if arr.dtype.hasobject:
            raise TypeError(f"array {name!r} has dtype object, which needs pickle to store; "
                            "only numeric, bool and string arrays are allowed")
    with atomic_open(path, "wb") as fh:
        _write_npz(fh, arrays)
        fh.seek(0)
        with zipfile.ZipFile(fh) as zf:
            written = [n[:-4] for n in zf.namelist()]
        if sorted(written) != sorted(arrays):
            raise ValueError(f"{path}: the written archive lists {sorted(written)}, not the "
                             f"arrays {sorted(arrays)}; the old file is kept")
    return path


def read_npz(path: str | os.PathLike, what: str = "checkpoint") -> dict[str, np.ndarray]:
    """Every entry of the ``.npz`` file ``path``, read with ``allow_pickle=False``.

    Parameters
    ----------
    path : path-like
    what : str
        What the file should be, for the error message.

    Returns
    -------
    dict str -> numpy.ndarray

    Raises
    ------
    ValueError
        The file is missing, truncated, corrupted, not an npz, or holds an
        object array (refused: it would need pickle).
    """
    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
        if not hasattr(data, "files"):
            raise ValueError("it is a single .npy array, not an .npz archive")
        with data:
            return {k: data[k] for k in data.files}
    except _READ_ERRORS as exc:
        raise ValueError(f"{path} is not a readable {what} (.npz read with allow_pickle=False): "
                         f"{type(exc).__name__}: {exc}") from exc


def _describe(arr: np.ndarray) -> dict[str, Any]:
    return {"shape": list(arr.shape), "dtype": arr.dtype.str}


def save(path: str | os.PathLike, arrays: Mapping[str, np.ndarray], *, format: str,
         version: int, meta: Optional[Mapping[str, Any]] = None) -> Path:
    """Write a checkpoint: ``arrays`` plus a JSON header (see the module docstring).

    Parameters
    ----------
    path : path-like, ``.npz``
    arrays : mapping str -> numpy.ndarray
        Names must not be ``"__header__"``.
    format : str
        Format name, e.g. ``"soccer2d.vec_env"``.
    version : int
        Format version.
    meta : mapping, optional
        JSON-able data (no NaN / infinity).

    Returns
    -------
    pathlib.Path
    """
    if HEADER_KEY in arrays:
        raise ValueError(f"{HEADER_KEY!r} is reserved for the checkpoint header")
    arrays = {str(k): np.asarray(v) for k, v in arrays.items()}
    header = {"format": str(format), "version": int(version),
              "arrays": {k: _describe(v) for k, v in arrays.items()},
              "meta": dict(meta or {})}
    try:
        text = json.dumps(header, allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"checkpoint meta must be JSON-able (no NaN / inf): {exc}") from exc
    return atomic_savez(path, {**arrays, HEADER_KEY: np.array(text)})


def load(path: str | os.PathLike, *, format: str, version: int,
         expected: Optional[Mapping[str, tuple[tuple[int, ...], Any]]] = None,
         ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read and validate a checkpoint written by :func:`save`.

    Parameters
    ----------
    path : path-like
    format : str
        The format name the file must have.
    version : int
        The version the file must have.
    expected : mapping name -> (shape, dtype), optional
        Arrays the caller needs, with their shapes and dtypes.

    Returns
    -------
    (arrays, meta) : dict str -> numpy.ndarray, dict

    Raises
    ------
    ValueError
        Unreadable file, no header, wrong format or version, an array missing,
        unlisted, or of another shape or dtype than the header or ``expected`` says.
    """
    entries = read_npz(path, f"{format} checkpoint")
    if HEADER_KEY not in entries:
        raise ValueError(f"{path} is not a {format} checkpoint: it has no {HEADER_KEY!r} entry "
                         f"(entries: {sorted(entries)})")
    raw = entries.pop(HEADER_KEY)
    if raw.shape != () or raw.dtype.kind != "U":
        raise ValueError(f"{path}: {HEADER_KEY!r} must be a 0-d unicode array of JSON, got "
                         f"{raw.dtype} {raw.shape}")
    try:
        header = json.loads(str(raw[()]))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: the header is not valid JSON: {exc}") from exc
    if not isinstance(header, dict):
        raise ValueError(f"{path}: the header must be a JSON object, got {type(header).__name__}")
    if header.get("format") != format:
        raise ValueError(f"{path}: format must be {format!r}, got {header.get('format')!r}")
    if header.get("version") != version:
        raise ValueError(f"{path}: format version {header.get('version')!r} is not supported "
                         f"(this code reads {format} version {version})")
    listed = header.get("arrays")
    if not isinstance(listed, dict):
        raise ValueError(f"{path}: the header must list the arrays as an object")
    for name, desc in listed.items():
        if name not in entries:
            raise ValueError(f"{path}: array {name!r} is listed in the header but missing "
                             "from the file")
        got = _describe(entries[name])
        if not isinstance(desc, dict):
            raise ValueError(f"{path}: the header must describe array {name!r} as "
                             f"{{'shape', 'dtype'}}, got {desc!r}")
        if got != desc:
            raise ValueError(f"{path}: array {name!r} is {got['dtype']} {got['shape']}, the "
                             f"header says {desc.get('dtype')} {desc.get('shape')}")
    unlisted = sorted(set(entries) - set(listed))
    if unlisted:
        raise ValueError(f"{path}: arrays {unlisted} are not listed in the header")
    for name, (shape, dtype) in (expected or {}).items():
        if name not in entries:
            raise ValueError(f"{path}: expected an array {name!r}; the file has "
                             f"{sorted(entries)}")
        check_array(entries, name, shape, dtype, str(path))
    meta = header.get("meta", {})
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: the header's meta must be a JSON object")
    return entries, meta


# --- numpy Generators -------------------------------------------------------------------

def generator_state(rng: np.random.Generator) -> dict[str, Any]:
    """The JSON-able state of a Generator: ``bit_generator.state`` plus the spawn count.

    ``n_children_spawned`` of the seed sequence cannot be set back, so
    :func:`set_generator_state` checks it instead (a generator that spawned
    children after the checkpoint cannot be rewound).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"expected a numpy.random.Generator, got {type(rng).__name__}")
    seq = getattr(rng.bit_generator, "seed_seq", None)
    return {"bit_generator": rng.bit_generator.state,
            "n_children_spawned": int(getattr(seq, "n_children_spawned", 0))}


def set_generator_state(rng: np.random.Generator, state: Mapping[str, Any],
                        name: str = "rng") -> None:
    """Restore :func:`generator_state` into ``rng`` in place (same bit generator type)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"{name} must be a numpy.random.Generator, got {type(rng).__name__}")
    if not isinstance(state, Mapping) or "bit_generator" not in state:
        raise ValueError(f"{name}: a generator state needs a 'bit_generator' entry, got {state!r}")
    bg = state["bit_generator"]
    kind = type(rng.bit_generator).__name__
    if not isinstance(bg, Mapping) or bg.get("bit_generator") != kind:
        raise ValueError(f"{name}: the saved generator is "
                         f"{bg.get('bit_generator') if isinstance(bg, Mapping) else bg!r}, "
                         f"this one is {kind}")
    seq = getattr(rng.bit_generator, "seed_seq", None)
    spawned = int(getattr(seq, "n_children_spawned", 0))
    saved_spawned = state.get("n_children_spawned", spawned)
    if isinstance(saved_spawned, bool) or not isinstance(saved_spawned, int):
        raise ValueError(f"{name}: n_children_spawned must be an int, got {saved_spawned!r}")
    if saved_spawned != spawned:
        raise ValueError(f"{name}: the saved generator had spawned "
                         f"{state.get('n_children_spawned')} children, this one {spawned}; "
                         "build it the same way (same seed, same spawn calls) before loading")
    try:  # numpy reads every field before it sets any: a refused state changes nothing
        rng.bit_generator.state = dict(bg)
    except (KeyError, TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: the saved {kind} state is malformed "
                         f"({type(exc).__name__}: {exc}); expected the dict of "
                         f"{kind}().state") from None


# --- VecEnv -----------------------------------------------------------------------------

def _describe_value(value: Any, depth: int = 0) -> Any:
    """A JSON-able description of a configuration value, derived from its structure.

    Dataclasses by their fields, sequences and mappings item by item, numbers,
    strings and None as they are; a function by its qualified name plus the
    values it closes over and its defaults (a scenario's ``randomize`` made by
    ``dribbling_drill(start="random")`` differs from none at all, and
    ``goalie_drill(n_forwards=2)``'s from ``n_forwards=3``'s). New fields of a
    config or a scenario are covered without listing them anywhere.
    """
    if depth > 8:
        return f"<{type(value).__name__}>"
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if np.isfinite(v) else repr(v)  # JSON has no NaN / inf
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: _describe_value(getattr(value, f.name), depth + 1) for f in fields(value)}
    if isinstance(value, Mapping):
        return {str(k): _describe_value(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_describe_value(v, depth + 1) for v in value]
    if isinstance(value, np.ndarray):
        return _describe_value(value.tolist(), depth + 1)
    if isinstance(value, functools.partial):
        return {"partial": _describe_value(value.func, depth + 1),
                "args": _describe_value(value.args, depth + 1),
                "keywords": _describe_value(value.keywords, depth + 1)}
    if callable(value):
        out: dict[str, Any] = {"callable": f"{getattr(value, '__module__', '?')}."
                                           f"{getattr(value, '__qualname__', type(value).__name__)}"}
        code, cells = getattr(value, "__code__", None), getattr(value, "__closure__", None)
        if code is not None and cells:
            closure = {}
            for name, cell in zip(code.co_freevars, cells):
                try:
                    closure[name] = _describe_value(cell.cell_contents, depth + 1)
                except ValueError:  # an empty cell
                    closure[name] = None
            out["closure"] = closure
        if getattr(value, "__defaults__", None):
            out["defaults"] = _describe_value(value.__defaults__, depth + 1)
        if getattr(value, "__kwdefaults__", None):
            out["kwdefaults"] = _describe_value(value.__kwdefaults__, depth + 1)
        return out
    return f"<{type(value).__module__}.{type(value).__qualname__}>"


def _env_config(env: Any) -> dict[str, Any]:
    """The construction of a VecEnv, as JSON: its arguments, pitch, physics and scenario.

    ``pitch``, ``physics`` and ``scenario_spec`` are derived from the config
    dataclasses and the (pitch-scaled) :class:`~soccer2d.scenarios.Scenario`
    field by field (:func:`_describe_value`), so a parameter added to them is
    part of the check without being listed here.
    """
    config = {"scenario": env.scenario.name, "num_envs": int(env.num_envs),
              "n_players": int(env.roster.n_players),
              "controlled": [int(c) for c in env.controlled], "action_mode": env.action_mode,
              "obs": env.obs_name, "rewards": env.rewards, "academy_rule": bool(env.academy_rule),
              "time_limit": int(env.time_limit), "autoreset": bool(env.autoreset),
              "pitch": _describe_value(env.pitch), "physics": _describe_value(env.physics),
              "scenario_spec": _describe_value(env.scenario)}
    return json.loads(json.dumps(config))  # as read back from a file (tuples become lists)


def _grid_module(env: Any) -> Any:
    """:mod:`soccer2d.grid.checkpoint` if ``env`` is a grid game, else None."""
    from .grid import GridSoccer
    if not isinstance(env, GridSoccer):
        return None
    from .grid import checkpoint as grid_checkpoint
    return grid_checkpoint


def _wrapper(env: Any) -> tuple[Optional[str], Any]:
    """(``None`` | ``"gymnasium"`` | ``"pettingzoo"``, the VecEnv inside)."""
    from .env import VecEnv
    if isinstance(env, VecEnv):
        return None, env
    from .gym_env import Soccer2DEnv
    from .pettingzoo_env import Soccer2DParallelEnv
    if isinstance(env, Soccer2DEnv):
        return "gymnasium", env.vec
    if isinstance(env, Soccer2DParallelEnv):
        return "pettingzoo", env.vec
    raise TypeError("env must be a soccer2d VecEnv, Soccer2DEnv (Gymnasium), "
                    f"Soccer2DParallelEnv (PettingZoo) or GridSoccer, got {type(env).__name__}")


def _wrapper_state(kind: Optional[str], env: Any) -> Optional[dict[str, Any]]:
    if kind == "gymnasium":
        rng = env._np_random  # gymnasium.Env's generator, made by reset(seed=...)
        seed = env._np_random_seed  # what np_random_seed reports (-1: unknown); None: not yet
        return {"np_random": None if rng is None else generator_state(rng),
                "np_random_seed": None if seed is None else int(seed),
                "seeded": bool(env._seeded)}
    if kind == "pettingzoo":
        rng = env._np_random
        return {"np_random": None if rng is None else generator_state(rng),
                "agents": list(env.agents)}
    return None


def _set_wrapper_state(kind: Optional[str], env: Any, saved: Any, source: str) -> None:
    """Restore the Gymnasium / PettingZoo part of :func:`env_state` (validated before it is set)."""
    if kind is None:
        return
    if not isinstance(saved, Mapping):
        raise ValueError(f"{source}: no {kind} state in the metadata")
    rng_state = saved.get("np_random")
    if kind == "gymnasium" and not isinstance(saved.get("seeded"), bool):
        raise ValueError(f"{source}: 'seeded' must be a bool, got {saved.get('seeded')!r}")
    if kind == "gymnasium":
        # Gymnasium's np_random_seed property replaces the generator with fresh entropy
        # when _np_random_seed is None: it must be restored with the generator.
        # (Files written before it was saved: -1, Gymnasium's "seed unknown".)
        seed = saved.get("np_random_seed", None if rng_state is None else -1)
        if rng_state is None and seed is not None:
            raise ValueError(f"{source}: np_random_seed must be null without np_random, "
                             f"got {seed!r}")
        if rng_state is not None and (isinstance(seed, bool) or not isinstance(seed, int)
                                      or seed < -1):
            raise ValueError(f"{source}: np_random_seed must be an int >= -1 (-1: unknown), "
                             f"got {seed!r}")
    if kind == "pettingzoo":
        agents = saved.get("agents")
        if not isinstance(agents, list) or any(a not in env.possible_agents for a in agents):
            raise ValueError(f"{source}: agents must be a list of {env.possible_agents}, "
                             f"got {agents!r}")
    if rng_state is not None:
        bg = rng_state.get("bit_generator", {}) if isinstance(rng_state, Mapping) else {}
        kind_name = bg.get("bit_generator") if isinstance(bg, Mapping) else None
        bit = getattr(np.random, str(kind_name), None)
        if not (isinstance(bit, type) and issubclass(bit, np.random.BitGenerator)):
            raise ValueError(f"{source}: np_random has unknown bit generator {kind_name!r}")
        rng = np.random.Generator(bit())
        set_generator_state(rng, {**rng_state, "n_children_spawned": 0}, f"{source}: np_random")
    else:
        rng = None
    env._np_random = rng
    if kind == "gymnasium":
        env._np_random_seed = seed
        env._seeded = saved["seeded"]
    else:
        env.agents = list(saved["agents"])


def env_state(env: Any) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Everything a soccer2d env needs to continue exactly.

    Parameters
    ----------
    env : VecEnv, Soccer2DEnv (Gymnasium), Soccer2DParallelEnv (PettingZoo) or GridSoccer
        For the Gymnasium and PettingZoo envs, their VecEnv plus their
        ``np_random`` state and episode flags (``meta["wrapper"]``); for a grid
        game, :func:`soccer2d.grid.checkpoint.grid_state`.

    Returns
    -------
    (arrays, meta)
        Copies of the arrays (see the table in the module docstring) and the
        JSON-able scalars.
    """
    grid = _grid_module(env)
    if grid is not None:
        return grid.grid_state(env)
    kind, vec = _wrapper(env)
    wrapped = _wrapper_state(kind, env)
    env = vec
    arrays = {f"state.{k}": np.array(v) for k, v in env.state.arrays().items()}
    arrays["claimed"] = np.array(env._claimed)
    arrays["done"] = np.array(env._done)
    if env._stack is not None:
        arrays["stack"] = np.array(env._stack)
    seed = env._reset_seed
    meta = {"reset_seed": None if seed is None else int(seed),
            "needs_reset": bool(env._needs_reset), "config": _env_config(env),
            "wrapper": kind, "wrapper_state": wrapped}
    return arrays, meta


def _expected_env_arrays(env: Any) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
    out = {f"state.{k}": (v.shape, v.dtype) for k, v in env.state.arrays().items()}
    out["claimed"] = (env._claimed.shape, env._claimed.dtype)
    out["done"] = (env._done.shape, env._done.dtype)
    return out


def set_env_state(env: Any, arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any],
                  source: str = "env state") -> None:
    """Restore :func:`env_state` into ``env`` (of the same type, built with the same arguments).

    Raises
    ------
    ValueError
        The type or the configuration (arguments, pitch, physics, scenario)
        differs; an array is missing, unknown, or of another shape or dtype; a
        value is one no real state has (:func:`soccer2d.state_check.check_world_state`:
        indices out of range, NaN, positions off the world, ...). Nothing is
        changed then.
    """
    grid = _grid_module(env)
    if grid is not None:
        grid.set_grid_state(env, arrays, meta, source)
        return
    kind, vec = _wrapper(env)
    if meta.get("wrapper") != kind:
        raise ValueError(f"{source}: the saved env is a {meta.get('wrapper') or 'VecEnv'} env, "
                         f"this one a {kind or 'VecEnv'} env")
    outer, env = env, vec
    check_config(_env_config(env), meta, source, "env")
    for name, (shape, dtype) in _expected_env_arrays(env).items():
        check_array(arrays, name, shape, dtype, source)
    unknown = sorted(set(arrays) - set(_expected_env_arrays(env)) - {"stack"})
    if unknown:
        raise ValueError(f"{source}: arrays {unknown} are not part of an env state (allowed: "
                         "state.<field>, claimed, done, stack)")
    from .env import N_CHECKPOINTS
    check_world_state({f.name: arrays[f"state.{f.name}"] for f in fields(WorldState)},
                      env.roster.n_players, env.pitch, env.physics, env.time_limit, source)
    claimed = arrays["claimed"]
    if np.any((claimed < 0) | (claimed > N_CHECKPOINTS)):
        raise ValueError(f"{source}: claimed must count checkpoints in [0, {N_CHECKPOINTS}], "
                         f"got values in [{claimed.min()}, {claimed.max()}]")
    stack = arrays.get("stack")
    stack_shape = (env.num_envs, env.n_agents) + tuple(env.obs_shape)
    if stack is not None and (env.obs_name != "minimap" or stack.dtype != np.uint8
                              or stack.shape != stack_shape):
        raise ValueError(f"{source}: array 'stack' must be the uint8 minimap stack "
                         f"{stack_shape} of a minimap env (this env's obs is {env.obs_name!r}), "
                         f"got {stack.dtype} {stack.shape}")
    seed = meta.get("reset_seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ValueError(f"{source}: reset_seed must be an int >= 0 or null, got {seed!r}")
    if not isinstance(meta.get("needs_reset"), bool):
        raise ValueError(f"{source}: needs_reset must be a bool, got {meta.get('needs_reset')!r}")
    _set_wrapper_state(kind, outer, meta.get("wrapper_state"), source)  # checks, then sets
    for f in fields(WorldState):  # in place: whoever holds env.state sees the new state
        getattr(env.state, f.name)[...] = arrays[f"state.{f.name}"]
    env._claimed[...] = arrays["claimed"]
    env._done[...] = arrays["done"]
    env._stack = None if stack is None else np.array(stack)
    env._reset_seed = seed
    env._needs_reset = meta["needs_reset"]


def check_array(arrays: Mapping[str, np.ndarray], name: str, shape: tuple, dtype: Any,
                source: str) -> np.ndarray:
    """``arrays[name]``; ValueError if it is missing or not of ``dtype`` and ``shape``."""
    if name not in arrays:
        raise ValueError(f"{source}: missing array {name!r}")
    arr = arrays[name]
    if arr.shape != tuple(shape) or arr.dtype != np.dtype(dtype):
        raise ValueError(f"{source}: array {name!r} must be {np.dtype(dtype)} of shape {tuple(shape)}, "
                         f"got {arr.dtype} of shape {arr.shape}")
    return arr


def _config_diff(want: Any, got: Any, prefix: str) -> list[tuple[str, Any, Any]]:
    """(dotted name, saved, wanted) of every leaf where two JSON configs differ."""
    if isinstance(want, Mapping) and isinstance(got, Mapping):
        out = []
        for k in list(want) + [k for k in got if k not in want]:
            name = f"{prefix}.{k}" if prefix else str(k)
            if k not in got:
                out.append((name, _MISSING, want[k]))
            elif k not in want:
                out.append((name, got[k], _MISSING))
            else:
                out += _config_diff(want[k], got[k], name)
        return out
    if isinstance(want, list) and isinstance(got, list) and len(want) == len(got):
        return [d for i, (w, g) in enumerate(zip(want, got))
                for d in _config_diff(w, g, f"{prefix}[{i}]")]
    return [] if want == got else [(prefix, got, want)]


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class _Missing:
    def __repr__(self) -> str:
        return "<absent>"


_MISSING = _Missing()


def check_config(want: Mapping[str, Any], meta: Mapping[str, Any], source: str, what: str) -> None:
    """Raise ValueError unless ``meta["config"]`` equals ``want``, naming every field that differs.

    ``what`` names the object in the message ("env", "game": "this env 3"). Nested
    fields are named with dots (``physics.noise``); a field present on one side
    only (a file of an older or newer version) is shown as ``<absent>`` on the other.
    """
    got = meta.get("config")
    if not isinstance(got, Mapping):
        raise ValueError(f"{source}: no {what} configuration in the metadata")
    diff = _config_diff(dict(want), got, "")
    if diff:
        shown = ", ".join(f"{k} (saved {_short(a)}, this {what} {_short(b)})" for k, a, b in diff[:8])
        more = f", and {len(diff) - 8} more" if len(diff) > 8 else ""
        raise ValueError(f"{source}: the saved {what} differs from this one in {shown}{more}; "
                         f"build the {what} with the same arguments as the saved one")


def save_env(path: str | os.PathLike, env: Any) -> Path:
    """Write an env's state atomically to ``path`` (format ``soccer2d.vec_env`` v1).

    ``env``: a VecEnv, a Gymnasium or PettingZoo env of soccer2d, or a GridSoccer.
    """
    arrays, meta = env_state(env)
    return save(path, arrays, format=ENV_FORMAT, version=ENV_VERSION, meta=meta)


def load_env(path: str | os.PathLike, env: Any) -> Any:
    """Load a file of :func:`save_env` into ``env`` (built with the same arguments); returns it."""
    arrays, meta = load(path, format=ENV_FORMAT, version=ENV_VERSION)
    try:
        set_env_state(env, arrays, meta, source=str(path))
    except (AttributeError, IndexError, OverflowError) as exc:  # forged metadata
        raise ValueError(f"{path}: the metadata must be what save_env writes "
                         f"({type(exc).__name__}: {exc})") from exc
    return env

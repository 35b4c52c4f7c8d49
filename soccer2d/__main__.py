"""Command line: ``python -m soccer2d {list, play}``.

``python -m soccer2d list``
    Every scenario with its players (``Scenario.describe()``).
``python -m soccer2d play academy_3_vs_1 --policy bots --out episode.gif [--seed 0] [--steps 400] [--fps 10]``
    Play one episode (until it ends or ``--steps``) and write it as a GIF.
    ``--policy bots`` lets the built-in bots play everyone; ``--policy random``
    gives the scenario's agent-controlled players uniform random GRF actions
    from ``numpy.random.default_rng(seed)`` (the other players are bots).
    ``--every K`` keeps every K-th frame, ``--dpi`` sets the resolution and
    ``--png PATH`` also saves the middle frame as a PNG.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .scenarios import SCENARIOS, get_scenario

POLICIES = ("bots", "random")


def _int_at_least(lo: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {lo}, got {text!r}") from None
        if v < lo:
            raise argparse.ArgumentTypeError(f"expected an integer >= {lo}, got {v}")
        return v
    return parse


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return v


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m soccer2d`` argument parser."""
    parser = argparse.ArgumentParser(prog="python -m soccer2d",
                                     description="soccer2d: list scenarios or film an episode as a GIF.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="{list,play}")
    sub.add_parser("list", help="list the scenarios and their players",
                   description="List every scenario with its players (team, role, start, agent/bot).")
    play = sub.add_parser("play", help="play one episode and write it as a GIF",
                          description="Play one episode of a scenario and write it as a GIF.")
    play.add_argument("scenario", choices=sorted(SCENARIOS), metavar="scenario",
                      help="one of: " + ", ".join(sorted(SCENARIOS)))
    play.add_argument("--policy", choices=POLICIES, default="bots",
                      help="bots: the built-in bots play everyone; random: uniform random GRF "
                           "actions for the scenario's controlled players (default: bots)")
    play.add_argument("--out", type=Path, default=Path("episode.gif"),
                      help="GIF to write (default: episode.gif)")
    play.add_argument("--seed", type=_int_at_least(0), default=0, help="env and policy seed (default: 0)")
    play.add_argument("--steps", type=_int_at_least(1), default=400,
                      help="stop after this many steps if the episode has not ended (default: 400)")
    play.add_argument("--fps", type=_positive_float, default=10.0, help="GIF frames per second (default: 10)")
    play.add_argument("--every", type=_int_at_least(1), default=1,
                      help="keep every K-th frame (default: 1)")
    play.add_argument("--dpi", type=_positive_float, default=60.0,
                      help="resolution; 60 gives 480 x 344 pixels (default: 60)")
    play.add_argument("--png", type=Path, default=None, help="also save the middle frame as this PNG")
    return parser


def _list() -> int:
    for name in SCENARIOS:
        print(get_scenario(name).describe())
        print()
    return 0


def _play(args: argparse.Namespace) -> int:
    from . import make_vec
    from .render import record_episode

    if args.policy == "bots":
        env = make_vec(args.scenario, 1, seed=args.seed, controlled=(), autoreset=False)

        def policy(obs: np.ndarray) -> np.ndarray:
            return np.zeros((1, 0), dtype=np.int64)
    else:
        env = make_vec(args.scenario, 1, seed=args.seed, autoreset=False)
        rng = np.random.default_rng(args.seed)
        shape, n = (1, env.n_agents), env.n_actions

        def policy(obs: np.ndarray) -> np.ndarray:
            return rng.integers(0, n, size=shape)

    result = record_episode(env, policy, args.steps, args.out, fps=args.fps, dpi=args.dpi,
                            every=args.every)
    if args.png is not None:
        from PIL import Image
        frames = result["frames"]
        Image.fromarray(frames[len(frames) // 2]).save(args.png, format="PNG")
    s0, s1 = (int(v) for v in result["score"])
    how = ("episode over" if result["terminated"] else "time limit") if result["ended"] else "--steps limit"
    size_kb = args.out.stat().st_size / 1024
    extra = f", frame -> {args.png}" if args.png is not None else ""
    print(f"{args.scenario} ({args.policy}, seed {args.seed}): {result['steps']} steps ({how}), "
          f"score {s0}-{s1}, {len(result['frames'])} frames -> {args.out} ({size_kb:.0f} kB){extra}")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; returns the exit code (argparse exits 2 on bad arguments)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "list":
        return _list()
    for opt in ("out", "png"):
        path = getattr(args, opt)
        if path is not None and not path.resolve().parent.is_dir():
            parser.error(f"--{opt}: the folder {str(path.resolve().parent)!r} does not exist")
    return _play(args)


if __name__ == "__main__":
    sys.exit(main())

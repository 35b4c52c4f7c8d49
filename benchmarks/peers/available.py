"""Which peer venvs are built and import their packages; prints JSON.

    python benchmarks/peers/available.py            # all peers
    python benchmarks/peers/available.py vmas grf   # some

prints ``{peer: {"python": path or null, "ok": bool, "why": str}}``: ``python``
is the venv's interpreter if it exists, ``ok`` says whether it imports the
packages its ``bench_<peer>.py`` needs, ``why`` says what is missing (and which
setup script builds it) or ``"ok"``. Standard library only, so any python can
run it; :func:`check` and :func:`check_all` can be imported by a harness.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

PEERS_DIR = Path(__file__).resolve().parent

#: What each bench script imports; a venv is usable if this runs in it.
IMPORTS = {
    "grf": "import gfootball.env",
    "vmas": "import torch, vmas",
    "mpe": "from mpe2 import simple_spread_v3",
    "openspiel": "import pyspiel; from open_spiel.python import rl_environment; "
                 "from open_spiel.python.algorithms import tabular_qlearner",
}
PEERS = tuple(IMPORTS)
IMPORT_TIMEOUT_S = 120.0


def venv_python(peer: str, root: Path = PEERS_DIR) -> Path:
    """Path of the interpreter of ``peer``'s venv (it may not exist)."""
    if peer not in IMPORTS:
        raise KeyError(f"unknown peer {peer!r}; allowed: {', '.join(PEERS)}")
    return Path(root) / peer / "venv" / "bin" / "python"


def check(peer: str, root: Path = PEERS_DIR) -> dict:
    """Whether ``peer``'s venv exists under ``root`` and imports its packages.

    Returns
    -------
    dict
        ``{"python": str or None, "ok": bool, "why": str}``.
    """
    python = venv_python(peer, root)
    setup = f"run benchmarks/peers/setup_{peer}.sh"
    if not python.exists():
        return {"python": None, "ok": False, "why": f"no venv at {python.parent.parent}; {setup}"}
    try:
        proc = subprocess.run([str(python), "-c", IMPORTS[peer]], capture_output=True, text=True, check=False,
                              timeout=IMPORT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"python": str(python), "ok": False,
                "why": f"importing the packages took more than {IMPORT_TIMEOUT_S:.0f} s"}
    except OSError as err:
        return {"python": str(python), "ok": False, "why": f"cannot run {python}: {err}"}
    if proc.returncode != 0:
        lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
        last = lines[-1] if lines else f"exit status {proc.returncode}"
        return {"python": str(python), "ok": False,
                "why": f"`{IMPORTS[peer]}` failed: {last}; {setup}"}
    return {"python": str(python), "ok": True, "why": "ok"}


def check_all(peers=PEERS, root: Path = PEERS_DIR) -> dict:
    """:func:`check` for each of ``peers``, in order."""
    return {peer: check(peer, root) for peer in peers}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("peers", nargs="*", metavar="PEER",
                        help="peers to check (default: all of " + ", ".join(PEERS) + ")")
    parser.add_argument("--root", type=Path, default=PEERS_DIR,
                        help="directory holding <peer>/venv (default: this script's directory)")
    args = parser.parse_args(argv)
    unknown = [peer for peer in args.peers if peer not in IMPORTS]
    if unknown:
        parser.error(f"unknown peer(s) {', '.join(unknown)}; allowed: {', '.join(PEERS)}")
    print(json.dumps(check_all(tuple(args.peers) or PEERS, args.root)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

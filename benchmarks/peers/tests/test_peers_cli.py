"""The peers' command-line contract, checked without any peer installed.

    python -m pytest benchmarks/peers/tests/test_peers_cli.py -q

Covers ``available.py`` (a missing venv, a venv whose imports fail, one whose
imports work: fake interpreters under a temporary root), the shared parser of
the ``bench_<peer>.py`` scripts (each script rejects bad arguments with exit
status 2 before importing its peer, so our python can run them), and the
counting and record of ``bench_common``. No timing assertions.
"""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

PEERS_DIR = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PEERS_DIR))  # the bench scripts import bench_common as a sibling

EXPECTED_WORKLOADS = {
    "grf": ("academy_3_vs_1_with_keeper", "11_vs_11_easy_stochastic"),
    "vmas": ("football_b1", "football_b64", "football_b1024", "football_b4096"),
    "mpe": ("simple_spread_v3",),
    "openspiel": ("markov_soccer_random", "markov_soccer_qlearning"),
}


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"peers_{name}", PEERS_DIR / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


available = _load("available")
bench_common = _load("bench_common")


def _run(args, timeout=60):
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, check=False,
                          timeout=timeout)


def _fake_python(root: Path, peer: str, body: str) -> Path:
    """A ``<root>/<peer>/venv/bin/python`` that is a shell script running ``body``."""
    python = root / peer / "venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text("#!/bin/sh\n" + body + "\n")
    python.chmod(0o755)
    return python


# --- available.py -------------------------------------------------------------------------------

def test_available_reports_a_missing_venv(tmp_path):
    report = available.check("vmas", tmp_path)
    assert report["python"] is None
    assert report["ok"] is False
    assert str(tmp_path / "vmas" / "venv") in report["why"]
    assert "setup_vmas.sh" in report["why"]


def test_available_reports_failing_imports_with_the_error(tmp_path):
    python = _fake_python(tmp_path, "mpe", "echo \"ModuleNotFoundError: No module named 'mpe2'\" >&2; exit 1")
    report = available.check("mpe", tmp_path)
    assert report == {"python": str(python), "ok": False, "why": report["why"]}
    assert "No module named 'mpe2'" in report["why"]
    assert "from mpe2 import simple_spread_v3" in report["why"]


def test_available_passes_the_import_line_to_the_venv_python(tmp_path):
    # The fake interpreter succeeds only when called as `python -c <the peer's import line>`.
    line = available.IMPORTS["openspiel"]
    python = _fake_python(tmp_path, "openspiel",
                          f'[ "$1" = "-c" ] && [ "$2" = "{line}" ] && exit 0; exit 3')
    assert available.check("openspiel", tmp_path) == {"python": str(python), "ok": True, "why": "ok"}
    assert available.check("grf", tmp_path)["ok"] is False  # other peers are still missing


def test_available_rejects_an_unknown_peer():
    with pytest.raises(KeyError, match="allowed: grf, vmas, mpe, openspiel"):
        available.check("rsoccer")


def test_available_cli_prints_every_peer_as_json(tmp_path):
    _fake_python(tmp_path, "grf", "exit 0")
    proc = _run([PEERS_DIR / "available.py", "--root", tmp_path])
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    report = json.loads(lines[0])
    assert list(report) == ["grf", "vmas", "mpe", "openspiel"]
    assert report["grf"]["ok"] is True
    for peer in ("vmas", "mpe", "openspiel"):
        assert report[peer] == {"python": None, "ok": False, "why": report[peer]["why"]}
        assert f"setup_{peer}.sh" in report[peer]["why"]


def test_available_cli_selects_peers_and_rejects_unknown_ones(tmp_path):
    proc = _run([PEERS_DIR / "available.py", "--root", tmp_path, "mpe"])
    assert list(json.loads(proc.stdout)) == ["mpe"]
    proc = _run([PEERS_DIR / "available.py", "--root", tmp_path, "mpe", "nope"])
    assert proc.returncode == 2
    assert "nope" in proc.stderr and "allowed: grf, vmas, mpe, openspiel" in proc.stderr


# --- the bench scripts' command line ------------------------------------------------------------

@pytest.mark.parametrize("peer", sorted(EXPECTED_WORKLOADS))
def test_bench_script_declares_the_contract_workloads(peer):
    module = _load(f"bench_{peer}")
    assert module.PEER == peer
    assert module.WORKLOADS == EXPECTED_WORKLOADS[peer]


@pytest.mark.parametrize("peer", sorted(EXPECTED_WORKLOADS))
def test_bench_script_unknown_workload_exits_2_listing_the_allowed(peer):
    proc = _run([PEERS_DIR / f"bench_{peer}.py", "--workload", "no_such_drill",
                 "--seconds", "1", "--seed", "0"])
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "no_such_drill" in proc.stderr
    assert "allowed: " + ", ".join(EXPECTED_WORKLOADS[peer]) in proc.stderr


@pytest.mark.parametrize("peer", sorted(EXPECTED_WORKLOADS))
@pytest.mark.parametrize("bad, needle", [
    (["--seconds", "0", "--seed", "0"], "--seconds"),
    (["--seconds", "-1", "--seed", "0"], "--seconds"),
    (["--seconds", "nan", "--seed", "0"], "--seconds"),
    (["--seconds", "inf", "--seed", "0"], "--seconds"),
    (["--seconds", "three", "--seed", "0"], "--seconds"),
    (["--seconds", "1", "--seed", "-1"], "--seed"),
    (["--seconds", "1", "--seed", "1.5"], "--seed"),
    (["--seconds", "1"], "--seed"),
])
def test_bench_script_bad_arguments_exit_2(peer, bad, needle):
    proc = _run([PEERS_DIR / f"bench_{peer}.py", "--workload", EXPECTED_WORKLOADS[peer][0], *bad])
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert needle in proc.stderr


def test_parse_args_accepts_a_valid_command():
    args = bench_common.parse_args("mpe", ("simple_spread_v3",),
                                   ["--workload", "simple_spread_v3", "--seconds", "2.5", "--seed", "7"])
    assert (args.workload, args.seconds, args.seed) == ("simple_spread_v3", 2.5, 7)


def test_check_workload_raises_a_value_error_listing_the_allowed():
    with pytest.raises(ValueError, match=r"'x' for peer 'p'; allowed: a, b"):
        bench_common.check_workload("x", ("a", "b"), "p")
    assert bench_common.check_workload("b", ("a", "b"), "p") == "b"


# --- counting and the record --------------------------------------------------------------------

def test_run_for_counts_what_each_call_reports():
    calls = []

    def step():  # a batch of 4 envs: every call counts 4
        calls.append(1)
        return 4

    steps, elapsed = bench_common.run_for(step, 0.02)
    assert steps == 4 * len(calls)
    assert len(calls) >= 1
    assert elapsed >= 0.02


def test_warmup_is_a_fifth_of_the_run_capped_at_one_second():
    assert bench_common.warmup_seconds(3.0) == pytest.approx(0.6)
    assert bench_common.warmup_seconds(30.0) == 1.0


def test_bench_record_has_exactly_the_contract_keys(capsys):
    made = []

    def make_step():
        made.append(1)
        return lambda: 2

    record = bench_common.bench("vmas", "football_b1", 0.01, make_step, "test 0")
    assert made == [1]  # built once; the warm-up and the timed run share the env
    assert tuple(record) == bench_common.RESULT_KEYS
    assert (record["peer"], record["workload"], record["version"]) == ("vmas", "football_b1", "test 0")
    assert isinstance(record["steps"], int) and record["steps"] % 2 == 0 and record["steps"] > 0
    assert record["seconds"] >= 0.01
    assert math.isclose(record["steps_per_s"], record["steps"] / record["seconds"])
    assert record["peak_rss_mib"] > 1.0  # a python process holds more than 1 MiB
    bench_common.emit(record)
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    assert json.loads(out) == record


# --- the setup scripts --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["setup_all", *(f"setup_{peer}" for peer in sorted(EXPECTED_WORKLOADS))])
def test_setup_script_is_executable_strict_bash_that_parses(name):
    script = PEERS_DIR / f"{name}.sh"
    text = script.read_text()
    assert text.startswith("#!/usr/bin/env bash\n")
    assert "\nset -euo pipefail\n" in text
    assert script.stat().st_mode & 0o111
    proc = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True, timeout=30,
                          check=False)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("peer", sorted(EXPECTED_WORKLOADS))
def test_setup_script_builds_the_venv_available_looks_for(peer):
    # available.py looks at <peer>/venv/bin/python; the setup script must create that venv.
    text = (PEERS_DIR / f"setup_{peer}.sh").read_text()
    assert f'venv="$here/{peer}/venv"' in text
    assert available.venv_python(peer) == PEERS_DIR / peer / "venv" / "bin" / "python"

"""``python -m paper_repro``: help, bad input, a missing experiment fails loudly, ``all``
writes report.md / summary.json and resumes. The registry is monkeypatched to
``tests/fake_experiment.py``; the real reproductions are not run here.
"""

from __future__ import annotations

import json
import subprocess
import sys
import types
from pathlib import Path

import pytest

import fake_experiment

ROOT = Path(__file__).resolve().parents[1]  # python -m paper_repro runs from the repo root

import paper_repro.__main__ as cli


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "paper_repro", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=60, check=False)


@pytest.fixture
def fake_registry(monkeypatch):
    """Registry = ("fake",), with tests/fake_experiment.py as paper_repro.fake."""
    monkeypatch.setitem(sys.modules, "paper_repro.fake", fake_experiment)
    monkeypatch.setattr(cli, "EXPERIMENTS", ("fake",))


def test_help_lists_every_experiment_and_option():
    proc = _cli("--help")
    assert proc.returncode == 0, proc.stderr
    for word in ("goalie", "passing", "table1", "all", "--quick", "--out", "--backend",
                 "--jobs", "--no-progress", "--scheduler"):
        assert word in proc.stdout


def test_unknown_experiment_exits_2_and_names_the_choices():
    proc = _cli("goalkeeper")
    assert proc.returncode == 2
    assert "invalid choice: 'goalkeeper'" in proc.stderr and "table1" in proc.stderr


@pytest.mark.parametrize("argv, words", [
    (["all", "--scheduler", "tcp://127.0.0.1:8786"], "--scheduler needs --backend dask"),
    (["all", "--jobs", "0"], "--jobs must be a positive number"),
    (["all", "--backend", "threads"], "invalid choice: 'threads'"),
])
def test_bad_options_exit_2(argv, words, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert words in capsys.readouterr().err


def test_all_fails_loudly_on_a_missing_experiment_before_running_any(
        fake_registry, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(cli, "EXPERIMENTS", ("fake", "not_written_yet"))
    code = cli.main(["all", "--quick", "--out", str(tmp_path), "--backend", "serial"])
    err = capsys.readouterr().err
    assert code == 1
    assert "'not_written_yet'" in err and "paper_repro/not_written_yet.py" in err
    assert not (tmp_path / "runs").exists() and not (tmp_path / "report.md").exists()


def test_all_fails_loudly_on_an_experiment_lacking_contract_names(
        fake_registry, monkeypatch, tmp_path, capsys):
    half = types.ModuleType("paper_repro.half_done")
    half.NAME, half.PROFILES = "half_done", {"quick": {}, "default": {}}
    half.runs = lambda profile: []
    monkeypatch.setitem(sys.modules, "paper_repro.half_done", half)
    monkeypatch.setattr(cli, "EXPERIMENTS", ("fake", "half_done"))
    code = cli.main(["all", "--quick", "--out", str(tmp_path), "--backend", "serial"])
    err = capsys.readouterr().err
    assert code == 1
    assert "half_done" in err and "lacks run_one, summarize, report_section" in err
    assert not (tmp_path / "runs").exists()


def test_all_writes_report_and_summary_then_resumes(fake_registry, tmp_path, capsys):
    argv = ["all", "--quick", "--out", str(tmp_path), "--backend", "serial", "--no-progress"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "[fake] 8 runs, profile 'quick': 8 to compute, 0 already finished" in out
    assert f"report: {tmp_path / 'report.md'}" in out and "fake.csv" in out

    report = (tmp_path / "report.md").read_text()
    assert "python -m paper_repro all --quick --out" in report
    assert "- git commit: " in report and "- machine: " in report
    assert "- profile: `quick`" in report
    assert "| fake | 8 | 8 | 0 |" in report
    assert "## Fake experiment" in report and "| mean of means | 0.0 |" in report

    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["profile"] == "quick" and summary["experiments"][0]["name"] == "fake"
    fake_summary = summary["summaries"]["fake"]
    assert fake_summary["profile"] == fake_experiment.PROFILES["quick"]
    assert fake_summary["summary"]["runs"] == 8
    assert len(list((tmp_path / "runs" / "fake").glob("*.json"))) == 8
    assert len((tmp_path / "fake.csv").read_text().splitlines()) == 1 + 8

    assert cli.main(argv) == 0  # second call: every run read back
    assert "8 runs, profile 'quick': 0 to compute, 8 already finished" in capsys.readouterr().out
    again = json.loads((tmp_path / "summary.json").read_text())
    assert again["summaries"] == summary["summaries"]
    assert "| fake | 8 | 0 | 8 |" in (tmp_path / "report.md").read_text()


def test_one_experiment_writes_its_own_report_beside_the_full_one(fake_registry, tmp_path):
    assert cli.main(["fake", "--quick", "--out", str(tmp_path), "--backend", "serial",
                     "--no-progress"]) == 0
    assert (tmp_path / "report-fake.md").exists() and (tmp_path / "summary-fake.json").exists()
    assert not (tmp_path / "report.md").exists()


def test_profile_full_falls_back_to_default_where_an_experiment_has_none(fake_registry, tmp_path,
                                                                         capsys):
    assert cli.parse_options(["all", "--profile", "full"]).profile == "full"
    assert cli.parse_options(["all", "--quick"]).profile == "quick"
    assert cli.parse_options(["all"]).profile == "default"
    assert cli.main(["fake", "--profile", "full", "--out", str(tmp_path), "--backend", "serial",
                     "--no-progress"]) == 0
    assert "profile 'full'" in capsys.readouterr().out
    summary = json.loads((tmp_path / "summary-fake.json").read_text())
    assert summary["profile"] == "full"
    assert summary["summaries"]["fake"]["profile"] == fake_experiment.PROFILES["default"]
    with pytest.raises(SystemExit) as exc:
        cli.main(["all", "--quick", "--profile", "default"])
    assert exc.value.code == 2 and "--quick contradicts --profile default" in capsys.readouterr().err

"""`python -m paper_repro all --quick` end to end, as the README's main job runs it (slow)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_all_quick_writes_every_figure_and_the_report(tmp_path):
    out = tmp_path / "results"
    proc = subprocess.run([sys.executable, "-m", "paper_repro", "all", "--quick", "--out", str(out),
                           "--no-progress"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in ("goalie_saves.png", "goalie_saves.csv", "passing_success.png", "passing_success.csv",
                 "table1.csv", "table1.md", "report.md", "summary.json"):
        assert (out / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    for section in ("goalie", "passing", "Table 1"):
        assert section.lower() in report.lower()
    summary = json.loads((out / "summary.json").read_text())
    rates = summary["summaries"]["goalie"]["summary"]["rates"]
    # the learned goalie beats the uniformly random strategy choice
    assert rates["learned"]["final_save_rate_median"] > rates["random"]["final_save_rate_median"]
    # a second run resumes: nothing is recomputed
    again = subprocess.run([sys.executable, "-m", "paper_repro", "all", "--quick", "--out", str(out),
                            "--no-progress"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0
    summary2 = json.loads((out / "summary.json").read_text())
    assert all(e["computed"] == 0 for e in summary2["experiments"])

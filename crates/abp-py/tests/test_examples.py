"""The Python examples run (on a dataset the test writes)."""

import subprocess
import sys

from conftest import WORKSPACE


def run(script, *args):
    out = subprocess.run(
        [sys.executable, str(WORKSPACE / "examples" / "python" / script), *map(str, args)],
        capture_output=True, text=True, timeout=300,
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_replay_prints_decisions(dataset_dir):
    out = run("replay.py", dataset_dir, "--trials", "3", "--theta", "0.99")
    lines = [l for l in out.splitlines() if l.startswith("trial ")]
    assert len(lines) == 3 and all("decided" in l and "contacts" in l for l in lines)


def test_belief_trajectory_plots_or_skips(dataset_dir, tmp_path):
    out = run("belief_trajectory.py", dataset_dir, "--out", tmp_path / "b.png")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "skipping" in out
    else:
        assert (tmp_path / "b.png").stat().st_size > 0

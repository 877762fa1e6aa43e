"""The examples run as a newcomer runs them."""
import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize(
    "script", ["01_sweep.py", "02_estimate.py", "03_compare_paper.py", "04_replay_many.py", "06_chain.py"]
)
def test_example_runs(root, tmp_path, script):
    args = [sys.executable, str(root / "python" / "examples" / script)]
    if script == "02_estimate.py":
        args.append(str(tmp_path / "estimate.png"))
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=120, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip()
    if script == "02_estimate.py" and "wrote" in r.stdout:
        assert (tmp_path / "estimate.png").stat().st_size > 1000
    if script == "06_chain.py":
        # the header and six pressure steps
        assert r.stdout.count("\n") >= 7 and "arm2-dragonskin10: 2 segments" in r.stdout, r.stdout
    if script == "04_replay_many.py":
        # both ways replay every bundled log, each reconciling, none failed
        logs = len(list((root / "fixtures" / "logs").glob("*.mcap")))
        assert r.stdout.count(f": {logs} logs in ") >= 2, r.stdout
        assert "failed" not in r.stdout, r.stdout
        assert len(list((tmp_path / "replayed" / "threads").glob("*.replay.mcap"))) == logs

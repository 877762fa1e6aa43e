"""softskin.read_log on untrusted input under an address-space cap (issue 13).

Every fixtures/crash/*.mcap (inputs that once aborted the process:
`memory allocation of 4294967295 bytes failed`, SIGABRT) is read in a child
process whose address space is capped at 2 GiB (RLIMIT_AS, as `ulimit -v`).
The child must not die of a signal: it ends normally with the damage in
`read_log(...)["problems"]` or with softskin's own exception (ValueError /
OSError), which it prints.
"""
import importlib.util
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CRASH = ROOT / "fixtures" / "crash"
CAP = 2 << 30  # bytes

CHILD = r"""
import json, sys
import softskin
try:
    log = softskin.read_log(sys.argv[1])
except (ValueError, OSError) as e:
    print(json.dumps({"error": type(e).__name__, "message": str(e)}))
else:
    print(json.dumps({"problems": log["problems"], "complete": log["complete"]}))
"""


def _cap():
    resource.setrlimit(resource.RLIMIT_AS, (CAP, CAP))


def run_capped(code, *args):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    return subprocess.run(
        [sys.executable, "-c", code, *map(str, args)],
        preexec_fn=_cap,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


def hand_made():
    """The names fixtures/crash/generate.py writes."""
    spec = importlib.util.spec_from_file_location("crash_generate", CRASH / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return set(mod.FILES)


INPUTS = sorted(CRASH.glob("*.mcap"))


def test_the_inputs_are_there():
    names = {p.name for p in INPUTS}
    assert hand_made() <= names, hand_made() - names


def test_the_cap_is_real():
    # 3 GiB in one piece cannot be had under the cap: MemoryError, not a kill
    r = run_capped("try:\n    bytearray(3 << 30)\nexcept MemoryError:\n    print('refused')")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "refused"


@pytest.mark.parametrize("path", INPUTS, ids=[p.name for p in INPUTS])
def test_read_log_does_not_abort(path):
    r = run_capped(CHILD, path)
    assert r.returncode >= 0, f"killed by signal {-r.returncode}: {r.stderr}"
    assert "memory allocation" not in r.stderr, r.stderr
    # anything but softskin's own result or exception is a traceback: exit 1
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    if path.name in hand_made():
        # every hand-made input is a good file with one lying length: it is
        # read, and the lie is a problem naming the record and the field
        assert "problems" in out, out
        lies = ("claims 4294967295 bytes", "1073741824 bytes", "crc cut")
        claims = [p for p in out["problems"] if any(t in p for t in lies)]
        assert claims, out["problems"]
        assert " record: " in claims[0] or "chunk" in claims[0], claims
    else:
        assert "problems" in out or out["error"] in ("ValueError", "OSError"), out

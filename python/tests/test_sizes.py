"""Sizes from Python are checked before anything is allocated (issue 13):
a count over its documented cap is a ValueError naming the argument, its
value and the cap; a buffer sized by array arguments that the system will
not give is a MemoryError naming the argument -- never an abort, also under
an address-space cap (as on a small robot computer, or `ulimit -v`)."""
import os
import resource
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import softskin
from softskin import _softskin


def test_the_caps_are_documented_constants(model):
    assert _softskin.MAX_RIM_MARKERS == 2**20
    assert _softskin.MAX_CENTERLINE_POINTS == 2**20
    # at the cap: allowed (and small)
    assert model.rim_markers(_softskin.MAX_RIM_MARKERS).shape == (2**20, 2)


@pytest.mark.parametrize("n", [_softskin.MAX_RIM_MARKERS + 1, 10**9, 2**63])
def test_rim_markers_over_the_cap(model, n):
    with pytest.raises(ValueError, match=rf"^n: must be at most {2**20} \(16777216 bytes\), got {n}$"):
        model.rim_markers(n)


@pytest.mark.parametrize("n", [_softskin.MAX_CENTERLINE_POINTS + 1, 10**9])
def test_centerline_over_the_cap(model, n):
    with pytest.raises(ValueError, match=rf"^n: must be at most {2**20} \(25165824 bytes\), got {n}$"):
        model.centerline(np.array([0.0, 0.0, 1.0, 0.0]), n=n)
    # below it, the points are the centerline's
    c = model.centerline(np.array([0.0, 0.0, 1.0, 0.0]), n=3)
    # (straight: evenly spaced along the axis over the cylinder's length, above the base cap)
    np.testing.assert_allclose(c[:, 2] - c[0, 2], [0.0, model.length / 2, model.length], atol=1e-12)
    np.testing.assert_allclose(c[:, :2], 0.0, atol=1e-15)


def run_capped(code: str, cap: int = 2 << 30) -> subprocess.CompletedProcess:
    """`code` in a child Python whose address space is capped at `cap` bytes."""

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        preexec_fn=limit,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONFAULTHANDLER": "1"},
    )


CHILD = """
import numpy as np, softskin
m = softskin.Model.load("parallel-dragonskin10")
def attempt(name, f):
    try:
        f()
    except (MemoryError, ValueError) as e:
        print(f"{name}: {type(e).__name__}: {e}")
    else:
        print(f"{name}: no error")
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS as on Linux")
def test_oversized_requests_under_a_2_gib_address_space_cap():
    r = run_capped(
        CHILD
        + """
# 5e7 rows of pressures (1.6 GB once copied), as broadcast views: copies
# and results that do not fit under the cap
rows = np.broadcast_to(np.zeros(4), (50_000_000, 4))
attempt("mechanics_batch", lambda: m.mechanics_batch(rows))
attempt("estimate_batch", lambda: softskin.estimate_batch(m, np.broadcast_to(np.full(4, 0.09), (50_000_000, 4))))
attempt("sensor_lengths", lambda: m.sensor_lengths(np.broadcast_to([0.0, 0.0, 1.0, 0.0], (200_000_000, 4))))
attempt("rim_markers", lambda: m.rim_markers(10**9))
attempt("centerline", lambda: m.centerline([0.0, 0.0, 1.0, 0.0], n=10**9))
attempt("uniaxial_stress", lambda: softskin.materials.preset("dragonskin10").uniaxial_stress(np.broadcast_to(1.1, (400_000_000,))))
attempt("solve_batch", lambda: softskin.Controller(m).solve_batch(np.broadcast_to(np.zeros(4), (200_000_000, 4))))
# small arguments, a large product: (10**4 states, 10**5 points, 3) = 24 GB
attempt("top_points", lambda: m.top_points(np.tile([0.0, 0.0, 1.0, 0.0], (10**4, 1)), points=np.zeros((10**5, 2))))
print("alive")
"""
    )
    # exited normally, not killed by SIGABRT ("memory allocation of ... failed")
    assert r.returncode == 0, (r.returncode, r.stdout, r.stderr)
    assert "memory allocation" not in r.stderr, r.stderr
    out = dict(line.split(": ", 1) for line in r.stdout.splitlines() if ": " in line)
    assert r.stdout.rstrip().endswith("alive"), r.stdout
    assert out["mechanics_batch"].startswith("MemoryError: pressures"), out
    assert out["estimate_batch"].startswith("MemoryError: lengths"), out
    assert out["sensor_lengths"].startswith("MemoryError: state"), out
    assert out["rim_markers"] == f"ValueError: n: must be at most {2**20} (16777216 bytes), got {10**9}", out
    assert out["centerline"].startswith(f"ValueError: n: must be at most {2**20}"), out
    assert out["uniaxial_stress"].startswith("MemoryError: stretch"), out
    assert out["solve_batch"].startswith("MemoryError: targets"), out
    assert out["top_points"].startswith("MemoryError: state x points (the points out): cannot allocate 3000000000 values (24000000000 bytes)"), out
    # the message says what was asked for
    assert "bytes)" in out["mechanics_batch"], out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS as on Linux")
def test_the_child_harness_sees_an_abort():
    # guards the test above: an abort (what a failed Rust allocation does)
    # is reported as a signal, not as a normal exit
    r = run_capped("import os, signal; os.kill(os.getpid(), signal.SIGABRT)")
    assert r.returncode == -signal.SIGABRT

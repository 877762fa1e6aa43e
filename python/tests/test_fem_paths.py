"""softskin.fem's like-for-like model with several paths pulled at once
(issue 20's validation study: two opposed paths compress the segment), and
the FEM under the same load on a coarse mesh (signs and symmetry only)."""
import math

import numpy as np
import pytest

import softskin
from softskin import fem

PRESET = "parallel-dragonskin10"


@pytest.fixture(scope="module")
def model():
    return softskin.Model.load(PRESET)


def test_opposed_paths_compress_without_bending(model):
    """Paths 1 and 3 (+x, -x) at equal tension: no curvature, and the axial
    stretch of the linear state map, lambda = 1 - 2 T / (E A) (spec section
    5), with E A from the body's numbers."""
    tm = fem.tension_model(model, [0, 2])
    T = np.array([1.0, 4.0, 8.0])
    rs = fem.model_solutions(tm, [0, 2], T)
    EA = 216e3 * math.pi * 0.015**2
    for t, r in zip(T, rs):
        q = r.state
        assert abs(q[0]) < 1e-9 and abs(q[1]) < 1e-9 and abs(q[3]) < 1e-9
        assert q[2] == pytest.approx(1.0 - 2.0 * t / EA, rel=1e-9)
        assert r.tensions == pytest.approx([t, 0.0, t, 0.0], abs=1e-9)
        # all four straight paths shorten with the axis
        assert r.path_lengths == pytest.approx(np.full(4, 0.1 * q[2]), rel=1e-9)
    # the states are model_states'
    assert np.array_equal(fem.model_states(tm, [0, 2], T), np.array([r.state for r in rs]))


def test_per_path_tensions_bend_toward_the_stronger(model):
    tm = fem.tension_model(model, [0, 2])
    q = fem.model_states(tm, [0, 2], [[3.0, 1.0], [2.0, 2.0], [1.0, 3.0]])
    assert q[0, 0] > 0 and abs(q[1, 0]) < 1e-9 and q[2, 0] < 0
    assert q[0, 0] == pytest.approx(-q[2, 0], rel=1e-9)
    # equal columns are the one-column call
    assert np.allclose(q[1], fem.model_states(tm, [0, 2], [2.0])[0], atol=1e-12)


def test_one_path_calls_are_unchanged(model):
    """The old calls (one int path, 1-D tensions) and a one-element list agree."""
    a = fem.model_states(fem.tension_model(model, 0), 0, [2.0, 6.0])
    b = fem.model_states(fem.tension_model(model, [0]), [0], [[2.0], [6.0]])
    assert np.array_equal(a, b)
    assert a.shape == (2, 4) and a[1, 0] > a[0, 0] > 0


def test_bad_paths_and_tensions(model):
    for bad in ([], [0, 0], [0, 4], [-1], 4, "0", [True], 1.5):
        with pytest.raises(ValueError, match="path"):
            fem.tension_model(model, bad)
    tm = fem.tension_model(model, [0, 2])
    with pytest.raises(ValueError, match="tensions"):
        fem.model_states(tm, [0, 2], [[1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match="tensions"):
        fem.model_states(tm, [0, 2], [-1.0])
    with pytest.raises(ValueError, match="tensions"):
        fem.model_states(tm, [0, 2], [math.nan])
    # path 2 keeps the file's actuator law in a model made for path 1 alone:
    # its pressure would not be the tension asked for
    with pytest.raises(ValueError, match=r"path: path 1 .*tension_model"):
        fem.model_states(fem.tension_model(model, 0), [0, 1], [1.0])
    with pytest.raises(ValueError, match="path"):
        fem.model_solutions(model, 0, [1.0])


def test_fem_opposed_paths_compress_without_bending(model):
    """The FEM (coarse mesh: signs and symmetry) under the same load: no
    bend, the top lower, paths 1 and 3 of equal length and shorter."""
    pytest.importorskip("felupe")
    r = fem.solve(model, [[2.0, 0.0, 2.0, 0.0]], mesh_settings=fem.MeshSettings(axial=8))
    assert r.all_converged, r.status
    s = r.steps[0]
    assert s.bend_angle < 1e-6
    assert abs(s.cap_position[0]) < 1e-9 and abs(s.cap_position[1]) < 1e-9
    assert s.cap_position[2] < 0.1
    L = s.path_lengths
    assert L[0] == pytest.approx(L[2], rel=1e-9) and L[1] == pytest.approx(L[3], rel=1e-9)
    assert np.all(L < 0.1)
    q = fem.model_states(fem.tension_model(model, [0, 2]), [0, 2], [2.0])[0]
    assert q[2] < 1 and abs(q[0]) < 1e-9

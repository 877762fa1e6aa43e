"""softskin.Controller."""
import numpy as np
import pytest

import softskin


def test_reachable_target(model):
    target = model.mechanics([90e3, 0, 0, 40e3]).state
    ctl = softskin.Controller(model)
    cmd = ctl.solve(target)
    assert cmd.reachable and cmd.error <= 1e-8
    np.testing.assert_allclose(cmd.state, target, atol=1e-8)
    # the command's state is the mechanics of its pressures
    np.testing.assert_allclose(model.mechanics(cmd.pressures).state, cmd.state, atol=1e-10)
    assert cmd.pressures.shape == (4,) and cmd.at_bounds.shape == (4,)
    assert np.all(cmd.pressures >= 0) and np.all(cmd.pressures <= model.max_pressure)
    assert "reachable=True" in repr(cmd)


def test_curvature_only_and_unreachable(model):
    ctl = softskin.Controller(model)
    s = model.mechanics([0, 120e3, 0, 0]).state
    cmd = ctl.solve([s[0], s[1], 1.0, 0.0], weights=[1, 1, 0, 0])
    assert cmd.reachable
    np.testing.assert_allclose(cmd.state[:2], s[:2], atol=1e-7)
    far = ctl.solve([200.0, 0.0, 1.0, 0.0], weights=[1, 1, 0, 0])
    assert not far.reachable and far.error > 1
    assert far.at_bounds.any()
    assert np.all(far.pressures >= 0) and np.all(far.pressures <= model.max_pressure)


def test_solve_batch_along_a_trace(model):
    P = np.zeros((6, 4))
    P[:, 0] = np.linspace(60e3, 160e3, 6)
    P[:, 1] = np.linspace(160e3, 60e3, 6)
    S = model.mechanics_batch(P)
    ctl = softskin.Controller(model)
    p, q, ok = ctl.solve_batch(S, weights=[1, 1, 0, 0])
    assert p.shape == (6, 4) and q.shape == (6, 4) and ok.shape == (6,) and ok.dtype == np.bool_
    assert ok.all()
    np.testing.assert_allclose(q[:, :2], S[:, :2], atol=1e-7)
    ctl.reset()


def test_errors(model):
    with pytest.raises(ValueError, match=r"target: expected shape \(4,\)"):
        softskin.Controller(model).solve([1.0, 2.0])
    with pytest.raises(ValueError, match="target: weights must be finite and >= 0"):
        softskin.Controller(model).solve([1.0, 0, 1, 0], weights=[-1, 1, 1, 1])
    with pytest.raises(ValueError, match="regularization: must be finite and >= 0"):
        softskin.Controller(model, regularization=-1.0)

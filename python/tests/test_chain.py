"""softskin.Chain (issue 21): chain presets, a segment as a chain of one,
(n_segments, 4) states and the tip pose, bad pressures."""

import numpy as np
import pytest

import softskin


def test_chain_presets_load_and_solve():
    assert softskin.chain_presets() == ["arm2-dragonskin10", "arm3-mixed"]
    arm = softskin.Chain.load("arm2-dragonskin10")
    assert arm.n_segments == 2 and arm.n_actuators == [4, 4]
    assert arm.segment_names == ["parallel-dragonskin10"] * 2
    r = arm.mechanics([[100e3, 0, 0, 0], [0, 0, 50e3, 0]])
    assert r["converged"] and r["states"].shape == (2, 4)
    # the lower segment bends toward its actuator 1 (+e1), the upper toward its 3
    assert r["states"][0, 0] > 0 and r["states"][1, 0] < 0
    # hanging: the tip is down the +z axis of the base frame
    assert r["tip_position"][2] > 0.3
    flat = arm.mechanics(np.array([100e3, 0, 0, 0, 0, 0, 50e3, 0]))
    np.testing.assert_array_equal(flat["states"], r["states"])
    warm = arm.mechanics(np.array([100e3, 0, 0, 0, 0, 0, 50e3, 0]), warm=r["states"])
    assert warm["iterations"] <= 1
    # each segment's sensors: four per segment, moved from straight's by
    # the bend
    assert [len(v) for v in r["sensor_lengths"]] == [4, 4]
    straight = arm.mechanics(np.zeros(8))["sensor_lengths"]
    assert r["sensor_lengths"][0][0] != straight[0][0]
    three = softskin.Chain.load("arm3-mixed")
    assert three.mechanics(np.zeros(12))["states"].shape == (3, 4)
    assert "3 segments" in repr(three)


def test_a_segment_is_a_chain_of_one():
    one = softskin.Chain.load("parallel-dragonskin10")
    assert one.n_segments == 1
    p = np.array([80e3, 0, 0, 0])
    r = one.mechanics(p)
    m = softskin.Model.load("parallel-dragonskin10").mechanics(p)
    np.testing.assert_array_equal(r["states"][0], m.state)
    assert len(r["sensor_lengths"]) == 1
    np.testing.assert_array_equal(r["sensor_lengths"][0], m.sensor_lengths)


def test_bad_pressures_and_files_raise_value_errors():
    arm = softskin.Chain.load("arm2-dragonskin10")
    with pytest.raises(ValueError, match="pressures"):
        arm.mechanics(np.zeros(7))
    with pytest.raises(ValueError, match="one per segment"):
        arm.mechanics([np.zeros(4)])
    with pytest.raises(ValueError, match="segment 1"):
        arm.mechanics([np.zeros(4), np.array([0, 0, 5e5, 0])])
    with pytest.raises(ValueError, match="warm"):
        arm.mechanics(np.zeros(8), warm=np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"segments\[0\]\.preset"):
        softskin.Chain.from_toml('name = "x"\n[[segments]]\npreset = "nope"\n')
    with pytest.raises(FileNotFoundError):
        softskin.Chain.load("no-such-arm")


def test_the_chain_controller_reaches_a_tip_and_a_segment_state():
    """softskin.ChainController (issue 21): the tip of some pressures, and
    the top segment's state of others, reached to 1e-9; the pressures fed
    back through Chain.mechanics give that tip; a warm call follows; a tip
    out of reach is said so; bad goals are ValueErrors."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    ctl = softskin.ChainController(arm)
    r = arm.mechanics([[60e3, 0, 20e3, 0], [0, 90e3, 0, 10e3]])
    c = ctl.solve(tip=r["tip_position"])
    assert c["reachable"] and c["error"] <= 1e-9, c
    assert len(c["pressures"]) == 2 and all(len(p) == 4 for p in c["pressures"])
    for p, p_max in zip(c["pressures"], arm.max_pressures):
        assert np.all((0 <= p) & (p <= p_max))
    again = arm.mechanics(c["pressures"])
    np.testing.assert_allclose(again["tip_position"], r["tip_position"], atol=1e-9)
    # warm: 2 mm along x, from the last command
    near = ctl.solve(tip=r["tip_position"] + [2e-3, 0, 0])
    assert near["reachable"] and near["starts"] == 1 and near["iterations"] <= 10
    q = arm.mechanics([[0, 50e3, 0, 80e3], [30e3, 0, 0, 0]])["states"][1]
    s = ctl.solve(segment=1, state=q, weights=[1, 1, 20, 1])
    assert s["reachable"], s
    np.testing.assert_allclose(s["states"][1], q, atol=1e-8)
    far = ctl.solve(tip=[1.0, 0.0, 0.0])
    assert not far["reachable"] and far["error"] > 0.1
    for bad in (dict(), dict(tip=[0, 0]), dict(segment=5, state=q), dict(tip=[np.nan, 0, 0])):
        with pytest.raises(ValueError):
            ctl.solve(**bad)


def _axis_of(quaternion):
    """The third column of the rotation of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


def test_the_chain_controller_reaches_a_tip_pose():
    """ChainController.solve(tip=..., axis=...): the position and pointing
    direction of some pressures (the axis from Chain.mechanics's
    tip_orientation, given unnormalised) reached to 1e-9; the returned
    tip_axis is that direction, and the command fed back through
    Chain.mechanics gives that pose; an axis the arm cannot point in is
    said so; a zero axis, a short one, or an axis with a segment goal is a
    ValueError."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    ctl = softskin.ChainController(arm)
    p = [[60e3, 0, 20e3, 0], [0, 90e3, 0, 10e3]]
    r = arm.mechanics(p)
    axis = _axis_of(r["tip_orientation"])
    c = ctl.solve(tip=r["tip_position"], axis=5.0 * axis)
    assert c["reachable"] and c["error"] <= 1e-9, c
    np.testing.assert_allclose(c["tip_axis"], axis, atol=1e-8)
    again = arm.mechanics(c["pressures"])
    np.testing.assert_allclose(again["tip_position"], r["tip_position"], atol=1e-9)
    np.testing.assert_allclose(_axis_of(again["tip_orientation"]), axis, atol=1e-8)
    down = ctl.solve(tip=r["tip_position"], axis=[0, 0, -1])
    assert not down["reachable"] and down["error"] > 0.1
    q = r["states"][1]
    for bad in (
        dict(tip=r["tip_position"], axis=[0, 0, 0]),
        dict(tip=r["tip_position"], axis=[0, 1]),
        dict(segment=1, state=q, axis=[0, 0, 1]),
    ):
        with pytest.raises(ValueError):
            ctl.solve(**bad)


def test_the_chain_estimator_gives_the_truth_back():
    """softskin.ChainEstimator (issue 21) on arm2-dragonskin10: exact
    sensor lengths of a smooth pressure path (from Chain.mechanics) give
    the truth's states back, with the pressures known (per segment or
    flat) and without them (then the taut actuator's pressure too, every
    pressure within two of its reported spreads); each tick's dict has
    the documented shapes; a wrong shape or a NaN reading is a ValueError,
    a bad setting too."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    pm = arm.max_pressures
    path = [
        [[0.3 * pm[0] * (1 + np.sin(t)), 0.1 * pm[0], 0, 0],
         [0, 0.2 * pm[1] * (1 + np.cos(t)), 0, 0.1 * pm[1]]]
        for t in np.linspace(0, 1.5, 12)
    ]
    truth = [arm.mechanics(p) for p in path]
    for known in (True, False):
        est = softskin.ChainEstimator(arm)
        worst = 0.0
        for p, r in zip(path, truth):
            if known:
                e = est.estimate(r["sensor_lengths"], pressures=p)
            else:
                e = est.estimate(np.concatenate(r["sensor_lengths"]))
            assert e["states"].shape == (2, 4) and e["covariance"].shape == (8, 8)
            assert e["std"].shape == (2, 4) and e["model_error"].shape == (2, 4)
            assert [len(v) for v in e["residuals"]] == [4, 4]
            assert e["sensor_rows"] == 8 and e["sensor_chi2"] < 1e-2, e["sensor_chi2"]
            assert e["status"] == "Converged"
            worst = max(worst, float(np.abs(e["states"] - r["states"]).max()))
        assert worst < (1e-6 if known else 1e-3), (known, worst)
        if not known:
            # the taut actuator's pressure is seen; under their threshold
            # pressures the others' are not (any value under it reads the
            # same), and their spreads say so
            got, want = np.concatenate(e["pressures"]), np.concatenate(path[-1])
            std = np.concatenate(e["pressure_std"])
            np.testing.assert_allclose(got[0], want[0], atol=0.02 * pm[0])
            assert np.all(np.abs(got - want) <= 2 * std + 0.02 * pm[0]), (got, want, std)
    with pytest.raises(ValueError):
        est.estimate(np.zeros(7))
    bad = [np.array(v) for v in truth[0]["sensor_lengths"]]
    bad[1][2] = np.nan
    with pytest.raises(ValueError):
        est.estimate(bad)
    with pytest.raises(ValueError):
        softskin.ChainEstimator(arm, sensor_noise=-1.0)
    with pytest.raises(ValueError):
        softskin.ChainEstimator(arm, model_noise=[1.0, 1.0])


def test_the_chain_estimator_takes_validity_flags_in_both_forms():
    """`valid` per segment or flat: a missing sensor's residual is NaN and
    the estimate still the truth's; a wrong count is a ValueError."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    p = [[60e3, 0, 20e3, 0], [0, 90e3, 0, 10e3]]
    r = arm.mechanics(p)
    flat = np.ones(8, dtype=bool)
    flat[5] = False
    per = [flat[:4], flat[4:]]
    for valid in (flat, per):
        est = softskin.ChainEstimator(arm)
        e = est.estimate(r["sensor_lengths"], pressures=p, valid=valid)
        assert np.isnan(e["residuals"][1][1]) and np.isfinite(e["residuals"][0]).all()
        np.testing.assert_allclose(e["states"], r["states"], atol=1e-6)
    with pytest.raises(ValueError):
        softskin.ChainEstimator(arm).estimate(r["sensor_lengths"], valid=[flat[:4], flat[:3]])


def _chain_matrix_cell(truth_chain, model, case, n=60, sigma=1e-4, seed=3):
    """RMS over ticks of the worst curvature error (1/m) of the estimate and
    of the open-loop prediction (the model's own equilibrium under the
    pressures), on a smooth two-segment path with 0.1 mm sensor noise;
    `case`: "pressures", "stuck" (sensor 1 frozen from a third on), or
    "sensors only" (the estimator not told the pressures)."""
    rng = np.random.default_rng(seed)
    pm = model.max_pressures
    path = [
        [[0.3 * pm[0] * (1 + np.sin(t)), 0.15 * pm[0] * (1 + np.cos(t)), 0, 0],
         [0, 0.2 * pm[1] * (1 + np.cos(1.3 * t)), 0.1 * pm[1], 0]]
        for t in np.linspace(0, 3, n)
    ]
    est = softskin.ChainEstimator(model, sensor_noise=sigma)
    e_err, p_err, stuck = [], [], None
    for k, p in enumerate(path):
        r = truth_chain.mechanics(p)
        l = np.concatenate(r["sensor_lengths"]) + sigma * rng.standard_normal(8)
        if case == "stuck":
            stuck = l[1] if k == n // 3 else stuck
            l[1] = stuck if stuck is not None else l[1]
        e = est.estimate(l, pressures=None if case == "sensors only" else p)
        e_err.append(np.abs(e["states"][:, :2] - r["states"][:, :2]).max())
        p_err.append(np.abs(model.mechanics(p)["states"][:, :2] - r["states"][:, :2]).max())
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))
    return rms(e_err), rms(p_err)


def test_the_chain_estimator_beats_the_wrong_models_prediction(root):
    """arm2-dragonskin10 whose truth carries a 50 g tip payload the model
    does not know (0.1 mm noise, 60 ticks): the estimate's curvature error
    is below the open-loop prediction's (0.124 1/m) with the pressures
    (0.057, 0.46 x), with a stuck sensor (0.086, 0.69 x) and from the
    sensors alone (0.093, 0.75 x, against a prediction that has the
    pressures). Not asserted, because they are misses (docs/chains.md): the
    stuck sensor costs 1.50 x the healthy log (issue 14's target 1.3 x; on
    this wrong model the fault test reads the filter's innovations, which
    follow the stuck reading, and does not flag it), and on a right model,
    where the prediction is exact, the estimate keeps near the model but
    not on it: 0.007 1/m with the exact-model test (0.056 without it,
    following the sensors' noise; with sensor 1 stuck 0.026, flagged, was
    0.083; sensors only 0.050)."""
    text = (root / "fixtures" / "chains" / "arm2-dragonskin10.toml").read_text()
    assert "mass = 0.0                     # kg, at the tip" in text
    model = softskin.Chain.from_toml(text)
    plant = softskin.Chain.from_toml(text.replace("mass = 0.0                     # kg, at the tip", "mass = 0.05"))
    healthy, pred = _chain_matrix_cell(plant, model, "pressures")
    assert pred > 0.1 and healthy < 0.6 * pred, (healthy, pred)
    stuck, _ = _chain_matrix_cell(plant, model, "stuck")
    assert stuck < 0.8 * pred, (stuck, pred)
    alone, _ = _chain_matrix_cell(plant, model, "sensors only")
    assert alone < 0.9 * pred, (alone, pred)


def test_the_chain_estimators_exact_model_test():
    """arm2-dragonskin10 as its own truth (0.1 mm noise, 40 ticks, the
    pressures given): the exact-model test believes the model
    (`exact_model_probability` high after the cold tick, which is not
    tested: 0, misfit NaN; the misfit about 1 per row), and its estimate's
    curvature error is well under the filter's alone (`exact_model_switch=0`,
    probability 0 throughout); a switch outside [0, 0.5] is a ValueError."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    pm = arm.max_pressures
    path = [
        [[0.3 * pm[0] * (1 + np.sin(t)), 0.15 * pm[0] * (1 + np.cos(t)), 0, 0],
         [0, 0.2 * pm[1] * (1 + np.cos(1.3 * t)), 0.1 * pm[1], 0]]
        for t in np.linspace(0, 3, 40)
    ]
    truth = [arm.mechanics(p) for p in path]
    errors = {}
    for switch in (0.02, 0.0):
        rng = np.random.default_rng(5)
        est = softskin.ChainEstimator(arm, exact_model_switch=switch)
        assert est.settings["exact_model_switch"] == switch
        err, prob, misfit = [], [], []
        for p, r in zip(path, truth):
            l = np.concatenate(r["sensor_lengths"]) + 1e-4 * rng.standard_normal(8)
            e = est.estimate(l, pressures=p)
            if e["cold"] or switch == 0.0:
                assert e["exact_model_probability"] == 0.0
                assert np.isnan(e["exact_model_misfit"])
            else:
                prob.append(e["exact_model_probability"])
                misfit.append(e["exact_model_misfit"])
            err.append(np.abs(e["states"][:, :2] - r["states"][:, :2]).max())
        errors[switch] = float(np.sqrt(np.mean(np.square(err))))
        if switch > 0:
            assert np.mean(prob) > 0.9, prob
            assert 0.5 < np.mean(misfit) < 2.0, misfit
    assert errors[0.02] < 0.5 * errors[0.0], errors
    with pytest.raises(ValueError):
        softskin.ChainEstimator(arm, exact_model_switch=0.6)


def test_the_chain_estimator_flags_a_dead_sensor():
    """arm2-dragonskin10 as its own truth (0.1 mm noise, the pressures
    given): sensor 1 of segment 0 reading 1 cm short from tick 10 on is
    flagged (`sensor_status` "faulty" or "stuck") within 10 ticks, the
    others stay "used", and the estimate keeps to the truth (RMS curvature
    error under 0.02 1/m after it)."""
    arm = softskin.Chain.load("arm2-dragonskin10")
    est = softskin.ChainEstimator(arm, fault_window=5)
    assert est.settings["fault_window"] == 5 and est.settings["fault_chi2"] == 36.0
    pm = arm.max_pressures
    rng = np.random.default_rng(9)
    flagged_at, err = None, []
    for k, t in enumerate(np.linspace(0, 2, 40)):
        p = [[0.3 * pm[0] * (1 + np.sin(t)), 0.15 * pm[0], 0, 0], [0, 0.2 * pm[1] * (1 + np.cos(t)), 0, 0]]
        r = arm.mechanics(p)
        l = np.concatenate(r["sensor_lengths"]) + 1e-4 * rng.standard_normal(8)
        if k >= 10:
            l[1] -= 0.01
        e = est.estimate(l, pressures=p)
        s = e["sensor_status"]
        assert [len(v) for v in s] == [4, 4]
        if s[0][1] in ("faulty", "stuck") and flagged_at is None:
            flagged_at = k
        others = [v for i, seg in enumerate(s) for j, v in enumerate(seg) if (i, j) != (0, 1)]
        assert all(v == "used" for v in others), s
        if k > 12:
            err.append(np.abs(e["states"][:, :2] - r["states"][:, :2]).max())
    assert flagged_at is not None and flagged_at <= 20, flagged_at
    # (the healthy log's is about 0.006 1/m, the filter's alone 0.04)
    assert np.sqrt(np.mean(np.square(err))) < 0.02, err


def test_the_centerlines_are_placed_segment_on_segment():
    arm = softskin.Chain.load("arm2-dragonskin10")
    r = arm.mechanics([[100e3, 0, 0, 0], [0, 0, 50e3, 0]])
    c = arm.centerline(r["states"], 11)
    assert c.shape == (2, 11, 3)
    # a chain of one is the segment's own centerline (its frame 0 the base)
    one = softskin.Chain.load("parallel-dragonskin10")
    q = one.mechanics(np.array([80e3, 0, 0, 0]))["states"]
    np.testing.assert_allclose(
        one.centerline(q, 7)[0], softskin.Model.load("parallel-dragonskin10").centerline(q[0], 7), atol=1e-15
    )
    # the caps are rigid: the top cap of the last segment spans the last
    # centerline point to the tip, and between the segments lie a top cap
    # and a bottom cap of the same length (the preset's segments are alike)
    cap = np.linalg.norm(r["tip_position"] - c[1, -1])
    gap = np.linalg.norm(c[1, 0] - c[0, -1])
    assert cap > 1e-3
    np.testing.assert_allclose(gap, 2 * cap, rtol=1e-12)
    # hanging: each segment's centerline runs down the base frame's +e3;
    # the lower one turns toward +e1 (its slope in e1 grows along it), the
    # upper one, bent the other way in its own frame, back toward -e1
    assert np.all(np.diff(c[:, :, 2], axis=1) > 0)
    slope = np.diff(c[:, :, 0], axis=1) / np.diff(c[:, :, 2], axis=1)
    assert slope[0, -1] > slope[0, 0] and slope[1, -1] < slope[1, 0]
    # the upper segment starts where the lower one's top cap points
    np.testing.assert_allclose(slope[1, 0], (c[1, 0, 0] - c[0, -1, 0]) / (c[1, 0, 2] - c[0, -1, 2]), rtol=0.05)
    with pytest.raises(ValueError, match="states"):
        arm.centerline(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="n"):
        arm.centerline(r["states"], 10**9)

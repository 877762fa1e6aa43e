"""softskin.Estimator, softskin.estimate_batch."""
import numpy as np
import pytest

import softskin


@pytest.fixture(scope="module")
def run(model):
    P = np.zeros((11, 4))
    P[:, 0] = np.linspace(0, model.max_pressure, 11)
    S = model.mechanics_batch(P)
    return P, S, model.sensor_lengths(S, P)


def test_one_tick_with_pressures_recovers_the_state(model, run):
    P, S, L = run
    est = softskin.Estimator(model)
    assert est.last_state is None
    e = est.estimate(L[5], pressures=P[5])
    np.testing.assert_allclose(e.state, S[5], atol=1e-6)
    assert e.converged
    assert e.covariance.shape == (4, 4) and e.data_information.shape == (4, 4)
    np.testing.assert_allclose(e.covariance, e.covariance.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(e.covariance) >= -1e-12)
    assert e.residuals.shape == e.weights.shape == e.modelled_lengths.shape == (4,)
    assert e.flagged.dtype == np.bool_ and not e.flagged.any()
    assert e.sensor_status == ["used"] * 4
    assert e.standardised.shape == (4,) and np.all(np.abs(e.standardised) < 1e-3)
    # the given pressures fused with exact sensors: the same pressures, a
    # model that fits with no error
    assert e.pressures.shape == e.pressure_std.shape == (4,)
    np.testing.assert_allclose(e.pressures, P[5], atol=1.0)
    assert np.all(e.pressure_std > 0) and np.all(np.isfinite(e.pressure_std))
    assert e.model_error.shape == e.model_error_std.shape == (4,)
    np.testing.assert_allclose(e.model_error, 0.0, atol=1e-6)
    assert np.all(e.model_error_std >= 0)
    c = e.consistency
    assert set(c) == {"chi2", "rows", "window_mean", "fits"}
    assert c["rows"] == 4 and c["fits"] and 0 <= c["chi2"] < 1e-6
    # the model's own equilibrium under those pressures: the truth
    assert e.predicted is not None and e.predicted.shape == (4,)
    np.testing.assert_allclose(e.predicted, S[5], atol=1e-6)
    assert e.unconstrained_directions.shape == (4 - e.data_rank, 4)
    np.testing.assert_allclose(est.last_state, e.state)
    est.reset()
    assert est.last_state is None


def within(q, s, cov, share=0.1):
    # the prior carried from the previous tick pulls toward it: the estimate
    # may lag the truth by a small share of its own standard deviation
    sd = np.sqrt(np.diagonal(cov, axis1=-2, axis2=-1))
    assert np.all(np.abs(q - s) <= share * sd + 1e-5), (q - s, sd)


def test_a_series_of_ticks(model, run):
    P, S, L = run
    est = softskin.Estimator(model)
    for p, s, l in zip(P, S, L):
        e = est.estimate(l, pressures=p)
        within(e.state, s, e.covariance)
    # every tick alone (tracking=False, a cold start each): the model's prior
    # and the sensors agree
    est = softskin.Estimator(model, tracking=False)
    assert est.settings["tracking"] is False
    for p, s, l in zip(P, S, L):
        np.testing.assert_allclose(est.estimate(l, pressures=p).state, s, atol=1e-5)


def test_missing_sensor(model, run):
    P, S, L = run
    lengths = L[6].copy()
    lengths[2] = np.nan  # a missing sample, marked invalid
    e = softskin.Estimator(model).estimate(lengths, valid=[True, True, False, True], pressures=P[6])
    assert np.isnan(e.residuals[2]) and e.weights[2] == 0
    assert np.isnan(e.standardised[2]) and np.isfinite(e.standardised[[0, 1, 3]]).all()
    assert e.sensor_status == ["used", "used", "missing", "used"] and not e.flagged.any()
    assert e.consistency["rows"] == 3
    np.testing.assert_allclose(e.state, S[6], atol=1e-5)


def test_estimate_batch(model, run):
    P, S, L = run
    Q, C = softskin.estimate_batch(model, L, pressures=P)
    assert Q.shape == (11, 4) and C.shape == (11, 4, 4)
    within(Q, S, C)
    e = softskin.Estimator(model)
    first = e.estimate(L[0], pressures=P[0])
    np.testing.assert_allclose(Q[0], first.state, atol=1e-12)
    np.testing.assert_allclose(C[0], first.covariance, atol=1e-15)
    # without pressures the estimator still runs and returns finite states for most ticks
    Q2, C2 = softskin.estimate_batch(model, L)
    assert Q2.shape == (11, 4) and np.isfinite(Q2).all(axis=1).sum() >= 9
    # settings as keywords
    Q3, _ = softskin.estimate_batch(model, L, P, tracking=False, loss="cauchy")
    np.testing.assert_allclose(Q3, S, atol=1e-5)


def test_estimate_batch_returns_the_estimated_pressures_on_request(model, run):
    P, S, L = run
    Q, C = softskin.estimate_batch(model, L, pressures=P)
    # the same run, and the given pressures back
    Q4, C4, P4 = softskin.estimate_batch(model, L, pressures=P, return_pressures=True)
    np.testing.assert_array_equal(Q4, Q)
    np.testing.assert_array_equal(C4, C)
    assert P4.shape == (11, 4)
    np.testing.assert_allclose(P4, P, atol=1.0)
    # sensors only: the pressures of the ticks that converged in [0, P_max],
    # a failed tick NaN in all three
    Q2, C2 = softskin.estimate_batch(model, L)
    Q5, C5, P5 = softskin.estimate_batch(model, L, return_pressures=True)
    np.testing.assert_array_equal(Q5, Q2)
    ok = np.isfinite(Q5).all(axis=1)
    assert ok.sum() >= 3
    assert np.array_equal(np.isfinite(P5).all(axis=1), ok)
    assert np.array_equal(np.isnan(P5).all(axis=1), ~ok)
    assert np.all((P5[ok] >= 0) & (P5[ok] <= model.max_pressure))


def test_the_exact_model_probability_per_tick(model, run):
    P, S, L = run
    # readings with 0.1 mm noise of the model's own equilibria, pressures
    # given: the model is exact, and found so on the tracked ticks
    noisy = L + np.random.default_rng(1).normal(0.0, 1e-4, L.shape)

    def series(**kw):
        est = softskin.Estimator(model, **kw)
        es = [est.estimate(l, pressures=p) for p, l in zip(P, noisy)]
        return np.array([e.exact_model_probability for e in es]), np.array([e.state for e in es])

    on, q_on = series()
    assert np.all((on >= 0.0) & (on <= 1.0)), on
    assert on[0] == 0.0  # a cold start is not tested
    assert on[1:].min() > 0.5, on
    # the test off: 0 on every tick, and another estimate
    off, q_off = series(exact_model_switch=0.0)
    assert np.all(off == 0.0), off
    assert np.abs(q_on - q_off).max() > 1e-6
    # pressures unknown: not tested
    e = softskin.Estimator(model).estimate(noisy[5])
    assert e.exact_model_probability == 0.0
    # the batch takes the keyword: the same states as tick by tick
    for sw in [0.0, 0.3]:
        _, q = series(exact_model_switch=sw)
        qb, _ = softskin.estimate_batch(model, noisy, pressures=P, exact_model_switch=sw)
        np.testing.assert_allclose(qb, q, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="exact_model_switch"):
        softskin.estimate_batch(model, noisy, pressures=P, exact_model_switch=0.9)


def test_the_exact_model_misfit_per_tick(model, run):
    """Estimate.exact_model_misfit: about 1 per sensor row on readings with
    the noise the estimator assumes (0.1 mm) of the model's own equilibria;
    far above on readings 1 mm off; NaN where the tick is not tested."""
    P, S, L = run
    rng = np.random.default_rng(2)

    def misfits(readings):
        est = softskin.Estimator(model)
        return np.array([est.estimate(l, pressures=p).exact_model_misfit for p, l in zip(P, readings)])

    exact = misfits(L + rng.normal(0.0, 1e-4, L.shape))
    assert np.isnan(exact[0])  # a cold start is not tested
    assert 0.1 < np.nanmean(exact[1:]) < 3.0, exact
    off = misfits(L + 1e-3)
    assert np.nanmean(off[1:]) > 10 * np.nanmean(exact[1:]), (off, exact)
    assert np.isnan(softskin.Estimator(model).estimate(L[5]).exact_model_misfit)


def test_errors(model, run):
    P, S, L = run
    est = softskin.Estimator(model)
    with pytest.raises(ValueError, match=r"lengths: expected shape \(4,\), got \(3,\)"):
        est.estimate(L[0][:3])
    with pytest.raises(ValueError, match="sensor 1: length must be finite and > 0"):
        est.estimate([0.09, -1.0, 0.09, 0.09])
    with pytest.raises(TypeError, match="valid: expected an array of booleans"):
        est.estimate(L[0], valid=[1, 1, 1, 1])
    with pytest.raises(ValueError, match="sensor_noise: must be finite and > 0"):
        softskin.Estimator(model, sensor_noise=0.0)
    with pytest.raises(ValueError, match="model_error: expected 4 values"):
        softskin.Estimator(model, model_error=[1.0])
    with pytest.raises(ValueError, match="loss: expected"):
        softskin.Estimator(model, loss="l1")
    with pytest.raises(ValueError, match=r"pressures: expected 11 rows"):
        softskin.estimate_batch(model, L, pressures=P[:3])
    with pytest.raises(ValueError, match=r"expected shape \(N, 4\)"):
        softskin.estimate_batch(model, L[0])


def test_defaults_come_from_rust_and_keywords_override_them(model):
    d = softskin.Estimator(model).settings
    assert set(d) == {
        "sensor_noise", "model_error", "model_error_ticks", "model_error_pressure",
        "pressure_noise", "pressure_walk", "tracking", "fault_window", "fault_chi2", "drift_chi2",
        "readmit_chi2", "consistency_limit", "exact_model_switch", "loss", "loss_scale",
    }
    # None is the default, so passing it changes nothing
    assert softskin.Estimator(model, **{k: None for k in d}).settings == d
    given = {
        "sensor_noise": 2e-4, "model_error": [0.5, 0.4, 0.02, 0.1], "model_error_ticks": 7.0,
        "model_error_pressure": 1234.0, "pressure_noise": 321.0, "pressure_walk": 999.0,
        "tracking": not d["tracking"], "fault_window": 3, "fault_chi2": 50.0, "drift_chi2": 70.0,
        "readmit_chi2": 4.0, "consistency_limit": 2.5, "exact_model_switch": 0.3,
        "loss": "cauchy", "loss_scale": 2.0,
    }
    assert softskin.Estimator(model, **given).settings == given
    # a loss without a scale keeps the default scale
    assert softskin.Estimator(model, loss="cauchy").settings["loss_scale"] == d["loss_scale"]
    # the batch takes the same keywords
    with pytest.raises(ValueError, match="pressure_walk"):
        softskin.estimate_batch(model, np.full((2, 4), 0.09), pressure_walk=-1.0)


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"model_error": [1, 1, 0.01, -1]}, "model_error"),
        ({"model_error": [1, 1, 0.01, float("nan")]}, "model_error"),
        ({"model_error_ticks": 0.0}, "model_error_ticks"),
        ({"model_error_pressure": -1.0}, "model_error_pressure"),
        ({"pressure_noise": 0.0}, "pressure_noise"),
        ({"pressure_walk": float("inf")}, "pressure_walk"),
        ({"fault_window": 0}, "fault_window"),
        ({"fault_window": 17}, "fault_window"),
        ({"fault_window": -2}, "fault_window"),
        ({"fault_chi2": 0.0}, "fault_chi2"),
        ({"fault_chi2": 5.0, "readmit_chi2": 6.0}, "readmit_chi2"),
        ({"consistency_limit": -3.0}, "consistency_limit"),
        ({"exact_model_switch": -0.01}, "exact_model_switch"),
        ({"exact_model_switch": 0.6}, "exact_model_switch"),
        ({"exact_model_switch": float("nan")}, "exact_model_switch"),
        ({"loss_scale": 0.0}, "loss"),
    ],
)
def test_a_bad_setting_is_a_value_error_naming_it(model, kw, field):
    with pytest.raises(ValueError, match=field) as info:
        softskin.Estimator(model, **kw)
    # the message names the field at its start (after the settings prefix)
    assert str(info.value).split(": ", 1)[-1].startswith(field), str(info.value)


def test_pressures_unknown_are_estimated_within_their_bounds(model, run):
    P, S, L = run
    for i in [6, 8, 10]:
        e = softskin.Estimator(model).estimate(L[i])
        assert e.pressures.shape == e.pressure_std.shape == (4,)
        assert np.isfinite(e.pressures).all() and np.isfinite(e.pressure_std).all()
        assert np.all((e.pressures >= 0) & (e.pressures <= model.max_pressure)), e.pressures
        # the sensors are explained: the state is pinned where they see it
        # (within 0.1 sigma: the model error's prior pulls; softskin-core's
        # noise_free_round_trip_from_the_sensors_alone)
        np.testing.assert_allclose(e.modelled_lengths, L[i], atol=1e-5)
        assert e.consistency["fits"]
        # the driven actuator is found (the parallel skin leaves the common
        # pressure of the others weakly observed)
        assert abs(e.pressures[0] - P[i, 0]) < 0.05 * model.max_pressure, (e.pressures, P[i])


def test_a_stuck_sensor_is_left_out(model, run):
    P, S, L = run

    def track(noise=0.0, **kw):
        est = softskin.Estimator(model, **kw)
        rng = np.random.default_rng(3)
        for p, l in zip(P, L):
            l = l.copy()
            # sensor 1 stops moving from the first tick (with `noise`, its
            # reading keeps that much noise: stuck in the skin, not frozen)
            l[1] = L[0, 1] + noise * rng.normal()
            e = est.estimate(l, pressures=p)
        return e

    e = track()
    # its reading stands still while the model's prediction moves: stuck
    assert e.sensor_status == ["used", "stuck", "used", "used"]
    assert e.flagged.tolist() == [False, True, False, False] and e.weights[1] == 0
    # left out, it is still tested (against the prediction) and disagrees
    assert np.isfinite(e.standardised[1]) and abs(e.standardised[1]) > 3
    assert e.consistency["rows"] == 3 and e.consistency["fits"]
    # a frozen reading needs no threshold: with the innovation tests and
    # the exact-model test off it is still left out (its repeats are stale
    # samples, then the frozen-reading rule finds it stuck)
    off = dict(fault_chi2=1e12, drift_chi2=1e12, exact_model_switch=0.0)
    frozen_off = track(**off)
    assert frozen_off.sensor_status == ["used", "stuck", "used", "used"]
    np.testing.assert_allclose(frozen_off.state, S[-1], atol=1e-4)
    # stuck with its noise (0.1 mm): flagged by the defaults, the model fits;
    # with the tests off it stays in, pulls the estimate away and the model
    # no longer fits
    noisy = track(noise=1e-4)
    assert noisy.flagged.tolist() == [False, True, False, False], noisy.sensor_status
    assert noisy.consistency["fits"]
    kept = track(noise=1e-4, **off)
    assert kept.sensor_status == ["used"] * 4 and not kept.flagged.any()
    assert not kept.consistency["fits"]
    assert kept.consistency["window_mean"] > noisy.consistency["window_mean"]
    err, err_kept = np.linalg.norm(noisy.state - S[-1]), np.linalg.norm(kept.state - S[-1])
    assert err < 0.5 * err_kept, (err, err_kept)


@pytest.mark.parametrize("log", ["parallel-dragonskin10-sweep", "twisting-dragonskin10-sweep"])
def test_identical_rows_give_equal_finite_estimates(root, log):
    # issue 13: one row of a fixture log repeated 12 times gave NaN for 6 of
    # them (every warm tick), with and without the pressures
    data = softskin.read_log(root / "fixtures" / "logs" / f"{log}.mcap")
    model = data["model"] or softskin.Model.load(log.rsplit("-", 1)[0])
    lengths = data["/skin/sensors"]["lengths"]
    pressures = data["/skin/pressures"]["pressures"]
    for i in [0, len(lengths) // 2]:
        L = np.repeat(lengths[i : i + 1], 12, axis=0)
        P = np.repeat(pressures[i : i + 1], 12, axis=0)
        for kw in [{}, {"pressures": P}]:
            Q, C = softskin.estimate_batch(model, L, **kw)
            assert np.isfinite(Q).all(), (log, i, kw.keys(), np.isnan(Q).any(axis=1))
            # the same data again: the filter takes it as new evidence and
            # moves, by less than half the first tick's spread per tick from
            # the fifth tick on with the pressures, and within three of it
            # without (softskin-core's
            # identical_consecutive_samples_give_equal_finite_estimates)
            sd = np.sqrt(np.diagonal(C[0]))
            if kw:
                steps = np.abs(Q[5:] - Q[4:-1])
                assert np.all(steps <= 0.5 * sd + 1e-9), (log, i, steps, sd)
            else:
                assert np.all(np.abs(Q - Q[0]) <= 3.0 * sd + 1e-9), (log, i, Q - Q[0], sd)
    # a tick-by-tick Estimator agrees with the batch, tick for tick
    L = np.repeat(lengths[:1], 12, axis=0)
    Q, _ = softskin.estimate_batch(model, L)
    est = softskin.Estimator(model)
    np.testing.assert_array_equal([est.estimate(l).state for l in L], Q)


def _with_section(model, **section):
    d = model.to_dict()
    d["estimator"] = section
    return softskin.Model.from_dict(d)


def test_the_models_estimator_section_gives_the_defaults_and_keywords_override_it(model, run):
    P, S, L = run
    assert model.estimator is None
    d = softskin.Estimator(model).settings
    section = {"sensor_noise": 3e-4, "model_error": [0.5, 0.4, 0.02, 0.1], "model_error_ticks": 7.0,
               "fault_window": 8, "exact_model_switch": 0.1}
    cal = _with_section(model, **section)
    assert cal.estimator == section
    # written back with the model, and read again
    assert softskin.Model.from_toml(cal.to_toml()).estimator == section
    assert cal.to_dict()["estimator"] == section
    s = softskin.Estimator(cal).settings
    for k, v in section.items():
        assert s[k] == v, k
    # keys the section leaves out keep the Rust defaults
    assert {k: v for k, v in s.items() if k not in section} == {
        k: v for k, v in d.items() if k not in section
    }
    # a keyword wins over the section; None still means "the model's"
    s = softskin.Estimator(cal, model_error_ticks=50.0, sensor_noise=None, tracking=False).settings
    assert s["model_error_ticks"] == 50.0 and s["sensor_noise"] == 3e-4 and s["tracking"] is False
    assert s["model_error"] == section["model_error"]
    # the batch takes the same defaults: the same as an Estimator given them
    # as keywords, and not the same as the plain model's
    Q, _ = softskin.estimate_batch(cal, L, pressures=P)
    Q_kw, _ = softskin.estimate_batch(model, L, pressures=P, **section)
    Q_plain, _ = softskin.estimate_batch(model, L, pressures=P)
    np.testing.assert_array_equal(Q, Q_kw)
    assert np.abs(Q - Q_plain).max() > 0
    # and keywords override the section there too: back to the plain run
    Q_back, _ = softskin.estimate_batch(cal, L, pressures=P, **{k: d[k] for k in section})
    np.testing.assert_array_equal(Q_back, Q_plain)


@pytest.mark.parametrize(
    "section, field",
    [
        ({"model_error": [1.0, 1.0]}, "estimator.model_error"),
        ({"model_error": [1.0, 1.0, 0.01, -1.0]}, "estimator.model_error"),
        ({"fault_window": 0}, "estimator.fault_window"),
        ({"pressure_noise": -5.0}, "estimator.pressure_noise"),
        ({"exact_model_switch": 0.7}, "estimator.exact_model_switch"),
    ],
)
def test_a_bad_estimator_section_is_refused_naming_the_field(model, section, field):
    with pytest.raises(ValueError, match=field):
        _with_section(model, **section)


def test_an_unknown_key_in_the_estimator_section_is_refused(model):
    with pytest.raises(ValueError, match="sensor_nosie"):
        _with_section(model, sensor_nosie=1e-4)

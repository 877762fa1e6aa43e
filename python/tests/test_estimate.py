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
    assert e.predicted is not None and e.predicted.shape == (4,)
    assert e.unconstrained_directions.shape == (4 - e.data_rank, 4)
    np.testing.assert_allclose(est.last_state, e.state)
    est.reset()
    assert est.last_state is None


def within(q, s, cov, share=0.1):
    # the random-walk prior pulls toward the previous tick: the estimate may
    # lag the truth by a small share of its own standard deviation
    sd = np.sqrt(np.diagonal(cov, axis1=-2, axis2=-1))
    assert np.all(np.abs(q - s) <= share * sd + 1e-5), (q - s, sd)


def test_a_series_of_ticks(model, run):
    P, S, L = run
    est = softskin.Estimator(model)
    for p, s, l in zip(P, S, L):
        e = est.estimate(l, pressures=p)
        within(e.state, s, e.covariance)
    # every tick alone (no random walk): the mechanics prior and the sensors agree
    est = softskin.Estimator(model, process_noise=None)
    for p, s, l in zip(P, S, L):
        np.testing.assert_allclose(est.estimate(l, pressures=p).state, s, atol=1e-5)


def test_missing_sensor(model, run):
    P, S, L = run
    lengths = L[6].copy()
    lengths[2] = np.nan  # a missing sample, marked invalid
    e = softskin.Estimator(model).estimate(lengths, valid=[True, True, False, True], pressures=P[6])
    assert np.isnan(e.residuals[2]) and e.weights[2] == 0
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
    Q3, _ = softskin.estimate_batch(model, L, P, process_noise=None, loss="cauchy")
    np.testing.assert_allclose(Q3, S, atol=1e-5)


def test_errors(model, run):
    P, S, L = run
    est = softskin.Estimator(model)
    with pytest.raises(ValueError, match=r"lengths: expected shape \(4,\), got \(3,\)"):
        est.estimate(L[0][:3])
    with pytest.raises(ValueError, match="sensor 1: length must be finite and > 0"):
        est.estimate([0.09, -1.0, 0.09, 0.09])
    with pytest.raises(TypeError, match="valid: expected an array of booleans"):
        est.estimate(L[0], valid=[1, 1, 1, 1])
    with pytest.raises(ValueError, match="sensor_noise must be finite and > 0"):
        softskin.Estimator(model, sensor_noise=0.0)
    with pytest.raises(ValueError, match="process_noise: expected 4 values"):
        softskin.Estimator(model, process_noise=[1.0])
    with pytest.raises(ValueError, match="loss: expected"):
        softskin.Estimator(model, loss="l1")
    with pytest.raises(ValueError, match=r"pressures: expected 11 rows"):
        softskin.estimate_batch(model, L, pressures=P[:3])
    with pytest.raises(ValueError, match=r"expected shape \(N, 4\)"):
        softskin.estimate_batch(model, L[0])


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
            # the same data and a prior centred on the last estimate: the same MAP
            sd = np.sqrt(np.diagonal(C, axis1=-2, axis2=-1))
            assert np.all(np.abs(Q - Q[0]) <= 1e-2 * sd + 1e-9), (log, i, Q - Q[0], sd)
    # a tick-by-tick Estimator agrees
    est = softskin.Estimator(model)
    states = [est.estimate(lengths[0]).state for _ in range(12)]
    np.testing.assert_allclose(states, np.repeat(states[:1], 12, axis=0), atol=1e-6)

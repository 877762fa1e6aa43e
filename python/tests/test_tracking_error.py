"""softskin.tracking_error: seed 000 eq. 20 over a run, computed in Rust
(the rule replay and diagnose use): each sample's mean distance over its
visible markers, then the mean over samples, over l_max. Checked against a
direct numpy computation of that rule on random data with NaN-masked
markers, against the pooled figure it must not be, and on bad input."""
import numpy as np
import pytest

import softskin


def per_sample_rule(model_points, tracked, l_max):
    """The rule in numpy, written independently: a marker is visible when
    all its tracked coordinates are finite; a sample's error is the mean
    distance over its visible markers over l_max (NaN with none)."""
    out = np.full(len(tracked), np.nan)
    for i, (m, t) in enumerate(zip(model_points, tracked)):
        seen = np.isfinite(t).all(axis=1)
        if seen.any():
            out[i] = np.linalg.norm(m[seen] - t[seen], axis=1).mean() / l_max
    return out


@pytest.fixture
def run():
    rng = np.random.default_rng(18)
    n, k = 200, 8
    model_points = rng.normal(0.0, 0.02, (n, k, 3))
    tracked = model_points + rng.normal(0.0, 2e-3, (n, k, 3))
    # each sample hides a random number of markers, by one coordinate: the
    # even samples 0 to 3, the odd ones, 5 mm further off, 4 to all 8 (so
    # pooling the marker pairs would weigh the far samples less)
    for i in range(n):
        count = rng.integers(4, k + 1) if i % 2 else rng.integers(0, 4)
        hidden = rng.choice(k, size=count, replace=False)
        tracked[i, hidden, rng.integers(0, 3)] = np.nan
        if i % 2:
            tracked[i] += 5e-3
    return model_points, tracked, 0.067


def test_agrees_with_numpy_per_sample_rule(run):
    model_points, tracked, l_max = run
    err, per_sample = softskin.tracking_error(model_points, tracked, l_max)
    expected = per_sample_rule(model_points, tracked, l_max)
    assert per_sample.shape == (len(tracked),) and per_sample.dtype == np.float64
    # the same samples have no value (no marker seen)...
    assert np.array_equal(np.isnan(per_sample), np.isnan(expected))
    assert 0 < np.isnan(expected).sum() < len(expected)
    # ...and the others the same value
    np.testing.assert_allclose(per_sample, expected, rtol=1e-13, equal_nan=True)
    assert err == pytest.approx(np.nanmean(expected), rel=1e-13)
    # the run's figure is not the pooled mean over every visible marker pair
    seen = np.isfinite(tracked).all(axis=2)
    pooled = np.linalg.norm(model_points - tracked, axis=2)[seen].mean() / l_max
    assert err > 1.1 * pooled, (err, pooled)


def test_a_sample_the_model_did_not_answer_is_left_out(run):
    model_points, tracked, l_max = run
    seen = np.isfinite(tracked[0]).all(axis=1)
    assert seen.any()
    m = model_points.copy()
    m[0, np.argmax(seen), 1] = np.nan
    err, per_sample = softskin.tracking_error(m, tracked, l_max)
    assert np.isnan(per_sample[0])
    rest = per_sample_rule(model_points, tracked, l_max)[1:]
    assert err == pytest.approx(np.nanmean(rest), rel=1e-13)
    # nothing visible at all: no figure
    err, per_sample = softskin.tracking_error(m[:3], np.full((3, 8, 3), np.nan), l_max)
    assert np.isnan(err) and np.isnan(per_sample).all()


def test_one_marker_per_sample_is_the_mean_distance():
    a = np.zeros((4, 1, 3))
    b = np.array([[[1e-3, 0, 0]], [[0, 2e-3, 0]], [[0, 0, 3e-3]], [[0, 0, 0]]])
    err, per_sample = softskin.tracking_error(a, b, 0.01)
    np.testing.assert_allclose(per_sample, [0.1, 0.2, 0.3, 0.0], atol=1e-15)
    assert err == pytest.approx(0.15, rel=1e-15)


@pytest.mark.parametrize(
    "model_shape, tracked_shape, name",
    [
        ((5, 8), (5, 8), "model_points"),
        ((5, 8, 2), (5, 8, 2), "model_points"),
        ((2, 5, 8, 3), (2, 5, 8, 3), "model_points"),
        ((5, 8, 3), (5, 7, 3), "tracked_points"),
        ((5, 8, 3), (4, 8, 3), "tracked_points"),
        ((5, 8, 3), (5, 8), "tracked_points"),
    ],
)
def test_bad_shapes_name_the_argument(model_shape, tracked_shape, name):
    with pytest.raises(ValueError, match=rf"^{name}: expected"):
        softskin.tracking_error(np.zeros(model_shape), np.zeros(tracked_shape), 0.05)


@pytest.mark.parametrize("l_max", [0.0, -0.05, np.nan, np.inf])
def test_bad_l_max_is_named(l_max):
    with pytest.raises(ValueError, match=r"^l_max: must be finite and > 0"):
        softskin.tracking_error(np.zeros((2, 3, 3)), np.zeros((2, 3, 3)), l_max)


def test_non_real_points_are_a_type_error():
    with pytest.raises(TypeError, match="tracked_points"):
        softskin.tracking_error(np.zeros((2, 3, 3)), np.full((2, 3, 3), "x"), 0.05)

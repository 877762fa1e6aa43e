"""softskin.Model: loading, round trips, mechanics, lengths, points, errors."""
import json
import threading
import time

import numpy as np
import pytest

import softskin


def sweep_pressures(m, actuator=0, steps=10):
    P = np.zeros((steps + 1, m.n_actuators))
    P[:, actuator] = np.linspace(0.0, m.max_pressure, steps + 1)
    return P


@pytest.mark.parametrize("name", softskin.presets())
def test_every_preset_loads_and_solves(name):
    m = softskin.Model.load(name)
    assert m.name == name and m.n_actuators == 4 and m.n_sensors == 4 and m.n_paths == 4
    r = m.mechanics(np.full(m.n_actuators, 0.5 * m.max_pressure))
    assert r.converged and r.status == "Converged" and r.residual <= 1e-12
    assert r.state.shape == (4,) and r.state.dtype == np.float64
    assert r.sensor_lengths.shape == (m.n_sensors,)
    assert r.tensions.shape == (m.n_paths,)
    np.testing.assert_allclose(r.tensions, r.actuator_tensions + r.sensor_tensions, atol=1e-12)


def test_mechanics_result(model):
    r = model.mechanics([100e3, 0, 0, 0])
    kx, ky, lam, alpha = r.state
    assert kx > 0.5 and abs(ky) < 0.1 * kx and 0.9 < lam < 1.0  # bends toward +e1, compresses
    assert r.iterations >= 1 and r.evaluations >= r.iterations
    assert r.warnings == []
    np.testing.assert_array_equal(r.pressures, [100e3, 0, 0, 0])
    # the modelled sensor lengths at the equilibrium are the equilibrium's
    np.testing.assert_allclose(model.sensor_lengths(r.state, r.pressures), r.sensor_lengths, rtol=0, atol=1e-12)
    # sensor 1 (under the inflated actuator) shortens most
    assert np.argmin(r.sensor_lengths) == 0
    assert "converged=True" in repr(r)


def test_warm_start_gives_the_same_equilibrium(model):
    a = model.mechanics([120e3, 0, 30e3, 0])
    b = model.mechanics([120e3, 0, 30e3, 0], warm=model.mechanics([110e3, 0, 30e3, 0]).state)
    np.testing.assert_allclose(a.state, b.state, atol=1e-10)


def test_batch_matches_single_solves(model):
    rng = np.random.default_rng(5)
    P = rng.uniform(0, model.max_pressure, size=(40, 4))
    S = model.mechanics_batch(P)
    assert S.shape == (40, 4) and S.dtype == np.float64
    for p, s in zip(P[:5], S[:5]):
        np.testing.assert_allclose(s, model.mechanics(p).state, atol=1e-9)
    np.testing.assert_allclose(model.mechanics_batch(P, warm_start=False), S, atol=1e-9)


def test_batch_of_zero_rows(model):
    assert model.mechanics_batch(np.zeros((0, 4))).shape == (0, 4)


def test_non_contiguous_and_integer_inputs_are_accepted(model):
    P = sweep_pressures(model)
    wide = np.zeros((P.shape[0], 8))
    wide[:, ::2] = P
    view = wide[:, ::2]
    assert not view.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(model.mechanics_batch(view), model.mechanics_batch(P))
    np.testing.assert_array_equal(model.mechanics_batch(np.asfortranarray(P)), model.mechanics_batch(P))
    np.testing.assert_array_equal(model.mechanics([100000, 0, 0, 0]).state, model.mechanics([100e3, 0.0, 0.0, 0.0]).state)
    np.testing.assert_array_equal(
        model.mechanics(np.array([100e3, 0, 0, 0], dtype=np.float32)).state, model.mechanics([100e3, 0, 0, 0]).state
    )
    assert model.mechanics((0, 0, 0, 0)).converged


@pytest.mark.parametrize(
    "bad, exc, text",
    [
        ([1.0, 2.0, 3.0], ValueError, "pressures: expected shape (4,), got (3,)"),
        (np.zeros((2, 4)), ValueError, "pressures: expected shape (4,), got (2, 4)"),
        ([1j, 0, 0, 0], TypeError, "pressures: expected an array of real numbers"),
        (["a", "b", "c", "d"], TypeError, "pressures: expected an array of real numbers"),
        ([True, False, False, False], TypeError, "got dtype bool"),
        ([np.nan, 0, 0, 0], ValueError, "pressure 0 is not finite"),
    ],
)
def test_bad_pressures_raise_clear_errors(model, bad, exc, text):
    with pytest.raises(exc) as e:
        model.mechanics(bad)
    assert text in str(e.value)


def test_bad_batch_shapes(model):
    with pytest.raises(ValueError, match=r"expected shape \(N, 4\), got \(4,\)"):
        model.mechanics_batch(np.zeros(4))
    with pytest.raises(ValueError, match=r"pressures\[1\]: pressure 2 is not finite"):
        model.mechanics_batch([[0, 0, 0, 0], [0, 0, np.inf, 0]])
    with pytest.raises(ValueError, match=r"state: expected shape \(4,\) or \(N, 4\)"):
        model.top_points(np.zeros(3))
    with pytest.raises(ValueError, match="lambda > 0"):
        model.sensor_lengths([0, 0, 0, 0])


def test_convergence_failure_is_an_exception_or_a_flag(model):
    assert issubclass(softskin.ConvergenceError, RuntimeError)
    # an absurd pressure: far past the actuators' fitted range
    p = [50 * model.max_pressure, 0, 0, 0]
    try:
        r = model.mechanics(p)
    except softskin.ConvergenceError as e:
        assert "did not converge" in str(e)
        r = model.mechanics(p, strict=False)
        assert not r.converged and r.status != "Converged"
        assert np.isnan(model.mechanics_batch([p])).all()
        with pytest.raises(softskin.ConvergenceError, match=r"pressures\[0\]"):
            model.mechanics_batch([p], strict=True)
    else:  # converged after all: then it is honest about it
        assert r.converged


def test_sensor_lengths_shapes(model):
    P = sweep_pressures(model)
    S = model.mechanics_batch(P)
    L = model.sensor_lengths(S, P)
    assert L.shape == (P.shape[0], 4)
    np.testing.assert_allclose(L[3], model.mechanics(P[3]).sensor_lengths, atol=1e-12)
    # one pressure row for many states, and the default of zero pressure
    assert model.sensor_lengths(S, P[0]).shape == (P.shape[0], 4)
    np.testing.assert_allclose(model.sensor_lengths(S[0]), model.sensor_lengths(S[0], np.zeros(4)))


def test_top_points(model):
    straight = np.array([0.0, 0.0, 1.0, 0.0])
    X = model.top_points(straight)
    assert X.shape == (8, 3)
    np.testing.assert_allclose(np.hypot(X[:, 0], X[:, 1]), model.radius, atol=1e-15)
    np.testing.assert_allclose(X[:, 2], model.length + 2 * model.cap_length, atol=1e-15)
    np.testing.assert_allclose(X[0], [model.radius, 0, X[0, 2]], atol=1e-15)
    np.testing.assert_allclose(model.top_points(straight, model.rim_markers(8)), X)
    centre = model.top_points(straight, [[0.0, 0.0]])
    assert centre.shape == (1, 3)
    S = model.mechanics_batch(sweep_pressures(model))
    XX = model.top_points(S)
    assert XX.shape == (S.shape[0], 8, 3)
    np.testing.assert_allclose(XX[4], model.top_points(S[4]))
    # bending toward +e1 moves the top cap toward +e1
    assert XX[-1, :, 0].mean() > 0.01
    line = model.centerline(S[-1], 5)
    assert line.shape == (5, 3)
    np.testing.assert_allclose(line[0], [0, 0, model.cap_length], atol=1e-15)


def test_sensitivity_matches_finite_differences(model):
    p = np.array([100e3, 0, 20e3, 0])
    r = model.mechanics(p)
    J = model.sensitivity(r.state, p)
    assert J.shape == (4, 4)
    h = 10.0
    dp = p.copy()
    dp[0] += h
    fd = (model.mechanics(dp, warm=r.state).state - r.state) / h
    np.testing.assert_allclose(J[:, 0], fd, rtol=1e-3, atol=1e-9)


def test_round_trips(model, tmp_path):
    d = model.to_dict()
    assert d["name"] == "parallel-dragonskin10" and len(d["paths"]) == 4
    json.dumps(d)  # plain JSON types
    m2 = softskin.Model.from_dict(d)
    assert m2.to_dict() == d
    assert softskin.Model.from_toml(model.to_toml()).to_dict() == d
    assert softskin.Model.from_json(model.to_json()).to_dict() == d
    for suffix in (".toml", ".json"):
        path = tmp_path / f"m{suffix}"
        model.save(path)
        assert softskin.Model.load(path).to_dict() == d
        assert softskin.Model.load(str(path)).to_dict() == d
    np.testing.assert_array_equal(m2.mechanics([1e5, 0, 0, 0]).state, model.mechanics([1e5, 0, 0, 0]).state)


def test_with_features(model):
    f = model.features
    assert f.pop("gravity_model") == "lumped"
    assert not f.pop("strain_stiffening") and all(f.values())
    c = model.with_features(gravity=False, sensor_forces=False, interface=False, sensor_plasticity=False)
    assert c.features == {
        "compressibility": True,
        "gravity": False,
        "sensor_forces": False,
        "interface": False,
        "sensor_plasticity": False,
        "twist": True,
        "strain_stiffening": False,
        "gravity_model": "lumped",
    }
    assert model.features["gravity"]  # the original is unchanged
    assert not np.allclose(c.mechanics([1e5, 0, 0, 0]).state, model.mechanics([1e5, 0, 0, 0]).state)
    prev = model.with_features(compressibility=False, twist=False)
    assert prev.mechanics([1e5, 0, 0, 0]).state[2] == 1.0
    with pytest.raises(ValueError, match='unknown feature "colour"'):
        model.with_features(colour=True)


def test_with_set_strain_stiffening_bends_less(model):
    stiff = model.with_set("features.strain_stiffening=true").with_set("body.yeoh=[36e3, 72e3, 0]")
    assert stiff.features["strain_stiffening"]
    k = lambda m: float(np.hypot(*m.mechanics([model.max_pressure, 0, 0, 0]).state[:2]))
    assert k(stiff) < k(model)
    with pytest.raises(ValueError, match="features.colour"):
        model.with_set("features.colour=true")
    with pytest.raises(ValueError, match="body.mass"):
        model.with_set("body.mass=-1")


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="neither a preset nor.*parallel-dragonskin10"):
        softskin.Model.load("parallel-dragonskin1")
    with pytest.raises(OSError):
        softskin.Model.load(tmp_path)  # a directory
    bad = tmp_path / "bad.toml"
    bad.write_text("name = ")
    with pytest.raises(ValueError, match="invalid TOML model file"):
        softskin.Model.load(bad)


def test_a_name_that_is_neither_a_preset_nor_a_file_lists_the_presets(tmp_path):
    # issue 13: a typo in a preset name said only "No such file or directory"
    for arg in ["parallel-dragonskn10", str(tmp_path / "missing.toml")]:
        with pytest.raises(FileNotFoundError) as e:
            softskin.Model.load(arg)
        msg = str(e.value)
        assert msg.startswith(f'"{arg}" is neither a preset nor an existing model file; the presets are '), msg
        assert all(name in msg for name in softskin.presets()), msg
        assert "os error" not in msg
    # diagnose's model= says the same, with the argument's name (one rule, in softskin-model)
    with pytest.raises(FileNotFoundError, match=r'model: "parallel-dragonskn10" is neither a preset nor an existing model file.*twisting-ecoflex0050'):
        softskin.diagnose(pressures=np.zeros((3, 4)), sensors=np.full((3, 4), 0.09),
                          markers=np.zeros((3, 1, 3)), marker_refs=np.zeros((1, 2)),
                          model="parallel-dragonskn10")


def test_physically_meaningless_models_name_the_field(model):
    # issue 13: accepted without a word before
    d = model.to_dict()
    for p in d["paths"]:
        p["sensor"]["ogden_mu"] = [-v for v in p["sensor"]["ogden_mu"]]
    with pytest.raises(ValueError, match=r"paths\[0\]\.sensor\.ogden_mu: the sensor law is not stable.*E0"):
        softskin.Model.from_dict(d)
    d = model.to_dict()
    d["paths"][1]["sensor"]["ogden_alpha"] = [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match=r"paths\[1\]\.sensor\.ogden_alpha: must not all be 0"):
        softskin.Model.from_dict(d)
    d = model.to_dict()
    d["paths"][3]["actuator"]["coefficients"] = [0.0] * 5
    with pytest.raises(ValueError, match=r"paths\[3\]\.actuator\.coefficients: must not all be 0.*no force"):
        softskin.Model.from_dict(d)
    # the same through with_set and TOML text
    with pytest.raises(ValueError, match=r"paths\[2\]\.actuator\.coefficients"):
        model.with_set("paths[2].actuator.coefficients=[0, 0, 0, 0, 0]")
    text = model.to_toml().replace("ogden_alpha = [7.8766, 0.6886, 0.6886]", "ogden_alpha = [0.0, 0.0, 0.0]", 1)
    assert text != model.to_toml()
    with pytest.raises(ValueError, match=r"paths\[0\]\.sensor\.ogden_alpha"):
        softskin.Model.from_toml(text)


def test_invalid_values_name_the_field(model):
    d = model.to_dict()
    d["paths"][2]["sensor"]["width"] = 0
    with pytest.raises(ValueError, match=r"paths\[2\]\.sensor\.width: must be > 0, got 0"):
        softskin.Model.from_dict(d)
    d = model.to_dict()
    d["colour"] = "red"
    with pytest.raises(ValueError, match="unknown field `colour`"):
        softskin.Model.from_dict(d)
    with pytest.raises(TypeError):
        softskin.Model.from_dict([1, 2])  # type: ignore[arg-type]


def test_batch_releases_the_gil(model):
    # another Python thread runs while a batch solves in Rust (it could not if
    # the call held the GIL), and concurrent batches agree with a lone one
    P = np.random.default_rng(1).uniform(0, model.max_pressure, size=(20000, 4))
    stop = threading.Event()
    stamps = []

    def count():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    t0 = time.perf_counter()
    ref = model.mechanics_batch(P)
    t1 = time.perf_counter()
    stop.set()
    t.join()
    assert any(t0 < s < t1 for s in stamps)

    out = {}

    def work(k):
        out[k] = model.mechanics_batch(P[:2000])

    ts = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for th in ts:
        th.start()
    for th in ts:
        th.join()
    for k in range(2):
        np.testing.assert_array_equal(out[k], ref[:2000])


def test_the_gravity_model_is_a_named_feature(model):
    """Issue 20: `gravity_model` takes "lumped" or "distributed" (a str,
    the other features bools); the distributed weight compresses the
    upright segment at rest by half as much."""
    d = model.with_features(gravity_model="distributed")
    assert d.features["gravity_model"] == "distributed"
    q_l = model.mechanics([0.0, 0.0, 0.0, 0.0]).state
    q_d = d.mechanics([0.0, 0.0, 0.0, 0.0]).state
    assert 1.0 - q_d[2] < 1.0 - q_l[2]
    with pytest.raises(ValueError, match="gravity_model"):
        model.with_features(gravity_model="spread")
    with pytest.raises(ValueError, match="expected a str"):
        model.with_features(gravity_model=True)
    with pytest.raises(ValueError, match="expected a bool"):
        model.with_features(gravity="yes")

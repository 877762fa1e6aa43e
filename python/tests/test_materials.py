"""softskin.materials: the host silicones' hyperelastic laws on floats and arrays."""
import numpy as np
import pytest

import softskin
import softskin.materials as sm


def test_names_and_presets():
    names = sm.names()
    assert names == ["ecoflex0050", "dragonskin10", "dragonskin30", "dragonskin30-sorotoki", "smoothsil936"]
    for n in names:
        m = sm.preset(n)
        assert m.name == n
        assert m.e0 == pytest.approx(3.0 * m.mu0)
    assert softskin.materials is sm
    assert sm.preset("DragonSkin10").name == "dragonskin10"
    assert sm.preset("smoothsil936").law == "neo-Hookean"
    assert sm.preset("dragonskin10").law == "Yeoh"
    assert "Dragon Skin 10" in sm.preset("dragonskin10").product


@pytest.mark.parametrize(
    "name,e0,rel",
    [("ecoflex0050", 87e3, 1e-12), ("dragonskin10", 216e3, 1e-12), ("dragonskin30", 689e3, 1e-3)],
)
def test_small_strain_modulus(name, e0, rel):
    m = sm.preset(name)
    assert m.e0 == pytest.approx(e0, rel=rel)
    # E0 is the slope of the uniaxial curve at l = 1
    assert m.tangent("uniaxial", 1.0) == pytest.approx(m.e0, rel=1e-12)
    assert m.uniaxial_stress(1.0) == pytest.approx(0.0, abs=1e-9)


def test_neo_hookean_closed_forms():
    m = sm.preset("smoothsil936")  # neo-Hookean, mu = 400 kPa
    mu = m.mu0
    assert mu == pytest.approx(400e3)
    l = np.linspace(0.5, 3.0, 26)
    np.testing.assert_allclose(m.uniaxial_stress(l), mu * (l - l**-2), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m.biaxial_stress(l), mu * (l - l**-5), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m.planar_stress(l), mu * (l - l**-3), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m.tangent("uniaxial", l), mu * (1 + 2 * l**-3), rtol=1e-12)
    np.testing.assert_allclose(m.stress("biaxial", l), m.biaxial_stress(l))
    # W = mu/2 (I1 - 3)
    s = np.array([2.0, 0.5, 1.0])
    assert m.energy(s) == pytest.approx(mu / 2 * (np.sum(s**2) - 3))


def test_tangent_matches_finite_differences():
    m = sm.preset("dragonskin10")
    for mode, f in [("uniaxial", m.uniaxial_stress), ("biaxial", m.biaxial_stress), ("planar", m.planar_stress)]:
        l, h = 1.7, 1e-6
        fd = (f(l + h) - f(l - h)) / (2 * h)
        assert m.tangent(mode, l) == pytest.approx(fd, rel=1e-6)


def test_vectorised_shapes():
    m = sm.preset("ecoflex0050")
    x = m.uniaxial_stress(1.3)
    assert isinstance(x, float)
    grid = np.linspace(0.6, 2.0, 12).reshape(3, 4)
    y = m.uniaxial_stress(grid)
    assert isinstance(y, np.ndarray) and y.shape == (3, 4) and y.dtype == np.float64
    assert y[1, 2] == pytest.approx(m.uniaxial_stress(float(grid[1, 2])))
    assert m.planar_stress([1.0, 1.1]).shape == (2,)
    assert m.tangent("planar", grid[:, ::2]).shape == (3, 2)  # non-contiguous view
    assert m.uniaxial_stress(np.array([2, 3])).shape == (2,)  # integers converted
    e = m.energy([[1, 1, 1], [2, 0.5, 1]])
    assert e.shape == (2,) and e[0] == 0.0 and e[1] > 0


def test_errors_keep_the_rust_message():
    m = sm.preset("dragonskin10")
    with pytest.raises(ValueError, match="stretch: must be finite and > 0"):
        m.uniaxial_stress(-1.0)
    with pytest.raises(ValueError, match="stretch"):
        m.biaxial_stress([1.0, np.nan])
    with pytest.raises(ValueError, match="mode"):
        m.tangent("shear", 1.2)
    with pytest.raises(ValueError, match="l1 l2 l3 = 1"):
        m.energy([2.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"expected shape \(3,\)"):
        m.energy([1.0, 1.0])
    with pytest.raises(ValueError, match="unknown material preset"):
        sm.preset("dragonskin20")
    with pytest.raises(TypeError):
        m.uniaxial_stress("1.2")


# --- fitting (softskin.materials.fit, softskin_fit::material_fit) ---------


def _yeoh_uniaxial(l, c1, c2, c3):
    """Yeoh uniaxial nominal stress, closed form (independent of the Rust law)."""
    x = l**2 + 2 / l - 3
    return 2 * (l - l**-2) * (c1 + 2 * c2 * x + 3 * c3 * x**2)


def _ogden_uniaxial(l, mu, alpha):
    """One-term classic Ogden uniaxial nominal stress, closed form."""
    return mu * (l ** (alpha - 1) - l ** (-alpha / 2 - 1))


def test_fit_recovers_dragonskin10_from_three_modes():
    m = sm.preset("dragonskin10")
    l = np.linspace(1.0, 2.0, 30)
    curves = [
        ("uniaxial", l, m.uniaxial_stress(l)),
        ("biaxial", l, m.biaxial_stress(l)),
        {"mode": "planar", "stretch": l, "stress": m.planar_stress(l)},
    ]
    r = sm.fit("yeoh", curves)
    assert isinstance(r, sm.FitResult)
    np.testing.assert_allclose(r.values, [36e3, 250.0, 23.0], rtol=1e-8)
    np.testing.assert_allclose(_yeoh_uniaxial(l, *r.values), m.uniaxial_stress(l), rtol=1e-8)
    assert r.names == ["yeoh.c1", "yeoh.c2", "yeoh.c3"] and r.units == ["Pa", "Pa", "Pa"]
    assert r.parameters["yeoh.c2"] == pytest.approx(250.0, rel=1e-8)
    assert r.covariance.shape == (3, 3)
    np.testing.assert_allclose(r.covariance, r.covariance.T, rtol=1e-9, atol=1e-30)
    np.testing.assert_allclose(r.std, np.sqrt(np.diag(r.covariance)))
    assert r.converged and r.solver["method"].startswith("linear least squares")
    assert r.stable and r.warnings == [] and r.r2 == pytest.approx(1.0) and r.rms < 1e-6
    # the fitted material works like a preset
    fm = r.material
    assert fm.name == "fit" and fm.law == "Yeoh" and fm.e0 == pytest.approx(216e3, rel=1e-8)
    assert fm.biaxial_stress(1.7) == pytest.approx(m.biaxial_stress(1.7), rel=1e-8)
    assert fm.stretch_range == pytest.approx((1.0, 2.0))
    assert set(r.ranges) == {"uniaxial", "equibiaxial", "planar"}


def test_fit_ogden_with_noise_lands_within_three_sigma():
    rng = np.random.default_rng(42)
    mu, alpha = 50e3, 3.3
    l = np.linspace(0.8, 2.5, 40)
    clean = _ogden_uniaxial(l, mu, alpha)
    sigma = 0.01 * np.abs(clean).max()
    r = sm.fit("ogden", [("uniaxial", l, clean + sigma * rng.standard_normal(l.size), sigma)], terms=1)
    assert r.converged, r.solver
    assert r.sigma_given and r.convention == "classic"
    assert r.names == ["ogden.mu[0]", "ogden.alpha[0]"] and r.units == ["Pa", "-"]
    for v, s, t in zip(r.values, r.std, [mu, alpha]):
        assert 0 < s < 0.1 * abs(t)
        assert abs(v - t) <= 3 * s
    assert r.residual_variance == pytest.approx(1.0, abs=0.5)
    # the same law in the Abaqus convention: mu_abaqus = mu alpha / 2
    a = sm.fit("ogden", [("uniaxial", l, clean)], terms=1, convention="abaqus")
    assert a.convention == "abaqus"
    np.testing.assert_allclose(a.values, [mu * alpha / 2, alpha], rtol=1e-8)


def test_fit_flags_drucker_instability_and_non_convergence():
    l = np.linspace(1.0, 3.0, 50)
    r = sm.fit("yeoh", [("uniaxial", l, _yeoh_uniaxial(l, 10e3, -1e3, 10.0))])
    np.testing.assert_allclose(r.values, [10e3, -1e3, 10.0], rtol=1e-8)
    assert not r.stable
    mode, stretch, tangent = r.drucker["unstable"][0]
    assert mode == "uniaxial" and 1.0 < stretch <= 3.0 and tangent <= 0
    assert r.material.tangent("uniaxial", stretch) <= 0
    assert any("Drucker unstable" in w for w in r.warnings)
    # one Gauss-Newton iteration is not enough, and the report says so
    o = sm.fit("ogden", [("uniaxial", l, _ogden_uniaxial(l, 50e3, 3.3))], max_iters=1, ogden_starts=1)
    assert not o.converged and o.solver["iterations"] == 1
    assert any("did not converge" in w for w in o.warnings)


def test_fit_extrapolation_warnings():
    m = sm.preset("dragonskin30")
    l = np.linspace(1.0, 1.5, 20)
    r = sm.fit("neo-hookean", [("uniaxial", l, m.uniaxial_stress(l))])
    assert r.extrapolation_warning("uniaxial", 1.2) is None
    assert r.extrapolation_warning("uniaxial", 1.0) is None
    w = r.extrapolation_warning("uniaxial", 1.8)
    assert w is not None and "outside the fitted range" in w
    assert "no equibiaxial curve" in (r.extrapolation_warning("biaxial", 1.2) or "")
    assert any("no planar curve" in w for w in r.warnings)
    with pytest.raises(ValueError, match="mode"):
        r.extrapolation_warning("shear", 1.2)


def test_fit_bad_inputs_name_the_field():
    l = np.linspace(1.0, 2.0, 10)
    p = _yeoh_uniaxial(l, 36e3, 250.0, 23.0)
    with pytest.raises(ValueError, match="curves: must not be empty"):
        sm.fit("yeoh", [])
    with pytest.raises(ValueError, match=r"curves\[0\]\.stress\[3\]: must be finite"):
        sm.fit("yeoh", [("uniaxial", l, np.where(np.arange(10) == 3, np.nan, p))])
    with pytest.raises(ValueError, match=r"curves\[0\]\.stress: has 9 entries"):
        sm.fit("yeoh", [("uniaxial", l, p[:-1])])
    with pytest.raises(ValueError, match=r"curves\[0\]\.stretch\[0\]: must be > 0"):
        sm.fit("yeoh", [("uniaxial", l - 1.0, p)])
    with pytest.raises(ValueError, match="3 points for 3 parameters"):
        sm.fit("yeoh", [("uniaxial", l[:3], p[:3])])
    with pytest.raises(ValueError, match="curves.sigma"):
        sm.fit("yeoh", [("uniaxial", l, p, 10.0), ("uniaxial", l, p)])
    with pytest.raises(ValueError, match="law.terms"):
        sm.fit("ogden", [("uniaxial", l, p)], terms=5)
    with pytest.raises(ValueError, match="law: expected"):
        sm.fit("arruda-boyce", [("uniaxial", l, p)])
    with pytest.raises(ValueError, match="mode"):
        sm.fit("yeoh", [("shear", l, p)])
    with pytest.raises(ValueError, match="convention"):
        sm.fit("ogden", [("uniaxial", l, p)], convention="ansys")
    with pytest.raises(ValueError, match=r"curves\[0\]: expected"):
        sm.fit("yeoh", [("uniaxial", l)])

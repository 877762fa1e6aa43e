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

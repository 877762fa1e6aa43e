"""softskin.wren: seed 002's rotary actuator (finite-difference model, Fig. 3)."""
import numpy as np
import pytest

import softskin
import softskin.wren as w


def test_simulate_shapes_and_units():
    r = w.simulate(70.0, pressure=1e5, load_steps=100, nodes=11)
    assert set(r) == {"pressure", "u_z", "phi_z"}
    for v in r.values():
        assert v.shape == (101,) and v.dtype == np.float64
    assert r["pressure"][0] == 0.0 and r["pressure"][-1] == pytest.approx(1e5)
    assert r["u_z"][0] == 0.0 and r["phi_z"][0] == 0.0
    assert softskin.wren is w


def test_55_degrees_turns_without_translating():
    r = w.simulate()  # theta0 = 55 deg, 1 bar, I = 200, J = 21
    assert np.all(np.abs(r["u_z"]) < 0.5e-3)
    rot = np.degrees(abs(r["phi_z"][-1]))
    assert 10 < rot < 90, rot
    # rotation grows with the pressure
    assert np.all(np.diff(np.abs(r["phi_z"])) >= 0)


def test_design_dict_overrides_table1():
    base = w.simulate(70.0, load_steps=50, nodes=11)
    same = w.simulate(70.0, load_steps=50, nodes=11, design={"n": 12, "r0": 12e-3})
    np.testing.assert_array_equal(base["phi_z"], same["phi_z"])
    thick = w.simulate(70.0, load_steps=50, nodes=11, design={"t0": 4e-3})
    assert abs(thick["phi_z"][-1]) < abs(base["phi_z"][-1])
    rad = w.simulate(10.0, load_steps=50, nodes=11, design={"theta0": np.radians(70.0)})
    np.testing.assert_array_equal(rad["phi_z"], base["phi_z"])


def test_bad_inputs_are_value_errors():
    with pytest.raises(ValueError, match="theta0"):
        w.simulate(0.0)
    with pytest.raises(ValueError, match="t_vw"):
        w.simulate(design={"t_vw": 5e-3})  # thicker than the wall
    with pytest.raises(ValueError, match="r0"):
        w.simulate(design={"r0": -1.0})
    with pytest.raises(ValueError, match="unknown field"):
        w.simulate(design={"radius": 0.01})
    with pytest.raises(ValueError, match="design.w_vw"):
        w.simulate(design={"w_vw": "wide"})
    with pytest.raises(ValueError, match="nodes"):
        w.simulate(nodes=2)
    with pytest.raises(ValueError, match="pressure"):
        w.simulate(pressure=float("nan"))


def test_fig3_family():
    f = w.fig3()
    assert f["theta0"].shape == (9,)
    assert f["phi_z"].shape == (9, 41) and f["u_z"].shape == (9, 41)
    np.testing.assert_allclose(np.degrees(f["theta0"]), np.arange(5, 90, 10))
    np.testing.assert_allclose(f["beam_length"], 0.04 / np.sin(f["theta0"]))
    assert np.all(f["u_z"][:, 0] == 0.0)
    assert np.degrees(f["phi_z"][0, -1]) == pytest.approx(-40.0)
    # the axial motion per rotation shrinks toward axial legs (90 deg)
    ends = np.abs(f["u_z"][:, -1])
    assert np.all(np.diff(ends) < 0)
    g = w.fig3([30.0, 60.0], points=5)
    assert g["u_z"].shape == (2, 5)
    with pytest.raises(ValueError, match="points"):
        w.fig3(points=1)
    with pytest.raises(ValueError, match="theta0"):
        w.fig3([180.0])

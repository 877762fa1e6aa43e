"""softskin.spa: the reduced-order PneuNet model (Rust) and the FElupe FEM
(skipped without felupe), seed 001."""
import math

import numpy as np
import pytest

import softskin
import softskin.spa as spa
from softskin import _softskin


def test_reduced_order_limits_and_signs():
    p = np.linspace(0.0, 30e3, 13)
    soft = spa.reduced_order(p, "dragonskin10")
    stiff = spa.reduced_order(p, "dragonskin30")
    assert soft.bending_angle[0] == 0.0 and soft.tip_displacement[0] == 0.0
    assert np.all(np.diff(soft.bending_angle) > 0) and np.all(np.diff(soft.tip_displacement) > 0)
    assert np.all(stiff.bending_angle[1:] < soft.bending_angle[1:])
    assert np.all(soft.tip[1:, 1] < 0)  # toward the base
    assert np.all(soft.residual <= 1e-10)
    # the small-pressure limit is the linear closed form
    small = spa.reduced_order([1.0], "dragonskin10")
    assert small.bending_angle[0] == pytest.approx(small.linear_angle[0], rel=1e-4)
    # the Yeoh constants of the preset give the same answer as its name
    c = spa._yeoh_constants("dragonskin10")
    assert c == pytest.approx((36e3, 250.0, 23.0), rel=1e-9)
    same = spa.reduced_order(p, yeoh=c)
    np.testing.assert_allclose(same.bending_angle, soft.bending_angle, rtol=1e-9)


def test_reduced_order_calibration_and_geometry():
    assert spa.CALIBRATION == _softskin.spa_calibration()
    p = [10e3, 20e3]
    base = spa.reduced_order(p)
    more = spa.reduced_order(p, calibration={"pressure_factor": 2 * spa.CALIBRATION["pressure_factor"]})
    assert np.all(more.bending_angle > base.bending_angle)
    thick = spa.reduced_order(p, geometry=spa.PneuNetGeometry(wall=0.004))
    assert np.all(thick.bending_angle < base.bending_angle)


def test_reduced_order_bad_inputs():
    with pytest.raises(ValueError, match="pressure"):
        spa.reduced_order([-1.0])
    with pytest.raises(ValueError, match="pressure"):
        spa.reduced_order([math.nan])
    with pytest.raises(ValueError, match="preset"):
        spa.reduced_order([1e3], "dragonskin20")
    with pytest.raises(ValueError, match="calibration"):
        spa.reduced_order([1e3], calibration={"gain": 2.0})
    with pytest.raises(ValueError, match="calibration.strain_factor"):
        spa.reduced_order([1e3], calibration={"strain_factor": -1.0})
    with pytest.raises(ValueError, match="geometry.wall"):
        spa.reduced_order([1e3], geometry=spa.PneuNetGeometry(wall=0.0))
    with pytest.raises(ValueError, match="geometry: unknown field"):
        _softskin.spa_bend([1e3], geometry={"thickness": 0.1})
    with pytest.raises(ValueError, match="yeoh"):
        spa.reduced_order([1e3], yeoh=(-1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="geometry.n_chambers"):
        spa.PneuNetGeometry(n_chambers=40).validate()
    with pytest.raises(ValueError, match="settings.element_size"):
        spa.FemSettings(element_size=0.0).validate()


def test_paper_rows_have_the_comparison_shape():
    rows = spa.paper_rows()
    assert len(rows) == 3
    for r in rows:
        assert isinstance(r, softskin.paper.Comparison)
        assert r.ratio == pytest.approx(r.model / r.paper)
        assert "seed" in r.source and "001" in r.source
    ds10, ds30 = rows[0], rows[1]
    assert ds10.case == "dragonskin10" and ds10.paper == 36.0 and ds30.paper == 24.0
    assert ds10.model > ds30.model


def test_fem_refinement_and_physics():
    pytest.importorskip("felupe")
    pytest.importorskip("scipy")
    P = [0.0, 5e3, 10e3]
    off = (0.0, 0.0, 0.0)
    coarse = spa.solve("dragonskin10", P, settings=spa.FemSettings(element_size=0.004, gravity=off))
    fine = spa.solve("dragonskin10", P, settings=spa.FemSettings(element_size=0.003, gravity=off), keep_field=False)
    ds30 = spa.solve("dragonskin30", P, settings=spa.FemSettings(element_size=0.004, gravity=off), keep_field=False)
    for r in (coarse, fine, ds30):
        assert r.all_converged and r.status == "converged", r.status
        assert np.all(r.residual < 1e-8)
        assert r.tip_displacement[0] == 0.0 and abs(r.bending_angle[0]) < 1e-12
        # bends toward the base (the strain-limiting layer, -z), monotone in pressure
        assert np.all(r.tip[1:, 2] < 0) and np.all(r.bending_angle[1:] > 0)
        assert np.all(np.diff(r.bending_angle) > 0) and np.all(np.diff(r.tip_displacement) > 0)
        assert np.all(np.diff(r.peak_von_mises) > 0) and np.all(np.diff(r.peak_principal_strain) > 0)
    assert fine.n_cells > coarse.n_cells
    # mesh refinement: the tip displacement at 10 kPa moves by < 5 % (docs/spa.md)
    assert fine.tip_displacement[-1] == pytest.approx(coarse.tip_displacement[-1], rel=0.05)
    # Dragon Skin 30 bends less than Dragon Skin 10 at the same pressure, strains less
    assert np.all(ds30.bending_angle[1:] < coarse.bending_angle[1:])
    assert np.all(ds30.peak_principal_strain[1:] < coarse.peak_principal_strain[1:])
    rows = spa.compare([coarse, ds30], pressure=10e3)
    assert {r["quantity"] for r in rows} == {"max_deformation", "max_strain", "max_von_mises", "bending_angle"}
    assert all(r["ratio"] == pytest.approx(r["model"] / r["paper"]) for r in rows)
    with pytest.raises(ValueError, match="no converged solution"):
        spa.compare([coarse], pressure=30e3)
    pytest.importorskip("matplotlib")
    for q in ("displacement", "von_mises", "strain"):
        fig = spa.plot_deformation(coarse, q)
        assert fig.axes
    for f in (spa.plot_deformation_vs_pressure, spa.plot_stress_vs_pressure,
              spa.plot_strain_vs_pressure, spa.plot_stress_strain):
        assert f([coarse, ds30]).axes


def test_fem_gravity_sags_toward_minus_z():
    pytest.importorskip("felupe")
    r = spa.solve("dragonskin30", [0.0], settings=spa.FemSettings(element_size=0.006), keep_field=False)
    assert r.all_converged
    assert r.tip[0, 2] < 0 and r.bending_angle[0] > 0
    with pytest.raises(ValueError, match="pressures"):
        spa.solve("dragonskin30", [10e3, 0.0])
    with pytest.raises(ValueError, match="preset"):
        spa.solve("nope", [0.0])

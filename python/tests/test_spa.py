"""softskin.spa: the reduced-order PneuNet model (Rust) and the FElupe FEM
(skipped without felupe), seed 001."""
import dataclasses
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
        assert r.difference == pytest.approx(r.model - r.paper)
        assert "seed" in r.source and "001" in r.source
        assert r.passes is (abs(r.difference) <= r.tolerance)
    ds10, ds30 = rows[0], rows[1]
    assert ds10.case == "dragonskin10" and ds10.paper == 36.0 and ds30.paper == 24.0
    assert ds10.model > ds30.model
    # the reduced-order model has no gravity, and its rows say so
    assert all("no gravity" in r.note for r in rows)


def test_gravity_vector_and_bad_setups():
    g = spa.STANDARD_GRAVITY
    np.testing.assert_array_equal(spa.gravity_vector(), [0.0, 0.0, -g])  # the paper's: toward the base
    np.testing.assert_array_equal(spa.gravity_vector("chambers_down"), [0.0, 0.0, g])
    np.testing.assert_array_equal(spa.gravity_vector("hanging"), [g, 0.0, 0.0])
    np.testing.assert_array_equal(spa.gravity_vector("hanging", 0.0), [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="orientation"):
        spa.gravity_vector("sideways")
    with pytest.raises(ValueError, match="gravity"):
        spa.gravity_vector("chambers_up", -1.0)
    with pytest.raises(ValueError, match="gravity"):
        spa.gravity_vector("chambers_up", math.inf)


COARSE = spa.FemSettings(element_size=0.004, wall_elements=1)


@pytest.fixture(scope="module")
def paper_setup():
    """Both materials in seed 001's setup (chambers up, fixed at x = 0,
    gravity 9.806 m/s^2 toward the base) on the coarse mesh, the rest state
    (0 kPa) and 30 kPa."""
    pytest.importorskip("felupe")
    pytest.importorskip("scipy")
    P = [0.0, 30e3]
    return {m: spa.solve(m, P, settings=COARSE) for m in ("dragonskin10", "dragonskin30")}


def test_fem_paper_setup_rest_state_and_signs(paper_setup):
    for r in paper_setup.values():
        assert r.all_converged and r.status == "converged", r.status
        assert r.orientation == "chambers_up" and r.gravity[2] == -spa.STANDARD_GRAVITY
        # the rest state is the 0 kPa point: gravity droops the tip toward -z (the base)
        assert r.rest_converged and r.pressure[0] == 0.0
        assert r.bending_angle[0] == r.rest_bending_angle and np.all(r.tip[0] == r.rest_tip)
        assert r.rest_tip[2] < 0 and r.rest_bending_angle > 0
        assert r.bending_angle_from_rest[0] == 0.0 and r.tip_displacement_from_rest[0] == 0.0
        # the pressure bends it further toward the base, and moves it further from the CAD shape:
        # drooped past 90 deg (DS10) or nearly (DS30), the tip curls back toward the support
        assert r.bending_angle_from_rest[1] > 0 and r.max_displacement[1] > r.max_displacement[0]
        assert r.tip_from_rest[1, 0] < 0
    soft, stiff = paper_setup["dragonskin10"], paper_setup["dragonskin30"]
    # the softer silicone droops more and bends more, and strains more
    assert soft.rest_bending_angle > stiff.rest_bending_angle
    assert soft.bending_angle_from_rest[-1] > stiff.bending_angle_from_rest[-1]
    assert soft.peak_principal_strain[-1] > stiff.peak_principal_strain[-1]


def _row(rows, material, quantity):
    (r,) = [r for r in rows if r["material"] == material and r["quantity"] == quantity]
    return r


def test_fem_paper_setup_meets_table4_where_it_can(paper_setup):
    rows = spa.compare(list(paper_setup.values()))
    assert len(rows) == 10
    for r in rows:
        assert r["difference"] == pytest.approx(r["model"] - r["paper"])
        assert r["tolerance"] == pytest.approx(spa.FEM_TOLERANCE * abs(r["paper"]))
        assert r["passes"] is (abs(r["difference"]) <= r["tolerance"])
    # Dragon Skin 10: the pressure's bending from rest meets the printed 36 deg, and the
    # deformation from the undeformed shape (gravity's droop included) the printed 0.161 m
    assert _row(rows, "dragonskin10", "bending_angle_from_rest")["passes"]
    assert _row(rows, "dragonskin10", "max_deformation")["passes"]
    assert _row(rows, "dragonskin10", "max_strain")["passes"]
    # paper_rows carries the same verdicts, signed
    prow = {(r.quantity, r.case): r for r in spa.paper_rows(list(paper_setup.values()))}
    for r in rows:
        c = prow[(f"{r['quantity']}_30kPa_fem", r["material"])]
        assert c.model == r["model"] and c.passes is r["passes"] and c.difference == pytest.approx(r["difference"])
    gain = prow[("max_deformation_gain_ds10_over_ds30_fem", "dragonskin10/30")]
    assert gain.paper == 75.0 and gain.tolerance == spa.GAIN_TOLERANCE


@pytest.mark.xfail(strict=True, reason="known miss: Table 4's bending angle cannot be from the undeformed "
                   "shape with its own 0.161 m (a 36 deg arc moves the tip 37 mm); ours includes gravity's droop")
def test_fem_known_miss_angle_from_undeformed(paper_setup):
    r = paper_setup["dragonskin10"]
    assert math.degrees(r.bending_angle[-1]) == pytest.approx(36.0, rel=spa.FEM_TOLERANCE)


@pytest.mark.xfail(strict=True, reason="known miss: Dragon Skin 30's max deformation, 0.092 m printed, is "
                   "larger in our assumed layout (docs/spa.md)")
def test_fem_known_miss_ds30_deformation(paper_setup):
    r = paper_setup["dragonskin30"]
    assert r.max_displacement[-1] == pytest.approx(0.092, rel=spa.FEM_TOLERANCE)


@pytest.mark.xfail(strict=True, reason="known miss: the text's '75 percent greater' displacement of DS10 over "
                   "DS30; ours is smaller (docs/spa.md)")
def test_fem_known_miss_displacement_gain(paper_setup):
    soft, stiff = paper_setup["dragonskin10"], paper_setup["dragonskin30"]
    gain = 100.0 * (soft.max_displacement[-1] / stiff.max_displacement[-1] - 1.0)
    assert gain == pytest.approx(75.0, abs=spa.GAIN_TOLERANCE)


def test_fem_gravity_direction_per_orientation(paper_setup):
    coarse = spa.FemSettings(element_size=0.006)
    up = paper_setup["dragonskin30"]
    down = spa.solve("dragonskin30", [0.0], settings=coarse, keep_field=False, orientation="chambers_down")
    hanging = spa.solve("dragonskin30", [0.0], settings=coarse, keep_field=False, orientation="hanging")
    for r in (down, hanging):
        assert r.all_converged and r.rest_converged, r.status
    # chambers up (the paper's): droops toward the base (-z); turned over: toward the roof (+z)
    assert up.rest_tip[2] < 0 and up.rest_bending_angle > 0
    assert down.rest_tip[2] > 0 and down.rest_bending_angle < 0
    # hanging from the fixed end: stretched along the length, turned far less (the chambers
    # above the base make the section eccentric, so a little)
    assert hanging.rest_tip[0] > 0 and abs(hanging.rest_bending_angle) < 0.2 * up.rest_bending_angle
    with pytest.raises(ValueError, match="pressures"):
        spa.solve("dragonskin30", [10e3, 0.0])
    with pytest.raises(ValueError, match="preset"):
        spa.solve("nope", [0.0])
    with pytest.raises(ValueError, match="orientation"):
        spa.solve("dragonskin30", [0.0], orientation="upside")


def test_fem_refinement_and_physics():
    pytest.importorskip("felupe")
    pytest.importorskip("scipy")
    P = [0.0, 5e3, 10e3]
    coarse = spa.solve("dragonskin10", P, settings=spa.FemSettings(element_size=0.004), gravity=0.0)
    fine = spa.solve("dragonskin10", P, settings=spa.FemSettings(element_size=0.003), keep_field=False, gravity=0.0)
    for r in (coarse, fine):
        assert r.all_converged and r.status == "converged", r.status
        assert np.all(r.residual < 1e-8)
        assert r.tip_displacement[0] == 0.0 and abs(r.bending_angle[0]) < 1e-12
        # without gravity the rest state is the undeformed shape
        assert r.rest_max_displacement == 0.0 and abs(r.rest_bending_angle) < 1e-12
        np.testing.assert_allclose(r.bending_angle_from_rest, r.bending_angle, rtol=0, atol=1e-12)
        # bends toward the base (the strain-limiting layer, -z), monotone in pressure
        assert np.all(r.tip[1:, 2] < 0) and np.all(r.bending_angle[1:] > 0)
        assert np.all(np.diff(r.bending_angle) > 0) and np.all(np.diff(r.tip_displacement) > 0)
        assert np.all(np.diff(r.peak_von_mises) > 0) and np.all(np.diff(r.peak_principal_strain) > 0)
    assert fine.n_cells > coarse.n_cells
    # mesh refinement: the tip displacement at 10 kPa moves by < 5 % (docs/spa.md)
    assert fine.tip_displacement[-1] == pytest.approx(coarse.tip_displacement[-1], rel=0.05)
    with pytest.raises(ValueError, match="no converged solution"):
        spa.compare([coarse], pressure=30e3)
    with pytest.raises(ValueError, match="tolerance"):
        spa.compare([coarse], pressure=10e3, tolerance=0.0)


def test_plots_start_at_the_rest_state(paper_setup, tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    runs = list(paper_setup.values())
    soft = paper_setup["dragonskin10"]
    # a sweep that does not start at 0 kPa still draws its rest state first
    later = dataclasses.replace(soft, pressure=soft.pressure[1:], converged=soft.converged[1:],
                                max_displacement=soft.max_displacement[1:], bending_angle=soft.bending_angle[1:])
    fig = spa.plot_deformation_vs_pressure([later])
    x, y = fig.axes[0].lines[0].get_data()
    assert x[0] == 0.0 and y[0] == pytest.approx(soft.rest_max_displacement * 1e3)
    fig = spa.plot_bending_angle_vs_pressure(runs)
    ax = fig.axes[0]
    assert "rest state" in ax.get_ylabel()
    x, y = ax.lines[0].get_data()
    assert x[0] == 0.0 and y[0] == 0.0 and y[-1] == pytest.approx(math.degrees(soft.bending_angle_from_rest[-1]))
    # the paper's 36 deg at 30 kPa, labelled as the paper's
    (star,) = [ln for ln in ax.lines if ln.get_label() == "paper (seed 001 Table 4), Dragon Skin 10"]
    assert star.get_data()[0][0] == 30.0 and star.get_data()[1][0] == 36.0
    fig = spa.plot_bending_angle_vs_pressure(runs, reference="undeformed")
    x, y = fig.axes[0].lines[0].get_data()
    assert "undeformed" in fig.axes[0].get_ylabel() and y[0] == pytest.approx(math.degrees(soft.rest_bending_angle))
    with pytest.raises(ValueError, match="reference"):
        spa.plot_bending_angle_vs_pressure(runs, reference="cad")
    for q in ("displacement", "von_mises", "strain"):
        assert spa.plot_deformation(soft, q).axes
    figs = {
        "bending_angle_vs_pressure": spa.plot_bending_angle_vs_pressure(runs),
        "deformation_vs_pressure": spa.plot_deformation_vs_pressure(runs),
        "stress_vs_pressure": spa.plot_stress_vs_pressure(runs),
        "strain_vs_pressure": spa.plot_strain_vs_pressure(runs),
        "stress_strain": spa.plot_stress_strain(runs),
    }
    for name, fig in figs.items():
        x, _ = fig.axes[0].lines[0].get_data()
        # every curve starts at the rest state: 0 kPa (the stress-strain curve: the rest strain)
        assert x[0] == (soft.rest_stress_strain[0] if name == "stress_strain" else 0.0), name
        assert any(ln.get_label().startswith("paper (seed 001 Table 4)") for ln in fig.axes[0].lines), name
        fig.savefig(tmp_path / f"{name}.png", dpi=60)
        assert (tmp_path / f"{name}.png").stat().st_size > 0

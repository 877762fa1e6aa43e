"""softskin.paper: the transcribed tables and the comparison with the models."""
import math
import pathlib

import numpy as np
import pytest

import softskin
from softskin import paper

EXPECTED = {
    "seed000_table2_interface_parallel",
    "seed000_table3_interface_twisting",
    "seed000_max_travel",
    "seed000_sensor_constants",
    "seed000_pressure_limit",
    "seed000_reported",
    "seed001_table1_actuator_geometry",
    "seed001_table2_yeoh_constants",
    "seed001_table3_mesh",
    "seed001_table4_bending_stress",
    "seed001_reported",
    "seed002_table1_initial_characteristics",
    "seed002_table2_design_workspace",
    "seed002_table3_poses",
    "seed002_table4_pressures",
    "seed002_table5_rotary_actuators",
    "seed002_results",
}


def test_every_table_is_there_with_its_header():
    assert set(paper.names()) == EXPECTED
    for name, t in paper.load_all().items():
        assert t.name == name
        assert t.seed.startswith("shared/seeds/00") and t.seed.endswith(".txt"), name
        assert name[4:7] in t.seed, name  # seedNNN names its seed file
        assert t.table and t.units, name
        assert t.n_rows >= 1 and len(t.rows()) == t.n_rows


def test_the_embedded_tables_are_the_fixtures(root):
    # the wheel embeds fixtures/paper at build time: a stale build fails here
    d = root / "fixtures" / "paper"
    if not d.is_dir():
        pytest.skip("not run from a checkout")
    files = {p.stem: p.read_text() for p in d.glob("*.csv")}
    assert set(files) == set(paper.names())
    for name, body in files.items():
        assert paper.text(name) == body, name


def test_seed_files_exist(root):
    shared = root.parent / "shared"
    if not (shared / "seeds").is_dir():
        pytest.skip("shared/seeds not beside the checkout")
    for t in paper.load_all().values():
        assert (root.parent / t.seed).is_file(), t.seed


def test_seed000_tables():
    t2 = paper.load("seed000_table2_interface_parallel")
    assert list(t2) == ["material", "actuator", "C_I", "C_F_I", "C_G_I", "C_G_F_I"]
    assert t2.n_rows == 12 and t2["actuator"].dtype == np.int64
    ds = [i for i, m in enumerate(t2["material"]) if m == "Dragon Skin 10"]
    np.testing.assert_array_equal(t2["C_G_F_I"][ds], [389, 398, 819, 764])
    np.testing.assert_array_equal(t2["C_I"][ds], [545, 590, 1229, 1090])
    assert t2["C_F_I"].max() == 1947 and t2["C_G_I"].min() == 58
    t3 = paper.load("seed000_table3_interface_twisting")
    assert t3.n_rows == 8
    assert any("stray" in n for n in t3.notes)
    row = t3.rows()[5]  # Dragon Skin 10, actuator 2: the row after the stray "5"
    assert (row["material"], row["actuator"], row["C_I"], row["C_F_I"], row["C_G_I"], row["C_G_F_I"]) == (
        "Dragon Skin 10", 2, 117, 352, 21, 111)
    travel = dict(zip(paper.load("seed000_max_travel")["preset"], paper.load("seed000_max_travel")["max_travel"]))
    assert travel == {
        "parallel-ecoflex0050": 78,
        "parallel-dragonskin10": 67,
        "parallel-smoothsil936": 49,
        "twisting-ecoflex0050": 74,
        "twisting-dragonskin10": 66,
    }
    k = paper.quantities("seed000_sensor_constants")
    assert (k["ogden_mu_1"], k["ogden_mu_2"], k["ogden_mu_3"]) == (2960, 50200, 75700)
    assert (k["ogden_gamma_1"], k["ogden_gamma_2"], k["ogden_gamma_3"]) == (7.88, 0.689, 0.689)
    assert (k["plastic_d0"], k["plastic_d1"], k["sensor_poisson_ratio"]) == (0.0679, -0.0093, 0.5)
    assert paper.quantities("seed000_pressure_limit")["max_pressure"] == 172


def test_presets_use_the_papers_interface_springs():
    # the presets' interface stiffnesses are Table 2's / Table 3's C/G/F/I column
    for table, skin in (("seed000_table2_interface_parallel", "parallel"), ("seed000_table3_interface_twisting", "twisting")):
        t = paper.load(table)
        for material, preset in (("EcoFlex 00-50", "ecoflex0050"), ("Dragon Skin 10", "dragonskin10"), ("Smooth-Sil 936", "smoothsil936")):
            rows = [r for r in t.rows() if r["material"] == material]
            if not rows:
                continue
            d = softskin.Model.load(f"{skin}-{preset}").to_dict()
            assert [p["interface_stiffness"] for p in d["paths"]] == [r["C_G_F_I"] for r in rows]
    # and the paper's pressure limit, 172 kPa, is their 25 psi
    assert round(softskin.Model.load("parallel-dragonskin10").max_pressure / 1e3) == 172


def test_seed001_tables():
    t1 = paper.load("seed001_table1_actuator_geometry")
    v = dict(zip(t1["parameter"], t1["value"]))
    assert (v["length"], v["height"], v["air_pipe_length"], v["air_pipe_width"]) == (120, 19, 116, 2)
    assert math.isnan(v["width"])  # not legible in the seed
    y = paper.load("seed001_table2_yeoh_constants")
    np.testing.assert_array_equal(y["C1"], [36, 114.88])
    assert y["C3"][0] == 0.023 and math.isnan(y["C3"][1])
    t4 = paper.load("seed001_table4_bending_stress")
    assert any("CANNOT HOLD" in n for n in t4.notes)
    np.testing.assert_array_equal(t4["max_deformation"], [0.161, 0.092])
    np.testing.assert_array_equal(t4["max_von_mises"], [1.369e5, 1.371e5])
    np.testing.assert_array_equal(t4["bending_angle"], [36, 24])
    # why it cannot hold: a 120 mm arc bent 36 degrees moves its tip about 37 mm
    L, th = 0.120, math.radians(36)
    tip = math.hypot(L / th * (1 - math.cos(th)), L - L / th * math.sin(th))
    assert 0.036 < tip < 0.038 < t4["max_deformation"][0]
    r = paper.quantities("seed001_reported")
    assert r["displacement_gain_ds10_over_ds30"] == 75 and round(0.161 / 0.092 - 1, 2) == 0.75
    assert r["strain_gain_ds10_over_ds30"] == 177 and round(0.565 / 0.204 - 1, 2) == 1.77


def test_seed002_tables():
    t1 = paper.quantities("seed002_table1_initial_characteristics")
    assert (t1["E_vw"], t1["E_tb"], t1["G_vw"], t1["G_tb"], t1["nu_vw"], t1["nu_tb"]) == (1830, 1, 704, 0.33, 0.3, 0.5)
    assert (t1["t0"], t1["R0"], t1["L0"], t1["t_vw"], t1["w_vw"], t1["n"]) == (3, 12, 40, 1, 2.5, 12)
    w = paper.load("seed002_table2_design_workspace")
    assert dict(zip(w["parameter"], zip(w["min"], w["max"])))["theta0"] == (40, 85)
    poses = paper.load("seed002_table3_poses")
    assert list(poses["actuator"]) == ["C1", "C2", "C3", "V4", "V5", "V6", "V7"]
    np.testing.assert_array_equal(poses["n"], [10, 18, 24, 14, 14, 12, 12])
    np.testing.assert_array_equal(poses["theta0"], [70, 70, 70, 70, 75, 79, 73])
    assert np.isnan(poses["condition_min_pressure"][3:]).all()
    p = paper.load("seed002_table4_pressures")
    np.testing.assert_array_equal(p["p_max"], [0.7, 1.0, 1.2, 0.8, 0.8, 1.5, 1.5])
    np.testing.assert_array_equal(p["p_break"], [1.7, 1.4, 1.5, 1.7, 1.3, 3.0, 2.5])
    assert p["p_break_bound"][5] == ">"
    r5 = paper.load("seed002_table5_rotary_actuators")
    np.testing.assert_array_equal(r5["p_max"], [0.9, 0.6, 0.6])
    res = paper.quantities("seed002_results")
    assert (res["E_tb_identified"], res["G_tb_identified"]) == (1.05, 0.47)
    assert (res["translation_error_reduction"], res["rotation_error_reduction"]) == (58, 13)
    assert (res["R2_rotation"], res["R2_translation"], res["R2_pressure"]) == (13, 0.33, 0.92)


def test_lookup_errors():
    with pytest.raises(KeyError, match="no paper table"):
        paper.load("seed009_table1")
    with pytest.raises(KeyError, match="not a quantity,value table"):
        paper.quantities("seed000_table2_interface_parallel")


def test_compare_seed000():
    rows = paper.compare(seeds=("000",))
    # each experiment's preset, then its calibrated twin (docs/calibration.md)
    presets = list(paper.load("seed000_max_travel")["preset"])
    assert [r.case for r in rows] == [c for p in presets for c in (p, p + "-calibrated")]
    for r in rows:
        assert r.quantity == "max_travel" and r.units == "mm"
        assert math.isclose(r.ratio, r.model / r.paper)
        assert math.isclose(r.difference, r.model - r.paper)
        # the facade test's bounds (tests/presets.rs): the paper's order of magnitude
        assert 0.2 < r.ratio < 3.0, r
        assert r.source.startswith("seed000_max_travel.csv") and "000_" in r.source
        paper_value, model_value, ratio = r[2], r[3], r[4]
        assert paper_value == r.paper and model_value == r.model and ratio == r.ratio
        rel = 0.15 if r.case.startswith("twisting") else 0.10
        assert r.tolerance == pytest.approx(rel * r.paper)
        assert r.passes == (abs(r.difference) <= r.tolerance)
    by = {r.case: r.model for r in rows}
    assert by["parallel-ecoflex0050"] > by["parallel-dragonskin10"] > by["parallel-smoothsil936"]
    # calibration brings each parallel skin nearer the paper, but no host
    # modulus reaches it: l_max peaks at 38-40 mm (docs/calibration.md)
    for p in ("parallel-ecoflex0050", "parallel-dragonskin10", "parallel-smoothsil936"):
        cal = [r for r in rows if r.case == p + "-calibrated"][0]
        assert by[p] - 1e-6 <= cal.model < 41.0 and cal.passes is False, cal
    one = paper.compare(["twisting-dragonskin10"], seeds=("000",))
    assert len(one) == 1 and one[0].model == by["twisting-dragonskin10"]
    with pytest.raises(ValueError, match="no paper number"):
        paper.compare(["nope"])


def test_compare_covers_every_seed_with_a_verdict_per_row():
    rows = paper.compare()
    assert len(rows) >= 29
    assert {r.source.split(".csv")[0] for r in rows} <= set(paper.names())
    for r in rows:
        assert r.kind in ("reported", "read_from_figure", "axis_extent", "not_reported"), r
        assert r.passes in (True, False, None), r
        if r.kind in ("axis_extent", "not_reported"):
            # nothing to meet: never a verdict
            assert r.passes is None and math.isnan(r.tolerance), r
        else:
            assert isinstance(r.passes, bool) and r.tolerance >= 0, r
        if r.kind == "not_reported":
            assert math.isnan(r.paper) and r.note, r
        if math.isnan(r.model) and r.passes is not None:
            # a value the model does not have is a miss, with the reason
            assert r.passes is False and r.note, r
    # the rows' own numbers give their verdicts (a bound, a magnitude as the note says)
    for r in rows:
        if r.passes is None or math.isnan(r.model):
            continue
        if "a bound" in r.note:
            assert r.passes == (r.model >= r.paper - r.tolerance), r
        else:
            assert r.passes == (abs(r.difference) <= r.tolerance + 1e-12), r
    assert {r.quantity for r in rows} >= {"max_travel", "bending_angle_30kPa_reduced_order",
                                          "zero_translation_theta0", "rotation_0.92bar"}


# The rows that meet the paper today (session 8: the printed reading of seed
# 002 is the default, the calibrated presets have their rows): one that stops
# passing fails this test; a row that starts passing is added here.
PASSING = {
    ("max_travel", "twisting-ecoflex0050"),
    ("max_travel", "twisting-ecoflex0050-calibrated"),
    ("translation_at_55deg", "Table I, theta0 55 deg, 0.2 bar"),
    ("translation_at_55deg", "Table I, theta0 55 deg, 0.4 bar"),
    ("translation_at_55deg", "Table I, theta0 55 deg, 0.6 bar"),
    ("translation_at_55deg", "Table I, theta0 55 deg, 0.8 bar"),
    ("translation_at_55deg", "Table I, theta0 55 deg, 1.0 bar"),
    ("identifiable_parameters", "C1-C3: E_tb, G_tb"),
    ("fig6_zero_de_theta0", "u_z row, dnu = 0.1"),
    ("worst_corner_pressure", "theta0 70 deg"),
    ("worst_corner_t0", "theta0 70 deg"),
    ("worst_corner_t_vw", "theta0 70 deg"),
    ("worst_corner_w_vw", "theta0 70 deg"),
    ("worst_corner_n", "theta0 70 deg"),
    ("rotation_0.92bar", "R2"),
    ("translation_0.92bar", "R2"),
}


def test_rows_that_passed_keep_passing():
    rows = {(r.quantity, r.case): r for r in paper.compare()}
    for key in PASSING:
        assert key in rows and rows[key].passes is True, rows.get(key)
    now = {k for k, r in rows.items() if r.passes is True}
    assert now == PASSING, f"newly passing (add them to PASSING): {sorted(now - PASSING)}"


def test_misreadings_of_session_6_are_gone():
    # (the consistent reading, which has the negative dE, the condition that
    # never holds and the shortening that session 6's table misread)
    rows = {(r.quantity, r.case): r for r in paper.compare(seeds=("002",), reading="consistent")}
    # accuracy_modulus: -75.7 against 75 is a miss, not a ratio of -1
    acc = rows[("accuracy_modulus", "theta0 70-85 deg, dnu = 0.1")]
    assert acc.model < 0 and acc.passes is False and acc.difference < -100
    # condition (15) that never holds: a miss that says so, not nan
    for c in ("C1", "C2", "C3"):
        r = rows[("condition15_min_pressure", c)]
        assert r.passes is False and "never holds" in r.note
    # R2's translation keeps its sign; R1 and R3 carry no paper number
    r2 = rows[("translation_0.92bar", "R2")]
    assert r2.model < 0 and r2.difference == pytest.approx(abs(r2.model) - r2.paper)
    for name in ("R1", "R3"):
        for q in ("rotation_0.92bar", "translation_0.92bar"):
            assert rows[(q, name)].kind == "not_reported" and rows[(q, name)].passes is None
    # Fig. 5's axis extents are not results
    assert rows[("fig5_largest_rotation", "Table I, 1 bar, theta0 40-85 deg")].passes is None


def test_table_prints_each_verdict():
    text = paper.table()
    assert "PASS" in text and "MISS" in text
    assert text.splitlines()[-1].startswith(f"{len(paper.compare())} rows:")


def test_max_travel_is_the_sweep_protocol(model):
    t = paper.max_travel(model)
    best = 0.0
    for a in range(model.n_actuators):
        best = max(best, softskin.sweep(model, a)["travel"].max())
    # the Rust sweep (softskin_fit::travel) against this one through the API
    assert t == pytest.approx(best, rel=1e-9)
    assert paper.max_travel("parallel-dragonskin10") == t


def test_compare_seed002():
    rows = paper.compare(seeds=("002",))
    by = {(r.quantity, r.case.split(":")[0]): r for r in rows}
    for r in rows:
        assert "002_" in r.source, r
        if r.kind == "reported" and not math.isnan(r.model) and r.paper != 0 and "magnitude" not in r.note:
            assert math.isclose(r.ratio, r.model / r.paper)
    # the identifiable set is the paper's
    ident = by[("identifiable_parameters", "C1-C3")]
    assert ident.case == "C1-C3: E_tb, G_tb" and ident.model == ident.paper == 2
    # the default (printed) reading: the worst-case corner is the paper's,
    # n included, at theta0 = 70 deg (the consistent reading: n = 24 at 85)
    for q in ("worst_corner_pressure", "worst_corner_t0", "worst_corner_t_vw", "worst_corner_w_vw",
              "worst_corner_n"):
        (r,) = [x for x in rows if x.quantity == q]
        assert r.model == pytest.approx(r.paper) and r.passes and r.case == "theta0 70 deg", r
    consistent = paper.compare(seeds=("002",), reading="consistent")
    (n,) = [x for x in consistent if x.quantity == "worst_corner_n"]
    assert n.model == 24 and n.paper == 10 and n.passes is False
    # Fig. 5: |u_z(55 deg)| within 0.5 mm of zero at every pressure (the
    # text's "close to zero for any pressure"); the 1-bar zero is at 64 deg
    # (it moves with the pressure: a miss at 1 bar); consistent: 42-45 deg
    at55 = [x for x in rows if x.quantity == "translation_at_55deg"]
    assert len(at55) == 5 and all(x.passes for x in at55)
    z = by[("zero_translation_theta0", "Table I, 1 bar")]
    assert 60 < z.model < 68 and z.passes is False
    zc = [x for x in consistent if x.quantity == "zero_translation_theta0"][0]
    assert 40 < zc.model < 48 and zc.passes is False
    neg = [x for x in rows if x.quantity == "fig5_most_negative_translation"][0]
    assert -0.5 < neg.model < 0
    rot = [x for x in rows if x.quantity == "fig5_largest_rotation"][0]
    assert 10 < rot.model < 90
    # Fig. 6: the translation row's admissible dE crosses zero near the paper's 40 deg
    assert 38 < by[("fig6_zero_de_theta0", "u_z row, dnu = 0.1")].model < 45
    # condition (15): C1, C2 from 0.7, 0.8 bar (paper 0.5, 0.5), C3 never (0.6)
    c15 = {x.case: x for x in rows if x.quantity == "condition15_min_pressure"}
    assert c15["C1"].model == pytest.approx(0.7) and c15["C2"].model == pytest.approx(0.8)
    assert math.isnan(c15["C3"].model) and "never holds" in c15["C3"].note
    # R1-R3 at 0.92 bar: rotations of the paper's order; R2's translation
    # +0.16 mm (paper 0.33: within 0.3 mm)
    for name in ("R1", "R2", "R3"):
        assert 6.5 < abs(by[("rotation_0.92bar", name)].model) < 26
        assert 0 < by[("translation_0.92bar", name)].model < 0.3
    assert by[("translation_0.92bar", "R2")].passes is True
    with pytest.raises(ValueError, match="reading"):
        paper.compare(seeds=("002",), reading="nope")
    both = paper.compare(["parallel-dragonskin10"], seeds=("000", "002"))
    assert both[0].case == "parallel-dragonskin10" and len(both) == 1 + len(rows)
    with pytest.raises(ValueError, match="no comparison for seed"):
        paper.compare(seeds=("009",))


def test_seed002_results_rows():
    res = paper.quantities("seed002_results")
    assert res["identifiable_parameters"] == 2
    assert (res["worst_corner_pressure"], res["worst_corner_t0"], res["worst_corner_t_vw"],
            res["worst_corner_w_vw"], res["worst_corner_n"]) == (1, 3, 1, 2.5, 10)
    kinds = set(paper.load("seed002_results")["kind"])
    assert kinds == {"result", "accuracy", "setting", "figure"}


def test_compare_seed001():
    rows = paper.compare(seeds=("001",))
    assert rows, "seed 001 has rows"
    for r in rows:
        assert "001_" in r.source, r
        assert math.isfinite(r.model) and r.model > 0, r
        assert math.isclose(r.ratio, r.model / r.paper)
    angles = {r.case: r.model for r in rows if r.quantity == "bending_angle_30kPa_reduced_order"}
    # the softer silicone bends more at the same pressure
    assert angles["dragonskin10"] > angles["dragonskin30"] > 0
    # all three seeds at once
    allrows = paper.compare(["parallel-dragonskin10"], seeds=("000", "001"))
    assert len(allrows) == 1 + len(rows)

"""python/examples/validation_study.py (docs/validation.md): one small case
on a coarse mesh, the rows' structure and verdicts, the page; the whole
study is not run here (minutes: it is run by hand and its page committed)."""
import importlib.util
import math
import sys

import pytest

pytest.importorskip("felupe")
from softskin import fem  # noqa: E402

COARSE = fem.MeshSettings(axial=8)


@pytest.fixture(scope="module")
def study(root):
    path = root / "python" / "examples" / "validation_study.py"
    spec = importlib.util.spec_from_file_location("validation_study", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["validation_study"] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    yield mod
    sys.modules.pop("validation_study", None)


@pytest.fixture(scope="module")
def bending(study):
    """Path 1 at 2 N on a 16 x 2 x 8 mesh: the coarse FEM is too stiff in
    bending (docs/fem.md: 52.4 deg at 6 N where the default mesh bends 56.4),
    so the model (19.75 deg) bends more than 3 % past it."""
    return study.bending_case(COARSE, tensions=(2.0,))


def test_rows_hold_the_fem_and_model_values(study, bending):
    case, result = bending
    assert result.all_converged, result.status
    assert case.variants == ["C on", "C off", "C on, S on"]
    assert [r.variant for r in case.rows] == case.variants  # one row per variant
    fem_bend = math.degrees(result.steps[0].bend_angle)
    strain = 100.0 * (result.steps[0].path_lengths[0] / 0.1 - 1.0)
    for row in case.rows:
        assert row.tension == 2.0
        assert row.bend == pytest.approx(fem_bend, rel=1e-12)
        assert row.strain == pytest.approx(strain, rel=1e-12) and row.strain < 0  # the pulled path shortens
        crit = sorted({c.criterion for c in row.checks})
        assert crit == ["1 deg", "1 mm", "3 %"]
        rel = row.check("tip_rotation", "3 %").row
        deg = row.check("tip_rotation", "1 deg").row
        assert rel.paper == deg.paper == pytest.approx(fem_bend, rel=1e-12)
        assert rel.difference == pytest.approx(rel.model - rel.paper, abs=1e-12)
        assert rel.tolerance == pytest.approx(0.03 * fem_bend, rel=1e-12)
        assert deg.tolerance == 1.0
        assert row.check("tip_x", "1 mm").row.paper == pytest.approx(1e3 * result.steps[0].cap_position[0])
    # the model's own tip rotation, kappa lambda L (seed 000 eq. 17 state), for C on
    q = fem.model_states(fem.tension_model(study.PARALLEL, 0), 0, [2.0])[0]
    on = case.rows[0].check("tip_rotation", "1 deg").row
    assert on.model == pytest.approx(math.degrees(math.hypot(q[0], q[1]) * q[2] * 0.1), rel=1e-9)


def test_a_miss_is_reported_as_miss(study, bending):
    case, _ = bending
    on = case.rows[0]
    rel = on.check("tip_rotation", "3 %").row
    assert rel.difference > rel.tolerance > 0  # the coarse FEM bends > 3 % less
    assert rel.passes is False and on.verdict("3 %") is False
    table = study.case_table(case, "C on")
    line = [ln for ln in table.splitlines() if ln.startswith("| 2 |")][0]
    assert "MISS" in line and f"{rel.difference:+.2f}" in line
    # the range of validity says the first row misses, and where
    v = [x for x in study.validity(case) if x.variant == "C on" and x.criterion == "3 %"][0]
    assert v.up_to is None and v.first_miss is on and v.passing == []
    text = study.validity_table([case])
    assert "none (the first row misses)" in text


def test_the_judge_at_the_tolerance(study):
    """3 % of 10 deg is 0.3 deg: 10.29 passes, 10.31 misses, either sign."""
    for model, ok in ((10.29, True), (10.31, False), (9.71, True), (9.69, False)):
        c = study._judge("tip_rotation", "t", 10.0, model, "deg", study.RELATIVE)
        assert c.criterion == "3 %" and c.row.passes is ok
        assert c.row.difference == pytest.approx(model - 10.0)


def test_validity_finds_the_unbroken_run(study):
    """Rows pass, pass, miss, pass: within up to the second, first miss the
    third, three of four rows within in two runs."""
    rows = []
    for i, model in enumerate((10.1, 20.2, 33.0, 40.5)):
        fem_value = 10.0 * (i + 1)
        c = study._judge("tip_rotation", "t", fem_value, model, "deg", study.ANGLE)
        rows.append(study.Row("C on", float(i + 1), fem_value, -3.0 * (i + 1), [c]))
    case = study.Case("bending", "Bending", "", "path 1 strain", [], ["C on"], rows, 0.0, 0.0, 4)
    (v,) = study.validity(case)
    assert v.up_to is rows[1] and v.first_miss is rows[2]
    assert v.passing == [rows[0], rows[1], rows[3]] and v.total == 4
    text = study.validity_table([case])
    assert "20.0 deg, -6.0 % (T = 2 N)" in text and "30.0 deg, -9.0 % (T = 3 N)" in text
    assert "3 of 4" in text


def test_the_page_keeps_its_introduction(study, bending, tmp_path):
    case, _ = bending
    out = tmp_path / "validation.md"
    generated = study.render([case], "coarse", COARSE, 1, 1, 1.0)
    study.write_page(out, generated)
    first = out.read_text()
    assert study.MARKER in first and "## Range of validity" in first
    out.write_text("# My intro\n\nhand-written\n\n" + first[first.index(study.MARKER):])
    study.write_page(out, generated.replace("Bending", "Bent"))
    text = out.read_text()
    assert text.startswith("# My intro\n\nhand-written\n")
    assert text.count(study.MARKER) == 1 and "Bent" in text


def test_bad_case_names(study):
    with pytest.raises(ValueError, match="cases"):
        study.run(["bend"], COARSE)
    with pytest.raises(ValueError, match="orientation"):
        study.gravity_case("sideways", COARSE)


def test_rotation_angle_between_caps():
    """fem.rotation_angle (the study's "caps apart"): a turn of 30 deg about
    any axis is 30 deg, the identity 0, and a bad shape is named."""
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    rz = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    rx = [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
    assert math.degrees(fem.rotation_angle(rz)) == pytest.approx(30.0, abs=1e-12)
    assert math.degrees(fem.rotation_angle(rx)) == pytest.approx(30.0, abs=1e-12)
    assert fem.rotation_angle([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]) == 0.0
    with pytest.raises(ValueError, match="R:"):
        fem.rotation_angle([[1.0, 0.0], [0.0, 1.0]])

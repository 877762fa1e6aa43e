"""softskin.wren: seed 002's rotary actuator (finite-difference model, Fig. 3)."""
import numpy as np
import pytest

import softskin
import softskin.wren as w


def test_simulate_shapes_and_units():
    r = w.simulate(70.0, pressure=1e5, load_steps=100, nodes=11)
    assert set(r) == {"pressure", "u_z", "phi_z", "reading"}
    assert r["reading"] == "printed"
    for k in ("pressure", "u_z", "phi_z"):
        assert r[k].shape == (101,) and r[k].dtype == np.float64
    assert r["pressure"][0] == 0.0 and r["pressure"][-1] == pytest.approx(1e5)
    assert r["u_z"][0] == 0.0 and r["phi_z"][0] == 0.0
    assert softskin.wren is w


def test_default_printed_reading_passes_fig5_zero():
    # the printed reading (the default): |u_z(55 deg)| <= 0.5 mm at every
    # pressure of Fig. 5 (0.36 mm at 1 bar), u_z < 0 at 65-85 deg
    for bar in (0.2, 0.4, 0.6, 0.8, 1.0):
        assert abs(w.simulate(55.0, pressure=bar * 1e5)["u_z"][-1]) <= 0.5e-3, bar
    r = w.simulate()  # theta0 = 55 deg, 1 bar, I = 200, J = 21
    assert r["reading"] == "printed"
    np.testing.assert_array_equal(r["u_z"], w.simulate(reading="printed")["u_z"])
    assert 0.3e-3 < r["u_z"][-1] < 0.4e-3
    # the largest |u_z| over 70-85 deg is at 70 deg (section IV.B; 5 deg grid)
    big = [abs(w.simulate(t)["u_z"][-1]) for t in (70.0, 75.0, 80.0, 85.0)]
    assert int(np.argmax(big)) == 0, big
    assert all(w.simulate(t)["u_z"][-1] < 0 for t in (65.0, 75.0, 85.0))


def test_consistent_reading_misses_fig5_zero():
    # the zero translation stays at 42-45 deg at every pressure: the
    # consistent reading misses Fig. 5's ~55 deg (docs/wren.md)
    c = "consistent"
    assert np.all(w.simulate(40.0, reading=c)["u_z"][1:] > 0)
    assert np.all(w.simulate(48.0, reading=c)["u_z"][1:] < 0)
    r = w.simulate(reading=c)  # theta0 = 55 deg, 1 bar, I = 200, J = 21
    assert r["reading"] == c
    assert np.all(r["u_z"][1:] < 0) and -2.5e-3 < r["u_z"][-1] < -1.5e-3, "misses the zero of Fig. 5 at 55 deg"

    rot = np.degrees(abs(r["phi_z"][-1]))
    assert 10 < rot < 90, rot
    # rotation grows with the pressure
    assert np.all(np.diff(np.abs(r["phi_z"])) >= 0)
    # large leg angles shorten by a few mm at 1 bar (Fig. 5: about -4 mm)
    assert -5e-3 < w.simulate(85.0, reading=c)["u_z"][-1] < -2e-3


def test_bad_reading_is_a_value_error_naming_it():
    calls = [
        lambda r: w.simulate(reading=r),
        lambda r: w.identify(reading=r),
        lambda r: w.accuracy(theta0_levels=1, reading=r),
        lambda r: w.calibrate(reading=r),
        lambda r: w.design_search(levels=(1, 1, 1, 1, 1), reading=r),
        lambda r: w.plot_fig5(reading=r),
        lambda r: w.plot_fig6(reading=r),
        lambda r: w.plot_fig10(reading=r),
    ]
    for call in calls:
        with pytest.raises(ValueError, match=r"reading.*Printed.*printed, consistent"):
            call("Printed")
    # the binding itself checks too
    from softskin._softskin import wren_simulate

    with pytest.raises(ValueError, match=r'reading: unknown reading "bogus": expected one of printed, consistent'):
        wren_simulate(reading="bogus")
    assert w.READINGS == ("printed", "consistent")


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


def test_simulate_takes_materials():
    c = "consistent"
    base = w.simulate(70.0, load_steps=50, nodes=11, reading=c)
    cal = w.simulate(70.0, load_steps=50, nodes=11, materials=w.CALIBRATED, reading=c)
    # the consistent reading: the calibrated moduli move the zero
    # translation up (43 -> 49 deg at 1 bar): 70 deg shortens less, 46 deg
    # flips from shortening to extending
    assert cal["u_z"][-1] < 0 and abs(cal["u_z"][-1]) < 0.8 * abs(base["u_z"][-1])
    b46 = w.simulate(46.0, load_steps=50, nodes=11, reading=c)
    c46 = w.simulate(46.0, load_steps=50, nodes=11, materials=w.CALIBRATED, reading=c)
    assert b46["u_z"][-1] < 0 < c46["u_z"][-1]
    # the printed reading (default): the calibrated model flips 70 deg
    # from shortening to extending (the paper's remark on R1, Fig. 10)
    p70 = w.simulate(70.0, load_steps=50, nodes=11)
    q70 = w.simulate(70.0, load_steps=50, nodes=11, materials=w.CALIBRATED)
    assert p70["u_z"][-1] < 0 < q70["u_z"][-1]
    with pytest.raises(ValueError, match="unknown field"):
        w.simulate(materials={"E": 1.0})
    with pytest.raises(ValueError, match="g_tb"):
        w.simulate(materials={"g_tb": -1.0})


def test_identify_finds_e_tb_and_g_tb():
    r = w.identify()
    assert list(r["names"]) == ["E_vw", "E_tb", "G_vw", "G_tb", "nu_vw", "nu_tb"]
    np.testing.assert_array_equal(r["identifiable"], [False, True, False, True, False, False])
    assert np.all(np.diff(r["singular_values"]) <= 0)
    assert [a["name"] for a in r["actuators"]] == ["C1", "C2", "C3"]
    c1 = r["actuators"][0]
    # the printed reading (default): condition (15) holds for C1 from
    # 0.7 bar (Table III: 0.5 bar), its translation row from 0.2 bar
    assert r["reading"] == "printed"
    assert c1["condition15_min_pressure"] == pytest.approx(0.7e5)
    assert c1["condition15_min_pressure_u_z"] == pytest.approx(0.2e5)
    # the consistent reading: the rotation row of (15) holds from 0.7 bar,
    # the translation row never (its pressure/design noise exceeds the signal)
    rc = w.identify(reading="consistent")
    assert rc["reading"] == "consistent"
    np.testing.assert_array_equal(rc["identifiable"], r["identifiable"])
    c1 = rc["actuators"][0]
    assert c1["condition15_min_pressure_phi_z"] == pytest.approx(0.7e5)
    assert c1["condition15_min_pressure_u_z"] is None and c1["condition15_min_pressure"] is None
    with pytest.raises(ValueError, match="scaling"):
        w.identify(scaling="bogus")


def test_calibrate_synthetic_recovers_the_truth():
    truth = {"e_tb": 1.3e6, "g_tb": 0.42e6}
    r = w.calibrate(truth=truth, seed=3)
    assert r["converged"], r["status"]
    np.testing.assert_array_equal(r["fitted"], [False, True, False, True, False, False])
    est = r["estimate"]
    for j, key in ((1, "e_tb"), (3, "g_tb")):
        assert abs(est[key] - truth[key]) < 3 * r["std_dev"][j], (key, est[key], r["std_dev"][j])
    assert np.isnan(r["std_dev"][[0, 2, 4, 5]]).all()
    assert est["e_vw"] == 1830e6 and est["nu_tb"] == 0.5
    assert r["covariance"].shape == (6, 6)
    assert r["final_cost"] < r["initial_cost"]
    # without noise the verification errors (V1-V7) all but vanish
    clean = w.calibrate(truth=truth, noise=False)
    for v in clean["verification"]:
        assert v["max_u_z_after"] < 0.05 * v["max_u_z_before"], v
        assert v["max_phi_z_after"] < 0.05 * v["max_phi_z_before"], v


def test_calibrate_given_measurements_round_trip():
    # measurements made by the model itself (no noise) at known moduli
    design = {"n": 10, "theta0": np.radians(70.0)}
    truth = {"e_tb": 1.2e6, "g_tb": 0.4e6}
    sim = w.simulate(pressure=0.7e5, load_steps=200, design=design, materials=truth)
    pick = [int(k) for k in np.linspace(0, 200, 8)[1:]]
    meas = [{
        "name": "C1",
        "design": design,
        "pressure": sim["pressure"][pick],
        "u_z": sim["u_z"][pick],
        "phi_z": sim["phi_z"][pick],
    }]
    r = w.calibrate(meas)
    assert r["converged"]
    assert r["estimate"]["e_tb"] == pytest.approx(1.2e6, rel=2e-3)
    assert r["estimate"]["g_tb"] == pytest.approx(0.4e6, rel=2e-3)
    assert r["verification"] == []
    with pytest.raises(ValueError, match="missing key"):
        w.calibrate([{"name": "x"}])
    with pytest.raises(ValueError, match="u_z"):
        w.calibrate([dict(meas[0], u_z=[0.0])])


def test_accuracy_worst_corner():
    # the printed reading (default): the worst corner is the paper's
    # (1 bar, t0 = 3, t_vw = 1, w_vw = 2.5 mm, n = 10) and both rows admit
    # a dE that grows with theta0
    p = w.accuracy(theta0_levels=2, theta0_min_deg=70.0, pressures=[1e5], dnu=[0.0, 0.1])
    assert p["reading"] == "printed"
    d = p["worst"]["design"]
    assert (p["worst"]["pressure"], d["n"], d["t0"], d["t_vw"], d["w_vw"]) == (1e5, 10, 3e-3, 1e-3, 2.5e-3)
    for key in ("de_max_u_z", "de_max_phi_z"):
        assert np.all(p[key] > 0) and p[key][1, 1] > p[key][0, 1], key
    a = w.accuracy(theta0_levels=2, theta0_min_deg=70.0, pressures=[1e5], dnu=[0.0, 0.1], reading="consistent")
    assert a["reading"] == "consistent"
    assert a["de_max_u_z"].shape == (2, 2) and a["de_max_joint"].shape == (2, 2)
    # the consistent reading: the rotation row admits larger modulus errors
    # at larger leg angles; the translation row (u_z of a few mm) admits
    # none; dnu costs
    assert a["de_max_phi_z"][1, 1] > a["de_max_phi_z"][0, 1]
    assert np.all(a["de_max_u_z"] < 0)
    assert np.all(a["de_max_u_z"][:, 1] <= a["de_max_u_z"][:, 0])
    d = a["worst"]["design"]
    assert (a["worst"]["pressure"], d["n"], d["t0"], d["t_vw"], d["w_vw"]) == (1e5, 24, 3e-3, 1e-3, 2.5e-3)
    assert a["reduced_de_max"] == pytest.approx(a["de_max_joint"][:, 1].min())
    with pytest.raises(ValueError, match="pressures"):
        w.accuracy(pressures=[-1.0])


def test_design_search_small_grid():
    # the consistent reading: the best design lies near the zero
    # translation (~49 deg calibrated)
    r = w.design_search(levels=(1, 3, 1, 1, 2), refine=1, keep=3, reading="consistent")
    assert r["reading"] == "consistent"
    best = r["best"]
    assert 1 <= len(best) <= 3
    assert [b["score"] for b in best] == sorted((b["score"] for b in best), reverse=True)
    assert all(b["feasible"] == (b["score"] > 1) for b in best)
    assert 45 < np.degrees(best[0]["design"]["theta0"]) < 60, best[0]
    # the printed reading (default) ranks its own designs: a different best
    p = w.design_search(levels=(1, 3, 1, 1, 2), refine=1, keep=3)
    assert p["reading"] == "printed"
    assert p["best"][0]["design"] != best[0]["design"]
    loose = w.design_search(levels=(1, 10, 1, 1, 2), refine=0, keep=1, min_rotation_deg=5.0, max_translation=5e-4)
    assert loose["best"][0]["feasible"] and loose["grid_feasible"] > 0
    with pytest.raises(ValueError, match="levels"):
        w.design_search(levels=(1, 2, 3))


def test_theta0_out_of_range_speaks_degrees():
    # the argument is in degrees: the error names it, the value as given and
    # the range in degrees (not the radians of the library)
    for bad in (200.0, 180.0, 0.0, -30.0, float("nan")):
        with pytest.raises(ValueError, match="theta0_deg") as e:
            w.simulate(bad, load_steps=10, nodes=5)
        msg = str(e.value)
        assert "between 0 and 180 deg" in msg, msg
        assert "rad" not in msg and "pi" not in msg, msg
    with pytest.raises(ValueError, match=r"theta0_deg = 200\b"):
        w.simulate(200.0)
    with pytest.raises(ValueError, match="theta0_deg = 180.*between 0 and 180 deg"):
        w.fig3([30.0, 180.0])
    with pytest.raises(ValueError, match="theta0_max_deg = 190.*between 0 and 180 deg"):
        w.accuracy(theta0_levels=1, theta0_max_deg=190.0)
    # just inside the range still runs
    assert w.simulate(179.0, load_steps=10, nodes=5)["u_z"].shape == (11,)


def test_sizes_above_their_caps_are_refused_at_once():
    import time

    cases = [
        (lambda: w.simulate(load_steps=10**9), r"load_steps = 1000000000 is above its cap of 20000"),
        (lambda: w.simulate(nodes=10**7), r"nodes = 10000000 is above its cap of 2100"),
        (lambda: w.fig3(points=10**9), r"points = 1000000000 is above its cap of 4100"),
        (lambda: w.fig3(list(np.linspace(10, 80, 100)), points=4000), r"points \(all curves\) = 400000 is above its cap"),
        (lambda: w.accuracy(theta0_levels=10**9), r"theta0_levels = 1000000000 is above its cap of 1000"),
        (lambda: w.accuracy(levels=10**9), r"levels = 1000000000 is above its cap of 20"),
        (lambda: w.accuracy(theta0_levels=1000, levels=20), r"designs .* = 160000000 is above its cap of 16000"),
        (lambda: w.accuracy(pressures=[1e4] * 401), r"pressures = 401 is above its cap of 400"),
        (lambda: w.accuracy(dnu=[0.1] * 401), r"dnu = 401 is above its cap of 400"),
        (lambda: w.design_search(levels=(1, 10**9, 1, 1, 1)), r"levels.theta0 = 1000000000 is above its cap of 1000"),
        (lambda: w.design_search(levels=(1000, 1000, 1, 1, 1)), r"levels \(grid designs\) = 1000000 is above its cap of 216000"),
        (lambda: w.design_search(refine=10**9), r"refine = 1000000000 is above its cap of 500"),
    ]
    for call, message in cases:
        t = time.perf_counter()
        with pytest.raises(ValueError, match=message):
            call()
        assert time.perf_counter() - t < 2.0, message
    # at the cap itself the size is accepted
    r = w.simulate(load_steps=20000, nodes=21)
    assert r["u_z"].shape == (20001,)


def test_oversized_requests_under_a_1_gib_address_space_cap():
    # in a child process whose address space is capped at 1 GiB (as on a
    # small robot computer or under `ulimit -v`): a clear ValueError each,
    # never an abort
    import subprocess
    import sys
    import textwrap

    pytest.importorskip("resource")  # POSIX only
    code = textwrap.dedent(
        """
        import resource
        import softskin.wren as w
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        calls = [
            lambda: w.simulate(load_steps=10**9),
            lambda: w.simulate(nodes=10**9),
            lambda: w.fig3(points=10**9),
            lambda: w.accuracy(theta0_levels=10**9),
            lambda: w.design_search(levels=(10**9, 1, 1, 1, 1)),
        ]
        for call in calls:
            try:
                call()
                print("no error")
            except ValueError as e:
                print("ValueError:", e)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert len(lines) == 5, out.stdout + out.stderr
    for line in lines:
        assert line.startswith("ValueError:") and "is above its cap of" in line, line


# --- seed 002's figures (issue 17 item 5)


def _png(fig, path):
    fig.savefig(path, format="png", dpi=60)
    assert path.stat().st_size > 5000
    return path


def _labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_plot_fig3_draws_the_output_paths(tmp_path):
    pytest.importorskip("matplotlib")
    fig = w.plot_fig3()
    _png(fig, tmp_path / "fig3.png")
    (ax,) = fig.axes
    assert "Fig. 3" in ax.get_title()
    assert ax.get_xlabel() == "rotation φz (deg)" and ax.get_ylabel() == "translation uz (mm)"
    assert len(ax.get_lines()) == 9 and _labels(ax)[0] == "θ0 = 5°"
    # the drawn curves are eq. 4's (mm, deg)
    f = w.fig3()
    np.testing.assert_allclose(ax.get_lines()[3].get_ydata(), f["u_z"][3] * 1e3)


def test_plot_fig5_marks_the_papers_zero(tmp_path):
    pytest.importorskip("matplotlib")
    for reading in w.READINGS:
        fig = w.plot_fig5(pressures_bar=(0.2, 1.0), theta0_deg=np.arange(40, 86, 5.0), reading=reading)
        _png(fig, tmp_path / f"fig5_{reading}.png")
        a, b = fig.axes
        assert "Fig. 5" in a.get_title() and reading in a.get_title()
        assert a.get_ylabel() == "translation uz (mm)" and b.get_ylabel() == "rotation φz (deg)"
        assert a.get_xlabel() == b.get_xlabel() == "leg angle θ0 (deg)"
        assert f"model ({reading} reading), 1 bar" in _labels(b)
        assert any(s.startswith("paper (seed 002 Fig. 5): uz ≈ 0 at θ0 ≈ 55°") for s in _labels(a))
        paper = [line for line in a.get_lines() if line.get_label().startswith("paper (seed 002 Fig. 5)")]
        assert len(paper) == 1 and list(paper[0].get_xdata()) == [55.0, 55.0]
        # the 1 bar curve is the model's u_z (mm)
        model = [line for line in a.get_lines() if line.get_label() == f"model ({reading} reading), 1 bar"][0]
        u55 = w.simulate(55.0, reading=reading)["u_z"][-1] * 1e3
        assert model.get_ydata()[3] == pytest.approx(u55)
        # printed: |u_z(55)| <= 0.5 mm (the paper's zero); consistent: ~ -2 mm
        assert (abs(u55) <= 0.5) == (reading == "printed"), (reading, u55)


def test_plot_fig6_marks_40_deg_and_75_mpa(tmp_path):
    pytest.importorskip("matplotlib")
    fig = w.plot_fig6(theta0_levels=4)
    _png(fig, tmp_path / "fig6.png")
    (ax,) = fig.axes
    assert "Fig. 6" in ax.get_title() and "printed reading" in ax.get_title()
    assert ax.get_xlabel() == "leg angle θ0 (deg)" and ax.get_ylabel() == "admissible ΔE (MPa)"
    lines = {line.get_label(): line for line in ax.get_lines()}
    set75 = [k for k in lines if k.startswith("paper (seed 002 section IV.B): dE = 75 MPa")]
    assert len(set75) == 1 and list(lines[set75[0]].get_ydata()) == [75.0, 75.0]
    zero40 = [k for k in lines if k.startswith("paper (seed 002 Fig. 6)")]
    assert len(zero40) == 1 and list(lines[zero40[0]].get_xdata()) == [40.0]
    uz = lines["model (printed reading): uz row"]
    np.testing.assert_allclose(uz.get_xdata(), [40.0, 55.0, 70.0, 85.0])
    acc = w.accuracy(theta0_levels=4, dnu=[0.0, 0.1])
    np.testing.assert_allclose(uz.get_ydata(), acc["de_max_u_z"][:, 1] / 1e6)


def test_plot_fig10_draws_r2_measured(tmp_path):
    pytest.importorskip("matplotlib")
    for reading in w.READINGS:
        fig = w.plot_fig10(reading=reading)
        _png(fig, tmp_path / f"fig10_{reading}.png")
        a, b = fig.axes
        assert "Fig. 10" in a.get_title() and "0.92 bar" in a.get_title()
        assert a.get_ylabel() == "rotation |φz| (deg)" and b.get_ylabel() == "translation |uz| (mm)"
        assert [t.get_text() for t in a.get_xticklabels()] == ["R1", "R2", "R3"]
        assert _labels(a)[0] == f"model ({reading} reading), calibrated"
        assert any(s.startswith("paper (seed 002 section V): R2 measured 13 deg") for s in _labels(a))
        assert any(s.startswith("paper (seed 002 section V): R2 measured 0.33 mm") for s in _labels(b))
        # the paper's markers sit at R2 (x = 1) on 13 deg and 0.33 mm
        stars = [line for line in a.get_lines() + b.get_lines() if line.get_marker() == "*"]
        assert [(line.get_xdata()[0], line.get_ydata()[0]) for line in stars] == [(1, 13.0), (1, 0.33)]
        # the bars are the model's magnitudes
        r2 = b.patches[1].get_height()
        assert (abs(r2 - 0.33) < 0.3) == (reading == "printed"), (reading, r2)

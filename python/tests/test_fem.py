"""softskin.fem: the FElupe reference for the segment host (issue 20;
skipped without felupe). The runs use the default (coarse) mesh, 16 x 2 x 24;
its error against finer meshes is in docs/fem.md (-0.6 deg at 57 deg)."""
import dataclasses
import math

import numpy as np
import pytest

import softskin

pytest.importorskip("felupe")
from softskin import fem  # noqa: E402

PRESET = "parallel-dragonskin10"
RAMP = (2.0, 4.0, 6.0)  # N on path 1 (beta1 = 0, the +x side): about 20, 40, 58 deg


def _rows(model, path, tensions):
    T = np.zeros((len(tensions), model.n_paths))
    T[:, path] = tensions
    return T


@pytest.fixture(scope="module")
def model():
    return softskin.Model.load(PRESET)


@pytest.fixture(scope="module")
def ramp(model):
    """Path 1 pulled at 2, 4, 6 N, no gravity."""
    return fem.solve(model, _rows(model, 0, RAMP))


@pytest.fixture(scope="module")
def upright(model):
    """The same ramp standing upright under gravity (the file's (0, 0, -9.81))."""
    return fem.solve(model, _rows(model, 0, RAMP), gravity="model")


def test_zero_load_is_the_undeformed_segment(model):
    r = fem.solve(model, np.zeros(model.n_paths))
    assert r.all_converged and r.status == "converged"
    s = r.steps[0]
    assert np.allclose(s.cap_position, [0.0, 0.0, 0.1], atol=1e-12)
    assert np.allclose(s.cap_rotation, np.eye(3), atol=1e-12)
    assert s.bend_angle == pytest.approx(0.0, abs=1e-9)
    # straight paths keep their length; the rim markers are the model's at the straight state
    assert np.allclose(s.path_lengths, 0.1, atol=1e-12)
    straight = model.top_points(np.array([0.0, 0.0, 1.0, 0.0]))
    assert np.allclose(s.rim_markers, straight, atol=1e-12)


def test_cable_tangent_is_the_hessian_of_t_times_length(model):
    """The cable's force vector is the gradient of T * length and its
    matrix the hessian (finite differences), on a helical path."""
    h = fem.host("twisting-dragonskin10")
    sm = fem.mesh(h.length, h.radius, h.cap_length, fem.MeshSettings(axial=4))
    felupe = pytest.importorskip("felupe")
    cells = np.vstack([sm.host_cells, sm.cap_cells])
    field = felupe.FieldContainer(
        [felupe.Field(felupe.RegionHexahedron(felupe.Mesh(sm.points, cells, "hexahedron")), dim=3)]
    )
    cable = fem._Cable(field, *sm.path_points(h.paths[1], 2, 0.010))
    cable.tension = 3.0
    u = np.random.default_rng(7).normal(scale=2e-3, size=field[0].values.shape)
    field[0].values[:] = u
    v = cable._vector(field).toarray().ravel()
    K = cable._matrix(field).toarray()
    assert np.allclose(K, K.T, atol=1e-9)
    dofs = [3 * int(n) + d for n in cable.nodes[5, :3] for d in range(3)]
    eps = 1e-7
    for i in dofs:
        up = u.copy()
        up.ravel()[i] += eps
        dn = u.copy()
        dn.ravel()[i] -= eps
        grad = 3.0 * (cable.length(up) - cable.length(dn)) / (2 * eps)
        assert v[i] == pytest.approx(grad, rel=1e-5, abs=1e-9)
        field[0].values[:] = up
        vp = cable._vector(field).toarray().ravel()
        field[0].values[:] = dn
        vm = cable._vector(field).toarray().ravel()
        field[0].values[:] = u
        assert np.allclose((vp - vm) / (2 * eps), K[:, i], rtol=1e-4, atol=1e-4 * np.abs(K).max())


def test_mesh_section_has_the_circles_stiffness():
    """The polygon's second moment is pi R^4 / 4, its area pi R^2 (0.01 %)."""
    felupe = pytest.importorskip("felupe")
    for c in (16, 32):
        sm = fem.mesh(0.1, 0.015, 0.043, fem.MeshSettings(circumferential=c))
        region = felupe.RegionHexahedron(felupe.Mesh(sm.points, sm.host_cells, "hexahedron"))
        assert float(np.sum(region.dV)) == pytest.approx(math.pi * 0.015**2 * 0.1, rel=1e-4)
        assert np.all(region.dV > 0)
        # one section per node level: the cylinder's axial + 1 and the cap's 2
        assert sm.base.sum() * (sm.z_levels.size + 2) == sm.n_points
        assert sm.surface.shape == (25, c)
        r = np.hypot(*sm.points[sm.surface[0], :2].T)
        assert np.allclose(r, r[0]) and 0.015 < r[0] < 0.015 * 1.015


def test_tension_bends_toward_its_path_like_the_model(model, ramp):
    assert ramp.all_converged, ramp.status
    a = ramp.bend_angle
    assert np.all(np.diff(a) > 0) and a[-1] > math.radians(40)
    for s in ramp.steps:
        assert s.bend_direction == pytest.approx(0.0, abs=1e-6)  # toward +x, the path's side
        assert s.cap_position[0] > 0 and s.cap_position[2] < 0.1
        assert s.twist_angle == pytest.approx(0.0, abs=1e-6)
    # the pulled path shortens, the opposite one lengthens, the side ones stay near
    L = ramp.path_lengths
    assert np.all(np.diff(L[:, 0]) < 0) and np.all(np.diff(L[:, 2]) > 0)
    # the model's convention is the same: kx > 0 (top toward +e1), lambda < 1
    q = fem.model_states(fem.tension_model(model, 0), 0, RAMP)
    assert np.all(q[:, 0] > 0) and np.all(q[:, 2] < 1)
    assert np.allclose(q[:, 1], 0, atol=1e-12)


def test_model_against_fem(model, ramp):
    """Paper-style rows: the model (host only, compressibility on and off)
    against the FEM at 2, 4, 6 N. The rows are printed as they come; the
    assertions are the claims that hold on the default mesh (docs/fem.md):
    with compressibility the model is closer to the FEM at every tension,
    and the rows' signs (the model bends more than the FEM)."""
    on = fem.compare(model, 0, RAMP, fem=ramp, compressibility=True)
    off = fem.compare(model, 0, RAMP, fem=ramp, compressibility=False)
    print(softskin.paper.table(on + off))
    rot_on = [r for r in on if r.quantity == "tip_rotation"]
    rot_off = [r for r in off if r.quantity == "tip_rotation"]
    assert len(rot_on) == 3 and all(math.isfinite(r.difference) for r in rot_on)
    for a, b in zip(rot_on, rot_off):
        assert 0 < a.difference < b.difference  # the model bends more than the FEM, less so with C
        assert a.paper == b.paper  # the same FEM value
    for r in on:
        if r.quantity == "tip_y":
            assert r.passes  # no out-of-plane motion in either
    # the FEM's tip rotation equals the angle of the cap's axis; the model's is kappa lambda L
    q = fem.model_states(fem.tension_model(model, 0), 0, RAMP)
    for r, qi in zip(rot_on, q):
        assert r.model == pytest.approx(math.degrees(math.hypot(qi[0], qi[1]) * qi[2] * 0.1), rel=1e-9)


def test_gravity_adds_bending_less_than_the_lumped_model(model, ramp, upright):
    """Upright with T = 6 N: the FEM's distributed weight adds bending, and
    less than the model's weight lumped at the deformed midpoint (the earlier
    study: 3.4 deg against 5.8 deg)."""
    assert upright.all_converged, upright.status
    fem_added = math.degrees(upright.bend_angle[-1] - ramp.bend_angle[-1])
    q_off = fem.model_states(fem.tension_model(model, 0), 0, [6.0])[0]
    q_on = fem.model_states(fem.tension_model(model, 0, gravity=True), 0, [6.0])[0]
    model_added = math.degrees((math.hypot(*q_on[:2]) * q_on[2] - math.hypot(*q_off[:2]) * q_off[2]) * 0.1)
    print(f"gravity adds at 6 N: FEM {fem_added:.2f} deg, lumped model {model_added:.2f} deg")
    assert fem_added > 0.5
    assert model_added > fem_added


def test_gravity_compresses_upright_and_stretches_hanging(model, upright):
    hanging = fem.solve(model, np.zeros(model.n_paths), gravity=[0.0, 0.0, 9.81])
    assert hanging.all_converged, hanging.status
    z_up = upright.rest.cap_position[2]
    z_hang = hanging.rest.cap_position[2]
    assert z_up < 0.1 < z_hang
    # symmetric: no bending at rest, and about the same length change either way
    assert upright.rest.bend_angle == pytest.approx(0.0, abs=1e-6)
    assert (0.1 - z_up) == pytest.approx(z_hang - 0.1, rel=0.1)
    # the straight paths follow the axis
    assert np.all(upright.rest.path_lengths < 0.1) and np.all(hanging.rest.path_lengths > 0.1)


def test_helical_path_unwinds_like_the_model():
    """A contracting helix with beta0 > 0 twists the top negatively and
    shortens (spec section 5, physics 3), in the FEM and the model."""
    m = softskin.Model.load("twisting-dragonskin10")
    h = fem.host(m)
    k = next(i for i, p in enumerate(h.paths) if p.beta0 > 0)
    r = fem.solve(m, _rows(m, k, [1.0]), mesh_settings=fem.MeshSettings(axial=8))  # signs only
    assert r.all_converged, r.status
    s = r.steps[0]
    assert s.twist_angle < 0
    assert s.path_lengths[k] < r.rest.path_lengths[k]
    q = fem.model_states(fem.tension_model(m, k), k, [1.0])[0]
    assert q[3] < 0


def test_tip_force_bends_along_it(model):
    r = fem.solve(model, np.zeros(model.n_paths), tip_force=[0.0, 0.05, 0.0])
    assert r.all_converged, r.status
    s = r.rest
    assert s.cap_position[1] > 0 and abs(s.cap_position[0]) < 1e-9
    assert s.bend_direction == pytest.approx(math.pi / 2, abs=1e-6)


def test_host_law_from_the_model_file(model, root):
    h = fem.host(model)
    assert fem.host(root / "fixtures" / "presets" / f"{PRESET}.toml") == h
    assert h.yeoh == pytest.approx((216e3 / 6, 0.0, 0.0))
    assert "neo-Hookean" in h.law
    d = model.to_dict()
    d["body"]["yeoh"] = [36e3, 250.0, 23.0]
    d["body"]["youngs_modulus"] = 300e3
    h2 = fem.host(softskin.Model.from_dict(d))
    assert h2.yeoh == pytest.approx((50e3, 250.0 * 50 / 36, 23.0 * 50 / 36))


def test_bad_inputs(model):
    with pytest.raises(ValueError, match="mesh.circumferential"):
        fem.MeshSettings(circumferential=12).validate()
    with pytest.raises(ValueError, match="mesh.axial"):
        fem.MeshSettings(axial=0).validate()
    with pytest.raises(ValueError, match="mesh.core"):
        fem.MeshSettings(core=0.9).validate()
    with pytest.raises(ValueError, match="mesh.order"):
        fem.MeshSettings(order=3).validate()
    with pytest.raises(ValueError, match="settings.tol"):
        fem.FemSolverSettings(tol=0.0).validate()
    with pytest.raises(ValueError, match="settings.cable_width"):
        fem.FemSolverSettings(cable_width=math.nan).validate()
    with pytest.raises(ValueError, match="settings.max_cutbacks"):
        fem.FemSolverSettings(max_cutbacks=-1).validate()
    with pytest.raises(ValueError, match="tensions"):
        fem.solve(model, [1.0, 0.0])
    with pytest.raises(ValueError, match="tensions"):
        fem.solve(model, [-1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="gravity"):
        fem.solve(model, np.zeros(4), gravity="down")
    with pytest.raises(ValueError, match="tip_force"):
        fem.solve(model, np.zeros(4), tip_force=[0.0, 1.0])
    with pytest.raises(ValueError, match="cap_mass"):
        fem.solve(model, np.zeros(4), cap_mass=1.0)
    with pytest.raises(ValueError, match="path"):
        fem.tension_model(model, 4)
    with pytest.raises(ValueError, match="model"):
        fem.host(3.0)
    d = model.to_dict()
    d["paths"][2]["radius"] = 0.02
    with pytest.raises(ValueError, match=r"paths\[2\].radius"):
        fem.host(softskin.Model.from_dict(d))
    with pytest.raises(ValueError, match="mesh.radial"):
        fem.solve(model, np.zeros(4), mesh_settings=dataclasses.replace(fem.MeshSettings(), radial=0))


def test_failure_is_reported_not_guessed(model):
    """A ramp that cannot converge (one Newton iteration, no cutbacks) stops
    with NaN states and says where."""
    s = fem.FemSolverSettings(maxiter=1, max_cutbacks=0)
    r = fem.solve(model, _rows(model, 0, [3.0, 6.0]), settings=s)
    assert not r.all_converged
    assert "no convergence" in r.status
    assert not np.any(r.converged)
    assert np.all(np.isnan(r.bend_angle)) and np.all(np.isnan(r.path_lengths))
    with pytest.raises(RuntimeError, match="did not converge"):
        fem.compare(model, 0, [3.0, 6.0], fem=r)


def test_distributed_gravity_is_nearer_the_fem_than_the_lumped(model, ramp, upright):
    """Issue 20: upright under the cable at 2, 4, 6 N, the model with its
    weight distributed by virtual work is nearer the FEM than the lumped
    one in tip rotation and tip position at every load, and the bend its
    weight adds is within 1 deg of the FEM's (0.17-0.23 deg on this mesh,
    against the lumped's 1.4-3.8 deg). The total tip rotation carries the
    default mesh's own error (docs/fem.md)."""
    assert ramp.all_converged and upright.all_converged
    def run(gravity, gm="lumped"):
        tm = fem.tension_model(model, 0, gravity=gravity, gravity_model=gm)
        qs = fem.model_states(tm, 0, RAMP)
        angles = [math.degrees(math.hypot(*q[:2]) * q[2] * 0.1) for q in qs]
        return angles, [fem.model_top(tm, q)[0] for q in qs]
    a0, _ = run(False)
    al, pl = run(True, "lumped")
    ad, pd = run(True, "distributed")
    for i, t in enumerate(RAMP):
        f0 = math.degrees(ramp.bend_angle[i])
        fu = math.degrees(upright.bend_angle[i])
        fp = upright.steps[i].cap_position
        d_err, l_err = abs(ad[i] - fu), abs(al[i] - fu)
        d_tip, l_tip = np.linalg.norm(pd[i] - fp), np.linalg.norm(pl[i] - fp)
        print(f"{t} N: FEM {fu:.2f} deg, distributed {ad[i]:.2f}, lumped {al[i]:.2f}; "
              f"tip off {1e3 * d_tip:.2f} / {1e3 * l_tip:.2f} mm; "
              f"added FEM {fu - f0:+.2f}, distributed {ad[i] - a0[i]:+.2f}, lumped {al[i] - a0[i]:+.2f}")
        assert d_err < l_err, f"{t} N: rotation {d_err} vs lumped {l_err}"
        assert d_tip < l_tip, f"{t} N: tip {d_tip} vs lumped {l_tip}"
        assert abs((ad[i] - a0[i]) - (fu - f0)) < 1.0, f"{t} N: added bend"


def test_the_gravity_model_is_checked(model):
    with pytest.raises(ValueError, match="gravity_model"):
        fem.tension_model(model, 0, gravity=True, gravity_model="spread")


def test_distributed_gravity_compresses_like_the_fem_at_rest(model, upright):
    """At rest upright the FEM shortens the cylinder by 0.333 mm; the
    distributed weight's mean axial load m g / 2 gives 0.353 mm (6 %), the
    lumped m g 0.707 mm (twice)."""
    fem_short = 0.1 - upright.rest.cap_position[2]
    q = fem.model_states(fem.tension_model(model, 0, gravity=True, gravity_model="distributed"), 0, [0.0])[0]
    ql = fem.model_states(fem.tension_model(model, 0, gravity=True), 0, [0.0])[0]
    d_short, l_short = 0.1 * (1.0 - q[2]), 0.1 * (1.0 - ql[2])
    assert d_short == pytest.approx(fem_short, rel=0.1)
    assert l_short == pytest.approx(2.0 * d_short, rel=1e-6)

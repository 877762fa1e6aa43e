//! The segment's weight, lumped (seed 000 eqs. 15-16) and distributed by
//! virtual work (issue 20, `softskin_core::gravity`): closed-form limits
//! of the distributed form against the lumped one, physical signs in every
//! mount, the exact Jacobian against central differences, and solves.

mod common;

use softskin_core::features::{Features, GravityModel};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::resultant::evaluate;
use softskin_core::segment::Segment;
use softskin_core::state::State;

const G: f64 = 9.81;

/// Gravity's share of `g(q)` at zero pressure: `g` with G on (in `model`)
/// less `g` with G off, the segment mounted with gravity `gravity` (m/s^2,
/// frame 1).
fn weight_share(model: GravityModel, gravity: [f64; 3], q: &State) -> [f64; 4] {
    let on = Features {
        sensor_forces: false,
        interface: false,
        sensor_plasticity: false,
        gravity_model: model,
        ..Features::ALL
    };
    let off = Features {
        gravity: false,
        ..on
    };
    let at = |f: Features| {
        let seg = common::ds10()
            .with_features(f)
            .with_gravity(gravity)
            .unwrap();
        let mem = seg.initial_memory();
        evaluate(&seg, q, &[0.0; 4], &mem, false, None).g
    };
    let (a, b) = (at(on), at(off));
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn body() -> (f64, f64, f64, f64) {
    let seg = common::ds10();
    let k = seg.stiffness();
    (seg.body().mass, seg.body().length, k.bending, k.axial)
}

/// Straight and upright, the column's weight compresses it by its mean
/// axial load `m g / 2` (distributed) against the whole `m g` (lumped):
/// `lambda - 1 = -m g / (2 K_a)` and `-m g / K_a`.
#[test]
fn upright_and_straight_the_distributed_weight_compresses_by_half() {
    let (m, _, _, ka) = body();
    let q = State::STRAIGHT;
    let d = weight_share(GravityModel::Distributed, [0.0, 0.0, -G], &q);
    let l = weight_share(GravityModel::Lumped, [0.0, 0.0, -G], &q);
    let want = -m * G / (2.0 * ka);
    assert!(
        (d[2] - want).abs() < 1e-12 * want.abs(),
        "{} vs {want}",
        d[2]
    );
    assert!(
        (l[2] - 2.0 * want).abs() < 1e-12 * want.abs(),
        "lumped {}",
        l[2]
    );
    assert!(
        d[0].abs() < 1e-15 && d[1].abs() < 1e-15 && d[3] == 0.0,
        "{d:?}"
    );
}

/// Upright and slightly bent, the weight bends it further by the mean
/// moment: `m g kappa l^2 / (12 K_b)` (distributed) against the base
/// moment's `m g kappa l^2 / (8 K_b)` (lumped), to first order in kappa.
#[test]
fn upright_and_bent_the_distributed_weight_adds_two_thirds_of_the_lumped_bend() {
    let (m, len, kb, _) = body();
    let kappa = 0.05;
    let q = State::new(kappa, 0.0, 1.0, 0.0);
    let d = weight_share(GravityModel::Distributed, [0.0, 0.0, -G], &q);
    let l = weight_share(GravityModel::Lumped, [0.0, 0.0, -G], &q);
    let want_d = m * G * kappa * len * len / (12.0 * kb);
    let want_l = m * G * kappa * len * len / (8.0 * kb);
    assert!(d[0] > 0.0 && l[0] > 0.0, "destabilising: {d:?} {l:?}");
    assert!(
        (d[0] - want_d).abs() < 1e-4 * want_d,
        "{} vs {want_d}",
        d[0]
    );
    assert!(
        (l[0] - want_l).abs() < 1e-4 * want_l,
        "{} vs {want_l}",
        l[0]
    );
    // the other direction: ky the same way
    let q = State::new(0.0, -kappa, 1.0, 0.3);
    let d = weight_share(GravityModel::Distributed, [0.0, 0.0, -G], &q);
    assert!(
        (d[1] + want_d).abs() < 1e-4 * want_d,
        "{} vs {}",
        d[1],
        -want_d
    );
    assert!(
        d[3].abs() < 1e-15,
        "upright the weight does no work on the twist: {}",
        d[3]
    );
}

/// Mounted horizontally (gravity along -x), straight, the weight bends it
/// down: the distributed form's `m g l / (6 K_b)` is a third of the lumped
/// `m g l / (2 K_b)` (mean against base moment of a uniform cantilever
/// load, small angles).
#[test]
fn horizontal_the_distributed_weight_bends_a_third_of_the_lumped() {
    let (m, len, kb, _) = body();
    let q = State::STRAIGHT;
    let d = weight_share(GravityModel::Distributed, [-G, 0.0, 0.0], &q);
    let l = weight_share(GravityModel::Lumped, [-G, 0.0, 0.0], &q);
    let want = -m * G * len / (6.0 * kb);
    assert!(
        (d[0] - want).abs() < 1e-12 * want.abs(),
        "{} vs {want}",
        d[0]
    );
    assert!(
        (l[0] - 3.0 * want).abs() < 1e-12 * want.abs(),
        "lumped {}",
        l[0]
    );
}

/// Hanging (gravity along +e3), bent: the weight straightens it and
/// stretches it, in both forms.
#[test]
fn hanging_the_weight_straightens_and_stretches() {
    for model in [GravityModel::Lumped, GravityModel::Distributed] {
        let q = State::new(8.0, -3.0, 1.0, 0.2);
        let d = weight_share(model, [0.0, 0.0, G], &q);
        assert!(d[0] < 0.0 && d[1] > 0.0, "{model:?}: restoring {d:?}");
        assert!(d[2] > 0.0, "{model:?}: stretched {d:?}");
    }
}

fn distributed(gravity: [f64; 3]) -> Segment {
    common::ds10()
        .with_features(Features {
            gravity_model: GravityModel::Distributed,
            ..Features::ALL
        })
        .with_gravity(gravity)
        .unwrap()
}

/// `dg/dq` with the distributed weight (hyper-dual second derivatives of
/// the centerline) against central differences of `g`, bent and twisted
/// states, three mounts, pressures on.
#[test]
fn the_distributed_weight_jacobian_matches_central_differences() {
    let states = [
        State::new(0.0, 0.0, 1.0, 0.0),
        State::new(6.0, -4.0, 0.96, 0.3),
        State::new(-15.0, 11.0, 0.9, -0.6),
    ];
    for gravity in [[0.0, 0.0, -G], [0.0, 0.0, G], [-G, 3.0, 0.0]] {
        let seg = distributed(gravity);
        let mem = seg.initial_memory();
        let p = [60e3, 10e3, 0.0, 30e3];
        for q in states {
            let ev = evaluate(&seg, &q, &p, &mem, true, None);
            let jac = ev.jacobian.unwrap().dg_dq;
            let h = 1e-6;
            for c in 0..4 {
                let mut up = q.to_vector();
                let mut dn = q.to_vector();
                up[c] += h;
                dn[c] -= h;
                let gu = evaluate(&seg, &State::from_vector(&up), &p, &mem, false, None).g;
                let gd = evaluate(&seg, &State::from_vector(&dn), &p, &mem, false, None).g;
                for r in 0..4 {
                    let fd = (gu[r] - gd[r]) / (2.0 * h);
                    assert!(
                        (fd - jac[(r, c)]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "gravity {gravity:?} q {q:?}: dg{r}/dq{c} {fd} vs {}",
                        jac[(r, c)]
                    );
                }
            }
        }
    }
}

/// The equilibrium with the distributed weight solves on every preset
/// over a pressure grid, upright and hanging: upright it shortens the
/// segment by less than the lumped weight (half the axial load), hanging
/// it stretches it by less. (How either changes the bend at the
/// equilibrium depends on the skin: the weight's compression also changes
/// the actuators' tension, and on SmoothSil 936 at 30 % of P_max the
/// weight, lumped or distributed, leaves the segment less bent than none;
/// at a fixed state its moment destabilises, and the lumped one's is the
/// larger, the tests above.)
#[test]
fn the_distributed_weight_solves_and_loads_the_column_less_than_the_lumped() {
    let s = EquilibriumSettings::default();
    for (name, seg) in common::all_presets(Features::ALL) {
        let pm = seg.max_pressure();
        for gravity in [[0.0, 0.0, -G], [0.0, 0.0, G]] {
            let dist = seg
                .with_features(Features {
                    gravity_model: GravityModel::Distributed,
                    ..Features::ALL
                })
                .with_gravity(gravity)
                .unwrap();
            let lump = seg.with_gravity(gravity).unwrap();
            let none = seg
                .with_features(Features {
                    gravity: false,
                    ..Features::ALL
                })
                .with_gravity(gravity)
                .unwrap();
            for f in [0.0, 0.3, 0.7, 1.0] {
                let p = [f * pm, 0.0, 0.0, 0.0];
                let at = |seg: &Segment| {
                    let mem = seg.initial_memory();
                    solve(seg, &p, &mem, Start::STRAIGHT, &s)
                        .unwrap_or_else(|e| panic!("{name} {gravity:?} {f}: {e}"))
                        .state
                };
                let (d, l, n) = (at(&dist), at(&lump), at(&none));
                if gravity[2] < 0.0 {
                    assert!(
                        d.lambda < n.lambda && l.lambda < d.lambda,
                        "{name} {f}: {d:?} {l:?} {n:?}"
                    );
                } else {
                    assert!(
                        d.lambda > n.lambda && l.lambda > d.lambda,
                        "{name} {f} hanging"
                    );
                }
            }
        }
    }
}

//! Strain stiffening of the host (issue 8, `host.rs`): the section integral
//! against an independent 2-D quadrature, the small-strain limit, the
//! Jacobian against central differences, and what it does to equilibria.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::host::correction;
use softskin_core::materials::{Hyperelastic, Material, Mode, NeoHookean, Yeoh};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::resultant::evaluate;
use softskin_core::{Features, Segment, State};

const STIFF: Features = Features {
    strain_stiffening: true,
    ..Features::ALL
};

fn with_law(seg: Segment, law: Option<Material>) -> Segment {
    let body = softskin_core::body::Body {
        host_law: law,
        ..*seg.body()
    };
    seg.with_body(body).unwrap()
}

/// A strongly stiffening Yeoh solid (C2 = C1 / 2) scaled to DS10's E0.
fn stiff_yeoh() -> Material {
    Material::Yeoh(Yeoh {
        c1: 36e3,
        c2: 18e3,
        c3: 1e3,
    })
}

/// `M(kappa) / (K_b kappa) - 1` by a 2-D rule over the disk in polar
/// coordinates, `M = int int sigma(1 + kappa rho sin(phi)) rho sin(phi) rho
/// drho dphi`, `sigma = E P / E0_law` (midpoint in the periodic `phi`,
/// Simpson in `rho`): independent of the module's substitution and Gauss
/// rule.
fn brute_h(law: &Material, e: f64, r: f64, kappa: f64) -> f64 {
    let (nphi, nrho) = (128, 400);
    let dphi = 2.0 * std::f64::consts::PI / nphi as f64;
    let drho = r / nrho as f64;
    let mut m = 0.0;
    for i in 0..nphi {
        let phi = (i as f64 + 0.5) * dphi;
        for j in 0..=nrho {
            let rho = j as f64 * drho;
            let w = if j == 0 || j == nrho {
                1.0
            } else if j % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let y = rho * phi.sin();
            let s = law.nominal_stress(Mode::Uniaxial, 1.0 + kappa * y).unwrap() * e / law.e0();
            m += w * s * y * rho * drho / 3.0 * dphi;
        }
    }
    let kb = e * std::f64::consts::PI * r.powi(4) / 4.0;
    m / (kb * kappa) - 1.0
}

#[test]
fn bending_factor_matches_an_independent_section_integral() {
    for law in [stiff_yeoh(), Material::NeoHookean(NeoHookean { mu: 72e3 })] {
        let seg = with_law(common::ds10().with_features(STIFF), Some(law));
        let r = seg.body().radius;
        for kappa in [2.0, 8.0, 20.0, 40.0] {
            let q = State::new(kappa * 0.6, kappa * 0.8, 1.0, 0.0);
            let c = correction(&seg, &q, false);
            let h = c.delta[0] / q.kx;
            assert!((c.delta[1] / q.ky - h).abs() < 1e-12, "isotropic section");
            let b = brute_h(&law, seg.body().youngs_modulus, r, kappa);
            assert!(
                (h - b).abs() < 1e-9 * (1.0 + b.abs()),
                "kappa {kappa}: h {h} vs brute force {b}"
            );
            assert!(h > 0.0, "both laws stiffen in bending (kappa {kappa}): {h}");
        }
    }
}

#[test]
fn reduces_to_the_linear_model_at_small_strain() {
    let seg = with_law(common::ds10().with_features(STIFF), Some(stiff_yeoh()));
    // h ~ a (kappa r)^2: the relative correction falls with the square
    let mut last = f64::INFINITY;
    for kappa in [1.0, 0.1, 0.01, 0.001] {
        let q = State::new(kappa, 0.0, 1.0, 0.0);
        let h = correction(&seg, &q, false).delta[0] / kappa;
        assert!(
            h >= 0.0 && h < last / 50.0 || last.is_infinite(),
            "{kappa}: {h}"
        );
        last = h;
    }
    assert!(last < 1e-8, "{last}");
    // and the straight state is untouched
    let c = correction(&seg, &State::STRAIGHT, true);
    assert_eq!(c.delta, [0.0; 4]);
    // a feature switched off: no correction at all
    let off = seg.with_features(Features::ALL);
    let c = correction(&off, &State::new(30.0, 5.0, 0.8, 0.1), true);
    assert_eq!(c.delta, [0.0; 4]);
    assert_eq!(c.jacobian, [[0.0; 4]; 4]);
}

#[test]
fn axial_law_is_the_uniaxial_law() {
    let law = stiff_yeoh();
    let seg = with_law(common::ds10().with_features(STIFF), Some(law));
    for lam in [0.7, 0.9, 0.99, 1.05, 1.2] {
        let q = State::new(0.0, 0.0, lam, 0.0);
        let c = correction(&seg, &q, false);
        let p = law.uniaxial(lam).unwrap() / law.e0();
        assert!((c.delta[2] - (p - (lam - 1.0))).abs() < 1e-14);
    }
    // compression of an incompressible solid is stiffer than linear
    let c = correction(&seg, &State::new(0.0, 0.0, 0.8, 0.0), false);
    assert!(c.delta[2] < 0.0, "{:?}", c.delta);
    // without C the stretch is not free: no axial correction
    let no_c = seg.with_features(Features {
        compressibility: false,
        ..STIFF
    });
    assert_eq!(
        correction(&no_c, &State::new(0.0, 0.0, 0.8, 0.0), false).delta[2],
        0.0
    );
}

#[test]
fn jacobian_matches_central_differences() {
    for (name, seg) in common::all_presets(STIFF) {
        let seg = with_law(seg, Some(stiff_yeoh()));
        let mem = seg.initial_memory();
        let p = vec![60e3; seg.n_actuators()];
        for q in [
            State::new(12.0, -4.0, 0.93, 0.2),
            State::new(0.3, 0.2, 1.01, -0.05),
            State::new(-25.0, 10.0, 0.85, 0.4),
        ] {
            let ev = evaluate(&seg, &q, &p, &mem, true, None);
            let c = correction(&seg, &q, true);
            let base = q.to_array();
            for j in 0..4 {
                let h = 1e-6;
                let (mut a, mut b) = (base, base);
                a[j] += h;
                b[j] -= h;
                let ca = correction(&seg, &State::from_array(a), false);
                let cb = correction(&seg, &State::from_array(b), false);
                for i in 0..4 {
                    let fd = (ca.delta[i] - cb.delta[i]) / (2.0 * h);
                    let ad = c.jacobian[i][j];
                    assert!(
                        (fd - ad).abs() <= 1e-6 * (1.0 + ad.abs()),
                        "{name}: dDelta{i}/dq{j} at {q:?}: {fd} vs {ad}"
                    );
                }
                // and it is inside dg/dq: g_eff = g_linear - Delta
                let lin = seg.with_features(Features::ALL);
                let lin = evaluate(&lin, &q, &p, &mem, true, None);
                for i in 0..4 {
                    let want = lin.jacobian.unwrap().dg_dq[(i, j)] - c.jacobian[i][j];
                    assert!(
                        (ev.jacobian.unwrap().dg_dq[(i, j)] - want).abs()
                            <= 1e-9 * (1.0 + want.abs())
                    );
                }
            }
        }
    }
}

#[test]
fn stiffening_bends_less_at_high_pressure_and_not_at_low() {
    let settings = EquilibriumSettings::default();
    // pure bending (no C): the stiffer section bends less
    let no_c = Features {
        compressibility: false,
        ..Features::ALL
    };
    for (name, lin) in common::all_presets(no_c) {
        let stiff = with_law(
            lin.with_features(Features {
                strain_stiffening: true,
                ..no_c
            }),
            Some(stiff_yeoh()),
        );
        let mut p = vec![0.0; lin.n_actuators()];
        p[0] = lin.max_pressure();
        let mem = lin.initial_memory();
        let a = solve(&lin, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        let b = solve(&stiff, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        let (ka, kb) = (a.state.curvature(), b.state.curvature());
        assert!(kb < ka, "{name}: stiffened {kb} vs linear {ka}");
        // the law sets the size: about h(kappa) of the final curvature
        let h = correction(&stiff, &b.state, false).delta[0] / b.state.kx;
        assert!(
            h > 0.0 && (ka - kb) / ka > 0.2 * h,
            "{name}: {ka} {kb} h {h}"
        );
        // small pressure: the two agree to second order in the strain
        p[0] = 0.02 * lin.max_pressure();
        let a = solve(&lin, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        let b = solve(&stiff, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        let (ka, kb) = (a.state.curvature(), b.state.curvature());
        assert!(
            (ka - kb).abs() <= 1e-2 * ka.max(1e-6) + 1e-9,
            "{name}: {ka} vs {kb}"
        );
    }
    // with C: compression of the host is stiffer than linear, the
    // centerline shortens less
    for (name, lin) in common::all_presets(Features::ALL) {
        let stiff = with_law(lin.with_features(STIFF), Some(stiff_yeoh()));
        let mut p = vec![0.0; lin.n_actuators()];
        p[0] = lin.max_pressure();
        let mem = lin.initial_memory();
        let a = solve(&lin, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        let b = solve(&stiff, &p, &mem, Start::STRAIGHT, &settings).unwrap();
        assert!(
            a.state.lambda < 1.0,
            "{name}: the actuators compress the body"
        );
        assert!(
            b.state.lambda > a.state.lambda,
            "{name}: {} vs {}",
            b.state.lambda,
            a.state.lambda
        );
    }
}

#[test]
fn converges_over_single_actuator_grids_with_the_neo_hookean_default() {
    let settings = EquilibriumSettings::default();
    for (name, lin) in common::all_presets(STIFF) {
        let seg = with_law(lin, None);
        let mem = seg.initial_memory();
        for a in 0..seg.n_actuators() {
            let mut warm = None;
            for i in 0..=20 {
                let mut p = vec![0.0; seg.n_actuators()];
                p[a] = seg.max_pressure() * i as f64 / 20.0;
                let eq = solve(&seg, &p, &mem, Start::from(warm.as_ref()), &settings)
                    .unwrap_or_else(|e| panic!("{name} actuator {a} step {i}: {e}"));
                let ev = evaluate(&seg, &eq.state, &p, &mem, false, None);
                let r = eq.state.to_array();
                for k in 0..4 {
                    assert!((r[k] - ev.g[k]).abs() < 1e-9, "{name}: residual {k}");
                }
                warm = Some(eq.state);
            }
        }
    }
}

#[test]
fn a_sensor_law_is_refused_as_host_law() {
    let seg = common::ds10();
    let s = seg.path(0).unwrap().sensor.unwrap();
    let law = softskin_core::materials::SensorLaw::from_sensor(&s).unwrap();
    let body = softskin_core::body::Body {
        host_law: Some(Material::SensorLaw(law)),
        ..*seg.body()
    };
    assert!(matches!(
        seg.with_body(body),
        Err(softskin_core::InputError::BadHostLaw(_))
    ));
}

//! The mode stresses against independent computations: central finite
//! differences of the energy along each deformation (uniaxial
//! `(l, l^-1/2, l^-1/2)`: `P = dW/dl`; equibiaxial `(l, l, l^-2)`:
//! `P = (1/2) dW/dl`; planar `(l, 1, 1/l)`: `P = dW/dl`), and the tangent
//! against finite differences of the stress.

use proptest::prelude::*;
use softskin_core::materials::{
    Hyperelastic, Material, Mode, MooneyRivlin, NeoHookean, Ogden, OgdenConvention, SensorLaw,
    Yeoh, PRESETS,
};

/// Every preset and a few hand-made laws of each kind.
fn laws() -> Vec<Material> {
    let mut v: Vec<Material> = PRESETS.iter().map(|p| p.material).collect();
    v.push(NeoHookean::new(12e3).unwrap().into());
    v.push(MooneyRivlin::new(20e3, 7e3).unwrap().into());
    v.push(MooneyRivlin::new(0.0, 9e3).unwrap().into());
    v.push(Yeoh::new(30e3, -800.0, 40.0).unwrap().into());
    v.push(
        Ogden::new(&[5e3, 1e3], &[2.3, -1.7], OgdenConvention::Classic)
            .unwrap()
            .into(),
    );
    v.push(
        Ogden::new(
            &[3e3, 20.0, -2e3],
            &[1.3, 5.0, -2.0],
            OgdenConvention::Abaqus,
        )
        .unwrap()
        .into(),
    );
    v.push(SensorLaw::PAPER.into());
    v
}

/// The principal stretches of each mode, written out here (not taken from
/// the library).
fn stretches(mode: Mode, l: f64) -> [f64; 3] {
    match mode {
        Mode::Uniaxial => [l, 1.0 / l.sqrt(), 1.0 / l.sqrt()],
        Mode::Equibiaxial => [l, l, 1.0 / (l * l)],
        Mode::Planar => [l, 1.0, 1.0 / l],
    }
}

fn factor(mode: Mode) -> f64 {
    if mode == Mode::Equibiaxial {
        0.5
    } else {
        1.0
    }
}

fn supported(m: &Material, mode: Mode) -> bool {
    !matches!(m, Material::SensorLaw(_)) || mode == Mode::Uniaxial
}

/// `factor * dW/dl` by a fourth-order central difference.
fn fd_stress(m: &Material, mode: Mode, l: f64) -> f64 {
    let h = 1e-4 * l;
    let w = |x: f64| m.energy(stretches(mode, x)).unwrap();
    let d = (8.0 * (w(l + h) - w(l - h)) - (w(l + 2.0 * h) - w(l - 2.0 * h))) / (12.0 * h);
    factor(mode) * d
}

fn check_stress(m: &Material, mode: Mode, l: f64) -> Result<(), TestCaseError> {
    let p = m.nominal_stress(mode, l).unwrap();
    let fd = fd_stress(m, mode, l);
    let tol = 1e-7 * (p.abs() + m.e0());
    prop_assert!(
        (p - fd).abs() <= tol,
        "{} {:?} l = {l}: P = {p}, FD of W = {fd}",
        m.law(),
        mode
    );
    Ok(())
}

fn check_tangent(m: &Material, mode: Mode, l: f64) -> Result<(), TestCaseError> {
    let t = m.tangent(mode, l).unwrap();
    let h = 1e-4 * l;
    let p = |x: f64| m.nominal_stress(mode, x).unwrap();
    let fd = (8.0 * (p(l + h) - p(l - h)) - (p(l + 2.0 * h) - p(l - 2.0 * h))) / (12.0 * h);
    let tol = 1e-7 * (t.abs() + m.e0());
    prop_assert!(
        (t - fd).abs() <= tol,
        "{} {:?} l = {l}: tangent = {t}, FD of P = {fd}",
        m.law(),
        mode
    );
    Ok(())
}

proptest! {
    #[test]
    fn stress_is_the_derivative_of_the_energy(l in 0.3f64..4.0) {
        for m in laws() {
            for mode in Mode::ALL {
                if supported(&m, mode) {
                    check_stress(&m, mode, l)?;
                }
            }
        }
    }

    #[test]
    fn tangent_is_the_derivative_of_the_stress(l in 0.3f64..4.0) {
        for m in laws() {
            for mode in Mode::ALL {
                if supported(&m, mode) {
                    check_tangent(&m, mode, l)?;
                }
            }
        }
    }

    /// Energy, stress and tangent do not depend on which axis is loaded.
    #[test]
    fn energy_is_isotropic(l in 0.3f64..4.0) {
        for m in laws() {
            for mode in Mode::ALL {
                if !supported(&m, mode) {
                    continue;
                }
                let [a, b, c] = stretches(mode, l);
                let w = m.energy([a, b, c]).unwrap();
                for s in [[b, c, a], [c, a, b], [a, c, b]] {
                    let v = m.energy(s).unwrap();
                    prop_assert!((v - w).abs() <= 1e-12 * w.abs() + 1e-13 * m.e0(), "{} {:?}: {v} vs {w}", m.law(), mode);
                }
            }
        }
    }
}

#[test]
fn grid_including_near_rest() {
    for m in laws() {
        for mode in Mode::ALL {
            if !supported(&m, mode) {
                continue;
            }
            for i in 0..=60 {
                let l = 0.4 + 0.05 * i as f64;
                check_stress(&m, mode, l).unwrap();
                check_tangent(&m, mode, l).unwrap();
            }
            // no cancellation at and next to the reference state
            assert_eq!(m.nominal_stress(mode, 1.0).unwrap(), 0.0, "{}", m.law());
            assert_eq!(m.energy([1.0, 1.0, 1.0]).unwrap(), 0.0);
        }
    }
}

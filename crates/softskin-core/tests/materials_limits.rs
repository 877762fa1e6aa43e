//! Small-strain limits (every law: `P ~ E0 (l - 1)` in uniaxial tension)
//! and the reductions between the laws.

use proptest::prelude::*;
use softskin_core::materials::{
    Hyperelastic, Material, Mode, MooneyRivlin, NeoHookean, Ogden, OgdenConvention, SensorLaw,
    Yeoh, PRESETS,
};

fn laws() -> Vec<Material> {
    let mut v: Vec<Material> = PRESETS.iter().map(|p| p.material).collect();
    v.push(MooneyRivlin::new(20e3, 7e3).unwrap().into());
    v.push(
        Ogden::new(&[5e3, 1e3], &[2.3, -1.7], OgdenConvention::Classic)
            .unwrap()
            .into(),
    );
    v.push(
        Ogden::new(&[5e3, 1e3], &[2.3, -1.7], OgdenConvention::Abaqus)
            .unwrap()
            .into(),
    );
    v.push(SensorLaw::PAPER.into());
    v
}

#[test]
fn uniaxial_small_strain_is_e0() {
    for m in laws() {
        let e0 = m.e0();
        assert!((e0 - 3.0 * m.mu0()).abs() <= 1e-12 * e0, "{}", m.law());
        for &d in &[1e-3, -1e-3, 1e-4, -1e-4] {
            let p = m.uniaxial(1.0 + d).unwrap();
            let lin = e0 * d;
            // the next term is O(d^2): relative error about |d| times a
            // modest factor
            assert!(
                (p - lin).abs() <= 10.0 * d.abs() * lin.abs(),
                "{}: d = {d}: {p} vs {lin}",
                m.law()
            );
        }
        let t = m.tangent(Mode::Uniaxial, 1.0).unwrap();
        assert!((t - e0).abs() <= 1e-9 * e0, "{}: {t} vs {e0}", m.law());
    }
}

#[test]
fn biaxial_and_planar_small_strain_moduli() {
    // incompressible: equibiaxial 2 E0 per direction, planar (4/3) E0
    for m in laws() {
        if matches!(m, Material::SensorLaw(_)) {
            continue;
        }
        let e0 = m.e0();
        let b = m.tangent(Mode::Equibiaxial, 1.0).unwrap();
        let p = m.tangent(Mode::Planar, 1.0).unwrap();
        assert!((b - 2.0 * e0).abs() <= 1e-9 * e0, "{}", m.law());
        assert!((p - 4.0 / 3.0 * e0).abs() <= 1e-9 * e0, "{}", m.law());
    }
}

fn same(a: &impl Hyperelastic, b: &impl Hyperelastic, l: f64) -> Result<(), TestCaseError> {
    // rounding: relative to the values and, near the rest state where
    // energies and stresses vanish, to the modulus
    let scale = 1e-13 * a.mu0();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (x.abs() + y.abs()) + scale;
    prop_assert!(close(a.mu0(), b.mu0()));
    for mode in Mode::ALL {
        let (x, y) = (
            a.nominal_stress(mode, l).unwrap(),
            b.nominal_stress(mode, l).unwrap(),
        );
        prop_assert!(close(x, y), "{:?} {l}: {x} vs {y}", mode);
        let (x, y) = (a.tangent(mode, l).unwrap(), b.tangent(mode, l).unwrap());
        prop_assert!(close(x, y), "tangent {:?} {l}: {x} vs {y}", mode);
    }
    let s = [l, 1.0 / l.sqrt(), 1.0 / l.sqrt()];
    prop_assert!(close(a.energy(s).unwrap(), b.energy(s).unwrap()));
    let s = [l, 1.3, 1.0 / (1.3 * l)];
    prop_assert!(close(a.energy(s).unwrap(), b.energy(s).unwrap()));
    Ok(())
}

proptest! {
    #[test]
    fn mooney_rivlin_without_c01_is_neo_hookean(l in 0.2f64..6.0, c10 in 1e2f64..1e6) {
        same(&MooneyRivlin::new(c10, 0.0).unwrap(), &NeoHookean::new(2.0 * c10).unwrap(), l)?;
    }

    #[test]
    fn yeoh_with_c1_only_is_neo_hookean(l in 0.2f64..6.0, c1 in 1e2f64..1e6) {
        same(&Yeoh::new(c1, 0.0, 0.0).unwrap(), &NeoHookean::new(2.0 * c1).unwrap(), l)?;
    }

    #[test]
    fn one_term_ogden_with_alpha_2_is_neo_hookean(l in 0.2f64..6.0, mu in 1e2f64..1e6) {
        let nh = NeoHookean::new(mu).unwrap();
        for conv in [OgdenConvention::Classic, OgdenConvention::Abaqus] {
            same(&Ogden::new(&[mu], &[2.0], conv).unwrap(), &nh, l)?;
        }
    }

    /// Two-term Ogden with exponents 2 and -2 is Mooney-Rivlin
    /// (classic: `C10 = mu1 / 2`, `C01 = -mu2 / 2`).
    #[test]
    fn two_term_ogden_is_mooney_rivlin(l in 0.2f64..6.0, c10 in 1e2f64..1e6, c01 in 0.0f64..1e6) {
        let og = Ogden::new(&[2.0 * c10, -2.0 * c01], &[2.0, -2.0], OgdenConvention::Classic).unwrap();
        same(&og, &MooneyRivlin::new(c10, c01).unwrap(), l)?;
    }
}

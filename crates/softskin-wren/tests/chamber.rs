//! Seed 002 eq. 5 (mixture law, area ratios) and eq. 8 (rotated compliance).
use softskin_wren::chamber::{Design, Materials, Orthotropic};
use softskin_wren::WrenError;
use std::f64::consts::PI;

#[test]
fn area_ratio_of_table1() {
    let d = Design::table1(55f64.to_radians());
    let c = d.c_vw().unwrap();
    let want = 12.0 * 2.5 * 1.0 / (2.0 * PI * 12.0 * 3.0);
    assert!((c - want).abs() < 1e-15);
    // independent of the leg angle (w_vw is measured in the section)
    assert_eq!(Design::table1(0.3).c_vw().unwrap(), c);
}

#[test]
fn mixture_law_limits_and_bounds() {
    let m = Materials::TABLE1;
    let all_tb = Orthotropic::mix(0.0, &m);
    assert_eq!(
        (all_tb.e1, all_tb.e2, all_tb.g, all_tb.nu),
        (m.e_tb, m.e_tb, m.g_tb, m.nu_tb)
    );
    let all_vw = Orthotropic::mix(1.0, &m);
    assert!((all_vw.e1 - m.e_vw).abs() < 1e-6 && (all_vw.e2 - m.e_vw).abs() < 1e-6);
    let h = Orthotropic::homogenise(&Design::table1(1.0), &m).unwrap();
    // Voigt >= Reuss, both between the constituents
    assert!(h.e1 > h.e2 && h.e2 > m.e_tb && h.e1 < m.e_vw);
    assert!(h.g > m.g_tb && h.g < m.g_vw);
    assert!(h.nu > m.nu_vw && h.nu < m.nu_tb);
}

#[test]
fn compliance_is_the_rotated_orthotropic_law() {
    let h = Orthotropic::homogenise(&Design::table1(1.0), &Materials::TABLE1).unwrap();
    for deg in [0.0f64, 20.0, 45.0, 55.0, 80.0, 90.0, 120.0] {
        let th = deg.to_radians();
        let a = h.compliance(th);
        let (s, c) = th.sin_cos();
        for (sx, sy) in [(1.0, 0.0), (0.0, 1.0), (2.0, 1.0)] {
            // to the principal axes, Hooke, and back (tensor rotation)
            let s1 = c * c * sx + s * s * sy;
            let s2 = s * s * sx + c * c * sy;
            let t12 = (sy - sx) * c * s;
            let e1 = s1 / h.e1 - h.nu * s2 / h.e1;
            let e2 = -h.nu * s1 / h.e1 + s2 / h.e2;
            let g12 = t12 / h.g;
            let ex = c * c * e1 + s * s * e2 - c * s * g12;
            let ey = s * s * e1 + c * c * e2 + c * s * g12;
            let gxy = 2.0 * c * s * (e1 - e2) + (c * c - s * s) * g12;
            let tol = 1e-12 / h.e2;
            assert!((a.a11 * sx + a.a12 * sy - ex).abs() < tol, "{deg} e_tt");
            assert!((a.a12 * sx + a.a22 * sy - ey).abs() < tol, "{deg} e_zz");
            assert!((a.a41 * sx + a.a42 * sy - gxy).abs() < tol, "{deg} gamma");
        }
    }
    let a0 = h.compliance(0.0);
    assert!((a0.a11 - 1.0 / h.e1).abs() < 1e-18 && a0.a41 == 0.0);
}

#[test]
fn rejects_bad_designs() {
    let mut d = Design::table1(1.0);
    d.t_vw = 4e-3;
    assert!(matches!(
        d.c_vw(),
        Err(WrenError::Invalid { field: "t_vw", .. })
    ));
    let mut d = Design::table1(1.0);
    d.n = 40; // 40 x 2.5 mm > 2 pi 12 mm
    assert!(matches!(
        d.c_vw(),
        Err(WrenError::Invalid { field: "n", .. })
    ));
    let mut d = Design::table1(1.0);
    d.theta0 = PI;
    assert!(d.validate().is_err());
    let mut m = Materials::TABLE1;
    m.nu_tb = 0.6;
    assert!(matches!(
        Orthotropic::homogenise(&Design::table1(1.0), &m),
        Err(WrenError::Invalid { field: "nu_tb", .. })
    ));
}

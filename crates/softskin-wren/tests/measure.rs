//! The ramp measurement model and its sensitivities.
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::identify::jacobian;
use softskin_wren::measure::{
    bar_steps, paper_calibration, paper_verification, ramp_outputs, sensitivities, xi_jacobian,
    MeasuredActuator, Ramp,
};
use softskin_wren::shell::{simulate, ShellSettings};

/// On the step grid the ramp's value is the simulation's own; between steps
/// it lies between its neighbours.
#[test]
fn ramp_reads_the_simulation() {
    let d = Design::table1(70f64.to_radians());
    let s = ShellSettings::default();
    let sim = simulate(&d, &Materials::TABLE1, &s).unwrap();
    let out = ramp_outputs(&d, &Materials::TABLE1, &s, &[0.5e5, 1e5]).unwrap();
    assert_eq!(
        out,
        vec![sim.u_z[100], sim.phi_z[100], sim.u_z[200], sim.phi_z[200]]
    );
    let r = Ramp::run(&d, &Materials::TABLE1, &s, 1e5).unwrap();
    let (u, _) = r.at(0.5e5 + 250.0);
    let (lo, hi) = (
        sim.u_z[100].min(sim.u_z[101]),
        sim.u_z[100].max(sim.u_z[101]),
    );
    assert!(u >= lo && u <= hi);
}

/// d/dP from the ramp against the difference of separate runs to P +- h;
/// d/dxi on the ramp model against identify::jacobian (one run per
/// pressure): they differ by the scheme's O(dP) step error only.
#[test]
fn sensitivities_agree_with_independent_differences() {
    let d = Design::table1(70f64.to_radians());
    let m = Materials::TABLE1;
    let s = ShellSettings::default();
    let sens = sensitivities(&d, &m, &s, &[0.5e5, 1e5]).unwrap();
    let at = |p: f64| {
        let sim = simulate(&d, &m, &ShellSettings { pressure: p, ..s }).unwrap();
        (sim.final_u_z(), sim.final_phi_z())
    };
    let h = 1e3;
    let (a, b) = (at(0.5e5 + h), at(0.5e5 - h));
    let du = (a.0 - b.0) / (2.0 * h);
    let dphi = (a.1 - b.1) / (2.0 * h);
    assert!(
        (sens.d_rho[0][0] / du - 1.0).abs() < 0.02,
        "{} {du}",
        sens.d_rho[0][0]
    );
    assert!(
        (sens.d_rho[1][0] / dphi - 1.0).abs() < 0.02,
        "{} {dphi}",
        sens.d_rho[1][0]
    );
    assert!(sens.d_rho.iter().all(|r| r[7] == 0.0));
    let j = jacobian(&d, &m, &s, &[0.5e5, 1e5]).unwrap();
    for (row, (a, b)) in sens.d_xi.iter().zip(&j.rows).enumerate() {
        for k in [1, 3] {
            assert!(
                (a[k] / b[k] - 1.0).abs() < 0.02,
                "row {row} col {k}: {} {}",
                a[k],
                b[k]
            );
        }
    }
    let act = MeasuredActuator::from_table("t", 3.0, 70.0, 1.0, 2.5, 12, &[0.5, 1.0]);
    let xj = xi_jacobian(&act, &m, &s).unwrap();
    assert_eq!(xj.rows, sens.d_xi);
    // physics: a stiffer TangoBlack turns the top less
    assert!(
        sens.d_xi[3][1] > 0.0,
        "d phi / d E_tb = {}",
        sens.d_xi[3][1]
    );
}

#[test]
fn paper_poses_and_bad_pressures() {
    let c = paper_calibration();
    assert_eq!(
        c.iter().map(|a| a.pressures.len()).collect::<Vec<_>>(),
        vec![3, 6, 7]
    );
    let v = paper_verification();
    assert_eq!(v.len(), 7);
    assert_eq!(v[5].design.n, 12);
    assert_eq!(bar_steps(0.1, 0.4), vec![0.1, 0.2, 0.3, 0.4]);
    let d = Design::table1(1.2);
    let m = Materials::TABLE1;
    let s = ShellSettings::default();
    for p in [vec![], vec![0.0], vec![-1.0], vec![f64::NAN]] {
        let e = ramp_outputs(&d, &m, &s, &p).unwrap_err();
        assert!(e.to_string().contains("pressures"), "{e}");
    }
}

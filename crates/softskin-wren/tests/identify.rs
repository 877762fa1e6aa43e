//! Seed 002 section IV.B: identification Jacobian, scaled singular values,
//! identifiable parameters.
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::identify::{
    identifiability, jacobian, jacobian_with_step, scaled, svd6, Jacobian, Scaling, DPHI_Z, DU_Z,
    NXI, XI_NAMES,
};
use softskin_wren::shell::ShellSettings;

const PRESSURES: [f64; 2] = [0.5e5, 1e5];

fn jac(deg: f64) -> Jacobian {
    jacobian(
        &Design::table1(f64::to_radians(deg)),
        &Materials::TABLE1,
        &ShellSettings::default(),
        &PRESSURES,
    )
    .unwrap()
}

fn e3(x: &[f64]) -> Vec<String> {
    x.iter().map(|v| format!("{v:.3e}")).collect()
}

fn names(id: &[bool; NXI]) -> Vec<&'static str> {
    (0..NXI).filter(|&j| id[j]).map(|j| XI_NAMES[j]).collect()
}

/// Table I's values, the poses `theta0 in {25, 55, 75} deg` at `P = 0.5`
/// and 1 bar (12 measurements).
///
/// The model agrees with the paper: only `E_tb` and `G_tb` are identifiable,
/// with nominal scaling and a 10 % target (threshold 10) as with eq. 19's
/// `dxi` scaling and eq. 15's threshold 1. Scaled singular values (nominal
/// scaling): about `543, 115, 1.1, 0.21, 1e-9, 5e-10`; with eq. 19's scaling
/// `41, 8.7, 0.21, 0.009, ...`. The chamber is a soft TangoBlack wall with
/// a thin VeroWhite lattice (`c_vw ~ 0.13`): the homogenised compliances
/// are dominated by `1/E_tb` and `1/G_tb`, VeroWhite's constants move the
/// outputs by less than one accuracy unit even for a 100 % change, and the
/// Poisson ratios barely matter (the columns of `nu` are ~ 1e-2..1 units).
///
/// The two vanishing singular values are structural, not numerical: the
/// material enters only through eq. 5's four homogenised constants
/// `(E, E', G, nu)`, with the same `c_vw` for every pose that only changes
/// `theta0` (or `P`). So `G_vw` and `G_tb` act only through the harmonic
/// mean `G`, and `nu_vw`, `nu_tb` only through `nu`: two exact collinear
/// pairs, rank 4 at most. (Poses differing in `n`, `w_vw`, `t_vw`, `t0` or
/// `R0` change `c_vw` and lift the degeneracy, see the next test.)
#[test]
fn table1_poses_identify_e_tb_and_g_tb_only() {
    let jacs: Vec<Jacobian> = [25.0, 55.0, 75.0].into_iter().map(jac).collect();
    let expected = [false, true, false, true, false, false];

    let nominal = identifiability(&jacs, &Scaling::nominal(&Materials::TABLE1), 10.0).unwrap();
    let sv = nominal.singular_values;
    eprintln!(
        "nominal scaling: sv = {:?}, identifiable = {:?}, eliminated = {:?}, O1 = {:.4e}",
        e3(&sv),
        names(&nominal.identifiable),
        nominal.eliminated,
        nominal.observability_index_o1
    );
    assert_eq!(
        nominal.identifiable,
        expected,
        "{:?}",
        names(&nominal.identifiable)
    );
    assert_eq!(nominal.measurements, 12);
    assert!(sv.windows(2).all(|w| w[0] >= w[1]));
    assert!(sv[1] > 10.0 && sv[2] < 10.0, "{sv:?}");
    assert!(sv[4] < 1e-6 * sv[0], "structural rank 4: {sv:?}");
    // the two leading right singular vectors live in the (E_tb, G_tb) plane
    for v in &nominal.right_singular_vectors[..2] {
        assert!(v[1] * v[1] + v[3] * v[3] > 0.999, "{v:?}");
    }
    // O1 of the identifiable columns ~ sigma_1 sigma_2 (their plane)
    let o1 = nominal.observability_index_o1;
    assert!((o1 / (sv[0] * sv[1]) - 1.0).abs() < 0.01, "{o1} {sv:?}");

    let paper = identifiability(&jacs, &Scaling::paper(), 1.0).unwrap();
    eprintln!(
        "eq. 19 scaling: sv = {:?}, identifiable = {:?}",
        e3(&paper.singular_values),
        names(&paper.identifiable)
    );
    assert_eq!(paper.identifiable, expected);

    // each pose alone (4 measurements) already gives the same verdict
    for j in &jacs {
        let one = identifiability(
            std::slice::from_ref(j),
            &Scaling::nominal(&Materials::TABLE1),
            10.0,
        )
        .unwrap();
        assert_eq!(one.identifiable, expected);
        assert_eq!(one.o1_all, one.singular_values.iter().product::<f64>());
    }
}

/// The paper's calibration actuators C1-C3 (Table III: `t0 = 3 mm,
/// theta0 = 70 deg, t_vw = 1 mm, w_vw = 2.5 mm`, `n = 10, 18, 24`) at 0.5
/// and 1 bar: different `n` give different `c_vw`, the rank is no longer
/// capped at 4, but the verdict is still `E_tb` and `G_tb` only; and the
/// softest one, C1, has the largest O1 of the three, as the paper found.
#[test]
fn table3_calibration_actuators() {
    let m = Materials::TABLE1;
    let sc = Scaling::nominal(&m);
    let js: Vec<Jacobian> = [10u32, 18, 24]
        .into_iter()
        .map(|n| {
            let d = Design {
                n,
                ..Design::table1(f64::to_radians(70.0))
            };
            jacobian(&d, &m, &ShellSettings::default(), &PRESSURES).unwrap()
        })
        .collect();
    let all = identifiability(&js, &sc, 10.0).unwrap();
    eprintln!(
        "C1-C3: sv = {:?}, identifiable = {:?}",
        e3(&all.singular_values),
        names(&all.identifiable)
    );
    assert_eq!(all.identifiable, [false, true, false, true, false, false]);
    assert!(all.singular_values[4] > 1e-6 * all.singular_values[0]);
    let o1: Vec<f64> = js
        .iter()
        .map(|j| {
            identifiability(std::slice::from_ref(j), &sc, 10.0)
                .unwrap()
                .observability_index_o1
        })
        .collect();
    eprintln!("O1 of C1, C2, C3: {:?}", e3(&o1));
    assert!(o1[0] > o1[1] && o1[1] > o1[2], "{o1:?}");
}

/// The default step (1e-4 relative) agrees with a ten times coarser one
/// (central differences: error O(h^2)); this also checks the backward
/// stencil used for `nu_tb = 0.5` at the domain limit.
#[test]
fn jacobian_matches_coarser_step() {
    let d = Design::table1(f64::to_radians(55.0));
    let fine = jac(55.0);
    let coarse = jacobian_with_step(
        &d,
        &Materials::TABLE1,
        &ShellSettings::default(),
        &PRESSURES,
        1e-3,
    )
    .unwrap();
    assert_eq!(fine.rows.len(), 4);
    assert_eq!(fine.measurements, coarse.measurements);
    let sc = Scaling::nominal(&Materials::TABLE1);
    let (f, c) = (scaled(&fine, &sc).unwrap(), scaled(&coarse, &sc).unwrap());
    for (rf, rc) in f.iter().zip(&c) {
        let big = rf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for j in 0..NXI {
            let tol = 1e-3 * rf[j].abs() + 1e-6 * big;
            assert!((rf[j] - rc[j]).abs() <= tol, "{j}: {} vs {}", rf[j], rc[j]);
        }
    }
}

/// Scaling: column `j` of the scaled Jacobian is the raw column times
/// `s_j`, rows divided by `du_z` / `dphi_z`; doubling a parameter's scale
/// doubles its column and leaves the others alone.
#[test]
fn scaling_scales_columns() {
    let j = jac(75.0);
    let m = Materials::TABLE1;
    let base = Scaling::nominal(&m);
    let s0 = scaled(&j, &base).unwrap();
    let xi = m.to_array();
    for (i, (row, raw)) in s0.iter().zip(&j.rows).enumerate() {
        let dm = if i % 2 == 0 { DU_Z } else { DPHI_Z };
        for k in 0..NXI {
            assert!((row[k] - raw[k] * xi[k] / dm).abs() <= 1e-12 * row[k].abs());
        }
    }
    for k in 0..NXI {
        let mut sc = base;
        sc.params[k] *= 2.0;
        let s1 = scaled(&j, &sc).unwrap();
        for (r0, r1) in s0.iter().zip(&s1) {
            for c in 0..NXI {
                let f = if c == k { 2.0 } else { 1.0 };
                assert!((r1[c] - f * r0[c]).abs() <= 1e-12 * r1[c].abs());
            }
        }
    }
}

/// The Jacobi SVD: `A^T A v_k = sigma_k^2 v_k`, orthonormal `V`, the sum of
/// squared singular values equals the Frobenius norm, and a 2 x 6 matrix
/// has four zero singular values.
#[test]
fn svd6_is_an_svd() {
    let a: Vec<[f64; NXI]> = (0..9)
        .map(|i| {
            let mut r = [0.0; NXI];
            for (j, x) in r.iter_mut().enumerate() {
                *x = ((i * 7 + j * 3) as f64).sin() * (1.0 + j as f64).powi(2);
            }
            r
        })
        .collect();
    let svd = svd6(&a);
    let frob: f64 = a.iter().flatten().map(|x| x * x).sum();
    let ssq: f64 = svd.singular_values.iter().map(|s| s * s).sum();
    assert!((frob - ssq).abs() < 1e-12 * frob);
    for (k, v) in svd.right_singular_vectors.iter().enumerate() {
        let av: Vec<f64> = a
            .iter()
            .map(|r| (0..NXI).map(|j| r[j] * v[j]).sum())
            .collect();
        for c in 0..NXI {
            let atav: f64 = a.iter().zip(&av).map(|(r, x)| r[c] * x).sum();
            let s2 = svd.singular_values[k].powi(2);
            assert!((atav - s2 * v[c]).abs() < 1e-10 * frob, "{k} {c}");
        }
        for (l, w) in svd.right_singular_vectors.iter().enumerate() {
            let dot: f64 = (0..NXI).map(|j| v[j] * w[j]).sum();
            let want = if k == l { 1.0 } else { 0.0 };
            assert!((dot - want).abs() < 1e-12);
        }
    }
    let short = svd6(&a[..2]);
    assert!(short.singular_values[1] > 0.0);
    assert!(short.singular_values[2..].iter().all(|&s| s < 1e-12 * frob));
}

#[test]
fn bad_inputs_are_errors() {
    let d = Design::table1(1.0);
    let (m, s) = (Materials::TABLE1, ShellSettings::default());
    assert!(jacobian(&d, &m, &s, &[]).is_err());
    assert!(jacobian(&d, &m, &s, &[-1.0]).is_err());
    assert!(jacobian_with_step(&d, &m, &s, &[1e5], 0.0).is_err());
    assert!(identifiability(&[], &Scaling::paper(), 1.0).is_err());
    let j = jac(55.0);
    assert!(identifiability(std::slice::from_ref(&j), &Scaling::paper(), 0.0).is_err());
    let mut sc = Scaling::paper();
    sc.du_z = 0.0;
    assert!(identifiability(&[j], &sc, 1.0).is_err());
}

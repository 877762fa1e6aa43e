//! What each preset's sensors can and cannot see (issue 14's observability
//! numbers, `docs/estimation.md`): at rest, with actuator 1 at half and at
//! full pressure, each state component's largest sensor sensitivity
//! `|dl_x,j / dq_c|` (mm per state unit, eq. 14 through the interface), the
//! sensors' information about the state at 0.1 mm noise (eigenvalues of
//! `J^T J / sigma^2`), the per-tick standard deviation along its weakest
//! direction and that direction, and a pressure's effect on its own path's
//! sensor at fixed shape (mm per 10 kPa).
//!
//! Run: `cargo run --release -p softskin-replay --example observability`.

use nalgebra::{Matrix4, SymmetricEigen, Vector4};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::resultant::evaluate;

fn main() {
    let sigma = 1e-4;
    println!("| preset | actuator 1 | d l / d kx (mm m) | d l / d ky (mm m) | d l / d lambda (mm) | d l / d alpha (mm/rad) | weakest direction (kx, ky, lambda, alpha) | its sd per tick at 0.1 mm | a pressure on its sensor (mm / 10 kPa) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in softskin_model::preset_names() {
        let seg = softskin_model::load(name)
            .and_then(|f| f.to_segment())
            .expect("preset loads");
        let mem = seg.initial_memory();
        let na = seg.n_actuators();
        for frac in [0.0, 0.5, 1.0] {
            let mut p = vec![0.0; na];
            p[0] = frac * seg.max_pressure();
            let Ok(eq) = solve(
                &seg,
                &p,
                &mem,
                Start::STRAIGHT,
                &EquilibriumSettings::default(),
            ) else {
                println!(
                    "| {name} | {:.0} % | no equilibrium | | | | | | |",
                    frac * 100.0
                );
                continue;
            };
            let ev = evaluate(&seg, &eq.state, &p, &mem, true, None);
            let jacobian = ev.jacobian.expect("requested");
            let mut info = Matrix4::zeros();
            let mut max = [0.0f64; 4];
            let mut dp = 0.0f64;
            for j in 0..seg.n_sensors() {
                let k = seg.sensor_path(j).expect("sensor path");
                let ps = &ev.paths[k];
                let row = Vector4::from(jacobian.dl_dq[k]) * ps.dlx_dlk;
                for c in 0..4 {
                    max[c] = max[c].max(row[c].abs());
                }
                info += row * row.transpose() / (sigma * sigma);
                let k_int = seg.path(k).and_then(|q| q.interface_stiffness);
                if let (Some(ki), true, true) = (
                    k_int,
                    seg.features().interface,
                    seg.path(k).is_some_and(|q| q.actuator.is_some()),
                ) {
                    dp = dp.max((ps.dt_dp / ki * 1e4).abs());
                }
            }
            let f = seg.features();
            for (i, on) in [true, true, f.compressibility, f.twist].iter().enumerate() {
                if !on {
                    info.row_mut(i).fill(0.0);
                    info.column_mut(i).fill(0.0);
                    info[(i, i)] = f64::INFINITY.min(1e300);
                }
            }
            let e = SymmetricEigen::new(info);
            let (i, lam) = e
                .eigenvalues
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, v)| (i, *v))
                .expect("four");
            let v = e.eigenvectors.column(i);
            let sd = if lam > 0.0 {
                1.0 / lam.sqrt()
            } else {
                f64::INFINITY
            };
            // beyond ~100 state units per tick the sensors do not see it
            let sd = if sd > 100.0 {
                "not seen (> 100)".to_string()
            } else {
                format!("{sd:.3}")
            };
            println!(
                "| {name} | {:.0} % | {:.2} | {:.2} | {:.1} | {:.2} | ({:.2}, {:.2}, {:.3}, {:.2}) | {sd} | {:.3} |",
                frac * 100.0,
                max[0] * 1e3,
                max[1] * 1e3,
                max[2] * 1e3,
                max[3] * 1e3,
                v[0],
                v[1],
                v[2],
                v[3],
                dp * 1e3,
            );
        }
    }
}

//! The bundled presets through the facade: each loads from its TOML file,
//! converges under the paper's sweep protocol (each actuator alone,
//! 0 -> P_max), and moves the tracked points of its top cap by an amount of
//! the paper's order (seed 000: 49 to 78 mm of maximum travel).

use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::fit::travel::max_travel as travel;
use softskin::paper::seed000::paper_max_travel;

/// Largest distance any of the eight rim markers travels over the sweep
/// (m): seed 000 eq. 20's `l_max`, computed in one place
/// (`softskin_fit::travel::max_travel`).
fn max_travel(name: &str) -> f64 {
    let m = softskin::model::load(name).expect("preset");
    travel(&m).expect("sweep converges")
}

#[test]
fn every_preset_sweeps_and_moves_its_markers() {
    // paper (seed 000 sections 4.1.1 and 4.4): l_max per experiment, for
    // the originals and their calibrated twins (docs/calibration.md)
    assert_eq!(softskin::model::preset_names().len(), 10);
    for name in softskin::model::preset_names() {
        let l_max = paper_max_travel(name).expect("the paper's l_max");
        let t = max_travel(name);
        println!(
            "{name}: max travel {:.1} mm (paper {:.0} mm)",
            t * 1e3,
            l_max * 1e3
        );
        // same order of magnitude as the paper; the figure itself is issue 5's comparison
        assert!(t > 0.2 * l_max && t < 3.0 * l_max, "{name}: {t}");
    }
}

#[test]
fn softer_hosts_travel_further() {
    let e = max_travel("parallel-ecoflex0050");
    let d = max_travel("parallel-dragonskin10");
    let s = max_travel("parallel-smoothsil936");
    assert!(e > d && d > s, "{e} {d} {s}");
}

/// A very soft host (EcoFlex 00-50's preset with compressibility, E fitted
/// down to 5.5 kPa, as a diagnose step once did; issue 15): its generalised
/// forces are sums of terms large enough that rounding keeps the
/// equilibrium residual just above the 1e-12 tolerance, and Newton used to
/// spend its 60 iterations there and fail. It converges, at the rounding
/// floor, on the whole of actuator 2's sweep.
#[test]
fn a_very_soft_host_converges_at_the_rounding_floor() {
    let mut m = softskin::model::load("parallel-ecoflex0050").expect("preset");
    m.body.youngs_modulus = Some(5.5459e3);
    m.features.gravity = false;
    let seg = m.to_segment().expect("segment");
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    for k in 0..=30 {
        let p = [0.0, seg.max_pressure() * k as f64 / 30.0, 0.0, 0.0];
        let e =
            solve(&seg, &p, &mem, Start::STRAIGHT, &s).unwrap_or_else(|e| panic!("step {k}: {e}"));
        assert!(
            e.report.residual <= softskin::core::mechanics::ROUNDING_FLOOR * s.tolerance,
            "step {k}: residual {}",
            e.report.residual
        );
    }
}

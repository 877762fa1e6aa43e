//! Issue 16's closed-loop matrix, measured: on parallel-dragonskin10 and
//! parallel-ecoflex0050, spiral and square, with gravity hidden from the
//! model, the host modulus 20 % off in the plant, and truth = model, the
//! eq. 20 tracking error of the feedforward and the closed-loop runs and
//! their command variation.
//!
//! Run: `cargo run --release -p softskin-replay --example loop_matrix
//! [-- --duration S --time-constant S --rate HZ]` (prints a Markdown table).

use softskin_replay::closed_loop::{run_loop, LoopSettings, LoopSummary};
use softskin_replay::Protocol;

/// How the plant departs from the model.
#[derive(Clone, Copy, Debug)]
pub enum Case {
    /// The plant is the model.
    Exact,
    /// The plant has gravity; the model has not.
    GravityHidden,
    /// The plant's host modulus is the model's times this.
    Modulus(f64),
}

impl Case {
    /// A name for tables.
    pub fn name(self) -> String {
        match self {
            Case::Exact => "truth = model".into(),
            Case::GravityHidden => "gravity hidden".into(),
            Case::Modulus(k) => format!("host modulus {:+.0} %", (k - 1.0) * 100.0),
        }
    }
}

/// One cell of the matrix.
pub fn cell(preset: &str, protocol: Protocol, case: Case, opts: &LoopSettings) -> LoopSummary {
    let mut model = softskin_model::load(preset).expect("preset");
    let mut o = LoopSettings {
        protocol,
        ..opts.clone()
    };
    match case {
        Case::Exact => {}
        Case::GravityHidden => {
            model.features.gravity = false;
            o.set.push("features.gravity=true".into());
        }
        Case::Modulus(k) => {
            let e = model.body.youngs_modulus.expect("the presets give E0");
            o.set.push(format!("body.youngs_modulus={}", e * k));
        }
    }
    o.estimator = model.estimator_settings();
    run_loop(&model, preset, &o).expect("the loop runs")
}

fn main() {
    let mut opts = LoopSettings::default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    for w in args.windows(2) {
        match w[0].as_str() {
            "--duration" => opts.duration = w[1].parse().expect("a number"),
            "--time-constant" => opts.feedback.time_constant = w[1].parse().expect("a number"),
            "--rate" => opts.rate = w[1].parse().expect("a number"),
            _ => {}
        }
    }
    println!("| preset | protocol | case | feedforward eq. 20 | closed loop eq. 20 | / feedforward | worst, ff / cl (mm) | command variation cl / ff | tick us median / max (cl) | failed ticks |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for preset in ["parallel-dragonskin10", "parallel-ecoflex0050"] {
        for protocol in [Protocol::Spiral, Protocol::Square] {
            for case in [
                Case::Exact,
                Case::GravityHidden,
                Case::Modulus(1.2),
                Case::Modulus(0.8),
            ] {
                let s = cell(preset, protocol, case, &opts);
                let (f, c) = (&s.feedforward, &s.closed_loop);
                if std::env::var_os("LOOP_DEBUG").is_some() {
                    for (name, r) in [("ff", f), ("cl", c)] {
                        let n = r.plant.len() as f64;
                        let mut e = [0.0; 4];
                        let mut t = [0.0; 4];
                        for k in 0..r.plant.len() {
                            for a in 0..4 {
                                e[a] += (r.estimate[k][a] - r.plant[k][a]).powi(2) / n;
                                t[a] += (s.target[k][a] - r.plant[k][a]).powi(2) / n;
                            }
                        }
                        eprintln!(
                            "{name}: rms estimate-plant {:?} rms target-plant {:?}",
                            e.map(f64::sqrt),
                            t.map(f64::sqrt)
                        );
                    }
                }
                // (an exact model's feedforward error is zero: no ratio)
                let ratio = if f.tracking_error > 1e-9 {
                    format!("{:.2}", s.ratio())
                } else {
                    "-".into()
                };
                println!(
                    "| {preset} | {} | {} | {:.2} % | {:.2} % | {ratio} | {:.2} / {:.2} | {:.2} | {:.0} / {:.0} | {} |",
                    protocol.name(),
                    case.name(),
                    f.tracking_error * 100.0,
                    c.tracking_error * 100.0,
                    f.worst_error * 1e3,
                    c.worst_error * 1e3,
                    c.command_variation / f.command_variation,
                    c.tick_us_median,
                    c.tick_us_max,
                    c.estimator_failures + c.control_failures,
                );
            }
        }
    }
}

//! Issue 17, "calibrated presets": fits each host's Young's modulus to the
//! paper's maximum travel on the parallel skin (seed 000 section 4.1.1:
//! 78 / 67 / 49 mm), checks the fitted moduli on the twisting skin
//! (section 4.4: 74 / 66 mm, held out), and prints the tables of
//! docs/calibration.md: the fits (status, iterations, residual), their
//! uncertainty (the paper's reading, and the spread under the parameters
//! held fixed), and l_max before and after, paper beside model.
//!
//! Run: `cargo run --release -p softskin-fit --example calibrate_travel`.

use softskin_fit::params::Param;
use softskin_fit::travel::{fit_modulus_to_travel, max_travel};
use softskin_fit::{FitError, TravelFit, TravelFitSettings};
use softskin_model::ModelFile;
use softskin_paper::seed000::paper_max_travel;

/// Standard deviation assumed for the paper's l_max (m): it prints whole
/// millimetres (rounding: +-0.5 mm, sd 0.29 mm); 1 mm also covers the
/// motion-capture markers' placement (docs/calibration.md).
const SIGMA_TRAVEL: f64 = 1e-3;

/// Relative change of each parameter held fixed, for the spread.
const HELD: f64 = 0.2;

/// (parallel preset, twisting preset on the same host, or none)
const HOSTS: [(&str, Option<&str>); 3] = [
    ("parallel-ecoflex0050", Some("twisting-ecoflex0050")),
    ("parallel-dragonskin10", Some("twisting-dragonskin10")),
    ("parallel-smoothsil936", None),
];

fn paper(name: &str) -> Result<f64, FitError> {
    paper_max_travel(name).ok_or_else(|| FitError::Unknown {
        what: "preset",
        name: name.into(),
        reason: "not in seed000_max_travel.csv".into(),
    })
}

fn scaled(model: &ModelFile, params: &[Param], factor: f64) -> Result<ModelFile, FitError> {
    let mut m = model.clone();
    for p in params {
        let v = p.get(&m)?;
        p.set(&mut m, v * factor)?;
    }
    Ok(m)
}

fn with_modulus(name: &str, e: f64) -> Result<ModelFile, FitError> {
    with_modulus_of(&softskin_model::load(name)?, e)
}

/// The moduli (Pa) either side of a closest approach where `l_max` has
/// fallen by `drop` (m) from `peak`: what a reading uncertainty of `drop`
/// leaves of the modulus at a flat extremum (bisection in ln E on each side,
/// from a factor 4 away).
fn within_of_peak(model: &ModelFile, peak: f64, drop: f64) -> Result<[f64; 2], FitError> {
    let e0 = Param::YoungsModulus.get(model)?;
    let g = |e: f64| -> Result<f64, FitError> {
        max_travel(&with_modulus_of(model, e)?).map(|l| l - (peak - drop))
    };
    let mut out = [e0, e0];
    for (k, far) in [e0 / 4.0, e0 * 4.0].into_iter().enumerate() {
        let (mut a, mut b) = (e0.ln(), far.ln());
        if g(far)? > 0.0 {
            out[k] = far;
            continue;
        }
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if g(m.exp())? > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        out[k] = (0.5 * (a + b)).exp();
    }
    Ok(out)
}

fn with_modulus_of(model: &ModelFile, e: f64) -> Result<ModelFile, FitError> {
    let mut m = model.clone();
    Param::YoungsModulus.set(&mut m, e)?;
    Ok(m)
}

fn row(name: &str, before: f64, after: f64, tol: f64, held_out: bool) -> Result<(), FitError> {
    let l = paper(name)?;
    let err = (after - l) / l;
    println!(
        "| {name}{} | {:.0} | {:.1} ({:+.1} %) | {:.1} | {:+.1} % | {:.0} % | {} |",
        if held_out { " (held out)" } else { "" },
        l * 1e3,
        before * 1e3,
        100.0 * (before - l) / l,
        after * 1e3,
        100.0 * err,
        100.0 * tol,
        if err.abs() <= tol { "pass" } else { "miss" }
    );
    Ok(())
}

fn main() -> Result<(), FitError> {
    let settings = TravelFitSettings::default();
    let mut fits: Vec<(&str, Option<&str>, TravelFit)> = Vec::new();
    println!("## Fits (body.youngs_modulus to the parallel skin's l_max)\n");
    println!("| preset | paper l_max (mm) | start E (kPa) | fitted E (kPa) | l_max there (mm) | status | bracket evals + iterations | residual (mm) | d l_max / d ln E (mm) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (par, tw) in HOSTS {
        let m = softskin_model::load(par)?;
        let f = fit_modulus_to_travel(&m, paper(par)?, &settings)?;
        println!(
            "| {par} | {:.0} | {:.1} | {:.2} | {:.2} | {:?}{} | {} + {} | {:+.4} | {:.3} |",
            f.target * 1e3,
            f.start * 1e-3,
            f.youngs_modulus * 1e-3,
            f.travel * 1e3,
            f.status,
            if f.at_bound { " (at a bound)" } else { "" },
            f.bracket_evaluations,
            f.iterations,
            f.residual * 1e3,
            f.slope * f.youngs_modulus * 1e3
        );
        fits.push((par, tw, f));
    }

    println!(
        "\n## Uncertainty of the fitted moduli (kPa)\n\n\
         reading: sd {:.0} mm of the paper's l_max through d l_max / d E; \
         held fixed: each refitted with the parameter {:.0} % lower / higher\n",
        SIGMA_TRAVEL * 1e3,
        HELD * 1e2
    );
    println!("Each refit: E in kPa, and in brackets the l_max it reaches in mm.\n");
    println!("| preset | E | sd (reading) | mass -/+ | interface constants -/+ | P_max -/+ 5 % | largest spread |");
    println!("|---|---|---|---|---|---|---|");
    for (par, _, f) in &fits {
        let m = softskin_model::load(par)?;
        let interface: Vec<Param> = (0..m.paths.len())
            .filter(|k| m.paths[*k].interface_stiffness.is_some())
            .map(Param::InterfaceStiffness)
            .collect();
        let refit = |m: ModelFile| -> Result<(f64, f64), FitError> {
            let r = fit_modulus_to_travel(&m, f.target, &settings)?;
            Ok((r.youngs_modulus, r.travel))
        };
        let mass = [
            refit(scaled(&m, &[Param::Mass], 1.0 - HELD)?)?,
            refit(scaled(&m, &[Param::Mass], 1.0 + HELD)?)?,
        ];
        let int = [
            refit(scaled(&m, &interface, 1.0 - HELD)?)?,
            refit(scaled(&m, &interface, 1.0 + HELD)?)?,
        ];
        let mut pm = [m.clone(), m.clone()];
        pm[0].limits.max_pressure *= 0.95;
        pm[1].limits.max_pressure *= 1.05;
        let [p0, p1] = pm;
        let pmax = [refit(p0)?, refit(p1)?];
        let e = f.youngs_modulus;
        let spread = [mass, int, pmax]
            .iter()
            .flat_map(|v| v.iter().map(|x| (x.0 - e).abs()))
            .fold(0.0f64, f64::max);
        let fmt = |v: [(f64, f64); 2]| {
            format!(
                "{:.1} ({:.1}) / {:.1} ({:.1})",
                v[0].0 * 1e-3,
                v[0].1 * 1e3,
                v[1].0 * 1e-3,
                v[1].1 * 1e3
            )
        };
        let sd = match f.modulus_std(SIGMA_TRAVEL) {
            Some(s) => format!("{:.2} ({:.1} %)", s * 1e-3, 100.0 * s / e),
            None => {
                let [lo, hi] = within_of_peak(&f.model, f.travel, SIGMA_TRAVEL)?;
                format!(
                    "none ({:?}); l_max within {:.0} mm of its peak for E in [{:.1}, {:.1}]",
                    f.status,
                    SIGMA_TRAVEL * 1e3,
                    lo * 1e-3,
                    hi * 1e-3
                )
            }
        };
        println!(
            "| {par} | {:.1} | {sd} | {} | {} | {} | {:.1} ({:.0} %) |",
            e * 1e-3,
            fmt(mass),
            fmt(int),
            fmt(pmax),
            spread * 1e-3,
            100.0 * spread / e
        );
    }

    println!("\n## l_max, paper beside model (mm)\n");
    println!(
        "| preset | paper | uncalibrated (error) | calibrated | error | tolerance | pass/miss |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut held_out = Vec::new();
    for (par, tw, f) in &fits {
        row(par, f.start_travel, f.travel, 0.10, false)?;
        if let Some(tw) = tw {
            let before = max_travel(&softskin_model::load(tw)?)?;
            let after = max_travel(&with_modulus(tw, f.youngs_modulus)?)?;
            held_out.push((*tw, before, after, f.youngs_modulus));
        }
    }
    for (tw, before, after, _) in &held_out {
        row(tw, *before, *after, 0.15, true)?;
    }

    println!("\n## What the twisting skin alone would need (not shipped: by how much one modulus cannot match both)\n");
    println!("| host | E from the parallel skin (kPa) | E the twisting skin's l_max needs (kPa) | its sd (reading, kPa) | ratio |");
    println!("|---|---|---|---|---|");
    for (tw, _, _, e) in &held_out {
        let m = with_modulus(tw, *e)?;
        let own = fit_modulus_to_travel(&m, paper(tw)?, &settings)?;
        println!(
            "| {tw} | {:.1} | {:.1} ({:?}, {} + {} evaluations, residual {:+.3} um) | {} | {:.2} |",
            e * 1e-3,
            own.youngs_modulus * 1e-3,
            own.status,
            own.bracket_evaluations,
            own.iterations,
            own.residual * 1e6,
            own.modulus_std(SIGMA_TRAVEL)
                .map_or("none".to_string(), |s| format!("{:.2}", s * 1e-3)),
            own.youngs_modulus / e
        );
    }

    println!("\n## Why: l_max (mm) at the fitted modulus with one feature switched off\n");
    println!("| preset | E (kPa) | C/G/F/I | without C | without G | without F | without I | none of C, G, F, I |");
    println!("|---|---|---|---|---|---|---|---|");
    for (par, _, f) in &fits {
        let mut cells = Vec::new();
        for off in ["", "C", "G", "F", "I", "CGFI"] {
            let mut m = f.model.clone();
            let ft = &mut m.features;
            ft.compressibility &= !off.contains('C');
            ft.gravity &= !off.contains('G');
            ft.sensor_forces &= !off.contains('F');
            ft.interface &= !off.contains('I');
            cells.push(format!("{:.1}", max_travel(&m)? * 1e3));
        }
        println!(
            "| {par} | {:.1} | {} |",
            f.youngs_modulus * 1e-3,
            cells.join(" | ")
        );
    }

    println!("\n## Other parameters opened instead (l_max in mm at the fitted modulus, one change at a time)\n");
    println!("| preset | as fitted | interface constants x 5 | P_max x 1.5 | mass x 3 | paper |");
    println!("|---|---|---|---|---|---|");
    for (par, _, f) in &fits {
        let interface: Vec<Param> = (0..f.model.paths.len())
            .filter(|k| f.model.paths[*k].interface_stiffness.is_some())
            .map(Param::InterfaceStiffness)
            .collect();
        let mut p = f.model.clone();
        p.limits.max_pressure *= 1.5;
        let cells = [
            max_travel(&f.model)?,
            max_travel(&scaled(&f.model, &interface, 5.0)?)?,
            max_travel(&p)?,
            max_travel(&scaled(&f.model, &[Param::Mass], 3.0)?)?,
        ];
        println!(
            "| {par} | {} | {:.0} |",
            cells
                .iter()
                .map(|c| format!("{:.1}", c * 1e3))
                .collect::<Vec<_>>()
                .join(" | "),
            f.target * 1e3
        );
    }

    println!("\n## l_max (mm) against the host modulus on Dragon Skin 10's skins\n");
    let moduli = [216e3, 150e3, 90e3, 50e3, 32e3];
    println!(
        "| preset | {} |",
        moduli.map(|e| format!("{:.0} kPa", e * 1e-3)).join(" | ")
    );
    println!("|---|---|---|---|---|---|");
    for name in ["parallel-dragonskin10", "twisting-dragonskin10"] {
        let mut cells = Vec::new();
        for e in moduli {
            cells.push(format!("{:.1}", max_travel(&with_modulus(name, e)?)? * 1e3));
        }
        println!("| {name} | {} |", cells.join(" | "));
    }

    println!("\n## The shipped calibrated presets\n");
    println!("| preset | body.youngs_modulus (kPa) | l_max (mm) | paper (mm) |");
    println!("|---|---|---|---|");
    for name in softskin_model::preset_names()
        .iter()
        .filter(|n| n.ends_with("-calibrated"))
    {
        let m = softskin_model::load(name)?;
        println!(
            "| {name} | {:.1} | {:.2} | {:.0} |",
            Param::YoungsModulus.get(&m)? * 1e-3,
            max_travel(&m)? * 1e3,
            paper(name)? * 1e3
        );
    }
    Ok(())
}

//! Seed 000 (the robotic-skin segment) against the paper: the maximum
//! travel `l_max` of the tracked points (eq. 20's normaliser; sections
//! 4.1.1 and 4.4) under the paper's sweep protocol, per preset.

use crate::comparison::{Comparison, Judge, Values};
use crate::tables::load;
use crate::PaperError;

/// Seed 000's rows: `l_max` (mm) of each preset of
/// `fixtures/paper/seed000_max_travel.csv` (or those in `presets`), each
/// sweep in `steps` steps (10 % tolerance on the parallel skins, 15 % on
/// the twisting ones).
pub fn rows(presets: Option<&[String]>, steps: usize) -> Result<Vec<Comparison>, PaperError> {
    if steps < 1 {
        return Err(PaperError::Setting {
            field: "steps",
            reason: format!("expected >= 1 step per sweep, got {steps}"),
        });
    }
    let t = load("seed000_max_travel")?;
    let names = t.strings("preset")?;
    if let Some(wanted) = presets {
        if let Some(unknown) = wanted.iter().find(|w| !names.contains(&w.as_str())) {
            return Err(PaperError::UnknownCase {
                case: unknown.clone(),
                known: names.join(", "),
            });
        }
    }
    let mut out = Vec::new();
    for (preset, value) in names.iter().zip(t.numbers("max_travel")?) {
        if presets.is_some_and(|w| !w.iter().any(|p| p == preset)) {
            continue;
        }
        let twisting = preset.starts_with("twisting");
        let model_mm = max_travel(preset, steps)? * 1e3;
        out.push(
            Judge {
                tolerance: Some(if twisting { 0.15 } else { 0.10 }),
                relative: true,
                ..Judge::noted(
                    "the presets' host moduli, masses and interface constants are not the \
                     paper's (it does not print them); issue 17 calibrates them",
                )
            }
            .row(Values {
                quantity: "max_travel",
                case: preset,
                paper: value,
                model: model_mm,
                units: "mm",
                source: &t.source(if twisting {
                    "section 4.4"
                } else {
                    "section 4.1.1"
                }),
            })?,
        );
    }
    Ok(out)
}

/// TEMPORARY until the l_max computation has its one place.
fn max_travel(name: &str, steps: usize) -> Result<f64, PaperError> {
    use softskin_core::kinematics::{rim_marker, top_point, PAPER_MARKERS};
    use softskin_core::mechanics::{solve, Settings};
    let err = |reason: String| PaperError::Segment {
        case: name.to_string(),
        reason,
    };
    let seg = softskin_model::load(name)
        .and_then(|f| f.to_segment())
        .map_err(|e| err(e.to_string()))?;
    let mem = seg.initial_memory();
    let refs: Vec<[f64; 2]> = (0..PAPER_MARKERS)
        .map(|i| rim_marker(&seg, i, PAPER_MARKERS))
        .collect();
    let n = seg.n_actuators();
    let rest = solve(&seg, &vec![0.0; n], &mem, None, &Settings::default())
        .map_err(|e| err(e.to_string()))?;
    let start: Vec<_> = refs
        .iter()
        .map(|r| top_point(&seg, &rest.state, *r))
        .collect();
    let mut best: f64 = 0.0;
    for a in 0..n {
        let mut warm = None;
        for step in 0..=steps {
            let mut p = vec![0.0; n];
            p[a] = seg.max_pressure() * step as f64 / steps as f64;
            let e = solve(&seg, &p, &mem, warm.as_ref(), &Settings::default())
                .map_err(|e| err(e.to_string()))?;
            warm = Some(e.state);
            for (r, s) in refs.iter().zip(&start) {
                best = best.max((top_point(&seg, &e.state, *r) - s).norm());
            }
        }
    }
    Ok(best)
}

//! Seed 000 (the robotic-skin segment) against the paper: the maximum
//! travel `l_max` of the tracked points (eq. 20's normaliser; sections
//! 4.1.1 and 4.4) under the paper's sweep protocol, per preset.

use crate::comparison::{Comparison, Judge, Values};
use crate::tables::load;
use crate::PaperError;
use softskin_fit::travel::max_travel_of;

/// Seed 000's rows: `l_max` (mm) of each preset of
/// `fixtures/paper/seed000_max_travel.csv` and of its calibrated twin
/// (`<name>-calibrated`, docs/calibration.md), or of those in `presets`,
/// each sweep in `steps` steps (10 % tolerance on the parallel skins, 15 % on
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
    let suffix = softskin_model::CALIBRATED_SUFFIX;
    let known = |w: &str| names.contains(&w.strip_suffix(suffix).unwrap_or(w));
    if let Some(wanted) = presets {
        if let Some(unknown) = wanted.iter().find(|w| !known(w)) {
            return Err(PaperError::UnknownCase {
                case: unknown.clone(),
                known: format!("{} (each also with {suffix})", names.join(", ")),
            });
        }
    }
    let mut out = Vec::new();
    for (preset, value) in names.iter().zip(t.numbers("max_travel")?) {
        let twisting = preset.starts_with("twisting");
        let source = t.source(if twisting {
            "section 4.4"
        } else {
            "section 4.1.1"
        });
        let calibrated = format!("{preset}{}", softskin_model::CALIBRATED_SUFFIX);
        for (case, note) in [
            (
                preset.to_string(),
                "the preset's host modulus is a literature value; the paper does not print its \
                 parameters",
            ),
            (
                calibrated,
                "the host modulus fitted to the parallel skin's l_max (docs/calibration.md): \
                 the model's l_max peaks below the paper's on the parallel skins, the twisting \
                 skins are the held-out check",
            ),
        ] {
            if presets.is_some_and(|w| !w.contains(&case)) {
                continue;
            }
            out.push(
                Judge {
                    tolerance: Some(if twisting { 0.15 } else { 0.10 }),
                    relative: true,
                    ..Judge::noted(note)
                }
                .row(Values {
                    quantity: "max_travel",
                    case: &case,
                    paper: value,
                    model: max_travel(&case, steps)? * 1e3,
                    units: "mm",
                    source: &source,
                })?,
            );
        }
    }
    Ok(out)
}

/// The paper's `l_max` (m) of an experiment, by the name of the preset
/// that models it (a calibrated twin, `<name>-calibrated`, models its
/// original's experiment): seed 000 sections 4.1.1 and 4.4, from the
/// shipped `seed000_max_travel.csv` (78 / 67 / 49 mm parallel, 74 / 66 mm
/// twisting). `None` for a name the table does not have.
pub fn paper_max_travel(preset: &str) -> Option<f64> {
    let name = preset
        .strip_suffix(softskin_model::CALIBRATED_SUFFIX)
        .unwrap_or(preset);
    let t = load("seed000_max_travel").ok()?;
    let names = t.strings("preset").ok()?;
    let mm = t.numbers("max_travel").ok()?;
    names.iter().position(|p| *p == name).map(|i| mm[i] * 1e-3)
}

fn max_travel(name: &str, steps: usize) -> Result<f64, PaperError> {
    let err = |reason: String| PaperError::Segment {
        case: name.to_string(),
        reason,
    };
    let seg = softskin_model::load(name)
        .and_then(|f| f.to_segment())
        .map_err(|e| err(e.to_string()))?;
    max_travel_of(&seg, steps).map_err(|e| err(e.to_string()))
}

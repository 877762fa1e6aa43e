//! Seed 001 (the PneuNet bending actuator) against the paper: the
//! reduced-order bending model's angle at 30 kPa for Dragon Skin 10 and 30
//! against Table 4, and the two materials' tip-displacement ratio against
//! the text's "75 percent greater" (section V). The FEM rows need FElupe
//! and are made in Python (`softskin.spa.paper_rows(results)`).

use crate::comparison::{Comparison, Judge, Values};
use crate::tables::load;
use crate::PaperError;
use softskin_core::materials::Material;
use softskin_spa::{bend, BendingCalibration, BendingSettings, PneuNet};

/// The pressure of Table 4 and of the text's comparison (Pa).
pub const PRESSURE: f64 = 30e3;

/// The reduced-order rows' caveat: the model has no gravity, the paper's
/// angles are under gravity (docs/spa.md), and Table 4 cannot hold as
/// printed.
pub const GRAVITY_FREE: &str = "the reduced-order model has no gravity (a gravity-free angle \
     against the paper's, computed under gravity: docs/spa.md); Table 4 cannot hold as printed";

/// The material preset that models Table 4's material `label`.
pub fn material_preset(label: &str) -> Result<&'static str, PaperError> {
    match label {
        "Dragon Skin 10" => Ok("dragonskin10"),
        "Dragon Skin 30" => Ok("dragonskin30"),
        other => Err(PaperError::UnknownCase {
            case: other.to_string(),
            known: "Dragon Skin 10, Dragon Skin 30".to_string(),
        }),
    }
}

/// The reduced-order bending at [`PRESSURE`] of the default PneuNet in
/// material preset `name`, with the FEM calibration.
fn bending(name: &str) -> Result<softskin_spa::Bending, PaperError> {
    let m = Material::preset(name).map_err(|e| PaperError::Material {
        name: name.to_string(),
        reason: e.to_string(),
    })?;
    bend(
        &PneuNet::default(),
        &m,
        PRESSURE,
        &BendingCalibration::FEM,
        &BendingSettings::default(),
    )
    .map_err(|source| PaperError::Spa {
        case: name.to_string(),
        source,
    })
}

/// Seed 001's rows (no FEM).
pub fn rows() -> Result<Vec<Comparison>, PaperError> {
    let t4 = load("seed001_table4_bending_stress")?;
    let rep = load("seed001_reported")?;
    let src4 = t4.source("Table 4, section IV");
    let mut out = Vec::new();
    let mut tips = Vec::new();
    let angles = t4.numbers("bending_angle")?;
    for (label, printed) in t4.strings("material")?.into_iter().zip(angles) {
        let name = material_preset(label)?;
        let b = bending(name)?;
        tips.push((name, b.tip_displacement));
        out.push(
            Judge {
                relative: true,
                ..Judge::noted(GRAVITY_FREE)
            }
            .row(Values {
                quantity: "bending_angle_30kPa_reduced_order",
                case: name,
                paper: printed,
                model: b.angle.to_degrees(),
                units: "deg",
                source: &src4,
            })?,
        );
    }
    let tip = |n: &str| {
        tips.iter()
            .find(|(m, _)| *m == n)
            .map(|(_, t)| *t)
            .ok_or_else(|| PaperError::Column {
                table: t4.name.clone(),
                column: "material".to_string(),
                reason: format!("no row for {n}"),
            })
    };
    let gain = 100.0 * (tip("dragonskin10")? / tip("dragonskin30")? - 1.0);
    out.push(
        Judge::noted(
            "the reduced-order model has no gravity; tip displacement from the straight shape",
        )
        .row(Values {
            quantity: "tip_displacement_gain_ds10_over_ds30_reduced_order",
            case: "dragonskin10/30",
            paper: rep.quantity("displacement_gain_ds10_over_ds30")?,
            model: gain,
            units: "%",
            source: &rep.source("row displacement_gain_ds10_over_ds30, section V"),
        })?,
    );
    Ok(out)
}

//! The paper's factorial study (seed 000 section 4.1.1, Table 1 and
//! Tables 2-3): every C/G/F/I combination evaluated on one dataset, the
//! interface stiffnesses calibrated per combination (where I is on), with
//! the training and held-out error of eq. 20.
//!
//! Sensor plasticity follows F and twist stays on, as in
//! [`Features::combination`](softskin_core::Features::combination); the
//! host modulus and every other constant are the model's.

use crate::calibrate::Fitted;
use crate::dataset::Dataset;
use crate::diagnose::{assess, par_map_reporting, DiagnoseSettings, Progress};
use crate::effects::INTERFACE_START;
use crate::error::FitError;
use crate::params::Param;
use softskin_model::ModelFile;

/// One combination's result.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Combination {
    /// Its name: the letters of the features on (`C/G/F/I`, `C/G`, ...,
    /// `none` for the previous model).
    pub name: String,
    /// C, G, F, I switches.
    pub features: [bool; 4],
    /// Eq. 20 over all samples at the calibration (%).
    pub training_error: f64,
    /// Eq. 20 on held-out samples (%).
    pub held_out_error: f64,
    /// The calibrated interface stiffnesses (empty without I).
    pub fitted: Vec<Fitted>,
    /// Why it could not be evaluated, if so (e.g. no equilibrium).
    pub failure: Option<String>,
}

/// The study: every combination, best (lowest held-out error) first.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Factorial {
    /// The 16 combinations, ranked.
    pub combinations: Vec<Combination>,
}

fn name_of(f: [bool; 4]) -> String {
    let letters: Vec<&str> = ["C", "G", "F", "I"]
        .iter()
        .zip(f.iter())
        .filter(|(_, &on)| on)
        .map(|(l, _)| *l)
        .collect();
    if letters.is_empty() {
        "none".into()
    } else {
        letters.join("/")
    }
}

/// Evaluates the 16 C/G/F/I combinations of `model` on `data` (in
/// parallel; [`factorial_with_progress`] without the reports).
pub fn factorial(
    model: &ModelFile,
    data: &Dataset,
    settings: &DiagnoseSettings,
) -> Result<Factorial, FitError> {
    factorial_with_progress(model, data, settings, &mut |_| {})
}

/// [`factorial`], calling `progress` on the calling thread as each
/// combination is evaluated ([`Progress::Combination`], in the order they
/// finish). The result is the same as [`factorial`]'s.
pub fn factorial_with_progress(
    model: &ModelFile,
    data: &Dataset,
    settings: &DiagnoseSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Factorial, FitError> {
    crate::predict::check_compatible(&model.to_segment()?, data)?;
    let combos: Vec<[bool; 4]> = (0..16u8)
        .map(|b| [b & 8 != 0, b & 4 != 0, b & 2 != 0, b & 1 != 0])
        .collect();
    let total = combos.len();
    let mut finished = 0;
    let mut out: Vec<Combination> = par_map_reporting(
        &combos,
        |&f| {
            let mut m = model.clone();
            m.features.compressibility = f[0];
            m.features.gravity = f[1];
            m.features.sensor_forces = f[2];
            m.features.sensor_plasticity = f[2];
            m.features.interface = f[3];
            m.features.twist = true;
            if f[3] {
                for p in &mut m.paths {
                    p.interface_stiffness.get_or_insert(INTERFACE_START);
                }
            }
            let params: Vec<Param> = if f[3] {
                (0..m.paths.len()).map(Param::InterfaceStiffness).collect()
            } else {
                Vec::new()
            };
            let result = assess_with(&m, &params, data, settings);
            match result {
                Ok((train, held, fitted)) => Combination {
                    name: name_of(f),
                    features: f,
                    training_error: train,
                    held_out_error: held,
                    fitted,
                    failure: None,
                },
                Err(e) => Combination {
                    name: name_of(f),
                    features: f,
                    training_error: f64::NAN,
                    held_out_error: f64::NAN,
                    fitted: Vec::new(),
                    failure: Some(e.to_string()),
                },
            }
        },
        &mut |_, c: &Combination| {
            finished += 1;
            progress(Progress::Combination {
                index: finished,
                total,
                name: c.name.clone(),
                training_error: c.training_error,
                held_out_error: c.held_out_error,
                failure: c.failure.clone(),
            });
        },
    );
    out.sort_by(|a, b| {
        let key = |c: &Combination| {
            if c.held_out_error.is_nan() {
                f64::INFINITY
            } else {
                c.held_out_error
            }
        };
        key(a).total_cmp(&key(b))
    });
    Ok(Factorial { combinations: out })
}

/// [`assess`] with exactly `params` free.
fn assess_with(
    m: &ModelFile,
    params: &[Param],
    data: &Dataset,
    settings: &DiagnoseSettings,
) -> Result<(f64, f64, Vec<Fitted>), FitError> {
    let a = assess(
        m,
        data,
        &DiagnoseSettings {
            free: Some(params.to_vec()),
            ..settings.clone()
        },
    )?;
    Ok((a.training_error, a.held_out_error, a.calibration.fitted))
}

impl Factorial {
    /// Table 1 (error per combination) and Tables 2-3 (the fitted interface
    /// constants per path) as text.
    pub fn to_text(&self) -> String {
        let mut s =
            String::from("combination  train %  held-out %  interface stiffness per path (N/m)\n");
        for c in &self.combinations {
            let k: Vec<String> = c.fitted.iter().map(|f| format!("{:.0}", f.value)).collect();
            match &c.failure {
                Some(f) => s.push_str(&format!("{:<12} failed: {f}\n", c.name)),
                None => s.push_str(&format!(
                    "{:<12} {:>7.3}  {:>10.3}  {}\n",
                    c.name,
                    c.training_error,
                    c.held_out_error,
                    if k.is_empty() {
                        "-".into()
                    } else {
                        k.join(", ")
                    }
                )),
            }
        }
        s
    }
}

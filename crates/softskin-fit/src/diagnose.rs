//! The diagnose loop: where the model and the data disagree,
//! which effect of the catalog the model is missing, the model with it
//! added, and how much of the gap closed on data the fit did not see.
//!
//! 1. *Where.* The model's free parameters ([`model_params`](crate::effects::model_params): the host
//!    modulus and each present effect's, e.g. the interface stiffnesses)
//!    are checked for identifiability ([`identify`](crate::identify)) and
//!    the identifiable ones calibrated; the remaining error is located
//!    ([`locate`](crate::locate)).
//! 2. *Name.* Every catalog effect the model lacks is switched on, its
//!    parameters checked and fitted with the model's own, and scored by
//!    `k`-fold cross-validation over interleaved pressure steps
//!    ([`Dataset::folds`]): `score = chi2_held + ln(rows) p` (held-out
//!    whitened `chi2`, a BIC-like penalty per fitted parameter). Each
//!    sensor's faults compete on the same score
//!    ([`crate::sensor_faults`]: an offset, a gain error, a stuck reading;
//!    at most half the sensors faulty), so that a fault is named as a
//!    fault and not absorbed by a physical effect. The best candidate wins
//!    if its fit is plausible (no parameter on an edge of its range, a
//!    fault within its plausible size that explains its own sensor) and it
//!    lowers the score by more than [`DiagnoseSettings::threshold`] times
//!    the current model's held-out misfit `phi = chi2_held / rows` where
//!    that exceeds 1: residuals are in units of the measurement noise, so
//!    the default 25 is a 5-sigma improvement, and where the model leaves
//!    a misfit `phi` every improvement is `phi` times what noise alone
//!    makes (a quasi-likelihood test; issue 15).
//! 3. *Add.* The winner goes into the model with its fitted values; the
//!    loop repeats until no candidate is significant (the report then says
//!    that no effect of the catalog explains the rest, and, where the
//!    final misfit exceeds [`OUTSIDE_CATALOG`], that something outside the
//!    catalog remains) or none is left.
//! 4. *Show.* A [`Diagnosis`] with one [`Step`] per model: the effect
//!    added, fitted parameters with uncertainty, training and held-out
//!    error (eq. 20, %), where the rest sits, and every candidate's score.
//!
//! The loop is written once over a [`Subject`]: a segment's model file,
//! or an arm's chain file (issue 21; [`crate::subject`]), whose parameters
//! are each segment's (`segments[1].model.body.youngs_modulus`) and whose
//! candidates are each catalog effect on each segment that lacks it
//! (`segments[1]: G`), its prediction the chain solved sample after
//! sample in the chain log's layout.
//!
//! A run takes seconds to tens of seconds; [`diagnose_with_progress`] (and
//! [`factorial_with_progress`](crate::factorial::factorial_with_progress))
//! report each model and candidate as it is assessed ([`Progress`]), on the
//! calling thread, while the candidates run in parallel.

use crate::calibrate::{calibrate_with_faults, Calibration, CalibrationSettings, Fitted};
use crate::dataset::Dataset;
use crate::effects::{catalog, Effect};
use crate::error::FitError;
use crate::identify::{identifiability, Identifiability, TARGET_ACCURACY};
use crate::locate::{locate, Location};
use crate::params::{Coordinates, Param};
use crate::predict::{residuals, rows_per_sample, Prediction};
use crate::sensor_faults::{dead_sensors, FaultKind, FittedFault, SensorFault};
use crate::subject::{effect_name, FitParam, OwnEffect, Subject};
use crate::tracking::prediction_tracking;
use rayon::prelude::*;
use softskin_core::kinematics::TrackingError;
use softskin_model::ModelFile;

/// What [`diagnose_with_progress`] and
/// [`factorial_with_progress`](crate::factorial::factorial_with_progress)
/// report as they go, one event per model assessed. Errors are eq. 20's
/// (%), scores whitened `chi2` units (module docs). Its `Display` is one
/// line of text, e.g. `step 1: candidate 3/6 G (gravity): held-out 0.520 %,
/// score improvement +31.2`.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    /// A model of the loop assessed: the start (`step` 0, no effect) or
    /// the model with `effect` added at `step`.
    Model {
        /// 0 for the start, then the number of effects added.
        step: usize,
        /// The effect added (catalog short name); `None` for the start.
        effect: Option<String>,
        /// Eq. 20 on all samples (%).
        training_error: f64,
        /// Eq. 20 on the held-out samples (%).
        held_out_error: f64,
        /// The score (`chi2_held + ln(rows) p`).
        score: f64,
    },
    /// A candidate effect assessed, the `index`-th of the `total` of this
    /// step to finish (1-based; they run in parallel).
    Candidate {
        /// The step the candidate is tried for (1 for the first effect).
        step: usize,
        /// How many of this step's candidates have finished, this one
        /// included.
        index: usize,
        /// The step's candidates.
        total: usize,
        /// The effect (catalog short name).
        effect: String,
        /// The effect's physics in a few words (e.g. `gravity`).
        label: String,
        /// Held-out eq. 20 error with it (%); NaN if it failed.
        held_out_error: f64,
        /// `score(current) - score(with it)`; positive is better.
        improvement: f64,
        /// Why it could not be assessed, if so.
        failure: Option<String>,
    },
    /// A combination of the factorial study evaluated, the `index`-th of
    /// `total` to finish (1-based).
    Combination {
        /// How many combinations have finished, this one included.
        index: usize,
        /// The combinations (16).
        total: usize,
        /// Its name (`C/G/F/I`, ..., `none`).
        name: String,
        /// Eq. 20 over all samples (%); NaN if it failed.
        training_error: f64,
        /// Eq. 20 on the held-out samples (%); NaN if it failed.
        held_out_error: f64,
        /// Why it could not be evaluated, if so.
        failure: Option<String>,
    },
}

impl std::fmt::Display for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Progress::Model {
                step: 0,
                training_error,
                held_out_error,
                score,
                ..
            } => write!(
                f,
                "starting model: train {training_error:.3} %, held-out {held_out_error:.3} %, score {score:.1}"
            ),
            Progress::Model {
                step,
                effect,
                training_error,
                held_out_error,
                score,
            } => write!(
                f,
                "step {step}: added {}: train {training_error:.3} %, held-out {held_out_error:.3} %, score {score:.1}",
                effect.as_deref().unwrap_or("?")
            ),
            Progress::Candidate {
                step,
                index,
                total,
                effect,
                label,
                held_out_error,
                improvement,
                failure,
            } => {
                write!(f, "step {step}: candidate {index}/{total} {effect} ({label}): ")?;
                match failure {
                    Some(why) => write!(f, "failed ({why})"),
                    None => write!(
                        f,
                        "held-out {held_out_error:.3} %, score improvement {improvement:+.1}"
                    ),
                }
            }
            Progress::Combination {
                index,
                total,
                name,
                training_error,
                held_out_error,
                failure,
            } => {
                write!(f, "combination {index}/{total} {name}: ")?;
                match failure {
                    Some(why) => write!(f, "failed ({why})"),
                    None => write!(
                        f,
                        "train {training_error:.3} %, held-out {held_out_error:.3} %"
                    ),
                }
            }
        }
    }
}

/// An effect's physics in a few words: its description up to the first
/// `:` or `,` (`gravity`, `interface springs`, ...).
fn label_of(effect: &dyn Effect) -> String {
    let p = effect.physics();
    p.split([':', ',']).next().unwrap_or(p).trim().to_string()
}

/// `work` on every item in parallel (rayon), results in the items' order;
/// `done(k, &result)` is called on the calling thread as item `k`
/// finishes, in the order they finish. A panic in `work` propagates.
pub(crate) fn par_map_reporting<T, R, F>(
    items: &[T],
    work: F,
    done: &mut dyn FnMut(usize, &R),
) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync,
{
    let (tx, rx) = std::sync::mpsc::channel::<(usize, R)>();
    let mut slots: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let work = &work;
        scope.spawn(move || {
            items
                .par_iter()
                .enumerate()
                .for_each_with(tx, |tx, (k, item)| {
                    // the receiver lives until every sender is gone
                    let _ = tx.send((k, work(item)));
                });
        });
        for (k, r) in rx {
            done(k, &r);
            if let Some(slot) = slots.get_mut(k) {
                *slot = Some(r);
            }
        }
    });
    slots.into_iter().flatten().collect()
}

/// Settings of [`diagnose`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiagnoseSettings {
    /// Cross-validation folds (interleaved samples), `>= 2`.
    pub folds: usize,
    /// Largest number of effects to add.
    pub max_steps: usize,
    /// Smallest score improvement (whitened `chi2` units) that names an
    /// effect, times the current model's held-out misfit where that
    /// exceeds 1 (module docs).
    pub threshold: f64,
    /// Relative target accuracy of the parameters, for identifiability.
    pub relative_accuracy: f64,
    /// Only these catalog effects are tried (all when empty; a chain's
    /// own candidate, its payload, only when empty).
    pub effects: Vec<String>,
    /// Try the sensor faults too (offset, gain, stuck, each sensor:
    /// [`crate::sensor_faults`]).
    #[serde(default = "yes")]
    pub sensor_faults: bool,
    /// The calibrations' settings.
    pub calibration: CalibrationSettings,
    /// The free parameters of [`assess`] in place of
    /// [`Subject::free_params`]'s own (a chain's: these on each segment)
    /// (the factorial study frees the interface stiffnesses only).
    #[serde(skip)]
    pub free: Option<Vec<Param>>,
}

impl Default for DiagnoseSettings {
    fn default() -> Self {
        DiagnoseSettings {
            folds: 3,
            max_steps: 7,
            threshold: 25.0,
            relative_accuracy: TARGET_ACCURACY,
            effects: Vec::new(),
            sensor_faults: true,
            calibration: CalibrationSettings::default(),
            free: None,
        }
    }
}

fn yes() -> bool {
    true
}

/// A model (a segment's model file, the default, or a chain file:
/// [`Subject`]) assessed on a dataset: calibrated, cross-validated,
/// located.
#[derive(Clone, Debug)]
pub struct Assessment<S: Subject = ModelFile> {
    /// The calibration on all samples (identifiable parameters only).
    pub calibration: Calibration<S>,
    /// Identifiability of the model's free parameters (at their start).
    pub identifiability: Identifiability,
    /// Parameters held at their start because the data cannot identify them.
    pub held: Vec<String>,
    /// Whitened `chi2` of the held-out folds, summed.
    pub chi2_held: f64,
    /// Fitted parameters (counted in the penalty).
    pub n_fitted: usize,
    /// `chi2_held + ln(rows) n_fitted`.
    pub score: f64,
    /// Eq. 20 on all samples at the calibration (%; the aggregation of
    /// [`crate::tracking`]).
    pub training_error: f64,
    /// Eq. 20 on the held-out samples, each predicted by the fold's fit
    /// (%; all folds' samples in one mean over samples).
    pub held_out_error: f64,
    /// Where the calibrated model's error sits.
    pub location: Location,
    /// The sensor faults fitted with it, on all samples.
    pub faults: Vec<FittedFault>,
}

impl<S: Subject> Assessment<S> {
    /// The held-out misfit against the noise: `chi2_held` per residual row
    /// (about 1 when the model and the noise levels are right).
    pub fn misfit(&self) -> f64 {
        self.chi2_held / self.calibration.rows.max(1) as f64
    }
}

/// Calibrates, cross-validates and locates `model` (a segment's model
/// file or a chain file) on `data`.
pub fn assess<S: Subject>(
    model: &S,
    data: &Dataset,
    settings: &DiagnoseSettings,
) -> Result<Assessment<S>, FitError> {
    assess_with_faults(model, &[], data, settings)
}

/// [`assess`] with the sensor faults `faults` fitted beside the model's
/// parameters (each fold's held-out samples read with the fault fitted on
/// its training samples); the penalty counts their parameters.
pub fn assess_with_faults<S: Subject>(
    model: &S,
    faults: &[SensorFault],
    data: &Dataset,
    settings: &DiagnoseSettings,
) -> Result<Assessment<S>, FitError> {
    let folds = settings.folds.max(2);
    let params = model.free_params(settings.free.as_deref());
    // identifiability at the start values, from a Jacobian-only calibration
    let probe = calibrate_with_faults(
        model,
        &params,
        faults,
        data,
        None,
        &CalibrationSettings {
            max_iterations: 0,
            ..settings.calibration
        },
    )?;
    let coords = Coordinates::new(model, &params)?;
    let ident = identifiability(
        &probe.jacobian,
        &coords,
        &vec![0.0; params.len()],
        rows_per_sample(data),
        settings.relative_accuracy,
    );
    let free: Vec<S::Param> = params
        .iter()
        .zip(ident.identifiable.iter())
        .filter(|(_, &ok)| ok)
        .map(|(p, _)| *p)
        .collect();
    let held: Vec<String> = params
        .iter()
        .zip(ident.identifiable.iter())
        .filter(|(_, &ok)| !ok)
        .map(|(p, _)| p.name())
        .collect();
    let all = calibrate_with_faults(model, &free, faults, data, None, &settings.calibration)?;
    let fold_of = data.folds(folds);
    let l_max = data.l_max();
    let held_out: Vec<Result<(f64, TrackingError), FitError>> = (0..folds)
        .into_par_iter()
        .map(|f| {
            let train: Vec<bool> = fold_of.iter().map(|&k| k != f).collect();
            let test: Vec<bool> = fold_of.iter().map(|&k| k == f).collect();
            let c = calibrate_with_faults(
                &all.model,
                &free,
                faults,
                data,
                Some(&train),
                &settings.calibration,
            )?;
            let r = residuals(&c.prediction, data, Some(&test));
            let e = prediction_tracking(&c.prediction, data, Some(&test));
            Ok((r.iter().map(|x| x * x).sum::<f64>(), e))
        })
        .collect();
    // eq. 20 on the held-out samples: each fold's samples scored by its
    // fit, all folds' samples in one mean
    let (mut chi2_held, mut held_error) = (0.0, TrackingError::default());
    for h in held_out {
        let (c, e) = h?;
        chi2_held += c;
        held_error.merge(&e);
    }
    let rows = all.rows.max(1) as f64;
    let n_fitted = free.len() + faults.iter().map(|f| f.kind.n_params()).sum::<usize>();
    let score = chi2_held + rows.ln() * n_fitted as f64;
    let train_error = prediction_tracking(&all.prediction, data, None);
    let pct = |e: &TrackingError| e.error(l_max).map_or(f64::NAN, |e| 100.0 * e);
    let location = locate(&all.prediction, data, None, all.model.max_pressure()?);
    Ok(Assessment {
        training_error: pct(&train_error),
        held_out_error: pct(&held_error),
        n_fitted,
        faults: all.faults.clone(),
        calibration: all,
        identifiability: ident,
        held,
        chi2_held,
        score,
        location,
    })
}

/// One candidate effect tried at a step.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Candidate {
    /// The effect's short name.
    pub effect: String,
    /// `score(current) - score(with the effect)`: positive is better.
    pub improvement: f64,
    /// Held-out eq. 20 error with it (%).
    pub held_out_error: f64,
    /// Whether it beat the threshold.
    pub significant: bool,
    /// Parameters held because the data cannot identify them, with advice.
    pub advice: Vec<String>,
    /// Why it could not be assessed, if it could not (e.g. no equilibrium).
    pub failure: Option<String>,
    /// Why its fit is not plausible, if it is not: a fitted parameter that
    /// ended on an edge of its physical range ([`Param::bounds`]); such a
    /// candidate is reported and never named (issue 15).
    ///
    /// [`Param::bounds`]: crate::params::Param::bounds
    #[serde(default)]
    pub implausible: Option<String>,
}

/// Why a candidate's fit is not plausible: its fitted parameters on an
/// edge of their ranges, named.
fn implausible<S: Subject>(a: &Assessment<S>) -> Option<String> {
    let edges: Vec<String> = a
        .calibration
        .fitted
        .iter()
        .filter(|f| f.at_bound)
        .map(|f| {
            format!(
                "{} = {:.4e} {} on its range's edge",
                f.name, f.value, f.units
            )
        })
        .chain(a.faults.iter().filter_map(|f| f.implausible()))
        .collect();
    (!edges.is_empty()).then(|| edges.join(", "))
}

/// One row of the report: a model and how it does.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// The effect added at this step (catalog short name); `None` for the
    /// starting model.
    pub effect: Option<String>,
    /// The fitted parameters with their uncertainty.
    pub fitted: Vec<Fitted>,
    /// Parameters held at their start (unidentifiable from this data).
    pub held: Vec<String>,
    /// Advice on the held parameters: which experiment would identify them.
    pub advice: Vec<String>,
    /// Eq. 20 on all samples (%).
    pub training_error: f64,
    /// Eq. 20 on held-out samples (%).
    pub held_out_error: f64,
    /// Whitened held-out `chi2` and the score.
    pub chi2_held: f64,
    /// `chi2_held + ln(rows) p`.
    pub score: f64,
    /// Where the remaining error sits.
    pub location: Location,
    /// The candidates tried *after* this step (empty on the last if none was left).
    pub candidates: Vec<Candidate>,
}

/// The diagnose report, of a segment's model file (the default) or of a
/// chain file ([`Subject`]; its effects named `segments[1]: G`, its
/// parameters `segments[1].model.body.youngs_modulus`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Diagnosis<S = ModelFile> {
    /// One per model: the start, then one per effect added.
    pub steps: Vec<Step>,
    /// The effects named, in order (a sensor fault as `sensor 2 offset`,
    /// a chain's effect as `segments[1]: G`).
    pub named: Vec<String>,
    /// The final model, with the effects and fitted values (the robot's:
    /// a sensor fault named is in [`Diagnosis::faults`], not in it); a
    /// chain file for a chain, every segment inline.
    pub model: S,
    /// The sensor faults named, fitted with the final model.
    #[serde(default)]
    pub faults: Vec<FittedFault>,
    /// Sensors (0-based) with no finite reading in the log (dead, or not
    /// logged): left out of every fit.
    #[serde(default)]
    pub dead_sensors: Vec<usize>,
    /// The final model's held-out misfit, `chi2_held` per row (about 1 when
    /// the model and the noise are right; see [`OUTSIDE_CATALOG`]).
    #[serde(default)]
    pub misfit: f64,
    /// The conclusion in words.
    pub conclusion: String,
    /// Dataset size: samples and residual rows.
    pub samples: usize,
    /// Residual rows (whitened).
    pub rows: usize,
    /// The settings used.
    pub settings: DiagnoseSettings,
}

fn step_of<S: Subject>(effect: Option<String>, a: &Assessment<S>) -> Step {
    let mut fitted = a.calibration.fitted.clone();
    fitted.extend(a.faults.iter().map(|f| f.as_fitted()));
    Step {
        effect,
        fitted,
        held: a.held.clone(),
        advice: a.identifiability.advice.clone(),
        training_error: a.training_error,
        held_out_error: a.held_out_error,
        chi2_held: a.chi2_held,
        score: a.score,
        location: a.location.clone(),
        candidates: Vec::new(),
    }
}

/// Runs the loop (module docs) from `model` on `data`
/// ([`diagnose_with_progress`] without the reports): a segment's model
/// file on a segment's data, or a chain file (every segment inline,
/// [`ChainModel::inlined`](softskin_model::ChainModel::inlined)) on a
/// chain's ([`crate::subject`]).
pub fn diagnose<S: Subject>(
    model: &S,
    data: &Dataset,
    settings: &DiagnoseSettings,
) -> Result<Diagnosis<S>, FitError> {
    diagnose_with_progress(model, data, settings, &mut |_| {})
}

/// [`diagnose`], calling `progress` on the calling thread after each model
/// and each candidate is assessed ([`Progress::Model`],
/// [`Progress::Candidate`]). The result is the same as [`diagnose`]'s.
pub fn diagnose_with_progress<S: Subject>(
    model: &S,
    data: &Dataset,
    settings: &DiagnoseSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<Diagnosis<S>, FitError> {
    model.check_compatible(data)?;
    let wanted: Vec<Box<dyn Effect>> = catalog()
        .into_iter()
        .filter(|e| {
            settings.effects.is_empty()
                || settings
                    .effects
                    .iter()
                    .any(|w| w.eq_ignore_ascii_case(e.name()))
        })
        .collect();
    for w in &settings.effects {
        crate::effects::effect(w)?;
    }
    let dead = dead_sensors(data);
    let mut faults: Vec<SensorFault> = Vec::new();
    // the model as given with the effects named so far switched on, its
    // parameters at the given values: where a candidate cannot be assessed
    // from the current fit (a modulus fitted low to stand in for gravity
    // leaves no equilibrium once gravity is added), it is tried from here
    let mut given = model.clone();
    let mut current = assess_with_faults(model, &faults, data, settings)?;
    progress(Progress::Model {
        step: 0,
        effect: None,
        training_error: current.training_error,
        held_out_error: current.held_out_error,
        score: current.score,
    });
    let mut steps = vec![step_of(None, &current)];
    let mut named = Vec::new();
    let mut conclusion;
    loop {
        let model_now = current.calibration.model.clone();
        // the hypotheses: the catalog's effects the model lacks (a
        // chain's: each segment's), and each fault of each sensor that
        // has readings and no fault yet
        let mut todo: Vec<Hypothesis> = Vec::new();
        for place in model_now.places() {
            for e in &wanted {
                if !model_now.has_effect(place, e.as_ref()) {
                    todo.push(Hypothesis::Effect(place, e.as_ref()));
                }
            }
        }
        // the subject's own candidates (a chain's payload) when the
        // catalog is not narrowed
        if settings.effects.is_empty() {
            todo.extend(model_now.own_effects().into_iter().map(Hypothesis::Own));
        }
        // (at most half of the sensors faulty: a fault most sensors share
        // is the model's)
        // The bar (below): the threshold in units of the current misfit.
        let bar = settings.threshold * current.misfit().max(1.0);
        if settings.sensor_faults && 2 * (faults.len() + 1) <= data.n_sensors() {
            let excess = sensor_excess(&current.calibration.prediction, data);
            for k in 0..data.n_sensors() {
                if dead.contains(&k) || faults.iter().any(|f| f.sensor == k) {
                    continue;
                }
                // a sensor whose readings the current fit explains (its
                // chi2 above its rows' count by under a quarter of the bar)
                // has no fault that could clear the bar: not tried
                if excess.get(k).is_none_or(|&x| x < 0.25 * bar) {
                    continue;
                }
                for kind in FaultKind::ALL {
                    todo.push(Hypothesis::Fault(SensorFault { sensor: k, kind }));
                }
            }
        }
        if todo.is_empty() {
            conclusion = format!(
                "every effect of the catalog tried is in the model; the rest: {}",
                current.location.summary
            );
            break;
        }
        if named.len() >= settings.max_steps {
            conclusion = format!("stopped after {} steps (max_steps)", named.len());
            break;
        }
        let settings = &DiagnoseSettings {
            free: None,
            ..settings.clone()
        };
        let step = named.len() + 1;
        let total = todo.len();
        let score_now = current.score;
        let mut finished = 0;
        let tried: Vec<(String, Result<Assessment<S>, FitError>)> = par_map_reporting(
            &todo,
            |h| {
                let both = model_now.starts_twice();
                let assess = |m: &S| assess_with_faults(m, &faults, data, settings);
                let r = match h {
                    Hypothesis::Effect(at, e) => from_either(
                        assess(&model_now.with_effect(*at, *e)),
                        || assess(&given.with_effect(*at, *e)),
                        both,
                    ),
                    Hypothesis::Own(o) => from_either(
                        assess(&model_now.with_own_effect(*o)),
                        || assess(&given.with_own_effect(*o)),
                        both,
                    ),
                    Hypothesis::Fault(f) => {
                        let mut with = faults.clone();
                        with.push(*f);
                        assess_with_faults(&model_now, &with, data, settings)
                    }
                };
                (h.name(), r)
            },
            &mut |k, (name, r)| {
                finished += 1;
                let (held_out_error, improvement, failure) = match r {
                    Ok(a) => (a.held_out_error, score_now - a.score, None),
                    Err(e) => (f64::NAN, f64::NEG_INFINITY, Some(e.to_string())),
                };
                progress(Progress::Candidate {
                    step,
                    index: finished,
                    total,
                    effect: name.clone(),
                    label: todo.get(k).map(|h| h.label()).unwrap_or_default(),
                    held_out_error,
                    improvement,
                    failure,
                });
            },
        );
        // The bar: the threshold in units of the current misfit (a
        // quasi-likelihood test: where the model leaves chi2 per row at
        // phi > 1, every improvement is phi times what noise alone makes).
        let dispersion = current.misfit().max(1.0);
        let mut cands = Vec::new();
        let mut best: Option<(usize, f64)> = None;
        let mut assessments = Vec::new();
        for (k, (name, r)) in tried.into_iter().enumerate() {
            match r {
                Ok(a) => {
                    let imp = current.score - a.score;
                    let why = implausible(&a);
                    cands.push(Candidate {
                        effect: name,
                        improvement: imp,
                        held_out_error: a.held_out_error,
                        significant: imp > bar && why.is_none(),
                        advice: a.identifiability.advice.clone(),
                        failure: None,
                        implausible: why.clone(),
                    });
                    // an implausible fit is reported, never named
                    if why.is_none() && best.is_none_or(|(_, b)| imp > b) {
                        best = Some((k, imp));
                    }
                    assessments.push(Some(a));
                }
                Err(e) => {
                    cands.push(Candidate {
                        effect: name,
                        improvement: f64::NEG_INFINITY,
                        held_out_error: f64::NAN,
                        significant: false,
                        advice: Vec::new(),
                        failure: Some(e.to_string()),
                        implausible: None,
                    });
                    assessments.push(None);
                }
            }
        }
        cands.sort_by(|a, b| b.improvement.total_cmp(&a.improvement));
        if let Some(last) = steps.last_mut() {
            last.candidates = cands;
        }
        match best {
            Some((k, imp)) if imp > bar => {
                let Some(a) = assessments[k].take() else {
                    conclusion = "internal: the best candidate has no assessment".into();
                    break;
                };
                let name = todo[k].name();
                match todo[k] {
                    Hypothesis::Fault(f) => faults.push(f),
                    Hypothesis::Effect(at, e) => given = given.with_effect(at, e),
                    Hypothesis::Own(o) => given = given.with_own_effect(o),
                }
                progress(Progress::Model {
                    step,
                    effect: Some(name.clone()),
                    training_error: a.training_error,
                    held_out_error: a.held_out_error,
                    score: a.score,
                });
                steps.push(step_of(Some(name.clone()), &a));
                named.push(name);
                current = a;
            }
            _ => {
                // the candidates that beat the bar on a fit that is not
                // plausible, said as such
                let odd: Vec<String> = steps
                    .last()
                    .map(|st| {
                        st.candidates
                            .iter()
                            .filter(|c| c.improvement > bar)
                            .filter_map(|c| {
                                c.implausible
                                    .as_ref()
                                    .map(|w| format!("{} ({w})", c.effect))
                            })
                            .collect()
                    })
                    .unwrap_or_default();
                let odd = if odd.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; not plausible: {} (a fit on a parameter's edge says the misfit is \
                         of another kind)",
                        odd.join(", ")
                    )
                };
                let scale = if dispersion > 1.0 {
                    format!(
                        "{:.0} x the misfit {dispersion:.2} = {bar:.0}",
                        settings.threshold
                    )
                } else {
                    format!("{bar:.0}")
                };
                conclusion = format!(
                    "no effect of the catalog explains the rest (none improves the held-out score by more \
                     than {scale} with a plausible fit){odd}; the rest: {}",
                    current.location.summary
                );
                break;
            }
        }
    }
    let misfit = current.misfit();
    if misfit > OUTSIDE_CATALOG {
        conclusion.push_str(&format!(
            "; the best model still leaves a held-out misfit of {misfit:.2} x the noise's (chi2 \
             per row, 1 when model and noise are right): something outside the catalog, or noise \
             larger than given"
        ));
    }
    let mut said: Vec<String> = current
        .faults
        .iter()
        .map(|f| {
            format!(
                "{}: the fits read it as its fault says (check, recalibrate or replace it)",
                f.describe()
            )
        })
        .collect();
    said.extend(dead.iter().map(|k| {
        format!(
            "sensor {} has no readings (dead, or not logged): left out of the fits",
            k + 1
        )
    }));
    if !said.is_empty() {
        conclusion = format!("{}; {conclusion}", said.join("; "));
    }
    Ok(Diagnosis {
        steps,
        named,
        model: current.calibration.model.clone(),
        faults: current.faults.clone(),
        dead_sensors: dead,
        misfit,
        conclusion,
        samples: data.len(),
        rows: current.calibration.rows,
        settings: settings.clone(),
    })
}

/// A candidate's assessment from the current fit's values (`now`), else,
/// where that fails, from the given values (`given`: a modulus fitted low
/// to stand in for gravity leaves no equilibrium once gravity is added);
/// with `both` ([`Subject::starts_twice`]: a chain) from the given values
/// too, the better score kept (a chain's many parameters, fitted without
/// the candidate, can hold its fit away from the truth's; docs/chains.md).
fn from_either<S: Subject>(
    now: Result<Assessment<S>, FitError>,
    given: impl FnOnce() -> Result<Assessment<S>, FitError>,
    both: bool,
) -> Result<Assessment<S>, FitError> {
    match now {
        Err(first) => given().map_err(|_| first),
        Ok(a) if both => match given() {
            Ok(b) if b.score < a.score => Ok(b),
            _ => Ok(a),
        },
        Ok(a) => Ok(a),
    }
}

/// Each sensor's whitened chi2 at `pred` less its number of readings (what
/// noise alone makes): the misfit a fault of it could remove.
fn sensor_excess(pred: &Prediction, data: &Dataset) -> Vec<f64> {
    let mut out = vec![0.0; data.n_sensors()];
    for (i, s) in data.samples.iter().enumerate() {
        for (k, &y) in s.sensors.iter().enumerate() {
            let l = pred.sensors.get(i).and_then(|v| v.get(k)).copied();
            if let (true, Some(l), Some(o)) = (y.is_finite(), l, out.get_mut(k)) {
                *o += ((l - y) / data.noise.sensor).powi(2) - 1.0;
            }
        }
    }
    out
}

/// Held-out misfit (chi2 per row) above which the report says the best
/// model leaves something unexplained: under noise alone it is 1 within
/// `sqrt(2 / rows)` (a few hundredths on a log of thousands of rows).
pub const OUTSIDE_CATALOG: f64 = 1.5;

/// A hypothesis of the loop: an effect of the catalog at a place of the
/// model ([`Subject::places`]: a chain's segment), or a sensor fault.
#[derive(Clone, Copy)]
enum Hypothesis<'a> {
    Effect(Option<usize>, &'a dyn Effect),
    Own(OwnEffect),
    Fault(SensorFault),
}

impl Hypothesis<'_> {
    fn name(&self) -> String {
        match self {
            Hypothesis::Effect(at, e) => effect_name(*at, *e),
            Hypothesis::Own(o) => o.name().to_string(),
            Hypothesis::Fault(f) => f.name(),
        }
    }
    fn label(&self) -> String {
        match self {
            Hypothesis::Effect(_, e) => label_of(*e),
            Hypothesis::Own(o) => o.label().to_string(),
            Hypothesis::Fault(f) => format!("sensor fault: {}", f.kind.name()),
        }
    }
}

impl<S> Diagnosis<S> {
    /// The report as text: one row per step, then the conclusion.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "diagnose: {} samples, {} whitened residual rows, {}-fold cross-validation\n",
            self.samples, self.rows, self.settings.folds
        );
        // (the effect column as wide as its longest name, 12 at least: a
        // chain's `segments[1]: stiffening` keeps its row in line)
        let w = self
            .steps
            .iter()
            .filter_map(|st| st.effect.as_deref())
            .map(str::len)
            .fold(12, usize::max);
        s.push_str(&format!(
            "{:<5} {:<w$} {:>7}  {:>10}  {:<10}  fitted\n",
            "step", "effect", "train %", "held-out %", "score"
        ));
        for (i, st) in self.steps.iter().enumerate() {
            let fitted: Vec<String> = st
                .fitted
                .iter()
                .map(|f| format!("{} = {:.4e} +- {:.1e} {}", f.name, f.value, f.std, f.units))
                .collect();
            s.push_str(&format!(
                "{:<5} {:<w$} {:>7.3}  {:>10.3}  {:<10.1}  {}\n",
                i,
                st.effect.as_deref().unwrap_or("(start)"),
                st.training_error,
                st.held_out_error,
                st.score,
                fitted.join("; ")
            ));
            for a in &st.advice {
                s.push_str(&format!("      held: {a}\n"));
            }
            s.push_str(&format!("      where: {}\n", st.location.summary));
            if !st.candidates.is_empty() {
                let c: Vec<String> = st
                    .candidates
                    .iter()
                    .map(|c| match (&c.failure, &c.implausible) {
                        (Some(f), _) => format!("{} failed ({f})", c.effect),
                        (None, Some(why)) => {
                            format!("{} {:+.1}, not plausible ({why})", c.effect, c.improvement)
                        }
                        (None, None) => format!("{} {:+.1}", c.effect, c.improvement),
                    })
                    .collect();
                s.push_str(&format!("      candidates: {}\n", c.join(", ")));
            }
        }
        s.push_str(&format!(
            "named: {}\n",
            if self.named.is_empty() {
                "nothing".into()
            } else {
                self.named.join(", ")
            }
        ));
        s.push_str(&self.conclusion);
        s.push('\n');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::effect;

    #[test]
    fn par_map_reporting_keeps_the_order_and_reports_each_item_once_on_this_thread() {
        let items: Vec<u64> = (0..40).collect();
        let me = std::thread::current().id();
        let mut seen = Vec::new();
        let out = par_map_reporting(
            &items,
            |&x| {
                // uneven work, so that the items finish out of order
                std::thread::sleep(std::time::Duration::from_micros((40 - x) * 50));
                x * x
            },
            &mut |k, r| {
                assert_eq!(std::thread::current().id(), me);
                assert_eq!(*r, (k as u64) * (k as u64));
                seen.push(k);
            },
        );
        assert_eq!(out, items.iter().map(|x| x * x).collect::<Vec<_>>());
        seen.sort_unstable();
        assert_eq!(seen, (0..40).collect::<Vec<_>>());
        let none: Vec<u8> = par_map_reporting(&[] as &[u8], |&x| x, &mut |_, _| panic!("no item"));
        assert!(none.is_empty());
    }

    #[test]
    fn progress_lines_read_as_text() {
        let start = Progress::Model {
            step: 0,
            effect: None,
            training_error: 1.23456,
            held_out_error: 2.5,
            score: 987.54,
        };
        assert_eq!(
            start.to_string(),
            "starting model: train 1.235 %, held-out 2.500 %, score 987.5"
        );
        let c = Progress::Candidate {
            step: 1,
            index: 3,
            total: 6,
            effect: "G".into(),
            label: label_of(effect("G").unwrap().as_ref()),
            held_out_error: 0.52,
            improvement: 31.24,
            failure: None,
        };
        assert_eq!(
            c.to_string(),
            "step 1: candidate 3/6 G (gravity): held-out 0.520 %, score improvement +31.2"
        );
        let f = Progress::Combination {
            index: 2,
            total: 16,
            name: "C/G".into(),
            training_error: f64::NAN,
            held_out_error: f64::NAN,
            failure: Some("no equilibrium".into()),
        };
        assert_eq!(
            f.to_string(),
            "combination 2/16 C/G: failed (no equilibrium)"
        );
        let labels: Vec<String> = catalog().iter().map(|e| label_of(e.as_ref())).collect();
        assert_eq!(
            labels,
            [
                "compressibility",
                "gravity",
                "sensor forces",
                "interface springs",
                "sensor plastic memory",
                "torsional stiffness of its own",
                "strain stiffening of the host",
                "distributed gravity"
            ]
        );
    }
}

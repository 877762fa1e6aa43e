//! The replay's estimation stage: each sample through the estimator
//! (`softskin_core::estimate`, sequential: each tick starts from the last).
//! A sample the estimator cannot estimate is rejected, and the next tick
//! starts cold.

use super::diagnostic::{Diagnostic, DiagnosticKind};
use super::item::{Batch, Item};
use crate::error::ReplayError;
use crate::schema::TOPIC_SENSORS;
use softskin_core::estimate::{EstimateError, Estimator, Measurement};

/// What the estimation stage counted.
#[derive(Clone, Debug, Default)]
pub(super) struct EstimationTally {
    /// Samples estimated.
    pub estimated: u64,
    /// Invalid sensor readings in them.
    pub invalid_readings: u64,
    /// Estimates that did not converge.
    pub non_converged: u64,
    /// Sum of the solver's iterations.
    pub iterations: u64,
    /// Sum of the solver's evaluations of the model.
    pub evaluations: u64,
    /// Most iterations of one estimate.
    pub max_iterations: u32,
}

/// The estimation stage.
#[derive(Default)]
pub(super) struct Estimation {
    est: Option<Estimator>,
    /// The counts.
    pub tally: EstimationTally,
}

impl Estimation {
    /// Estimates the batch's samples in order.
    pub fn process(&mut self, batch: &mut Batch) -> Result<(), ReplayError> {
        for item in batch.items.iter_mut() {
            match item {
                Item::Setup(s) => {
                    let est = Estimator::new(s.seg, s.estimator)
                        .map_err(|e| ReplayError::Setup(format!("estimator: {e}")))?;
                    self.est = Some(est);
                }
                Item::Sample(s) => {
                    let Some(est) = self.est.as_mut() else {
                        return Err(ReplayError::Setup("a sample before the model".into()));
                    };
                    let m = Measurement {
                        lengths: &s.lengths[..s.n],
                        valid: Some(&s.valid[..s.n]),
                        pressures: s.pressures.as_deref(),
                    };
                    match est.estimate(&m) {
                        Ok(e) => {
                            let t = &mut self.tally;
                            t.estimated += 1;
                            t.invalid_readings += s.invalid;
                            t.iterations += e.report.iterations as u64;
                            t.evaluations += e.report.evaluations as u64;
                            t.max_iterations = t.max_iterations.max(e.report.iterations);
                            s.estimate = Some(e);
                        }
                        Err(err) => {
                            if matches!(err, EstimateError::NotConverged { .. }) {
                                self.tally.non_converged += 1;
                                // the next tick starts cold rather than from a failed one
                                est.reset();
                            }
                            *item = Item::Reject(Diagnostic {
                                topic: TOPIC_SENSORS.into(),
                                log_time: Some(s.time),
                                kind: DiagnosticKind::Estimator,
                                message: err.to_string(),
                            });
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }
}

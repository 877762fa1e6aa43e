//! The replay's prediction stage: the open-loop mechanics prediction of
//! each estimated sample from its logged pressures (seed 000's equilibrium,
//! `softskin_core::mechanics`), with its own sensor memory committed from
//! its own equilibria. The estimator's prior is not used for it: on warm
//! ticks that is one Newton step, not an equilibrium.
//!
//! Sequential (each equilibrium starts from the last one), and independent
//! of the estimation stage: the two run side by side in the pipeline.

use super::item::{Batch, Item, Setup};
use crate::error::ReplayError;
use softskin_core::mechanics::{solve, Equilibrium, Start};
use softskin_core::sensor::SensorMemory;

/// Largest pressure change between samples, as a fraction of `P_max`, over
/// which the prediction starts from the last equilibrium extrapolated to
/// first order ([`Equilibrium::extrapolate`]).
const EXTRAPOLATION_RANGE: f64 = 0.1;

/// What the prediction stage counted.
#[derive(Clone, Debug, Default)]
pub(super) struct PredictionTally {
    /// Predictions made.
    pub predicted: u64,
    /// Samples with pressures whose equilibrium was not found.
    pub failed: u64,
    /// Sum of the equilibrium solves' evaluations.
    pub evaluations: u64,
}

/// The prediction stage.
#[derive(Default)]
pub(super) struct Prediction {
    setup: Option<Setup>,
    /// The last equilibrium (its state and sensitivity start the next).
    warm: Option<Equilibrium>,
    memory: Option<SensorMemory>,
    /// The counts.
    pub tally: PredictionTally,
}

impl Prediction {
    /// Predicts the batch's estimated samples in order.
    pub fn process(&mut self, batch: &mut Batch) -> Result<(), ReplayError> {
        for item in batch.items.iter_mut() {
            match item {
                Item::Setup(s) => {
                    self.memory = Some(s.seg.initial_memory());
                    self.setup = Some((**s).clone());
                }
                Item::Sample(s) => {
                    let (Some(setup), Some(p)) = (&self.setup, &s.pressures) else {
                        continue;
                    };
                    let seg = &setup.seg;
                    let mem = self.memory.unwrap_or_else(|| seg.initial_memory());
                    // warm: the last equilibrium moved to first order in the
                    // pressure change (off by its square), or the last one
                    // itself after a large change
                    let warm = self.warm.as_ref().map(|eq| {
                        let dp = p
                            .iter()
                            .zip(eq.pressures.iter())
                            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                        if dp <= EXTRAPOLATION_RANGE * seg.max_pressure() {
                            eq.extrapolate(p).unwrap_or(eq.state)
                        } else {
                            eq.state
                        }
                    });
                    let start = Start {
                        state: warm.as_ref(),
                        paths: self.warm.as_ref().map(|eq| &eq.paths),
                    };
                    match solve(seg, p, &mem, start, &setup.mechanics) {
                        Ok(eq) => {
                            self.tally.predicted += 1;
                            self.tally.evaluations += eq.report.evaluations as u64;
                            self.memory = Some(eq.commit(seg, &mem));
                            self.warm = Some(eq);
                            s.predicted = Some(eq.state);
                        }
                        Err(_) => {
                            self.tally.failed += 1;
                            self.warm = None;
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }
}

//! Sensor faults of the chain, by innovation tests over a window of ticks
//! (issue 14 design, as `estimate/faults.rs`, ported to the chain and
//! reduced to its innovation test).
//!
//! With four sensors for a segment's four state components the filter can
//! take a wrong reading in whole as a model error, so a sensor's residual
//! at the estimate does not tell a fault; its *innovation* does, the
//! reading against what was predicted before it (`model_check`'s
//! predictive densities, per sensor row `z_a = nu_a / sqrt(S_aa)`): the
//! exact model's prediction where the model was believed exact on one of
//! the last [`MAX_WINDOW`] ticks (probability at least
//! [`EXACT_PREDICTION_GATE`], `Belief::recent_max`: a sensor going wrong
//! drives the probability down as its disagreement builds), else the
//! filter's. Under the model and Gaussian noise each `z_a^2` is chi-square
//! with one degree of freedom.
//!
//! - A sensor whose sum of `z^2` over the last `fault_window` ticks
//!   exceeds `fault_chi2`, the largest of all and more than half of their
//!   total, is flagged and left out from the next tick on (the filter's
//!   memory of its segment's model error, which took in its pull, is
//!   dropped, and the exact-model test's evidence of the ticks it built up
//!   over withdrawn, `Belief::withdraw`). At most half of a segment's
//!   sensors are left out. It is `Stuck` where its reading moved less than
//!   [`STUCK_READING`] sigma over the window, else `Faulty`.
//! - A sensor whose reading is frozen while its modelled length moves is
//!   `Stuck` on that tick (the single segment's frozen-reading test,
//!   [`crate::estimate::faults`], the same rule): no innovation has to
//!   build up first.
//! - With the pressures measured, a reading repeated bit for bit while
//!   most of its segment's sensors' changed is a stale sample, missing that
//!   tick and tested as a left-out sensor (the single segment's rule,
//!   [`stale_samples`], per segment).
//! - A flagged sensor is judged by its residual at the estimate (which it
//!   no longer pulls) and taken back when its sum falls below
//!   `readmit_chi2` over a full window and, if stuck, its reading moved
//!   again (more than [`STUCK_READING`] sigma over the window): a stuck
//!   sensor agrees whenever the skin comes back to where it froze.
//!
//! Not ported (the single segment's has them): the drift test over the
//! long window, the stillness tests against the modelled and predicted
//! lengths (but the frozen-reading one), the model-fit statistic and the
//! noise it widens.

#![allow(clippy::needless_range_loop)]

use crate::chain::MAX_SEGMENTS;
use crate::estimate::faults::{stale_samples, FrozenRun};
use crate::estimate::{SensorStatus, MAX_WINDOW};
use crate::segment::MAX_PATHS;

/// The chain's sensors (segment `i`, sensor `j` at `i * MAX_PATHS + j`).
const SENSORS: usize = MAX_SEGMENTS * MAX_PATHS;

/// A reading that moved less than this many sigma over the window stays
/// put (as the single segment's stuck test).
pub(super) const STUCK_READING: f64 = 4.0;

/// Where the probability that the model is exact reached this on one of
/// the last ticks, the innovation test judges the readings against the
/// exact model's prediction (as the single segment's gate).
pub(super) const EXACT_PREDICTION_GATE: f64 = 0.8;

/// The tests' memory: per sensor, the last values of `z^2` and its last
/// readings, and its standing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Health {
    z2: [[f64; MAX_WINDOW]; SENSORS],
    readings: [[f64; MAX_WINDOW]; SENSORS],
    /// Per sensor: its reading's run of holding still.
    frozen: [FrozenRun; SENSORS],
    filled: [usize; SENSORS],
    next: [usize; SENSORS],
    /// Per segment, per sensor: `Used`, or left out as `Faulty` or
    /// `Stuck` (`Missing` is a tick's, not kept here).
    pub status: [[SensorStatus; MAX_PATHS]; MAX_SEGMENTS],
}

/// What the tests need of the tick.
pub(super) struct TickFaults<'a> {
    /// Per segment, per sensor: this tick's `z^2` (NaN: not tested).
    pub z2: &'a [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// The readings (m) and the sensors per segment.
    pub lengths: &'a [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// The modelled lengths at the estimate and as the exact model
    /// predicts them (the modelled ones where the tick has no such
    /// prediction) (m).
    pub modelled: &'a [[f64; MAX_PATHS]; MAX_SEGMENTS],
    pub predicted: &'a [[f64; MAX_PATHS]; MAX_SEGMENTS],
    pub n_sensors: &'a [usize; MAX_SEGMENTS],
    pub n: usize,
    /// `sensor_noise` (m), `fault_window` (ticks), `fault_chi2`,
    /// `readmit_chi2`.
    pub sigma: f64,
    pub window: usize,
    pub fault_chi2: f64,
    pub readmit_chi2: f64,
}

impl Health {
    pub const NEW: Health = Health {
        z2: [[0.0; MAX_WINDOW]; SENSORS],
        readings: [[0.0; MAX_WINDOW]; SENSORS],
        frozen: [FrozenRun::NEW; SENSORS],
        filled: [0; SENSORS],
        next: [0; SENSORS],
        status: [[SensorStatus::Used; MAX_PATHS]; MAX_SEGMENTS],
    };

    /// Sensor `(i, j)` is left out.
    pub fn excluded(&self, i: usize, j: usize) -> bool {
        matches!(
            self.status[i][j],
            SensorStatus::Faulty | SensorStatus::Stuck
        )
    }

    /// Segment `i`'s stale samples among its `valid` readings `lengths`
    /// (m): the single segment's rule, [`stale_samples`].
    pub fn stale_samples(&self, i: usize, valid: &[bool], lengths: &[f64]) -> [bool; MAX_PATHS] {
        stale_samples(
            valid,
            lengths,
            &self.frozen[i * MAX_PATHS..(i + 1) * MAX_PATHS],
        )
    }

    fn push(&mut self, s: usize, z2: f64, reading: f64) {
        self.z2[s][self.next[s]] = z2;
        self.readings[s][self.next[s]] = reading;
        self.next[s] = (self.next[s] + 1) % MAX_WINDOW;
        self.filled[s] = (self.filled[s] + 1).min(MAX_WINDOW);
    }

    fn clear(&mut self, s: usize) {
        self.filled[s] = 0;
        self.next[s] = 0;
    }

    /// Sensor `s`'s sum of `z^2` over the last `window` ticks stored, its
    /// reading's span over them (m), and whether the window is full.
    fn window(&self, s: usize, window: usize) -> (f64, f64, bool) {
        let n = self.filled[s].min(window);
        let (mut sum, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for back in 1..=n {
            let k = (self.next[s] + MAX_WINDOW - back) % MAX_WINDOW;
            sum += self.z2[s][k];
            lo = lo.min(self.readings[s][k]);
            hi = hi.max(self.readings[s][k]);
        }
        let span = if n > 0 { hi - lo } else { 0.0 };
        (sum, span, n >= window)
    }

    /// One tick's tests (module docs): stores the `z^2`, takes back a
    /// flagged sensor that agrees again and returns the one newly flagged,
    /// if any.
    pub fn record(&mut self, t: &TickFaults) -> Option<(usize, usize)> {
        for i in 0..t.n {
            for j in 0..t.n_sensors[i] {
                let z2 = t.z2[i][j];
                if z2.is_finite() {
                    let s = i * MAX_PATHS + j;
                    self.push(s, z2, t.lengths[i][j]);
                    let (m, p) = (t.modelled[i][j], t.predicted[i][j]);
                    self.frozen[s].push(t.lengths[i][j], m, p, t.sigma);
                }
            }
        }
        // taken back
        for i in 0..t.n {
            for j in 0..t.n_sensors[i] {
                let s = i * MAX_PATHS + j;
                if !self.excluded(i, j) || !t.z2[i][j].is_finite() {
                    continue;
                }
                let (sum, span, full) = self.window(s, t.window);
                let moving =
                    self.status[i][j] != SensorStatus::Stuck || span > STUCK_READING * t.sigma;
                if full && sum < t.readmit_chi2 && moving {
                    self.status[i][j] = SensorStatus::Used;
                    self.clear(s);
                }
            }
        }
        // stuck: a used sensor's reading frozen while its modelled length
        // moves and another sensor's reading is live (`FrozenRun::stuck`)
        let tested = |i: usize, j: usize| t.z2[i][j].is_finite();
        let live = |i: usize, j: usize| tested(i, j) && !self.frozen[i * MAX_PATHS + j].frozen();
        for i in 0..t.n {
            let out = (0..t.n_sensors[i]).filter(|&k| self.excluded(i, k)).count();
            for j in 0..t.n_sensors[i] {
                if self.excluded(i, j) || !tested(i, j) || 2 * (out + 1) > t.n_sensors[i] {
                    continue;
                }
                let another_live =
                    (0..t.n).any(|a| (0..t.n_sensors[a]).any(|b| (a, b) != (i, j) && live(a, b)));
                let (m, p) = (t.modelled[i][j], t.predicted[i][j]);
                if self.frozen[i * MAX_PATHS + j].stuck(m, p, t.sigma, another_live) {
                    self.status[i][j] = SensorStatus::Stuck;
                    self.clear(i * MAX_PATHS + j);
                    return Some((i, j));
                }
            }
        }
        // flagged: the largest window sum over `fault_chi2`, more than half
        // of all the used sensors' total
        let mut total = 0.0;
        let mut worst: Option<(usize, usize, f64, f64)> = None;
        for i in 0..t.n {
            for j in 0..t.n_sensors[i] {
                if self.excluded(i, j) || !t.z2[i][j].is_finite() {
                    continue;
                }
                let (sum, span, _) = self.window(i * MAX_PATHS + j, t.window);
                total += sum;
                if worst.is_none_or(|w| sum > w.2) {
                    worst = Some((i, j, sum, span));
                }
            }
        }
        let (i, j, sum, span) = worst?;
        let out = (0..t.n_sensors[i]).filter(|&k| self.excluded(i, k)).count();
        if !(sum > t.fault_chi2 && sum > 0.5 * total && 2 * (out + 1) <= t.n_sensors[i]) {
            return None;
        }
        self.status[i][j] = if span < STUCK_READING * t.sigma {
            SensorStatus::Stuck
        } else {
            SensorStatus::Faulty
        };
        self.clear(i * MAX_PATHS + j);
        Some((i, j))
    }
}

//! Sensor faults and the model's fit, by innovation tests over a window of
//! ticks (issue 14).
//!
//! Each tick, each sensor's residual at the estimate is standardised by its
//! own spread: `z_j = (r_j / sigma_s) / sqrt(1 - h_j)` for a sensor in the
//! solve (`h_j = a_j^T C a_j`, its leverage, `a_j` its weighted Jacobian row
//! and `C` the posterior covariance: the residual against the estimate from
//! the prior and the other sensors), `z_j = (r_j / sigma_s) / sqrt(1 + h_j)`
//! for one left out (the prediction's residual). Under the model and
//! Gaussian noise each `z_j^2` is chi-square with one degree of freedom.
//!
//! - A sensor whose sum of `z^2` over the last `window` ticks exceeds
//!   `fault_chi2`, or over the last [`MAX_WINDOW`] ticks `drift_chi2`, the
//!   largest of all and more than half of their total, is flagged faulty and left out of the solve (the tick is solved
//!   again without it): a stuck, drifting or jumping sensor disagrees with
//!   the model and the other sensors at once. At most half of the sensors
//!   are ever left out.
//! - A flagged sensor is taken back when its sum falls below
//!   `readmit_chi2` over a full window.
//! - A sensor whose reading moved less than `4 sigma` over the last
//!   [`STUCK_WINDOW`] ticks while its modelled length moved more than
//!   `12 sigma` is stuck: left out, and taken back only once its reading
//!   moves again (over the same window) and agrees. Where the model was
//!   believed exact (probability at least 0.8 on one of the 16 ticks up
//!   to it, `model_check`) as a sensor's reading stood still, it is stuck
//!   too when its reading has stayed
//!   within `2 sigma` of where it stood for at least [`STUCK_WINDOW`]
//!   ticks while the exact model's prediction of it moved by more than
//!   `6 sigma`: a stuck reading pulls the estimate, and so its modelled
//!   length, toward itself (with four sensors for four state components
//!   the filter can take it in whole as a model error), the prediction it
//!   does not, and a slow motion leaves it behind over more ticks than
//!   the window. A stuck sensor agrees
//!   whenever the skin comes back to where it froze (at rest): without
//!   this test it would be taken back there and pull the estimate once the
//!   skin moves on.
//! - A sensor whose reading is frozen (its last [`STUCK_WINDOW`] readings
//!   each within a hundredth of the noise of the last, [`FROZEN`]) while
//!   its length as the model has it moved by more than `3 sigma` since it
//!   froze and another sensor's reading is live is stuck too, with or
//!   without the pressures ([`FrozenRun`], also the chain's): a test of the
//!   reading alone, which a filter that takes a stuck reading in as a model
//!   error cannot blind.
//! - A reading that repeats the last tick's bit for bit while most of the
//!   sensors' changed, with the pressures measured, is a stale sample and
//!   left out of that tick as missing ([`FrozenRun::repeats`]): counted
//!   again as a new measurement it would pull the estimate toward its own
//!   noise draw, tick after tick, before any test can tell it is stuck.
//! - The model's fit: the mean `z^2` per sensor row over the window. About
//!   1 when the model and the noise level are right; above
//!   `consistency_limit` the estimate says the model does not fit (an error
//!   of the sensor model itself, which no state explains), and it leans on
//!   the model's own equilibrium by as much as the misfit exceeds the limit
//!   ([`lean_on_the_prediction`]).

use super::Estimate;
use crate::segment::MAX_PATHS;
use crate::state::State;

/// Largest window (ticks).
pub const MAX_WINDOW: usize = 16;

/// Window of the stuck-sensor test (ticks).
pub const STUCK_WINDOW: usize = 8;

/// A reading that moved less than this many sigma over the window stays
/// put.
const STUCK_READING: f64 = 4.0;

/// ... while the skin moved it by more than this many sigma.
const STUCK_MODELLED: f64 = 12.0;

/// A reading that changed from the last by less than this fraction of
/// the noise of a change (`sqrt 2 sigma`) held still; [`STUCK_WINDOW`]
/// readings in a row held still (seven changes) are frozen. A noisy sensor does so by
/// chance with a probability of about `(0.008)^7 = 2e-15`; a frozen one (a
/// stalled converter, a link repeating its last value) on every tick.
const FROZEN: f64 = 0.01;

/// ... and it is stuck once its length as the model has it moved by more
/// than this many sigma since the reading froze (a skin at rest sensed
/// without noise reads frozen too).
const FROZEN_MOVED: f64 = 3.0;

/// A sensor's run of readings that held still ([`FROZEN`]): the
/// frozen-reading rule's memory, for the single segment's estimator and
/// the chain's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FrozenRun {
    /// The last reading (m; NaN before any).
    last: f64,
    /// Readings in the run (the one it began from among them).
    ticks: usize,
    /// The lengths as the model has them where the run began (m): at the
    /// estimate, and as the exact model predicts it.
    modelled: f64,
    predicted: f64,
}

impl FrozenRun {
    pub const NEW: FrozenRun = FrozenRun {
        last: f64::NAN,
        ticks: 0,
        modelled: 0.0,
        predicted: 0.0,
    };

    /// Takes a tick's reading and its lengths as the model has them (m);
    /// `sigma` the sensor noise (m).
    pub fn push(&mut self, reading: f64, modelled: f64, predicted: f64, sigma: f64) {
        let held = (reading - self.last).abs() < FROZEN * core::f64::consts::SQRT_2 * sigma;
        if held {
            self.ticks += 1;
            self.last = reading;
        } else {
            *self = FrozenRun {
                last: reading,
                ticks: 1,
                modelled,
                predicted,
            };
        }
    }

    /// `reading` is the last one again, bit for bit (a stale sample: no
    /// noisy measurement repeats exactly, and a skin that moves however
    /// little changes it).
    #[allow(clippy::float_cmp)]
    pub fn repeats(&self, reading: f64) -> bool {
        reading == self.last
    }

    /// The last [`STUCK_WINDOW`] readings held still.
    pub fn frozen(&self) -> bool {
        self.ticks >= STUCK_WINDOW
    }

    /// The frozen-reading rule: the reading is frozen and its lengths as
    /// the model has them now (m) moved since it froze by more than
    /// [`FROZEN_MOVED`] sigma, and some other sensor's reading is not
    /// frozen (`another_live`: where every reading is frozen the input is
    /// held, or a skin at rest is sensed without noise, and no one sensor
    /// is at fault).
    pub fn stuck(&self, modelled: f64, predicted: f64, sigma: f64, another_live: bool) -> bool {
        let moved = (modelled - self.modelled)
            .abs()
            .max((predicted - self.predicted).abs());
        self.frozen() && another_live && moved > FROZEN_MOVED * sigma
    }
}

/// The stale-sample rule, for the single segment's estimator and (per
/// segment) the chain's: of one segment's `valid` readings `lengths` (m),
/// those that repeat their last bit for bit ([`FrozenRun::repeats`],
/// `runs` the sensors' runs), where they are fewer than the readings that
/// changed; none where as many repeat as change. The caller applies it
/// only with the pressures measured.
pub(crate) fn stale_samples(
    valid: &[bool],
    lengths: &[f64],
    runs: &[FrozenRun],
) -> [bool; MAX_PATHS] {
    let mut rep = [false; MAX_PATHS];
    let (mut repeated, mut fresh) = (0usize, 0usize);
    for (((r, &v), &l), run) in rep.iter_mut().zip(valid).zip(lengths).zip(runs) {
        if v {
            *r = run.repeats(l);
            if *r {
                repeated += 1;
            } else {
                fresh += 1;
            }
        }
    }
    if repeated < fresh {
        rep
    } else {
        [false; MAX_PATHS]
    }
}

/// A reading within this many sigma of where it stood still from stays
/// still (the stuck test against the exact model's prediction).
const STILL_BAND: f64 = 2.0;

/// ... while the exact model's prediction of it moved by more than this
/// many sigma over at least [`STUCK_WINDOW`] ticks.
const STUCK_PREDICTED: f64 = 6.0;

/// A sensor's standing in a tick's estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SensorStatus {
    /// Read and used.
    #[default]
    Used,
    /// No valid reading this tick: none, or (with the pressures measured)
    /// the last tick's repeated bit for bit while most of the sensors'
    /// changed, a stale sample (`Estimator::estimate`).
    Missing,
    /// Flagged by the innovation test and left out (see `faults`).
    Faulty,
    /// Its reading stays put while the skin moves (see `faults`):
    /// left out until its reading moves again and agrees.
    Stuck,
}

/// The model's fit over the last ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consistency {
    /// This tick's sum of `z_j^2` over the sensors in the solve (chi-square
    /// with `rows` degrees of freedom under the model).
    pub chi2: f64,
    /// Sensors in this tick's sum.
    pub rows: usize,
    /// Mean `z^2` per sensor row over the window (about 1 under the model).
    pub window_mean: f64,
    /// `window_mean <= consistency_limit`.
    pub fits: bool,
}

/// What a sensor's last [`STUCK_WINDOW`] ticks say about it standing
/// still.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Stillness {
    /// Its reading moved less than `4 sigma`.
    pub still: bool,
    /// Its modelled length at the estimate moved more than `12 sigma`.
    pub moved: bool,
}

/// A sensor's run of ticks with its reading within [`STILL_BAND`] sigma
/// of where the run began.
#[derive(Clone, Copy, Debug, PartialEq)]
struct StillRun {
    /// The reading and the predicted length where the run began (m).
    reading: f64,
    predicted: f64,
    /// Its length (ticks; 0: none yet).
    ticks: usize,
    /// The probability that the model is exact as the run began (the
    /// highest over the ticks before, [`super::model_check::Belief::recent_max`]).
    belief: f64,
}

/// The tests' memory: per sensor, the last `window` values of `z^2`, its
/// last readings and modelled lengths, and its run of standing still.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Health {
    z2: [[f64; MAX_WINDOW]; MAX_PATHS],
    filled: [usize; MAX_PATHS],
    next: [usize; MAX_PATHS],
    /// Bit `j`: sensor `j` is flagged faulty.
    pub faulty: u8,
    /// Bit `j`: sensor `j` is stuck (and so faulty).
    pub stuck: u8,
    /// While a sensor was left out the others rejected the exact model
    /// (its probability under the gate): the model went wrong, and its
    /// prediction is no yardstick for any reading until it is believed
    /// again.
    pub model_rejected: bool,
    /// Per sensor: the last readings and modelled lengths (m).
    readings: [[(f64, f64); STUCK_WINDOW]; MAX_PATHS],
    /// Per sensor: its reading's run of standing still.
    runs: [StillRun; MAX_PATHS],
    /// Per sensor: its reading's run of holding still ([`FrozenRun`]).
    pub frozen: [FrozenRun; MAX_PATHS],
    r_filled: [usize; MAX_PATHS],
    r_next: [usize; MAX_PATHS],
    /// Per tick: (sum of `z^2` of the used sensors, their number).
    fit: [(f64, usize); MAX_WINDOW],
    fit_filled: usize,
    fit_next: usize,
}

impl Health {
    pub const NEW: Health = Health {
        z2: [[0.0; MAX_WINDOW]; MAX_PATHS],
        filled: [0; MAX_PATHS],
        next: [0; MAX_PATHS],
        faulty: 0,
        stuck: 0,
        model_rejected: false,
        readings: [[(0.0, 0.0); STUCK_WINDOW]; MAX_PATHS],
        runs: [StillRun {
            reading: 0.0,
            predicted: 0.0,
            ticks: 0,
            belief: 0.0,
        }; MAX_PATHS],
        frozen: [FrozenRun::NEW; MAX_PATHS],
        r_filled: [0; MAX_PATHS],
        r_next: [0; MAX_PATHS],
        fit: [(0.0, 0); MAX_WINDOW],
        fit_filled: 0,
        fit_next: 0,
    };

    /// Sensor `j`'s sum of `z^2` over the window: this tick's `z2` and the
    /// newest `window - 1` stored values; and whether the window is full.
    pub fn sum_with(&self, j: usize, z2: f64, window: usize) -> (f64, bool) {
        let n = self.filled[j].min(window.saturating_sub(1));
        let mut s = z2;
        for back in 1..=n {
            s += self.z2[j][(self.next[j] + MAX_WINDOW - back) % MAX_WINDOW];
        }
        (s, n + 1 >= window)
    }

    /// Stores sensor `j`'s `z^2` of this tick.
    pub fn push(&mut self, j: usize, z2: f64) {
        self.z2[j][self.next[j]] = z2;
        self.next[j] = (self.next[j] + 1) % MAX_WINDOW;
        self.filled[j] = (self.filled[j] + 1).min(MAX_WINDOW);
    }

    /// Stores this tick's fit and returns the window's mean per row.
    pub fn push_fit(&mut self, chi2: f64, rows: usize, window: usize) -> f64 {
        self.fit[self.fit_next] = (chi2, rows);
        self.fit_next = (self.fit_next + 1) % MAX_WINDOW;
        self.fit_filled = (self.fit_filled + 1).min(MAX_WINDOW);
        self.fit_mean(window)
    }

    /// The fit statistic's mean per row over the last `window` ticks
    /// pushed (0 before any).
    pub fn fit_mean(&self, window: usize) -> f64 {
        let n = self.fit_filled.min(window);
        let (mut s, mut r) = (0.0, 0usize);
        for back in 1..=n {
            let (c, k) = self.fit[(self.fit_next + MAX_WINDOW - back) % MAX_WINDOW];
            s += c;
            r += k;
        }
        if r == 0 {
            0.0
        } else {
            s / r as f64
        }
    }

    /// Stores sensor `j`'s reading and modelled length of this tick (m),
    /// and moves its run of standing still: `predicted` is its length as
    /// the exact model predicts it (the modelled one where the tick has no
    /// such prediction) and `belief` the probability that the model is
    /// exact, kept where a new run begins.
    pub fn push_reading(
        &mut self,
        j: usize,
        reading: f64,
        modelled: f64,
        predicted: f64,
        sigma: f64,
        belief: f64,
    ) {
        self.readings[j][self.r_next[j]] = (reading, modelled);
        self.frozen[j].push(reading, modelled, predicted, sigma);
        let run = &mut self.runs[j];
        if run.ticks > 0 && (reading - run.reading).abs() <= STILL_BAND * sigma {
            run.ticks += 1;
        } else {
            *run = StillRun {
                reading,
                predicted,
                ticks: 1,
                belief,
            };
        }
        self.r_next[j] = (self.r_next[j] + 1) % STUCK_WINDOW;
        self.r_filled[j] = (self.r_filled[j] + 1).min(STUCK_WINDOW);
    }

    /// Over a full window of sensor `j`; `None` before the window is full.
    pub fn stillness(&self, j: usize, sigma: f64) -> Option<Stillness> {
        if self.r_filled[j] < STUCK_WINDOW {
            return None;
        }
        let window = &self.readings[j];
        let range = |f: fn(&(f64, f64)) -> f64| {
            let (lo, hi) = window
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            hi - lo
        };
        Some(Stillness {
            still: range(|r| r.0) < STUCK_READING * sigma,
            moved: range(|r| r.1) > STUCK_MODELLED * sigma,
        })
    }

    /// Where sensor `j`'s reading has stood still (within [`STILL_BAND`]
    /// sigma) for at least [`STUCK_WINDOW`] ticks while the exact model's
    /// prediction of it moved from where the run began to `predicted` (m,
    /// this tick's) by more than [`STUCK_PREDICTED`] sigma (a reading
    /// that a slow motion leaves behind, which the window test misses):
    /// the probability that the model was exact as the run began.
    pub fn left_behind(&self, j: usize, predicted: f64, sigma: f64) -> Option<f64> {
        let run = &self.runs[j];
        (run.ticks >= STUCK_WINDOW && (predicted - run.predicted).abs() > STUCK_PREDICTED * sigma)
            .then_some(run.belief)
    }

    /// Forgets sensor `j`'s window (after its status changes).
    pub fn clear(&mut self, j: usize) {
        self.filled[j] = 0;
    }
}

/// Where the sensors do not fit the model (`consistency.fits` false: a
/// misfit no state explains, the sensor model itself wrong), the readings
/// say more about that error than about the state, and following them
/// moves the estimate off in whatever directions they do not pin down. The
/// estimate the caller gets then leans on the model's own equilibrium
/// under the estimated pressures (`Estimate::predicted`, which the sensor
/// model does not enter): `q0 + (1 - a) (q - q0)` with `a = 1 - limit /
/// window_mean` (0 at the limit, 1/2 at twice it, towards 1 beyond), the
/// covariance widened by the spread between the two, `a (1 - a) d d^T`
/// (the equilibrium's own spread taken as the estimate's). Only the
/// output: the filter carries its own posterior on. `limit` is
/// `consistency_limit`.
pub(super) fn lean_on_the_prediction(estimate: &mut Estimate, limit: f64) {
    let c = estimate.consistency;
    let Some(q0) = estimate.predicted.filter(|_| !c.fits) else {
        return;
    };
    let a = (1.0 - limit / c.window_mean).clamp(0.0, 1.0);
    let d = estimate.state.to_vector() - q0.to_vector();
    let state = State::from_vector(&(q0.to_vector() + d * (1.0 - a)));
    let mut covariance = estimate.covariance + d * d.transpose() * (a * (1.0 - a));
    // a pinned component stays pinned
    for i in 0..4 {
        if estimate.covariance[(i, i)] == 0.0 {
            covariance.row_mut(i).fill(0.0);
            covariance.column_mut(i).fill(0.0);
        }
    }
    if state.is_finite() && crate::math::all_finite(&covariance) {
        estimate.state = state;
        estimate.covariance = covariance;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::body::Body;
    use crate::estimate::{Estimator, EstimatorSettings, Measurement};
    use crate::path::Path;
    use crate::segment::{Segment, STANDARD_GRAVITY};
    use crate::sensor::Sensor;
    use crate::Features;

    /// A frozen reading is told from a noisy one: one value repeated, or
    /// moving by a two-hundredth of the noise a tick, is frozen from the
    /// eighth tick on; the same with the sensor's noise on it, or moving by
    /// a twentieth, is not. It is stuck once the model's length moved more
    /// than 3 sigma since it froze and another reading is live: not at
    /// rest (a noise-free log), not where every reading is frozen (a held
    /// input).
    #[test]
    fn a_frozen_reading_is_stuck_only_while_the_model_moves() {
        let sigma = 1e-4;
        let mut rng = crate::random::SplitMix64::new(5);
        // (frozen, stuck) after `ticks`, the model moving 0.5 sigma a tick
        // where `moving`
        let run = |reading: &mut dyn FnMut(usize) -> f64, moving: bool, ticks: usize| {
            let mut f = FrozenRun::NEW;
            let mut model = 0.1;
            for t in 0..ticks {
                model = 0.1 + if moving { 0.5 * sigma * t as f64 } else { 0.0 };
                f.push(reading(t), model, model, sigma);
            }
            (f.frozen(), f.stuck(model, model, sigma, true), f)
        };
        let (frozen, stuck, held) = run(&mut |_| 0.1, true, STUCK_WINDOW);
        assert!(frozen && stuck, "{held:?}");
        assert!(
            !held.stuck(0.1 + 0.5 * sigma * 7.0, 0.1, sigma, false),
            "a held input"
        );
        assert!(
            !run(&mut |_| 0.1, true, STUCK_WINDOW - 1).0,
            "frozen from the eighth tick"
        );
        let (frozen, stuck, _) = run(&mut |_| 0.1, false, 40);
        assert!(frozen && !stuck, "at rest without noise");
        let (frozen, stuck, _) = run(&mut |_| 0.1 + sigma * rng.normal(), true, 40);
        assert!(!frozen && !stuck);
        assert!(run(&mut |t| 0.1 + 0.005 * sigma * t as f64, true, 20).1);
        assert!(!run(&mut |t| 0.1 + 0.05 * sigma * t as f64, true, 20).0);
    }

    /// A tick's estimate on four sensed actuators around the body.
    fn an_estimate() -> Estimate {
        let paths: [Path; 4] = core::array::from_fn(|k| Path {
            beta0: 0.0,
            beta1: k as f64 * core::f64::consts::FRAC_PI_2,
            radius: 0.015,
            interface_stiffness: Some(400.0),
            actuator: Some(Actuator {
                coefficients: [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4],
            }),
            sensor: Some(Sensor::PAPER),
        });
        let seg = Segment::new(
            Body::for_tests(),
            &paths,
            Features::ALL,
            STANDARD_GRAVITY,
            172e3,
        )
        .unwrap();
        let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
        est.estimate(&Measurement {
            lengths: &[0.1, 0.1, 0.1, 0.1],
            valid: None,
            pressures: Some(&[50e3, 0.0, 0.0, 0.0]),
        })
        .unwrap()
    }

    /// At twice the limit the estimate is halfway to the prediction, its
    /// covariance widened by a quarter of the spread's square; it is left
    /// as it is where the sensors fit, and a pinned component stays pinned.
    #[test]
    fn a_misfit_leans_on_the_prediction_by_its_excess() {
        let mut e = an_estimate();
        let q = State::new(1.0, -2.0, 1.01, 0.0);
        let q0 = State::new(3.0, 2.0, 0.99, 0.5);
        e.state = q;
        e.predicted = Some(q0);
        e.covariance =
            nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, 1.0, 1.0, 0.0));
        e.consistency = Consistency {
            chi2: 40.0,
            rows: 4,
            window_mean: 6.0,
            fits: false,
        };
        let before = e;
        lean_on_the_prediction(&mut e, 3.0);
        let want = [2.0, 0.0, 1.0, 0.25];
        for (got, want) in e.state.to_array().iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{:?}", e.state);
        }
        let d = q.to_vector() - q0.to_vector();
        for i in 0..3 {
            for j in 0..3 {
                let w = before.covariance[(i, j)] + 0.25 * d[i] * d[j];
                assert!((e.covariance[(i, j)] - w).abs() < 1e-12);
            }
            assert_eq!(e.covariance[(i, 3)], 0.0);
            assert_eq!(e.covariance[(3, i)], 0.0);
        }
        assert_eq!(e.covariance[(3, 3)], 0.0, "pinned");
        // (compared field by field: the estimate holds NaNs)
        let mut fits = before;
        fits.consistency.fits = true;
        lean_on_the_prediction(&mut fits, 3.0);
        assert_eq!((fits.state, fits.covariance), (q, before.covariance));
        let mut none = before;
        none.predicted = None;
        lean_on_the_prediction(&mut none, 3.0);
        assert_eq!((none.state, none.covariance), (q, before.covariance));
    }
}

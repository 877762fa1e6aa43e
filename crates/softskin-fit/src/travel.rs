//! The maximum travel `l_max` of seed 000 eq. 20 under the paper's sweep
//! protocol, and the fit of a host's Young's modulus to the paper's
//! `l_max` (issue 17, "calibrated presets"; docs/calibration.md).
//!
//! `l_max` is "the maximum distance traveled by each tracked point on the
//! segment" (seed 000 section 4.1.1, eq. 20): here the largest distance any
//! of the eight rim markers of the top cap (Fig. 7) moves from its rest
//! position (all pressures 0) while each actuator alone is inflated
//! `0 -> P_max` in [`SWEEP_STEPS`] steps, each solve warm started from the
//! previous one (the paper's motion-tracking experiment: "each actuator was
//! individually inflated to a variety of pressures").
//!
//! A scalar `l_max` per host identifies one parameter per host, no more:
//! the fit frees the host's modulus `body.youngs_modulus` alone
//! ([`Param::YoungsModulus`]) and holds everything else (mass, interface
//! constants, `P_max`, the host law). The fit is a bracketed 1-D root find
//! in `ln E` (Illinois regula falsi). `l_max` is not monotonic in `E`: with
//! compressibility and sensor forces on, it peaks (about 38-40 mm on the
//! parallel presets) where a softer host compresses more than it bends;
//! a target beyond the peak is reported as out of reach, at the closest
//! approach, never as a root.

use crate::error::FitError;
use crate::params::Param;
use softskin_core::kinematics::{rim_marker, top_point, PAPER_MARKERS};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::{Segment, State};
use softskin_model::ModelFile;

/// Pressure steps per actuator in the sweep (`0 -> P_max`), as the facade
/// test and `softskin.paper.max_travel` (default `steps=10`).
pub const SWEEP_STEPS: usize = 10;

/// The largest distance (m) any of the eight rim markers of the top cap
/// travels from rest under the paper's sweep protocol ([`SWEEP_STEPS`]
/// steps per actuator): seed 000 eq. 20's `l_max`.
pub fn max_travel(model: &ModelFile) -> Result<f64, FitError> {
    max_travel_of(&model.to_segment()?, SWEEP_STEPS)
}

/// [`max_travel`] of a segment, with `steps` pressure steps per actuator
/// (at least 1).
pub fn max_travel_of(seg: &Segment, steps: usize) -> Result<f64, FitError> {
    if steps == 0 {
        return Err(FitError::data("steps", "must be >= 1, got 0"));
    }
    let na = seg.n_actuators();
    let mem = seg.initial_memory();
    let settings = EquilibriumSettings::default();
    let refs: Vec<[f64; 2]> = (0..PAPER_MARKERS)
        .map(|i| rim_marker(seg, i, PAPER_MARKERS))
        .collect();
    let rest = solve(seg, &vec![0.0; na], &mem, Start::STRAIGHT, &settings).map_err(|e| {
        FitError::Sweep {
            actuator: None,
            pressure: 0.0,
            message: e.to_string(),
        }
    })?;
    let start: Vec<_> = refs
        .iter()
        .map(|r| top_point(seg, &rest.state, *r))
        .collect();
    let mut best: f64 = 0.0;
    let mut p = vec![0.0; na];
    for a in 0..na {
        let mut warm: Option<State> = Some(rest.state);
        for step in 1..=steps {
            p.iter_mut().for_each(|v| *v = 0.0);
            p[a] = seg.max_pressure() * step as f64 / steps as f64;
            let e = solve(seg, &p, &mem, Start::from(warm.as_ref()), &settings).map_err(|e| {
                FitError::Sweep {
                    actuator: Some(a),
                    pressure: p[a],
                    message: e.to_string(),
                }
            })?;
            warm = Some(e.state);
            for (r, s) in refs.iter().zip(start.iter()) {
                best = best.max((top_point(seg, &e.state, *r) - s).norm());
            }
        }
    }
    Ok(best)
}

/// Settings of [`fit_modulus_to_travel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TravelFitSettings {
    /// Converged when `|l_max - target|` is at most this (m).
    pub tolerance: f64,
    /// Largest number of `l_max` evaluations in the root find or the
    /// search for the closest approach (after the bracket is found).
    pub max_iterations: usize,
    /// Factor by which the bracket search steps the modulus (> 1).
    pub bracket_factor: f64,
    /// The closest approach of an out-of-reach target is located to this
    /// width in `ln E` (relative width in `E`).
    pub closest_width: f64,
    /// Relative step in `E` of the central difference `d l_max / d E`.
    pub derivative_step: f64,
}

impl Default for TravelFitSettings {
    fn default() -> Self {
        TravelFitSettings {
            tolerance: 1e-6,
            max_iterations: 60,
            bracket_factor: 1.5,
            closest_width: 1e-4,
            derivative_step: 1e-3,
        }
    }
}

/// How a travel fit ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TravelFitStatus {
    /// `|l_max - target| <= tolerance`.
    Converged,
    /// No modulus in range gives the target: `l_max` has an extremum in
    /// `E` (it peaks where a softer host compresses more than it bends)
    /// short of the target, or the modulus reached an edge of its bounds.
    /// The modulus is the closest approach (the least-squares optimum of
    /// `(l_max - target)^2`), located to `closest_width`; `residual` is the
    /// miss. It is not a root.
    OutOfReach,
    /// The iteration limit came first: the modulus is the last iterate, not
    /// a root or a closest approach; `residual` says how far.
    MaxIterations,
}

/// A host modulus fitted to a target `l_max`.
#[derive(Clone, Debug)]
pub struct TravelFit {
    /// The model with the fitted modulus.
    pub model: ModelFile,
    /// The target `l_max` (m).
    pub target: f64,
    /// The modulus the fit started from (Pa).
    pub start: f64,
    /// `l_max` at the start (m).
    pub start_travel: f64,
    /// The fitted modulus `body.youngs_modulus` (Pa).
    pub youngs_modulus: f64,
    /// `l_max` at the fitted modulus (m).
    pub travel: f64,
    /// `l_max - target` at the fitted modulus (m), signed.
    pub residual: f64,
    /// `d l_max / d E` at the fitted modulus (m/Pa), central difference
    /// (about 0 at a closest approach inside the bounds).
    pub slope: f64,
    /// How the fit ended.
    pub status: TravelFitStatus,
    /// The modulus ended on an edge of [`Param::YoungsModulus`]'s bounds.
    pub at_bound: bool,
    /// `l_max` evaluations in the bracket search.
    pub bracket_evaluations: usize,
    /// Root-find (or closest-approach) iterations, one `l_max` evaluation
    /// each.
    pub iterations: usize,
}

impl TravelFit {
    /// Standard deviation of the fitted modulus (Pa) for a standard
    /// deviation `sigma_travel` (m) of the target: `sigma / |d l_max / d E|`
    /// (first order). `None` unless the fit converged: a closest approach
    /// does not depend on the target (to first order), so the target's
    /// uncertainty says nothing about it.
    pub fn modulus_std(&self, sigma_travel: f64) -> Option<f64> {
        (self.status == TravelFitStatus::Converged && self.slope != 0.0)
            .then(|| sigma_travel / self.slope.abs())
    }
}

/// Where the bracket search ended, in `x = ln E`.
enum Bracket {
    /// `f` changes sign on `[a, b]` (values `fa`, `fb`).
    Root(f64, f64, f64, f64),
    /// `|f|` has a minimum inside `[a, b]` without reaching 0 (`m` the best
    /// point seen, `fm` its value).
    Closest(f64, f64, f64, f64),
    /// The edge of the bounds is the closest point (`x`, `f`).
    Edge(f64, f64),
}

/// Fits `body.youngs_modulus` of `model` so that its [`max_travel`] is
/// `target` (m), holding every other parameter: a bracket in `ln E` from
/// the model's modulus, stepping by `bracket_factor` within
/// [`Param::YoungsModulus`]'s bounds toward the target (a softer host
/// where `l_max` is short), then Illinois regula falsi on the bracket.
/// Where `l_max` turns back before it reaches the target (an extremum in
/// `E`) or the bounds end first, the fit ends [`TravelFitStatus::OutOfReach`]
/// at the closest approach (golden-section search on `|l_max - target|`).
/// A sweep that does not converge and bad inputs are errors.
pub fn fit_modulus_to_travel(
    model: &ModelFile,
    target: f64,
    settings: &TravelFitSettings,
) -> Result<TravelFit, FitError> {
    if !(target > 0.0 && target.is_finite()) {
        return Err(FitError::data(
            "target",
            format!("must be > 0 m, got {target}"),
        ));
    }
    if !(settings.tolerance > 0.0
        && settings.bracket_factor > 1.0
        && settings.bracket_factor.is_finite()
        && settings.closest_width > 0.0
        && settings.derivative_step > 0.0
        && settings.derivative_step < 0.5)
    {
        return Err(FitError::data(
            "settings",
            format!(
                "need tolerance > 0, bracket_factor > 1, closest_width > 0, \
                 0 < derivative_step < 0.5: {settings:?}"
            ),
        ));
    }
    let param = Param::YoungsModulus;
    let [lo_bound, hi_bound] = param.bounds(model)?;
    let (x_lo, x_hi) = (lo_bound.ln(), hi_bound.ln());
    let e0 = param.get(model)?;
    // f(x) = l_max(e^x) - target
    let f = |x: f64| -> Result<f64, FitError> {
        let mut m = model.clone();
        param.set(&mut m, x.exp().clamp(lo_bound, hi_bound))?;
        Ok(max_travel(&m)? - target)
    };
    let x0 = e0.ln();
    let f0 = f(x0)?;
    let mut evaluations = 1;
    let step = settings.bracket_factor.ln();
    // too little travel (f < 0): a softer host first; too much: a stiffer one
    let mut dir = if f0 < 0.0 { -1.0 } else { 1.0 };
    let mut flipped = false;
    let mut prev = (x0, f0);
    let mut before: Option<(f64, f64)> = None;
    let bracket = loop {
        if prev.1 == 0.0 {
            break Bracket::Root(prev.0, prev.1, prev.0, prev.1);
        }
        let x = (prev.0 + dir * step).clamp(x_lo, x_hi);
        if (x - prev.0).abs() < 1e-12 {
            break Bracket::Edge(prev.0, prev.1);
        }
        let fx = f(x)?;
        evaluations += 1;
        if fx * prev.1 <= 0.0 {
            break Bracket::Root(prev.0, prev.1, x, fx);
        }
        if fx.abs() >= prev.1.abs() {
            // moved away from the target: an extremum lies behind
            match before {
                Some(b) => break Bracket::Closest(b.0.min(x), b.0.max(x), prev.0, prev.1),
                None if !flipped => {
                    flipped = true;
                    dir = -dir;
                    before = Some((x, fx));
                    continue;
                }
                None => break Bracket::Closest(x0 - step, x0 + step, prev.0, prev.1),
            }
        }
        before = Some(prev);
        prev = (x, fx);
    };
    let mut iterations = 0;
    let (x, fx, status, at_bound) = match bracket {
        Bracket::Root(a, fa, b, fb) => {
            let (x, fx) = root(&f, [a, fa, b, fb], settings, &mut iterations)?;
            let status = if fx.abs() <= settings.tolerance {
                TravelFitStatus::Converged
            } else {
                TravelFitStatus::MaxIterations
            };
            (x, fx, status, false)
        }
        Bracket::Closest(a, b, m, fm) => {
            match closest(&f, a, b, (m, fm), settings, &mut iterations)? {
                // the search found the target after all: a sign change
                Ok(r) => {
                    let (x, fx) = root(&f, r, settings, &mut iterations)?;
                    let status = if fx.abs() <= settings.tolerance {
                        TravelFitStatus::Converged
                    } else {
                        TravelFitStatus::MaxIterations
                    };
                    (x, fx, status, false)
                }
                Err((x, fx, done)) => {
                    let status = if done {
                        TravelFitStatus::OutOfReach
                    } else {
                        TravelFitStatus::MaxIterations
                    };
                    (x, fx, status, false)
                }
            }
        }
        Bracket::Edge(x, fx) => (x, fx, TravelFitStatus::OutOfReach, true),
    };
    let e = x.exp().clamp(lo_bound, hi_bound);
    let h = settings.derivative_step;
    let (ea, eb) = ((e * (1.0 - h)).max(lo_bound), (e * (1.0 + h)).min(hi_bound));
    let slope = (f(eb.ln())? - f(ea.ln())?) / (eb - ea);
    let mut fitted = model.clone();
    param.set(&mut fitted, e)?;
    Ok(TravelFit {
        model: fitted,
        target,
        start: e0,
        start_travel: f0 + target,
        youngs_modulus: e,
        travel: fx + target,
        residual: fx,
        slope,
        status,
        at_bound,
        bracket_evaluations: evaluations,
        iterations,
    })
}

/// Illinois regula falsi for `f(x) = 0` on `[a, b]` with `fa fb <= 0`:
/// the best point `(x, f(x))` after at most `max_iterations` evaluations.
fn root(
    f: &impl Fn(f64) -> Result<f64, FitError>,
    [mut xa, mut fa, mut xb, mut fb]: [f64; 4],
    settings: &TravelFitSettings,
    iterations: &mut usize,
) -> Result<(f64, f64), FitError> {
    let (mut x, mut fx) = if fa.abs() < fb.abs() {
        (xa, fa)
    } else {
        (xb, fb)
    };
    let mut used = 0;
    while fx.abs() > settings.tolerance && used < settings.max_iterations {
        let mut xn = (xa * fb - xb * fa) / (fb - fa);
        if !xn.is_finite() || xn <= xa.min(xb) || xn >= xa.max(xb) {
            xn = 0.5 * (xa + xb);
        }
        let fxn = f(xn)?;
        used += 1;
        if fxn * fb < 0.0 {
            // the root is between the new point and the last one
            xa = xb;
            fa = fb;
        } else {
            // Illinois: the same side again; halve the retained end's value
            fa *= 0.5;
        }
        xb = xn;
        fb = fxn;
        if fxn.abs() < fx.abs() {
            x = xn;
            fx = fxn;
        }
    }
    *iterations += used;
    Ok((x, fx))
}

/// Golden-section search for the minimum of `|f|` on `[a, b]`, knowing
/// `best` inside it. `Ok(bracket)` when a point where `f` changes sign
/// against `best` turns up (the target is reachable after all); else
/// `Err((x, f(x), located))`, the closest point, `located` when the
/// interval shrank below `closest_width` within the iteration limit.
#[allow(clippy::type_complexity)]
fn closest(
    f: &impl Fn(f64) -> Result<f64, FitError>,
    mut a: f64,
    mut b: f64,
    best: (f64, f64),
    settings: &TravelFitSettings,
    iterations: &mut usize,
) -> Result<Result<[f64; 4], (f64, f64, bool)>, FitError> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut best = best;
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = f(c)?;
    let mut fd = f(d)?;
    let mut used = 2;
    for (x, fx) in [(c, fc), (d, fd)] {
        if fx * best.1 <= 0.0 {
            *iterations += used;
            return Ok(Ok([best.0, best.1, x, fx]));
        }
        if fx.abs() < best.1.abs() {
            best = (x, fx);
        }
    }
    while (b - a) > settings.closest_width && used < settings.max_iterations {
        if fc.abs() < fd.abs() {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
            if fc * best.1 <= 0.0 {
                *iterations += used + 1;
                return Ok(Ok([best.0, best.1, c, fc]));
            }
            if fc.abs() < best.1.abs() {
                best = (c, fc);
            }
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
            if fd * best.1 <= 0.0 {
                *iterations += used + 1;
                return Ok(Ok([best.0, best.1, d, fd]));
            }
            if fd.abs() < best.1.abs() {
                best = (d, fd);
            }
        }
        used += 1;
    }
    *iterations += used;
    Ok(Err((best.0, best.1, (b - a) <= settings.closest_width)))
}

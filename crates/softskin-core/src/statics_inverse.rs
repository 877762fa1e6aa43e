//! The inverse statics: the pressures under which a given state, or a state
//! with some components left free, is an equilibrium (issue 16).
//!
//! The map `g(q, P)` of eqs. 13-17 depends on the pressures only through
//! the path tensions, and on those linearly with constant coefficients:
//! `g(q, P) = g(q, 0) + sum_k (T_k(l_k(q), P_k) - T_k(l_k(q), 0)) s_k`,
//! with `s_k` the state change per newton of path `k`'s tension (spec
//! section 4, `Segment::cache(k).per_tension`). Path `k`'s tension rises
//! monotonically with its actuator's pressure at a fixed path length (eq.
//! 10 through the interface split of eq. 14), so the tensions that one
//! pressure vector in `[0, P_max]` gives at the state `q` are exactly
//!
//! `T_k = T_k^0 + t_k (T_k^max - T_k^0)`,  `0 <= t_k <= 1`,
//!
//! with `T_k^0` and `T_k^max` the tensions at zero and at the limit
//! pressure. With `t` (the normalised tensions) and the target's free
//! state components as the unknowns, the equilibrium condition (seed 000
//! eq. 17)
//!
//! `R(q, t) = q - g(q, 0) - sum_k t_k (T_k^max - T_k^0) s_k = 0`
//!
//! is linear in `t` (for a full-state target it is a bounded linear least
//! squares problem, convex) and smooth in `q` away from the actuators'
//! slack/taut kinks at zero pressure. An actuator that must be slack sits
//! at `t_k = 0`, a bound, instead of anywhere in the dead zone below its
//! threshold pressure where a pressure's gradient vanishes. Each
//! evaluation is two evaluations of `g` at a fixed state, not a mechanics
//! solve. The pressures then follow path by path from `T_k(l_k, P_k) =
//! T_k` (a bracketed Newton iteration on each), and the controller checks
//! them with a mechanics solve started at the state.
//!
//! Nothing is allocated.

use crate::control::Target;
use crate::mechanics::{self, Equilibrium};
use crate::resultant::{evaluate_at, Evaluation, Geometry};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{LeastSquaresProblem, SolveReport, SolveStatus};
use crate::state::State;
use nalgebra::{SMatrix, SVector};

/// Unknowns: the four state components (those the target pins held at
/// its values), then one normalised tension per actuator.
pub(crate) const UNKNOWNS: usize = 4 + MAX_PATHS;

/// The equilibrium condition's rows (state units).
const ROWS: usize = 4;

/// A residual `max |R|` (state units) at most this counts as an
/// equilibrium (the mechanics solve's own tolerance then polishes it):
/// where no step lowers it further, the search has converged
/// (`SolveStatus::CostThreshold`).
const HELD: f64 = 1e-10;

/// The residual `max |R|` (state units) the iteration aims for.
const TIGHT: f64 = 1e-13;

/// Gauss-Newton iterations allowed, and step halvings per iteration.
const MAX_ITERATIONS: u32 = 16;
const MAX_HALVINGS: u32 = 6;

/// Steps in a row that do not halve the residual after which the search
/// stops (see [`search`]).
const SLOW_STEPS: u32 = 3;

/// The equilibrium condition at fixed pressure bounds, as a least-squares
/// problem over `(q, t)`.
struct Hold<'a> {
    seg: &'a Segment,
    memory: &'a SensorMemory,
    /// Zero pressures, and every actuator at the limit (Pa).
    zero: [f64; MAX_PATHS],
    full: [f64; MAX_PATHS],
}

impl Hold<'_> {
    /// `g` at zero pressure (with the state Jacobian when asked) and at
    /// the limit, at the state in `x` (its geometry computed once); `None`
    /// where the state is unusable.
    fn bounds_at(
        &self,
        x: &SVector<f64, UNKNOWNS>,
        jacobian: bool,
    ) -> Option<(State, Geometry, Evaluation, Evaluation)> {
        let q = State::new(x[0], x[1], x[2], x[3]);
        if !q.is_finite() || q.lambda <= 0.0 {
            return None;
        }
        let n = self.seg.n_actuators();
        let geometry = Geometry::of(self.seg, &q, jacobian);
        let lo = evaluate_at(self.seg, &q, &geometry, &self.zero[..n], self.memory, None);
        let hi = evaluate_at(
            self.seg,
            &q,
            &geometry,
            &self.full[..n],
            self.memory,
            Some(&lo.paths),
        );
        Some((q, geometry, lo, hi))
    }
}

impl LeastSquaresProblem<UNKNOWNS, ROWS> for Hold<'_> {
    fn evaluate(
        &mut self,
        x: &SVector<f64, UNKNOWNS>,
        r: &mut SVector<f64, ROWS>,
        j: Option<&mut SMatrix<f64, ROWS, UNKNOWNS>>,
    ) -> bool {
        let Some((q, _, lo, hi)) = self.bounds_at(x, j.is_some()) else {
            return false;
        };
        let seg = self.seg;
        // R = q - g(q, 0) - sum_k t_k (T_k^max - T_k^0) s_k
        let mut res = q.to_vector() - lo.g;
        for i in 0..seg.n_actuators() {
            let Some(k) = seg.actuator_path(i) else {
                return false;
            };
            let s = seg.cache(k).per_tension;
            let span = hi.paths[k].tension - lo.paths[k].tension;
            for c in 0..4 {
                res[c] -= x[4 + i] * span * s[c];
            }
        }
        r.copy_from(&res);
        if let Some(jac) = j {
            let Some(sj) = lo.jacobian else {
                return false;
            };
            jac.fill(0.0);
            // dR/dq = I - dg(q, 0)/dq - sum_k t_k s_k (dT_k^max/dl_k - dT_k^0/dl_k) dl_k/dq
            for a in 0..4 {
                for b in 0..4 {
                    jac[(a, b)] = if a == b { 1.0 } else { 0.0 } - sj.dg_dq[(a, b)];
                }
            }
            for i in 0..seg.n_actuators() {
                let Some(k) = seg.actuator_path(i) else {
                    return false;
                };
                let s = seg.cache(k).per_tension;
                let span = hi.paths[k].tension - lo.paths[k].tension;
                let dspan = hi.paths[k].dt_dlk - lo.paths[k].dt_dlk;
                for a in 0..4 {
                    for b in 0..4 {
                        jac[(a, b)] -= x[4 + i] * s[a] * dspan * sj.dl_dq[k][b];
                    }
                    // dR/dt_i
                    jac[(a, 4 + i)] = -span * s[a];
                }
            }
        }
        res.iter().all(|v| v.is_finite())
    }
}

/// A state held in equilibrium: the inverse statics' answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Held {
    /// The pressures (Pa), one per actuator; entries past `n_actuators` 0.
    pub pressures: [f64; MAX_PATHS],
    /// The mechanics equilibrium under them, solved from the held state.
    pub equilibrium: Equilibrium,
    /// The inverse statics' solve.
    pub report: SolveReport,
}

/// The pressures in `[0, P_max]` under which a state with the target's
/// weighted components (weight > 0) at their values is an equilibrium,
/// searched from `start` (a state, and the normalised pressures of a
/// nearby command as the tensions' start); `None` where the search finds
/// no such state (the target may be out of reach, or the search stopped
/// short: the caller searches otherwise).
///
/// The search is Gauss-Newton with an active set on the box (the
/// equilibrium condition has four rows and up to twelve unknowns): each
/// iteration takes the least-norm step of the linearisation over the
/// unknowns not held on a bound, and where that step meets a bound it stops
/// there, holds that unknown and continues with the rest (exact for the
/// part that is linear, the tensions), then halves the step until the
/// residual falls.
pub(crate) fn hold(
    seg: &Segment,
    memory: &SensorMemory,
    target: &Target,
    start: (&State, &[f64; MAX_PATHS]),
    settings: &mechanics::EquilibriumSettings,
) -> Option<Held> {
    let n = seg.n_actuators();
    let pmax = seg.max_pressure();
    let mut problem = Hold {
        seg,
        memory,
        zero: [0.0; MAX_PATHS],
        full: [0.0; MAX_PATHS],
    };
    problem.full[..n].fill(pmax);
    // the unknowns: pinned components held at the target's values, the
    // free ones from the start; tensions in [0, 1], absent actuators held
    let mut lower = SVector::<f64, UNKNOWNS>::zeros();
    let mut upper = SVector::<f64, UNKNOWNS>::zeros();
    let mut x = SVector::<f64, UNKNOWNS>::zeros();
    let t = target.state.to_vector();
    let s = start.0.to_vector();
    for c in 0..4 {
        if target.weights[c] > 0.0 {
            (lower[c], upper[c], x[c]) = (t[c], t[c], t[c]);
        } else if c == 2 {
            // lambda stays positive (the map is defined there)
            (lower[c], upper[c], x[c]) = (0.2, 2.0, s[c].clamp(0.2, 2.0));
        } else {
            (lower[c], upper[c], x[c]) = (f64::NEG_INFINITY, f64::INFINITY, s[c]);
        }
    }
    // the start's tensions: those the start's pressures give at the start
    // state, normalised
    let (q0, geometry, lo, hi) = problem.bounds_at(&x, false)?;
    let p0 = start.1.map(|u| u.clamp(0.0, 1.0) * pmax);
    let at = evaluate_at(seg, &q0, &geometry, &p0[..n], memory, Some(&lo.paths));
    for i in 0..n {
        upper[4 + i] = 1.0;
        let k = seg.actuator_path(i)?;
        let span = hi.paths[k].tension - lo.paths[k].tension;
        x[4 + i] = if span > 0.0 {
            ((at.paths[k].tension - lo.paths[k].tension) / span).clamp(0.0, 1.0)
        } else {
            start.1[i].clamp(0.0, 1.0)
        };
    }
    let report = search(&mut problem, &mut x, &lower, &upper);
    if !report.converged() {
        return None;
    }
    let (q, geometry, lo, hi) = problem.bounds_at(&x, false)?;
    let pressures = pressures_for(seg, memory, &q, &geometry, &x, &lo, &hi)?;
    let equilibrium = mechanics::solve(
        seg,
        &pressures[..n],
        memory,
        mechanics::Start::at(&q),
        settings,
    )
    .ok()?;
    Some(Held {
        pressures,
        equilibrium,
        report,
    })
}

/// The active-set Gauss-Newton search of [`hold`] from `x` (left at the
/// best point found) in the box `[lower, upper]`.
fn search(
    problem: &mut Hold,
    x: &mut SVector<f64, UNKNOWNS>,
    lower: &SVector<f64, UNKNOWNS>,
    upper: &SVector<f64, UNKNOWNS>,
) -> SolveReport {
    let mut report = SolveReport {
        status: SolveStatus::MaxIterations,
        iterations: 0,
        accepted_steps: 0,
        evaluations: 1,
        jacobian_evaluations: 1,
        initial_cost: f64::NAN,
        final_cost: f64::NAN,
        gradient_norm: f64::NAN,
        mu: 0.0,
        projected_start: false,
    };
    for i in 0..UNKNOWNS {
        let c = x[i].clamp(lower[i], upper[i]);
        report.projected_start |= c != x[i];
        x[i] = c;
    }
    let mut r = SVector::<f64, ROWS>::zeros();
    let mut j = SMatrix::<f64, ROWS, UNKNOWNS>::zeros();
    if !problem.evaluate(x, &mut r, Some(&mut j)) {
        report.status = SolveStatus::EvaluationFailed;
        return report;
    }
    let cost = |r: &SVector<f64, ROWS>| 0.5 * r.norm_squared();
    report.initial_cost = cost(&r);
    report.final_cost = report.initial_cost;
    let (mut rc, mut jc) = (r, j);
    let mut slow = 0;
    loop {
        let g = j.transpose() * r;
        let mut held = [false; UNKNOWNS];
        let mut projected = 0.0f64;
        for i in 0..UNKNOWNS {
            held[i] = lower[i] == upper[i]
                || (x[i] <= lower[i] && g[i] > 0.0)
                || (x[i] >= upper[i] && g[i] < 0.0);
            if !held[i] {
                projected = projected.max(libm::fabs(g[i]));
            }
        }
        report.gradient_norm = projected;
        if r.amax() <= TIGHT {
            report.status = SolveStatus::CostThreshold;
            return report;
        }
        if report.iterations >= MAX_ITERATIONS {
            report.status = ended(&r, SolveStatus::MaxIterations);
            return report;
        }
        report.iterations += 1;
        let Some(h) = active_set_step(&j, &r, x, lower, upper, &mut held) else {
            report.status = SolveStatus::Singular;
            return report;
        };
        let mut fraction = 1.0;
        let mut accepted = None;
        for _ in 0..MAX_HALVINGS {
            let mut trial = *x + h * fraction;
            for i in 0..UNKNOWNS {
                trial[i] = trial[i].clamp(lower[i], upper[i]);
            }
            report.evaluations += 1;
            report.jacobian_evaluations += 1;
            if problem.evaluate(&trial, &mut rc, Some(&mut jc)) && cost(&rc) < cost(&r) {
                accepted = Some(trial);
                break;
            }
            fraction *= 0.5;
        }
        let Some(next) = accepted else {
            report.status = ended(&r, SolveStatus::NoProgress);
            return report;
        };
        // Newton's steps near a solution cut the cost many times over; a
        // run of steps that do not even halve the residual is a crawl
        // along a kink or a valley, not a way to a solution
        slow = if cost(&rc) > 0.25 * cost(&r) {
            slow + 1
        } else {
            0
        };
        *x = next;
        (r, j) = (rc, jc);
        report.accepted_steps += 1;
        report.final_cost = cost(&r);
        if slow >= SLOW_STEPS {
            report.status = ended(&r, SolveStatus::NoProgress);
            return report;
        }
    }
}

/// How a search that cannot go on ended: converged where the residual is
/// already within [`HELD`] (steps no longer lower it at rounding's scale),
/// else `otherwise`.
fn ended(r: &SVector<f64, ROWS>, otherwise: SolveStatus) -> SolveStatus {
    if r.amax() <= HELD {
        SolveStatus::CostThreshold
    } else {
        otherwise
    }
}

/// The least-norm step `h` of the linearisation `r + J h = 0` over the
/// unknowns not `held`, stopped on each bound it meets (that unknown is
/// then held and the rest of the step taken without it, from the
/// linearised residual there). `None` when the normal matrix cannot be
/// factorised.
fn active_set_step(
    j: &SMatrix<f64, ROWS, UNKNOWNS>,
    r: &SVector<f64, ROWS>,
    x: &SVector<f64, UNKNOWNS>,
    lower: &SVector<f64, UNKNOWNS>,
    upper: &SVector<f64, UNKNOWNS>,
    held: &mut [bool; UNKNOWNS],
) -> Option<SVector<f64, UNKNOWNS>> {
    let mut h = SVector::<f64, UNKNOWNS>::zeros();
    let mut rest = *r;
    for _ in 0..=UNKNOWNS {
        let mut jf = *j;
        for (i, &hd) in held.iter().enumerate() {
            if hd {
                jf.column_mut(i).fill(0.0);
            }
        }
        // d = -J_F^T (J_F J_F^T + delta I)^-1 rest: the least-norm step,
        // or (fewer free unknowns than rows) the least-squares one, with
        // a damping `delta` at rounding's scale
        let mut m = jf * jf.transpose();
        let delta = 1e-14 * m.trace().max(f64::MIN_POSITIVE);
        for a in 0..ROWS {
            m[(a, a)] += delta;
        }
        let y = m.cholesky()?.solve(&rest);
        let d = -(jf.transpose() * y);
        if !d.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut fraction = 1.0;
        let mut block = None;
        for i in 0..UNKNOWNS {
            if held[i] {
                continue;
            }
            let at = x[i] + h[i];
            let reach = if d[i] < 0.0 && at + d[i] < lower[i] {
                (lower[i] - at) / d[i]
            } else if d[i] > 0.0 && at + d[i] > upper[i] {
                (upper[i] - at) / d[i]
            } else {
                continue;
            };
            if reach < fraction {
                fraction = reach.max(0.0);
                block = Some(i);
            }
        }
        h += d * fraction;
        rest += jf * d * fraction;
        let Some(i) = block else {
            break;
        };
        held[i] = true;
        h[i] = if d[i] < 0.0 { lower[i] } else { upper[i] } - x[i];
    }
    Some(h)
}

/// Per actuator, the pressure whose path tension at the state `q` is
/// `T_k^0 + t_k (T_k^max - T_k^0)`: a Newton iteration on `T_k(l_k, P)`
/// (monotone in `P`) from the interpolation between the threshold
/// pressure and the limit, kept inside a bracket that bisection narrows
/// where a Newton step would leave it.
fn pressures_for(
    seg: &Segment,
    memory: &SensorMemory,
    q: &State,
    geometry: &Geometry,
    x: &SVector<f64, UNKNOWNS>,
    lo: &Evaluation,
    hi: &Evaluation,
) -> Option<[f64; MAX_PATHS]> {
    let n = seg.n_actuators();
    let pmax = seg.max_pressure();
    let mut wanted = [0.0; MAX_PATHS];
    let mut bracket = [(0.0, pmax); MAX_PATHS];
    let mut p = [0.0; MAX_PATHS];
    let mut open = 0u8;
    for i in 0..n {
        let k = seg.actuator_path(i)?;
        let (t0, t1) = (lo.paths[k].tension, hi.paths[k].tension);
        let ti = x[4 + i];
        wanted[i] = t0 + ti * (t1 - t0);
        p[i] = if ti <= 0.0 {
            0.0
        } else if ti >= 1.0 {
            pmax
        } else {
            // the tension is flat below the threshold pressure (where the
            // actuator starts to pull: the split there is the one at zero
            // pressure) and near linear above it
            open |= 1 << i;
            let th = mechanics::threshold_pressure(seg, i, &lo.paths)
                .unwrap_or(0.0)
                .clamp(0.0, pmax);
            bracket[i].0 = th;
            th + ti * (pmax - th)
        };
    }
    let mut near = hi.paths;
    for _ in 0..60 {
        if open == 0 {
            return Some(p);
        }
        let ev = evaluate_at(seg, q, geometry, &p[..n], memory, Some(&near));
        near = ev.paths;
        for i in 0..n {
            if open & (1 << i) == 0 {
                continue;
            }
            let k = seg.actuator_path(i)?;
            let (tension, slope) = (ev.paths[k].tension, ev.paths[k].dt_dp);
            let miss = tension - wanted[i];
            if libm::fabs(miss) <= 1e-13 * (1.0 + libm::fabs(wanted[i])) {
                open &= !(1 << i);
                continue;
            }
            if miss > 0.0 {
                bracket[i].1 = p[i];
            } else {
                bracket[i].0 = p[i];
            }
            let (a, b) = bracket[i];
            let newton = if slope > 0.0 {
                p[i] - miss / slope
            } else {
                f64::NAN
            };
            p[i] = if newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            if b - a <= 1e-12 * pmax {
                open &= !(1 << i);
            }
        }
    }
    (open == 0).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::body::Body;
    use crate::path::Path;
    use crate::segment::{PAPER_MAX_PRESSURE, STANDARD_GRAVITY};
    use crate::sensor::Sensor;
    use crate::Features;
    use core::f64::consts::PI;

    /// The twisting skin of seed 000 on Dragon Skin 10 (shared/spec/
    /// parameters.md), every feature on.
    fn twisting() -> Segment {
        let l = 0.1;
        skin([-PI / l, PI / l, -PI / l, PI / l], [PI, PI, 0.0, 0.0])
    }

    /// The parallel skin, the same host and laws.
    fn parallel() -> Segment {
        skin([0.0; 4], [0.0, PI / 2.0, PI, 1.5 * PI])
    }

    fn skin(beta0: [f64; 4], beta1: [f64; 4]) -> Segment {
        let l = 0.1;
        let paths: [Path; 4] = core::array::from_fn(|k| Path {
            beta0: beta0[k],
            beta1: beta1[k],
            radius: 0.015,
            interface_stiffness: Some([193.0, 111.0, 215.0, 180.0][k]),
            actuator: Some(Actuator {
                coefficients: [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4],
            }),
            sensor: Some(Sensor::PAPER),
        });
        let body = Body {
            length: l,
            ..Body::for_tests()
        };
        let mut features = Features::ALL;
        features.twist = true;
        Segment::new(body, &paths, features, STANDARD_GRAVITY, PAPER_MAX_PRESSURE)
            .expect("a valid segment")
    }

    /// The equilibrium condition's Jacobian in `(q, t)` against central
    /// differences, at states and tensions across the box.
    #[test]
    fn the_jacobian_is_the_residuals_derivative() {
        let seg = twisting();
        let memory = seg.initial_memory();
        let mut problem = Hold {
            seg: &seg,
            memory: &memory,
            zero: [0.0; MAX_PATHS],
            full: [0.0; MAX_PATHS],
        };
        problem.full[..4].fill(seg.max_pressure());
        for x0 in [
            [-0.035, -0.0005, 0.9431, 0.2022, 0.872, 0.942, 0.928, 1.0],
            [2.0, -1.0, 0.97, 0.05, 0.3, 0.6, 0.1, 0.8],
            [-6.0, 3.0, 0.95, -0.1, 0.9, 0.2, 0.5, 0.4],
        ] {
            let mut x = SVector::<f64, UNKNOWNS>::zeros();
            for (i, v) in x0.iter().enumerate() {
                x[i] = *v;
            }
            let mut r = SVector::<f64, ROWS>::zeros();
            let mut j = SMatrix::<f64, ROWS, UNKNOWNS>::zeros();
            assert!(problem.evaluate(&x, &mut r, Some(&mut j)));
            let scale = j.amax();
            for c in 0..8 {
                let h = 1e-6;
                let (mut a, mut b) = (x, x);
                a[c] += h;
                b[c] -= h;
                let (mut ra, mut rb) = (r, r);
                assert!(problem.evaluate(&a, &mut ra, None));
                assert!(problem.evaluate(&b, &mut rb, None));
                let fd = (ra - rb) / (2.0 * h);
                for row in 0..ROWS {
                    assert!(
                        (fd[row] - j[(row, c)]).abs() <= 1e-6 * scale,
                        "x {x0:?}: dR{row}/dx{c} = {} against {}",
                        j[(row, c)],
                        fd[row]
                    );
                }
            }
        }
    }

    fn solved(seg: &Segment, p: &[f64]) -> Equilibrium {
        mechanics::solve(
            seg,
            p,
            &seg.initial_memory(),
            mechanics::Start::STRAIGHT,
            &mechanics::EquilibriumSettings::default(),
        )
        .expect("an equilibrium")
    }

    fn hold_from_middle(seg: &Segment, target: &Target) -> Option<Held> {
        let half = [0.5; MAX_PATHS];
        let p = [0.5 * seg.max_pressure(); 4];
        let middle = solved(seg, &p).state;
        hold(
            seg,
            &seg.initial_memory(),
            target,
            (&middle, &half),
            &mechanics::EquilibriumSettings::default(),
        )
    }

    /// The equilibrium of pressures across the box, as a full target: held
    /// by pressures in the box whose equilibrium (solved afresh from the
    /// straight state) is the target's state. (They need not be the
    /// pressures that made it: below an actuator's threshold every pressure
    /// holds the same state, and on both skins some combinations of the
    /// four tensions leave the state as it is.)
    #[test]
    fn a_full_state_is_held_by_pressures_whose_equilibrium_it_is() {
        for seg in [parallel(), twisting()] {
            let pm = seg.max_pressure();
            for u in [
                [0.5, 0.6, 0.7, 0.8],
                [0.95, 0.4, 0.55, 0.45],
                [1.0, 0.0, 0.9, 0.6],
                [0.0, 0.0, 0.3, 0.0],
            ] {
                let eq = solved(&seg, &u.map(|v| v * pm));
                let held = hold_from_middle(&seg, &Target::state(eq.state))
                    .unwrap_or_else(|| panic!("{u:?}: not held"));
                assert!(held.report.converged(), "{:?}", held.report);
                assert!(held.pressures[..4].iter().all(|p| (0.0..=pm).contains(p)));
                let again = solved(&seg, &held.pressures[..4]).state.to_vector();
                let want = eq.state.to_vector();
                assert!(
                    (again - want).amax() <= 1e-9,
                    "{u:?}: {again} against {want}"
                );
            }
        }
    }

    /// A curvature target leaves the stretch and the twist free: the held
    /// state has the target's curvature, with pressures in the box.
    #[test]
    fn a_curvature_target_is_held_with_the_rest_free() {
        for seg in [parallel(), twisting()] {
            let pm = seg.max_pressure();
            let eq = solved(&seg, &[0.9 * pm, 0.2 * pm, 0.0, 0.7 * pm]);
            let target = Target::curvature(eq.state.kx, eq.state.ky);
            let held = hold_from_middle(&seg, &target).expect("held");
            let q = held.equilibrium.state;
            assert!((q.kx - eq.state.kx).abs() <= 1e-10 && (q.ky - eq.state.ky).abs() <= 1e-10);
            assert!(held.pressures[..4].iter().all(|p| (0.0..=pm).contains(p)));
        }
    }

    /// A state beyond what the pressure box reaches is not held (the
    /// controller then searches for the closest state).
    #[test]
    fn a_state_out_of_reach_is_not_held() {
        for seg in [parallel(), twisting()] {
            let pm = seg.max_pressure();
            let far = solved(&seg, &[pm, 0.0, 0.0, 0.0]).state;
            let beyond = State::new(3.0 * far.kx, 3.0 * far.ky, far.lambda, far.alpha_max);
            assert!(hold_from_middle(&seg, &Target::state(beyond)).is_none());
            let curved = Target::curvature(3.0 * far.kx, 3.0 * far.ky);
            assert!(hold_from_middle(&seg, &curved).is_none());
        }
    }
}

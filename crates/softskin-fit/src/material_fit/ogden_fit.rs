//! The Ogden fit: a grid search over the exponents with the moduli solved
//! linearly for each (the stress is linear in `mu_i` for fixed `alpha_i`),
//! then Gauss-Newton with a backtracking Armijo line search (argmin) on
//! all parameters, scaled by their start values, from the best few starts.
//!
//! Internally the moduli are in the classic convention,
//! `P = sum mu_i (l^(alpha_i - 1) - l^(b_i))` (`softskin_core::materials::
//! ogden`, with `b_i` of [`ogden_lateral`]); the caller converts.

use super::curve::Points;
use super::law::ogden_lateral;
use super::linear::Factored;
use super::report::SolverReport;
use super::FitSettings;
use argmin::core::{Error, Executor, Jacobian, Operator, State, TerminationReason};
use argmin::solver::gaussnewton::GaussNewtonLS;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::linesearch::BacktrackingLineSearch;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// The method's name in the [`SolverReport`].
pub(crate) const METHOD: &str = "Gauss-Newton with backtracking Armijo line search (argmin)";

/// Stress values (Pa) of the classic Ogden law `theta = [mu.., alpha..]`.
pub(crate) fn model(pts: &Points, n: usize, theta: &[f64]) -> Vec<f64> {
    (0..pts.len())
        .map(|k| {
            let l = pts.l[k];
            (0..n)
                .map(|i| {
                    let (mu, a) = (theta[i], theta[n + i]);
                    let (b, _) = ogden_lateral(pts.mode[k], a);
                    mu * (l.powf(a - 1.0) - l.powf(b))
                })
                .sum()
        })
        .collect()
}

/// Jacobian (`N x 2n`) of the weighted residuals `w (f - y)` in
/// `theta = [mu.., alpha..]` (Pa and dimensionless), exact:
/// `dP/dmu_i = l^(a-1) - l^b`, `dP/dalpha_i = mu_i ln(l) (l^(a-1) + c l^b)`
/// with `c = -db/da`.
pub(crate) fn jacobian(pts: &Points, n: usize, theta: &[f64]) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(pts.len(), 2 * n);
    for k in 0..pts.len() {
        let (l, w) = (pts.l[k], pts.w[k]);
        let ln = l.ln();
        for i in 0..n {
            let (mu, a) = (theta[i], theta[n + i]);
            let (b, c) = ogden_lateral(pts.mode[k], a);
            let (pa, pb) = (l.powf(a - 1.0), l.powf(b));
            j[(k, i)] = w * (pa - pb);
            j[(k, n + i)] = w * mu * ln * (pa + c * pb);
        }
    }
    j
}

/// Weighted cost `sum (w (f - y))^2` (dimensionless).
fn weighted_cost(pts: &Points, f: &[f64]) -> f64 {
    (0..pts.len())
        .map(|k| (pts.w[k] * (f[k] - pts.y[k])).powi(2))
        .sum()
}

/// The moduli of the best linear fit for fixed exponents, and its weighted
/// cost; `None` when the design is singular.
fn moduli_for(pts: &Points, alphas: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = alphas.len();
    let mut theta = vec![0.0; 2 * n];
    theta[n..].copy_from_slice(alphas);
    let j = jacobian(pts, n, &theta);
    let a = j.columns(0, n).into_owned();
    let fac = Factored::new(&a);
    if !fac.full_rank() {
        return None;
    }
    let b = DVector::from_iterator(pts.len(), (0..pts.len()).map(|k| pts.w[k] * pts.y[k]));
    let mu = fac.solve(&b);
    theta[..n].copy_from_slice(mu.as_slice());
    let cost = weighted_cost(pts, &model(pts, n, &theta));
    cost.is_finite().then_some((theta, cost))
}

/// Exponent sets tried as starts: all increasing `n`-subsets of a grid.
fn candidates(n: usize) -> Vec<Vec<f64>> {
    let grid: Vec<f64> = match n {
        1 => (-40..=40)
            .filter(|&k| k != 0)
            .map(|k| k as f64 * 0.25)
            .collect(),
        2 => vec![
            -8.0, -6.0, -4.0, -3.0, -2.0, -1.0, -0.5, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0,
            8.0, 10.0,
        ],
        _ => vec![-6.0, -4.0, -2.0, -1.0, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0],
    };
    let mut out = Vec::new();
    let mut idx: Vec<usize> = (0..n).collect();
    if n == 0 || n > grid.len() {
        return out;
    }
    loop {
        out.push(idx.iter().map(|&i| grid[i]).collect());
        // next combination
        let mut i = n;
        loop {
            if i == 0 {
                return out;
            }
            i -= 1;
            if idx[i] < grid.len() - n + i {
                idx[i] += 1;
                for k in i + 1..n {
                    idx[k] = idx[k - 1] + 1;
                }
                break;
            }
        }
    }
}

/// The argmin problem: residuals and Jacobian in scaled parameters
/// `p = theta / scale`, normalised by the start's residual norm so that
/// the line search's Armijo test (on `||r||`) works at any data scale.
struct Problem<'a> {
    pts: &'a Points,
    n: usize,
    scale: Vec<f64>,
    norm: f64,
}

impl Problem<'_> {
    fn theta(&self, p: &DVector<f64>) -> Vec<f64> {
        p.iter().zip(&self.scale).map(|(x, s)| x * s).collect()
    }
}

impl Operator for Problem<'_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;

    fn apply(&self, p: &DVector<f64>) -> Result<DVector<f64>, Error> {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(Error::msg("non-finite parameters (diverged)"));
        }
        let theta = self.theta(p);
        let f = model(self.pts, self.n, &theta);
        // a non-finite stress (an overflowing power) is a very bad point:
        // the line search backs off from it
        Ok(DVector::from_iterator(
            self.pts.len(),
            (0..self.pts.len()).map(|k| {
                let r = self.norm * self.pts.w[k] * (f[k] - self.pts.y[k]);
                if r.is_finite() {
                    r
                } else {
                    1e100
                }
            }),
        ))
    }
}

impl Jacobian for Problem<'_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;

    fn jacobian(&self, p: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        let theta = self.theta(p);
        let mut j = jacobian(self.pts, self.n, &theta);
        for (c, s) in self.scale.iter().enumerate() {
            j.column_mut(c).scale_mut(s * self.norm);
        }
        if j.iter().any(|x| !x.is_finite()) {
            return Err(Error::msg("non-finite Jacobian"));
        }
        Ok(j)
    }
}

/// One Gauss-Newton run from `start` (classic `theta`).
struct Run {
    theta: Vec<f64>,
    report: SolverReport,
}

fn run(pts: &Points, n: usize, start: &[f64], settings: &FitSettings) -> Run {
    let scale: Vec<f64> = start
        .iter()
        .enumerate()
        .map(|(j, &x)| {
            if x.abs() > 0.0 && x.is_finite() {
                x.abs()
            } else if j < n {
                1.0 / pts.w[0]
            } else {
                1.0
            }
        })
        .collect();
    let r0 = weighted_cost(pts, &model(pts, n, start)).sqrt();
    let problem = Problem {
        pts,
        n,
        scale: scale.clone(),
        norm: if r0 > 0.0 && r0.is_finite() {
            1.0 / r0
        } else {
            1.0
        },
    };
    let p0 = DVector::from_iterator(2 * n, start.iter().zip(&scale).map(|(x, s)| x / s));
    let outcome = ArmijoCondition::new(1e-4)
        .and_then(|c| BacktrackingLineSearch::new(c).rho(0.5))
        .and_then(|ls| GaussNewtonLS::new(ls).with_tolerance(settings.cost_tolerance))
        .and_then(|solver| {
            Executor::new(problem, solver)
                .configure(|s| s.param(p0.clone()).max_iters(settings.max_iters))
                .run()
        });
    let (p, status, solver_done, iterations) = match outcome {
        Ok(res) => {
            let state = res.state();
            let p = state
                .get_best_param()
                .or_else(|| state.get_param())
                .cloned()
                .unwrap_or_else(|| p0.clone());
            let reason = state.get_termination_reason();
            let done = matches!(reason, Some(TerminationReason::SolverConverged));
            let status = reason
                .map(|r| r.text().to_string())
                .unwrap_or_else(|| "not terminated".into());
            (p, status, done, state.get_iter())
        }
        Err(e) => (p0.clone(), format!("solver error: {e}"), false, 0),
    };
    let theta: Vec<f64> = p.iter().zip(&scale).map(|(x, s)| x * s).collect();
    let f = model(pts, n, &theta);
    let cost = weighted_cost(pts, &f);
    // the Gauss-Newton step that remains, in scaled parameters
    let mut js = jacobian(pts, n, &theta);
    for (c, s) in scale.iter().enumerate() {
        js.column_mut(c).scale_mut(*s);
    }
    let r = DVector::from_iterator(
        pts.len(),
        (0..pts.len()).map(|k| pts.w[k] * (f[k] - pts.y[k])),
    );
    let fac = Factored::new(&js);
    let final_step = if fac.full_rank() && cost.is_finite() {
        fac.solve(&r).amax()
    } else {
        f64::INFINITY
    };
    let converged = solver_done && final_step <= settings.step_tolerance;
    Run {
        theta,
        report: SolverReport {
            method: METHOD,
            status,
            converged,
            iterations,
            cost,
            final_step,
            starts: 1,
        },
    }
}

/// The terms of `theta = [mu.., alpha..]` in increasing `alpha` (the law
/// does not depend on their order; this makes the result unique).
fn sorted(theta: &[f64], n: usize) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| theta[n + a].total_cmp(&theta[n + b]));
    let mut out: Vec<f64> = idx.iter().map(|&i| theta[i]).collect();
    out.extend(idx.iter().map(|&i| theta[n + i]));
    out
}

/// The fitted classic parameters (terms in increasing `alpha`) `[mu.., alpha..]` and the report of the
/// run kept (the converged run of lowest cost, else the lowest cost).
pub(crate) fn fit(pts: &Points, n: usize, settings: &FitSettings) -> (Vec<f64>, SolverReport) {
    let mut starts: Vec<(Vec<f64>, f64)> = candidates(n)
        .par_iter()
        .filter_map(|a| moduli_for(pts, a))
        .collect();
    let mu0 = |t: &[f64]| (0..n).map(|i| 0.5 * t[i] * t[n + i]).sum::<f64>();
    if starts.iter().any(|(t, _)| mu0(t) > 0.0) {
        starts.retain(|(t, _)| mu0(t) > 0.0);
    }
    starts.sort_by(|a, b| a.1.total_cmp(&b.1));
    starts.truncate(settings.ogden_starts.max(1));
    if starts.is_empty() {
        // every exponent set was singular: start from a neo-Hookean-like set
        let mut t = vec![1.0 / pts.w[0]; n];
        t.extend((0..n).map(|i| 2.0 + i as f64));
        starts.push((t, f64::INFINITY));
    }
    let tried = starts.len();
    let runs: Vec<Run> = starts
        .par_iter()
        .map(|(t, _)| run(pts, n, t, settings))
        .collect();
    let best = runs.into_iter().min_by(|a, b| {
        (!a.report.converged, a.report.cost)
            .partial_cmp(&(!b.report.converged, b.report.cost))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    match best {
        Some(mut r) => {
            r.report.starts = tried;
            (sorted(&r.theta, n), r.report)
        }
        None => (
            vec![f64::NAN; 2 * n],
            SolverReport {
                method: METHOD,
                status: "no start".into(),
                converged: false,
                iterations: 0,
                cost: f64::NAN,
                final_step: f64::NAN,
                starts: 0,
            },
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softskin_core::materials::{Hyperelastic, Mode, Ogden, OgdenConvention};

    #[test]
    fn model_and_jacobian_match_the_core_law_and_finite_differences() {
        let modes = [Mode::Uniaxial, Mode::Equibiaxial, Mode::Planar];
        let pts = Points {
            mode: modes.iter().cycle().take(9).copied().collect(),
            l: vec![0.7, 0.9, 1.1, 1.4, 1.8, 2.2, 2.6, 3.0, 1.3],
            y: vec![0.0; 9],
            w: vec![1.0; 9],
            sigma_given: false,
        };
        let theta = [2e4, -3e3, 2.5, -1.5];
        let core = Ogden::new(&theta[..2], &theta[2..], OgdenConvention::Classic).unwrap();
        let f = model(&pts, 2, &theta);
        for (k, fk) in f.iter().enumerate() {
            let p = core.nominal_stress(pts.mode[k], pts.l[k]).unwrap();
            assert!((fk - p).abs() <= 1e-9 * (1.0 + p.abs()));
        }
        let j = jacobian(&pts, 2, &theta);
        for c in 0..4 {
            let h = 1e-6 * theta[c].abs();
            let (mut tp, mut tm) = (theta, theta);
            tp[c] += h;
            tm[c] -= h;
            let (fp, fm) = (model(&pts, 2, &tp), model(&pts, 2, &tm));
            for k in 0..9 {
                let fd = (fp[k] - fm[k]) / (2.0 * h);
                assert!((j[(k, c)] - fd).abs() <= 1e-6 * (1.0 + fd.abs()), "{k} {c}");
            }
        }
    }

    #[test]
    fn candidate_sets_are_increasing_subsets() {
        assert_eq!(candidates(1).len(), 80);
        assert_eq!(candidates(2).len(), 18 * 17 / 2);
        assert_eq!(candidates(3).len(), 165);
        assert!(candidates(4)
            .iter()
            .all(|c| c.windows(2).all(|w| w[0] < w[1])));
    }
}

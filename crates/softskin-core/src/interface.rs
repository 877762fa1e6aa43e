//! The skin-structure interface: a linear spring in series with a path's
//! components (seed 000 eqs. 6-7 and 14; spec section 4).

/// How a path's length `l_k` splits between interface spring and components.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Split {
    /// Component (actuator and/or sensor) length `l_x` (m).
    pub component_length: f64,
    /// Path tension `T = F_a + F_s` at `l_x` (N).
    pub tension: f64,
    /// `dT/dl_x` of the components (N/m).
    pub stiffness: f64,
    /// `dl_x/dl_k` (-): how the component length follows the path length.
    pub dlx_dlk: f64,
    /// `dT/dl_k` (N/m): the series stiffness seen by the body.
    pub dt_dlk: f64,
    /// Iterations of the scalar root finder.
    pub iterations: u32,
    /// False when the root finder did not reach its tolerance.
    pub converged: bool,
}

/// Solves `l_k - l_x = T(l_x) / k_int` (eqs. 7, 14) for the component length,
/// given a non-decreasing tension law `tension(l) -> (T, dT/dl)`, started
/// from `guess` of the component length where one is known (e.g. the last
/// solve's, moved along `dl_x/dl_k`; a guess outside the bracket is
/// ignored).
///
/// With `k_int = None` (interface feature off) `l_x = l_k`. The root is
/// unique when `T` is non-decreasing, and it is the largest `l_x <= l_k`
/// (the physical one). Safeguarded Newton inside the bracket
/// `[l_k - T(l_k)/k, l_k]`, on which `h(l_x) = l_k - l_x - T(l_x)/k` changes sign.
pub fn split<F: Fn(f64) -> (f64, f64)>(
    path_length: f64,
    k_int: Option<f64>,
    tension: F,
    guess: Option<f64>,
) -> Split {
    split_with(path_length, k_int, &tension, guess, true)
}

/// [`split`] whose last first-order step ([`newton_done`]) is taken
/// without checking that the law is smooth over it: one evaluation of the
/// law fewer, for a caller that checks the result against the law's kinks
/// itself (and splits again with [`split`] near one, as
/// [`crate::resultant::evaluate`] does).
pub(crate) fn split_trusting<F: Fn(f64) -> (f64, f64)>(
    path_length: f64,
    k_int: Option<f64>,
    tension: F,
    guess: Option<f64>,
) -> Split {
    split_with(path_length, k_int, &tension, guess, false)
}

fn split_with<F: Fn(f64) -> (f64, f64)>(
    path_length: f64,
    k_int: Option<f64>,
    tension: &F,
    guess: Option<f64>,
    check: bool,
) -> Split {
    let tol = 1e-15 * path_length.abs().max(1e-3);
    // Fast path: from a close guess, at most two Newton steps; accepted only
    // when the last step is below rounding (the root is unique, as h is
    // strictly decreasing), else the safeguarded iteration below runs.
    if let (Some(k), Some(g)) = (k_int, guess) {
        if g > 0.0 && g <= path_length {
            let mut x = g;
            for it in 1..=2u32 {
                let (t, dt) = tension(x);
                let step = (path_length - x - t / k) / (1.0 + dt / k);
                if let Some(done) =
                    newton_done(tension, check, x, t, dt, k, step, tol, path_length, it)
                {
                    return done;
                }
                x += step;
                if !(x > 0.0 && x <= path_length) {
                    break;
                }
            }
        }
    }
    let (t_k, dt_k) = tension(path_length);
    let k = match k_int {
        Some(k) if t_k > 0.0 => k,
        _ => {
            return Split {
                component_length: path_length,
                tension: t_k,
                stiffness: dt_k,
                dlx_dlk: 1.0,
                dt_dlk: dt_k,
                iterations: 0,
                converged: true,
            }
        }
    };
    let h = |x: f64, t: f64| path_length - x - t / k;
    let mut hi = path_length; // h(hi) = -T(l_k)/k < 0
    let mut lo = path_length - t_k / k; // h(lo) = (T(l_k) - T(lo))/k >= 0
                                        // First iterate: the guess, else the Newton step from l_k (inside the
                                        // bracket, as dT >= 0).
    let mut x = match guess {
        Some(g) if g > lo && g < hi => g,
        _ => path_length - t_k / (k + dt_k.max(0.0)),
    };
    let mut h_prev = f64::INFINITY;
    for it in 1..=60u32 {
        let (t, dt) = tension(x);
        let hx = h(x, t);
        if hx > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let step = hx / (1.0 + dt / k);
        let mut next = x + step;
        if next >= lo && next <= hi {
            if let Some(done) = newton_done(tension, check, x, t, dt, k, step, tol, path_length, it)
            {
                return done;
            }
        }
        // Bisect when Newton leaves the bracket or stalls (at a kink of the
        // law, where an actuator starts to pull, Newton can cycle).
        if !(next >= lo && next <= hi) || hx.abs() > 0.5 * h_prev {
            next = 0.5 * (lo + hi);
        }
        h_prev = hx.abs();
        if (next - x).abs() <= tol || hi - lo <= tol || hx == 0.0 {
            // the last step is below rounding: report x with its own (t, dt)
            return finish(x, t, dt, k, it, true);
        }
        x = next;
    }
    let (t, dt) = tension(x);
    finish(x, t, dt, k, 60, false)
}

/// The end of a Newton iteration on `h(l_x) = l_k - l_x - T(l_x)/k` at
/// `x` (with `T(x) = t`, `T'(x) = dt`) whose next step is `step`: a step
/// below rounding (`tol`) reports `x`; a step under `1e-8 l_k` where the
/// components pull is taken, with `T` moved to first order, since
/// Newton's error after it, ~ |T''| step^2 / (2 (k + T')), is below the
/// rounding of `l_k` for these laws (~1e-18 m); the pair still satisfies
/// eq. 14 exactly. That holds only where the law is smooth over the step:
/// where its slope at `x + step` differs from `dt` (an actuator starting
/// or ceasing to pull within the step, eq. 10's kink), the first-order
/// move would report one side's stiffness at a length on the other, and
/// the iteration goes on (checked only with `check`). `None`: iterate on.
#[allow(clippy::too_many_arguments)]
#[inline]
fn newton_done<F: Fn(f64) -> (f64, f64)>(
    tension: &F,
    check: bool,
    x: f64,
    t: f64,
    dt: f64,
    k: f64,
    step: f64,
    tol: f64,
    path_length: f64,
    iterations: u32,
) -> Option<Split> {
    if step.abs() <= tol {
        Some(finish(x, t, dt, k, iterations, true))
    } else if step.abs() <= 1e-8 * path_length && t > 0.0 {
        let smooth = !check || {
            let (_, dt_next) = tension(x + step);
            (dt_next - dt).abs() <= SMOOTH_SLOPE * (1.0 + dt.abs())
        };
        smooth.then(|| finish(x + step, t + dt * step, dt, k, iterations, true))
    } else {
        None
    }
}

/// Largest relative change of the law's slope over a first-order step
/// for which the law counts as smooth over it (a smooth law's slope moves
/// by `T'' step`, some 1e-9 relative; a kink moves it by the actuator's
/// whole stiffness).
const SMOOTH_SLOPE: f64 = 1e-6;

fn finish(x: f64, t: f64, dt: f64, k: f64, iterations: u32, converged: bool) -> Split {
    let dlx = 1.0 / (1.0 + dt / k);
    Split {
        component_length: x,
        tension: t,
        stiffness: dt,
        dlx_dlk: dlx,
        dt_dlk: dt * dlx,
        iterations,
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_law_has_closed_form() {
        // T = c (l - l0): l_k - x = c (x - l0) / k  ->  x = (k l_k + c l0) / (k + c)
        let (c, l0, k, lk) = (1500.0, 0.09, 900.0, 0.1);
        let s = split(
            lk,
            Some(k),
            |l: f64| {
                if l > l0 {
                    (c * (l - l0), c)
                } else {
                    (0.0, 0.0)
                }
            },
            None,
        );
        let x = (k * lk + c * l0) / (k + c);
        assert!(s.converged);
        assert!((s.component_length - x).abs() < 1e-15);
        assert!((s.dt_dlk - c * k / (c + k)).abs() < 1e-9);
    }

    #[test]
    fn slack_and_no_interface() {
        let s = split(0.1, Some(1000.0), |_| (0.0, 0.0), None);
        assert_eq!(s.component_length, 0.1);
        let s = split(0.1, None, |l| (l * 10.0, 10.0), None);
        assert_eq!(s.component_length, 0.1);
        assert_eq!(s.tension, 1.0);
    }

    #[test]
    fn nonlinear_law_root_is_exact() {
        let law = |l: f64| {
            let e = (l - 0.08).max(0.0);
            (3e5 * e * e, 6e5 * e)
        };
        let s = split(0.1, Some(400.0), law, None);
        let r = 0.1 - s.component_length - s.tension / 400.0;
        assert!(s.converged && r.abs() < 1e-15, "{r}");
    }
}

//! The posterior of a solved tick: the estimate the caller gets and what
//! the next tick carries (spec section 7).

use super::faults::{Consistency, Health, SensorStatus};
use super::prior;
use super::tick::{equilibrium_jacobian, unpack, FULL};
use super::{norm, Estimate, EstimatorSettings, Last, Readings, Screened, Solved};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{covariance_analysis, covariance_analysis_from};
use crate::state::State;
use nalgebra::{Matrix4, SMatrix, Vector4};

/// The estimate of a screened tick, with the tick's [`Last`] written over
/// `slot` (the last tick's, read first, and kept in place: it is some
/// kilobytes, moved twice a tick before): the state and
/// the pressures with their covariances (a pinned component's zero), the
/// model error with its spread (the posterior of `z = (e, p / P_max)`
/// through `dz/dx`), the pressure sensitivity `dq*/dp` and the model's own
/// prediction (both through the equilibrium's Jacobian at the estimate),
/// what the sensors alone pin down (their information and its
/// eigen-analysis), and per sensor the residual, the standardised
/// residual, the weight, the modelled length and the status. The memory is
/// the caller's to fill in when it commits the tick.
#[allow(clippy::too_many_arguments)]
pub(super) fn assemble(
    seg: &Segment,
    free: &[bool; FULL],
    settings: &EstimatorSettings,
    health: &Health,
    readings: &Readings,
    solved: &Solved,
    screened: &Screened,
    consistency: Consistency,
    slot: &mut Option<Last>,
) -> Estimate {
    let n = readings.n;
    let na = seg.n_actuators();
    let pmax = seg.max_pressure();
    let Screened {
        covariance: cov,
        z,
        used,
    } = screened;
    let lin = &solved.lin;
    let x = solved.x;
    let (state, p_est) = unpack(&x, na, pmax);
    let mut covariance = cov.fixed_view::<4, 4>(0, 0).into_owned();
    let mut pressures = [0.0; MAX_PATHS];
    let mut pressure_std = [0.0; MAX_PATHS];
    for i in 0..na {
        pressures[i] = p_est[i];
        pressure_std[i] = libm::sqrt(cov[(4 + i, 4 + i)].max(0.0)) * pmax;
    }
    for (a, &free_a) in free.iter().enumerate().take(4) {
        if !free_a {
            covariance.row_mut(a).fill(0.0);
            covariance.column_mut(a).fill(0.0);
        }
    }
    let t = &lin.dz_dx;
    let z_cov = prior::congruence(t, cov);
    let z_cov = 0.5 * (z_cov + z_cov.transpose());
    let ieq = equilibrium_jacobian(lin);
    let e = Vector4::new(lin.z[0], lin.z[1], lin.z[2], lin.z[3]);
    let lu = ieq.lu();
    let mut sensitivity = SMatrix::<f64, 4, MAX_PATHS>::zeros();
    for i in 0..na {
        let col = -t.fixed_view::<4, 1>(0, 4 + i).into_owned();
        if let Some(s) = lu.solve(&col) {
            sensitivity.set_column(i, &s);
        }
    }
    if !crate::math::all_finite(&sensitivity) {
        sensitivity = SMatrix::zeros();
    }
    let predicted = lu
        .solve(&e)
        .map(|d| State::from_vector(&(state.to_vector() - d)))
        .filter(|q| q.is_finite());
    let mut model_error_std = Vector4::zeros();
    for a in 0..4 {
        model_error_std[a] = libm::sqrt(z_cov[(a, a)].max(0.0));
    }

    // The sensors' information about the state (at the estimated
    // pressures), and what they leave open.
    let sigma = settings.sensor_noise;
    let mut data = Matrix4::zeros();
    for (j, row) in lin.dl_dx.iter().enumerate().take(n) {
        if used[j] {
            let a = Vector4::new(row[0], row[1], row[2], row[3]) / sigma;
            data += a * a.transpose() * solved.weights[j];
        }
    }
    let mut n_free = 0;
    for (a, &free_a) in free.iter().enumerate().take(4) {
        if free_a {
            n_free += 1;
        } else {
            data.row_mut(a).fill(0.0);
            data.column_mut(a).fill(0.0);
        }
    }
    // (from the last tick's eigenvectors: the information moves little
    // between ticks, and the rotations then take a sweep or two)
    let analysed = match slot {
        Some(l) => covariance_analysis_from(&data, settings.rank_tolerance, &l.data_eigenvectors),
        None => covariance_analysis(&data, settings.rank_tolerance),
    };
    let (data_rank, data_eigenvalues, data_eigenvectors) = match analysed {
        Some(a) => (a.rank.min(n_free), a.eigenvalues, a.eigenvectors),
        None => (0, Vector4::zeros(), Matrix4::identity()),
    };

    let mut residuals = [f64::NAN; MAX_PATHS];
    let mut standardised = [f64::NAN; MAX_PATHS];
    let mut weights = [0.0; MAX_PATHS];
    let mut modelled = [0.0; MAX_PATHS];
    let mut status = [SensorStatus::Used; MAX_PATHS];
    let mut flagged = 0u8;
    for j in 0..n {
        let k = seg.sensor_path(j).unwrap_or(0);
        modelled[j] = lin.ev.paths[k].component_length;
        if !readings.valid[j] && !readings.repeated[j] {
            status[j] = SensorStatus::Missing;
            continue;
        }
        residuals[j] = readings.lengths[j] - modelled[j];
        standardised[j] = z[j];
        if used[j] {
            weights[j] = solved.weights[j];
        } else if readings.repeated[j] && health.faulty & (1 << j) == 0 {
            // a stale sample, not flagged
            status[j] = SensorStatus::Missing;
        } else {
            status[j] = if health.stuck & (1 << j) != 0 {
                SensorStatus::Stuck
            } else {
                SensorStatus::Faulty
            };
            flagged |= 1 << j;
        }
    }
    let pressure_step = match slot {
        Some(l) => norm((0..na).map(|i| x[4 + i] - l.x[4 + i])),
        None => 0.0,
    };
    *slot = Some(Last {
        lin: solved.lin,
        pressure_step,
        state,
        covariance,
        x,
        z: lin.z,
        z_covariance: z_cov,
        sensitivity,
        data_eigenvectors,
    });
    Estimate {
        state,
        covariance,
        pressures,
        pressure_std,
        model_error: e,
        model_error_std,
        data_information: data,
        data_rank,
        data_eigenvalues,
        data_eigenvectors,
        residuals,
        standardised,
        weights,
        modelled_lengths: modelled,
        status,
        flagged,
        n_sensors: n,
        consistency,
        predicted,
        report: solved.report,
        exact_model_probability: 0.0,
        exact_model_misfit: f64::NAN,
        memory: SensorMemory::ZERO,
    }
}

//! Seed 000 eq. 20 (spec section 8) on marker arrays in which a marker not
//! seen in a sample has a non-finite coordinate (a [`Dataset`]'s
//! convention, and NaN in Python's arrays): one sample's mean distance over
//! its visible markers, and a prediction's score over a dataset.
//!
//! The aggregation over samples is the workspace's one, that of
//! [`TrackingError`]: each sample's mean distance over its visible
//! markers, then the mean over the samples, over `l_max`. (Pooling all
//! visible marker pairs instead weighs a sample by its marker count; the
//! two differ whenever the count changes between samples.)

use crate::dataset::Dataset;
use crate::predict::{selected, Prediction};
use nalgebra::Point3;
#[cfg(doc)]
use softskin_core::kinematics::mean_distance;
use softskin_core::kinematics::TrackingError;

/// Whether a tracked marker was seen: all its coordinates finite.
pub fn visible(p: &[f64; 3]) -> bool {
    p.iter().all(|x| x.is_finite())
}

/// One sample's numerator of eq. 20 over `N_p` (m): the mean distance
/// between `model[i]` and `tracked[i]` over the markers `i` that are
/// [`visible`] in `tracked` (`N_p` of them; pairs up to the shorter
/// slice): [`mean_distance`] of
/// the visible pairs, summed in the same order without collecting them (no
/// allocation). `None` when no marker is visible. NaN when a model point of
/// a visible marker is not finite (the model has no answer there;
/// [`TrackingError::add_distance`] leaves such a sample out).
pub fn visible_mean_distance(model: &[[f64; 3]], tracked: &[[f64; 3]]) -> Option<f64> {
    let (sum, n) = model
        .iter()
        .zip(tracked)
        .filter(|(_, p)| visible(p))
        .fold((0.0, 0usize), |(sum, n), (q, p)| {
            (sum + (Point3::from(*q) - Point3::from(*p)).norm(), n + 1)
        });
    (n > 0).then(|| sum / n as f64)
}

/// Eq. 20's accumulator over the samples of `data` where `mask` is true
/// (all when `None`): each sample's [`visible_mean_distance`] between the
/// predicted markers and the tracked ones. Samples without a visible
/// marker are not counted.
pub fn prediction_tracking(
    pred: &Prediction,
    data: &Dataset,
    mask: Option<&[bool]>,
) -> TrackingError {
    let mut acc = TrackingError::default();
    for (i, s) in data.samples.iter().enumerate() {
        if !selected(mask, i) {
            continue;
        }
        if let Some(d) = pred
            .markers
            .get(i)
            .and_then(|q| visible_mean_distance(q, &s.markers))
        {
            acc.add_distance(d);
        }
    }
    acc
}

/// The error metric of eq. 20 of `pred` over the samples of `data` where
/// `mask` is true ([`prediction_tracking`]), with `l_max` (m):
/// dimensionless, multiply by 100 for %. `None` without a visible tracked
/// marker or with `l_max <= 0` (or NaN).
pub fn tracking_error(
    pred: &Prediction,
    data: &Dataset,
    mask: Option<&[bool]>,
    l_max: f64,
) -> Option<f64> {
    prediction_tracking(pred, data, mask).error(l_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Noise, Sample};

    const NAN: f64 = f64::NAN;

    /// Two samples: the first with four markers seen, each 1 mm off; the
    /// second with one marker seen, 10 mm off (the rest not seen). Per
    /// sample then over samples: (1 + 10) / 2 = 5.5 mm; pooling the five
    /// pairs would give (4 + 10) / 5 = 2.8 mm.
    fn changing_visibility() -> (Prediction, Dataset) {
        let model = vec![[0.0, 0.0, 0.1]; 4];
        let seen = |dx: f64| [dx, 0.0, 0.1];
        let samples = vec![
            Sample {
                time_ns: 0,
                pressures: vec![0.0],
                sensors: vec![],
                markers: vec![seen(1e-3); 4],
            },
            Sample {
                time_ns: 1,
                pressures: vec![0.0],
                sensors: vec![],
                markers: vec![seen(10e-3), [NAN; 3], [NAN, 0.0, 0.1], [0.0, 0.0, NAN]],
            },
        ];
        let refs = vec![[0.01, 0.0], [0.0, 0.01], [-0.01, 0.0], [0.0, -0.01]];
        let noise = Noise {
            marker: 1e-4,
            sensor: 1e-4,
        };
        let data = match Dataset::new(refs, samples, noise) {
            Ok(d) => d,
            Err(e) => panic!("dataset: {e}"),
        };
        let pred = Prediction {
            states: vec![],
            markers: vec![model.clone(), model],
            sensors: vec![vec![], vec![]],
        };
        (pred, data)
    }

    #[test]
    fn per_sample_mean_then_mean_over_samples_not_pooled() {
        let (pred, data) = changing_visibility();
        let l_max = 0.05;
        let acc = prediction_tracking(&pred, &data, None);
        assert_eq!(acc.samples(), 2);
        // the core accumulator fed the same samples by hand
        let mut core = TrackingError::default();
        let model = [Point3::new(0.0, 0.0, 0.1); 4];
        core.add(&model, &[Point3::new(1e-3, 0.0, 0.1); 4]);
        core.add(&model[..1], &[Point3::new(10e-3, 0.0, 0.1)]);
        let fit = tracking_error(&pred, &data, None, l_max);
        assert_eq!(fit, core.error(l_max));
        let fit = fit.unwrap_or(NAN);
        assert!((fit - 5.5e-3 / l_max).abs() < 1e-15, "{fit}");
        // and not the pooled figure over all visible pairs
        let pooled = (4.0 * 1e-3 + 10e-3) / 5.0 / l_max;
        assert!((fit - pooled).abs() > 0.01, "{fit} vs pooled {pooled}");
    }

    /// Exactly [`mean_distance`] of the visible pairs, compacted.
    #[test]
    fn the_visible_pairs_mean_is_the_cores_mean_distance() {
        use softskin_core::kinematics::mean_distance;
        let model: Vec<[f64; 3]> = (0..7)
            .map(|i| [0.1 * i as f64, 0.2, -0.03 * i as f64])
            .collect();
        let mut tracked: Vec<[f64; 3]> = model
            .iter()
            .enumerate()
            .map(|(i, p)| {
                [
                    p[0] + 1e-3 * i as f64,
                    p[1] - 3e-4,
                    p[2] + 7e-4 * (i * i) as f64,
                ]
            })
            .collect();
        tracked[1] = [NAN; 3];
        tracked[4][2] = f64::INFINITY;
        let keep = [0, 2, 3, 5, 6];
        let m: Vec<Point3<f64>> = keep.iter().map(|&i| Point3::from(model[i])).collect();
        let t: Vec<Point3<f64>> = keep.iter().map(|&i| Point3::from(tracked[i])).collect();
        assert_eq!(
            visible_mean_distance(&model, &tracked),
            mean_distance(&m, &t)
        );
        assert!(visible_mean_distance(&model, &tracked).is_some_and(|d| d > 1e-3));
    }

    #[test]
    fn mask_and_empty_samples() {
        let (pred, data) = changing_visibility();
        let only_second = [false, true];
        let e = tracking_error(&pred, &data, Some(&only_second), 0.01).unwrap_or(NAN);
        assert!((e - 1.0).abs() < 1e-12, "{e}");
        assert_eq!(
            tracking_error(&pred, &data, Some(&[false, false]), 0.01),
            None
        );
        assert_eq!(tracking_error(&pred, &data, None, 0.0), None);
        // no marker visible: no value, and not counted
        assert_eq!(visible_mean_distance(&[[0.0; 3]], &[[NAN; 3]]), None);
        // a model point without an answer where the marker is seen: NaN
        let d = visible_mean_distance(&[[NAN, 0.0, 0.0]], &[[0.0; 3]]);
        assert!(d.is_some_and(f64::is_nan));
        let mut acc = TrackingError::default();
        acc.add_distance(d.unwrap_or(0.0));
        assert_eq!(acc.samples(), 0);
    }
}

//! Sensor faults as hypotheses of the diagnose loop (issue 15): a sensor
//! whose readings are not the length the model predicts for it, for a
//! reason of the sensor's own, not of the skin's mechanics.
//!
//! | kind | reading `y` of a sensor whose modelled length is `l` | fitted | counted as |
//! |---|---|---|---|
//! | [`FaultKind::Offset`] | `y = l + b` | `b` (m) | 1 parameter |
//! | [`FaultKind::Gain`] | `y = L0 + (1 + g) (l - L0)`, `L0` the sensor's `initial_length` (its unstretched length: a strain sensor's scale error) | `g` (-) | 1 parameter |
//! | [`FaultKind::Stuck`] | `y = l` before sample `t0`, `y = c` from it on (a reading that froze; `t0 = 0`: a sensor that always reads `c`) | `t0`, `c` (m) | 2 parameters |
//!
//! A dead sensor (no finite reading) needs no hypothesis: its rows carry
//! nothing; the diagnosis names it ([`dead_sensors`]).
//!
//! Each fault's parameters enter the model linearly or by a scan, so they
//! are fitted in closed form on the samples a calibration fits (least
//! squares on the whitened sensor rows, given the model's prediction) and
//! then applied to every sample ([`FittedFault::apply`]): a calibration
//! with faults fits the model's parameters with the faulty readings
//! explained (variable projection), and the held-out samples are predicted
//! with the training samples' fault.

use crate::dataset::Dataset;
use crate::predict::Prediction;
use crate::subject::Subject;

/// What is wrong with a sensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// A constant offset of the reading.
    Offset,
    /// A scale error of the reading's stretch.
    Gain,
    /// The reading froze at some sample.
    Stuck,
}

impl FaultKind {
    /// Every kind, in the table's order.
    pub const ALL: [FaultKind; 3] = [FaultKind::Offset, FaultKind::Gain, FaultKind::Stuck];

    /// Its name in reports (`offset`, `gain`, `stuck`).
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::Offset => "offset",
            FaultKind::Gain => "gain",
            FaultKind::Stuck => "stuck",
        }
    }

    /// Parameters it fits (the score's penalty counts them).
    pub fn n_params(&self) -> usize {
        match self {
            FaultKind::Stuck => 2,
            _ => 1,
        }
    }
}

/// A fault hypothesis: sensor `sensor` (0-based, in path order) has fault
/// `kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct SensorFault {
    /// The sensor (0-based).
    pub sensor: usize,
    /// The fault.
    pub kind: FaultKind,
}

/// Largest plausible offset (m): beyond it the "offset" is not a sensor's
/// calibration error (a few per cent of a sensor's length) but a model
/// that misses something common to the skin.
pub const MAX_OFFSET: f64 = 0.005;
/// Plausible gain errors `g`: a strain sensor reading its stretch within
/// +-25 % (a larger "gain", or one shared by most sensors, is a model that
/// is wrong, not a sensor).
pub const GAIN_RANGE: [f64; 2] = [-0.25, 0.25];
/// Largest mean square (in sensor sigmas squared) of the faulty sensor's
/// residuals once its fault is fitted: a fault that does not explain its
/// own sensor's readings to within about twice the noise is not the
/// sensor's (the model misses something the sensor sees).
pub const MAX_FAULT_MISFIT: f64 = 4.0;

impl SensorFault {
    /// The name diagnose gives it: `sensor 2 offset` (the sensor 1-based,
    /// as the reports number sensors).
    pub fn name(&self) -> String {
        format!("sensor {} {}", self.sensor + 1, self.kind.name())
    }

    /// The fault named `name` ([`SensorFault::name`]'s form), if it is one.
    pub fn parse(name: &str) -> Option<SensorFault> {
        let mut w = name.split_whitespace();
        if w.next()? != "sensor" {
            return None;
        }
        let k: usize = w.next()?.parse().ok()?;
        let kind = match w.next()? {
            "offset" => FaultKind::Offset,
            "gain" => FaultKind::Gain,
            "stuck" => FaultKind::Stuck,
            _ => return None,
        };
        (w.next().is_none() && k >= 1).then_some(SensorFault {
            sensor: k - 1,
            kind,
        })
    }

    /// The fault fitted to `data` on the samples where `mask` is true (all
    /// when `None`), given the model's prediction `pred` and the model
    /// file (for `L0`). `None` where the sensor has too few finite
    /// readings there to fit it (two; three for a stuck one).
    pub fn fit<S: Subject>(
        &self,
        model: &S,
        pred: &Prediction,
        data: &Dataset,
        mask: Option<&[bool]>,
    ) -> Option<FittedFault> {
        let k = self.sensor;
        let rows: Vec<(usize, f64, f64)> = data
            .samples
            .iter()
            .enumerate()
            .filter(|(i, _)| mask.is_none_or(|m| m.get(*i).copied().unwrap_or(false)))
            .filter_map(|(i, s)| {
                let y = *s.sensors.get(k)?;
                let l = *pred.sensors.get(i)?.get(k)?;
                (y.is_finite() && l.is_finite()).then_some((i, l, y))
            })
            .collect();
        let n = rows.len();
        let sigma = data.noise.sensor;
        let l0 = model.sensor_rest_length(k)?;
        let mut ff = match self.kind {
            FaultKind::Offset => {
                if n < 2 {
                    return None;
                }
                let b = rows.iter().map(|(_, l, y)| y - l).sum::<f64>() / n as f64;
                FittedFault {
                    fault: *self,
                    value: b,
                    std: sigma / (n as f64).sqrt(),
                    from_sample: 0,
                    rest_length: l0,
                    misfit: 0.0,
                }
            }
            FaultKind::Gain => {
                let sdd: f64 = rows.iter().map(|(_, l, _)| (l - l0) * (l - l0)).sum();
                if n < 2 || sdd.is_nan() || sdd <= 0.0 {
                    return None;
                }
                let sdy: f64 = rows.iter().map(|(_, l, y)| (l - l0) * (y - l0)).sum();
                FittedFault {
                    fault: *self,
                    value: sdy / sdd - 1.0,
                    std: sigma / sdd.sqrt(),
                    from_sample: 0,
                    rest_length: l0,
                    misfit: 0.0,
                }
            }
            FaultKind::Stuck => {
                if n < 3 {
                    return None;
                }
                // cost(t) = sum_{before t} (l - y)^2 + sum_{from t} (y - mean)^2,
                // over t at each fitted sample (prefix sums, in time order)
                let mut before = 0.0;
                let (mut sum_y, mut sum_y2) = (0.0, 0.0);
                for (_, _, y) in &rows {
                    sum_y += y;
                    sum_y2 += y * y;
                }
                let mut best = (f64::INFINITY, 0usize, 0.0);
                for (j, (_, l, y)) in rows.iter().enumerate() {
                    let m = (n - j) as f64;
                    let mean = sum_y / m;
                    let cost = before + (sum_y2 - sum_y * mean).max(0.0);
                    if cost < best.0 {
                        best = (cost, j, mean);
                    }
                    before += (l - y) * (l - y);
                    sum_y -= y;
                    sum_y2 -= y * y;
                    // (the frozen part has at least two readings)
                    if n - j <= 2 {
                        break;
                    }
                }
                let (_, j, c) = best;
                FittedFault {
                    fault: *self,
                    value: c,
                    std: sigma / ((n - j) as f64).sqrt(),
                    from_sample: rows[j].0,
                    rest_length: l0,
                    misfit: 0.0,
                }
            }
        };
        let chi2: f64 = rows
            .iter()
            .map(|&(i, l, y)| ((ff.reading(i, l) - y) / sigma).powi(2))
            .sum();
        ff.misfit = chi2 / n as f64;
        Some(ff)
    }
}

/// A fault with its fitted values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FittedFault {
    /// The hypothesis.
    pub fault: SensorFault,
    /// The offset `b` (m), the gain error `g` (-) or the frozen reading `c`
    /// (m).
    pub value: f64,
    /// Its standard deviation (same units), from the sensor noise.
    pub std: f64,
    /// A stuck sensor: the first sample (index in the dataset) of the frozen
    /// reading; 0 otherwise.
    pub from_sample: usize,
    /// `L0`, the sensor's unstretched length (m), for the gain.
    pub rest_length: f64,
    /// The faulty sensor's mean square residual once the fault is fitted,
    /// in sensor sigmas squared (about 1 when the fault explains it).
    pub misfit: f64,
}

impl FittedFault {
    /// The reading it makes of modelled length `l` at sample `i` (m).
    pub fn reading(&self, i: usize, l: f64) -> f64 {
        match self.fault.kind {
            FaultKind::Offset => l + self.value,
            FaultKind::Gain => self.rest_length + (1.0 + self.value) * (l - self.rest_length),
            FaultKind::Stuck if i >= self.from_sample => self.value,
            FaultKind::Stuck => l,
        }
    }

    /// `pred` with the faulty sensor's modelled lengths replaced by the
    /// readings the fault makes of them, on every sample.
    pub fn apply(&self, pred: &mut Prediction) {
        let k = self.fault.sensor;
        for (i, s) in pred.sensors.iter_mut().enumerate() {
            if let Some(l) = s.get_mut(k) {
                *l = self.reading(i, *l);
            }
        }
    }

    /// Why the fit is not a plausible sensor fault, if it is not (an
    /// offset beyond [`MAX_OFFSET`], a gain outside [`GAIN_RANGE`], a
    /// sensor the fault leaves misfit beyond [`MAX_FAULT_MISFIT`]).
    pub fn implausible(&self) -> Option<String> {
        let v = self.value;
        if self.misfit > MAX_FAULT_MISFIT {
            return Some(format!(
                "{} leaves its sensor misfit at {:.1} sigma RMS",
                self.fault.name(),
                self.misfit.sqrt()
            ));
        }
        match self.fault.kind {
            FaultKind::Offset if v.abs() > MAX_OFFSET => Some(format!(
                "{} = {:.2} mm, beyond +-{:.0} mm",
                self.fault.name(),
                v * 1e3,
                MAX_OFFSET * 1e3
            )),
            FaultKind::Gain if !(GAIN_RANGE[0]..=GAIN_RANGE[1]).contains(&v) => Some(format!(
                "{} = {:+.1} %, outside [{:+.0}, {:+.0}] %",
                self.fault.name(),
                v * 100.0,
                GAIN_RANGE[0] * 100.0,
                GAIN_RANGE[1] * 100.0
            )),
            _ => None,
        }
    }

    /// The fault in words: `sensor 2 reads 1.00 +- 0.01 mm long (offset)`.
    pub fn describe(&self) -> String {
        let s = self.fault.sensor + 1;
        match self.fault.kind {
            FaultKind::Offset => format!(
                "sensor {s} reads {:.2} +- {:.2} mm {} (offset)",
                self.value.abs() * 1e3,
                self.std * 1e3,
                if self.value >= 0.0 { "long" } else { "short" }
            ),
            FaultKind::Gain => format!(
                "sensor {s} reads its stretch {:+.1} +- {:.1} % (gain)",
                self.value * 100.0,
                self.std * 100.0
            ),
            FaultKind::Stuck => format!(
                "sensor {s} is stuck at {:.2} mm from sample {} on",
                self.value * 1e3,
                self.from_sample
            ),
        }
    }

    /// As a fitted parameter of a report (name `sensors[k].offset`,
    /// `.gain` or `.stuck_reading`, 0-based like the model file's paths).
    pub fn as_fitted(&self) -> crate::calibrate::Fitted {
        let (suffix, units) = match self.fault.kind {
            FaultKind::Offset => ("offset", "m"),
            FaultKind::Gain => ("gain", "-"),
            FaultKind::Stuck => ("stuck_reading", "m"),
        };
        crate::calibrate::Fitted {
            name: format!("sensors[{}].{suffix}", self.fault.sensor),
            units: units.into(),
            start: 0.0,
            value: self.value,
            std: self.std,
            at_bound: self.implausible().is_some(),
        }
    }
}

/// Fits each fault of `faults` on `mask` and applies them all to `pred`
/// (in order); the fitted faults. A fault that cannot be fitted (too few
/// readings) is left out.
pub fn fit_and_apply<S: Subject>(
    faults: &[SensorFault],
    model: &S,
    pred: &mut Prediction,
    data: &Dataset,
    mask: Option<&[bool]>,
) -> Vec<FittedFault> {
    let mut out = Vec::with_capacity(faults.len());
    for f in faults {
        if let Some(ff) = f.fit(model, pred, data, mask) {
            ff.apply(pred);
            out.push(ff);
        }
    }
    out
}

/// The sensors (0-based) with no finite reading in `data`: dead, or not
/// logged.
pub fn dead_sensors(data: &Dataset) -> Vec<usize> {
    (0..data.n_sensors())
        .filter(|&k| {
            data.samples
                .iter()
                .all(|s| !s.sensors.get(k).is_some_and(|v| v.is_finite()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Noise, Sample};
    use softskin_model::ModelFile;

    /// A dataset of one sensor (of the parallel preset's four) whose
    /// modelled lengths are `l` and readings `y`, and the prediction.
    fn one_sensor(l: &[f64], y: &[f64]) -> (ModelFile, Prediction, Dataset) {
        let model = softskin_model::load("parallel-dragonskin10").unwrap();
        let samples = y
            .iter()
            .enumerate()
            .map(|(i, &v)| Sample {
                time_ns: i as u64,
                pressures: vec![0.0; 4],
                sensors: vec![v, 0.1, 0.1, 0.1],
                markers: vec![],
            })
            .collect();
        let data = Dataset::new(vec![], samples, Noise::default()).unwrap();
        let pred = Prediction {
            states: vec![],
            markers: vec![vec![]; l.len()],
            sensors: l.iter().map(|&v| vec![v, 0.1, 0.1, 0.1]).collect(),
        };
        (model, pred, data)
    }

    fn lengths() -> Vec<f64> {
        (0..20).map(|i| 0.11 + 0.001 * (i as f64).sin()).collect()
    }

    #[test]
    fn each_fault_is_fitted_exactly_from_readings_it_made() {
        let l = lengths();
        let l0 = softskin_model::load("parallel-dragonskin10").unwrap().paths[0]
            .sensor
            .as_ref()
            .unwrap()
            .initial_length;
        let cases = [
            (FaultKind::Offset, 1e-3, 0usize),
            (FaultKind::Gain, 0.05, 0),
            (FaultKind::Stuck, 0.1105, 7),
        ];
        for (kind, value, from) in cases {
            let truth = FittedFault {
                fault: SensorFault { sensor: 0, kind },
                value,
                std: 0.0,
                from_sample: from,
                rest_length: l0,
                misfit: 0.0,
            };
            let y: Vec<f64> = l
                .iter()
                .enumerate()
                .map(|(i, &v)| truth.reading(i, v))
                .collect();
            let (m, mut pred, data) = one_sensor(&l, &y);
            let f = truth.fault.fit(&m, &pred, &data, None).unwrap();
            assert!((f.value - value).abs() < 1e-12, "{kind:?}: {f:?}");
            assert_eq!(f.from_sample, from, "{kind:?}");
            assert!(f.misfit < 1e-12 && f.implausible().is_none(), "{f:?}");
            f.apply(&mut pred);
            for (i, s) in pred.sensors.iter().enumerate() {
                assert!((s[0] - y[i]).abs() < 1e-12, "{kind:?} {i}");
                assert_eq!(s[1], 0.1, "the other sensors stay");
            }
        }
    }

    #[test]
    fn a_fault_that_does_not_explain_its_sensor_or_is_too_large_is_implausible() {
        let l = lengths();
        // readings that an offset cannot explain: noise of 5 sigma
        let y: Vec<f64> = l
            .iter()
            .enumerate()
            .map(|(i, &v)| v + if i % 2 == 0 { 5e-4 } else { -5e-4 })
            .collect();
        let offset_of = |y: &[f64]| {
            let (m, pred, data) = one_sensor(&l, y);
            let fault = SensorFault {
                sensor: 0,
                kind: FaultKind::Offset,
            };
            fault.fit(&m, &pred, &data, None).unwrap()
        };
        let f = offset_of(&y);
        assert!(
            f.implausible().is_some_and(|w| w.contains("misfit")),
            "{f:?}"
        );
        // an offset of 6 mm: beyond MAX_OFFSET
        let y: Vec<f64> = l.iter().map(|v| v + 6e-3).collect();
        let f = offset_of(&y);
        assert!(
            f.implausible().is_some_and(|w| w.contains("beyond")),
            "{f:?}"
        );
    }

    #[test]
    fn names_round_trip() {
        for sensor in 0..8 {
            for kind in FaultKind::ALL {
                let f = SensorFault { sensor, kind };
                assert_eq!(SensorFault::parse(&f.name()), Some(f));
            }
        }
        for bad in [
            "sensor 0 offset",
            "sensor x gain",
            "sensor 1 wobble",
            "G",
            "sensor 1 gain x",
        ] {
            assert_eq!(SensorFault::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_sensor_with_no_reading_is_dead() {
        let l = lengths();
        let y = vec![f64::NAN; l.len()];
        let (m, pred, data) = one_sensor(&l, &y);
        assert_eq!(dead_sensors(&data), [0]);
        for kind in FaultKind::ALL {
            assert!(SensorFault { sensor: 0, kind }
                .fit(&m, &pred, &data, None)
                .is_none());
        }
    }
}

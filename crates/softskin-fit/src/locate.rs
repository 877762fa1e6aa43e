//! Where a prediction disagrees with the data, in readable parts: the
//! top cap's error split along the bending direction, across it, along the
//! axis, and as a twist about the axis; by actuator and pressure band; and
//! per sensor.
//!
//! The words state a pattern only where it stands out of the markers'
//! noise (issue 15): under noise alone each part's RMS is about
//! `sigma_m / sqrt(k)` (`sigma_m` the marker noise per coordinate, `k` the
//! markers seen), and `n` samples' mean square is `chi2_n / n` of that; a
//! part is named only when its mean square exceeds the noise's by the
//! one-sided 99.99 % point (`1 + 3.72 sqrt(2 / n)`, the normal
//! approximation; four parts are tested).
//! A trend over the pressure bands, or an actuator with the largest error,
//! is stated only when the difference exceeds three standard errors of the
//! groups' means.

use crate::dataset::Dataset;
use crate::predict::Prediction;
use crate::tracking::{visible, visible_mean_distance};
use softskin_core::kinematics::TrackingError;

/// RMS of an error component over samples.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Components {
    /// Top-cap centre error along the bending direction (m, RMS).
    pub along: f64,
    /// Top-cap centre error across the bending direction, in the cap's
    /// plane (m, RMS).
    pub across: f64,
    /// Top-cap centre error along the cap's normal, the segment's axis at
    /// the top (m, RMS).
    pub axial: f64,
    /// Rotation error of the cap about its normal (rad, RMS).
    pub twist: f64,
    /// The twist as a distance at the markers' mean radius (m, RMS).
    pub twist_at_rim: f64,
}

/// The error of one group of samples.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupError {
    /// The group: an actuator's number (1-based), `rest`, or a pressure
    /// band `low` / `mid` / `high` (thirds of `P_max`).
    pub group: String,
    /// Mean tracked-point distance (m).
    pub mean_distance: f64,
    /// Samples in it.
    pub samples: usize,
    /// Standard error of `mean_distance` (m).
    #[serde(default)]
    pub standard_error: f64,
}

/// Where the disagreement sits.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Location {
    /// Mean tracked-point distance over all samples considered (m).
    pub mean_distance: f64,
    /// The top cap's error in parts.
    pub components: Components,
    /// Per active actuator (and `rest`).
    pub per_actuator: Vec<GroupError>,
    /// Per pressure band of the active actuator.
    pub per_band: Vec<GroupError>,
    /// RMS residual per sensor (m).
    pub sensor_rms: Vec<f64>,
    /// The same in words.
    pub summary: String,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[derive(Default)]
struct Acc {
    sum: f64,
    sq: f64,
    n: usize,
}
impl Acc {
    fn add(&mut self, x: f64) {
        self.sum += x;
        self.sq += x * x;
        self.n += 1;
    }
    /// The standard error of the mean of the values added.
    fn standard_error(&self) -> f64 {
        if self.n < 2 {
            return f64::INFINITY;
        }
        let n = self.n as f64;
        let var = ((self.sq - self.sum * self.sum / n) / (n - 1.0)).max(0.0);
        (var / n).sqrt()
    }
    fn rms(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum / self.n as f64).sqrt()
        }
    }
    fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }
}

/// Where `pred` disagrees with `data` over the samples where `mask` is
/// true (all when `None`); `max_pressure` (Pa) sets the pressure bands.
pub fn locate(
    pred: &Prediction,
    data: &Dataset,
    mask: Option<&[bool]>,
    max_pressure: f64,
) -> Location {
    let use_sample = |i: usize| mask.is_none_or(|m| m.get(i).copied().unwrap_or(false));
    let (mut along, mut across, mut axial, mut twist, mut rim) = (
        Acc::default(),
        Acc::default(),
        Acc::default(),
        Acc::default(),
        Acc::default(),
    );
    // eq. 20's mean over samples of the per-sample distance
    let mut total = TrackingError::default();
    let n_act = data.n_actuators();
    let mut per_act: Vec<Acc> = (0..=n_act).map(|_| Acc::default()).collect();
    let mut per_band: Vec<Acc> = (0..3).map(|_| Acc::default()).collect();
    let mut sensors: Vec<Acc> = (0..data.n_sensors()).map(|_| Acc::default()).collect();
    let mut rest_centre: Option<[f64; 3]> = None;
    // markers seen per scored sample, for the noise level of the parts
    let mut seen_markers = Acc::default();
    // coordinates of noise in the "across" part per sample (1 bent, 2 when
    // barely bent and the whole planar error counts as across)
    let mut across_dof = 0.0;
    for (i, s) in data.samples.iter().enumerate() {
        let seen: Vec<usize> = (0..s.markers.len())
            .filter(|&m| visible(&s.markers[m]))
            .collect();
        // the sample's eq. 20 distance (m), the one rule of `tracking`;
        // `None` when no marker is seen
        let sample_distance = pred
            .markers
            .get(i)
            .and_then(|q| visible_mean_distance(q, &s.markers));
        if let Some(dist) = sample_distance {
            let k = seen.len() as f64;
            let mut centre = [0.0; 3];
            let mut err = [0.0; 3];
            for &m in &seen {
                let d = sub(pred.markers[i][m], s.markers[m]);
                for c in 0..3 {
                    centre[c] += s.markers[m][c] / k;
                    err[c] += d[c] / k;
                }
            }
            let rest = *rest_centre.get_or_insert(centre);
            if use_sample(i) {
                total.add_distance(dist);
                seen_markers.add(k);
                let g = data.active_actuator(i);
                per_act[g.unwrap_or(n_act)].add(dist);
                if let Some(a) = g {
                    let f = s.pressures[a] / max_pressure;
                    let b = if f < 1.0 / 3.0 {
                        0
                    } else if f < 2.0 / 3.0 {
                        1
                    } else {
                        2
                    };
                    per_band[b].add(dist);
                }
                // the cap's normal by Newell's method over the seen markers
                let mut n = [0.0, 0.0, 0.0];
                if seen.len() >= 3 {
                    for w in 0..seen.len() {
                        let a = sub(s.markers[seen[w]], centre);
                        let b = sub(s.markers[seen[(w + 1) % seen.len()]], centre);
                        let c = cross(a, b);
                        for x in 0..3 {
                            n[x] += c[x];
                        }
                    }
                }
                let nn = norm(n);
                let n = if nn > 0.0 {
                    scale(n, 1.0 / nn)
                } else {
                    [0.0, 0.0, 1.0]
                };
                axial.add(dot(err, n).powi(2));
                let planar = sub(err, scale(n, dot(err, n)));
                let disp = sub(centre, rest);
                let u = sub(disp, scale(n, dot(disp, n)));
                if norm(u) > 1e-4 {
                    let u = scale(u, 1.0 / norm(u));
                    along.add(dot(planar, u).powi(2));
                    across.add(dot(planar, cross(n, u)).powi(2));
                    across_dof += 1.0;
                } else {
                    // barely bent: no bending direction, the error is "across"
                    across.add(dot(planar, planar));
                    across_dof += 2.0;
                }
                if seen.len() >= 3 {
                    let (mut tw, mut r) = (0.0, 0.0);
                    for &m in &seen {
                        let rho = sub(s.markers[m], centre);
                        let rr = dot(rho, rho);
                        if rr > 0.0 {
                            let d = sub(sub(pred.markers[i][m], s.markers[m]), err);
                            tw += dot(d, cross(n, rho)) / rr;
                            r += rr.sqrt();
                        }
                    }
                    let (tw, r) = (tw / k, r / k);
                    twist.add(tw * tw);
                    rim.add((tw * r).powi(2));
                }
            }
        }
        if use_sample(i) {
            for (k, &l) in s.sensors.iter().enumerate() {
                if l.is_finite() {
                    if let Some(q) = pred.sensors[i].get(k) {
                        sensors[k].add((q - l).powi(2));
                    }
                }
            }
        }
    }
    let components = Components {
        along: along.rms(),
        across: across.rms(),
        axial: axial.rms(),
        twist: twist.rms(),
        twist_at_rim: rim.rms(),
    };
    let per_actuator: Vec<GroupError> = per_act
        .iter()
        .enumerate()
        .filter(|(_, a)| a.n > 0)
        .map(|(k, a)| GroupError {
            group: if k == n_act {
                "rest".into()
            } else {
                (k + 1).to_string()
            },
            mean_distance: a.mean(),
            samples: a.n,
            standard_error: a.standard_error(),
        })
        .collect();
    let per_band: Vec<GroupError> = per_band
        .iter()
        .zip(["low", "mid", "high"])
        .filter(|(a, _)| a.n > 0)
        .map(|(a, name)| GroupError {
            group: name.into(),
            mean_distance: a.mean(),
            samples: a.n,
            standard_error: a.standard_error(),
        })
        .collect();
    let sensor_rms: Vec<f64> = sensors.iter().map(Acc::rms).collect();
    // Each part's RMS under the marker noise alone, times the factor its
    // mean square must pass to be named (one-sided 99.99 % of chi2_n / n,
    // normal approximation: four parts are tested, the largest named).
    let k = seen_markers.mean().max(1.0);
    let noise = data.noise.marker / k.sqrt();
    let limit = |acc: &Acc, dof_per_sample: f64| {
        let n = acc.n.max(1) as f64;
        noise * (dof_per_sample * (1.0 + 3.72 * (2.0 / (n * dof_per_sample)).sqrt())).sqrt()
    };
    let across_per = if across.n > 0 {
        across_dof / across.n as f64
    } else {
        1.0
    };
    let limits = [
        limit(&along, 1.0),
        limit(&across, across_per),
        limit(&axial, 1.0),
        limit(&rim, 1.0),
    ];
    let mean_distance = total.mean_distance().unwrap_or(0.0);
    let summary = words(
        mean_distance,
        &components,
        &per_actuator,
        &per_band,
        &sensor_rms,
        &limits,
    );
    Location {
        mean_distance,
        components,
        per_actuator,
        per_band,
        sensor_rms,
        summary,
    }
}

fn mm(x: f64) -> String {
    format!("{:.2} mm", x * 1e3)
}

fn words(
    mean: f64,
    c: &Components,
    act: &[GroupError],
    band: &[GroupError],
    sensors: &[f64],
    limits: &[f64; 4],
) -> String {
    let parts = [
        ("along the bending direction", c.along, limits[0]),
        ("across the bending direction", c.across, limits[1]),
        ("along the axis", c.axial, limits[2]),
        ("in twist about the axis", c.twist_at_rim, limits[3]),
    ];
    // the part furthest above its noise limit, if any is above
    let (name, v, lim) = parts.iter().fold(("", -1.0, 1.0), |a, &(n, v, l)| {
        if v / l > a.1 / a.2 {
            (n, v, l)
        } else {
            a
        }
    });
    let total = parts.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt();
    let mut s = format!("mean tracked-point error {}", mm(mean));
    if v > lim {
        s.push_str(&format!(
            "; it concentrates {name} (RMS {} of {} over the parts",
            mm(v),
            mm(total)
        ));
        if name.starts_with("in twist") {
            s.push_str(&format!(", {:.2} deg", c.twist.to_degrees()));
        }
        s.push(')');
    } else {
        s.push_str(&format!(
            "; no part stands out of the marker noise (the largest, {name}, RMS {} within the {} the noise allows)",
            mm(v),
            mm(lim)
        ));
    }
    let apart = |a: &GroupError, b: &GroupError| {
        (a.mean_distance - b.mean_distance).abs()
            > 3.0 * (a.standard_error.powi(2) + b.standard_error.powi(2)).sqrt()
    };
    if band.len() >= 2 {
        let (first, last) = (&band[0], &band[band.len() - 1]);
        let (lo, hi) = (first.mean_distance, last.mean_distance);
        let trend = if hi > 1.5 * lo && apart(first, last) {
            "grows with pressure"
        } else if lo > 1.5 * hi && apart(first, last) {
            "falls with pressure"
        } else {
            "is even over the pressure range (within its noise)"
        };
        let list: Vec<String> = band
            .iter()
            .map(|b| format!("{} {}", b.group, mm(b.mean_distance)))
            .collect();
        s.push_str(&format!("; it {trend} ({})", list.join(", ")));
    }
    let active: Vec<&GroupError> = act.iter().filter(|a| a.group != "rest").collect();
    if let Some(worst) = active
        .iter()
        .max_by(|a, b| a.mean_distance.total_cmp(&b.mean_distance))
    {
        // stated only when it stands out of the next largest
        let next = active
            .iter()
            .filter(|a| a.group != worst.group)
            .max_by(|a, b| a.mean_distance.total_cmp(&b.mean_distance));
        if next.is_none_or(|n| apart(worst, n)) {
            s.push_str(&format!(
                "; largest with actuator {} ({})",
                worst.group,
                mm(worst.mean_distance)
            ));
        }
    }
    if !sensors.is_empty() {
        let rms = (sensors.iter().map(|x| x * x).sum::<f64>() / sensors.len() as f64).sqrt();
        s.push_str(&format!("; sensor residual RMS {}", mm(rms)));
    }
    s
}

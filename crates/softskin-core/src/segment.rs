//! A segment: host body, skin paths (1 to 8) and model features, with the
//! quantities that do not depend on the state precomputed (fixed capacity,
//! no heap, cheap to copy).

use crate::body::{finite, positive, Body, Stiffness};
use crate::error::{InputError, InputProblem};
use crate::features::Features;
use crate::host::section_rule;
use crate::materials::Material;
use crate::path::Path;
use crate::quadrature::{gauss_legendre, NODES};
use crate::sensor::OgdenForm;
use crate::sensor::SensorMemory;

/// Largest number of paths a segment may carry.
pub const MAX_PATHS: usize = 8;

/// Default gravity in frame 1 (m/s^2): the segment stands upright.
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// The paper's pressure limit, 25 psi (Pa).
pub const PAPER_MAX_PRESSURE: f64 = 172_375.0;

/// A pressure vector that does not fit a segment's actuators
/// ([`Segment::check_pressure_limits`]). Indices are 0-based.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum PressureLimitError {
    /// The vector's length is not the number of actuators.
    #[error("expected {expected} pressures (one per actuator), got {got}")]
    Count {
        /// Number of actuators.
        expected: usize,
        /// Number of pressures given.
        got: usize,
    },
    /// A pressure (Pa) below 0, above the limit `P_max`, or not a number.
    #[error(
        "actuator index {actuator} (path index {path}): pressure {value} Pa is outside [0, {limit}] Pa"
    )]
    OutOfRange {
        /// Index of the actuator (its entry in the pressure vector).
        actuator: usize,
        /// Index of the path that carries it.
        path: usize,
        /// The pressure given (Pa).
        value: f64,
        /// The segment's limit `P_max` (Pa).
        limit: f64,
    },
}

/// What a path contributes per newton of tension, and its quadrature data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PathCache {
    /// `d g / d T_k`: the state-map image (eq. 17) of a unit pull
    /// `F = -t_k` at arm `a_k` (spec section 5).
    pub per_tension: [f64; 4],
    /// `rho(s_i)` at the quadrature nodes (m), by component: `rho[c][i]`
    /// (struct of arrays, so that the node loops vectorise).
    pub rho: [[f64; NODES]; 2],
    /// `d rho / ds (s_i)` at the quadrature nodes (-), by component.
    pub drho: [[f64; NODES]; 2],
    /// True when `drho` is not zero everywhere (a helical path).
    pub helical: bool,
    /// Index of this path's actuator among the segment's actuators.
    pub actuator_index: Option<usize>,
    /// The path's sensor law with its terms merged (default without a sensor).
    pub sensor_form: OgdenForm,
}

const EMPTY_CACHE: PathCache = PathCache {
    per_tension: [0.0; 4],
    rho: [[0.0; NODES]; 2],
    drho: [[0.0; NODES]; 2],
    helical: false,
    actuator_index: None,
    sensor_form: OgdenForm::NONE,
};

/// A segment: the body, its skin paths and the switched-on features.
///
/// Build one with [`Segment::new`]; every value is checked, and the
/// state-independent quantities (quadrature nodes, moment arms, stiffnesses)
/// are computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    body: Body,
    features: Features,
    gravity: [f64; 3],
    max_pressure: f64,
    paths: [Option<Path>; MAX_PATHS],
    n_paths: usize,
    n_actuators: usize,
    n_sensors: usize,
    stiffness: Stiffness,
    nodes: [f64; NODES],
    weights: [f64; NODES],
    /// The distributed weight's rule on `[0, l_cyl]` ([`crate::gravity`]).
    weight_rule: [[f64; 2]; crate::gravity::WEIGHT_NODES],
    cache: [PathCache; MAX_PATHS],
    host_law: Material,
    section_rule: [[f64; 2]; NODES],
}

impl Segment {
    /// A segment from its parts. `gravity` is in frame 1 (m/s^2) and
    /// `max_pressure` (Pa) the actuators' limit `P_max`.
    ///
    /// Every value is checked, once: [`Body::validate`], 1 to 8 paths each
    /// passing [`Path::validate`] (its actuator's and sensor's checks
    /// included), gravity finite, `max_pressure > 0`. The error names the
    /// field as the model file does ([`InputError::Invalid`]:
    /// `paths[2].sensor.width: must be > 0, got 0`).
    pub fn new(
        body: Body,
        paths: &[Path],
        features: Features,
        gravity: [f64; 3],
        max_pressure: f64,
    ) -> Result<Self, InputError> {
        body.validate()?;
        if paths.is_empty() || paths.len() > MAX_PATHS {
            return Err(InputError::invalid(
                "paths",
                InputProblem::Count {
                    range: "1 to 8",
                    got: paths.len(),
                },
            ));
        }
        for (k, p) in paths.iter().enumerate() {
            p.validate().map_err(|e| e.at_path(k))?;
        }
        check_gravity(gravity)?;
        positive("limits.max_pressure", max_pressure)?;
        let mut stored = [None; MAX_PATHS];
        for (slot, p) in stored.iter_mut().zip(paths.iter()) {
            *slot = Some(*p);
        }
        let (x, w) = gauss_legendre::<NODES>();
        let half = 0.5 * body.length;
        let mut seg = Segment {
            body,
            features,
            gravity,
            max_pressure,
            paths: stored,
            n_paths: paths.len(),
            n_actuators: 0,
            n_sensors: 0,
            stiffness: body.stiffness(),
            nodes: x.map(|x| half * (x + 1.0)),
            weights: w.map(|w| half * w),
            weight_rule: crate::gravity::weight_rule(body.length),
            cache: [EMPTY_CACHE; MAX_PATHS],
            host_law: body.resolved_host_law(),
            section_rule: section_rule(&x, &w),
        };
        seg.rebuild();
        Ok(seg)
    }

    fn rebuild(&mut self) {
        self.stiffness = self.body.stiffness();
        self.host_law = self.body.resolved_host_law();
        let l = self.body.length;
        let mut n_act = 0;
        let mut n_sen = 0;
        for k in 0..MAX_PATHS {
            let Some(p) = self.paths[k] else {
                self.cache[k] = EMPTY_CACHE;
                continue;
            };
            let mut c = EMPTY_CACHE;
            let t = p.top_tangent(l);
            let a = p.moment_arm(l);
            let f = [-t[0], -t[1], -t[2]];
            let m = cross(a, f);
            c.per_tension = self.state_map(m, f);
            for i in 0..NODES {
                let (r, d) = p.offset(self.nodes[i]);
                for j in 0..2 {
                    c.rho[j][i] = r[j];
                    c.drho[j][i] = d[j];
                }
                c.helical |= d[0] != 0.0 || d[1] != 0.0;
            }
            if p.actuator.is_some() {
                c.actuator_index = Some(n_act);
                n_act += 1;
            }
            if let Some(sensor) = &p.sensor {
                c.sensor_form = OgdenForm::of(sensor);
                n_sen += 1;
            }
            self.cache[k] = c;
        }
        self.n_actuators = n_act;
        self.n_sensors = n_sen;
    }

    /// The linear part of the state map (eq. 17, signs of spec section 5):
    /// `kx = M.e2/K_b`, `ky = -M.e1/K_b`, `lambda - 1 = F.e3/K_a` (C),
    /// `alpha_max = l_cyl M.e3/K_t` (twist; the paper's eq. 17d is a rate).
    pub fn state_map(&self, moment: [f64; 3], force: [f64; 3]) -> [f64; 4] {
        let k = &self.stiffness;
        // a pinned component (Features::free) does not move
        let free = self.features.free();
        [
            moment[1] / k.bending,
            -moment[0] / k.bending,
            if free[2] { force[2] / k.axial } else { 0.0 },
            if free[3] {
                self.body.length * moment[2] / k.torsional
            } else {
                0.0
            },
        ]
    }

    /// The host law of the `strain_stiffening` feature
    /// ([`Body::resolved_host_law`]).
    pub fn host_law(&self) -> Material {
        self.host_law
    }

    /// Nodes `sin(theta)` and weights of the section integral of
    /// [`host`](crate::host).
    pub(crate) fn section_rule(&self) -> &[[f64; 2]; NODES] {
        &self.section_rule
    }

    /// The body.
    pub fn body(&self) -> &Body {
        &self.body
    }
    /// The switched-on features.
    pub fn features(&self) -> Features {
        self.features
    }
    /// Gravity in frame 1 (m/s^2).
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }
    /// Actuator pressure limit `P_max` (Pa).
    pub fn max_pressure(&self) -> f64 {
        self.max_pressure
    }
    /// Checks a pressure vector (Pa) against the actuators' limits: one
    /// pressure per actuator, each within `[0, P_max]`
    /// ([`Segment::max_pressure`]; NaN and infinities are outside). The
    /// first offending actuator is named, with its path, the value and the
    /// limit. Pure, no allocation; the mechanics itself accepts any finite
    /// pressure (and flags it in its validity), this is the check for
    /// inputs that must be physical.
    pub fn check_pressure_limits(&self, pressures: &[f64]) -> Result<(), PressureLimitError> {
        if pressures.len() != self.n_actuators {
            return Err(PressureLimitError::Count {
                expected: self.n_actuators,
                got: pressures.len(),
            });
        }
        let limit = self.max_pressure;
        match pressures
            .iter()
            .enumerate()
            .find(|(_, p)| !(0.0..=limit).contains(*p))
        {
            None => Ok(()),
            Some((i, &value)) => Err(PressureLimitError::OutOfRange {
                actuator: i,
                path: self.actuator_path(i).unwrap_or(i),
                value,
                limit,
            }),
        }
    }
    /// The stiffnesses `K_b, K_a, K_t` in use.
    pub fn stiffness(&self) -> Stiffness {
        self.stiffness
    }
    /// Number of paths.
    pub fn n_paths(&self) -> usize {
        self.n_paths
    }
    /// Number of actuators (the length of a pressure vector).
    pub fn n_actuators(&self) -> usize {
        self.n_actuators
    }
    /// Number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.n_sensors
    }
    /// Path `k`, if it exists.
    pub fn path(&self, k: usize) -> Option<&Path> {
        self.paths.get(k).and_then(|p| p.as_ref())
    }
    /// The paths, in order.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.paths.iter().take(self.n_paths).flatten()
    }
    /// The path index of actuator `i`.
    pub fn actuator_path(&self, i: usize) -> Option<usize> {
        (0..self.n_paths).find(|&k| self.cache[k].actuator_index == Some(i))
    }
    /// The path index of sensor `j` (sensors numbered in path order).
    pub fn sensor_path(&self, j: usize) -> Option<usize> {
        (0..self.n_paths)
            .filter(|&k| self.paths[k].is_some_and(|p| p.sensor.is_some()))
            .nth(j)
    }
    pub(crate) fn cache(&self, k: usize) -> &PathCache {
        &self.cache[k]
    }
    pub(crate) fn quadrature(&self) -> (&[f64; NODES], &[f64; NODES]) {
        (&self.nodes, &self.weights)
    }
    /// The distributed weight's quadrature `(s_i, w_i)` (m, m).
    pub(crate) fn weight_rule(&self) -> &[[f64; 2]; crate::gravity::WEIGHT_NODES] {
        &self.weight_rule
    }

    /// The sensors' memory as a new skin starts it: each sensor's
    /// `max_length` strain, or 0.
    pub fn initial_memory(&self) -> SensorMemory {
        let mut m = SensorMemory::ZERO;
        for k in 0..self.n_paths {
            if let Some(s) = self.paths[k].and_then(|p| p.sensor) {
                m.eps_max[k] = s.initial_memory();
            }
        }
        m
    }

    /// The same segment with other features.
    pub fn with_features(mut self, features: Features) -> Self {
        self.features = features;
        self.rebuild();
        self
    }
    /// The same segment with another body (checked).
    pub fn with_body(mut self, body: Body) -> Result<Self, InputError> {
        body.validate()?;
        self.body = body;
        let (x, w) = gauss_legendre::<NODES>();
        let half = 0.5 * body.length;
        self.nodes = x.map(|x| half * (x + 1.0));
        self.weights = w.map(|w| half * w);
        self.weight_rule = crate::gravity::weight_rule(body.length);
        self.rebuild();
        Ok(self)
    }
    /// The same segment with path `k` replaced (checked).
    pub fn with_path(mut self, k: usize, path: Path) -> Result<Self, InputError> {
        if k >= self.n_paths {
            return Err(InputError::invalid(
                "",
                InputProblem::Rule("no such path in this segment"),
            )
            .at_path(k));
        }
        path.validate().map_err(|e| e.at_path(k))?;
        self.paths[k] = Some(path);
        self.rebuild();
        Ok(self)
    }
    /// The same segment with other gravity (m/s^2, frame 1).
    pub fn with_gravity(mut self, gravity: [f64; 3]) -> Result<Self, InputError> {
        check_gravity(gravity)?;
        self.gravity = gravity;
        Ok(self)
    }
}

/// `Ok` when every component of `gravity` (m/s^2) is finite; the error
/// names the component (`environment.gravity[1]`).
fn check_gravity(gravity: [f64; 3]) -> Result<(), InputError> {
    const FIELDS: [&str; 3] = [
        "environment.gravity[0]",
        "environment.gravity[1]",
        "environment.gravity[2]",
    ];
    for (what, g) in FIELDS.iter().zip(gravity) {
        finite(what, g)?;
    }
    Ok(())
}

/// `a x b`.
#[inline]
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::sensor::Sensor;

    /// Three paths: an actuator, a sensor only, an actuator (so actuator 1
    /// sits on path 2), with a 100 kPa limit.
    fn seg() -> Segment {
        let body = Body::for_tests();
        let act = Some(Actuator {
            coefficients: [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4],
        });
        let path = |beta1: f64, actuator: Option<Actuator>, sensor: Option<Sensor>| Path {
            beta0: 0.0,
            beta1,
            radius: 0.015,
            interface_stiffness: None,
            actuator,
            sensor,
        };
        let paths = [
            path(0.0, act, None),
            path(2.0, None, Some(Sensor::PAPER)),
            path(4.0, act, None),
        ];
        Segment::new(body, &paths, Features::ALL, STANDARD_GRAVITY, 100e3).unwrap()
    }

    #[test]
    fn pressures_within_the_limits_pass() {
        let s = seg();
        assert_eq!(s.check_pressure_limits(&[0.0, 100e3]), Ok(()));
        assert_eq!(s.check_pressure_limits(&[50e3, 0.0]), Ok(()));
    }

    #[test]
    fn a_pressure_outside_the_limits_is_named_with_its_path_value_and_limit() {
        let s = seg();
        let out = |actuator, path, value| {
            Err(PressureLimitError::OutOfRange {
                actuator,
                path,
                value,
                limit: 100e3,
            })
        };
        assert_eq!(s.check_pressure_limits(&[-1.0, 0.0]), out(0, 0, -1.0));
        assert_eq!(s.check_pressure_limits(&[0.0, 1e9]), out(1, 2, 1e9));
        assert_eq!(
            s.check_pressure_limits(&[100e3 + 1.0, -5.0]),
            out(0, 0, 100e3 + 1.0)
        );
        assert_eq!(
            s.check_pressure_limits(&[0.0, f64::INFINITY]),
            out(1, 2, f64::INFINITY)
        );
        match s.check_pressure_limits(&[f64::NAN, 0.0]) {
            Err(PressureLimitError::OutOfRange {
                actuator: 0, value, ..
            }) => assert!(value.is_nan()),
            other => panic!("{other:?}"),
        }
        let msg = std::format!("{}", s.check_pressure_limits(&[0.0, 1e9]).unwrap_err());
        assert!(
            msg.contains("actuator index 1") && msg.contains("path index 2"),
            "{msg}"
        );
        assert!(
            msg.contains("1000000000 Pa") && msg.contains("[0, 100000] Pa"),
            "{msg}"
        );
    }

    #[test]
    fn a_vector_of_the_wrong_length_is_refused() {
        let s = seg();
        assert_eq!(
            s.check_pressure_limits(&[0.0]),
            Err(PressureLimitError::Count {
                expected: 2,
                got: 1
            })
        );
        assert_eq!(
            s.check_pressure_limits(&[0.0; 3]),
            Err(PressureLimitError::Count {
                expected: 2,
                got: 3
            })
        );
    }
}

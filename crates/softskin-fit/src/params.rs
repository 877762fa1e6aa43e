//! The model parameters a fit can free: what each is in the model file,
//! its units, and the coordinates the optimiser moves it in.

use crate::error::FitError;
use crate::subject::{FitParam, Subject};
use softskin_core::materials::Material;
use softskin_model::ModelFile;

/// A parameter of a model file that a fit may free.
///
/// Positive physical constants (moduli, stiffnesses) are fitted in
/// logarithmic coordinates `z = ln(v / v_start)`, so that a step is
/// relative and the value stays positive; the Yeoh constants `C2`, `C3`
/// (which may be negative) in linear ones `z = (v - v_start) / C1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    /// `body.youngs_modulus`, the host's small-strain modulus `E` (Pa).
    YoungsModulus,
    /// `paths[k].interface_stiffness` (N/m), seed 000 eqs. 6-7 (feature I).
    InterfaceStiffness(usize),
    /// `body.torsional_stiffness` `K_t` (N m^2); without an override the
    /// model uses `E I / (1 + nu)` (seed 000 eq. 17d, spec section 5).
    TorsionalStiffness,
    /// `body.yeoh[1]`, the host's Yeoh `C2` (Pa), seed 001 (strain
    /// stiffening); `C1 = E / 6` is held.
    YeohC2,
    /// `body.yeoh[2]`, the host's Yeoh `C3` (Pa).
    YeohC3,
    /// `body.mass` (kg), eq. 15 (feature G).
    Mass,
}

impl Param {
    /// Its model-file name, e.g. `paths[2].interface_stiffness` (0-based).
    pub fn name(&self) -> String {
        match self {
            Param::YoungsModulus => "body.youngs_modulus".into(),
            Param::InterfaceStiffness(k) => format!("paths[{k}].interface_stiffness"),
            Param::TorsionalStiffness => "body.torsional_stiffness".into(),
            Param::YeohC2 => "body.yeoh[1]".into(),
            Param::YeohC3 => "body.yeoh[2]".into(),
            Param::Mass => "body.mass".into(),
        }
    }

    /// Its units.
    pub fn units(&self) -> &'static str {
        match self {
            Param::YoungsModulus | Param::YeohC2 | Param::YeohC3 => "Pa",
            Param::InterfaceStiffness(_) => "N/m",
            Param::TorsionalStiffness => "N m^2",
            Param::Mass => "kg",
        }
    }

    /// The parameter of a model-file name (the inverse of [`Param::name`]).
    pub fn parse(name: &str) -> Result<Param, FitError> {
        let n = name.trim();
        let p = match n {
            "body.youngs_modulus" => Param::YoungsModulus,
            "body.torsional_stiffness" => Param::TorsionalStiffness,
            "body.yeoh[1]" => Param::YeohC2,
            "body.yeoh[2]" => Param::YeohC3,
            "body.mass" => Param::Mass,
            _ => {
                let k = n
                    .strip_prefix("paths[")
                    .and_then(|r| r.strip_suffix("].interface_stiffness"))
                    .and_then(|k| k.parse::<usize>().ok());
                match k {
                    Some(k) => Param::InterfaceStiffness(k),
                    None => {
                        return Err(FitError::Unknown {
                            what: "parameter",
                            name: name.into(),
                            reason: "known: body.youngs_modulus, paths[k].interface_stiffness, \
                                     body.torsional_stiffness, body.yeoh[1], body.yeoh[2], body.mass"
                                .into(),
                        })
                    }
                }
            }
        };
        Ok(p)
    }

    /// Fitted in logarithmic coordinates (a positive constant).
    pub fn logarithmic(&self) -> bool {
        !matches!(self, Param::YeohC2 | Param::YeohC3)
    }

    /// The admissible range `[lower, upper]` of its value in `model`
    /// (physical limits, wide: E 1 kPa-100 MPa, interface 1 N/m-1 MN/m,
    /// K_t 1e-7-1 N m^2, mass 0.1 g-10 kg, the Yeoh C2, C3 from -C1 to
    /// 100 C1, C1 the host law's (or `E / 6`, the larger): a Dragon Skin
    /// law's C2 is about -0.50 C1, and after `E` is fitted lower it fell
    /// outside the former `-E / 12`; issue 15). A fit holds a parameter
    /// inside it and says when it ends on an edge.
    pub fn bounds(&self, model: &ModelFile) -> Result<[f64; 2], FitError> {
        Ok(match self {
            Param::YoungsModulus => [1e3, 1e8],
            Param::InterfaceStiffness(_) => [1.0, 1e6],
            Param::TorsionalStiffness => [1e-7, 1.0],
            Param::Mass => [1e-4, 10.0],
            Param::YeohC2 | Param::YeohC3 => {
                // relative to the C1 the host law has (not E / 6: after E
                // is fitted, a law set before it keeps its own C1)
                let c1 = yeoh_of(model)?[0].abs().max(self.linear_scale(model)?);
                [-c1, 100.0 * c1]
            }
        })
    }

    /// What kind of experiment excites it: the advice given where a
    /// dataset cannot identify it.
    pub fn excited_by(&self) -> &'static str {
        match self {
            Param::YoungsModulus => "any bending: pressures over the whole range",
            Param::InterfaceStiffness(_) => {
                "this path's actuator at several pressures (the tension-length slope)"
            }
            Param::TorsionalStiffness => {
                "twist: a twisting skin (helical paths), or tracked points that resolve the top cap's rotation"
            }
            Param::YeohC2 | Param::YeohC3 => "large strains: bending to high curvature at full pressure",
            Param::Mass => "bending in several directions relative to gravity",
        }
    }

    /// The current value in `model`, with the model's defaults resolved
    /// (`K_t` from `E I / (1 + nu)`, the Yeoh constants from the host law).
    pub fn get(&self, model: &ModelFile) -> Result<f64, FitError> {
        let b = &model.body;
        match self {
            Param::YoungsModulus => Ok(b.resolved_youngs_modulus()?),
            Param::InterfaceStiffness(k) => {
                let p = model
                    .paths
                    .get(*k)
                    .ok_or_else(|| self.missing("no such path"))?;
                p.interface_stiffness
                    .ok_or_else(|| self.missing("the path has no interface stiffness"))
            }
            Param::TorsionalStiffness => match b.torsional_stiffness {
                Some(k) => Ok(k),
                None => {
                    let e = b.resolved_youngs_modulus()?;
                    let i = std::f64::consts::PI * b.radius.powi(4) / 4.0;
                    Ok(e * i / (1.0 + b.poisson_ratio))
                }
            },
            Param::YeohC2 | Param::YeohC3 => {
                let [_, c2, c3] = yeoh_of(model)?;
                Ok(if *self == Param::YeohC2 { c2 } else { c3 })
            }
            Param::Mass => Ok(b.mass),
        }
    }

    /// Sets the value in `model` (and whatever makes it take effect: a
    /// Yeoh constant writes the whole `body.yeoh`).
    pub fn set(&self, model: &mut ModelFile, v: f64) -> Result<(), FitError> {
        match self {
            Param::YoungsModulus => {
                model.body.youngs_modulus = Some(v);
                if let Some(y) = model.body.yeoh.as_mut() {
                    y[0] = v / 6.0;
                }
            }
            Param::InterfaceStiffness(k) => {
                let p = model
                    .paths
                    .get_mut(*k)
                    .ok_or_else(|| self.missing("no such path"))?;
                p.interface_stiffness = Some(v);
            }
            Param::TorsionalStiffness => model.body.torsional_stiffness = Some(v),
            Param::YeohC2 | Param::YeohC3 => {
                let mut y = yeoh_of(model)?;
                y[if *self == Param::YeohC2 { 1 } else { 2 }] = v;
                model.body.yeoh = Some(y);
            }
            Param::Mass => model.body.mass = v,
        }
        Ok(())
    }

    /// The coordinate scale of a linear parameter at `start` (the unit of
    /// `z`); for the Yeoh constants `C1 = E / 6`.
    pub(crate) fn linear_scale(&self, model: &ModelFile) -> Result<f64, FitError> {
        Ok(model.body.resolved_youngs_modulus()? / 6.0)
    }

    fn missing(&self, reason: &str) -> FitError {
        FitError::Unknown {
            what: "parameter",
            name: self.name(),
            reason: reason.into(),
        }
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// The host's Yeoh constants `[C1, C2, C3]` (Pa): `body.yeoh`, else the
/// material's law if it is a Yeoh solid, else the neo-Hookean solid of the
/// body's modulus (`C1 = E / 6`, `C2 = C3 = 0`).
pub fn yeoh_of(model: &ModelFile) -> Result<[f64; 3], FitError> {
    if let Some(y) = model.body.yeoh {
        return Ok(y);
    }
    let e = model.body.resolved_youngs_modulus()?;
    match model.body.material_law()? {
        Some(Material::Yeoh(y)) => {
            // rescale the law's shape to the body's modulus
            let s = e / (6.0 * y.c1);
            Ok([e / 6.0, y.c2 * s, y.c3 * s])
        }
        // another law (or none): start from the neo-Hookean solid
        _ => Ok([e / 6.0, 0.0, 0.0]),
    }
}

/// Coordinates of a parameter set around a start: `z = 0` at the start.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinates<P = Param> {
    /// The parameters (a segment's [`Param`]s, or a chain's
    /// [`ChainParam`](crate::subject::ChainParam)s).
    pub params: Vec<P>,
    /// Their start values.
    pub start: Vec<f64>,
    /// The unit of each linear coordinate (unused for logarithmic ones).
    pub scale: Vec<f64>,
    /// Each parameter's admissible range ([`Param::bounds`]).
    pub bounds: Vec<[f64; 2]>,
}

impl<P: FitParam> Coordinates<P> {
    /// Coordinates around the values `params` have in `model` (a
    /// segment's model file or a chain file, [`Subject`]).
    pub fn new<S: Subject<Param = P>>(model: &S, params: &[P]) -> Result<Self, FitError> {
        let mut start = Vec::with_capacity(params.len());
        let mut scale = Vec::with_capacity(params.len());
        let mut bounds = Vec::with_capacity(params.len());
        for p in params {
            let v = model.value(p)?;
            let b = model.bounds(p)?;
            if !(v >= b[0] && v <= b[1]) {
                return Err(FitError::Unknown {
                    what: "parameter",
                    name: p.name(),
                    reason: format!("start value {v} is outside its range [{}, {}]", b[0], b[1]),
                });
            }
            bounds.push(b);
            if p.logarithmic() && !(v > 0.0 && v.is_finite()) {
                return Err(FitError::Unknown {
                    what: "parameter",
                    name: p.name(),
                    reason: format!("start value must be > 0, got {v}"),
                });
            }
            start.push(v);
            scale.push(model.linear_scale(p)?);
        }
        Ok(Coordinates {
            params: params.to_vec(),
            start,
            scale,
            bounds,
        })
    }

    /// The value of parameter `j` at coordinate `z`, held inside its
    /// bounds (beyond them the value stays at the edge).
    pub fn value(&self, j: usize, z: f64) -> f64 {
        let v = self.unbounded(j, z);
        let [lo, hi] = self.bounds[j];
        v.clamp(lo, hi)
    }

    fn unbounded(&self, j: usize, z: f64) -> f64 {
        if self.params[j].logarithmic() {
            self.start[j] * z.exp()
        } else {
            self.start[j] + self.scale[j] * z
        }
    }

    /// Whether coordinate `z` of parameter `j` puts it on (or past) an edge
    /// of its bounds.
    pub fn at_bound(&self, j: usize, z: f64) -> bool {
        let v = self.unbounded(j, z);
        let [lo, hi] = self.bounds[j];
        v <= lo || v >= hi
    }

    /// `d value / d z` of parameter `j` at coordinate `z` (0 on an edge).
    pub fn derivative(&self, j: usize, z: f64) -> f64 {
        if self.at_bound(j, z) {
            0.0
        } else if self.params[j].logarithmic() {
            self.value(j, z)
        } else {
            self.scale[j]
        }
    }

    /// `model` with the parameters at coordinates `z`.
    pub fn apply<S: Subject<Param = P>>(&self, model: &S, z: &[f64]) -> Result<S, FitError> {
        let mut m = model.clone();
        for (j, p) in self.params.iter().enumerate() {
            m.set_value(p, self.value(j, z[j]))?;
        }
        Ok(m)
    }
}

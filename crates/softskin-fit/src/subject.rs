//! What a fit fits (issue 21): a segment's model file ([`ModelFile`],
//! its parameters [`Param`]) or an arm of several segments (a
//! [`ChainFile`] with every segment inline, its parameters
//! [`ChainParam`]: a segment's [`Param`], or the tip payload's mass).
//!
//! The calibration, the cross-validation and the diagnose loop are
//! written once over [`Subject`]; a subject says what its parameters are
//! and do, what it predicts for a dataset, and where a catalog effect
//! ([`Effect`]) can be switched on: a segment has one place, a chain one
//! per segment (its candidates are named `segments[1]: G`); a chain
//! without a payload has one more candidate, its own ([`OwnEffect`]): a
//! payload at its tip, its mass fitted.
//!
//! A chain's prediction of a dataset is its log's layout
//! (docs/log-format.md, "Chains"): every segment's sensor lengths
//! concatenated base segment first, and the markers on the tip's top
//! plane in the chain's base frame; it solves the chain sample after
//! sample as `softskin simulate` makes a chain's log
//! ([`softskin_replay::chain_simulate::ChainSequence`]).

use crate::dataset::Dataset;
use crate::effects::{model_params, Effect};
use crate::error::FitError;
use crate::params::Param;
use crate::predict::Prediction;
use softskin_model::{ChainFile, ModelFile};
use softskin_replay::chain_simulate::{tip_points, ChainSequence};

/// A parameter of a [`Subject`]: its name, units and coordinates.
pub trait FitParam: Copy + PartialEq + Send + Sync + std::fmt::Debug {
    /// Its file name, e.g. `body.youngs_modulus` or
    /// `segments[1].model.body.youngs_modulus` (the `--set` key).
    fn name(&self) -> String;
    /// Its units.
    fn units(&self) -> &'static str;
    /// Fitted in logarithmic coordinates (a positive constant).
    fn logarithmic(&self) -> bool;
    /// What kind of experiment excites it (advice where data cannot
    /// identify it).
    fn excited_by(&self) -> &'static str;
}

impl FitParam for Param {
    fn name(&self) -> String {
        Param::name(self)
    }
    fn units(&self) -> &'static str {
        Param::units(self)
    }
    fn logarithmic(&self) -> bool {
        Param::logarithmic(self)
    }
    fn excited_by(&self) -> &'static str {
        Param::excited_by(self)
    }
}

/// What a fit fits: a segment's model file or a chain file (module docs).
pub trait Subject: Clone + Send + Sync + std::fmt::Debug {
    /// Its parameters.
    type Param: FitParam;
    /// The current value of `p` (its units), defaults resolved.
    fn value(&self, p: &Self::Param) -> Result<f64, FitError>;
    /// Sets `p` to `v` (its units).
    fn set_value(&mut self, p: &Self::Param, v: f64) -> Result<(), FitError>;
    /// The admissible range of `p` ([`Param::bounds`]).
    fn bounds(&self, p: &Self::Param) -> Result<[f64; 2], FitError>;
    /// The coordinate unit of a linear `p` ([`Param`]'s Yeoh constants:
    /// `C1 = E / 6` of its segment).
    fn linear_scale(&self, p: &Self::Param) -> Result<f64, FitError>;
    /// Whether it can predict `data`: as many actuators and sensors.
    fn check_compatible(&self, data: &Dataset) -> Result<(), FitError>;
    /// Its prediction of every sample of `data`, in time order.
    fn predict(&self, data: &Dataset) -> Result<Prediction, FitError>;
    /// The pressure (Pa) of the pressure bands of [`crate::locate`]: the
    /// segment's `P_max`, a chain's largest.
    fn max_pressure(&self) -> Result<f64, FitError>;
    /// Its free parameters: `free` (a segment's parameters; a chain's on
    /// each segment) or, when `None`, each segment's host modulus and the
    /// parameters of the catalog effects it has ([`model_params`]), and a
    /// chain's payload mass where it has one.
    fn free_params(&self, free: Option<&[Param]>) -> Vec<Self::Param>;
    /// Sensor `k`'s unstretched length `L0` (m; `k` counts a chain's
    /// sensors concatenated, base segment first).
    fn sensor_rest_length(&self, k: usize) -> Option<f64>;
    /// The places a catalog effect can be switched on: `[None]` for a
    /// segment, `Some(i)` for a chain's segment `i`.
    fn places(&self) -> Vec<Option<usize>>;
    /// Whether `effect` is on at `place`.
    fn has_effect(&self, place: Option<usize>, effect: &dyn Effect) -> bool;
    /// `self` with `effect` switched on at `place` ([`Effect::add`]).
    fn with_effect(&self, place: Option<usize>, effect: &dyn Effect) -> Self;
    /// Whether the diagnose loop assesses a candidate from the given
    /// values as well as from the current fit's, keeping the better score
    /// (not only where the current fit's fail): a chain's, whose many
    /// parameters, fitted without the candidate, can hold its fit away
    /// from the truth's (docs/chains.md); a segment's not.
    fn starts_twice(&self) -> bool {
        false
    }
    /// The candidates of its own it lacks, beside the catalog's (a
    /// chain's tip payload where it has none; a segment has none).
    fn own_effects(&self) -> Vec<OwnEffect> {
        Vec::new()
    }
    /// `self` with `effect` added, its parameters at their start values.
    fn with_own_effect(&self, effect: OwnEffect) -> Self {
        let _ = effect;
        self.clone()
    }
}

/// A candidate of a subject's own, beside the catalog's effects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OwnEffect {
    /// A chain's tip payload (`payload.mass`, kg; a mass at the last top
    /// cap's top plane, softskin_core::chain "Loads"), fitted from
    /// [`PAYLOAD_START`]: a load the arm carries that its file lacks.
    Payload,
}

/// Start value of a payload mass the chain file does not give (kg).
pub const PAYLOAD_START: f64 = 0.01;

impl OwnEffect {
    /// Its name in reports (`payload`).
    pub fn name(&self) -> &'static str {
        match self {
            OwnEffect::Payload => "payload",
        }
    }
    /// Its physics in a few words.
    pub fn label(&self) -> &'static str {
        match self {
            OwnEffect::Payload => "a mass at the tip",
        }
    }
}

/// The name of `effect` switched on at `place` ([`Subject::places`]):
/// the catalog's short name for a segment, `segments[1]: G` for a
/// chain's segment 1.
pub fn effect_name(place: Option<usize>, effect: &dyn Effect) -> String {
    match place {
        None => effect.name().to_string(),
        Some(i) => format!("segments[{i}]: {}", effect.name()),
    }
}

impl Subject for ModelFile {
    type Param = Param;
    fn value(&self, p: &Param) -> Result<f64, FitError> {
        p.get(self)
    }
    fn set_value(&mut self, p: &Param, v: f64) -> Result<(), FitError> {
        p.set(self, v)
    }
    fn bounds(&self, p: &Param) -> Result<[f64; 2], FitError> {
        p.bounds(self)
    }
    fn linear_scale(&self, p: &Param) -> Result<f64, FitError> {
        p.linear_scale(self)
    }
    fn check_compatible(&self, data: &Dataset) -> Result<(), FitError> {
        crate::predict::check_compatible(&self.to_segment()?, data)
    }
    fn predict(&self, data: &Dataset) -> Result<Prediction, FitError> {
        crate::predict::predict(&self.to_segment()?, data)
    }
    fn max_pressure(&self) -> Result<f64, FitError> {
        Ok(self.to_segment()?.max_pressure())
    }
    fn free_params(&self, free: Option<&[Param]>) -> Vec<Param> {
        free.map_or_else(|| model_params(self), <[Param]>::to_vec)
    }
    fn sensor_rest_length(&self, k: usize) -> Option<f64> {
        self.paths
            .iter()
            .filter_map(|p| p.sensor.as_ref())
            .nth(k)
            .map(|s| s.initial_length)
    }
    fn places(&self) -> Vec<Option<usize>> {
        vec![None]
    }
    fn has_effect(&self, _: Option<usize>, effect: &dyn Effect) -> bool {
        effect.present(self)
    }
    fn with_effect(&self, _: Option<usize>, effect: &dyn Effect) -> Self {
        effect.add(self)
    }
}

/// A parameter of a chain file: one of a segment's, or the payload's mass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ChainParam {
    /// Segment `segment`'s (0-based, base first) parameter `param`,
    /// `segments[i].model.<param>`.
    Segment {
        /// The segment, 0-based from the base.
        segment: usize,
        /// Its parameter.
        param: Param,
    },
    /// `payload.mass` (kg), the tip load's mass (softskin_core::chain).
    PayloadMass,
}

impl FitParam for ChainParam {
    fn name(&self) -> String {
        match self {
            ChainParam::Segment { segment, param } => {
                format!("segments[{segment}].model.{}", param.name())
            }
            ChainParam::PayloadMass => "payload.mass".into(),
        }
    }
    fn units(&self) -> &'static str {
        match self {
            ChainParam::Segment { param, .. } => param.units(),
            ChainParam::PayloadMass => "kg",
        }
    }
    fn logarithmic(&self) -> bool {
        match self {
            ChainParam::Segment { param, .. } => param.logarithmic(),
            ChainParam::PayloadMass => true,
        }
    }
    fn excited_by(&self) -> &'static str {
        match self {
            ChainParam::Segment { param, .. } => param.excited_by(),
            ChainParam::PayloadMass => "bending the arm in several directions relative to gravity",
        }
    }
}

/// Segment `i`'s inline model of `file`.
fn segment_model(file: &ChainFile, i: usize) -> Result<&ModelFile, FitError> {
    file.segments
        .get(i)
        .and_then(|e| e.model.as_ref())
        .ok_or_else(|| not_inline(file, i))
}

fn segment_model_mut(file: &mut ChainFile, i: usize) -> Result<&mut ModelFile, FitError> {
    let err = not_inline(file, i);
    file.segments
        .get_mut(i)
        .and_then(|e| e.model.as_mut())
        .ok_or(err)
}

fn not_inline(file: &ChainFile, i: usize) -> FitError {
    FitError::Unknown {
        what: "segment",
        name: format!("segments[{i}]"),
        reason: format!(
            "the chain has {} segments; a fit needs each inline (ChainModel::inlined)",
            file.segments.len()
        ),
    }
}

impl Subject for ChainFile {
    type Param = ChainParam;
    fn value(&self, p: &ChainParam) -> Result<f64, FitError> {
        match p {
            ChainParam::Segment { segment, param } => param.get(segment_model(self, *segment)?),
            ChainParam::PayloadMass => Ok(self.payload.mass),
        }
    }
    fn set_value(&mut self, p: &ChainParam, v: f64) -> Result<(), FitError> {
        match p {
            ChainParam::Segment { segment, param } => {
                param.set(segment_model_mut(self, *segment)?, v)
            }
            ChainParam::PayloadMass => {
                self.payload.mass = v;
                Ok(())
            }
        }
    }
    fn bounds(&self, p: &ChainParam) -> Result<[f64; 2], FitError> {
        match p {
            ChainParam::Segment { segment, param } => param.bounds(segment_model(self, *segment)?),
            ChainParam::PayloadMass => Param::Mass.bounds(segment_model(self, 0)?),
        }
    }
    fn linear_scale(&self, p: &ChainParam) -> Result<f64, FitError> {
        match p {
            ChainParam::Segment { segment, param } => {
                param.linear_scale(segment_model(self, *segment)?)
            }
            // (logarithmic: unused)
            ChainParam::PayloadMass => Ok(1.0),
        }
    }
    fn check_compatible(&self, data: &Dataset) -> Result<(), FitError> {
        for i in 0..self.segments.len() {
            segment_model(self, i)?;
        }
        let c = self.build()?;
        let (mut actuators, mut sensors) = (0, 0);
        for l in c.chain.links() {
            actuators += l.segment.n_actuators();
            sensors += l.segment.n_sensors();
        }
        if actuators != data.n_actuators() {
            return Err(FitError::Mismatch(format!(
                "the chain has {actuators} actuators (all segments'), the dataset {} pressures per sample",
                data.n_actuators()
            )));
        }
        if sensors != data.n_sensors() {
            return Err(FitError::Mismatch(format!(
                "the chain has {sensors} sensors (all segments'), the dataset {} lengths per sample",
                data.n_sensors()
            )));
        }
        Ok(())
    }
    fn predict(&self, data: &Dataset) -> Result<Prediction, FitError> {
        self.check_compatible(data)?;
        let c = self.build()?;
        let chain = &c.chain;
        let counts: Vec<usize> = chain
            .links()
            .iter()
            .map(|l| l.segment.n_actuators())
            .collect();
        let mut sequence = ChainSequence::new(chain);
        let n = data.len();
        let mut out = Prediction {
            states: Vec::new(),
            markers: Vec::with_capacity(n),
            sensors: Vec::with_capacity(n),
        };
        for (i, s) in data.samples.iter().enumerate() {
            let mut rows: Vec<&[f64]> = Vec::with_capacity(counts.len());
            let mut at = 0;
            for &k in &counts {
                rows.push(s.pressures.get(at..at + k).unwrap_or_default());
                at += k;
            }
            let step = sequence.step(&rows).map_err(|e| FitError::Mechanics {
                sample: i,
                message: e.to_string(),
            })?;
            out.markers.push(tip_points(&step.tip, &data.marker_refs));
            out.sensors.push(step.lengths);
        }
        Ok(out)
    }
    fn max_pressure(&self) -> Result<f64, FitError> {
        let c = self.build()?;
        Ok(c.chain
            .links()
            .iter()
            .map(|l| l.segment.max_pressure())
            .fold(0.0, f64::max))
    }
    fn free_params(&self, free: Option<&[Param]>) -> Vec<ChainParam> {
        let mut v = Vec::new();
        for (i, e) in self.segments.iter().enumerate() {
            let own = match (free, &e.model) {
                (Some(f), _) => f.to_vec(),
                (None, Some(m)) => model_params(m),
                (None, None) => Vec::new(),
            };
            v.extend(
                own.into_iter()
                    .map(|param| ChainParam::Segment { segment: i, param }),
            );
        }
        if free.is_none() && self.payload.mass > 0.0 {
            v.push(ChainParam::PayloadMass);
        }
        v
    }
    fn sensor_rest_length(&self, k: usize) -> Option<f64> {
        self.segments
            .iter()
            .filter_map(|e| e.model.as_ref())
            .flat_map(|m| m.paths.iter().filter_map(|p| p.sensor.as_ref()))
            .nth(k)
            .map(|s| s.initial_length)
    }
    fn places(&self) -> Vec<Option<usize>> {
        (0..self.segments.len()).map(Some).collect()
    }
    fn has_effect(&self, place: Option<usize>, effect: &dyn Effect) -> bool {
        place
            .and_then(|i| self.segments.get(i))
            .and_then(|e| e.model.as_ref())
            .is_some_and(|m| effect.present(m))
    }
    fn starts_twice(&self) -> bool {
        true
    }
    fn own_effects(&self) -> Vec<OwnEffect> {
        if self.payload.mass > 0.0 {
            Vec::new()
        } else {
            vec![OwnEffect::Payload]
        }
    }
    fn with_own_effect(&self, effect: OwnEffect) -> Self {
        let mut c = self.clone();
        match effect {
            OwnEffect::Payload => c.payload.mass = PAYLOAD_START,
        }
        c
    }
    fn with_effect(&self, place: Option<usize>, effect: &dyn Effect) -> Self {
        let mut c = self.clone();
        if let Some(e) = place.and_then(|i| c.segments.get_mut(i)) {
            if let Some(m) = e.model.as_mut() {
                *m = effect.add(m);
            }
        }
        c
    }
}

//! Segments built in code with the values of `shared/spec/parameters.md`,
//! for the core's integration tests (the TOML presets live in
//! `fixtures/presets` and are read by softskin-model).
#![allow(dead_code)]

use softskin_core::actuator::Actuator;
use softskin_core::body::Body;
use softskin_core::path::Path;
use softskin_core::segment::{Segment, PAPER_MAX_PRESSURE, STANDARD_GRAVITY};
use softskin_core::sensor::Sensor;
use softskin_core::Features;
use std::f64::consts::PI;

pub const ACT: Actuator = Actuator {
    coefficients: [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4],
};

pub fn body(e: f64) -> Body {
    Body {
        length: 0.100,
        radius: 0.015,
        cap_length: 0.043,
        mass: 0.11,
        youngs_modulus: e,
        poisson_ratio: 0.5,
        bending_stiffness: None,
        axial_stiffness: None,
        torsional_stiffness: None,
        host_law: None,
    }
}

/// Parallel skin: four actuators over four sensors at 0, 90, 180, 270 deg.
pub fn parallel(e: f64, k_int: [f64; 4], features: Features) -> Segment {
    let paths: Vec<Path> = (0..4)
        .map(|k| Path {
            beta0: 0.0,
            beta1: k as f64 * PI / 2.0,
            radius: 0.015,
            interface_stiffness: Some(k_int[k]),
            actuator: Some(ACT),
            sensor: Some(Sensor::PAPER),
        })
        .collect();
    Segment::new(
        body(e),
        &paths,
        features,
        STANDARD_GRAVITY,
        PAPER_MAX_PRESSURE,
    )
    .unwrap()
}

/// Twisting skin: half-turn helices of alternating hand.
pub fn twisting(e: f64, k_int: [f64; 4], features: Features) -> Segment {
    let l = 0.1;
    let b0 = [-PI / l, PI / l, -PI / l, PI / l];
    let b1 = [PI, PI, 0.0, 0.0];
    let helix = (1.0f64 + (0.015 * PI / l).powi(2)).sqrt();
    let mut sensor = Sensor::PAPER;
    sensor.initial_length *= helix;
    sensor.max_length = sensor.max_length.map(|m| m * helix);
    let paths: Vec<Path> = (0..4)
        .map(|k| Path {
            beta0: b0[k],
            beta1: b1[k],
            radius: 0.015,
            interface_stiffness: Some(k_int[k]),
            actuator: Some(ACT),
            sensor: Some(sensor),
        })
        .collect();
    Segment::new(
        body(e),
        &paths,
        features,
        STANDARD_GRAVITY,
        PAPER_MAX_PRESSURE,
    )
    .unwrap()
}

pub fn ds10() -> Segment {
    parallel(216e3, [389.0, 398.0, 819.0, 764.0], Features::ALL)
}

/// Every preset of the paper's five experiments, with a name.
pub fn all_presets(features: Features) -> Vec<(&'static str, Segment)> {
    vec![
        (
            "parallel-ecoflex0050",
            parallel(87e3, [338.0, 620.0, 369.0, 764.0], features),
        ),
        (
            "parallel-dragonskin10",
            parallel(216e3, [389.0, 398.0, 819.0, 764.0], features),
        ),
        (
            "parallel-smoothsil936",
            parallel(1.2e6, [800.0, 1063.0, 777.0, 1232.0], features),
        ),
        (
            "twisting-ecoflex0050",
            twisting(87e3, [96.0, 96.0, 86.0, 86.0], features),
        ),
        (
            "twisting-dragonskin10",
            twisting(216e3, [193.0, 111.0, 215.0, 82.0], features),
        ),
    ]
}

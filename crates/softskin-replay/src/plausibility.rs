//! What a log can physically hold: pressures and marker positions outside
//! these bounds are damage (a unit slip, a sensor fault, a broken field),
//! flagged per record and counted like any bad record, never estimated with.

use softskin_core::Segment;

/// Tolerance on a logged pressure, as a fraction of the model's limit
/// `P_max`: a pressure below `-PRESSURE_TOLERANCE * P_max` or above
/// `(1 + PRESSURE_TOLERANCE) * P_max` (Pa) is impossible for the robot the
/// model describes. The margin leaves room for a pressure sensor's noise and
/// offset around 0 and the limit.
pub const PRESSURE_TOLERANCE: f64 = 0.1;

/// A tracked marker farther than `POSITION_BOUND * (L + R)` (m) from the
/// mount frame's origin, with `L` the body length and `R` its radius, is
/// not on the robot: the body cannot reach more than a few lengths away.
pub const POSITION_BOUND: f64 = 10.0;

/// Why the pressures `p` (Pa) are impossible for a model whose limit is
/// `p_max` (Pa), or `None`.
pub fn implausible_pressures(p: &[f64], p_max: f64) -> Option<String> {
    let (lo, hi) = (
        -PRESSURE_TOLERANCE * p_max,
        (1.0 + PRESSURE_TOLERANCE) * p_max,
    );
    p.iter().enumerate().find_map(|(i, &x)| {
        (!(lo..=hi).contains(&x)).then(|| {
            format!(
                "pressure {} = {:.1} kPa is outside what the model allows ({:.1} .. {:.1} kPa: 0 .. P_max = {:.1} kPa with a {:.0} % margin)",
                i + 1,
                x * 1e-3,
                lo * 1e-3,
                hi * 1e-3,
                p_max * 1e-3,
                PRESSURE_TOLERANCE * 100.0
            )
        })
    })
}

/// Why the marker positions (m, mount frame) cannot be on the robot
/// `seg`, or `None`.
pub fn implausible_positions(positions: &[Option<[f64; 3]>], seg: &Segment) -> Option<String> {
    let body = seg.body();
    let bound = POSITION_BOUND * (body.length + body.radius);
    positions.iter().enumerate().find_map(|(i, p)| {
        let p = (*p)?;
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        // NaN is no position either
        (r.is_nan() || r > bound).then(|| {
            format!(
                "marker {} at {r:.3e} m from the mount: farther than the robot can reach ({bound:.3} m = {POSITION_BOUND} x (length + radius))",
                i + 1
            )
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressures_inside_the_margin_pass_outside_fail() {
        let p_max = 170e3;
        assert!(implausible_pressures(&[0.0, p_max, -0.05 * p_max, 1.05 * p_max], p_max).is_none());
        for bad in [-100e3, 10e6, f64::NAN, f64::INFINITY] {
            let why = implausible_pressures(&[0.0, bad], p_max).expect("flagged");
            assert!(why.starts_with("pressure 2 = "), "{why}");
        }
    }

    #[test]
    fn markers_far_away_fail() {
        let seg = softskin_model::load("parallel-dragonskin10")
            .and_then(|m| m.to_segment())
            .expect("preset");
        let l = seg.body().length;
        assert!(implausible_positions(&[Some([0.0, 0.0, l]), None], &seg).is_none());
        let why = implausible_positions(&[None, Some([1e300, 0.0, 0.0])], &seg).expect("flagged");
        assert!(why.starts_with("marker 2 at"), "{why}");
        assert!(implausible_positions(&[Some([f64::NAN, 0.0, 0.0])], &seg).is_some());
    }
}

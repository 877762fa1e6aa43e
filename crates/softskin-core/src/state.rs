//! The segment's state (seed 000 eq. 2b; spec section 1).

use nalgebra::Vector4;

/// The state `q = (kx, ky, lambda, alpha_max)` of a segment.
///
/// - `kx`, `ky` (1/m): the curvature vector; `kx > 0` bends the top toward
///   +e1, `ky > 0` toward +e2. Curvature `kappa = |(kx, ky)|`, bending-plane
///   angle `phi = atan2(ky, kx)` (the paper's `atan(k_e1/k_e2)` swaps axes).
/// - `lambda` (-): axial stretch of the centerline (1 undeformed, < 1
///   compressed).
/// - `alpha_max` (rad): twist of the top of the cylinder about e3; the twist
///   at material coordinate `s` is `alpha_max * s / l_cyl` (eq. 3).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State {
    /// Curvature about e2, bending toward +e1 (1/m).
    pub kx: f64,
    /// Curvature about -e1, bending toward +e2 (1/m).
    pub ky: f64,
    /// Axial stretch of the centerline (dimensionless).
    pub lambda: f64,
    /// Twist angle of the top about e3 (rad).
    pub alpha_max: f64,
}

impl State {
    /// The undeformed, straight state `(0, 0, 1, 0)`.
    pub const STRAIGHT: State = State {
        kx: 0.0,
        ky: 0.0,
        lambda: 1.0,
        alpha_max: 0.0,
    };

    /// A state from its components.
    pub const fn new(kx: f64, ky: f64, lambda: f64, alpha_max: f64) -> Self {
        Self {
            kx,
            ky,
            lambda,
            alpha_max,
        }
    }
    /// Curvature magnitude `kappa` (1/m).
    pub fn curvature(&self) -> f64 {
        crate::math::hypot(self.kx, self.ky)
    }
    /// Bending-plane angle `phi = atan2(ky, kx)` (rad); 0 when straight.
    pub fn bending_angle(&self) -> f64 {
        crate::math::atan2(self.ky, self.kx)
    }
    /// As the array `[kx, ky, lambda, alpha_max]`.
    pub const fn to_array(&self) -> [f64; 4] {
        [self.kx, self.ky, self.lambda, self.alpha_max]
    }
    /// From the array `[kx, ky, lambda, alpha_max]`.
    pub const fn from_array(a: [f64; 4]) -> Self {
        Self::new(a[0], a[1], a[2], a[3])
    }
    /// As a nalgebra vector.
    pub fn to_vector(&self) -> Vector4<f64> {
        Vector4::from(self.to_array())
    }
    /// From a nalgebra vector.
    pub fn from_vector(v: &Vector4<f64>) -> Self {
        Self::new(v[0], v[1], v[2], v[3])
    }
    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|x| x.is_finite())
    }
}

impl Default for State {
    fn default() -> Self {
        Self::STRAIGHT
    }
}

//! Box constraints `lower <= x <= upper`, projection onto the box and the
//! projected gradient.

use nalgebra::SVector;

/// Why a box was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BoundsError {
    /// A bound is NaN.
    #[error("bound {index} is NaN")]
    NotANumber {
        /// The parameter.
        index: usize,
    },
    /// `lower > upper`.
    #[error("bounds of parameter {index} are inverted (lower > upper)")]
    Inverted {
        /// The parameter.
        index: usize,
    },
    /// `lower = +inf` or `upper = -inf`: no finite point is feasible.
    #[error("bounds of parameter {index} admit no finite value")]
    Unreachable {
        /// The parameter.
        index: usize,
    },
}

/// A box `lower <= x <= upper` (infinite bounds allowed). Valid by
/// construction: no NaN, `lower <= upper`, and some finite value feasible
/// for every parameter. `lower == upper` holds a parameter fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds<const N: usize> {
    lower: SVector<f64, N>,
    upper: SVector<f64, N>,
}

impl<const N: usize> Default for Bounds<N> {
    #[inline]
    fn default() -> Self {
        Self::unbounded()
    }
}

impl<const N: usize> Bounds<N> {
    /// No constraint: `-inf <= x <= inf`.
    #[inline]
    pub fn unbounded() -> Self {
        Self {
            lower: SVector::repeat(f64::NEG_INFINITY),
            upper: SVector::repeat(f64::INFINITY),
        }
    }

    /// The box `lower <= x <= upper`, checked.
    pub fn new(lower: SVector<f64, N>, upper: SVector<f64, N>) -> Result<Self, BoundsError> {
        for (index, (&l, &u)) in lower.iter().zip(upper.iter()).enumerate() {
            if l.is_nan() || u.is_nan() {
                return Err(BoundsError::NotANumber { index });
            }
            if l > u {
                return Err(BoundsError::Inverted { index });
            }
            if l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(BoundsError::Unreachable { index });
            }
        }
        Ok(Self { lower, upper })
    }

    /// Lower bounds.
    #[inline]
    pub fn lower(&self) -> &SVector<f64, N> {
        &self.lower
    }

    /// Upper bounds.
    #[inline]
    pub fn upper(&self) -> &SVector<f64, N> {
        &self.upper
    }

    /// True when `x` lies in the box.
    #[inline]
    pub fn contains(&self, x: &SVector<f64, N>) -> bool {
        x.iter()
            .zip(self.lower.iter().zip(self.upper.iter()))
            .all(|(&v, (&l, &u))| l <= v && v <= u)
    }

    /// Projects `x` onto the box (component-wise clamp); returns true when
    /// `x` changed.
    #[inline]
    pub fn project(&self, x: &mut SVector<f64, N>) -> bool {
        let mut moved = false;
        for (v, (&l, &u)) in x.iter_mut().zip(self.lower.iter().zip(self.upper.iter())) {
            let p = v.max(l).min(u);
            moved |= p != *v;
            *v = p;
        }
        moved
    }

    /// The projected gradient at a feasible `x`: `g_i` for a parameter off
    /// its bounds; on the lower bound only a negative `g_i` (descent would
    /// raise `x_i`) counts, `min(g_i, 0)`; on the upper bound
    /// `max(g_i, 0)`; 0 for a fixed parameter. It vanishes exactly at the
    /// first-order (KKT) points of the bound-constrained problem.
    pub fn projected_gradient(
        &self,
        x: &SVector<f64, N>,
        gradient: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut pg = *gradient;
        for (p, (&v, (&l, &u))) in pg
            .iter_mut()
            .zip(x.iter().zip(self.lower.iter().zip(self.upper.iter())))
        {
            if v <= l {
                *p = p.min(0.0);
            }
            if v >= u {
                *p = p.max(0.0);
            }
        }
        pg
    }

    /// True when `x_i` is held by the active set at `x` for the gradient
    /// component `g_i`: fixed (`lower == upper`), or on a bound with the
    /// descent direction `-g_i` pointing out of the box.
    #[inline]
    pub(crate) fn holds(&self, i: usize, x: f64, g: f64) -> bool {
        match (self.lower.get(i), self.upper.get(i)) {
            (Some(&l), Some(&u)) => l == u || (x <= l && g > 0.0) || (x >= u && g < 0.0),
            _ => true,
        }
    }

    /// True when moving `x_i` by `step` from a point on a bound would leave
    /// the box.
    #[inline]
    pub(crate) fn leaves(&self, i: usize, x: f64, step: f64) -> bool {
        match (self.lower.get(i), self.upper.get(i)) {
            (Some(&l), Some(&u)) => (x <= l && step < 0.0) || (x >= u && step > 0.0),
            _ => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn construction_checks() {
        let inf = f64::INFINITY;
        assert!(Bounds::new(Vector3::new(0.0, -inf, 1.0), Vector3::new(1.0, inf, 1.0)).is_ok());
        assert_eq!(
            Bounds::new(Vector3::new(0.0, 2.0, 0.0), Vector3::new(1.0, 1.0, 1.0)),
            Err(BoundsError::Inverted { index: 1 })
        );
        assert_eq!(
            Bounds::new(
                Vector3::new(0.0, 0.0, f64::NAN),
                Vector3::new(1.0, 1.0, 1.0)
            ),
            Err(BoundsError::NotANumber { index: 2 })
        );
        assert_eq!(
            Bounds::new(Vector3::new(inf, 0.0, 0.0), Vector3::new(inf, 1.0, 1.0)),
            Err(BoundsError::Unreachable { index: 0 })
        );
    }

    #[test]
    fn projection_and_projected_gradient() {
        let b = Bounds::new(Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 1.0, 1.0)).unwrap();
        let mut x = Vector3::new(-1.0, 0.5, 3.0);
        assert!(b.project(&mut x));
        assert_eq!(x, Vector3::new(0.0, 0.5, 1.0));
        assert!(!b.project(&mut x));
        assert!(b.contains(&x));
        // Lower bound, gradient pushes out (g > 0): dropped; interior kept;
        // upper bound, gradient pushes in (g > 0): kept.
        let pg = b.projected_gradient(&x, &Vector3::new(2.0, -3.0, 4.0));
        assert_eq!(pg, Vector3::new(0.0, -3.0, 4.0));
        let pg = b.projected_gradient(&x, &Vector3::new(-2.0, 0.0, -4.0));
        assert_eq!(pg, Vector3::new(-2.0, 0.0, 0.0));
        assert!(Bounds::<3>::unbounded().contains(&Vector3::new(1e300, -1e300, 0.0)));
    }
}

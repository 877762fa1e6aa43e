//! Elementary functions: the platform's (through `std`) when the `std`
//! feature is on, the pure-Rust `libm` otherwise (embedded targets). Both are
//! correctly rounded to within an ulp or so; `std`'s are several times faster
//! on desktop targets.

macro_rules! unary {
    ($($name:ident),*) => {$(
        #[doc = concat!("`", stringify!($name), "(x)`.")]
        #[inline]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            {
                x.$name()
            }
            #[cfg(not(feature = "std"))]
            {
                libm::$name(x)
            }
        }
    )*};
}

unary!(exp, sqrt, sin, cos);

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.ln()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::log(x)
    }
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sincos(x)
    }
}

/// `x^e`.
#[inline]
pub fn pow(x: f64, e: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(e)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, e)
    }
}

/// `atan2(y, x)`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// `sqrt(x^2 + y^2)` without overflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.hypot(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::hypot(x, y)
    }
}

/// True when every entry of `m` is finite, over its contiguous storage
/// (nalgebra's strided iterator costs several times more: a tenth of
/// Levenberg-Marquardt's linearisation, a twentieth of a chain's warm
/// solve).
#[inline]
pub fn all_finite<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> bool {
    m.as_slice().iter().all(|v| v.is_finite())
}

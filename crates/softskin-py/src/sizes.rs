//! Sizes from Python, checked before anything is allocated (issue 13: a
//! size of 10**9 aborted the interpreter with `memory allocation of ...
//! failed` under an address-space cap).
//!
//! Two rules, one for each kind of size:
//!
//! - a count that is an argument (`rim_markers(n)`, `centerline(n=...)`)
//!   has a documented cap, checked first: over it is a `ValueError` naming
//!   the argument, its value and the cap ([`check_cap`]);
//! - a buffer whose size follows from array arguments (their copies, and
//!   outputs of one row per input row) is allocated fallibly: when the
//!   system will not give it, a `MemoryError` names the argument and the
//!   size ([`buffer`]). Nothing grows past what was reserved.
//!
//! The caps live here: the concepts they bound (rim markers, centerline
//! points) belong to `softskin_core::kinematics`, which has no caps of its
//! own (it writes into slices the caller allocates).

use crate::errors;
use pyo3::prelude::*;

/// Most markers `Model.rim_markers(n)` places: 2^20 = 1 048 576, whose
/// `(n, 2)` float64 result is 16 MiB (16 B a marker).
pub const MAX_RIM_MARKERS: usize = 1 << 20;

/// Most points `Model.centerline(state, n)` computes: 2^20 = 1 048 576,
/// whose `(n, 3)` float64 result is 24 MiB (24 B a point), and as much
/// again for the points while they are computed (48 MiB at most).
pub const MAX_CENTERLINE_POINTS: usize = 1 << 20;

/// `Ok` when `value <= cap`; else the `ValueError` of
/// [`errors::over_cap`], with the bytes of `cap` items of `bytes_each`.
pub fn check_cap(what: &str, value: usize, cap: usize, bytes_each: usize) -> PyResult<()> {
    if value <= cap {
        Ok(())
    } else {
        Err(errors::over_cap(what, value, cap, bytes_each))
    }
}

/// An empty vector with room for exactly `count` values, or the
/// `MemoryError` of [`errors::out_of_memory`] naming `what` when the
/// allocation fails or its size overflows. Fill it within `count`.
pub fn buffer<T>(what: &str, count: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(count)
        .map_err(|_| errors::out_of_memory(what, count, std::mem::size_of::<T>()))?;
    Ok(v)
}

/// `a * b` (a count of values), or a `MemoryError` naming `what` when the
/// product overflows (no such buffer could be had).
pub fn product(what: &str, a: usize, b: usize) -> PyResult<usize> {
    a.checked_mul(b)
        .ok_or_else(|| errors::size_overflow(what, a, b))
}

/// A fallible copy of `values` (see [`buffer`]).
pub fn copy_of<T: Clone>(what: &str, values: &[T]) -> PyResult<Vec<T>> {
    let mut v = buffer(what, values.len())?;
    v.extend_from_slice(values);
    Ok(v)
}

/// The values of `iter`, at most `count` of them, into a fallible buffer
/// (see [`buffer`]).
pub fn collect<T>(what: &str, count: usize, iter: impl IntoIterator<Item = T>) -> PyResult<Vec<T>> {
    let mut v = buffer(what, count)?;
    v.extend(iter.into_iter().take(count));
    Ok(v)
}

//! `solve` allocates nothing: a counting global allocator.

use nalgebra::{SMatrix, SVector, Vector2};
use softskin_core::solver::{
    Bounds, LeastSquaresProblem, LevenbergMarquardt, Loss, Method, SolverSettings,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Count only on the thread under test (the harness has its own).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn counting() -> bool {
    COUNTING.try_with(|c| c.get()).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const M: usize = 24;

/// `y = a exp(-b t)` with an outlier and a domain (`b >= 0`).
struct Decay {
    y: [f64; M],
}

impl LeastSquaresProblem<2, M> for Decay {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, M>,
        mut j: Option<&mut SMatrix<f64, M, 2>>,
    ) -> bool {
        if x[1] < 0.0 {
            return false;
        }
        for (i, y) in self.y.iter().enumerate() {
            let t = 0.2 * i as f64;
            let e = (-x[1] * t).exp();
            r[i] = x[0] * e - y;
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = e;
                j[(i, 1)] = -x[0] * t * e;
            }
        }
        true
    }
}

#[test]
fn solve_does_not_allocate() {
    let mut y = [0.0; M];
    for (i, v) in y.iter_mut().enumerate() {
        *v = 2.0 * (-0.8 * 0.2 * i as f64).exp();
    }
    y[7] += 5.0;
    let mut problem = Decay { y };
    let bounds = Bounds::new(Vector2::new(0.0, 0.0), Vector2::new(1.5, 10.0)).unwrap();
    let mut solvers = [
        LevenbergMarquardt::<2, M>::with_bounds(
            SolverSettings::with_loss(Loss::Cauchy(0.1)),
            bounds,
        ),
        LevenbergMarquardt::<2, M>::with_bounds(
            SolverSettings::with_loss(Loss::Huber(0.1)),
            Bounds::unbounded(),
        ),
        LevenbergMarquardt::<2, M>::with_bounds(
            SolverSettings {
                method: Method::GaussNewton,
                ..SolverSettings::with_loss(Loss::Cauchy(0.1))
            },
            bounds,
        ),
    ];
    let mut reports = Vec::with_capacity(solvers.len());
    let mut xs = Vec::with_capacity(solvers.len());
    let mut covs = Vec::with_capacity(solvers.len());

    for solver in solvers.iter_mut() {
        let mut x = Vector2::new(1.0, 3.0);
        ALLOCATIONS.store(0, Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        let report = solver.solve(&mut problem, &mut x);
        let cov = solver.covariance_analysis(1e-12);
        let weight = solver.weights().map(|w| w[7]);
        COUNTING.with(|c| c.set(false));
        assert_eq!(ALLOCATIONS.load(Ordering::SeqCst), 0, "solve allocated");
        assert!(weight.is_some_and(|w| w < 0.1));
        reports.push(report);
        xs.push(x);
        covs.push(cov);
    }
    for (r, c) in reports.iter().zip(&covs) {
        assert!(r.converged(), "{r:?}");
        assert!(c.is_some());
    }
    // The bounded fits end on a = 1.5 (the data want 2).
    assert_eq!(xs[0][0], 1.5);
    assert_eq!(xs[2][0], 1.5);
    assert!((xs[1] - Vector2::new(2.0, 0.8)).amax() < 0.05);
    // The counter works.
    COUNTING.with(|c| c.set(true));
    let v: Vec<u8> = Vec::with_capacity(16);
    COUNTING.with(|c| c.set(false));
    assert!(ALLOCATIONS.load(Ordering::SeqCst) > 0);
    drop(v);
}

//! The controller allocates nothing (counting global allocator).

mod common;

use softskin_core::control::{Controller, Settings, Target};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn control_allocates_nothing() {
    let seg = common::ds10();
    let mut ctl = Controller::new(seg, Settings::default()).unwrap();
    let before = allocations();
    let a = ctl.solve(&Target::curvature(2.0, 0.5));
    let b = ctl.solve(&Target::curvature(2.1, 0.6));
    let c = ctl.solve(&Target::curvature(40.0, 0.0)); // unreachable: every start
    let after = allocations();
    assert_eq!(after - before, 0);
    assert!(a.unwrap().reachable && b.unwrap().reachable && !c.unwrap().reachable);
}

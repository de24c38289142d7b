//! No heap allocation inside any step method (a counting global allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use controller::{AdaptiveControl, Controller, ControllerKind, ControllerParams, Design, Weights};

/// Counts allocations made by the current thread while counting is switched on.
struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    if ON.with(Cell::get) {
        COUNT.with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations during 1000 ticks: 500 through `step`, 500 through the parts one by one.
fn allocations(kind: ControllerKind, k_z: f64, n_hidden: usize, n_s: usize) -> usize {
    let params = ControllerParams {
        kind,
        n_hidden,
        n_s,
        k_z,
        u_min: Some(-1.0),
        ..ControllerParams::default()
    };
    let design = Design::b747(1.0, 1.0, 0.001).unwrap();
    let mut ctrl = Controller::new(
        &params,
        design,
        Weights::seeded(3, 1, n_hidden, n_s, 0),
        &[0.0; 3],
    )
    .unwrap();
    let xs: Vec<[f64; 3]> = (0..1000)
        .map(|k| [0.001 * k as f64, (k as f64).sin() * 0.01, -0.02])
        .collect();
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    for (k, x) in xs.iter().enumerate() {
        if k % 2 == 0 {
            ctrl.step(x, 0.05);
        } else {
            ctrl.observe(x, 0.05);
            ctrl.memory_read();
            ctrl.control();
            ctrl.memory_write();
            ctrl.nn_update();
        }
    }
    ON.with(|on| on.set(false));
    assert!(ctrl.u()[0].is_finite());
    COUNT.with(Cell::get)
}

#[test]
fn mann_steps_do_not_allocate() {
    assert_eq!(allocations(ControllerKind::Mann, 0.0, 4, 1), 0);
    assert_eq!(allocations(ControllerKind::Mann, 0.1, 16, 4), 0);
}

#[test]
fn nn_steps_do_not_allocate() {
    assert_eq!(allocations(ControllerKind::Nn, 0.0, 4, 1), 0);
    assert_eq!(allocations(ControllerKind::Nn, 0.1, 64, 1), 0);
}

#[test]
fn the_counter_works() {
    ON.with(|on| on.set(true));
    let v = std::hint::black_box(vec![1u8; 16]);
    ON.with(|on| on.set(false));
    drop(v);
    assert!(COUNT.with(Cell::get) >= 1);
}

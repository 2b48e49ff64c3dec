//! No allocation per state: a reused workspace allocates nothing, and a batch's allocations do not
//! grow with its number of states. (A test binary of its own: the counting allocator is global.)

mod common;
use common::{batch, run};
use enskog::{SolverOptions, Workspace};
use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::cell::Cell;

/// Allocations counted per thread: the test harness's own threads (e.g. its "running for over 60
/// seconds" notice on a loaded machine) must not count against the state loop on this thread.
struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Allocations made so far by the calling thread.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        // `try_with`: a thread being torn down has no counter left, and its allocations are not ours.
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn no_allocation_per_state() {
    let (mix, phi, t) = batch(400, 4);
    // A reused workspace allocates nothing after the first state.
    let mut ws = Workspace::new(&mix);
    let n_of =
        |k: usize| -> Vec<f64> { (0..3).map(|i| mix.number_density_from_volume_fraction(i, phi[3 * k + i])).collect() };
    let densities: Vec<Vec<f64>> = (0..400).map(n_of).collect();
    ws.evaluate(&densities[0], t[0], &SolverOptions::default(), None).unwrap();
    let before = allocations();
    for k in 1..400 {
        ws.evaluate(&densities[k], t[k], &SolverOptions::default(), None).unwrap();
    }
    assert_eq!(allocations() - before, 0, "Workspace::evaluate allocated");
    // The batch path: allocations do not grow with the number of states (a worker pool and one
    // workspace per rayon job are set up per call).
    let count = |n: usize| {
        let before = allocations();
        run(&mix, &phi[..3 * n], &t[..n], 1);
        allocations() - before
    };
    let (small, large) = (count(40), count(400));
    assert!(large <= small + 8, "allocations grew with N: {small} for 40 states, {large} for 400");
}

//! The integrator allocates nothing per step: a counting global allocator sees no allocation
//! during an integration of thousands of steps with events.
// The only unsafe code of the workspace: the GlobalAlloc shim that counts allocations.
#![allow(unsafe_code)]

use slip_core::numerics::ode::{Direction, Event, Limits, Observation, State, Tolerances, solve};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the integrating thread's allocations count: the test harness's own thread allocates
    // now and then (it did, four times, on a loaded machine).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwards the caller's contract to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwards the caller's contract to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn integration_with_events_does_not_allocate() {
    let rhs = |_t: f64, s: &State<4>| {
        let r3 = (s[0] * s[0] + s[1] * s[1]).powf(1.5);
        State::<4>::new(s[2], s[3], -s[0] / r3, -s[1] / r3)
    };
    let crossing = |_t: f64, s: &State<4>| s[1];
    let events = [Event {
        g: &crossing,
        direction: Direction::Either,
        terminal: false,
        start_zero: 0.0,
    }];
    let tol = Tolerances {
        rtol: 1e-12,
        atol: 1e-12,
    };
    let mut hits = 0usize;
    let mut steps = 0usize;
    let mut obs = |o: Observation<'_, 4>| match o {
        Observation::Step(_) => steps += 1,
        Observation::Event(_) => hits += 1,
    };
    let start = State::<4>::new(0.4, 0.0, 0.0, 2.0);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let sol = solve(
        rhs,
        0.0,
        start,
        60.0,
        tol,
        Limits::default(),
        None,
        &events,
        &mut obs,
    );
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(sol.is_ok());
    assert!(steps > 1000 && hits > 10, "{steps} steps, {hits} events");
    assert_eq!(after - before, 0, "allocations during the integration");
}

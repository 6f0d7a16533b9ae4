//! `fmi2DoStep` and `fmi2GetReal` make no heap allocation: the exported functions, linked into this test binary
//! from the rlib, run under a counting global allocator. It counts the allocations of the calling thread only:
//! the test harness's own thread may allocate at any time (seen under valgrind on a loaded machine).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ptr::null;

use caster_wheel::fmu::*;
use caster_wheel::variables::{RealVar, GUID};
use fmi_sys::fmi2::{fmi2CallbackFunctions, fmi2Status_fmi2OK, fmi2Type_fmi2CoSimulation};

struct Counting;

thread_local! {
    /// This thread's allocations (a const-initialised `Cell`: reading and counting allocate nothing).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // During a thread's teardown the counter may be gone already; such an allocation is not the FMU's.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn do_step_and_get_real_allocate_nothing_across_events() {
    let callbacks = fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = std::ffi::CString::new(GUID).unwrap();
    let vrs = [
        RealVar::psi.vr(),
        RealVar::Omega.vr(),
        RealVar::qL.vr(),
        RealVar::F.vr(),
    ];
    let mut values = [0.0; 4];
    // SAFETY: every pointer is valid for the call; the instance is freed at the end.
    unsafe {
        let c = fmi2Instantiate(
            c"alloc".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        let before = allocations();
        let mut psi_signs = 0;
        let mut last = 0.0;
        for k in 0..5000 {
            let (t, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
            assert_eq!(fmi2DoStep(c, t, t1 - t, 1), fmi2Status_fmi2OK);
            assert_eq!(
                fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()),
                fmi2Status_fmi2OK
            );
            psi_signs += usize::from((values[2] >= 0.0) != (last >= 0.0));
            last = values[2];
        }
        let allocated = allocations() - before;
        fmi2FreeInstance(c);
        assert!(
            psi_signs >= 5,
            "the 5 s crossed qL = 0 only {psi_signs} times"
        );
        assert_eq!(
            allocated, 0,
            "5,000 steps and reads allocated {allocated} times"
        );
    }
}

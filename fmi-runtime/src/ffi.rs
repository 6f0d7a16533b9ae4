//! What both C front ends share: pointers to slices, C strings, caught panics and FMU-state handles. Every
//! function's safety contract is the standard's contract on the importer: a pointer is valid for the length
//! passed with it, and a state handle is one this library returned and the importer has not freed.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_uint, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::envelope::Handle;
use crate::instance::Saved;
use crate::logger::Logger;
use crate::model::Model;
use crate::problem::{Problem, Status};

/// The status code of a call's outcome, logging a refusal as "`call()`: why" (FMI 2.0 and 3.0 number their
/// statuses alike, OK = 0 to Fatal = 4). The name is looked up only for the log line: this runs on every call.
#[inline]
pub fn report(
    logger: &Logger,
    call: impl FnOnce() -> &'static str,
    result: Result<(), Problem>,
) -> c_uint {
    match result {
        Ok(()) => 0,
        Err(problem) => {
            logger.log(
                problem.category(),
                &format!("{}: {}", call(), problem.message),
            );
            match problem.status {
                Status::Warning => 1,
                Status::Discard => 2,
                Status::Error => 3,
                Status::Fatal => 4,
            }
        }
    }
}

const _: () = {
    use fmi_sys::{fmi2::*, fmi3::*};
    assert!(fmi2Status_fmi2OK == 0 && fmi3Status_fmi3OK == 0);
    assert!(fmi2Status_fmi2Warning == 1 && fmi3Status_fmi3Warning == 1);
    assert!(fmi2Status_fmi2Discard == 2 && fmi3Status_fmi3Discard == 2);
    assert!(fmi2Status_fmi2Error == 3 && fmi3Status_fmi3Error == 3);
    assert!(fmi2Status_fmi2Fatal == 4 && fmi3Status_fmi3Fatal == 4);
};

/// What an importer's handle points to, as both front ends' entry guard sees it: a state machine that allows
/// or refuses each call, a logger, and a poisoned state after a caught panic.
pub trait Guarded {
    /// The calls of the standard's state machine.
    type Call: Copy;
    /// Refuses `call` where the state machine does not allow it.
    fn allow(&mut self, call: Self::Call) -> Result<(), Problem>;
    /// The C function's name, for log lines.
    fn name(call: Self::Call) -> &'static str;
    /// The importer's logger.
    fn logger(&self) -> &Logger;
    /// Puts the instance in the error state after a panic in `name`, and says so.
    fn poison(&mut self, name: &str, panic_message: &str) -> Problem;
}

/// The one entry guard of every instance function of both standards: runs `body` on the `T` behind `handle`
/// once its state machine allows `call`, inside `catch_unwind` (no panic crosses the C boundary), and turns the
/// outcome into a status and a log line. NULL is an error.
#[inline]
pub unsafe fn guard<T: Guarded>(
    handle: *mut c_void,
    call: T::Call,
    body: impl FnOnce(&mut T) -> Result<(), Problem>,
) -> c_uint {
    if handle.is_null() {
        return 3;
    }
    // SAFETY: a non-NULL handle is a live `Box<T>` from this front end's instantiate (the importer's contract),
    // and the standard forbids calling one instance from two threads at once, so this is the only reference.
    let target = unsafe { &mut *(handle as *mut T) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let result = target.allow(call).and_then(|()| body(target));
        report(target.logger(), || T::name(call), result)
    }));
    outcome.unwrap_or_else(|payload| {
        let problem = target.poison(T::name(call), &panic_text(&*payload));
        catch_unwind(AssertUnwindSafe(|| {
            report(target.logger(), || T::name(call), Err(problem))
        }))
        .unwrap_or(3)
    })
}

/// The text of a caught panic.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown payload".to_owned())
}

/// The `n` elements at `ptr`, refusing NULL when `n > 0`.
#[inline]
pub unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], Problem> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Problem::error(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid for n elements for the duration of the call.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// The `n` writable elements at `ptr`, refusing NULL when `n > 0`.
#[inline]
pub unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Problem> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Problem::error(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid and exclusively ours for n elements during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A C string as Rust text (invalid UTF-8 replaced), `None` for NULL.
pub unsafe fn text(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL strings passed by the importer are NUL-terminated (FMI 2.0 §2.1.2).
    Some(
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned(),
    )
}

/// The handle behind an FMU-state pointer, refusing NULL and pointers without our tag.
pub unsafe fn handle<'a, M>(state: *mut c_void) -> Result<&'a mut Handle<Saved<M>>, Problem> {
    if state.is_null() {
        return Err(Problem::error("FMUstate is NULL"));
    }
    // SAFETY: a non-NULL FMUstate is one this library returned and the importer has not freed (its contract);
    // the tag check catches some violations of that contract.
    let handle = unsafe { &mut *(state as *mut Handle<Saved<M>>) };
    if handle.is_valid() {
        Ok(handle)
    } else {
        Err(Problem::error("FMUstate is not a live state of this FMU"))
    }
}

/// Stores `saved` in `*slot`: a new handle if it is NULL, else the existing handle is overwritten (FMI 2.0
/// §2.1.8, FMI 3.0 §2.2.6.4: "If *FMUstate is not NULL, the state is overwritten").
pub unsafe fn store<M>(slot: *mut *mut c_void, saved: Saved<M>) -> Result<(), Problem> {
    let slot = unsafe { output(slot, 1, "FMUstate") }?;
    if slot[0].is_null() {
        slot[0] = Box::into_raw(Box::new(Handle::new(saved))) as *mut c_void;
    } else {
        // SAFETY: a non-NULL *FMUstate passed to be overwritten is one of ours (the importer's contract).
        unsafe { handle::<M>(slot[0]) }?.saved = saved;
    }
    Ok(())
}

/// Frees the state in `*slot` and clears the slot; NULL (the slot or the state) is a no-op, as both standards say.
pub unsafe fn free_state<M>(slot: *mut *mut c_void) -> Result<(), Problem> {
    // SAFETY: `slot` is NULL or points to a state slot, and a non-NULL state in it is ours.
    unsafe {
        if slot.is_null() || (*slot).is_null() {
            return Ok(());
        }
        handle::<M>(*slot)?.invalidate();
        drop(Box::from_raw(*slot as *mut Handle<Saved<M>>));
        *slot = std::ptr::null_mut();
    }
    Ok(())
}

/// The serialized size of the state `state` into `*size`.
pub unsafe fn serialized_size<M: Model>(
    state: *mut c_void,
    size: *mut usize,
) -> Result<(), Problem> {
    // SAFETY: the importer's contract, as documented at the top.
    let bytes = unsafe { handle::<M>(state) }?.saved.encode();
    // SAFETY: as above.
    unsafe { output(size, 1, "size") }?[0] = bytes.len();
    Ok(())
}

/// The serialized state `state` into the `size` bytes at `out`; `size_call` names the function that tells the size.
pub unsafe fn serialize<M: Model>(
    state: *mut c_void,
    out: *mut u8,
    size: usize,
    size_call: &str,
) -> Result<(), Problem> {
    // SAFETY: the importer's contract, as documented at the top.
    let bytes = unsafe { handle::<M>(state) }?.saved.encode();
    if size < bytes.len() {
        return Err(Problem::error(format!(
            "size = {size} refused: the state needs {} bytes ({size_call})",
            bytes.len()
        )));
    }
    // SAFETY: as above.
    unsafe { output(out, bytes.len(), "serializedState") }?.copy_from_slice(&bytes);
    Ok(())
}

/// A new state in `*slot` from the `size` bytes at `bytes`, which `admit` must accept for the instance.
pub unsafe fn deserialize<M: Model>(
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
    admit: impl FnOnce(&Saved<M>) -> Result<(), Problem>,
) -> Result<(), Problem> {
    // SAFETY: the importer's contract, as documented at the top.
    let bytes = unsafe { input(bytes, size, "serializedState") }?;
    if slot.is_null() {
        return Err(Problem::error(
            "FMUstate is NULL: there is no slot for the state",
        ));
    }
    let saved = Saved::<M>::decode(bytes).map_err(Problem::error)?;
    admit(&saved)?;
    // SAFETY: as above.
    unsafe { store(slot, saved) }
}

//! The build-time codegen's reading of modelDescription.xml on untrusted text: it either generates code or fails
//! with its own diagnosis ("modelDescription.xml: ..."), never with another panic (an index out of range, an
//! unwrap). The corpus starts from the two FMUs' descriptions.
#![no_main]

use std::panic;
use std::path::Path;
use std::sync::Once;

use fmi_runtime::codegen::check_and_generate;
use libfuzzer_sys::fuzz_target;

/// The caster's declaration, which the XML's ModelStructure is checked against and the FMI 3.0 description is
/// generated with.
#[path = "../../src/fmu/declaration.rs"]
#[allow(dead_code)]
mod declaration;

const DIAGNOSIS: &str = "modelDescription.xml: ";

fn message(payload: &(dyn std::any::Any + Send)) -> Option<&str> {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
}

fuzz_target!(|data: &[u8]| {
    static HOOK: Once = Once::new();
    // libFuzzer's hook aborts on every panic: a diagnosis is the codegen's way to fail, so only those unwind to
    // the catch below; anything else still aborts, as a crash.
    HOOK.call_once(|| {
        let abort = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !message(info.payload()).is_some_and(|m| m.starts_with(DIAGNOSIS)) {
                abort(info);
                std::process::abort();
            }
        }));
    });
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    let run = panic::catch_unwind(|| {
        check_and_generate(
            xml,
            Path::new("modelDescription.xml"),
            Path::new("fmi3/modelDescription.xml"),
            &declaration::DECLARATION,
        )
    });
    if let Err(payload) = run {
        let m = message(&*payload).unwrap_or_default();
        assert!(m.starts_with(DIAGNOSIS), "{m}");
    }
});

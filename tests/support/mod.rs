//! What the native tests (and the examples that include this file by path) share: the packaged archives, which
//! `cargo xtask bundle` writes, and what both standards' FMU states have in common. [`fmi2`] and [`fmi3`] run
//! the FMU through each standard's C ABI; [`system`] runs the caster on its strut in the project's master.
#![allow(dead_code)]

pub mod car_trailer;
pub mod fmi2;
pub mod fmi3;
pub mod system;
pub mod trolley;

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `target/fmu/<name>` (`fmi3/CasterWheel.fmu` for the FMI 3.0 one), checked by [`bundled`].
pub fn archive(name: &str) -> PathBuf {
    bundled(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("target/fmu")
            .join(name),
    )
}

/// `path`, if the archive is there. A plain `cargo test` on a clean checkout has no archives: the test process
/// then ends at once with one line that says what to run, instead of every test failing on its own.
pub fn bundled(path: PathBuf) -> PathBuf {
    if !path.exists() {
        // Past the test harness's capture of `eprintln!`, which exiting would lose.
        let _ = writeln!(
            std::io::stderr(),
            "{} is missing: run `cargo xtask bundle` first (or `cargo xtask test`, which does)",
            path.display()
        );
        std::process::exit(2);
    }
    path
}

/// A fresh instance name.
pub fn unique_name(prefix: &str) -> String {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    format!("{prefix}-{}", COUNT.fetch_add(1, Ordering::Relaxed))
}

/// Where the body of a serialized FMU state starts: the magic, the version, the GUID's length and the GUID, the
/// body's length (docs/guarantees.md, "FMU state"). The body's first byte is the interface, its second the state.
pub fn state_body_offset() -> usize {
    8 + 8 + 8 + caster_wheel::variables::GUID.len() + 8
}

/// Serialized-state bytes with their FNV-1a 64 checksum made to match again after an edit: FNV-1a written again
/// here, so that forged bytes have only the fault under test.
pub fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - 8;
    let sum = bytes[..n].iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
    bytes
}

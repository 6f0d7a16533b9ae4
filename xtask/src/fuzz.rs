//! `cargo xtask fuzz [--seconds N]`: coverage-guided fuzzing (cargo-fuzz, libFuzzer with AddressSanitizer, on the
//! nightly toolchain) of what takes untrusted bytes or call sequences (`fuzz/`), of every FMU (the caster, the
//! strut, the trolley, the car: the input's first byte or field chooses):
//!
//! - `fmu_state`: fmi2DeSerializeFMUstate and fmi3DeserializeFMUState on raw bytes and on bodies sealed with a
//!   matching checksum;
//! - `call_sequence`: arbitrary calls with arbitrary arguments through both C ABIs, the interfaces each offers;
//! - `model_description`: the build-time codegen's reading of modelDescription.xml.
//!
//! Each target first runs the inputs kept in `fuzz/regressions/<target>/` (what fuzzing found before), then fuzzes
//! for the given time from a few seeds (`target/fuzz/seeds/`) and the corpus it grew before
//! (`target/fuzz/corpus/`). A crash,
//! a leak or a timeout leaves its input in `target/fuzz/artifacts/<target>/` and fails the command. The summary
//! gives each target's executions and coverage.

use std::path::Path;
use std::process::Command;

use crate::{root, run, target_dir};

/// The fuzz targets of `fuzz/Cargo.toml`.
pub const TARGETS: [&str; 3] = ["fmu_state", "call_sequence", "model_description"];

/// The cargo-fuzz release that `cargo install` brings when the machine has none.
const CARGO_FUZZ: &str = "0.13.2";

/// An input that runs longer than this (s) is reported as a hang. A call sequence may hold a dozen DoSteps that each
/// end at the FMU's step budget (half a second each under AddressSanitizer).
const TIMEOUT: u32 = 30;

/// `cargo` of the nightly toolchain, through rustup, without the stable toolchain's variables that the outer cargo
/// set for xtask.
fn nightly_cargo() -> Command {
    let mut cmd = Command::new("rustup");
    cmd.args(["run", "nightly", "cargo"]);
    for var in [
        "RUSTUP_TOOLCHAIN",
        "RUSTC",
        "RUSTDOC",
        "CARGO",
        "RUSTC_WRAPPER",
    ] {
        cmd.env_remove(var);
    }
    cmd
}

/// Whether rustup has a nightly toolchain.
fn has_nightly() -> bool {
    Command::new("rustup")
        .args(["run", "nightly", "rustc", "--version"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The nightly toolchain and cargo-fuzz, installing cargo-fuzz from crates.io if it is absent.
fn tools() -> Result<(), String> {
    if !has_nightly() {
        return Err(
            "fuzzing needs the nightly toolchain (libFuzzer's sanitizer flags), which `rustup toolchain list` \
             does not show"
                .to_owned(),
        );
    }
    let present = nightly_cargo()
        .args(["fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !present {
        run(nightly_cargo().args(["install", "--locked", "cargo-fuzz", "--version", CARGO_FUZZ]))?;
    }
    Ok(())
}

/// What libFuzzer's last status line says: executions, edges covered, features.
#[derive(Debug, Default, PartialEq)]
struct Stats {
    executions: u64,
    coverage: u64,
    features: u64,
}

/// The last `#N ... cov: C ft: F` line of libFuzzer's output.
fn stats(output: &str) -> Option<Stats> {
    let line = output
        .lines()
        .rev()
        .find(|l| l.starts_with('#') && l.contains(" cov: "))?;
    let field = |key: &str| -> Option<u64> {
        let rest = &line[line.find(key)? + key.len()..];
        rest.split_whitespace().next()?.parse().ok()
    };
    Some(Stats {
        executions: line[1..].split_whitespace().next()?.parse().ok()?,
        coverage: field("cov: ")?,
        features: field("ft: ")?,
    })
}

/// The first inputs of `target`, written into `dir`: the two FMUs' descriptions for the codegen; for the FMU
/// states, for each FMU one mode byte of each kind (standard, interface, Event Mode, how the bytes are forged, how
/// far the saved instance ran) with a few zero bytes after it.
fn seeds(target: &str, dir: &Path) -> Result<String, String> {
    let path = self::dir(dir)?;
    let write = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).map_err(|e| format!("{}: {e}", dir.display()))
    };
    match target {
        "model_description" => {
            for (name, fmu) in [
                ("caster.xml", ""),
                ("strut.xml", "strut"),
                ("trolley.xml", "trolley"),
                ("car.xml", "car"),
            ] {
                let xml = root().join(fmu).join("modelDescription.xml");
                write(
                    name,
                    &std::fs::read(&xml).map_err(|e| format!("{}: {e}", xml.display()))?,
                )?;
            }
        }
        "fmu_state" => {
            // The first byte chooses the FMU (the caster, the strut, the trolley, the car), the second is the mode.
            for which in 0..4u8 {
                for mode in (0..=255u8).step_by(5) {
                    write(
                        &format!("fmu-{which}-mode-{mode:03}"),
                        &[which, mode, 0, 0, 0, 0],
                    )?;
                }
            }
        }
        _ => {}
    }
    Ok(path)
}

fn dir(path: &Path) -> Result<String, String> {
    std::fs::create_dir_all(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path.display().to_string())
}

/// Runs the regressions of `target`, then fuzzes it for `seconds`.
fn fuzz_target(target: &str, seconds: u32) -> Result<Stats, String> {
    let fuzz = root().join("fuzz");
    let build = target_dir().join("fuzz");
    let build_dir = build.join("build").display().to_string();
    let run_args = |cmd: &mut Command| {
        cmd.current_dir(&fuzz)
            .args(["fuzz", "run", "-O", "--target-dir", &build_dir, target]);
    };
    let regressions = fuzz.join("regressions").join(target);
    if regressions.is_dir() {
        let mut files: Vec<_> = std::fs::read_dir(&regressions)
            .map_err(|e| format!("{}: {e}", regressions.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        files.sort();
        if !files.is_empty() {
            let mut cmd = nightly_cargo();
            run_args(&mut cmd);
            cmd.args(&files)
                .arg("--")
                .arg(format!("-timeout={TIMEOUT}"));
            run(&mut cmd).map_err(|e| format!("a regression input of {target} fails: {e}"))?;
        }
    }
    let corpus = dir(&build.join("corpus").join(target))?;
    let artifacts = dir(&build.join("artifacts").join(target))?;
    let mut cmd = nightly_cargo();
    run_args(&mut cmd);
    cmd.arg(&corpus);
    cmd.arg(seeds(target, &build.join("seeds").join(target))?);
    cmd.arg("--").args([
        format!("-max_total_time={seconds}"),
        format!("-timeout={TIMEOUT}"),
        format!("-artifact_prefix={artifacts}/"),
        "-print_final_stats=1".to_owned(),
    ]);
    eprintln!("xtask: {cmd:?}");
    let output = cmd
        .output()
        .map_err(|e| format!("cannot run cargo fuzz: {e}"))?;
    let log = String::from_utf8_lossy(&output.stderr);
    let found = stats(&log);
    if !output.status.success() {
        let tail: Vec<&str> = log.lines().rev().take(40).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(format!(
            "fuzzing {target} found a failure; its input is in {artifacts}/ (`cargo +nightly fuzz fmt -O {target} \
             FILE` in fuzz/ prints it):\n{}",
            tail.join("\n")
        ));
    }
    found.ok_or_else(|| format!("no libFuzzer status line in the output of {target}:\n{log}"))
}

/// `cargo xtask fuzz [--seconds N]`: every target for N seconds (default 60).
pub fn fuzz(args: &[String]) -> Result<(), String> {
    let seconds = match args {
        [] => 60,
        [flag, n] if flag == "--seconds" => n
            .parse()
            .map_err(|_| format!("--seconds takes a whole number, not {n}"))?,
        _ => return Err("usage: cargo xtask fuzz [--seconds N]".to_owned()),
    };
    fuzz_for(seconds)
}

/// `cargo xtask test`'s fuzzing: every target for `seconds`. Without a nightly toolchain (which rustup cannot
/// download here) the tests go on without it, saying so.
pub fn in_tests(seconds: u32) -> Result<(), String> {
    if !has_nightly() {
        eprintln!(
            "xtask test: WARNING: fuzzing skipped: no nightly toolchain (`rustup toolchain install nightly` \
             where rustup's server is reachable)"
        );
        return Ok(());
    }
    fuzz_for(seconds)
}

/// Every target for `seconds`, with a summary line each.
pub fn fuzz_for(seconds: u32) -> Result<(), String> {
    tools()?;
    let mut summary = Vec::new();
    for target in TARGETS {
        let s = fuzz_target(target, seconds)?;
        summary.push(format!(
            "{target}: {} executions in {seconds} s, {} edges covered, {} features",
            s.executions, s.coverage, s.features
        ));
    }
    for line in summary {
        eprintln!("xtask fuzz: {line}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_line_gives_executions_and_coverage() {
        let log = "INFO: Seed: 1\n#2\tINITED cov: 10 ft: 11 corp: 1/1b exec/s: 0 rss: 30Mb\n\
                   #43671\tDONE   cov: 2355 ft: 3832 corp: 254/2856b lim: 110 exec/s: 2079 rss: 457Mb\n\
                   Done 43671 runs in 21 second(s)\n";
        assert_eq!(
            stats(log),
            Some(Stats {
                executions: 43671,
                coverage: 2355,
                features: 3832
            })
        );
        assert_eq!(stats("no status here"), None);
    }
}

//! The FMUs tested on each platform of their archives (`cargo xtask test`, after `bundle --platforms all`):
//!
//! - the Windows DLL imports only system DLLs (objdump's import table against a list), so no MinGW runtime DLL
//!   must travel with it;
//! - a C importer (`tests/cross/importer.c`), compiled for each platform, loads the binary from the unpacked
//!   archive by the path the standard gives and runs the 40 s default experiment; each platform's events and
//!   states are compared with the x86_64 Linux run;
//! - the native harness's C-ABI, Co-Simulation, Model Exchange, FMU-state and FMI 3.0 tests, built for each
//!   target with the same std as the libraries and run under wine and qemu as cargo's runners;
//! - macOS, which nothing here runs, read from every archive (`macho.rs`): each library's architecture, minimum
//!   OS, install name, dependencies, strip, exports (against the Linux library's) and code signature, page by
//!   page; FMI 2.0's darwin64 is one universal library whose slices are FMI 3.0's two.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::cross::{self, Platform, LINUX64, WIN64};
use crate::macho;
use crate::{root, run};

/// The DLLs a Windows FMU may import: Windows' own, present on every Windows 10 and later.
const SYSTEM_DLLS: [&str; 9] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "advapi32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// The tests that run on the other platforms: what a master on them relies on (the C ABI of every archive, both
/// interfaces, both standards' state machines, FMU states in bytes, FMI 3.0), not the studies, which only repeat
/// the same arithmetic more slowly under qemu.
pub const CROSS_TESTS: [&str; 8] = [
    "conformance",
    "fmi2_state_machines",
    "fmi3_state_machines",
    "fmi2_c_abi",
    "fmi2_co_simulation",
    "fmi2_model_exchange",
    "fmi2_fmu_state",
    "fmi3",
];

/// The nominals of psi, Omega and qL, the scales of the state comparison.
const NOMINALS: [f64; 3] = [0.1, 1.0, 0.01];

/// The Windows DLL's imports, from objdump.
fn imports(dll: &Path) -> Result<Vec<String>, String> {
    let out = Command::new("x86_64-w64-mingw32-objdump")
        .arg("-p")
        .arg(dll)
        .output()
        .map_err(|e| format!("objdump: {e}"))?;
    if !out.status.success() {
        return Err(format!("objdump -p {} failed", dll.display()));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut names: Vec<String> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("DLL Name:"))
        .map(|n| n.trim().to_lowercase())
        .collect();
    names.sort();
    names.dedup();
    Ok(names)
}

/// Every Windows binary in the archives imports system DLLs only.
fn check_imports() -> Result<(), String> {
    for stem in crate::bundle::FMUS.map(|f| f.library) {
        let dll = WIN64.release_dir().join(WIN64.library_file(stem));
        let names = imports(&dll)?;
        let foreign: Vec<&String> = names
            .iter()
            .filter(|n| !SYSTEM_DLLS.contains(&n.as_str()))
            .collect();
        if !foreign.is_empty() {
            return Err(format!(
                "{} imports DLLs that Windows does not ship: {foreign:?}",
                dll.display()
            ));
        }
        eprintln!("xtask: {} imports only {}", dll.display(), names.join(", "));
    }
    Ok(())
}

/// The directory of fmi-sys's FMI 2.0 headers, which the C importer includes.
fn fmi2_headers() -> Result<PathBuf, String> {
    let out = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
        .args(["metadata", "--format-version", "1"])
        .current_dir(root())
        .output()
        .map_err(|e| format!("cargo metadata: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let key = "\"manifest_path\":\"";
    let manifest = text
        .match_indices(key)
        .map(|(at, _)| &text[at + key.len()..])
        .filter_map(|rest| rest.split('"').next())
        .find(|path| {
            Path::new(path)
                .parent()
                .and_then(Path::file_name)
                .is_some_and(|d| d.to_string_lossy().starts_with("fmi-sys-"))
        })
        .map(PathBuf::from)
        .ok_or("cargo metadata lists no fmi-sys package")?;
    let headers = manifest
        .parent()
        .ok_or("bad manifest path")?
        .join("fmi-standard2/headers");
    headers
        .join("fmi2Functions.h")
        .is_file()
        .then_some(headers.clone())
        .ok_or_else(|| format!("no fmi2Functions.h in {}", headers.display()))
}

/// The project's wine prefix, created once, with the test-only `bcryptprimitives.dll` that wine 8 lacks.
fn wine_prefix() -> Result<(), String> {
    let prefix = cross::wine_prefix();
    let system32 = prefix.join("drive_c/windows/system32");
    if !system32.is_dir() {
        run(Command::new(cross::WINE)
            .args(["wineboot", "--init"])
            .env("WINEPREFIX", &prefix)
            .env("WINEDEBUG", "-all"))?;
    }
    let shim = system32.join("bcryptprimitives.dll");
    run(Command::new(WIN64.cc)
        .args(["-O2", "-shared", "-o"])
        .arg(&shim)
        .arg(root().join("tests/cross/bcryptprimitives.c"))
        .arg("-ladvapi32"))
}

/// The C importer for `platform`.
fn importer(platform: &Platform, headers: &Path) -> Result<PathBuf, String> {
    let exe = cross::cross_dir().join(format!(
        "importer-{}{}",
        platform.name,
        if platform.windows() { ".exe" } else { "" }
    ));
    let mut cc = Command::new(platform.cc);
    cc.args(["-O2", "-std=c99", "-Wall", "-Werror", "-I"])
        .arg(headers)
        .arg(root().join("tests/cross/importer.c"))
        .arg("-o")
        .arg(&exe);
    if !platform.windows() {
        cc.arg("-ldl");
    }
    run(&mut cc)?;
    Ok(exe)
}

/// One platform's run of the default experiment: the states at every point and the events' times.
struct Run {
    states: Vec<[f64; 4]>,
    events: Vec<f64>,
}

fn read_run(out: &Path) -> Result<Run, String> {
    let read = |ext: &str| {
        let path = out.with_extension(ext);
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let parse = |s: &str| s.trim().parse::<f64>().map_err(|e| format!("{s:?}: {e}"));
    let mut states = Vec::new();
    for line in read("csv")?.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(parse).collect::<Result<_, _>>()?;
        states.push([v[0], v[1], v[2], v[3]]);
    }
    let mut events = Vec::new();
    for line in read("events")?.lines() {
        // "t = 0.123456789012345 s: crossed ..."
        if let Some(t) = line
            .strip_prefix("t = ")
            .and_then(|r| r.split(" s:").next())
        {
            events.push(parse(t)?);
        }
    }
    Ok(Run { states, events })
}

/// Runs the C importer of each platform on the unpacked caster wheel; compares each with x86_64 Linux.
fn c_importers(platforms: &[Platform], fmu: &Path, guid: &str) -> Result<(), String> {
    let headers = fmi2_headers()?;
    let unpacked = cross::cross_dir().join("unpacked");
    let _ = std::fs::remove_dir_all(&unpacked);
    let file = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    zip::ZipArchive::new(file)
        .and_then(|mut a| a.extract(&unpacked))
        .map_err(|e| format!("unpacking {}: {e}", fmu.display()))?;
    let mut runs = Vec::new();
    for platform in platforms {
        let exe = importer(platform, &headers)?;
        let out = cross::cross_dir().join(format!("default-{}", platform.name));
        let started = std::time::Instant::now();
        run(platform
            .command(&exe)
            .arg(platform.path(&unpacked))
            .arg(platform.fmi2)
            .arg(guid)
            .arg(platform.path(&out)))?;
        let r = read_run(&out.with_extension("csv"))?;
        eprintln!(
            "xtask: {}: the C importer ran the default experiment in {:.1} s: {} points, {} events",
            platform.name,
            started.elapsed().as_secs_f64(),
            r.states.len(),
            r.events.len()
        );
        runs.push((platform, r));
    }
    let (_, host) = &runs[0];
    if host.states.len() != 40_001 || host.events.is_empty() {
        return Err(format!(
            "the x86_64 Linux run has {} points and {} events",
            host.states.len(),
            host.events.len()
        ));
    }
    for (platform, r) in &runs[1..] {
        compare(platform, host, r)?;
    }
    Ok(())
}

/// A platform's run against the host's: the same events within 1e-12 s, the states within the bound below.
fn compare(platform: &Platform, host: &Run, other: &Run) -> Result<(), String> {
    if other.events.len() != host.events.len() || other.states.len() != host.states.len() {
        return Err(format!(
            "{}: {} events and {} points, x86_64 Linux {} and {}",
            platform.name,
            other.events.len(),
            other.states.len(),
            host.events.len(),
            host.states.len()
        ));
    }
    let dt = host
        .events
        .iter()
        .zip(&other.events)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let mut dx: f64 = 0.0;
    let mut identical = true;
    for (a, b) in host.states.iter().zip(&other.states) {
        identical &= a == b;
        for i in 0..3 {
            dx = dx.max((a[i + 1] - b[i + 1]).abs() / NOMINALS[i]);
        }
    }
    eprintln!(
        "xtask: {}: the same {} events as x86_64 Linux within {dt:e} s; states within {dx:e} of the nominals{}",
        platform.name,
        host.events.len(),
        if identical { " (bit for bit)" } else { "" }
    );
    // Rust's sin and cos are the C runtime's: glibc's on both Linux platforms, msvcrt's (MinGW's) on Windows,
    // which may round differently in the last bit. A last-bit difference grows along the shimmy no faster than
    // the tolerance lets the solution wander: 1e-10 of the nominals is 100 times the differences measured.
    if dt > 1e-12 || dx > 1e-10 {
        return Err(format!(
            "{}: events within {dt:e} s (bar 1e-12), states within {dx:e} (bar 1e-10)",
            platform.name
        ));
    }
    Ok(())
}

/// Every archive beside `fmu` (the caster wheel's; the conformance tests take the others from beside it) with
/// its aarch64 library in the host's platform directory, in a directory of their own: the test binary runs under
/// qemu and loads what rust-fmi finds for the host. Returns the caster wheel's.
fn aarch64_test_archive(fmu: &Path) -> Result<PathBuf, String> {
    let dir = cross::cross_dir().join("aarch64-linux");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let beside = fmu.parent().ok_or("the archive has no directory")?;
    for entry in std::fs::read_dir(beside).map_err(|e| format!("{}: {e}", beside.display()))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_some_and(|e| e == "fmu") {
            let name = path.file_name().expect("a file");
            rewrite_for_aarch64(&path, &dir.join(name))?;
        }
    }
    Ok(dir.join(fmu.file_name().ok_or("the archive has no file name")?))
}

/// `from` with its aarch64-linux library in place of its linux64 one, written to `to`.
fn rewrite_for_aarch64(from: &Path, to: &Path) -> Result<(), String> {
    let file = std::fs::File::open(from).map_err(|e| format!("{}: {e}", from.display()))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| e.to_string())?;
    let mut entries: Vec<(String, Vec<u8>)> = Vec::new();
    for i in 0..archive.len() {
        let mut f = archive.by_index(i).map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut bytes).map_err(|e| e.to_string())?;
        entries.push((f.name().to_owned(), bytes));
    }
    let arm = entries
        .iter()
        .find(|(n, _)| n.starts_with("binaries/aarch64-linux/"))
        .map(|(_, b)| b.clone())
        .ok_or_else(|| format!("{} has no aarch64-linux binary", from.display()))?;
    for (name, bytes) in entries.iter_mut() {
        if name.starts_with("binaries/linux64/") {
            *bytes = arm.clone();
        }
    }
    let refs: Vec<(String, &[u8])> = entries
        .iter()
        .map(|(n, b)| (n.clone(), b.as_slice()))
        .collect();
    crate::bundle::write_zip(to, &refs).map_err(|e| format!("{}: {e}", to.display()))
}

/// The native harness's [`CROSS_TESTS`] for a cross platform, under its runner.
fn harness(platform: &Platform, fmu: &Path) -> Result<(), String> {
    let fmu = if platform.windows() {
        fmu.to_path_buf()
    } else {
        aarch64_test_archive(fmu)?
    };
    let mut cmd = platform.cargo();
    cmd.args(["test", "--quiet", "--package", "caster-wheel"])
        .args(platform.cargo_args());
    for t in CROSS_TESTS {
        cmd.args(["--test", t]);
    }
    cmd.env("CASTER_WHEEL_FMU", platform.path(&fmu));
    let started = std::time::Instant::now();
    run(cmd.current_dir(root()))?;
    eprintln!(
        "xtask: {}: the native harness's {} built and passed under {} in {:.0} s",
        platform.name,
        CROSS_TESTS.join(", "),
        platform.runner()[0],
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Everything above, for `platforms` (the host's first) and the caster wheel's archive `fmu`.
pub fn test(platforms: &[Platform], fmu: &Path) -> Result<(), String> {
    assert_eq!(platforms[0], LINUX64);
    let xml = root().join("modelDescription.xml");
    let xml = std::fs::read_to_string(&xml).map_err(|e| format!("{}: {e}", xml.display()))?;
    let guid = &crate::docs::ModelDescription::parse(&xml)?.guid;
    if platforms.contains(&WIN64) {
        check_imports()?;
        wine_prefix()?;
    }
    let running: Vec<Platform> = platforms
        .iter()
        .copied()
        .filter(Platform::runs_here)
        .collect();
    c_importers(&running, fmu, guid)?;
    for platform in &running[1..] {
        harness(platform, fmu)?;
    }
    if platforms.iter().any(Platform::darwin) {
        check_darwin(fmu)?;
    }
    Ok(())
}

/// The names the Linux library of `archive` exports (binutils' nm, its dynamic symbol table).
fn linux_exports(
    archive: &mut zip::ZipArchive<std::fs::File>,
    id: &str,
) -> Result<Vec<String>, String> {
    let so = cross::cross_dir().join(format!("{id}-linux.so"));
    let bytes = entry(archive, &format!("binaries/linux64/{id}.so"))
        .or_else(|_| entry(archive, &format!("binaries/x86_64-linux/{id}.so")))?;
    std::fs::write(&so, bytes).map_err(|e| format!("{}: {e}", so.display()))?;
    let out = Command::new("nm")
        .args(["-D", "--defined-only", "--format=just-symbols"])
        .arg(&so)
        .output()
        .map_err(|e| format!("nm: {e}"))?;
    let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_owned)
        .collect();
    names.sort();
    Ok(names)
}

fn entry(archive: &mut zip::ZipArchive<std::fs::File>, name: &str) -> Result<Vec<u8>, String> {
    let mut f = archive.by_name(name).map_err(|e| format!("{name}: {e}"))?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut f, &mut bytes).map_err(|e| format!("{name}: {e}"))?;
    Ok(bytes)
}

/// The names in a macOS library's export trie as LLVM's objdump reads them (package llvm-14): a second reader of
/// the trie that [`macho::finish`] writes again.
fn objdump_exports(bytes: &[u8], name: &str) -> Result<Vec<String>, String> {
    let path = cross::cross_dir().join(name.replace('/', "_"));
    std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    let out = Command::new("llvm-objdump-14")
        .args(["--macho", "--exports-trie"])
        .arg(&path)
        .output()
        .map_err(|e| format!("llvm-objdump-14: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let mut names: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("Exports trie:"))
        .skip(1)
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|n| n.strip_prefix('_').unwrap_or(n).to_owned())
        .collect();
    names.sort();
    Ok(names)
}

/// Every archive's macOS libraries, against [`macho::check`]; FMI 2.0's darwin64 holds FMI 3.0's two slices (the
/// same in everything the check reads, the signatures' pages included). A tampered copy of each
/// slice must fail the signature check.
fn check_darwin(caster: &Path) -> Result<(), String> {
    let dir = caster.parent().ok_or("the archive has no folder")?;
    let mut checked = 0;
    for fmu in std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .flatten()
    {
        let path = fmu.path();
        if path.extension().is_none_or(|x| x != "fmu") {
            continue;
        }
        let id = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or("a bad name")?
            .to_owned();
        let fmi3 = dir.join("fmi3").join(format!("{id}.fmu"));
        let open = |p: &Path| {
            std::fs::File::open(p)
                .map_err(|e| format!("{}: {e}", p.display()))
                .and_then(|f| zip::ZipArchive::new(f).map_err(|e| format!("{}: {e}", p.display())))
        };
        let (mut two, mut three) = (open(&path)?, open(&fmi3)?);
        let exports = linux_exports(&mut two, &id)?;
        let mut slices = Vec::new();
        for (platform, cpu) in [
            (cross::AARCH64_DARWIN, macho::CPU_ARM64),
            (cross::X86_64_DARWIN, macho::CPU_X86_64),
        ] {
            let name = format!("binaries/{}/{id}.dylib", platform.fmi3);
            let bytes = entry(&mut three, &name)?;
            let d = macho::read_thin(&bytes).map_err(|e| format!("{name}: {e}"))?;
            let os = platform.minimum_macos().expect("macOS");
            macho::check(&format!("{id} {name}"), &d, cpu, &id, os, &exports)?;
            if objdump_exports(&bytes, &format!("{id}-{}.dylib", platform.fmi3))? != d.exports {
                return Err(format!(
                    "{id} {name}: llvm-objdump reads another export trie than macho.rs"
                ));
            }
            if cpu == macho::CPU_ARM64 {
                let forged = macho::read_thin(&macho::tampered(&bytes));
                if forged
                    .as_ref()
                    .is_ok_and(|f| macho::check("", f, cpu, &id, os, &exports).is_ok())
                {
                    return Err(format!(
                        "{id}: a tampered {name} passes the signature check"
                    ));
                }
            }
            let signature = d.signature.as_ref().map_or("unsigned".to_owned(), |s| {
                format!(
                    "ad-hoc signature {:?} with {}/{} pages matching",
                    s.identifier, s.matching, s.pages
                )
            });
            eprintln!(
                "xtask: {id} {name}: {}, macOS {}+, install name {}, loads {:?}, {} exports (the Linux \
                 library's), {signature}",
                if cpu == macho::CPU_ARM64 { "arm64" } else { "x86_64" },
                d.minimum_os,
                d.install_name,
                d.dependencies,
                d.exports.len(),
            );
            slices.push((cpu, d));
        }
        let fat = entry(&mut two, &format!("binaries/darwin64/{id}.dylib"))?;
        let universal = macho::read(&fat).map_err(|e| format!("{id} darwin64: {e}"))?;
        let mut got: Vec<(u32, &macho::Dylib)> = universal.iter().map(|d| (d.cpu, d)).collect();
        got.sort_by_key(|(c, _)| *c);
        let mut want: Vec<(u32, &macho::Dylib)> = slices.iter().map(|(c, d)| (*c, d)).collect();
        want.sort_by_key(|(c, _)| *c);
        if got != want {
            return Err(format!(
                "{id}: FMI 2.0's darwin64 holds {:?}, not the two FMI 3.0 slices",
                got.iter().map(|(c, _)| c).collect::<Vec<_>>()
            ));
        }
        checked += 1;
    }
    if checked < 4 {
        return Err(format!(
            "only {checked} archives with macOS libraries in {}",
            dir.display()
        ));
    }
    eprintln!("xtask: the macOS libraries of {checked} archives checked (both standards, both architectures)");
    Ok(())
}

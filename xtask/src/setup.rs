//! What a fresh machine lacks: libclang (fmi-sys runs bindgen on the FMI headers) and a Python venv with the
//! importers the tests use.

use std::path::PathBuf;
use std::process::Command;

use crate::{root, run};

/// Python packages of the test suite: fmpy pinned to the version FMI-NOTES.md was checked against, and
/// libcosimpy (the Open Simulation Platform's libcosim) as a second importer.
const PYTHON_PACKAGES: [&str; 4] = ["fmpy==0.3.32", "libcosimpy==0.0.6", "numpy", "pytest"];

fn libclang_present() -> bool {
    if std::env::var_os("LIBCLANG_PATH").is_some() {
        return true;
    }
    let dirs = [
        "/usr/lib",
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/local/lib",
    ];
    let llvm: Vec<PathBuf> = std::fs::read_dir("/usr/lib")
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .map(|e| e.path().join("lib"))
        .collect();
    dirs.iter().map(PathBuf::from).chain(llvm).any(|dir| {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with("libclang"))
    })
}

fn apt_get(args: &[&str]) -> Result<(), String> {
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout.starts_with(b"0"))
        .unwrap_or(false);
    let mut cmd = if is_root {
        Command::new("apt-get")
    } else {
        Command::new("sudo")
    };
    if !is_root {
        cmd.arg("apt-get");
    }
    run(cmd.args(args).env("DEBIAN_FRONTEND", "noninteractive"))
}

/// Installs libclang with apt when bindgen would not find it.
pub fn libclang() -> Result<(), String> {
    if libclang_present() {
        return Ok(());
    }
    apt_install("libclang-dev")
}

/// `apt-get install`, refreshing the package lists first if a fresh machine has none.
fn apt_install(package: &str) -> Result<(), String> {
    let install = ["install", "-y", "-q", package];
    apt_get(&install).or_else(|_| apt_get(&["update", "-q"]).and_then(|()| apt_get(&install)))
}

/// Installs `package` with apt when `program` is not on the PATH.
pub fn program(program: &str, package: &str) -> Result<(), String> {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output();
    if found.map(|o| o.status.success()).unwrap_or(false) {
        return Ok(());
    }
    apt_install(package)
}

/// What `cargo xtask bench` needs on top of the test suite's packages.
const BENCH_PACKAGES: [&str; 2] = ["scipy", "matplotlib"];

/// The venv of [`python_venv`] with the benchmark's packages too.
pub fn bench_venv() -> Result<PathBuf, String> {
    let python = python_venv()?;
    let ready = Command::new(&python)
        .args(["-c", "import scipy, matplotlib"])
        .output();
    if !ready.map(|o| o.status.success()).unwrap_or(false) {
        run(Command::new(&python)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .args(BENCH_PACKAGES))?;
    }
    Ok(python)
}

/// The project's `.venv` with [`PYTHON_PACKAGES`], created on first use; returns its interpreter.
pub fn python_venv() -> Result<PathBuf, String> {
    let venv = root().join(".venv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        run(Command::new("python3").arg("-m").arg("venv").arg(&venv))?;
    }
    let ready = Command::new(&python)
        .args([
            "-c",
            "import fmpy, libcosimpy, numpy, pytest; assert fmpy.__version__ == '0.3.32'",
        ])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ready {
        run(Command::new(&python)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .args(PYTHON_PACKAGES))?;
    }
    Ok(python)
}

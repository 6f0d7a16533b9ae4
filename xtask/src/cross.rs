//! The platforms the FMUs are built for, and the builds for those besides the host's: Windows x86_64 and Linux
//! aarch64, by Debian's Rust (`rustc-web`, `cargo-web`; rustup can fetch no other target's standard library here)
//! with the standard library compiled for the target (`-Zbuild-std=std,panic_unwind`: the exports' `catch_unwind`
//! needs unwinding; with `panic_abort` a panic would end the host process), into `target/cross/`. The tests build
//! there too, with the same flags, so each target's std is compiled once and reused.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{root, run, target_dir};

/// Debian's rustc and cargo (packages rustc-web and cargo-web).
pub const RUSTC: &str = "/usr/bin/rustc";
pub const CARGO: &str = "/usr/bin/cargo";
/// Debian's 64-bit wine loader (package wine64).
pub const WINE: &str = "/usr/lib/wine/wine64";
/// Where the aarch64 C library lives (package libc6-dev-arm64-cross): qemu's `-L`.
pub const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";

/// A platform of the FMU archives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// Its name on the command line (`--platforms`).
    pub name: &'static str,
    /// The Rust target; None for the host's build (x86_64 Linux).
    pub target: Option<&'static str>,
    /// The `binaries/` folder of FMI 2.0 (§2.3) and of FMI 3.0 (§2.5.1.1). FMI 2.0 names no ARM platform: its
    /// archives use FMI 3.0's name there.
    pub fmi2: &'static str,
    pub fmi3: &'static str,
    /// The C compiler (and linker) for the target.
    pub cc: &'static str,
}

pub const LINUX64: Platform = Platform {
    name: "linux64",
    target: None,
    fmi2: "linux64",
    fmi3: "x86_64-linux",
    cc: "gcc",
};

pub const WIN64: Platform = Platform {
    name: "win64",
    target: Some("x86_64-pc-windows-gnu"),
    fmi2: "win64",
    fmi3: "x86_64-windows",
    cc: "x86_64-w64-mingw32-gcc",
};

pub const AARCH64_LINUX: Platform = Platform {
    name: "aarch64-linux",
    target: Some("aarch64-unknown-linux-gnu"),
    fmi2: "aarch64-linux",
    fmi3: "aarch64-linux",
    cc: "aarch64-linux-gnu-gcc",
};

/// Every platform, the host's first.
pub const ALL: [Platform; 3] = [LINUX64, WIN64, AARCH64_LINUX];

impl Platform {
    /// Whether it is Windows.
    pub fn windows(&self) -> bool {
        self.fmi3.ends_with("windows")
    }

    /// A shared library's file name: `CasterWheel.dll`, `libcaster_wheel.so`.
    pub fn library_file(&self, stem: &str) -> String {
        if self.windows() {
            format!("{stem}.dll")
        } else {
            format!("lib{stem}.so")
        }
    }

    /// The extension of an FMU's binary.
    pub fn extension(&self) -> &'static str {
        if self.windows() {
            "dll"
        } else {
            "so"
        }
    }

    /// The directory cargo writes this platform's release artifacts to.
    pub fn release_dir(&self) -> PathBuf {
        match self.target {
            None => target_dir().join("release"),
            Some(t) => cross_dir().join(t).join("release"),
        }
    }

    /// Debian's cargo set up for the target: its linker, bindgen's clang headers (fmi-sys reads the FMI headers
    /// for the target), unstable flags for -Zbuild-std, and the runner of its binaries (wine, qemu).
    pub fn cargo(&self) -> Command {
        let target = self.target.expect("a cross platform");
        let mut cmd = Command::new(CARGO);
        for var in [
            "CARGO",
            "RUSTUP_TOOLCHAIN",
            "RUSTC_WRAPPER",
            "CARGO_TARGET_DIR",
        ] {
            cmd.env_remove(var);
        }
        let upper = target.to_uppercase().replace('-', "_");
        cmd.env("RUSTC", RUSTC)
            .env("RUSTDOC", "/usr/bin/rustdoc")
            .env("RUSTC_BOOTSTRAP", "1")
            .env(format!("CARGO_TARGET_{upper}_LINKER"), self.cc)
            .env(
                format!("CARGO_TARGET_{upper}_RUNNER"),
                self.runner().join(" "),
            );
        if let Some(include) = clang_include() {
            cmd.env(
                format!("BINDGEN_EXTRA_CLANG_ARGS_{}", target.replace('-', "_")),
                format!("-I{}", include.display()),
            );
        }
        if self.windows() {
            cmd.env("WINEPREFIX", wine_prefix())
                .env("WINEDEBUG", "-all");
        }
        cmd
    }

    /// The arguments of `cargo` that build or test for the target, in `target/cross/`.
    pub fn cargo_args(&self) -> Vec<String> {
        vec![
            "--release".to_owned(),
            "--target".to_owned(),
            self.target.expect("a cross platform").to_owned(),
            "-Zbuild-std=std,panic_unwind".to_owned(),
            "--target-dir".to_owned(),
            cross_dir().display().to_string(),
        ]
    }

    /// What runs the target's programs here: nothing for the host, wine, or qemu with the aarch64 sysroot.
    pub fn runner(&self) -> Vec<String> {
        match self.target {
            None => Vec::new(),
            Some(_) if self.windows() => vec![WINE.to_owned()],
            Some(_) => vec![
                "qemu-aarch64-static".to_owned(),
                "-L".to_owned(),
                AARCH64_SYSROOT.to_owned(),
            ],
        }
    }

    /// A command that runs `program` on this platform (through its runner), in a WINEPREFIX of the project's.
    pub fn command(&self, program: &Path) -> Command {
        let runner = self.runner();
        let mut cmd = match runner.split_first() {
            None => Command::new(program),
            Some((first, rest)) => {
                let mut cmd = Command::new(first);
                cmd.args(rest).arg(program);
                cmd
            }
        };
        if self.windows() {
            cmd.env("WINEPREFIX", wine_prefix())
                .env("WINEDEBUG", "-all");
        }
        cmd
    }

    /// `path` as the platform's programs see it: wine maps `/` to drive Z:.
    pub fn path(&self, path: &Path) -> String {
        if self.windows() {
            format!("Z:{}", path.display()).replace('/', "\\")
        } else {
            path.display().to_string()
        }
    }
}

/// `target/cross/`.
pub fn cross_dir() -> PathBuf {
    target_dir().join("cross")
}

/// The project's own wine prefix, so that wine leaves the user's alone.
pub fn wine_prefix() -> PathBuf {
    cross_dir().join("wine")
}

/// clang's own headers (stddef.h and friends), which bindgen needs on its include path when it reads the FMI
/// headers for a target whose C library it does not know (MinGW): `/usr/lib/llvm-N/lib/clang/V/include`.
fn clang_include() -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir("/usr/lib")
        .ok()?
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .flat_map(|e| {
            std::fs::read_dir(e.path().join("lib/clang"))
                .into_iter()
                .flatten()
        })
        .flatten()
        .map(|e| e.path().join("include"))
        .filter(|p| p.join("stddef.h").is_file())
        .collect();
    found.sort();
    found.pop()
}

/// Builds the release cdylibs of `packages` for `platform` (a cross one).
pub fn build(platform: &Platform, packages: &[&str]) -> Result<(), String> {
    let mut cmd = platform.cargo();
    cmd.args(["build", "--quiet", "--lib"])
        .args(platform.cargo_args());
    for p in packages {
        cmd.args(["--package", p]);
    }
    run(cmd.current_dir(root()))
}

/// The platforms named by `--platforms` (a comma-separated list of names, or `all`), the host's always first.
pub fn parse(list: &str) -> Result<Vec<Platform>, String> {
    if list == "all" {
        return Ok(ALL.to_vec());
    }
    let mut chosen = vec![LINUX64];
    for name in list.split(',') {
        let p = ALL.iter().find(|p| p.name == name).ok_or_else(|| {
            let names: Vec<&str> = ALL.iter().map(|p| p.name).collect();
            format!("unknown platform {name:?}: the platforms are {names:?} or all")
        })?;
        if !chosen.contains(p) {
            chosen.push(*p);
        }
    }
    Ok(chosen)
}

//! The platforms the FMUs are built for, and the builds for those besides the host's: Windows x86_64, Linux
//! aarch64 and macOS (arm64 and x86_64), by Debian's Rust (`rustc-web`, `cargo-web`; rustup can fetch no other
//! target's standard library here) with the standard library compiled for the target
//! (`-Zbuild-std=std,panic_unwind`: the exports' `catch_unwind` needs unwinding; with `panic_abort` a panic would
//! end the host process), into `target/cross/`. The tests build there too, with the same flags, so each target's
//! std is compiled once and reused.
//!
//! macOS is linked by zig (`cargo-zigbuild`, both from PyPI into `.venv`: zig ships the macOS C headers and a
//! `libSystem.tbd`), and nothing here runs it: `macho.rs` reads what the build made. What the link needs that a
//! plain `cargo zigbuild` does not give (docs/platforms.md): bindgen given zig's headers; no strip by rustc (it
//! strips Apple targets with `rust-objcopy`, which Debian does not ship) but by the linker (`-S -x`); Rust's
//! minimum macOS (`MACOSX_DEPLOYMENT_TARGET`; zig's default is its newest); the install name set per library; and
//! `-Zdefault-visibility=hidden`, since zig's linker exports every global symbol (it ignores the exported-symbols
//! list rustc passes) where the Linux and Windows libraries export only the FMI functions. The bundle then takes the
//! linker's own four symbols out of the export trie and signs each library ad hoc (`macho::finish`).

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

/// macOS on Apple silicon. FMI 2.0 names one darwin platform, `darwin64`: its archives hold one universal
/// library with both slices there.
pub const AARCH64_DARWIN: Platform = Platform {
    name: "aarch64-darwin",
    target: Some("aarch64-apple-darwin"),
    fmi2: "darwin64",
    fmi3: "aarch64-darwin",
    cc: "zig",
};

pub const X86_64_DARWIN: Platform = Platform {
    name: "x86_64-darwin",
    target: Some("x86_64-apple-darwin"),
    fmi2: "darwin64",
    fmi3: "x86_64-darwin",
    cc: "zig",
};

/// Every platform, the host's first.
pub const ALL: [Platform; 5] = [LINUX64, WIN64, AARCH64_LINUX, AARCH64_DARWIN, X86_64_DARWIN];

impl Platform {
    /// Whether it is Windows.
    pub fn windows(&self) -> bool {
        self.fmi3.ends_with("windows")
    }

    /// Whether it is macOS.
    pub fn darwin(&self) -> bool {
        self.fmi3.ends_with("darwin")
    }

    /// Whether its binaries run here (natively, under wine or under qemu): not macOS's.
    pub fn runs_here(&self) -> bool {
        !self.darwin()
    }

    /// The oldest macOS the library loads on: what Rust's targets have (11.0 on arm64, 10.12 on x86_64).
    pub fn minimum_macos(&self) -> Option<&'static str> {
        match self.target {
            Some("aarch64-apple-darwin") => Some("11.0"),
            Some("x86_64-apple-darwin") => Some("10.12"),
            _ => None,
        }
    }

    /// A shared library's file name: `CasterWheel.dll`, `libcaster_wheel.so`, `libcaster_wheel.dylib`.
    pub fn library_file(&self, stem: &str) -> String {
        format!(
            "{}{stem}.{}",
            if self.windows() { "" } else { "lib" },
            self.extension()
        )
    }

    /// The extension of an FMU's binary.
    pub fn extension(&self) -> &'static str {
        if self.windows() {
            "dll"
        } else if self.darwin() {
            "dylib"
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
            Some(_) if self.darwin() => Vec::new(),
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

/// Builds the release cdylibs of `packages` (package, model identifier) for `platform` (a cross one).
pub fn build(platform: &Platform, packages: &[(&str, String)]) -> Result<(), String> {
    if platform.darwin() {
        return build_darwin(platform, packages);
    }
    let mut cmd = platform.cargo();
    cmd.args(["build", "--quiet", "--lib"])
        .args(platform.cargo_args());
    for (p, _) in packages {
        cmd.args(["--package", p]);
    }
    run(cmd.current_dir(root()))
}

/// The macOS libraries, linked by zig: one `cargo zigbuild rustc` per package, so that each library's install
/// name is its archive's file name (`<modelIdentifier>.dylib`) while the flags every crate shares (and so the
/// standard library built for the target) stay the same.
fn build_darwin(platform: &Platform, packages: &[(&str, String)]) -> Result<(), String> {
    let target = platform.target.expect("a cross platform");
    let zig = crate::setup::zig()?;
    let zig_lib = zig.lib.display();
    let upper = target.to_uppercase().replace('-', "_");
    let path = std::env::var("PATH").unwrap_or_default();
    for (package, identifier) in packages {
        let mut cmd = Command::new(&zig.cargo_zigbuild);
        for var in [
            "CARGO",
            "RUSTUP_TOOLCHAIN",
            "RUSTC_WRAPPER",
            "CARGO_TARGET_DIR",
        ] {
            cmd.env_remove(var);
        }
        // cargo-zigbuild runs the `cargo` on the PATH: Debian's, for -Zbuild-std.
        cmd.env("PATH", format!("/usr/bin:{path}"))
            .env("CARGO_ZIGBUILD_ZIG_PATH", &zig.zig)
            .env("RUSTC", RUSTC)
            .env("RUSTDOC", "/usr/bin/rustdoc")
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_PROFILE_RELEASE_STRIP", "false")
            .env(
                "MACOSX_DEPLOYMENT_TARGET",
                platform.minimum_macos().expect("a macOS target"),
            )
            .env(
                format!("CARGO_TARGET_{upper}_RUSTFLAGS"),
                "-Zdefault-visibility=hidden -Clink-arg=-Wl,-S -Clink-arg=-Wl,-x",
            )
            // bindgen reads the variable with the target's own name first (cargo-zigbuild sets that one with
            // paths of its own, which do not reach clang's stddef.h).
            .env(
                format!("BINDGEN_EXTRA_CLANG_ARGS_{target}"),
                format!(
                    "-nostdinc -isystem {zig_lib}/include -isystem {zig_lib}/libc/include/any-darwin-any"
                ),
            )
            .args(["rustc", "--quiet", "--lib", "--package", package])
            .args(platform.cargo_args())
            .arg("--")
            .arg(format!("-Clink-arg=-Wl,-install_name,{identifier}.dylib"));
        run(cmd.current_dir(root()))?;
    }
    Ok(())
}

/// One universal (fat) library of `slices` (thin ones of different architectures), by LLVM's lipo: what FMI
/// 2.0's one `darwin64` folder holds.
pub fn universal(slices: &[&[u8]]) -> Result<Vec<u8>, String> {
    let dir = cross_dir().join("lipo");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut cmd = Command::new(LIPO);
    cmd.arg("-create");
    for (i, slice) in slices.iter().enumerate() {
        let path = dir.join(format!("slice-{i}.dylib"));
        std::fs::write(&path, slice).map_err(|e| format!("{}: {e}", path.display()))?;
        cmd.arg(path);
    }
    let out = dir.join("universal.dylib");
    run(cmd.arg("-output").arg(&out))?;
    std::fs::read(&out).map_err(|e| format!("{}: {e}", out.display()))
}

/// LLVM's lipo (package llvm-14).
pub const LIPO: &str = "llvm-lipo-14";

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

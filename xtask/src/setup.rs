//! What the machine needs, in one list: the system packages the build, the demo and the tests load, each with the
//! file or program that proves it present, and the Python venv of the tests.
//!
//! A package counts as present only when the thing the build really loads is there. bindgen (through clang-sys)
//! loads `libclang.so`, `libclang-N.so`, `libclang.so.N` or `libclang-N.so.N`; a fresh Debian image ships only
//! `libclang-cpp.so.14` (the C++ API, package libclang-cpp14), which bindgen never loads.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{root, run};

/// The stage of the project that needs a requirement; each stage needs its own and those of the stages before.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// Building the FMU (`cargo xtask bundle`).
    Build,
    /// The main job (`cargo xtask demo`), which draws its figure.
    Demo,
    /// The test suite (`cargo xtask test`).
    Test,
    /// The binaries for Windows and 64-bit ARM Linux (`cargo xtask bundle --platforms all`, and the tests of them
    /// in `cargo xtask test`): Debian's Rust with the standard library's sources, to build std for those targets,
    /// the cross linkers and C libraries, and wine and qemu, which run what is built. It needs the build's
    /// requirements, not the test suite's.
    Cross,
}

impl Stage {
    /// Whether a requirement of stage `of` is needed for this stage.
    fn needs(self, of: Stage) -> bool {
        match self {
            Stage::Cross => of == Stage::Cross || of == Stage::Build,
            _ => of <= self,
        }
    }
}

/// How a requirement is proved present.
#[derive(Clone, Copy, Debug)]
enum Proof {
    /// A shared library clang-sys would load, in the directories it searches.
    Libclang,
    /// A program on the PATH.
    Program(&'static str),
    /// A file at this path.
    File(&'static str),
    /// A command that exits 0.
    Command(&'static [&'static str]),
}

/// One system package the project needs.
struct Requirement {
    package: &'static str,
    purpose: &'static str,
    stage: Stage,
    proof: Proof,
}

/// Whether Debian's rustc (and its cargo) is at least 1.89, the newest `rust-version` among Cargo.lock's crates
/// (nalgebra 0.35, wide, safe_arch): an older one stops the cross builds with "rustc 1.85.0 is not supported".
/// The verdict is awk's END, so that no program (no line to read) fails too: the exit status of a pipeline is
/// its last command's.
const DEBIAN_RUSTC_RECENT: &str =
    "/usr/bin/rustc --version | awk '{ split($2, v, \".\"); ok = v[1] > 1 || v[2] >= 89 } END { exit !ok }'";
const DEBIAN_CARGO_RECENT: &str =
    "/usr/bin/cargo --version | awk '{ split($2, v, \".\"); ok = v[1] > 1 || v[2] >= 89 } END { exit !ok }'";

/// Everything the project installs with apt, in one place.
const REQUIREMENTS: [Requirement; 15] = [
    Requirement {
        package: "libclang-dev",
        purpose: "libclang, which fmi-sys's bindgen loads to read the FMI headers",
        stage: Stage::Build,
        proof: Proof::Libclang,
    },
    Requirement {
        package: "fonts-dejavu-core",
        purpose: "the font the demo's figure is drawn with",
        stage: Stage::Demo,
        proof: Proof::File(FONT),
    },
    Requirement {
        package: "rustc-web",
        purpose: "a rustc that builds std for another target (rustup can fetch no other target's std here), as \
                  new as Cargo.lock's crates need (nalgebra 0.35: 1.89; bookworm's main has 1.85, its security \
                  updates 1.96)",
        stage: Stage::Cross,
        proof: Proof::Command(&["sh", "-c", DEBIAN_RUSTC_RECENT]),
    },
    Requirement {
        package: "cargo-web",
        purpose: "the cargo of that rustc, for -Zbuild-std",
        stage: Stage::Cross,
        proof: Proof::Command(&["sh", "-c", DEBIAN_CARGO_RECENT]),
    },
    Requirement {
        package: "rust-web-src",
        purpose: "the standard library's sources that -Zbuild-std compiles",
        stage: Stage::Cross,
        proof: Proof::File("/usr/lib/rustlib/src/rust/library/Cargo.toml"),
    },
    Requirement {
        package: "gcc-mingw-w64-x86-64",
        purpose: "the linker and C runtime of x86_64-pc-windows-gnu (the Windows DLL, the C importer)",
        stage: Stage::Cross,
        proof: Proof::Program("x86_64-w64-mingw32-gcc"),
    },
    Requirement {
        package: "binutils-mingw-w64-x86-64",
        purpose: "objdump, which lists the DLLs the Windows binary imports",
        stage: Stage::Cross,
        proof: Proof::Program("x86_64-w64-mingw32-objdump"),
    },
    Requirement {
        package: "gcc-aarch64-linux-gnu",
        purpose: "the linker of aarch64-unknown-linux-gnu",
        stage: Stage::Cross,
        proof: Proof::Program("aarch64-linux-gnu-gcc"),
    },
    Requirement {
        package: "libc6-dev-arm64-cross",
        purpose: "the aarch64 C library's startup files and linker script, which the link loads",
        stage: Stage::Cross,
        proof: Proof::File("/usr/aarch64-linux-gnu/lib/crt1.o"),
    },
    Requirement {
        package: "libclang-common-14-dev",
        purpose: "clang's own headers (stddef.h), which bindgen needs to read the FMI headers for Windows",
        stage: Stage::Cross,
        proof: Proof::Command(&["sh", "-c", "ls /usr/lib/llvm-*/lib/clang/*/include/stddef.h"]),
    },
    Requirement {
        package: "llvm-14",
        purpose: "llvm-lipo-14, which joins the two macOS slices into FMI 2.0's one universal darwin64 library",
        stage: Stage::Cross,
        proof: Proof::Program(crate::cross::LIPO),
    },
    Requirement {
        package: "wine64",
        purpose: "runs the Windows binaries: the tests and the C importer",
        stage: Stage::Cross,
        proof: Proof::File(crate::cross::WINE),
    },
    Requirement {
        package: "qemu-user-static",
        purpose: "runs the aarch64 binaries: the tests and the C importer",
        stage: Stage::Cross,
        proof: Proof::Program("qemu-aarch64-static"),
    },
    Requirement {
        package: "python3-venv",
        purpose: "the venv that holds fmpy, libcosimpy, Dask and pytest",
        stage: Stage::Test,
        proof: Proof::Command(&["python3", "-c", "import venv, ensurepip"]),
    },
    Requirement {
        package: "valgrind",
        purpose: "memcheck of the native test harness",
        stage: Stage::Test,
        proof: Proof::Program("valgrind"),
    },
];

/// The TrueType font of the demo's figure (package fonts-dejavu-core).
pub const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// The test suite's Python packages, one per line with an optional `==` pin: fmpy pinned to the version the FMU
/// was checked against, libcosimpy as a second importer, Dask and pyarrow for the sweeps.
const PYTHON_REQUIREMENTS: &str = "requirements.txt";

/// What `cargo xtask bench`, `cargo xtask analyse` and `cargo xtask sweep` need on top of [`PYTHON_REQUIREMENTS`].
const ANALYSIS_REQUIREMENTS: &str = "requirements-analysis.txt";

/// The distributions of a requirements file and their pins: `name[extras]==version`, comments and blank lines
/// skipped.
fn requirements(text: &str) -> Vec<(String, Option<String>)> {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            // The project's own package, installed editable from its folder, is the distribution the folder names.
            if let Some(path) = l.strip_prefix("-e ") {
                let name = path
                    .trim()
                    .trim_end_matches('/')
                    .rsplit('/')
                    .next()
                    .unwrap_or(path);
                return (name.to_owned(), None);
            }
            let (spec, pin) = match l.split_once("==") {
                Some((spec, pin)) => (spec, Some(pin.trim().to_owned())),
                None => (l, None),
            };
            let name = spec.split('[').next().unwrap_or(spec).trim().to_owned();
            (name, pin)
        })
        .collect()
}

/// A Python program that fails unless every distribution of the requirements file `file` is installed, at its
/// pinned version where it has one.
fn requirements_check(file: &str) -> String {
    let text = std::fs::read_to_string(root().join(file)).unwrap_or_default();
    let mut program = String::from("import importlib.metadata as m");
    for (name, pin) in requirements(&text) {
        match pin {
            Some(pin) => program.push_str(&format!("; assert m.version({name:?}) == {pin:?}")),
            None => program.push_str(&format!("; m.version({name:?})")),
        }
    }
    program
}

/// Whether `name` is a file clang-sys would load as libclang: `libclang`, an optional `-VERSION`, `.so`, and
/// an optional `.VERSION`, where a version is digits and dots (so `libclang-cpp.so.14` is not one).
pub fn is_loadable_libclang(name: &str) -> bool {
    let is_version = |s: &str| {
        !s.is_empty()
            && s.chars().all(|c| c.is_ascii_digit() || c == '.')
            && s.starts_with(|c: char| c.is_ascii_digit())
    };
    let Some(rest) = name.strip_prefix("libclang") else {
        return false;
    };
    let Some(at) = rest.find(".so") else {
        return false;
    };
    let (version, suffix) = (&rest[..at], &rest[at + 3..]);
    let version_ok = version.is_empty() || version.strip_prefix('-').is_some_and(is_version);
    let suffix_ok = suffix.is_empty() || suffix.strip_prefix('.').is_some_and(is_version);
    version_ok && suffix_ok
}

/// The directories clang-sys searches for libclang on Linux: `LIBCLANG_PATH`, `llvm-config --libdir`, then the
/// system library directories and every `/usr/lib/llvm-*/lib`.
fn libclang_directories() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(path) = std::env::var_os("LIBCLANG_PATH") {
        let path = PathBuf::from(path);
        // LIBCLANG_PATH may name the library itself.
        dirs.push(if path.is_file() {
            path.parent().map(Path::to_path_buf).unwrap_or_default()
        } else {
            path
        });
    }
    if let Ok(out) = Command::new("llvm-config").arg("--libdir").output() {
        if out.status.success() {
            dirs.push(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
        }
    }
    let children = |dir: &str, prefix: &str| -> Vec<PathBuf> {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
            .map(|e| e.path())
            .collect()
    };
    for dir in ["/usr/local/lib", "/usr/lib", "/usr/lib64"] {
        dirs.push(PathBuf::from(dir));
    }
    // Multiarch directories (/usr/lib/x86_64-linux-gnu, ...) and the versioned LLVM trees.
    dirs.extend(children("/usr/lib", "").into_iter().filter(|p| p.is_dir()));
    dirs.extend(
        children("/usr/lib", "llvm-")
            .into_iter()
            .chain(children("/usr/local", "llvm"))
            .map(|p| p.join("lib")),
    );
    dirs
}

fn libclang_present() -> bool {
    libclang_directories().iter().any(|dir| {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| is_loadable_libclang(&e.file_name().to_string_lossy()))
    })
}

fn succeeds(cmd: &mut Command) -> bool {
    cmd.output().map(|o| o.status.success()).unwrap_or(false)
}

impl Requirement {
    fn present(&self) -> bool {
        match self.proof {
            Proof::Libclang => libclang_present(),
            Proof::Program(p) => {
                succeeds(Command::new("sh").args(["-c", &format!("command -v {p}")]))
            }
            Proof::File(f) => Path::new(f).is_file(),
            Proof::Command([program, args @ ..]) => succeeds(Command::new(program).args(args)),
            Proof::Command([]) => true,
        }
    }

    fn proof(&self) -> String {
        match self.proof {
            Proof::Libclang => "a libclang clang-sys loads (libclang[-N].so[.N])".to_owned(),
            Proof::Program(p) => format!("`{p}` on the PATH"),
            Proof::File(f) => f.to_owned(),
            Proof::Command(c) => format!("`{}` succeeds", c.join(" ")),
        }
    }
}

fn apt_get(args: &[&str]) -> Result<(), String> {
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout.starts_with(b"0\n"))
        .unwrap_or(false);
    let mut cmd = if is_root {
        Command::new("apt-get")
    } else {
        let mut sudo = Command::new("sudo");
        sudo.arg("apt-get");
        sudo
    };
    run(cmd.args(args).env("DEBIAN_FRONTEND", "noninteractive"))
}

/// `apt-get install`, refreshing the package lists first if the install fails (a fresh machine has none).
fn apt_install(packages: &[&str]) -> Result<(), String> {
    let mut install = vec!["install", "-y", "-q", "--no-install-recommends"];
    install.extend_from_slice(packages);
    apt_get(&install).or_else(|_| apt_get(&["update", "-q"]).and_then(|()| apt_get(&install)))
}

/// Installs, in one apt call, every requirement of `stage` and the stages before it that is absent, and checks
/// afterwards that each is present by its proof.
pub fn system(stage: Stage) -> Result<(), String> {
    let missing: Vec<&Requirement> = REQUIREMENTS
        .iter()
        .filter(|r| stage.needs(r.stage) && !r.present())
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    for r in &missing {
        eprintln!(
            "xtask: {} is missing ({}): installing",
            r.package, r.purpose
        );
    }
    let packages: Vec<&str> = missing.iter().map(|r| r.package).collect();
    apt_install(&packages)?;
    // Installed yet not proved (a version too old): the machine's package lists may predate the update that has
    // it (a fresh image's lists do), so refresh them and install again, which upgrades.
    if missing.iter().any(|r| !r.present()) {
        apt_get(&["update", "-q"])?;
        apt_install(&packages)?;
    }
    match missing.iter().find(|r| !r.present()) {
        Some(r) => Err(format!(
            "{} was installed but {} is still absent",
            r.package,
            r.proof()
        )),
        None => Ok(()),
    }
}

/// `cargo xtask setup --check`: each requirement as present or absent; true when all are present.
pub fn check() -> bool {
    let mut all = true;
    for r in &REQUIREMENTS {
        let present = r.present();
        all &= present;
        println!(
            "{:8} {:18} {:?}: {} (proof: {})",
            if present { "present" } else { "absent" },
            r.package,
            r.stage,
            r.purpose,
            r.proof()
        );
    }
    for (file, stage) in [(PYTHON_REQUIREMENTS, "Test"), (MACOS_REQUIREMENTS, "Cross")] {
        let venv = venv_ready(&venv_python(), &requirements_check(file));
        all &= venv;
        println!(
            "{:8} {:18} {stage}: {file} (proof: each installed at its pin in .venv)",
            if venv { "present" } else { "absent" },
            ".venv",
        );
    }
    all
}

fn venv_python() -> PathBuf {
    root().join(".venv").join("bin").join("python")
}

fn venv_ready(python: &Path, check: &str) -> bool {
    succeeds(Command::new(python).args(["-c", check]))
}

fn pip_install(python: &Path, requirements: &str) -> Result<(), String> {
    run(Command::new(python)
        .args([
            "-m",
            "pip",
            "install",
            "-q",
            "--disable-pip-version-check",
            "-r",
        ])
        .arg(root().join(requirements)))
}

/// The project's `.venv` with [`PYTHON_REQUIREMENTS`], created on first use; returns its interpreter.
pub fn python_venv() -> Result<PathBuf, String> {
    system(Stage::Test)?;
    let python = venv_python();
    if !python.exists() {
        run(Command::new("python3")
            .arg("-m")
            .arg("venv")
            .arg(root().join(".venv")))?;
    }
    if !venv_ready(&python, &requirements_check(PYTHON_REQUIREMENTS)) {
        pip_install(&python, PYTHON_REQUIREMENTS)?;
    }
    Ok(python)
}

/// zig and cargo-zigbuild (PyPI, into `.venv` from [`MACOS_REQUIREMENTS`]), which link the macOS libraries.
pub struct Zig {
    /// The zig program, and its `lib/` (the macOS C headers, clang's own headers, libSystem.tbd).
    pub zig: PathBuf,
    pub lib: PathBuf,
    pub cargo_zigbuild: PathBuf,
}

/// The pinned zig (`ziglang`) and `cargo-zigbuild` the macOS builds were checked with.
const MACOS_REQUIREMENTS: &str = "requirements-macos.txt";

/// [`Zig`], installed into the project's venv on first use.
pub fn zig() -> Result<Zig, String> {
    let python = python_venv()?;
    if !venv_ready(&python, &requirements_check(MACOS_REQUIREMENTS)) {
        pip_install(&python, MACOS_REQUIREMENTS)?;
    }
    let out = Command::new(&python)
        .args([
            "-c",
            "import ziglang, os; print(os.path.dirname(ziglang.__file__))",
        ])
        .output()
        .map_err(|e| format!("{}: {e}", python.display()))?;
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let zig = Zig {
        zig: dir.join("zig"),
        lib: dir.join("lib"),
        cargo_zigbuild: python.with_file_name("cargo-zigbuild"),
    };
    for file in [
        &zig.zig,
        &zig.lib.join("libc/darwin/libSystem.tbd"),
        &zig.cargo_zigbuild,
    ] {
        if !file.exists() {
            return Err(format!(
                "{} is missing after installing {MACOS_REQUIREMENTS}",
                file.display()
            ));
        }
    }
    Ok(zig)
}

/// The venv of [`python_venv`] with the benchmark's and the analysis's packages too.
pub fn bench_venv() -> Result<PathBuf, String> {
    let python = python_venv()?;
    if !venv_ready(&python, &requirements_check(ANALYSIS_REQUIREMENTS)) {
        pip_install(&python, ANALYSIS_REQUIREMENTS)?;
    }
    Ok(python)
}

#[cfg(test)]
mod tests {
    use super::{is_loadable_libclang, requirements};

    #[test]
    fn the_requirements_files_name_their_distributions_and_pins() {
        let parsed =
            requirements("# a comment\nfmpy==0.3.32  # pinned\n\ndask[distributed]\nnumpy\n");
        let want = [("fmpy", Some("0.3.32")), ("dask", None), ("numpy", None)]
            .map(|(n, p)| (n.to_owned(), p.map(str::to_owned)));
        assert_eq!(parsed, want);
        let ours =
            requirements(&std::fs::read_to_string(crate::root().join("requirements.txt")).unwrap());
        assert!(ours.contains(&("fmpy".to_owned(), Some("0.3.32".to_owned()))));
        // The project's Python package, editable from its folder, checked by its distribution's name.
        assert!(ours.contains(&("casterwheel".to_owned(), None)));
        assert_eq!(
            requirements("-e ./python/casterwheel/\n"),
            [("casterwheel".to_owned(), None)]
        );
    }

    #[test]
    fn only_the_c_api_counts_as_libclang() {
        let present = |names: &[&str]| names.iter().any(|n| is_loadable_libclang(n));
        assert!(!present(&["libclang-cpp.so.14"]));
        assert!(!present(&[
            "libclang-cpp.so",
            "libclang-cpp.so.14.0",
            "libclangBasic.a"
        ]));
        assert!(!present(&["libclang.a", "libclang-14.a", "libclang.so.x"]));
        assert!(present(&["libclang-cpp.so.14", "libclang.so.1"]));
        assert!(present(&["libclang-14.so.1"]));
        assert!(present(&["libclang.so"]));
        assert!(present(&["libclang-14.so"]));
        assert!(present(&["libclang-14.0.6.so.14.0.6"]));
    }
}

//! `cargo xtask bundle [--platforms all|NAME,...]`: the FMU archives (FMI 2.0 §2.3) of the workspace's FMUs, the
//! caster wheel and the strut: modelDescription.xml at the top, the shared library under
//! `binaries/linux64/<modelIdentifier>.so`, and `documentation/index.html`. Each also as an FMI 3.0 archive
//! (§2.5) in `target/fmu/fmi3/`: the description its build generated (the runtime's codegen writes it from the
//! FMI 2.0 one and the FMU's declaration into the build's `OUT_DIR`), the same library under
//! `binaries/x86_64-linux/`. With `--platforms` the archives also carry the libraries of the other platforms of
//! `cross.rs` (`win64`, `aarch64-linux`, `aarch64-darwin`, `x86_64-darwin`; FMI 2.0's one `darwin64` folder holds a
//! universal library of both macOS slices). Then the coupled systems of `systems.rs` beside them.

use std::io::Write as _;
use std::path::PathBuf;

use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

use crate::cross::{self, Platform, LINUX64};
use crate::{cargo, docs, macho, output_dir, root, setup, systems};

/// One FMU of the workspace: its package, the folder of its modelDescription.xml, its library's crate name, and
/// whether its documentation page is the caster wheel's (with the analysis figures) or the generic one.
pub struct FmuCrate {
    package: &'static str,
    dir: &'static str,
    /// The shared library's stem.
    pub library: &'static str,
    caster_page: bool,
}

/// Every FMU the bundle writes, the caster wheel's first.
pub const FMUS: [FmuCrate; 4] = [
    FmuCrate {
        package: "caster-wheel",
        dir: "",
        library: "caster_wheel",
        caster_page: true,
    },
    FmuCrate {
        package: "strut",
        dir: "strut",
        library: "strut",
        caster_page: false,
    },
    FmuCrate {
        package: "trolley",
        dir: "trolley",
        library: "trolley",
        caster_page: false,
    },
    FmuCrate {
        package: "car",
        dir: "car",
        library: "car",
        caster_page: false,
    },
];

/// Builds the release cdylibs of every FMU in one cargo call and writes `target/fmu/<modelIdentifier>.fmu` for
/// each; returns the caster wheel's path (the others sit beside it).
pub fn bundle() -> Result<PathBuf, String> {
    Ok(bundle_all()?.remove(0))
}

/// [`bundle`], returning every FMU's path, the caster wheel's first.
pub fn bundle_all() -> Result<Vec<PathBuf>, String> {
    bundle_for(&[LINUX64])
}

/// [`bundle_all`] with the libraries of every platform in `platforms` (the host's first) in each archive.
pub fn bundle_for(platforms: &[Platform]) -> Result<Vec<PathBuf>, String> {
    setup::system(setup::Stage::Build)?;
    let mut build = cargo();
    build.args(["build", "--quiet", "--release", "--lib"]);
    for fmu in &FMUS {
        build.args(["--package", fmu.package]);
    }
    let out_dirs = build_script_out_dirs(&mut build)?;
    let packages: Vec<(&str, String)> = FMUS
        .iter()
        .map(|f| Ok((f.package, description(f)?.model_identifier)))
        .collect::<Result<_, String>>()?;
    for platform in platforms.iter().filter(|p| p.target.is_some()) {
        setup::system(setup::Stage::Cross)?;
        let started = std::time::Instant::now();
        cross::build(platform, &packages)?;
        eprintln!(
            "xtask: built the {} libraries in {:.0} s",
            platform.name,
            started.elapsed().as_secs_f64()
        );
    }
    let fmus: Vec<PathBuf> = FMUS
        .iter()
        .map(|f| package(f, platforms, &out_dirs))
        .collect::<Result<_, _>>()?;
    systems::write_systems(&output_dir("fmu")?)?;
    Ok(fmus)
}

/// Runs `build` (a `cargo build`) with JSON messages and returns the `OUT_DIR` of every build script it ran or
/// found fresh: where each FMU's build wrote its generated FMI 3.0 description.
fn build_script_out_dirs(build: &mut std::process::Command) -> Result<Vec<PathBuf>, String> {
    build.arg("--message-format=json-render-diagnostics");
    eprintln!("xtask: {build:?}");
    let output = build
        .current_dir(root())
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot start cargo build: {e}"))?;
    if !output.status.success() {
        return Err(format!("cargo build failed with {}", output.status));
    }
    const KEY: &str = "\"out_dir\":\"";
    Ok(String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter(|l| l.contains("\"reason\":\"build-script-executed\""))
        .filter_map(|l| {
            let from = l.find(KEY)? + KEY.len();
            let len = l[from..].find('"')?;
            Some(PathBuf::from(l[from..from + len].replace("\\\\", "\\")))
        })
        .collect())
}

/// The FMI 3.0 description the build of `package` generated, from the build scripts' `out_dirs`.
fn fmi3_description(package: &str, out_dirs: &[PathBuf]) -> Result<String, String> {
    let prefix = format!("{package}-");
    let dir = out_dirs
        .iter()
        .find(|d| {
            d.parent()
                .and_then(|p| p.file_name())
                .is_some_and(|n| n.to_string_lossy().starts_with(&prefix))
        })
        .ok_or_else(|| format!("the build ran no build script of {package}"))?;
    let path = dir.join("fmi3").join("modelDescription.xml");
    std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The FMU's modelDescription.xml, as text.
fn xml(fmu: &FmuCrate) -> Result<String, String> {
    let path = root().join(fmu.dir).join("modelDescription.xml");
    std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
}

/// What the documentation and the builds read of the FMU's modelDescription.xml.
fn description(fmu: &FmuCrate) -> Result<docs::ModelDescription, String> {
    docs::ModelDescription::parse(&xml(fmu)?)
}

/// One library of an archive: its binaries/ folder, its extension, its bytes.
type Library = (&'static str, &'static str, Vec<u8>);

/// Each binaries/ folder of an archive with its library: a folder two platforms share (FMI 2.0's darwin64) holds
/// one universal library of both.
fn by_folder(
    binaries: &[(Platform, Vec<u8>)],
    folder: fn(&Platform) -> &'static str,
) -> Result<Vec<Library>, String> {
    let mut out: Vec<(&'static str, &'static str, Vec<&[u8]>)> = Vec::new();
    for (p, bytes) in binaries {
        match out.iter_mut().find(|(f, _, _)| *f == folder(p)) {
            Some((_, _, slices)) => slices.push(bytes),
            None => out.push((folder(p), p.extension(), vec![bytes])),
        }
    }
    out.into_iter()
        .map(|(f, ext, slices)| {
            let bytes = match slices.as_slice() {
                [one] => one.to_vec(),
                _ => cross::universal(&slices)?,
            };
            Ok((f, ext, bytes))
        })
        .collect()
}

fn package(
    fmu: &FmuCrate,
    platforms: &[Platform],
    out_dirs: &[PathBuf],
) -> Result<PathBuf, String> {
    let xml = xml(fmu)?;
    let description = docs::ModelDescription::parse(&xml)?;
    let binaries: Vec<(Platform, Vec<u8>)> = platforms
        .iter()
        .map(|p| {
            let library = p.release_dir().join(p.library_file(fmu.library));
            let bytes =
                std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
            if p.darwin() {
                let finished = macho::finish(&bytes, &description.model_identifier)
                    .map_err(|e| format!("{}: {e}", library.display()))?;
                return Ok((*p, finished));
            }
            Ok((*p, bytes))
        })
        .collect::<Result<_, String>>()?;
    // The analysis figures committed under docs/analysis (made by `cargo xtask analyse`) go into the caster
    // wheel's documentation next to the page that shows them.
    let figure_dir = root().join("docs").join("analysis");
    let mut figures: Vec<(String, Vec<u8>)> = if fmu.caster_page {
        std::fs::read_dir(&figure_dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "png"))
            .filter_map(|p| {
                Some((
                    p.file_name()?.to_string_lossy().into_owned(),
                    std::fs::read(&p).ok()?,
                ))
            })
            .collect()
    } else {
        Vec::new()
    };
    figures.sort();
    let names: Vec<&str> = figures.iter().map(|(n, _)| n.as_str()).collect();
    let html = if fmu.caster_page {
        docs::index_html(&description, &names)
    } else {
        docs::generic_index_html(&description)
    };

    let id = &description.model_identifier;
    // The licence texts where FMI 3.0 puts them (documentation/licenses/), in both archives.
    let licences: Vec<(String, Vec<u8>)> = ["LICENSE-MIT", "LICENSE-APACHE"]
        .iter()
        .map(|name| {
            let path = root().join(name);
            std::fs::read(&path)
                .map(|bytes| (format!("licenses/{name}"), bytes))
                .map_err(|e| format!("{}: {e}", path.display()))
        })
        .collect::<Result<_, String>>()?;
    let documentation: Vec<(String, &[u8])> =
        std::iter::once(("index.html".to_owned(), html.as_bytes()))
            .chain(figures.iter().map(|(n, b)| (n.clone(), b.as_slice())))
            .chain(licences.iter().map(|(n, b)| (n.clone(), b.as_slice())))
            .map(|(n, b)| (format!("documentation/{n}"), b))
            .collect();
    let archive = |xml: &str, folder: fn(&Platform) -> &'static str, dir: PathBuf| {
        let libraries = by_folder(&binaries, folder)?;
        let mut entries: Vec<(String, &[u8])> =
            vec![("modelDescription.xml".to_owned(), xml.as_bytes())];
        for (f, ext, bytes) in &libraries {
            entries.push((format!("binaries/{f}/{id}.{ext}"), bytes.as_slice()));
        }
        entries.extend(documentation.iter().cloned());
        write_fmu(&dir, id, &entries)
    };
    let fmi3 = fmi3_description(fmu.package, out_dirs)?;
    archive(&fmi3, |p| p.fmi3, output_dir("fmu/fmi3")?)?;
    archive(&xml, |p| p.fmi2, output_dir("fmu")?)
}

/// Writes `dir/<id>.fmu` from `entries` (name, bytes).
fn write_fmu(
    dir: &std::path::Path,
    id: &str,
    entries: &[(String, &[u8])],
) -> Result<PathBuf, String> {
    let fmu = dir.join(format!("{id}.fmu"));
    // Written aside and renamed, so an importer never sees half an archive.
    let partial = dir.join(format!(".{id}.fmu.partial"));
    write_zip(&partial, entries).map_err(|e| format!("{}: {e}", partial.display()))?;
    std::fs::rename(&partial, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    eprintln!(
        "xtask: wrote {} ({} bytes)",
        fmu.display(),
        std::fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0)
    );
    Ok(fmu)
}

pub fn write_zip(
    path: &std::path::Path,
    entries: &[(String, &[u8])],
) -> Result<(), Box<dyn std::error::Error>> {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path)?);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    zip.finish()?;
    Ok(())
}

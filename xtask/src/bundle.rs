//! `cargo xtask bundle`: the FMU archives (FMI 2.0 §2.3) of the workspace's FMUs, the caster wheel and the strut:
//! modelDescription.xml at the top, the shared library under `binaries/linux64/<modelIdentifier>.so`, and
//! `documentation/index.html`. The caster wheel also as an FMI 3.0 archive (§2.5) in `target/fmu/fmi3/`: the
//! description `fmi3_xml.rs` derives, the same library under `binaries/x86_64-linux/`. Then the coupled systems
//! of `systems.rs` beside them.

use std::io::Write as _;
use std::path::PathBuf;

use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

use crate::{cargo, docs, fmi3_xml, output_dir, root, run, setup, systems, target_dir};

/// One FMU of the workspace: its package, the folder of its modelDescription.xml, its library's name, and whether
/// its documentation page is the caster wheel's (with the analysis figures) or the generic one.
struct FmuCrate {
    package: &'static str,
    dir: &'static str,
    library: &'static str,
    caster_page: bool,
    /// Whether the library also exports FMI 3.0 (and the FMU is packaged a second time for it).
    fmi3: bool,
}

const FMUS: [FmuCrate; 2] = [
    FmuCrate {
        package: "caster-wheel",
        dir: "",
        library: "libcaster_wheel.so",
        caster_page: true,
        fmi3: true,
    },
    FmuCrate {
        package: "strut",
        dir: "strut",
        library: "libstrut.so",
        caster_page: false,
        fmi3: false,
    },
];

/// Builds the release cdylibs of every FMU in one cargo call and writes `target/fmu/<modelIdentifier>.fmu` for
/// each; returns the caster wheel's path (the others sit beside it).
pub fn bundle() -> Result<PathBuf, String> {
    Ok(bundle_all()?.remove(0))
}

/// [`bundle`], returning every FMU's path, the caster wheel's first.
pub fn bundle_all() -> Result<Vec<PathBuf>, String> {
    setup::system(setup::Stage::Build)?;
    let mut build = cargo();
    build.args(["build", "--quiet", "--release", "--lib"]);
    for fmu in &FMUS {
        build.args(["--package", fmu.package]);
    }
    run(&mut build)?;
    let fmus: Vec<PathBuf> = FMUS.iter().map(package).collect::<Result<_, _>>()?;
    systems::write_systems(&output_dir("fmu")?)?;
    Ok(fmus)
}

fn package(fmu: &FmuCrate) -> Result<PathBuf, String> {
    let xml_path = root().join(fmu.dir).join("modelDescription.xml");
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let description = docs::ModelDescription::parse(&xml)?;
    let library = target_dir().join("release").join(fmu.library);
    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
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
    let documentation: Vec<(String, &[u8])> =
        std::iter::once(("index.html".to_owned(), html.as_bytes()))
            .chain(figures.iter().map(|(n, b)| (n.clone(), b.as_slice())))
            .map(|(n, b)| (format!("documentation/{n}"), b))
            .collect();
    let archive = |xml: &str, platform: &str, dir: PathBuf| {
        let mut entries: Vec<(String, &[u8])> = vec![
            ("modelDescription.xml".to_owned(), xml.as_bytes()),
            (format!("binaries/{platform}/{id}.so"), &binary),
        ];
        entries.extend(documentation.iter().cloned());
        write_fmu(&dir, id, &entries)
    };
    if fmu.fmi3 {
        let fmi3 = fmi3_xml::from_fmi2(&xml)?;
        archive(&fmi3, "x86_64-linux", output_dir("fmu/fmi3")?)?;
    }
    archive(&xml, "linux64", output_dir("fmu")?)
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

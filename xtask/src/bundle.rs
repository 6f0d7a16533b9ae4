//! `cargo xtask bundle`: the FMU archive (FMI 2.0 §2.3): modelDescription.xml at the top, the shared library
//! under `binaries/linux64/<modelIdentifier>.so`, and `documentation/index.html`.

use std::io::Write as _;
use std::path::PathBuf;

use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

use crate::{cargo, docs, output_dir, root, run, setup, target_dir};

/// Builds the release cdylib and writes `target/fmu/<modelIdentifier>.fmu`; returns its path.
pub fn bundle() -> Result<PathBuf, String> {
    setup::system(setup::Stage::Build)?;
    run(cargo().args([
        "build",
        "--quiet",
        "--release",
        "--package",
        "caster-wheel",
        "--lib",
    ]))?;
    let xml_path = root().join("modelDescription.xml");
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let description = docs::ModelDescription::parse(&xml)?;
    let library = target_dir().join("release").join("libcaster_wheel.so");
    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    // The analysis figures committed under docs/analysis (made by `cargo xtask analyse`) go into the FMU's
    // documentation next to the page that shows them.
    let figure_dir = root().join("docs").join("analysis");
    let mut figures: Vec<(String, Vec<u8>)> = std::fs::read_dir(&figure_dir)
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
        .collect();
    figures.sort();
    let names: Vec<&str> = figures.iter().map(|(n, _)| n.as_str()).collect();
    let html = docs::index_html(&description, &names);

    let id = &description.model_identifier;
    let mut entries: Vec<(String, &[u8])> = vec![
        ("modelDescription.xml".to_owned(), xml.as_bytes()),
        (format!("binaries/linux64/{id}.so"), &binary),
        ("documentation/index.html".to_owned(), html.as_bytes()),
    ];
    entries.extend(
        figures
            .iter()
            .map(|(n, b)| (format!("documentation/{n}"), b.as_slice())),
    );
    let dir = output_dir("fmu")?;
    let fmu = dir.join(format!("{id}.fmu"));
    // Written aside and renamed, so an importer never sees half an archive.
    let partial = dir.join(format!(".{id}.fmu.partial"));
    write_zip(&partial, &entries).map_err(|e| format!("{}: {e}", partial.display()))?;
    std::fs::rename(&partial, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    eprintln!(
        "xtask: wrote {} ({} bytes)",
        fmu.display(),
        std::fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0)
    );
    Ok(fmu)
}

fn write_zip(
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

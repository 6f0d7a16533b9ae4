//! The build-time part of the runtime: reads an FMU crate's `modelDescription.xml`, checks it against the FMI 2.0
//! rules the runtime relies on and against the FMU's [`Declaration`], and generates from the two the Rust side of
//! the variables and the FMI 3.0 description, so that the XML, the code and the other standard's description
//! cannot drift. The FMU crate matches the generated enums exhaustively in its adapter: a variable the model does
//! not know, or a model variable missing from the XML, fails its build there.
//!
//! - [`xml`]: the element tree and the codegen's one way to fail;
//! - [`rules`]: the variables and their FMI 2.0 rules;
//! - [`structure`]: `<ModelStructure>` against the rules and the declaration;
//! - [`emit`]: writes `variables.rs`;
//! - [`fmi3`]: the FMI 3.0 modelDescription, and its check.
//!
//! Call [`generate`] from the FMU crate's `build.rs`; the generated files are `$OUT_DIR/variables.rs` and, for an
//! FMU with an FMI 3.0 interface, `$OUT_DIR/fmi3/modelDescription.xml`.

mod emit;
mod fmi3;
mod rules;
mod structure;
mod xml;

use std::path::{Path, PathBuf};

pub use crate::description::{Declaration, Dependencies, Fmi3, Structure};
use xml::{fail, parse};

/// What the codegen makes of one description: the Rust side and, when declared, the FMI 3.0 description.
#[derive(Debug)]
pub struct Generated {
    /// `variables.rs`.
    pub rust: String,
    /// The FMI 3.0 modelDescription.xml.
    pub fmi3: Option<String>,
}

/// The Rust side and the FMI 3.0 description of `xml` (read from `xml_path`, which the generated code includes;
/// the FMI 3.0 description is included from `fmi3_path`) after checking it and its ModelStructure against
/// `declaration`. A description that breaks a rule panics with a message that starts with
/// "modelDescription.xml: " and names what is wrong: in a build script, that fails the build with the message;
/// no other panic may come out of here, whatever `xml` holds (the `model_description` fuzz target checks it).
pub fn check_and_generate(
    xml: &str,
    xml_path: &Path,
    fmi3_path: &Path,
    declaration: &Declaration,
) -> Generated {
    let root = parse(xml);
    if root.name != "fmiModelDescription" || root.attr("fmiVersion") != Some("2.0") {
        fail("the root must be <fmiModelDescription fmiVersion=\"2.0\">");
    }
    let vars = rules::collect_variables(&root);
    structure::check_model_structure(&root, &vars, &declaration.structure);
    let rust = emit::generate_code(
        &root,
        &vars,
        declaration,
        xml_path,
        declaration.fmi3.map(|_| fmi3_path),
    );
    let fmi3 = declaration.fmi3.map(|_| {
        let text = fmi3::description(&root, &vars, declaration);
        fmi3::check(&text, declaration);
        text
    });
    Generated { rust, fmi3 }
}

/// Reads `$CARGO_MANIFEST_DIR/modelDescription.xml`, checks it against `declaration`, and writes
/// `$OUT_DIR/variables.rs` and, for an FMU with an FMI 3.0 interface, `$OUT_DIR/fmi3/modelDescription.xml`
/// (which `cargo xtask bundle` packages). Fails the build with a message naming what is wrong.
pub fn generate(declaration: &Declaration) {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let xml_path = manifest.join("modelDescription.xml");
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path)
        .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", xml_path.display())));
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let fmi3_path = out.join("fmi3").join("modelDescription.xml");
    let generated = check_and_generate(&xml, &xml_path, &fmi3_path, declaration);
    let write = |path: &Path, text: &str| {
        std::fs::create_dir_all(path.parent().unwrap_or(&out))
            .and_then(|()| std::fs::write(path, text))
            .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
    };
    write(&out.join("variables.rs"), &generated.rust);
    if let Some(fmi3) = &generated.fmi3 {
        write(&fmi3_path, fmi3);
    }
}

#[cfg(test)]
mod tests;

/// The whole `build.rs` of an FMU crate laid out as the template (docs/architecture.md, "Adding an FMU"): the
/// declaration in `src/fmu/declaration.rs`, handed to [`generate`] beside `modelDescription.xml`.
#[macro_export]
macro_rules! fmu_build_script {
    () => {
        /// The FMU's declaration beside the XML.
        #[path = "src/fmu/declaration.rs"]
        mod declaration;

        fn main() {
            println!("cargo:rerun-if-changed=build.rs");
            println!("cargo:rerun-if-changed=src/fmu/declaration.rs");
            $crate::codegen::generate(&declaration::DECLARATION);
        }
    };
}

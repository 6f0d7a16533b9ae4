//! Generates the Rust side of modelDescription.xml (value references, start values, the DefaultExperiment) and
//! the FMI 3.0 description with the runtime's build-time part, which also checks the XML: the legal
//! causality/variability/initial combinations, units, the ModelStructure sets, and the dependencies against the
//! declaration in `src/fmu/declaration.rs`.

/// The FMU's declaration beside the XML.
#[path = "src/fmu/declaration.rs"]
mod declaration;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/fmu/declaration.rs");
    fmi_runtime::codegen::generate(&declaration::DECLARATION);
}

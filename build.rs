//! Generates the Rust side of modelDescription.xml (value references, start values, the DefaultExperiment) with
//! the runtime's build-time part, which also checks the XML: the legal causality/variability/initial
//! combinations, units, the ModelStructure sets, and the dependencies against `src/fmu/structure.rs`.

/// The statement of the model's structure that `<ModelStructure>` must match.
#[path = "src/fmu/structure.rs"]
mod structure;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/fmu/structure.rs");
    fmi_runtime::codegen::generate(
        "CasterWheel",
        fmi_runtime::codegen::Structure {
            continuous_time: structure::CONTINUOUS_TIME,
            initialization: structure::INITIALIZATION,
        },
    );
}

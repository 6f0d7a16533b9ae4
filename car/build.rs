//! Generates the Rust side of modelDescription.xml and the FMI 3.0 description with the runtime's build-time
//! part, which checks the XML and its ModelStructure against the declaration in `src/fmu/declaration.rs`.

fmi_runtime::fmu_build_script!();

//! Generates the Rust side of modelDescription.xml (value references, start values, the DefaultExperiment) and
//! the FMI 3.0 description with the runtime's build-time part, which also checks the XML: the legal
//! causality/variability/initial combinations, units, the ModelStructure sets, and the dependencies against the
//! declaration in `src/fmu/declaration.rs`.

fmi_runtime::fmu_build_script!();

//! Generates the Rust side of modelDescription.xml and the FMI 3.0 description with the runtime's build-time
//! part, which checks the XML and its ModelStructure against the declaration below.

use fmi_runtime::{Declaration, Fmi3, Structure};

/// The strut's declaration: what each output and initial unknown depends on (only the acceleration is fed
/// through from the force), no event indicators, and an FMI 3.0 Co-Simulation interface without Event Mode (the
/// strut has no events to stop at).
const DECLARATION: Declaration = Declaration {
    model_identifier: "Strut",
    structure: Structure {
        continuous_time: &[("y", &[]), ("V_y", &[]), ("a_y", &["F_y"]), ("V", &[])],
        initialization: &[
            ("a_y", &["m_s", "k_s", "c_s", "F_y", "y", "V_y"]),
            ("V", &["speed"]),
        ],
    },
    event_indicators: &[],
    fmi3: Some(Fmi3 {
        event_mode: false,
        intermediate_update: false,
    }),
};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    fmi_runtime::codegen::generate(&DECLARATION);
}

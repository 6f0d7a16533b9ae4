//! The strut's declaration beside modelDescription.xml: what each output and initial unknown depends on, and its
//! FMI 3.0 interface. `build.rs` includes this file and hands it to the runtime's codegen, which checks the XML's
//! `<ModelStructure>` against it and generates the FMI 3.0 description from the two.

use fmi_runtime::{Declaration, Fmi3, Structure};

/// The strut's declaration: what each output and initial unknown depends on (only the acceleration is fed
/// through from the force), no event indicators, and an FMI 3.0 Co-Simulation interface without Event Mode (the
/// strut has no events to stop at).
pub const DECLARATION: Declaration = Declaration {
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

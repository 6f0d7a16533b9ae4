//! Generates the Rust side of modelDescription.xml with the runtime's build-time part, which checks the XML and
//! its ModelStructure against the statement below.

/// What each output and initial unknown depends on. Only the acceleration is fed through from the force.
const CONTINUOUS_TIME: fmi_runtime::codegen::Dependencies =
    &[("y", &[]), ("V_y", &[]), ("a_y", &["F_y"]), ("V", &[])];
const INITIALIZATION: fmi_runtime::codegen::Dependencies = &[
    ("a_y", &["m_s", "k_s", "c_s", "F_y", "y", "V_y"]),
    ("V", &["speed"]),
];

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    fmi_runtime::codegen::generate(
        "Strut",
        fmi_runtime::codegen::Structure {
            continuous_time: CONTINUOUS_TIME,
            initialization: INITIALIZATION,
        },
    );
}

//! The trolley's declaration beside modelDescription.xml: what each output and initial unknown depends on, and
//! its FMI 3.0 interface. `build.rs` includes this file and hands it to the runtime's codegen, which checks the
//! XML's `<ModelStructure>` against it and generates the FMI 3.0 description from the two.

use fmi_runtime::{Declaration, Fmi3, Structure};

/// The casters' loads, the inputs.
const LOADS: &[&str] = &["F_x_1", "F_y_1", "T_z_1", "F_x_2", "F_y_2", "T_z_2"];

/// What the tug's path and a pin's place give a pin's velocity at the start.
const PIN_VELOCITY: &[&str] = &[
    "speed",
    "turn_curvature",
    "turn_start",
    "turn_ramp",
    "d",
    "w",
    "theta",
    "theta_dot",
];

/// What the yaw acceleration, and so the pins' accelerations, depend on at the start: everything.
const PIN_ACCELERATION: &[&str] = &[
    "m_b",
    "b",
    "I_b",
    "c",
    "C_a",
    "d",
    "w",
    "speed",
    "turn_curvature",
    "turn_start",
    "turn_ramp",
    "F_x_1",
    "F_y_1",
    "T_z_1",
    "F_x_2",
    "F_y_2",
    "T_z_2",
    "theta",
    "theta_dot",
];

/// The trolley's declaration: the pins' accelerations are fed through from the loads (the yaw acceleration
/// contains them), nothing else is; no event indicators; an FMI 3.0 Co-Simulation interface without Event Mode.
pub const DECLARATION: Declaration = Declaration {
    model_identifier: "Trolley",
    structure: Structure {
        continuous_time: &[
            ("theta", &[]),
            ("theta_dot", &[]),
            ("V_1", &[]),
            ("V_y_1", &[]),
            ("a_x_1", LOADS),
            ("a_y_1", LOADS),
            ("theta_1", &[]),
            ("theta_dot_1", &[]),
            ("V_2", &[]),
            ("V_y_2", &[]),
            ("a_x_2", LOADS),
            ("a_y_2", LOADS),
            ("theta_2", &[]),
            ("theta_dot_2", &[]),
            ("F_a", &[]),
            ("x_H", &[]),
            ("y_H", &[]),
        ],
        initialization: &[
            ("V_1", PIN_VELOCITY),
            ("V_y_1", PIN_VELOCITY),
            ("a_x_1", PIN_ACCELERATION),
            ("a_y_1", PIN_ACCELERATION),
            ("theta_1", &["theta"]),
            ("theta_dot_1", &["theta_dot"]),
            ("V_2", PIN_VELOCITY),
            ("V_y_2", PIN_VELOCITY),
            ("a_x_2", PIN_ACCELERATION),
            ("a_y_2", PIN_ACCELERATION),
            ("theta_2", &["theta"]),
            ("theta_dot_2", &["theta_dot"]),
            (
                "F_a",
                &[
                    "c",
                    "C_a",
                    "speed",
                    "turn_curvature",
                    "turn_start",
                    "turn_ramp",
                    "theta",
                    "theta_dot",
                ],
            ),
            ("x_H", &[]),
            ("y_H", &[]),
        ],
    },
    event_indicators: &[],
    fmi3: Some(Fmi3 {
        event_mode: false,
        intermediate_update: false,
    }),
};

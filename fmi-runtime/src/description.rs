//! What an FMU declares about itself: the [`Declaration`] its `build.rs` hands the codegen beside
//! modelDescription.xml, and the [`Description`] the codegen generates from both for the runtime. Plain data, so
//! that the build script (feature `build`) and the FMU's library (feature `ffi`) share one definition.

/// What each unknown depends on, by variable name: the FMU's statement of its structure, which
/// `<ModelStructure>` must match.
pub type Dependencies = &'static [(&'static str, &'static [&'static str])];

/// The model's structure: what the outputs and state derivatives depend on between events (knowns: inputs and
/// continuous states), and what the initial unknowns depend on in Initialization Mode (knowns: inputs,
/// parameters and initial="exact" variables).
#[derive(Clone, Copy, Debug)]
pub struct Structure {
    /// Outputs and derivatives.
    pub continuous_time: Dependencies,
    /// InitialUnknowns.
    pub initialization: Dependencies,
}

/// What the FMI 3.0 front end offers beyond FMI 2.0's Co-Simulation, which the FMI 3.0 description declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fmi3 {
    /// Co-Simulation steps stop at the model's events: `hasEventMode` and `mightReturnEarlyFromDoStep`.
    pub event_mode: bool,
    /// The intermediate-update callback is called at events inside a step: `providesIntermediateUpdate` and
    /// `canReturnEarlyAfterIntermediateUpdate`.
    pub intermediate_update: bool,
}

/// The one declaration of an FMU besides its FMI 2.0 modelDescription.xml: together they generate the Rust
/// side, the FMI 2.0 checks and the FMI 3.0 description.
#[derive(Clone, Copy, Debug)]
pub struct Declaration {
    /// `modelIdentifier`: the name of the shared library.
    pub model_identifier: &'static str,
    /// What `<ModelStructure>` must say.
    pub structure: Structure,
    /// The event indicators (name, description), in the model's order: FMI 3.0 declares them as variables.
    /// There are as many as the XML's `numberOfEventIndicators`.
    pub event_indicators: &'static [(&'static str, &'static str)],
    /// The FMI 3.0 interface, when the FMU offers one.
    pub fmi3: Option<Fmi3>,
}

/// The type of a variable, as far as the runtime checks it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    /// `Real` (FMI 3.0: `Float64`).
    Real,
    /// `Integer` (FMI 3.0: `Int32`).
    Integer,
}

impl ValueType {
    /// The FMI 2.0 name.
    pub const fn name(self) -> &'static str {
        match self {
            ValueType::Real => "Real",
            ValueType::Integer => "Integer",
        }
    }
}

/// `initial` of FMI 2.0 §2.2.7, the attribute or the standard's default for the causality and variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess an iteration starts from.
    Approx,
    /// Computed from other variables.
    Calculated,
}

/// One variable of modelDescription.xml: what the runtime needs to check a set, a read or an input derivative
/// before the model sees it, and to name the variable in a refusal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variable {
    /// The name.
    pub name: &'static str,
    /// The value reference.
    pub vr: u32,
    /// The type.
    pub value_type: ValueType,
    /// The causality.
    pub causality: crate::Causality,
    /// The variability.
    pub variability: crate::Variability,
    /// `initial` (none for inputs and the independent variable).
    pub initial: Option<Initial>,
}

/// The facts of modelDescription.xml the runtime acts on, generated as `DESCRIPTION` in `variables.rs`.
#[derive(Clone, Copy, Debug)]
pub struct Description {
    /// The GUID (FMI 2.0) or instantiation token (FMI 3.0).
    pub guid: &'static str,
    /// `modelIdentifier`.
    pub model_identifier: &'static str,
    /// Whether the FMU offers Model Exchange as well as Co-Simulation.
    pub model_exchange: bool,
    /// Number of continuous states.
    pub states: usize,
    /// Number of event indicators.
    pub event_indicators: usize,
    /// The largest value reference of modelDescription.xml: FMI 3.0 numbers `time` and the event indicators
    /// after it ([`Description::time_vr`]).
    pub last_value_reference: u32,
    /// The highest order of input derivatives the FMU takes in Co-Simulation (`canInterpolateInputs`: 1).
    pub max_input_derivative_order: i32,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: i32,
    /// The DefaultExperiment's start time, s.
    pub default_start_time: f64,
    /// The DefaultExperiment's tolerance.
    pub default_tolerance: f64,
    /// The FMI 3.0 interface, when the FMU offers one.
    pub fmi3: Option<Fmi3>,
    /// Every variable of modelDescription.xml, ordered by value reference and then type.
    pub variables: &'static [Variable],
}

impl Description {
    /// The variable of this type with value reference `vr`.
    pub fn variable(&self, vr: u32, value_type: ValueType) -> Option<&'static Variable> {
        let variables = self.variables;
        let first = variables.partition_point(|v| v.vr < vr);
        variables[first..]
            .iter()
            .take_while(|v| v.vr == vr)
            .find(|v| v.value_type == value_type)
    }

    /// FMI 3.0's value reference of `time`: the one after the description's last.
    pub const fn time_vr(&self) -> u32 {
        self.last_value_reference + 1
    }

    /// FMI 3.0's value reference of event indicator `i`: after `time`.
    pub const fn event_indicator_vr(&self, i: usize) -> u32 {
        self.time_vr() + 1 + i as u32
    }

    /// The index of the event indicator with FMI 3.0 value reference `vr`, if it is one.
    pub const fn event_indicator_index(&self, vr: u32) -> Option<usize> {
        let first = self.time_vr() + 1;
        if vr >= first && ((vr - first) as usize) < self.event_indicators {
            Some((vr - first) as usize)
        } else {
            None
        }
    }

    /// Whether Co-Simulation steps may stop at events (FMI 3.0 `hasEventMode`).
    pub const fn has_event_mode(&self) -> bool {
        matches!(
            self.fmi3,
            Some(Fmi3 {
                event_mode: true,
                ..
            })
        )
    }
}

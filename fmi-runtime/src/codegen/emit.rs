//! The Rust side of the description: `variables.rs`, with the value references, the enums of the variables and
//! the runtime's [`Description`](crate::Description).

use std::fmt::Write as _;
use std::path::Path;

use super::rules::Variable;
use super::xml::{fail, Element};
use crate::description::Declaration;

fn rust_causality(c: &str) -> &'static str {
    match c {
        "parameter" => "::fmi_runtime::Causality::Parameter",
        "calculatedParameter" => "::fmi_runtime::Causality::CalculatedParameter",
        "input" => "::fmi_runtime::Causality::Input",
        "output" => "::fmi_runtime::Causality::Output",
        "local" => "::fmi_runtime::Causality::Local",
        other => fail(&format!("causality {other} is not supported by the model")),
    }
}

fn rust_variability(v: &str) -> &'static str {
    match v {
        "fixed" => "::fmi_runtime::Variability::Fixed",
        "tunable" => "::fmi_runtime::Variability::Tunable",
        "discrete" => "::fmi_runtime::Variability::Discrete",
        "continuous" => "::fmi_runtime::Variability::Continuous",
        other => fail(&format!(
            "variability {other} is not supported by the model"
        )),
    }
}

/// Writes one enum (`RealVar` or `IntegerVar`) with its lookup tables.
fn generate_enum(
    code: &mut String,
    enum_name: &str,
    value_type: &str,
    value_type_xml: &str,
    vars: &[&Variable],
) {
    let n = vars.len();
    let _ = writeln!(
        code,
        "/// The {value_type} variables of modelDescription.xml, in document order.\n\
         #[allow(non_camel_case_types)]\n\
         #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]\n\
         pub enum {enum_name} {{"
    );
    for v in vars {
        let _ = writeln!(
            code,
            "    /// `{}`, value reference {}.\n    {},",
            v.name, v.vr, v.ident
        );
    }
    let _ = writeln!(code, "}}\n\nimpl {enum_name} {{");
    let _ = writeln!(
        code,
        "    /// Every variable of this type.\n    pub const ALL: [{enum_name}; {n}] = ["
    );
    for v in vars {
        let _ = writeln!(code, "        {enum_name}::{},", v.ident);
    }
    let _ = writeln!(code, "    ];\n");
    let arms = |f: &dyn Fn(&Variable) -> String| -> String {
        vars.iter()
            .map(|v| format!("            {enum_name}::{} => {},\n", v.ident, f(v)))
            .collect()
    };
    let _ = writeln!(
        code,
        "    /// The value reference.\n    pub const fn vr(self) -> u32 {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| v.vr.to_string())
    );
    let _ = writeln!(
        code,
        "    /// The name in modelDescription.xml.\n    pub const fn name(self) -> &'static str {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| format!("{:?}", v.name))
    );
    let _ = writeln!(
        code,
        "    /// The description in modelDescription.xml.\n    pub const fn description(self) -> &'static str {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| format!("{:?}", v.description))
    );
    let _ = writeln!(
        code,
        "    /// The unit, where the XML gives one.\n    pub const fn unit(self) -> Option<&'static str> {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| match &v.unit {
            Some(u) => format!("Some({u:?})"),
            None => "None".to_owned(),
        })
    );
    let _ = writeln!(
        code,
        "    /// The causality.\n    pub const fn causality(self) -> Causality {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| rust_causality(&v.causality).to_owned())
    );
    let _ = writeln!(
        code,
        "    /// The variability.\n    pub const fn variability(self) -> Variability {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| rust_variability(&v.variability).to_owned())
    );
    let _ = writeln!(
        code,
        "    /// The start value, where the XML gives one.\n    pub const fn start(self) -> Option<{value_type}> {{\n        match self {{\n{}        }}\n    }}\n",
        arms(&|v| match &v.start {
            Some(s) if value_type == "f64" => format!("Some({:?}_f64)", s.parse::<f64>().unwrap()),
            Some(s) => format!("Some({s})"),
            None => "None".to_owned(),
        })
    );
    let from_vr: String = vars
        .iter()
        .map(|v| format!("            {} => Some({enum_name}::{}),\n", v.vr, v.ident))
        .collect();
    let _ = writeln!(
        code,
        "    /// The variable with this value reference, or the runtime's refusal that names what `vr` is.\n    \
         pub fn lookup(vr: u32) -> Result<Self, ::fmi_runtime::Problem> {{\n        \
         Self::from_vr(vr).ok_or_else(|| ::fmi_runtime::values::unknown_reference(&DESCRIPTION, vr, {value_type_xml:?}))\n    }}\n"
    );
    let _ = writeln!(
        code,
        "    /// The XML's start value, 0 where it gives none.\n    pub fn start_value(self) -> {value_type} {{\n        \
         self.start().unwrap_or_default()\n    }}\n"
    );
    let _ = writeln!(
        code,
        "    /// The variable with this value reference, if it is of this type.\n    #[allow(clippy::match_single_binding)]\n    pub const fn from_vr(vr: u32) -> Option<Self> {{\n        match vr {{\n{from_vr}            _ => None,\n        }}\n    }}\n}}\n"
    );
}

/// The `Parameter` enum: the Real parameters, so that a model maps each one by a match that fails to compile when
/// one is renamed, added or removed.
fn generate_parameters(code: &mut String, vars: &[Variable]) {
    let params: Vec<&Variable> = vars
        .iter()
        .filter(|v| v.causality == "parameter" && v.type_name == "Real")
        .collect();
    let _ = writeln!(
        code,
        "/// The Real parameters of modelDescription.xml, in document order.\n\
         #[allow(non_camel_case_types)]\n\
         #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]\n\
         pub enum Parameter {{"
    );
    for v in &params {
        let _ = writeln!(
            code,
            "    /// `{}`: {}.\n    {},",
            v.name, v.description, v.ident
        );
    }
    let _ = writeln!(code, "}}\n\nimpl Parameter {{");
    let _ = writeln!(
        code,
        "    /// Every parameter, in document order.\n    pub const ALL: [Parameter; {}] = [",
        params.len()
    );
    for v in &params {
        let _ = writeln!(code, "        Parameter::{},", v.ident);
    }
    let _ = writeln!(code, "    ];\n");
    let arms: String = params
        .iter()
        .map(|v| format!("            Parameter::{0} => RealVar::{0},\n", v.ident))
        .collect();
    let _ = writeln!(
        code,
        "    /// The variable.\n    pub const fn var(self) -> RealVar {{\n        match self {{\n{arms}        }}\n    }}\n\n    /// The name in modelDescription.xml.\n    pub const fn name(self) -> &'static str {{\n        self.var().name()\n    }}\n}}\n"
    );
    let arms: String = params
        .iter()
        .map(|v| {
            format!(
                "            RealVar::{0} => Some(Parameter::{0}),\n",
                v.ident
            )
        })
        .collect();
    let _ = writeln!(
        code,
        "impl RealVar {{\n    /// The parameter this variable is, if it is one.\n    #[allow(clippy::match_single_binding)]\n    pub const fn parameter(self) -> Option<Parameter> {{\n        match self {{\n{arms}            _ => None,\n        }}\n    }}\n}}\n"
    );
}

/// `VARIABLES`: every variable as the runtime checks it, ordered by value reference and then type (the order
/// [`Description::variable`](crate::Description::variable) searches in).
fn generate_variable_table(code: &mut String, vars: &[Variable]) {
    let mut table: Vec<&Variable> = vars.iter().collect();
    table.sort_by_key(|v| (v.vr, v.type_name.clone()));
    let _ = writeln!(
        code,
        "/// Every variable, ordered by value reference and type, as the runtime checks them.\n\
         pub const VARIABLES: [::fmi_runtime::description::Variable; {}] = [",
        table.len()
    );
    for v in table {
        let value_type = match v.type_name.as_str() {
            "Real" => "Real",
            "Integer" => "Integer",
            other => fail(&format!(
                "variable {}: type {other} is not supported",
                v.name
            )),
        };
        let initial = match v.initial.as_deref() {
            Some("exact") => "Some(::fmi_runtime::description::Initial::Exact)",
            Some("approx") => "Some(::fmi_runtime::description::Initial::Approx)",
            Some("calculated") => "Some(::fmi_runtime::description::Initial::Calculated)",
            _ => "None",
        };
        let _ = writeln!(
            code,
            "    ::fmi_runtime::description::Variable {{ name: {:?}, vr: {}, \
             value_type: ::fmi_runtime::description::ValueType::{value_type}, causality: {}, variability: {}, \
             initial: {initial} }},",
            v.name,
            v.vr,
            rust_causality(&v.causality),
            rust_variability(&v.variability)
        );
    }
    let _ = writeln!(code, "];");
}

/// A `bool` attribute of an interface element.
fn flag(el: Option<&Element>, key: &str) -> bool {
    el.and_then(|e| e.attr(key)) == Some("true")
}

pub(super) fn generate_code(
    root: &Element,
    vars: &[Variable],
    declaration: &Declaration,
    xml_path: &Path,
    fmi3_path: Option<&Path>,
) -> String {
    let model_identifier = declaration.model_identifier;
    let guid = root.attr("guid").unwrap_or_else(|| fail("no guid"));
    let cs = root
        .child("CoSimulation")
        .unwrap_or_else(|| fail("no <CoSimulation> element"));
    // Co-Simulation is required; Model Exchange is optional.
    let me = root.child("ModelExchange");
    let interfaces = [("CoSimulation", Some(cs)), ("ModelExchange", me)];
    for (kind, el) in interfaces.iter().filter_map(|(k, e)| e.map(|e| (*k, e))) {
        if el.attr("modelIdentifier") != Some(model_identifier) {
            fail(&format!(
                "{kind} modelIdentifier must be {model_identifier}"
            ));
        }
        if el.attr("canNotUseMemoryManagementFunctions") != Some("true") {
            fail("a Rust FMU allocates with Rust's allocator: canNotUseMemoryManagementFunctions must be true");
        }
    }
    let indicators: usize = match root.attr("numberOfEventIndicators") {
        Some(n) => n
            .parse()
            .unwrap_or_else(|_| fail("numberOfEventIndicators is not a number")),
        None if me.is_none() => 0,
        None => fail("numberOfEventIndicators is missing"),
    };
    if indicators != declaration.event_indicators.len() {
        fail(&format!(
            "numberOfEventIndicators is {indicators}; the declaration names {} event indicators",
            declaration.event_indicators.len()
        ));
    }
    if declaration.fmi3.is_some_and(|f| f.event_mode) && indicators == 0 {
        fail("the declaration gives FMI 3.0 an Event Mode, but the model has no event indicators");
    }
    let exp = root
        .child("DefaultExperiment")
        .unwrap_or_else(|| fail("no <DefaultExperiment>"));
    let exp_value = |key: &str| -> f64 {
        exp.attr(key)
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| fail(&format!("DefaultExperiment needs a numeric {key}")))
    };
    let categories: Vec<String> = root
        .child("LogCategories")
        .map(|c| {
            c.children_named("Category")
                .map(|x| x.attr("name").unwrap_or_default().to_owned())
                .collect()
        })
        .unwrap_or_default();
    if categories != crate::LOG_CATEGORIES {
        fail(&format!(
            "<LogCategories> declares {categories:?}; the runtime logs under {:?}",
            crate::LOG_CATEGORIES
        ));
    }
    let states = vars.iter().filter(|v| v.derivative.is_some()).count();
    let last_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0);
    let max_output_order: i32 = cs
        .attr("maxOutputDerivativeOrder")
        .map_or(Some(0), |s| s.parse().ok())
        .unwrap_or_else(|| fail("maxOutputDerivativeOrder is not a number"));
    let max_input_order = i32::from(flag(Some(cs), "canInterpolateInputs"));

    let mut code =
        String::from("// @generated by build.rs from modelDescription.xml. Do not edit.\n\n");
    let _ = writeln!(code, "/// `modelIdentifier` of the FMU.\npub const MODEL_IDENTIFIER: &str = {model_identifier:?};");
    let _ = writeln!(code, "/// The GUID the importer must pass to `fmi2Instantiate`.\npub const GUID: &str = {guid:?};");
    let _ = writeln!(code, "/// The modelDescription.xml the FMU was built from, byte for byte.\npub const MODEL_DESCRIPTION: &str = include_str!({:?});",
        xml_path.display().to_string());
    if let Some(path) = fmi3_path {
        let _ = writeln!(code, "/// The FMI 3.0 modelDescription.xml generated from it.\npub const FMI3_MODEL_DESCRIPTION: &str = include_str!({:?});",
            path.display().to_string());
    }
    let _ = writeln!(code, "/// The log categories of `<LogCategories>`, in order.\npub const LOG_CATEGORIES: [&str; {}] = {categories:?};", categories.len());
    for (key, name) in [
        ("startTime", "DEFAULT_START_TIME"),
        ("stopTime", "DEFAULT_STOP_TIME"),
        ("stepSize", "DEFAULT_STEP_SIZE"),
        ("tolerance", "DEFAULT_TOLERANCE"),
    ] {
        let _ = writeln!(
            code,
            "/// DefaultExperiment `{key}`.\npub const {name}: f64 = {:?};",
            exp_value(key)
        );
    }
    let fmi3 = match declaration.fmi3 {
        Some(f) => format!(
            "Some(::fmi_runtime::Fmi3 {{ event_mode: {}, intermediate_update: {} }})",
            f.event_mode, f.intermediate_update
        ),
        None => "None".to_owned(),
    };
    let _ = writeln!(
        code,
        "/// What the runtime acts on, from the XML and the declaration.\n\
         pub const DESCRIPTION: ::fmi_runtime::Description = ::fmi_runtime::Description {{\n    \
         guid: GUID,\n    model_identifier: MODEL_IDENTIFIER,\n    model_exchange: {},\n    states: {states},\n    \
         event_indicators: {indicators},\n    last_value_reference: {last_vr},\n    \
         max_input_derivative_order: {max_input_order},\n    max_output_derivative_order: {max_output_order},\n    \
         default_start_time: DEFAULT_START_TIME,\n    default_tolerance: DEFAULT_TOLERANCE,\n    fmi3: {fmi3},\n    \
         variables: &VARIABLES,\n}};",
        me.is_some()
    );
    generate_variable_table(&mut code, vars);
    let _ = writeln!(
        code,
        "/// The FMI 3.0 value reference of `time`.\npub const TIME_VR: u32 = DESCRIPTION.time_vr();"
    );
    let indicator_names: Vec<&str> = declaration
        .event_indicators
        .iter()
        .map(|(n, _)| *n)
        .collect();
    let _ = writeln!(
        code,
        "/// The event indicators' names, in the model's order; FMI 3.0 numbers them from `TIME_VR + 1`.\n\
         pub const EVENT_INDICATOR_NAMES: [&str; {indicators}] = {indicator_names:?};"
    );
    code.push('\n');
    for (enum_name, xml_type, rust_type) in
        [("RealVar", "Real", "f64"), ("IntegerVar", "Integer", "i32")]
    {
        let of_type: Vec<&Variable> = vars.iter().filter(|v| v.type_name == xml_type).collect();
        generate_enum(&mut code, enum_name, rust_type, xml_type, &of_type);
    }
    generate_parameters(&mut code, vars);
    code
}

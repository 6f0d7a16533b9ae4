//! The build-time part of the runtime: reads an FMU crate's `modelDescription.xml`, checks it against the FMI 2.0
//! rules the runtime relies on, and generates the Rust side of the variables (value references, names, start
//! values, causality, variability, the DefaultExperiment) so that the XML and the code cannot drift. The FMU crate
//! matches the generated enums exhaustively in its adapter: a variable the model does not know, or a model
//! variable missing from the XML, fails its build there.
//!
//! Call [`generate`] from the FMU crate's `build.rs`; the generated file is `$OUT_DIR/variables.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// What each unknown depends on, by variable name: the FMU's statement of its structure, which
/// `<ModelStructure>` must match (see [`generate`]).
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

/// A minimal element tree: enough for modelDescription.xml, which has no mixed content we need.
#[derive(Debug, Default)]
struct Element {
    name: String,
    attrs: BTreeMap<String, String>,
    children: Vec<Element>,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.get(key).map(String::as_str)
    }

    fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn element_from(start: &BytesStart) -> Element {
    let name = start.local_name().as_ref().to_owned();
    let mut attrs = BTreeMap::new();
    for attr in start.attributes() {
        let attr = attr.unwrap_or_else(|e| fail(&format!("malformed attribute in <{name}>: {e}")));
        let key = attr.key.local_name().as_ref().to_owned();
        let value = attr
            .normalized_value(XmlVersion::Implicit1_0)
            .unwrap_or_else(|e| fail(&format!("bad attribute value {key} in <{name}>: {e}")))
            .into_owned();
        if attrs.insert(key.clone(), value).is_some() {
            fail(&format!("duplicate attribute {key} in <{name}>"));
        }
    }
    Element {
        name,
        attrs,
        children: Vec::new(),
    }
}

fn parse(xml: &str) -> Element {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = vec![Element::default()];
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => stack.push(element_from(&e)),
            Ok(Event::Empty(e)) => {
                let el = element_from(&e);
                stack.last_mut().unwrap().children.push(el);
            }
            Ok(Event::End(_)) => {
                let el = stack.pop().unwrap();
                stack
                    .last_mut()
                    .unwrap_or_else(|| fail("unbalanced end tag"))
                    .children
                    .push(el);
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => fail(&format!(
                "XML error at byte {}: {e}",
                reader.buffer_position()
            )),
        }
    }
    let mut root = stack.pop().unwrap();
    if !stack.is_empty() || root.children.len() != 1 {
        fail("expected exactly one root element");
    }
    root.children.pop().unwrap()
}

fn fail(msg: &str) -> ! {
    panic!("modelDescription.xml: {msg}");
}

#[derive(Debug)]
struct Variable {
    index: usize,
    name: String,
    vr: u32,
    type_name: String,
    causality: String,
    variability: String,
    initial: Option<String>,
    start: Option<String>,
    description: String,
    unit: Option<String>,
    /// The Rust variant name: the XML name, with `der(x)` spelled `der_x`.
    ident: String,
    /// For a derivative, the 1-based index of its state.
    derivative: Option<usize>,
}

/// The `initial` an FMI 2.0 variable gets when the attribute is absent (standard, table in section 2.2.7).
fn default_initial(causality: &str, variability: &str) -> Option<&'static str> {
    match (causality, variability) {
        ("parameter", _) => Some("exact"),
        ("calculatedParameter", _) => Some("calculated"),
        ("output", "constant") => Some("exact"),
        ("output", _) | ("local", _) => Some("calculated"),
        _ => None,
    }
}

/// FMI 2.0 §2.2.7 (the table of legal combinations): the causality/variability/initial combinations this FMU may use.
fn check_combination(v: &Variable) {
    let initial = v.initial.as_deref();
    let ok = match (v.causality.as_str(), v.variability.as_str()) {
        ("parameter", "fixed" | "tunable") => initial == Some("exact"),
        ("calculatedParameter", "fixed" | "tunable") => {
            matches!(initial, Some("calculated" | "approx"))
        }
        ("input", "discrete" | "continuous") => initial.is_none(),
        ("output" | "local", "discrete" | "continuous") => {
            matches!(initial, Some("calculated" | "exact" | "approx"))
        }
        _ => false,
    };
    if !ok {
        fail(&format!(
            "variable {} has the illegal combination causality={} variability={} initial={:?}",
            v.name, v.causality, v.variability, initial
        ));
    }
    let needs_start = matches!(v.causality.as_str(), "parameter" | "input")
        || matches!(initial, Some("exact" | "approx"));
    if needs_start && v.start.is_none() {
        fail(&format!("variable {} needs a start value", v.name));
    }
    if !needs_start && v.start.is_some() {
        fail(&format!(
            "variable {} has initial=calculated and must not have a start value",
            v.name
        ));
    }
}

fn is_rust_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn collect_units(root: &Element) -> (BTreeSet<String>, BTreeSet<String>) {
    let mut units = BTreeSet::new();
    let mut display_units = BTreeSet::new();
    if let Some(defs) = root.child("UnitDefinitions") {
        for unit in defs.children_named("Unit") {
            let name = unit
                .attr("name")
                .unwrap_or_else(|| fail("<Unit> without a name"));
            if !units.insert(name.to_owned()) {
                fail(&format!("unit {name} is defined twice"));
            }
            for du in unit.children_named("DisplayUnit") {
                display_units.insert(du.attr("name").unwrap_or_default().to_owned());
            }
        }
    }
    (units, display_units)
}

fn collect_variables(root: &Element) -> Vec<Variable> {
    let (units, display_units) = collect_units(root);
    let list = root
        .child("ModelVariables")
        .unwrap_or_else(|| fail("no <ModelVariables>"));
    let mut names = BTreeSet::new();
    let mut vrs = BTreeMap::new();
    let mut out = Vec::new();
    for (i, sv) in list.children_named("ScalarVariable").enumerate() {
        let name = sv
            .attr("name")
            .unwrap_or_else(|| fail("a ScalarVariable has no name"));
        let ident = match name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
            Some(state) if is_rust_identifier(state) => format!("der_{state}"),
            _ if is_rust_identifier(name) => name.to_owned(),
            _ => fail(&format!(
                "variable name {name} is neither a plain identifier nor der(identifier)"
            )),
        };
        if !names.insert(name.to_owned()) {
            fail(&format!("duplicate variable name {name}"));
        }
        if sv.attr("description").is_none_or(str::is_empty) {
            fail(&format!("variable {name} has no description"));
        }
        let vr: u32 = sv
            .attr("valueReference")
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| fail(&format!("variable {name} has no valid valueReference")));
        if let Some(other) = vrs.insert(vr, name.to_owned()) {
            fail(&format!(
                "duplicate value reference {vr}: {other} and {name}"
            ));
        }
        let ty = sv
            .children
            .first()
            .unwrap_or_else(|| fail(&format!("variable {name} has no type element")));
        if ty.name != "Real" && ty.name != "Integer" {
            fail(&format!(
                "variable {name} has type {}: the model knows only Real and Integer",
                ty.name
            ));
        }
        for key in ["unit", "displayUnit"] {
            if let Some(u) = ty.attr(key) {
                let known = if key == "unit" {
                    &units
                } else {
                    &display_units
                };
                if !known.contains(u) {
                    fail(&format!(
                        "variable {name} uses {key} {u}, which <UnitDefinitions> does not define"
                    ));
                }
            }
        }
        if ty.name == "Real" && ty.attr("unit").is_none() {
            fail(&format!("Real variable {name} has no unit"));
        }
        let causality = sv.attr("causality").unwrap_or("local").to_owned();
        let variability = sv.attr("variability").unwrap_or("continuous").to_owned();
        if ty.name == "Integer" && variability == "continuous" {
            fail(&format!("Integer variable {name} cannot be continuous"));
        }
        let initial = sv
            .attr("initial")
            .map(str::to_owned)
            .or_else(|| default_initial(&causality, &variability).map(str::to_owned));
        let start = ty.attr("start").map(str::to_owned);
        if let Some(s) = &start {
            let parses = if ty.name == "Real" {
                s.parse::<f64>().is_ok_and(f64::is_finite)
            } else {
                s.parse::<i32>().is_ok()
            };
            if !parses {
                fail(&format!("variable {name} has an invalid start value {s}"));
            }
        }
        let v = Variable {
            index: i + 1,
            name: name.to_owned(),
            vr,
            type_name: ty.name.clone(),
            causality,
            variability,
            initial,
            start,
            description: sv.attr("description").unwrap_or_default().to_owned(),
            unit: ty.attr("unit").map(str::to_owned),
            ident,
            derivative: ty.attr("derivative").map(|d| {
                d.parse().unwrap_or_else(|_| {
                    fail(&format!(
                        "variable {name} has a bad derivative attribute {d}"
                    ))
                })
            }),
        };
        check_combination(&v);
        out.push(v);
    }
    out
}

/// The `<Unknown>`s of one section: index and, where given, the dependencies.
fn unknowns(structure: &Element, section: &str) -> Vec<(usize, Option<Vec<usize>>)> {
    let bad = || fail(&format!("<{section}> has a bad Unknown"));
    structure
        .child(section)
        .map(|s| {
            s.children_named("Unknown")
                .map(|u| {
                    let index = u
                        .attr("index")
                        .and_then(|i| i.parse().ok())
                        .unwrap_or_else(bad);
                    let deps = u.attr("dependencies").map(|d| {
                        d.split_whitespace()
                            .map(|i| i.parse().unwrap_or_else(|_| bad()))
                            .collect()
                    });
                    (index, deps)
                })
                .collect()
        })
        .unwrap_or_default()
}

fn unknown_indices(structure: &Element, section: &str) -> Vec<usize> {
    unknowns(structure, section)
        .into_iter()
        .map(|(i, _)| i)
        .collect()
}

/// The `<section>` that `statement` gives for `members`, as XML, and checks the XML's against it: every member
/// declares exactly its dependencies, by index in ascending order, and each dependency is a legal known.
fn check_dependencies(
    structure: &Element,
    vars: &[Variable],
    section: &str,
    statement: &[(&str, &[&str])],
    is_known: &dyn Fn(&Variable) -> bool,
) {
    let by_name = |name: &str| -> &Variable {
        vars.iter().find(|v| v.name == name).unwrap_or_else(|| {
            fail(&format!(
                "the statement of the structure names {name}, which the XML lacks"
            ))
        })
    };
    let declared = unknowns(structure, section);
    let mut expected_xml = format!("    <{section}>\n");
    let mut wrong = Vec::new();
    for (index, deps) in &declared {
        let var = &vars[index - 1];
        let stated = statement
            .iter()
            .find(|(n, _)| *n == var.name)
            .unwrap_or_else(|| {
                fail(&format!(
                    "the statement of the structure does not state what {} depends on",
                    var.name
                ))
            });
        let mut want: Vec<usize> = stated.1.iter().map(|n| by_name(n).index).collect();
        want.sort_unstable();
        for &k in &want {
            if !is_known(&vars[k - 1]) {
                fail(&format!(
                    "{} is not a known {} may depend on in <{section}>",
                    vars[k - 1].name,
                    var.name
                ));
            }
        }
        let list = want
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(" ");
        let _ = writeln!(
            expected_xml,
            "      <Unknown index=\"{index}\" dependencies=\"{list}\"/>"
        );
        if deps.as_ref() != Some(&want) {
            wrong.push(var.name.clone());
        }
    }
    let _ = writeln!(expected_xml, "    </{section}>");
    if !wrong.is_empty() {
        fail(&format!(
            "the dependencies of {wrong:?} in <{section}> differ from the statement of the structure; it gives\n{expected_xml}"
        ));
    }
}

/// FMI 2.0 §2.2.8: Outputs lists every output once; InitialUnknowns is exactly the outputs with initial
/// approx/calculated plus the calculated parameters, sorted.
fn check_model_structure(root: &Element, vars: &[Variable], statement: &Structure) {
    let structure = root
        .child("ModelStructure")
        .unwrap_or_else(|| fail("no <ModelStructure>"));
    let outputs = unknown_indices(structure, "Outputs");
    let expected: Vec<usize> = vars
        .iter()
        .filter(|v| v.causality == "output")
        .map(|v| v.index)
        .collect();
    if outputs != expected {
        fail(&format!(
            "<Outputs> lists {outputs:?}, the outputs are {expected:?}"
        ));
    }
    let derivatives: Vec<usize> = vars
        .iter()
        .filter(|v| v.derivative.is_some())
        .map(|v| v.index)
        .collect();
    let listed = unknown_indices(structure, "Derivatives");
    if listed != derivatives {
        fail(&format!(
            "<Derivatives> lists {listed:?}, the derivatives are {derivatives:?}"
        ));
    }
    for v in vars {
        if let Some(state) = v.derivative {
            let ok = vars.get(state.wrapping_sub(1)).is_some_and(|s| {
                s.type_name == "Real"
                    && s.variability == "continuous"
                    && format!("der({})", s.name) == v.name
            });
            if !ok {
                fail(&format!(
                    "{} has derivative=\"{state}\", which is not the index of its continuous state",
                    v.name
                ));
            }
        }
    }
    let initial = unknown_indices(structure, "InitialUnknowns");
    let expected: Vec<usize> = vars
        .iter()
        .filter(|v| {
            (matches!(v.causality.as_str(), "output" | "local")
                && (v.causality == "output" || v.derivative.is_some())
                && matches!(v.initial.as_deref(), Some("approx" | "calculated")))
                || v.causality == "calculatedParameter"
        })
        .map(|v| v.index)
        .collect();
    if initial != expected {
        fail(&format!(
            "<InitialUnknowns> lists {initial:?}, expected {expected:?}"
        ));
    }
    let is_state = |v: &Variable| vars.iter().any(|d| d.derivative == Some(v.index));
    let continuous_known = |v: &Variable| v.causality == "input" || is_state(v);
    let initial_known = |v: &Variable| {
        v.causality == "input"
            || v.causality == "parameter"
            || v.initial.as_deref() == Some("exact")
    };
    check_dependencies(
        structure,
        vars,
        "Outputs",
        statement.continuous_time,
        &continuous_known,
    );
    check_dependencies(
        structure,
        vars,
        "Derivatives",
        statement.continuous_time,
        &continuous_known,
    );
    check_dependencies(
        structure,
        vars,
        "InitialUnknowns",
        statement.initialization,
        &initial_known,
    );
}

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
fn generate_enum(code: &mut String, enum_name: &str, value_type: &str, vars: &[&Variable]) {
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
        "    /// The variable with this value reference, if it is of this type.\n    #[allow(clippy::match_single_binding)]\n    pub const fn from_vr(vr: u32) -> Option<Self> {{\n        match vr {{\n{from_vr}            _ => None,\n        }}\n    }}\n}}\n"
    );
}

fn generate_code(
    root: &Element,
    vars: &[Variable],
    model_identifier: &str,
    xml_path: &Path,
) -> String {
    let guid = root.attr("guid").unwrap_or_else(|| fail("no guid"));
    let cs = root
        .child("CoSimulation")
        .unwrap_or_else(|| fail("no <CoSimulation> element"));
    if cs.attr("modelIdentifier") != Some(model_identifier) {
        fail(&format!(
            "CoSimulation modelIdentifier must be {model_identifier}"
        ));
    }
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

    let mut code =
        String::from("// @generated by build.rs from modelDescription.xml. Do not edit.\n\n");
    let _ = writeln!(code, "/// `modelIdentifier` of the FMU.\npub const MODEL_IDENTIFIER: &str = {model_identifier:?};");
    let _ = writeln!(code, "/// The GUID the importer must pass to `fmi2Instantiate`.\npub const GUID: &str = {guid:?};");
    let _ = writeln!(code, "/// The modelDescription.xml the FMU was built from, byte for byte.\npub const MODEL_DESCRIPTION: &str = include_str!({:?});",
        xml_path.display().to_string());
    let _ = writeln!(code, "/// Whether the FMU has a `<ModelExchange>` interface.\npub const HAS_MODEL_EXCHANGE: bool = {};", me.is_some());
    let _ = writeln!(code, "/// `numberOfEventIndicators`.\npub const NUMBER_OF_EVENT_INDICATORS: usize = {indicators};");
    let last_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0);
    let _ = writeln!(code, "/// The largest value reference of modelDescription.xml: FMI 3.0's `time` and event indicators follow it.\npub const LAST_VALUE_REFERENCE: u32 = {last_vr};");
    if categories != crate::LOG_CATEGORIES {
        fail(&format!(
            "<LogCategories> declares {categories:?}; the runtime logs under {:?}",
            crate::LOG_CATEGORIES
        ));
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
    code.push('\n');
    for (enum_name, xml_type, rust_type) in
        [("RealVar", "Real", "f64"), ("IntegerVar", "Integer", "i32")]
    {
        let of_type: Vec<&Variable> = vars.iter().filter(|v| v.type_name == xml_type).collect();
        generate_enum(&mut code, enum_name, rust_type, &of_type);
    }
    code
}

/// The Rust side of the description `xml` (read from `xml_path`, which the generated code includes), after
/// checking it and its ModelStructure against `structure`. A description that breaks a rule panics with a message
/// that starts with "modelDescription.xml: " and names what is wrong: in a build script, that fails the build
/// with the message; no other panic may come out of here, whatever `xml` holds (the `model_description` fuzz
/// target checks it).
pub fn check_and_generate(
    xml: &str,
    xml_path: &Path,
    model_identifier: &str,
    structure: Structure,
) -> String {
    let root = parse(xml);
    if root.name != "fmiModelDescription" || root.attr("fmiVersion") != Some("2.0") {
        fail("the root must be <fmiModelDescription fmiVersion=\"2.0\">");
    }
    let vars = collect_variables(&root);
    check_model_structure(&root, &vars, &structure);
    generate_code(&root, &vars, model_identifier, xml_path)
}

/// Reads `$CARGO_MANIFEST_DIR/modelDescription.xml`, checks it (and its ModelStructure against `structure`),
/// and writes `$OUT_DIR/variables.rs`. Fails the build with a message naming what is wrong.
pub fn generate(model_identifier: &str, structure: Structure) {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let xml_path = manifest.join("modelDescription.xml");
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path)
        .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", xml_path.display())));
    let code = check_and_generate(&xml, &xml_path, model_identifier, structure);
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("variables.rs");
    std::fs::write(&out, code)
        .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", out.display())));
}

//! The FMI 3.0 modelDescription, generated from the FMI 2.0 one and the declaration: the same names and value
//! references, `Real` as `Float64` and `Integer` as `Int32`, units through declared types, ModelStructure by value
//! reference, `time` and the declared event indicators as variables of their own (numbered after the FMI 2.0
//! ones, [`Description::time_vr`](crate::Description::time_vr)), and the capability flags the declaration gives.
//! [`check`] reads the result back against the FMI 3.0 rules the generator relies on.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use super::rules::Variable;
use super::xml::{attrs, fail, parse, write_element, Element};
use crate::description::{Declaration, Fmi3};

fn bool_text(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// The interface elements: Model Exchange's, then Co-Simulation's.
fn interfaces(x: &mut String, root: &Element, fmi3: Fmi3) {
    let flag = |e: &Element, k: &str| e.attr(k).unwrap_or("false").to_owned();
    let common = |e: &Element| -> Vec<(&'static str, String)> {
        vec![
            (
                "modelIdentifier",
                e.attr("modelIdentifier").unwrap_or("").to_owned(),
            ),
            ("canGetAndSetFMUState", flag(e, "canGetAndSetFMUstate")),
            ("canSerializeFMUState", flag(e, "canSerializeFMUstate")),
            (
                "providesDirectionalDerivatives",
                flag(e, "providesDirectionalDerivative"),
            ),
            // Adjoints are seedᵀ·J from the same columns as the directional derivatives.
            (
                "providesAdjointDerivatives",
                flag(e, "providesDirectionalDerivative"),
            ),
        ]
    };
    if let Some(me) = root.child("ModelExchange") {
        let mut a = common(me);
        let needs_step = me.attr("completedIntegratorStepNotNeeded") != Some("true");
        a.insert(
            1,
            (
                "needsCompletedIntegratorStep",
                bool_text(needs_step).to_owned(),
            ),
        );
        let _ = writeln!(x, "  <ModelExchange{}/>", attrs(&a));
    }
    if let Some(cs) = root.child("CoSimulation") {
        let mut a = common(cs);
        a.push((
            "canHandleVariableCommunicationStepSize",
            flag(cs, "canHandleVariableCommunicationStepSize"),
        ));
        a.push((
            "maxOutputDerivativeOrder",
            cs.attr("maxOutputDerivativeOrder")
                .unwrap_or("0")
                .to_owned(),
        ));
        for (key, on) in [
            ("providesIntermediateUpdate", fmi3.intermediate_update),
            ("mightReturnEarlyFromDoStep", fmi3.event_mode),
            (
                "canReturnEarlyAfterIntermediateUpdate",
                fmi3.intermediate_update && fmi3.event_mode,
            ),
            ("hasEventMode", fmi3.event_mode),
        ] {
            a.push((key, bool_text(on).to_owned()));
        }
        let _ = writeln!(x, "  <CoSimulation{}/>", attrs(&a));
    }
}

/// The declared type of a unit and display unit, as the Reference FMUs write them: some importers (rust-fmi 0.8)
/// read a Float64's unit only from its type.
fn unit_type(t: &Element) -> Option<(String, String, Option<String>)> {
    let unit = t.attr("unit")?.to_owned();
    let display = t.attr("displayUnit").map(str::to_owned);
    let name = match &display {
        Some(d) => format!("{unit} ({d})"),
        None => unit.clone(),
    };
    Some((name, unit, display))
}

/// The FMI 3.0 modelDescription of the FMI 2.0 one `root` (whose variables `vars` are) for `declaration`.
pub(super) fn description(root: &Element, vars: &[Variable], declaration: &Declaration) -> String {
    let fmi3 = declaration
        .fmi3
        .unwrap_or_else(|| fail("the declaration offers no FMI 3.0 interface"));
    let scalars: Vec<&Element> = root
        .child("ModelVariables")
        .map(|m| m.children_named("ScalarVariable").collect())
        .unwrap_or_default();
    // FMI 2.0 refers to variables by 1-based index, FMI 3.0 by value reference.
    let vr_of_index = |i: usize| -> String {
        vars.get(i.wrapping_sub(1))
            .map(|v| v.vr.to_string())
            .unwrap_or_else(|| fail(&format!("no variable at index {i}")))
    };
    let time_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0) + 1;

    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let get = |k: &str| root.attr(k).unwrap_or("");
    let _ = writeln!(
        x,
        "<fmiModelDescription{}>",
        attrs(&[
            ("fmiVersion", "3.0"),
            ("modelName", get("modelName")),
            ("instantiationToken", get("guid")),
            ("description", get("description")),
            ("author", get("author")),
            ("version", get("version")),
            ("copyright", get("copyright")),
            ("license", get("license")),
            (
                "generationTool",
                "fmi-runtime codegen (from the FMI 2.0 modelDescription and the FMU's declaration)"
            ),
            ("variableNamingConvention", get("variableNamingConvention")),
        ])
    );
    interfaces(&mut x, root, fmi3);

    let mut types: Vec<(String, String, Option<String>)> = Vec::new();
    for t in scalars.iter().filter_map(|v| v.children.first()) {
        if let Some(ty) = unit_type(t).filter(|ty| !types.contains(ty)) {
            types.push(ty);
        }
    }
    if let Some(s) = root.child("UnitDefinitions") {
        write_element(&mut x, s, 1);
    }
    if !types.is_empty() {
        let _ = writeln!(x, "  <TypeDefinitions>");
        for (name, unit, display) in &types {
            let mut a = vec![("name", name.as_str()), ("unit", unit.as_str())];
            if let Some(d) = display {
                a.push(("displayUnit", d));
            }
            let _ = writeln!(x, "    <Float64Type{}/>", attrs(&a));
        }
        let _ = writeln!(x, "  </TypeDefinitions>");
    }
    for section in ["LogCategories", "DefaultExperiment"] {
        if let Some(s) = root.child(section) {
            write_element(&mut x, s, 1);
        }
    }

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        "    <Float64{}/>",
        attrs(&[
            ("name", "time"),
            ("valueReference", time_vr.to_string().as_str()),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("description", "Simulation time"),
        ])
    );
    for (sv, v) in scalars.iter().zip(vars) {
        let typed = sv
            .children
            .first()
            .unwrap_or_else(|| fail("a variable has no type"));
        let element = match v.type_name.as_str() {
            "Real" => "Float64",
            _ => "Int32",
        };
        let mut a: Vec<(String, String)> = vec![
            ("name".into(), v.name.clone()),
            ("valueReference".into(), v.vr.to_string()),
            ("description".into(), v.description.clone()),
            ("causality".into(), v.causality.clone()),
            ("variability".into(), v.variability.clone()),
        ];
        if let Some(initial) = sv.attr("initial") {
            a.push(("initial".into(), initial.to_owned()));
        }
        if let Some((name, _, _)) = unit_type(typed) {
            a.push(("declaredType".into(), name));
        }
        for (k, val) in &typed.attrs {
            match k.as_str() {
                "unit" | "displayUnit" | "derivative" => {}
                _ => a.push((k.clone(), val.clone())),
            }
        }
        if let Some(state) = v.derivative {
            a.push(("derivative".into(), vr_of_index(state)));
        }
        let _ = writeln!(x, "    <{element}{}/>", attrs(&a));
    }
    for (i, (name, description)) in declaration.event_indicators.iter().enumerate() {
        let _ = writeln!(
            x,
            "    <Float64{}/>",
            attrs(&[
                ("name", *name),
                (
                    "valueReference",
                    (time_vr + 1 + i as u32).to_string().as_str()
                ),
                ("description", *description),
                ("causality", "local"),
                ("variability", "continuous"),
            ])
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");

    let structure = root
        .child("ModelStructure")
        .unwrap_or_else(|| fail("no <ModelStructure>"));
    let _ = writeln!(x, "  <ModelStructure>");
    for (section, element) in [
        ("Outputs", "Output"),
        ("Derivatives", "ContinuousStateDerivative"),
        ("InitialUnknowns", "InitialUnknown"),
    ] {
        for (index, deps) in super::structure::unknowns(structure, section) {
            let mut a = vec![("valueReference", vr_of_index(index))];
            if let Some(deps) = deps {
                let vrs: Vec<String> = deps.into_iter().map(vr_of_index).collect();
                a.push(("dependencies", vrs.join(" ")));
            }
            let _ = writeln!(x, "    <{element}{}/>", attrs(&a));
        }
    }
    for i in 0..declaration.event_indicators.len() {
        let _ = writeln!(
            x,
            "    <EventIndicator valueReference=\"{}\"/>",
            time_vr + 1 + i as u32
        );
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// Reads a generated FMI 3.0 description back and checks what importers rely on: one `time`, unique names and
/// value references, derivatives naming continuous Float64 states, every ModelStructure entry and dependency
/// naming a declared variable, one `<ContinuousStateDerivative>` per derivative and one `<EventIndicator>` per
/// declared indicator, and the capability flags of the declaration.
pub(super) fn check(xml: &str, declaration: &Declaration) {
    fn bad(what: String) -> ! {
        fail(&format!("the generated FMI 3.0 description: {what}"))
    }
    let root = parse(xml);
    if root.name != "fmiModelDescription" || root.attr("fmiVersion") != Some("3.0") {
        bad("the root is not <fmiModelDescription fmiVersion=\"3.0\">".into());
    }
    let variables = root
        .child("ModelVariables")
        .unwrap_or_else(|| bad("no <ModelVariables>".into()));
    let mut by_vr: BTreeMap<u32, &Element> = BTreeMap::new();
    let mut names = BTreeSet::new();
    for v in &variables.children {
        let name = v.attr("name").unwrap_or_default();
        let vr = v
            .attr("valueReference")
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| bad(format!("{name} has no value reference")));
        if by_vr.insert(vr, v).is_some() || !names.insert(name.to_owned()) {
            bad(format!("{name} (value reference {vr}) is declared twice"));
        }
    }
    let independents = variables
        .children
        .iter()
        .filter(|v| v.attr("causality") == Some("independent"))
        .count();
    if independents != 1 {
        bad(format!("{independents} independent variables, not one"));
    }
    let lookup = |text: &str, role: &str| -> &Element {
        text.parse::<u32>()
            .ok()
            .and_then(|vr| by_vr.get(&vr).copied())
            .unwrap_or_else(|| {
                bad(format!(
                    "{role} names value reference {text}, which is no variable"
                ))
            })
    };
    let mut derivatives = BTreeSet::new();
    for v in &variables.children {
        if let Some(state) = v.attr("derivative") {
            let s = lookup(state, "a derivative attribute");
            if s.name != "Float64" || s.attr("variability") != Some("continuous") {
                bad(format!(
                    "the state of {} is not a continuous Float64",
                    v.attr("name").unwrap_or_default()
                ));
            }
            derivatives.insert(v.attr("valueReference").unwrap_or_default().to_owned());
        }
    }
    let structure = root
        .child("ModelStructure")
        .unwrap_or_else(|| bad("no <ModelStructure>".into()));
    let mut listed_derivatives = BTreeSet::new();
    let mut indicators = 0;
    for u in &structure.children {
        let vr = u.attr("valueReference").unwrap_or_default();
        lookup(vr, &u.name);
        for dep in u
            .attr("dependencies")
            .unwrap_or_default()
            .split_whitespace()
        {
            lookup(dep, "a dependency");
        }
        match u.name.as_str() {
            "ContinuousStateDerivative" => {
                listed_derivatives.insert(vr.to_owned());
            }
            "EventIndicator" => indicators += 1,
            _ => {}
        }
    }
    if listed_derivatives != derivatives {
        bad(format!("<ContinuousStateDerivative> lists {listed_derivatives:?}, the derivatives are {derivatives:?}"));
    }
    if indicators != declaration.event_indicators.len() {
        bad(format!(
            "{indicators} <EventIndicator>s for {} declared",
            declaration.event_indicators.len()
        ));
    }
    let fmi3 = declaration
        .fmi3
        .unwrap_or_else(|| bad("no FMI 3.0 interface declared".into()));
    let cs = root
        .child("CoSimulation")
        .unwrap_or_else(|| bad("no <CoSimulation>".into()));
    for (key, want) in [
        ("hasEventMode", fmi3.event_mode),
        ("mightReturnEarlyFromDoStep", fmi3.event_mode),
        ("providesIntermediateUpdate", fmi3.intermediate_update),
    ] {
        if cs.attr(key) != Some(bool_text(want)) {
            bad(format!(
                "{key} is {:?}, the declaration says {want}",
                cs.attr(key)
            ));
        }
    }
}

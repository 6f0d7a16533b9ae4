//! The FMI 3.0 modelDescription, generated from the FMI 2.0 one (the single source of the variables): the same
//! names and value references, `Real` as `Float64` and `Integer` as `Int32`, units through declared types,
//! ModelStructure by value reference, `time` and the event indicators as variables of their own (numbered after
//! the FMI 2.0 ones, as the runtime's FMI 3.0 front end expects), and the FMI 3.0 capability flags.
//!
//! `cargo xtask bundle` packages it as `target/fmu/fmi3/CasterWheel.fmu`; `cargo xtask fmi3-xml` prints it.

use std::fmt::Write as _;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// An element of the source XML: its name, attributes and children (text is not used by modelDescription).
#[derive(Debug, Default)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
}

impl Element {
    fn get(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
}

fn element(e: &BytesStart) -> Result<Element, String> {
    let attrs = e
        .attributes()
        .map(|a| {
            let a = a.map_err(|e| e.to_string())?;
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|e| e.to_string())?;
            Ok((a.key.as_ref().to_owned(), value.into_owned()))
        })
        .collect::<Result<_, String>>()?;
    Ok(Element {
        name: e.local_name().as_ref().to_owned(),
        attrs,
        children: Vec::new(),
    })
}

fn parse(xml: &str) -> Result<Element, String> {
    let mut reader = Reader::from_str(xml);
    let mut stack = vec![Element::default()];
    loop {
        match reader.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) => stack.push(element(&e)?),
            Event::Empty(e) => {
                let el = element(&e)?;
                stack.last_mut().expect("the document").children.push(el);
            }
            Event::End(_) => {
                let done = stack.pop().expect("balanced");
                stack
                    .last_mut()
                    .ok_or("unbalanced XML")?
                    .children
                    .push(done);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    stack
        .pop()
        .and_then(|doc| doc.children.into_iter().next())
        .ok_or_else(|| "empty modelDescription".to_owned())
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn attrs(pairs: &[(&str, &str)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

/// The event indicators of the FMI 2.0 FMU, in its order, as FMI 3.0 variables (name, description).
const EVENT_INDICATORS: [(&str, &str); 5] = [
    ("z_qL", "Event indicator: qL (the surface qL = 0)"),
    (
        "z_qL_minus_q_crit",
        "Event indicator: qL - q_crit (full sliding, positive side)",
    ),
    (
        "z_qL_plus_q_crit",
        "Event indicator: qL + q_crit (full sliding, negative side)",
    ),
    (
        "z_domain",
        "Event indicator: 100 sigma - |qL| (the model's domain)",
    ),
    (
        "z_rolling_speed",
        "Event indicator: the rolling speed u (the wheel would roll backwards at 0)",
    ),
];

/// The FMI 3.0 modelDescription for the FMI 2.0 one in `fmi2`.
pub fn from_fmi2(fmi2: &str) -> Result<String, String> {
    let root = parse(fmi2)?;
    let vars = root
        .child("ModelVariables")
        .ok_or("no ModelVariables")?
        .children
        .iter()
        .filter(|c| c.name == "ScalarVariable")
        .collect::<Vec<_>>();
    // FMI 2.0 refers to variables by 1-based index, FMI 3.0 by value reference.
    let vr_of_index = |index: &str| -> Result<String, String> {
        let i: usize = index
            .parse()
            .map_err(|_| format!("index {index:?} is not a number"))?;
        vars.get(i.wrapping_sub(1))
            .and_then(|v| v.get("valueReference"))
            .map(str::to_owned)
            .ok_or_else(|| format!("no variable at index {i}"))
    };
    let next_vr = vars
        .iter()
        .filter_map(|v| v.get("valueReference")?.parse::<u32>().ok())
        .max()
        .map_or(0, |m| m + 1);

    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let get = |k: &str| root.get(k).unwrap_or("");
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
            (
                "generationTool",
                "caster-wheel xtask (from the FMI 2.0 modelDescription)"
            ),
            ("variableNamingConvention", get("variableNamingConvention")),
        ])
    );
    let flag = |e: &Element, k: &str| e.get(k).unwrap_or("false").to_owned();
    if let Some(me) = root.child("ModelExchange") {
        let needs_step = if me.get("completedIntegratorStepNotNeeded") == Some("true") {
            "false"
        } else {
            "true"
        };
        let _ = writeln!(
            x,
            "  <ModelExchange{}/>",
            attrs(&[
                ("modelIdentifier", me.get("modelIdentifier").unwrap_or("")),
                ("needsCompletedIntegratorStep", needs_step),
                ("canGetAndSetFMUState", &flag(me, "canGetAndSetFMUstate")),
                ("canSerializeFMUState", &flag(me, "canSerializeFMUstate")),
                (
                    "providesDirectionalDerivatives",
                    &flag(me, "providesDirectionalDerivative")
                ),
                (
                    "providesAdjointDerivatives",
                    &flag(me, "providesDirectionalDerivative")
                ),
            ])
        );
    }
    if let Some(cs) = root.child("CoSimulation") {
        let _ = writeln!(
            x,
            "  <CoSimulation{}/>",
            attrs(&[
                ("modelIdentifier", cs.get("modelIdentifier").unwrap_or("")),
                ("canGetAndSetFMUState", &flag(cs, "canGetAndSetFMUstate")),
                ("canSerializeFMUState", &flag(cs, "canSerializeFMUstate")),
                (
                    "providesDirectionalDerivatives",
                    &flag(cs, "providesDirectionalDerivative")
                ),
                (
                    "providesAdjointDerivatives",
                    &flag(cs, "providesDirectionalDerivative")
                ),
                (
                    "canHandleVariableCommunicationStepSize",
                    &flag(cs, "canHandleVariableCommunicationStepSize"),
                ),
                (
                    "maxOutputDerivativeOrder",
                    cs.get("maxOutputDerivativeOrder").unwrap_or("0")
                ),
                ("providesIntermediateUpdate", "true"),
                ("mightReturnEarlyFromDoStep", "true"),
                ("canReturnEarlyAfterIntermediateUpdate", "true"),
                ("hasEventMode", "true"),
            ])
        );
    }
    // Units through declared types, one per unit and display unit, as the Reference FMUs write them: some
    // importers (rust-fmi 0.8) read a Float64's unit only from its type.
    let unit_type = |t: &Element| -> Option<(String, String, Option<String>)> {
        let unit = t.get("unit")?.to_owned();
        let display = t.get("displayUnit").map(str::to_owned);
        let name = match &display {
            Some(d) => format!("{unit} ({d})"),
            None => unit.clone(),
        };
        Some((name, unit, display))
    };
    let mut types: Vec<(String, String, Option<String>)> = Vec::new();
    for t in vars.iter().filter_map(|v| v.children.first()) {
        if let Some(ty) = unit_type(t).filter(|ty| !types.contains(ty)) {
            types.push(ty);
        }
    }
    for section in ["UnitDefinitions", "TypeDefinitions", "LogCategories"] {
        if section == "TypeDefinitions" {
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
            continue;
        }
        if let Some(s) = root.child(section) {
            let _ = writeln!(x, "  <{section}>");
            for c in &s.children {
                write_element(&mut x, c, 2);
            }
            let _ = writeln!(x, "  </{section}>");
        }
    }
    if let Some(de) = root.child("DefaultExperiment") {
        write_element(&mut x, de, 1);
    }

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        "    <Float64{}/>",
        attrs(&[
            ("name", "time"),
            ("valueReference", &next_vr.to_string()),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("description", "Simulation time"),
        ])
    );
    for v in &vars {
        let (kind, typed) = v
            .children
            .first()
            .map(|t| (t.name.as_str(), t))
            .ok_or_else(|| format!("{} has no type element", v.get("name").unwrap_or("?")))?;
        let element = match kind {
            "Real" => "Float64",
            "Integer" => "Int32",
            "Boolean" => "Boolean",
            "String" => "String",
            other => return Err(format!("type {other} is not mapped to FMI 3.0")),
        };
        let mut a: Vec<(String, String)> = [
            "name",
            "valueReference",
            "description",
            "causality",
            "variability",
            "initial",
        ]
        .iter()
        .filter_map(|k| v.get(k).map(|val| (k.to_string(), val.to_owned())))
        .collect();
        if let Some((name, _, _)) = unit_type(typed) {
            a.push(("declaredType".into(), name));
        }
        for (k, val) in &typed.attrs {
            match k.as_str() {
                "derivative" => a.push(("derivative".into(), vr_of_index(val)?)),
                "unit" | "displayUnit" => {}
                _ => a.push((k.clone(), val.clone())),
            }
        }
        let pairs: Vec<(&str, &str)> = a.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        let _ = writeln!(x, "    <{element}{}/>", attrs(&pairs));
    }
    for (i, (name, description)) in EVENT_INDICATORS.iter().enumerate() {
        let _ = writeln!(
            x,
            "    <Float64{}/>",
            attrs(&[
                ("name", name),
                ("valueReference", &(next_vr + 1 + i as u32).to_string()),
                ("description", description),
                ("causality", "local"),
                ("variability", "continuous"),
            ])
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");

    let structure = root.child("ModelStructure").ok_or("no ModelStructure")?;
    let _ = writeln!(x, "  <ModelStructure>");
    for (section, element) in [
        ("Outputs", "Output"),
        ("Derivatives", "ContinuousStateDerivative"),
        ("InitialUnknowns", "InitialUnknown"),
    ] {
        for u in structure
            .child(section)
            .map_or(&[][..], |s| &s.children[..])
        {
            let vr = vr_of_index(u.get("index").ok_or("Unknown without index")?)?;
            let mut pairs = vec![("valueReference".to_owned(), vr)];
            if let Some(deps) = u.get("dependencies") {
                let vrs = deps
                    .split_whitespace()
                    .map(vr_of_index)
                    .collect::<Result<Vec<_>, _>>()?;
                pairs.push(("dependencies".into(), vrs.join(" ")));
            }
            let pairs: Vec<(&str, &str)> = pairs
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            let _ = writeln!(x, "    <{element}{}/>", attrs(&pairs));
        }
    }
    for i in 0..EVENT_INDICATORS.len() {
        let _ = writeln!(
            x,
            "    <EventIndicator valueReference=\"{}\"/>",
            next_vr + 1 + i as u32
        );
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    Ok(x)
}

fn write_element(x: &mut String, e: &Element, depth: usize) {
    let pad = "  ".repeat(depth);
    let pairs: Vec<(&str, &str)> = e
        .attrs
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    if e.children.is_empty() {
        let _ = writeln!(x, "{pad}<{}{}/>", e.name, attrs(&pairs));
    } else {
        let _ = writeln!(x, "{pad}<{}{}>", e.name, attrs(&pairs));
        for c in &e.children {
            write_element(x, c, depth + 1);
        }
        let _ = writeln!(x, "{pad}</{}>", e.name);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generated() -> (Element, Element) {
        let fmi2 = std::fs::read_to_string(crate::root().join("modelDescription.xml")).unwrap();
        (
            parse(&fmi2).unwrap(),
            parse(&from_fmi2(&fmi2).unwrap()).unwrap(),
        )
    }

    #[test]
    fn every_variable_keeps_its_name_and_value_reference_and_states_name_their_derivatives_by_reference(
    ) {
        let (two, three) = generated();
        let vars3 = &three.child("ModelVariables").unwrap().children;
        let by_name = |n: &str| vars3.iter().find(|v| v.get("name") == Some(n));
        let vars2: Vec<&Element> = two
            .child("ModelVariables")
            .unwrap()
            .children
            .iter()
            .collect();
        for v in &vars2 {
            let name = v.get("name").unwrap();
            let w = by_name(name).unwrap_or_else(|| panic!("{name} is missing"));
            assert_eq!(w.get("valueReference"), v.get("valueReference"), "{name}");
            let typed = &v.children[0];
            let expected = match typed.name.as_str() {
                "Real" => "Float64",
                "Integer" => "Int32",
                other => other,
            };
            assert_eq!(w.name, expected, "{name}");
            if let Some(index) = typed.get("derivative") {
                let state = vars2[index.parse::<usize>().unwrap() - 1];
                assert_eq!(
                    w.get("derivative"),
                    state.get("valueReference"),
                    "der of {name}"
                );
            }
        }
        let indicators = two
            .get("numberOfEventIndicators")
            .unwrap()
            .parse::<usize>()
            .unwrap();
        let declared = three
            .child("ModelStructure")
            .unwrap()
            .children
            .iter()
            .filter(|c| c.name == "EventIndicator")
            .count();
        assert_eq!(declared, indicators);
        assert_eq!(vars3.len(), vars2.len() + 1 + indicators);
    }
}

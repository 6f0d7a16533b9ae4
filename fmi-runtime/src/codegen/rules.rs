//! The FMI 2.0 rules a variable must follow (§2.2.7): names, value references, types, units, the legal
//! causality/variability/initial combinations and start values.

use std::collections::{BTreeMap, BTreeSet};

use super::xml::{fail, Element};

#[derive(Debug)]
pub(super) struct Variable {
    pub(super) index: usize,
    pub(super) name: String,
    pub(super) vr: u32,
    pub(super) type_name: String,
    pub(super) causality: String,
    pub(super) variability: String,
    pub(super) initial: Option<String>,
    pub(super) start: Option<String>,
    pub(super) description: String,
    pub(super) unit: Option<String>,
    /// The Rust variant name: the XML name, with `der(x)` spelled `der_x`.
    pub(super) ident: String,
    /// For a derivative, the 1-based index of its state.
    pub(super) derivative: Option<usize>,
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

pub(super) fn collect_variables(root: &Element) -> Vec<Variable> {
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

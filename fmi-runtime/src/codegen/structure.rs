//! FMI 2.0 §2.2.8: `<ModelStructure>` against the rules and against the FMU's statement of its structure.

use std::fmt::Write as _;

use super::rules::Variable;
use super::xml::{fail, Element};
use crate::description::Structure;

/// The `<Unknown>`s of one section: index and, where given, the dependencies.
pub(super) fn unknowns(structure: &Element, section: &str) -> Vec<(usize, Option<Vec<usize>>)> {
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
pub(super) fn check_model_structure(root: &Element, vars: &[Variable], statement: &Structure) {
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

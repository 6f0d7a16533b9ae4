//! The codegen on a small description of its own: a state, its derivative, a parameter, an input, an output and
//! one event indicator, so that what is generated can be told from the input by hand.

use std::path::Path;

use super::xml::parse;
use super::*;

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Tiny" guid="{tiny}" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="Tiny" canNotUseMemoryManagementFunctions="true"/>
  <CoSimulation modelIdentifier="Tiny" canNotUseMemoryManagementFunctions="true" canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"/>
  <UnitDefinitions><Unit name="m"/><Unit name="m/s"/><Unit name="1"/></UnitDefinitions>
  <LogCategories>
    <Category name="logEvents"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/>
    <Category name="logStatusError"/><Category name="logStatusFatal"/><Category name="logStatistics"/>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01" tolerance="1e-6"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="7" causality="parameter" variability="fixed" description="gain">
      <Real start="2" unit="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input" description="input"><Real start="0" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output" initial="exact" description="state">
      <Real start="1" unit="m" nominal="0.5"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="2" description="its derivative"><Real derivative="3" unit="m/s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies="3"/></Outputs>
    <Derivatives><Unknown index="4" dependencies="2 3"/></Derivatives>
    <InitialUnknowns><Unknown index="4" dependencies="1 2 3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

const STRUCTURE: Structure = Structure {
    continuous_time: &[("x", &["x"]), ("der(x)", &["u", "x"])],
    initialization: &[("der(x)", &["k", "u", "x"])],
};

fn declaration(
    indicators: &'static [(&'static str, &'static str)],
    event_mode: bool,
) -> Declaration {
    Declaration {
        model_identifier: "Tiny",
        structure: STRUCTURE,
        event_indicators: indicators,
        fmi3: Some(Fmi3 {
            event_mode,
            intermediate_update: event_mode,
        }),
    }
}

const ONE: &[(&str, &str)] = &[("z_x", "x itself")];

fn generate(xml: &str, declaration: &Declaration) -> Generated {
    check_and_generate(xml, Path::new("md.xml"), Path::new("md3.xml"), declaration)
}

fn diagnosis(run: impl FnOnce() + std::panic::UnwindSafe) -> String {
    let payload = std::panic::catch_unwind(run).expect_err("the codegen should refuse");
    payload
        .downcast_ref::<String>()
        .cloned()
        .unwrap_or_default()
}

#[test]
fn the_fmi3_description_keeps_every_variable_and_numbers_time_and_the_indicators_after_them() {
    let three = generate(XML, &declaration(ONE, true)).fmi3.unwrap();
    let root = parse(&three);
    let vars = &root.child("ModelVariables").unwrap().children;
    let by_name = |n: &str| vars.iter().find(|v| v.attr("name") == Some(n)).unwrap();
    // Value references as in FMI 2.0; time at the largest + 1 = 8, the indicator at 9.
    for (name, vr, element) in [
        ("k", "7", "Float64"),
        ("u", "3", "Float64"),
        ("x", "1", "Float64"),
        ("der(x)", "2", "Float64"),
        ("time", "8", "Float64"),
        ("z_x", "9", "Float64"),
    ] {
        assert_eq!(by_name(name).attr("valueReference"), Some(vr), "{name}");
        assert_eq!(by_name(name).name, element, "{name}");
    }
    assert_eq!(by_name("time").attr("causality"), Some("independent"));
    // FMI 2.0 names the state by index (3), FMI 3.0 by value reference (1); the nominal goes along.
    assert_eq!(by_name("der(x)").attr("derivative"), Some("1"));
    assert_eq!(by_name("x").attr("nominal"), Some("0.5"));
    assert_eq!(by_name("u").attr("declaredType"), Some("m/s"));
    let structure = root.child("ModelStructure").unwrap();
    let entry = |element: &str| {
        structure
            .children
            .iter()
            .filter(|c| c.name == element)
            .map(|c| {
                (
                    c.attr("valueReference").unwrap_or_default().to_owned(),
                    c.attr("dependencies").map(str::to_owned),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(entry("Output"), [("1".to_owned(), Some("1".to_owned()))]);
    // Indices 2 3 are u, x: value references 3 1; at initialization k too (index 1, value reference 7).
    assert_eq!(
        entry("ContinuousStateDerivative"),
        [("2".to_owned(), Some("3 1".to_owned()))]
    );
    assert_eq!(
        entry("InitialUnknown"),
        [("2".to_owned(), Some("7 3 1".to_owned()))]
    );
    assert_eq!(entry("EventIndicator"), [("9".to_owned(), None)]);
    let cs = root.child("CoSimulation").unwrap();
    for key in [
        "hasEventMode",
        "mightReturnEarlyFromDoStep",
        "providesIntermediateUpdate",
    ] {
        assert_eq!(cs.attr(key), Some("true"), "{key}");
    }
}

#[test]
fn a_model_without_event_mode_gets_a_description_without_it() {
    let xml = XML.replace(
        "numberOfEventIndicators=\"1\"",
        "numberOfEventIndicators=\"0\"",
    );
    let generated = generate(&xml, &declaration(&[], false));
    let root = parse(generated.fmi3.as_deref().unwrap());
    let cs = root.child("CoSimulation").unwrap();
    for key in [
        "hasEventMode",
        "mightReturnEarlyFromDoStep",
        "providesIntermediateUpdate",
        "canReturnEarlyAfterIntermediateUpdate",
    ] {
        assert_eq!(cs.attr(key), Some("false"), "{key}");
    }
    let structure = root.child("ModelStructure").unwrap();
    assert!(structure
        .children
        .iter()
        .all(|c| c.name != "EventIndicator"));
    assert!(generated
        .rust
        .contains("fmi3: Some(::fmi_runtime::Fmi3 { event_mode: false"));
    assert!(generated.rust.contains("event_indicators: 0,"));
    // Without an FMI 3.0 interface there is no FMI 3.0 description.
    let two_only = Declaration {
        fmi3: None,
        ..declaration(&[], false)
    };
    assert!(generate(&xml, &two_only).fmi3.is_none());
}

#[test]
fn the_generated_description_states_the_facts_the_runtime_acts_on() {
    let rust = generate(XML, &declaration(ONE, true)).rust;
    for fact in [
        "model_exchange: true,",
        "states: 1,",
        "event_indicators: 1,",
        "last_value_reference: 7,",
        "max_input_derivative_order: 1,",
        "max_output_derivative_order: 1,",
        "pub const EVENT_INDICATOR_NAMES: [&str; 1] = [\"z_x\"];",
        "Parameter::k => RealVar::k,",
    ] {
        assert!(rust.contains(fact), "{fact} missing from\n{rust}");
    }
}

#[test]
fn a_declaration_that_disagrees_with_the_xml_fails_the_build_with_a_reason() {
    let wrong_count = diagnosis(|| {
        generate(XML, &declaration(&[], false));
    });
    assert!(
        wrong_count.contains("numberOfEventIndicators is 1; the declaration names 0"),
        "{wrong_count}"
    );
    let xml = XML.replace(
        "numberOfEventIndicators=\"1\"",
        "numberOfEventIndicators=\"0\"",
    );
    let events_without_indicators = diagnosis(move || {
        generate(&xml, &declaration(&[], true));
    });
    assert!(
        events_without_indicators.contains("no event indicators"),
        "{events_without_indicators}"
    );
}

#[test]
fn the_check_of_the_fmi3_description_catches_what_importers_would_trip_on() {
    let good = generate(XML, &declaration(ONE, true)).fmi3.unwrap();
    let d = declaration(ONE, true);
    fmi3::check(&good, &d);
    for (broken, why) in [
        (
            good.replace("valueReference=\"9\"", "valueReference=\"1\""),
            "declared twice",
        ),
        (
            good.replace("dependencies=\"7 3 1\"", "dependencies=\"7 3 42\""),
            "which is no variable",
        ),
        (
            good.replace("hasEventMode=\"true\"", "hasEventMode=\"false\""),
            "hasEventMode",
        ),
        (
            good.replace("derivative=\"1\"", "derivative=\"7\""),
            "is not a continuous Float64",
        ),
    ] {
        let message = diagnosis(|| fmi3::check(&broken, &d));
        assert!(message.contains(why), "{why}: {message}");
    }
}

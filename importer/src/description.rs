//! What an importer reads of modelDescription.xml, in either standard: the interfaces and their capabilities,
//! the variables, the outputs' dependencies, the numbers of states and event indicators. FMI 2.0's
//! ModelStructure indexes the variables from 1; FMI 3.0's names value references: both come out as value
//! references.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// The standard an archive is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// A variable's causality (both standards' names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// The type of a variable, as far as the importer reads values of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    /// FMI 2.0 Real, FMI 3.0 Float64.
    Real,
    /// FMI 2.0 Integer, FMI 3.0 Int32.
    Integer,
    /// Any other.
    Other,
}

/// One variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub value_type: ValueType,
    pub causality: Causality,
    /// `variability`, as written ("continuous" where the attribute is absent).
    pub variability: String,
    /// `initial`, where written.
    pub initial: Option<String>,
    /// `start`, where written.
    pub start: Option<String>,
}

/// What the Co-Simulation interface declares.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CoSimulation {
    /// `canInterpolateInputs` (FMI 2.0): the FMU takes first-order input derivatives.
    pub interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub output_derivative_order: u32,
    /// `providesDirectionalDerivative` (2.0) or `providesDirectionalDerivatives` (3.0).
    pub directional_derivatives: bool,
    /// `hasEventMode` (FMI 3.0).
    pub event_mode: bool,
}

/// The facts of one modelDescription.xml.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    pub standard: Standard,
    /// `guid` (2.0) or `instantiationToken` (3.0).
    pub token: String,
    /// The library's name: the Co-Simulation interface's `modelIdentifier`, else Model Exchange's.
    pub model_identifier: String,
    pub co_simulation: Option<CoSimulation>,
    pub model_exchange: bool,
    pub variables: Vec<Variable>,
    /// Each output of ModelStructure with the value references it depends on directly.
    pub outputs: Vec<(u32, Vec<u32>)>,
    /// Continuous states and event indicators.
    pub states: usize,
    pub indicators: usize,
}

/// Attribute `key` of `e`.
fn attribute(e: &BytesStart, key: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| err.to_string())?;
        if a.key.local_name().as_ref() == key {
            let v = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| err.to_string())?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn flag(e: &BytesStart, key: &str) -> Result<bool, String> {
    Ok(attribute(e, key)?.as_deref() == Some("true"))
}

fn numbers(text: Option<String>, what: &str) -> Result<Vec<u32>, String> {
    text.unwrap_or_default()
        .split_whitespace()
        .map(|n| {
            n.parse()
                .map_err(|_| format!("{what}: {n:?} is not a number"))
        })
        .collect()
}

fn causality(text: Option<&str>) -> Result<Causality, String> {
    Ok(match text.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "structuralParameter" => Causality::StructuralParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => return Err(format!("unknown causality {other:?}")),
    })
}

/// A ModelStructure entry before FMI 2.0's indices are resolved.
struct Unknown {
    of: u32,
    dependencies: Vec<u32>,
}

impl Description {
    /// Reads `xml`, of FMI 2.0 or FMI 3.0.
    pub fn parse(xml: &str) -> Result<Description, String> {
        let mut reader = Reader::from_str(xml);
        let mut d = Description {
            standard: Standard::Fmi2,
            token: String::new(),
            model_identifier: String::new(),
            co_simulation: None,
            model_exchange: false,
            variables: Vec::new(),
            outputs: Vec::new(),
            states: 0,
            indicators: 0,
        };
        let (mut me_identifier, mut section) = (String::new(), String::new());
        let mut outputs: Vec<Unknown> = Vec::new();
        // FMI 2.0: the ScalarVariable whose type element comes next.
        let mut pending: Option<Variable> = None;
        loop {
            let event = reader.read_event().map_err(|e| e.to_string())?;
            let (e, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    let name = e.local_name();
                    match name.as_ref() {
                        "ScalarVariable" => d.variables.extend(pending.take()),
                        "Outputs" | "Derivatives" | "InitialUnknowns" => section.clear(),
                        _ => {}
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = e.local_name().as_ref().to_owned();
            match name.as_str() {
                "fmiModelDescription" => {
                    let version = attribute(e, "fmiVersion")?.unwrap_or_default();
                    d.standard = if version.starts_with("3.") {
                        Standard::Fmi3
                    } else if version == "2.0" {
                        Standard::Fmi2
                    } else {
                        return Err(format!("fmiVersion {version:?} is neither 2.0 nor 3.x"));
                    };
                    let key = if d.standard == Standard::Fmi2 {
                        "guid"
                    } else {
                        "instantiationToken"
                    };
                    d.token = attribute(e, key)?.ok_or(format!("no {key}"))?;
                    if let Some(n) = attribute(e, "numberOfEventIndicators")? {
                        d.indicators = n
                            .parse()
                            .map_err(|_| format!("numberOfEventIndicators = {n:?}"))?;
                    }
                }
                "CoSimulation" => {
                    d.model_identifier = attribute(e, "modelIdentifier")?.unwrap_or_default();
                    d.co_simulation =
                        Some(CoSimulation {
                            interpolate_inputs: flag(e, "canInterpolateInputs")?,
                            output_derivative_order: attribute(e, "maxOutputDerivativeOrder")?
                                .map_or(Ok(0), |n| {
                                    n.parse()
                                        .map_err(|_| format!("maxOutputDerivativeOrder = {n:?}"))
                                })?,
                            directional_derivatives: flag(e, "providesDirectionalDerivative")?
                                || flag(e, "providesDirectionalDerivatives")?,
                            event_mode: flag(e, "hasEventMode")?,
                        });
                }
                "ModelExchange" => {
                    d.model_exchange = true;
                    me_identifier = attribute(e, "modelIdentifier")?.unwrap_or_default();
                }
                "ScalarVariable" => {
                    pending = Some(Variable {
                        name: attribute(e, "name")?.ok_or("a ScalarVariable without a name")?,
                        vr: attribute(e, "valueReference")?
                            .ok_or("a ScalarVariable without a valueReference")?
                            .parse()
                            .map_err(|_| "a valueReference that is not a number")?,
                        value_type: ValueType::Other,
                        causality: causality(attribute(e, "causality")?.as_deref())?,
                        variability: attribute(e, "variability")?
                            .unwrap_or_else(|| "continuous".into()),
                        initial: attribute(e, "initial")?,
                        start: None,
                    });
                    if empty {
                        d.variables.extend(pending.take());
                    }
                }
                "Real" | "Integer" | "Boolean" | "String" | "Enumeration" if pending.is_some() => {
                    let v = pending.as_mut().expect("checked");
                    v.value_type = match name.as_str() {
                        "Real" => ValueType::Real,
                        "Integer" => ValueType::Integer,
                        _ => ValueType::Other,
                    };
                    v.start = attribute(e, "start")?;
                }
                "Float64" | "Float32" | "Int8" | "UInt8" | "Int16" | "UInt16" | "Int32"
                | "UInt32" | "Int64" | "UInt64" | "Boolean" | "String" | "Binary"
                | "Enumeration" | "Clock"
                    if d.standard == Standard::Fmi3
                        && attribute(e, "valueReference")?.is_some() =>
                {
                    d.variables.push(Variable {
                        name: attribute(e, "name")?.ok_or("a variable without a name")?,
                        vr: attribute(e, "valueReference")?
                            .expect("checked")
                            .parse()
                            .map_err(|_| "a valueReference that is not a number")?,
                        value_type: match name.as_str() {
                            "Float64" => ValueType::Real,
                            "Int32" => ValueType::Integer,
                            _ => ValueType::Other,
                        },
                        causality: causality(attribute(e, "causality")?.as_deref())?,
                        variability: attribute(e, "variability")?
                            .unwrap_or_else(|| "continuous".into()),
                        initial: attribute(e, "initial")?,
                        start: attribute(e, "start")?,
                    });
                }
                "Outputs" | "Derivatives" | "InitialUnknowns" => section = name.clone(),
                "Unknown" => {
                    let index = attribute(e, "index")?.ok_or("an Unknown without an index")?;
                    let index = index.parse().map_err(|_| format!("index {index:?}"))?;
                    match section.as_str() {
                        "Outputs" => outputs.push(Unknown {
                            of: index,
                            dependencies: numbers(attribute(e, "dependencies")?, "dependencies")?,
                        }),
                        "Derivatives" => d.states += 1,
                        _ => {}
                    }
                }
                "Output" => outputs.push(Unknown {
                    of: attribute(e, "valueReference")?
                        .ok_or("an Output without a valueReference")?
                        .parse()
                        .map_err(|_| "an Output's valueReference is not a number")?,
                    dependencies: numbers(attribute(e, "dependencies")?, "dependencies")?,
                }),
                "ContinuousStateDerivative" => d.states += 1,
                "EventIndicator" => d.indicators += 1,
                _ => {}
            }
        }
        if d.model_identifier.is_empty() {
            d.model_identifier = me_identifier;
        }
        // FMI 2.0's indices (from 1, in the order of ModelVariables) to value references.
        let vr_of = |index: u32| -> Result<u32, String> {
            match d.standard {
                Standard::Fmi3 => Ok(index),
                Standard::Fmi2 => d
                    .variables
                    .get((index as usize).wrapping_sub(1))
                    .map(|v| v.vr)
                    .ok_or(format!(
                        "ModelStructure names variable {index}, which does not exist"
                    )),
            }
        };
        d.outputs = outputs
            .iter()
            .map(|u| {
                Ok((
                    vr_of(u.of)?,
                    u.dependencies
                        .iter()
                        .map(|&k| vr_of(k))
                        .collect::<Result<_, String>>()?,
                ))
            })
            .collect::<Result<_, String>>()?;
        Ok(d)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The value references of the variables of `value_type` and `causality`, in the description's order.
    pub fn references(&self, value_type: ValueType, causality: Causality) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| v.value_type == value_type && v.causality == causality)
            .map(|v| v.vr)
            .collect()
    }

    /// The first output of ModelStructure that depends on something, and the first thing it depends on.
    pub fn fed_through(&self) -> Option<(u32, u32)> {
        self.outputs
            .iter()
            .find_map(|(output, deps)| deps.first().map(|&known| (*output, known)))
    }

    /// What `output` depends on directly (ModelStructure), if it is listed.
    pub fn dependencies(&self, output: u32) -> Option<&[u32]> {
        self.outputs
            .iter()
            .find(|(o, _)| *o == output)
            .map(|(_, d)| d.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}" numberOfEventIndicators="2">
  <CoSimulation modelIdentifier="m" canInterpolateInputs="true" maxOutputDerivativeOrder="1"
    providesDirectionalDerivative="true"/>
  <ModelExchange modelIdentifier="m"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="7" causality="parameter" variability="fixed" initial="exact">
      <Real start="2"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="9" causality="output" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="9" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="4"><Real derivative="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies="1 2"/><Unknown index="4" dependencies=""/></Outputs>
    <Derivatives><Unknown index="5" dependencies="2"/></Derivatives>
    <InitialUnknowns><Unknown index="3" dependencies="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    const FMI3: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{t}">
  <CoSimulation modelIdentifier="m3" providesDirectionalDerivatives="true" hasEventMode="true"
    maxOutputDerivativeOrder="1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" initial="exact" start="0.5" nominal="0.1"/>
    <Float64 name="der(x)" valueReference="2" derivative="1"/>
    <Int32 name="n" valueReference="5" causality="output" variability="discrete"/>
    <Float64 name="z" valueReference="6" causality="local"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="5"/>
    <ContinuousStateDerivative valueReference="2" dependencies="1"/>
    <EventIndicator valueReference="6"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn both_standards_descriptions_give_the_same_facts() {
        let d = Description::parse(FMI2).unwrap();
        assert_eq!(d.standard, Standard::Fmi2);
        assert_eq!(
            (d.token.as_str(), d.model_identifier.as_str()),
            ("{g}", "m")
        );
        let cs = d.co_simulation.unwrap();
        assert!(cs.interpolate_inputs && cs.directional_derivatives && !cs.event_mode);
        assert_eq!(cs.output_derivative_order, 1);
        assert!(d.model_exchange);
        assert_eq!((d.states, d.indicators), (1, 2));
        // Indices from 1 become value references; the InitialUnknowns are not outputs.
        assert_eq!(d.outputs, vec![(9, vec![7, 3]), (9, vec![])]);
        assert_eq!(d.references(ValueType::Real, Causality::Input), vec![3]);
        assert_eq!(d.variable("n").unwrap().value_type, ValueType::Integer);
        assert_eq!(d.variable("k").unwrap().start.as_deref(), Some("2"));
        assert_eq!(d.variable("der(y)").unwrap().causality, Causality::Local);

        let d = Description::parse(FMI3).unwrap();
        assert_eq!(d.standard, Standard::Fmi3);
        assert_eq!(
            (d.token.as_str(), d.model_identifier.as_str()),
            ("{t}", "m3")
        );
        let cs = d.co_simulation.unwrap();
        assert!(!cs.interpolate_inputs && cs.directional_derivatives && cs.event_mode);
        assert!(!d.model_exchange);
        assert_eq!((d.states, d.indicators), (1, 1));
        assert_eq!(d.outputs, vec![(1, vec![1]), (5, vec![])]);
        assert_eq!(d.dependencies(1), Some(&[1][..]));
        assert_eq!(d.fed_through(), Some((1, 1)));
        assert_eq!(d.variable("x").unwrap().start.as_deref(), Some("0.5"));
        assert_eq!(d.variables.len(), 5);
    }

    #[test]
    fn what_no_importer_can_use_is_refused_with_what_it_is() {
        let no_version = FMI2.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#);
        assert!(Description::parse(&no_version).unwrap_err().contains("1.0"));
        let bad_index = FMI2.replace(
            r#"index="3" dependencies="1 2""#,
            r#"index="30" dependencies="1 2""#,
        );
        assert!(Description::parse(&bad_index)
            .unwrap_err()
            .contains("variable 30"));
        let no_token = FMI3.replace(r#"instantiationToken="{t}""#, "");
        assert!(Description::parse(&no_token)
            .unwrap_err()
            .contains("instantiationToken"));
    }
}

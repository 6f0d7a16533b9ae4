//! A system of FMUs and their connections, read from an OSP system structure (`OspSystemStructure.xml`, the
//! format libcosim reads): the simulators with their sources and Real and Integer initial values, the variable connections,
//! the base step and the start time.

use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use quick_xml::XmlVersion;

use crate::Error;

/// One FMU of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulator {
    /// Its instance name.
    pub name: String,
    /// The FMU archive.
    pub source: PathBuf,
    /// Values set before initialization, by variable name (an Integer's exactly, as the master sets it by the
    /// variable's type).
    pub initial_values: Vec<(String, f64)>,
}

/// A variable of one simulator.
#[derive(Clone, Debug, PartialEq)]
pub struct Endpoint {
    /// The simulator's name.
    pub simulator: String,
    /// The variable's name.
    pub variable: String,
}

/// The system: what the master instantiates and connects.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The communication step, s.
    pub base_step: f64,
    /// The start time, s.
    pub start: f64,
    /// The simulators, in the file's order (Gauss–Seidel's default order).
    pub simulators: Vec<Simulator>,
    /// Variable connections, each a pair of endpoints in either order: the master tells output from input by
    /// the FMUs' causalities.
    pub connections: Vec<(Endpoint, Endpoint)>,
}

fn attribute(e: &BytesStart, key: &str) -> Result<Option<String>, Error> {
    for a in e.attributes() {
        let a = a.map_err(|err| Error::Config(err.to_string()))?;
        if a.key.local_name().as_ref() == key {
            let v = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| Error::Config(err.to_string()))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn required(e: &BytesStart, key: &str) -> Result<String, Error> {
    attribute(e, key)?.ok_or_else(|| {
        Error::Config(format!(
            "<{}> lacks the attribute {key}",
            e.local_name().as_ref()
        ))
    })
}

fn number(text: &str, what: &str) -> Result<f64, Error> {
    text.trim()
        .parse()
        .map_err(|_| Error::Config(format!("{what} = {text:?} is not a number")))
}

impl System {
    /// Reads an OSP system structure; sources are relative to the file's directory.
    pub fn from_osp_file(path: &Path) -> Result<System, Error> {
        let xml = std::fs::read_to_string(path)
            .map_err(|e| Error::Config(format!("{}: {e}", path.display())))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        System::from_osp(&xml, dir).map_err(|e| Error::Config(format!("{}: {e}", path.display())))
    }

    /// Parses the text of an OSP system structure, with sources relative to `dir`.
    pub fn from_osp(xml: &str, dir: &Path) -> Result<System, Error> {
        let mut system = System {
            base_step: f64::NAN,
            start: 0.0,
            simulators: Vec::new(),
            connections: Vec::new(),
        };
        let mut reader = Reader::from_str(xml);
        let mut text_of: Option<String> = None;
        let mut initial_variable: Option<String> = None;
        let mut pending: Vec<Endpoint> = Vec::new();
        loop {
            let event = reader
                .read_event()
                .map_err(|e| Error::Config(e.to_string()))?;
            match event {
                Event::Start(e) | Event::Empty(e) => match e.local_name().as_ref() {
                    "BaseStepSize" | "StartTime" => text_of = Some(e.local_name().as_ref().into()),
                    "Simulator" => system.simulators.push(Simulator {
                        name: required(&e, "name")?,
                        source: dir.join(required(&e, "source")?),
                        initial_values: Vec::new(),
                    }),
                    "InitialValue" => initial_variable = Some(required(&e, "variable")?),
                    kind @ ("Real" | "Integer") => {
                        let (Some(var), Some(sim)) =
                            (initial_variable.take(), system.simulators.last_mut())
                        else {
                            return Err(Error::Config(format!("<{kind}> outside <InitialValue>")));
                        };
                        let value = number(&required(&e, "value")?, &var)?;
                        if kind == "Integer" && value.fract() != 0.0 {
                            return Err(Error::Config(format!(
                                "initial value of {var}: {value} is not an Integer"
                            )));
                        }
                        sim.initial_values.push((var, value));
                    }
                    "Boolean" | "String" if initial_variable.is_some() => {
                        return Err(Error::Config(format!(
                            "initial value of {}: only Real and Integer initial values are supported",
                            initial_variable.unwrap_or_default()
                        )))
                    }
                    "VariableConnection" => pending.clear(),
                    "Variable" => pending.push(Endpoint {
                        simulator: required(&e, "simulator")?,
                        variable: required(&e, "name")?,
                    }),
                    "SignalConnection" | "VariableGroupConnection" | "SignalGroupConnection" => {
                        return Err(Error::Config(format!(
                            "<{}> is not supported: connect variables one by one",
                            e.local_name().as_ref()
                        )))
                    }
                    _ => {}
                },
                Event::Text(t) => {
                    if let Some(what) = text_of.take() {
                        let text = t.xml_content(XmlVersion::Implicit1_0);
                        let value = number(&text, &what)?;
                        if what == "BaseStepSize" {
                            system.base_step = value;
                        } else {
                            system.start = value;
                        }
                    }
                }
                Event::End(e) if e.local_name().as_ref() == "VariableConnection" => {
                    match <[Endpoint; 2]>::try_from(std::mem::take(&mut pending)) {
                        Ok([a, b]) => system.connections.push((a, b)),
                        Err(v) => {
                            return Err(Error::Config(format!(
                                "a VariableConnection joins {} variables, not 2",
                                v.len()
                            )))
                        }
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if system.base_step.is_nan() || system.base_step <= 0.0 {
            return Err(Error::Config(
                "no positive <BaseStepSize>: the master needs a communication step".into(),
            ));
        }
        Ok(system)
    }

    /// Sets (or adds) a Real initial value of one simulator.
    pub fn set_initial(
        &mut self,
        simulator: &str,
        variable: &str,
        value: f64,
    ) -> Result<(), Error> {
        let sim = self
            .simulators
            .iter_mut()
            .find(|s| s.name == simulator)
            .ok_or_else(|| Error::Config(format!("no simulator called {simulator:?}")))?;
        match sim.initial_values.iter_mut().find(|(v, _)| v == variable) {
            Some(entry) => entry.1 = value,
            None => sim.initial_values.push((variable.to_owned(), value)),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_osp_file_gives_its_simulators_connections_and_step() {
        let xml = r#"<?xml version="1.0"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.5</StartTime>
  <BaseStepSize>1e-3</BaseStepSize>
  <Simulators>
    <Simulator name="a" source="A.fmu">
      <InitialValues><InitialValue variable="x"><Real value="0.01"/></InitialValue></InitialValues>
    </Simulator>
    <Simulator name="b" source="sub/B.fmu">
      <InitialValues><InitialValue variable="n"><Integer value="1"/></InitialValue></InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection><Variable simulator="a" name="y"/><Variable simulator="b" name="u"/></VariableConnection>
  </Connections>
</OspSystemStructure>"#;
        let s = System::from_osp(xml, Path::new("/sys")).unwrap();
        assert_eq!((s.start, s.base_step), (0.5, 1e-3));
        assert_eq!(s.simulators[0].initial_values, vec![("x".to_owned(), 0.01)]);
        assert_eq!(s.simulators[1].source, Path::new("/sys/sub/B.fmu"));
        assert_eq!(s.simulators[1].initial_values, vec![("n".to_owned(), 1.0)]);
        let half = xml.replace(r#"<Integer value="1"/>"#, r#"<Integer value="1.5"/>"#);
        let err = System::from_osp(&half, Path::new("/")).unwrap_err();
        assert!(err.to_string().contains("not an Integer"), "{err}");
        assert_eq!(s.connections.len(), 1);
        assert_eq!(s.connections[0].1.variable, "u");
        let no_step = xml.replace("<BaseStepSize>1e-3</BaseStepSize>", "");
        let err = System::from_osp(&no_step, Path::new("/")).unwrap_err();
        assert!(err.to_string().contains("BaseStepSize"), "{err}");
        let three = xml.replace(
            "</VariableConnection>",
            "<Variable simulator=\"b\" name=\"v\"/></VariableConnection>",
        );
        let err = System::from_osp(&three, Path::new("/")).unwrap_err();
        assert!(err.to_string().contains("3 variables"), "{err}");
    }
}

//! The coupled systems `cargo xtask bundle` writes beside the FMUs (docs/coupling.md): the caster wheel on its
//! laterally flexible strut, the trolley with two casters (two instances of one CasterWheel.fmu), and the car
//! towing a trailer (Car.fmu and CasterWheel.fmu with a trailer's parameters, docs/car-trailer.md), each as an
//! OSP system structure (libcosim) and as an SSP 1.0 system structure description, in a directory and as an
//! `.ssp` archive.
//!
//! One description below gives both files, so they cannot disagree.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::bundle::write_zip;
use crate::docs::{escape, ModelDescription};
use crate::{output_dir, root, target_dir};

/// A component: its instance name, the folder of its modelDescription.xml and its archive's name.
struct Component {
    name: &'static str,
    dir: &'static str,
    fmu: &'static str,
    initial_values: &'static [(&'static str, f64)],
}

/// One connection, from an output to an input.
#[derive(Clone, Copy)]
struct Connection {
    from: (&'static str, &'static str),
    to: (&'static str, &'static str),
}

/// A coupled system.
struct SystemSpec {
    /// An identifier (letters, digits, underscores; not starting with a digit): OMSimulator refuses other names.
    name: &'static str,
    /// The `.ssp` archive's file name.
    archive: &'static str,
    description: &'static str,
    step: f64,
    stop: f64,
    components: &'static [Component],
    connections: &'static [Connection],
}

/// The caster on the strut: the strut carries the king pin (V_y, a_y, V) and takes the caster's lateral load.
const STRUT_CASTER: SystemSpec = SystemSpec {
    name: "strut_caster",
    archive: "StrutCaster.ssp",
    description:
        "The shimmying caster wheel on a laterally flexible strut (m_s y'' + c_s y' + k_s y = F_y)",
    step: 1e-3,
    stop: 10.0,
    components: &[
        Component {
            name: "caster",
            dir: "",
            fmu: "CasterWheel.fmu",
            initial_values: &[("psi", 0.01)],
        },
        Component {
            name: "strut",
            dir: "strut",
            fmu: "Strut.fmu",
            initial_values: &[],
        },
    ],
    connections: &[
        Connection {
            from: ("caster", "F_y"),
            to: ("strut", "F_y"),
        },
        Connection {
            from: ("strut", "V_y"),
            to: ("caster", "V_y"),
        },
        Connection {
            from: ("strut", "a_y"),
            to: ("caster", "a_y"),
        },
        Connection {
            from: ("strut", "V"),
            to: ("caster", "V"),
        },
    ],
};

/// A caster's six carrier inputs, fed from its pin's outputs on the trolley, and its three loads, fed back.
macro_rules! caster_on_pin {
    ($caster:literal, $pin:literal) => {
        [
            Connection {
                from: ("trolley", concat!("V_", $pin)),
                to: ($caster, "V"),
            },
            Connection {
                from: ("trolley", concat!("V_y_", $pin)),
                to: ($caster, "V_y"),
            },
            Connection {
                from: ("trolley", concat!("a_x_", $pin)),
                to: ($caster, "a_x"),
            },
            Connection {
                from: ("trolley", concat!("a_y_", $pin)),
                to: ($caster, "a_y"),
            },
            Connection {
                from: ("trolley", concat!("theta_", $pin)),
                to: ($caster, "theta"),
            },
            Connection {
                from: ("trolley", concat!("theta_dot_", $pin)),
                to: ($caster, "theta_dot"),
            },
            Connection {
                from: ($caster, "F_x"),
                to: ("trolley", concat!("F_x_", $pin)),
            },
            Connection {
                from: ($caster, "F_y"),
                to: ("trolley", concat!("F_y_", $pin)),
            },
            Connection {
                from: ($caster, "T_z"),
                to: ("trolley", concat!("T_z_", $pin)),
            },
        ]
    };
}

/// The connections of the trolley system: both casters on their pins.
const TROLLEY_CONNECTIONS: [Connection; 18] = {
    let (a, b) = (
        caster_on_pin!("caster_1", "1"),
        caster_on_pin!("caster_2", "2"),
    );
    [
        a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], b[0], b[1], b[2], b[3], b[4], b[5],
        b[6], b[7], b[8],
    ]
};

/// The trolley with two casters: one CasterWheel.fmu instantiated twice, each caster on a king pin of the
/// trolley, which takes their loads. Both casters start at the FMU's psi = 0.01 rad (in phase): the file sets no
/// initial values, since libcosim's SSP import applies none to an output (psi is one; it warns "Non-input
/// causality" and keeps the start value), and the OSP file and the SSP must start the same system.
const TROLLEY_CASTERS: SystemSpec = SystemSpec {
    name: "trolley_casters",
    archive: "TrolleyCasters.ssp",
    description: "A towed trolley on a fixed axle carrying two swivel casters, the same CasterWheel FMU twice",
    step: 1e-3,
    stop: 10.0,
    components: &[
        Component {
            name: "trolley",
            dir: "trolley",
            fmu: "Trolley.fmu",
            initial_values: &[],
        },
        Component {
            name: "caster_1",
            dir: "",
            fmu: "CasterWheel.fmu",
            initial_values: &[],
        },
        Component {
            name: "caster_2",
            dir: "",
            fmu: "CasterWheel.fmu",
            initial_values: &[],
        },
    ],
    connections: &TROLLEY_CONNECTIONS,
};

/// The trailer's six carrier inputs from the car's hitch, its three loads on the hitch, the loads' linear model in
/// the hitch's acceleration (which the car uses only where its hitch_loads = 1), and its vertical load on the hitch
/// (0 unless its own_loads = 1; the car reads it only where its axle_loads = 1), all name to name.
const CAR_TRAILER_CONNECTIONS: [Connection; 16] = {
    const fn link(from: &'static str, to: &'static str, name: &'static str) -> Connection {
        Connection {
            from: (from, name),
            to: (to, name),
        }
    }
    [
        link("car", "trailer", "V"),
        link("car", "trailer", "V_y"),
        link("car", "trailer", "a_x"),
        link("car", "trailer", "a_y"),
        link("car", "trailer", "theta"),
        link("car", "trailer", "theta_dot"),
        link("trailer", "car", "F_x"),
        link("trailer", "car", "F_y"),
        link("trailer", "car", "T_z"),
        link("trailer", "car", "loads_a_x"),
        link("trailer", "car", "loads_a_y"),
        link("trailer", "car", "dFx_da_x"),
        link("trailer", "car", "dFx_da_y"),
        link("trailer", "car", "dFy_da_x"),
        link("trailer", "car", "dFy_da_y"),
        link("trailer", "car", "F_hz"),
    ]
};

/// The car: its start values, and hitch_loads written out at 0 (the loads as the trailer gives them, as libcosim's
/// and the own master's results so far): 1 makes the car solve the loop through the hitch inside its step. Its
/// axles' tyres are given at their static loads with the trailer (systems::car_trailer::loads::static_loads, which
/// tests/car_trailer.rs holds these to): with axle_loads = 1 the tyres at rest are the ones given, as the
/// monolithic model's are; with 0 (the default) the loads are not read.
const CAR_VALUES: [(&str, f64); 3] = [
    ("hitch_loads", 0.0),
    ("F_z0_f", 8885.062842980933),
    ("F_z0_r", 9387.9949903524),
];

/// The trailer: the CasterWheel FMU with a single-axle trailer's parameters, its tyre by the brush model. They
/// are systems::car_trailer's `trailer_parameters` (which xtask cannot link): tests/car_trailer.rs runs this system
/// against the monolithic model of those, and a difference would stop its errors converging. Its start angle is the
/// CasterWheel's psi = 0.01 rad (an output, which libcosim's SSP import does not set), 0.01 rad of articulation
/// behind a car at its start values (20 m/s, below the snaking speed). Its tyre is given at its static axle load
/// m g l_C / l (F_z0, and the load input F_z at it: the tyre given, bit for bit), with the heights of the monolithic
/// model's pitch (the centre of gravity at 1.0 m, the hitch at 0.45 m) for own_loads = 1.
const TRAILER_VALUES: [(&str, f64); 15] = [
    ("m", 2000.0),
    ("J_C", 3000.0),
    ("l_C", 2.8),
    ("l", 3.0),
    ("k_t", 0.0),
    ("d_t", 0.0),
    ("tyre_input", 1.0),
    ("C_alpha", 80_000.0),
    ("F_slide", 18_300.0),
    ("a", 0.07),
    ("sigma", 0.5),
    ("F_z0", 18305.746666666666),
    ("F_z", 18305.746666666666),
    ("h_C", 1.0),
    ("h_H", 0.45),
];

/// The car towing the trailer.
const CAR_TRAILER: SystemSpec = SystemSpec {
    name: "car_trailer",
    archive: "CarTrailer.ssp",
    description: "A car (the bicycle model, the paper's tyre on each axle) towing a single-axle trailer, the \
                  CasterWheel FMU with a trailer's parameters",
    step: 1e-3,
    stop: 10.0,
    components: &[
        Component {
            name: "car",
            dir: "car",
            fmu: "Car.fmu",
            initial_values: &CAR_VALUES,
        },
        Component {
            name: "trailer",
            dir: "",
            fmu: "CasterWheel.fmu",
            initial_values: &TRAILER_VALUES,
        },
    ],
    connections: &CAR_TRAILER_CONNECTIONS,
};

/// Every system the bundle writes.
const SYSTEMS: [&SystemSpec; 3] = [&STRUT_CASTER, &TROLLEY_CASTERS, &CAR_TRAILER];

/// A component's initial value as its XML type gives it: the element's name (Real, Integer) and the value's
/// text.
fn typed_value(md: &ModelDescription, var: &str, value: f64) -> Result<(String, String), String> {
    let v = md
        .variables
        .iter()
        .find(|v| v.name == var)
        .ok_or_else(|| format!("{}: no variable {var}", md.model_name))?;
    let text = match v.type_name.as_str() {
        "Integer" if value.fract() == 0.0 => format!("{}", value as i64),
        "Real" => format!("{value:?}"),
        other => {
            return Err(format!(
                "{var} = {value}: a {other} initial value is not written"
            ))
        }
    };
    Ok((v.type_name.clone(), text))
}

fn model_description(c: &Component) -> Result<ModelDescription, String> {
    let path = root().join(c.dir).join("modelDescription.xml");
    let xml = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    ModelDescription::parse(&xml)
}

/// The OSP system structure (libcosim's format), with the FMUs beside it.
fn osp(spec: &SystemSpec) -> Result<String, String> {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, "<!-- {} -->", escape(spec.description));
    let _ = writeln!(
        x,
        r#"<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">"#
    );
    let _ = writeln!(x, "  <StartTime>0.0</StartTime>");
    let _ = writeln!(x, "  <BaseStepSize>{:e}</BaseStepSize>", spec.step);
    // libcosim reads the element as required, although its schema gives this default.
    let _ = writeln!(x, "  <Algorithm>fixedStep</Algorithm>");
    let _ = writeln!(x, "  <Simulators>");
    for c in spec.components {
        let _ = writeln!(x, r#"    <Simulator name="{}" source="{}">"#, c.name, c.fmu);
        if !c.initial_values.is_empty() {
            let _ = writeln!(x, "      <InitialValues>");
            let md = model_description(c)?;
            for &(var, value) in c.initial_values {
                let (kind, text) = typed_value(&md, var, value)?;
                let _ = writeln!(
                    x,
                    r#"        <InitialValue variable="{var}"><{kind} value="{text}"/></InitialValue>"#
                );
            }
            let _ = writeln!(x, "      </InitialValues>");
        }
        let _ = writeln!(x, "    </Simulator>");
    }
    let _ = writeln!(x, "  </Simulators>");
    let _ = writeln!(x, "  <Connections>");
    for c in spec.connections {
        let _ = writeln!(
            x,
            r#"    <VariableConnection><Variable simulator="{}" name="{}"/><Variable simulator="{}" name="{}"/></VariableConnection>"#,
            c.from.0, c.from.1, c.to.0, c.to.1
        );
    }
    let _ = writeln!(x, "  </Connections>");
    let _ = writeln!(x, "</OspSystemStructure>");
    Ok(x)
}

/// The SSP 1.0 system structure description, with the FMUs under `prefix` (relative to the SSD). Every input
/// and output of each FMU is a connector; the initial values are an inline parameter set; the step is libcosim's
/// annotation of the DefaultExperiment.
fn ssd(spec: &SystemSpec, prefix: &str) -> Result<String, String> {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<ssd:SystemStructureDescription name="{}" version="1.0"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"
    xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd">"#,
        spec.name
    );
    let _ = writeln!(
        x,
        r#"  <ssd:System name="{}" description="{}">"#,
        spec.name,
        escape(spec.description)
    );
    let _ = writeln!(x, "    <ssd:Elements>");
    for c in spec.components {
        let md = model_description(c)?;
        let _ = writeln!(
            x,
            r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="{prefix}{}">"#,
            c.name, c.fmu
        );
        let _ = writeln!(x, "        <ssd:Connectors>");
        for v in md
            .variables
            .iter()
            .filter(|v| matches!(v.causality.as_str(), "input" | "output"))
        {
            let _ = writeln!(
                x,
                r#"          <ssd:Connector name="{}" kind="{}"><ssc:{}/></ssd:Connector>"#,
                v.name, v.causality, v.type_name
            );
        }
        let _ = writeln!(x, "        </ssd:Connectors>");
        if !c.initial_values.is_empty() {
            let _ = writeln!(x, "        <ssd:ParameterBindings>");
            let _ = writeln!(x, "          <ssd:ParameterBinding>");
            let _ = writeln!(x, "            <ssd:ParameterValues>");
            let _ = writeln!(
                x,
                r#"              <ssv:ParameterSet version="1.0" name="initialValues">"#
            );
            let _ = writeln!(x, "                <ssv:Parameters>");
            for &(var, value) in c.initial_values {
                let (kind, text) = typed_value(&md, var, value)?;
                let _ = writeln!(
                    x,
                    r#"                  <ssv:Parameter name="{var}"><ssv:{kind} value="{text}"/></ssv:Parameter>"#
                );
            }
            let _ = writeln!(x, "                </ssv:Parameters>");
            let _ = writeln!(x, "              </ssv:ParameterSet>");
            let _ = writeln!(x, "            </ssd:ParameterValues>");
            let _ = writeln!(x, "          </ssd:ParameterBinding>");
            let _ = writeln!(x, "        </ssd:ParameterBindings>");
        }
        let _ = writeln!(x, "      </ssd:Component>");
    }
    let _ = writeln!(x, "    </ssd:Elements>");
    let _ = writeln!(x, "    <ssd:Connections>");
    for c in spec.connections {
        let _ = writeln!(
            x,
            r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
            c.from.0, c.from.1, c.to.0, c.to.1
        );
    }
    let _ = writeln!(x, "    </ssd:Connections>");
    // OMSimulator takes the system's type (a co-simulation with its fixed-step master) only from its own
    // annotation; without it the import stops. libcosim and fmpy skip annotations of other types.
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(x, r#"      <ssc:Annotation type="org.openmodelica">"#);
    let _ = writeln!(x, "        <oms:Annotations>");
    let _ = writeln!(x, "          <oms:SimulationInformation>");
    let _ = writeln!(
        x,
        r#"            <oms:FixedStepMaster description="oms-ma" stepSize="{:e}" relativeTolerance="1e-9"/>"#,
        spec.step
    );
    let _ = writeln!(x, "          </oms:SimulationInformation>");
    let _ = writeln!(x, "        </oms:Annotations>");
    let _ = writeln!(x, "      </ssc:Annotation>");
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:System>");
    let _ = writeln!(
        x,
        r#"  <ssd:DefaultExperiment startTime="0.0" stopTime="{:?}">"#,
        spec.stop
    );
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(
        x,
        r#"      <ssc:Annotation type="com.opensimulationplatform">"#
    );
    let _ = writeln!(
        x,
        r#"        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{:e}"/></osp:Algorithm>"#,
        spec.step
    );
    let _ = writeln!(x, "      </ssc:Annotation>");
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:DefaultExperiment>");
    let _ = writeln!(x, "</ssd:SystemStructureDescription>");
    Ok(x)
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// `target/systems/<name>/` and `target/systems/<Archive>.ssp` of one system.
fn system_paths(spec: &SystemSpec) -> (PathBuf, PathBuf) {
    let systems = target_dir().join("systems");
    (systems.join(spec.name), systems.join(spec.archive))
}

/// `target/systems/strut_caster/` and `target/systems/StrutCaster.ssp`.
pub fn paths() -> (PathBuf, PathBuf) {
    system_paths(&STRUT_CASTER)
}

/// The car and trailer's folder and archive.
pub fn car_trailer_paths() -> (PathBuf, PathBuf) {
    system_paths(&CAR_TRAILER)
}

/// Writes, for every system, `target/systems/<name>/` (the FMUs, OspSystemStructure.xml, SystemStructure.ssd)
/// and `target/systems/<Archive>.ssp` (SystemStructure.ssd with the FMUs under `resources/`, each archive once
/// however many components instantiate it) from the FMUs in `fmu_dir`.
pub fn write_systems(fmu_dir: &Path) -> Result<(), String> {
    output_dir("systems")?;
    for spec in SYSTEMS {
        let (dir, ssp) = system_paths(spec);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut archive: Vec<(String, Vec<u8>)> = vec![(
            "SystemStructure.ssd".to_owned(),
            ssd(spec, "resources/")?.into_bytes(),
        )];
        for c in spec.components {
            let entry = format!("resources/{}", c.fmu);
            if archive.iter().any(|(name, _)| *name == entry) {
                continue;
            }
            let source = fmu_dir.join(c.fmu);
            let bytes = std::fs::read(&source).map_err(|e| format!("{}: {e}", source.display()))?;
            write(&dir.join(c.fmu), &bytes)?;
            archive.push((entry, bytes));
        }
        write(&dir.join("OspSystemStructure.xml"), osp(spec)?.as_bytes())?;
        write(&dir.join("SystemStructure.ssd"), ssd(spec, "")?.as_bytes())?;
        let entries: Vec<(String, &[u8])> = archive
            .iter()
            .map(|(n, b)| (n.clone(), b.as_slice()))
            .collect();
        write_zip(&ssp, &entries).map_err(|e| format!("{}: {e}", ssp.display()))?;
        eprintln!("xtask: wrote {} and {}", dir.display(), ssp.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_identifier(name: &str) -> bool {
        let mut chars = name.chars();
        chars
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    }

    /// What OMSimulator needs to import the SSP (docs/coupling.md): an identifier for the system's name and its
    /// fixed-step master's annotation inside `<ssd:System>`, after the connections, with the system's step.
    #[test]
    fn the_ssd_has_what_omsimulator_needs() {
        assert!(is_identifier(STRUT_CASTER.name));
        assert!(!is_identifier("strut-caster") && !is_identifier("1strut"));
        let x = ssd(&STRUT_CASTER, "").unwrap();
        let system = &x[x.find("<ssd:System ").unwrap()..x.find("</ssd:System>").unwrap()];
        assert!(system.contains(&format!(r#"name="{}""#, STRUT_CASTER.name)));
        let annotation = system
            .find(r#"<ssc:Annotation type="org.openmodelica">"#)
            .unwrap();
        assert!(system.find("</ssd:Connections>").unwrap() < annotation);
        let master = &system[annotation..];
        assert!(master.contains(r#"<oms:FixedStepMaster description="oms-ma" stepSize="1e-3""#));
        let namespace = r#"xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd""#;
        assert!(x.contains(namespace));
    }
}

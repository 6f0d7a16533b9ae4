//! `documentation/index.html`, rendered from modelDescription.xml so that the documented variables are the ones
//! the FMU has.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// One ScalarVariable, as far as the documentation needs it.
#[derive(Debug, Default)]
pub struct Variable {
    pub name: String,
    pub value_reference: String,
    pub causality: String,
    pub variability: String,
    pub description: String,
    pub type_name: String,
    pub unit: String,
    pub start: String,
}

/// What the documentation shows of modelDescription.xml.
#[derive(Debug, Default)]
pub struct ModelDescription {
    pub model_name: String,
    pub model_identifier: String,
    pub guid: String,
    pub description: String,
    pub default_experiment: Vec<(String, String)>,
    pub variables: Vec<Variable>,
}

fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>, String> {
    e.attributes()
        .map(|a| {
            let a = a.map_err(|e| e.to_string())?;
            let key = a.key.as_ref().to_owned();
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|e| e.to_string())?
                .into_owned();
            Ok((key, value))
        })
        .collect()
}

fn get(attrs: &[(String, String)], key: &str) -> String {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.clone())
        .unwrap_or_default()
}

impl ModelDescription {
    /// Reads the parts of the XML the documentation shows.
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription::default();
        loop {
            let event = reader
                .read_event()
                .map_err(|e| format!("modelDescription.xml: {e}"))?;
            let (Event::Start(e) | Event::Empty(e)) = event else {
                if matches!(event, Event::Eof) {
                    break;
                }
                continue;
            };
            let attrs = attributes(&e)?;
            match e.local_name().as_ref() {
                "fmiModelDescription" => {
                    md.model_name = get(&attrs, "modelName");
                    md.guid = get(&attrs, "guid");
                    md.description = get(&attrs, "description");
                }
                "CoSimulation" => md.model_identifier = get(&attrs, "modelIdentifier"),
                "DefaultExperiment" => md.default_experiment = attrs,
                "ScalarVariable" => md.variables.push(Variable {
                    name: get(&attrs, "name"),
                    value_reference: get(&attrs, "valueReference"),
                    causality: get(&attrs, "causality"),
                    variability: get(&attrs, "variability"),
                    description: get(&attrs, "description"),
                    ..Variable::default()
                }),
                name @ ("Real" | "Integer" | "Boolean" | "String") => {
                    if let Some(v) = md.variables.last_mut().filter(|v| v.type_name.is_empty()) {
                        v.type_name = name.to_owned();
                        v.unit = get(&attrs, "unit");
                        v.start = get(&attrs, "start");
                    }
                }
                _ => {}
            }
        }
        if md.model_identifier.is_empty() {
            return Err(
                "modelDescription.xml has no <CoSimulation modelIdentifier=...>".to_owned(),
            );
        }
        Ok(md)
    }
}

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn variable_rows(md: &ModelDescription, causalities: &[&str]) -> String {
    md.variables
        .iter()
        .filter(|v| causalities.contains(&v.causality.as_str()))
        .map(|v| {
            format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(&v.name),
                escape(&v.value_reference),
                escape(&v.type_name),
                escape(&v.unit),
                escape(&v.start),
                escape(&v.variability),
                escape(&v.description)
            )
        })
        .collect()
}

const STYLE: &str = "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.45;padding:0 1em}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em;text-align:left}\
th{background:#eee}pre{background:#f6f6f6;padding:.8em;overflow-x:auto}";

/// The header row of the variable tables.
const TABLE_HEADER: &str = "<tr><th>name</th><th>vr</th><th>type</th><th>unit</th><th>start</th>\
                            <th>variability</th><th>description</th></tr>\n";

/// The DefaultExperiment as one line of `key = value` pairs.
fn experiment_line(md: &ModelDescription) -> String {
    md.default_experiment
        .iter()
        .map(|(k, v)| format!("<code>{}</code> = {}; ", escape(k), escape(v)))
        .collect()
}

/// The documentation page.
pub fn index_html(md: &ModelDescription, figures: &[&str]) -> String {
    let caption = |name: &str| {
        match name {
        "bifurcation.png" => "Shimmy amplitude against towing speed: periodic orbits of the full model (shooting, Floquet stability), normal-form predictions and long FMU simulations.",
        "stability_chart.png" => "Stability of the straight-line motion in the (V, l) plane (paper Fig. 5).",
        "normal_form.png" => "Near each boundary: constant-radius, first-harmonic and exact normal-form cycles against the full model (Fig. 6).",
        "phase_portraits.png" => "Phase portraits at two speeds: an FMU run converging to the limit cycle, with the approximations (Fig. 7).",
        "tyre.png" => "Tyre force and aligning torque with their second derivatives (Figs. 2–3).",
        "shimmy_map.png" => "Shimmy amplitude over the (V, l) plane from 4,582 FMU runs (cargo xtask sweep), with the closed-form Hopf boundary.",
        _ => "",
    }
    };
    let figures: String = figures
        .iter()
        .map(|f| format!("<figure><img src=\"{f}\" alt=\"{f}\" style=\"max-width:100%\"><figcaption>{}</figcaption></figure>\n", caption(f)))
        .collect();
    let figures = if figures.is_empty() {
        String::new()
    } else {
        format!("<h2>Analysis</h2>\n{figures}")
    };
    let experiment = experiment_line(md);
    let header = TABLE_HEADER;
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title><style>{STYLE}</style></head>
<body>
<h1>{name}: a towed caster wheel that shimmies</h1>
<p>{description}</p>
<p>FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange (six event indicators; directional derivatives, and in
FMI 3.0 adjoint derivatives; in Co-Simulation output derivatives of order 1, and in FMI 2.0 input derivatives of
order 1; FMU states, serializable), <code>modelIdentifier</code> <code>{id}</code>, GUID and instantiation token
<code>{guid}</code>. One archive serves Linux x86_64, Windows x86_64, Linux aarch64 and macOS (arm64 and x86_64,
built and checked here, not yet run on a Mac).</p>

<h2>The model</h2>
<p>From <em>Nonlinear analysis of a shimmying wheel with contact-force characteristics featuring higher-order
discontinuities</em>, in the journal <em>Nonlinear Dynamics</em> (Springer); its authors, year and DOI could not be
confirmed from the public record this project can reach, so they are not given here. A caster is attached to a king pin; in the paper the pin is towed along a
straight line at speed <i>V</i>, here it may also ride a moving carrier (below). The caster's yaw angle &psi; is
the one degree of freedom. The tyre is semi-stationary (stretched string): the
lateral deformation <i>q<sub>L</sub></i> of the leading edge of the contact patch is a second state with a
first-order ODE. States <i>x</i> = (&psi;, &Omega;, <i>q<sub>L</sub></i>), &Omega; = d&psi;/dt:</p>
<pre>(J_C + m l_C²) dΩ/dt = M(q_L) − l F(q_L) − d_t Ω − k_t ψ          (paper eq. 1)
dψ/dt   = Ω
dq_L/dt = V sin ψ − (a − l) Ω + (q_L/σ)(q_L Ω − V cos ψ)             (paper eq. 4)</pre>
<p>The lateral force <i>F</i> and aligning torque <i>M</i> are odd piecewise polynomials of <i>q<sub>L</sub></i>
(paper eqs. 5, 6):</p>
<table>
<tr><th>region (<code>regime</code>)</th><th>F(q)</th><th>M(q)</th></tr>
<tr><td>q &lt; −q_crit (−2)</td><td>−μF_z</td><td>0</td></tr>
<tr><td>−q_crit ≤ q &lt; 0 (−1)</td><td>f3 q³ + f2 q² + f1 q</td><td>−m4 q⁴ − m3 q³ − m2 q² − m1 q</td></tr>
<tr><td>0 ≤ q &lt; q_crit (1)</td><td>f3 q³ − f2 q² + f1 q</td><td>m4 q⁴ − m3 q³ + m2 q² − m1 q</td></tr>
<tr><td>q_crit ≤ q (2)</td><td>μF_z</td><td>0</td></tr>
</table>
<p>with <i>q</i><sub>crit</sub> = f2/(3 f3) and μF<sub>z</sub> = F(q<sub>crit</sub>). At <i>q<sub>L</sub></i> = 0
the second derivatives jump (F″ by 4 f2, M″ by 4 m2): a system with higher-order discontinuities.</p>

<h2>How it is integrated</h2>
<p>Inside <code>fmi2DoStep</code> an adaptive Dormand–Prince 8(5,3) method (DOP853) with dense output integrates
the active region's polynomial. The three switching functions <i>q<sub>L</sub></i>, <i>q<sub>L</sub></i> −
q<sub>crit</sub> and <i>q<sub>L</sub></i> + q<sub>crit</sub> are watched on the dense output; each crossing is
located to 1e-13 s, the step is cut there and integration restarts with the other polynomial, so the method keeps
its order. Each event is logged under <code>logEvents</code>. Steps end exactly at <i>t<sub>c</sub></i> + <i>h</i>
for any <i>h</i>; the internal steps do not depend on the communication steps. The relative tolerance is the one
passed to <code>fmi2SetupExperiment</code> (else the DefaultExperiment's); the absolute tolerance is that times
the nominal scale of each state (0.1 rad, 1 rad/s, 0.01 m).</p>
<p>The model has a finite-time blow-up (<i>q<sub>L</sub></i> grows without bound when <i>q<sub>L</sub></i>&Omega;
exceeds <i>V</i> cos &psi;). A step that leaves the domain |<i>q<sub>L</sub></i>| &lt; 100&sigma; returns
<code>fmi2Discard</code> with a log message; <code>fmi2GetBooleanStatus(fmi2Terminated)</code> is then true,
<code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the last valid time and the outputs hold the last
valid state.</p>

<h2>On a moving carrier</h2>
<p>The king pin may move in the plane and the carrier may turn: the inputs <code>V</code>, <code>V_y</code> (the
king pin's velocity), <code>a_x</code>, <code>a_y</code> (its acceleration), <code>theta</code> and
<code>theta_dot</code> (the carrier's yaw and rate). Eq. (4) then takes the rolling speed u = V cos &psi; + V_y sin
&psi; and the lateral speed V sin &psi; &minus; V_y cos &psi;; eq. (1) acts on &psi; &minus; &theta; and gains the
term m l_C (a_y cos &psi; &minus; a_x sin &psi;). The outputs <code>F_x</code>, <code>F_y</code>, <code>T_z</code>
are the caster's loads on the carrier at the king pin. A step where u falls to 0 (the wheel would roll backwards)
returns <code>fmi2Discard</code>. With the carrier inputs at zero this is the paper's model.</p>

<h2>FMI 3.0</h2>
<p>The FMI 3.0 archive carries the same library and variables, with value references as in FMI 2.0, the
independent variable <code>time</code> after them and the six event indicators after it, readable as local
variables in both interfaces. A Co-Simulation master that instantiates with <code>eventModeUsed</code> and
<code>earlyReturnAllowed</code> gets <code>fmi3DoStep</code> back at each switching event, with
<code>eventHandlingNeeded</code>; <code>fmi3UpdateDiscreteStates</code> then moves <code>regime</code> across it.
Without Event Mode the events are handled inside the step, as in FMI 2.0. The intermediate-update callback is
called at every event inside a step and may ask to return there. Scheduled Execution, clocks and Configuration
Mode are not offered.</p>

<h2>Default experiment</h2>
<p>{experiment}</p>

<h2>Parameters (paper Table 1 as start values)</h2>
<table>{header}{parameters}</table>
<h2>Inputs</h2>
<table>{header}{inputs}</table>
<h2>Outputs</h2>
<p><code>psi</code>, <code>Omega</code> and <code>qL</code> are the states: set them before
<code>fmi2ExitInitializationMode</code> as initial conditions.</p>
<table>{header}{outputs}</table>
<h2>Calculated parameters</h2>
<table>{header}{calculated}</table>
{figures}
</body></html>
"#,
        name = escape(&md.model_name),
        description = escape(&md.description),
        id = escape(&md.model_identifier),
        guid = escape(&md.guid),
        parameters = variable_rows(md, &["parameter"]),
        inputs = variable_rows(md, &["input"]),
        outputs = variable_rows(md, &["output"]),
        calculated = variable_rows(md, &["calculatedParameter"]),
    )
}

/// The documentation page of an FMU with no page of its own: its description and its variables.
pub fn generic_index_html(md: &ModelDescription) -> String {
    let experiment = experiment_line(md);
    let header = TABLE_HEADER;
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title><style>{STYLE}</style></head>
<body>
<h1>{name}</h1>
<p>{description}</p>
<p>FMI 2.0 and FMI 3.0 Co-Simulation, <code>modelIdentifier</code> <code>{id}</code>, GUID and instantiation token
<code>{guid}</code>.</p>
<h2>Default experiment</h2>
<p>{experiment}</p>
<h2>Parameters</h2>
<table>{header}{parameters}</table>
<h2>Inputs</h2>
<table>{header}{inputs}</table>
<h2>Outputs</h2>
<table>{header}{outputs}</table>
</body></html>
"#,
        name = escape(&md.model_name),
        description = escape(&md.description),
        id = escape(&md.model_identifier),
        guid = escape(&md.guid),
        parameters = variable_rows(md, &["parameter"]),
        inputs = variable_rows(md, &["input"]),
        outputs = variable_rows(md, &["output"]),
    )
}

#[cfg(test)]
mod tests {
    use super::ModelDescription;

    /// The README's table of variables states every variable of modelDescription.xml, in its order, with the
    /// XML's causality, unit and start value: what a user reads first cannot drift from what the FMU has.
    #[test]
    fn the_readme_lists_every_variable_as_the_xml_declares_it() {
        let read = |p: &str| std::fs::read_to_string(crate::root().join(p)).unwrap();
        let md = ModelDescription::parse(&read("modelDescription.xml")).unwrap();
        let readme = read("README.md");
        let rows: Vec<Vec<String>> = readme
            .lines()
            .skip_while(|l| !l.starts_with("## Variables"))
            .filter(|l| l.starts_with("| `"))
            .take_while(|l| l.starts_with("| `"))
            .map(|l| {
                l.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().trim_matches('`').to_owned())
                    .collect()
            })
            .collect();
        let mut declared: Vec<_> = md.variables.iter().collect();
        // The table groups the inputs after the parameters; the order within each causality is the XML's.
        let order = |c: &str| {
            [
                "parameter",
                "input",
                "output",
                "calculatedParameter",
                "local",
            ]
            .iter()
            .position(|k| *k == c)
        };
        declared.sort_by_key(|v| order(&v.causality));
        assert_eq!(rows.len(), declared.len(), "one row per variable");
        for (row, v) in rows.iter().zip(declared) {
            assert_eq!(
                (&row[0], &row[1], &row[2], &row[3]),
                (&v.name, &v.causality, &v.unit, &v.start),
                "{}",
                v.name
            );
        }
    }
}

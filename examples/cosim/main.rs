//! `cargo xtask cosim`: the caster wheel on its laterally flexible strut, co-simulated, against the monolithic
//! Lagrangian model (docs/coupling.md).
//!
//! ```text
//! cargo run --release --example cosim -- SYSTEM OUT_DIR FONT [--reference]
//! ```
//!
//! SYSTEM is the bundled `OspSystemStructure.xml`. The study reads libcosim's runs from OUT_DIR (written by
//! `tests/python/strut_caster.py`) where they exist, and writes into OUT_DIR:
//! - `accuracy.csv` and `accuracy.png`: the error at 3 s against the step, per master, with the orders;
//! - `trajectories.csv` and `trajectories.png`: y(t) and psi(t) over 10 s at 1 ms, with their errors;
//! - `added_mass.csv` and `added_mass.png`: the largest mass ratio m/m_s each explicit scheme survives, per step;
//! - `stability_chart.csv` and `stability_chart.png`: the Hopf speeds of the coupled straight line against k_s;
//! - `confirmation.csv`: co-simulations on both sides of a boundary;
//! - `cost.csv`: wall times of 10 s at 1 ms.
//!
//! With `--reference` it writes only `accuracy.csv` for the 1 ms step (what the libcosim tests compare with).

#[path = "../../tests/support/mod.rs"]
mod support;

mod figures;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use caster_wheel::params::Parameters;
use fmi_master::{Algorithm, Error, Master, Options, Slave, System};
use support::system::{cosimulate, growth_rate, monolithic, shimmy_error, Trajectory};
use systems::strut_caster::{StrutCaster, PSI, Y};
use systems::PiecewiseSystem;

/// A master configuration of the study.
#[derive(Clone, Copy)]
struct Scheme {
    name: &'static str,
    options: Options,
    order: Option<&'static [&'static str]>,
}

const HELD: Options = Options {
    algorithm: Algorithm::Jacobi,
    extrapolate: false,
    solve_loops: false,
};
const EXTRAPOLATED: Options = Options {
    extrapolate: true,
    ..HELD
};
const GAUSS_SEIDEL: Options = Options {
    algorithm: Algorithm::GaussSeidel,
    ..HELD
};
const STRUT_FIRST: Option<&[&str]> = Some(&["strut", "caster"]);

const SCHEMES: [Scheme; 4] = [
    Scheme {
        name: "own Jacobi, held",
        options: HELD,
        order: None,
    },
    Scheme {
        name: "own Jacobi, extrapolated",
        options: EXTRAPOLATED,
        order: None,
    },
    Scheme {
        name: "own Gauss-Seidel (caster first), held",
        options: GAUSS_SEIDEL,
        order: None,
    },
    Scheme {
        name: "own Gauss-Seidel (strut first), extrapolated",
        options: Options {
            extrapolate: true,
            ..GAUSS_SEIDEL
        },
        order: STRUT_FIRST,
    },
];

const STEPS: [f64; 5] = [8e-3, 4e-3, 2e-3, 1e-3, 5e-4];
const T_ACCURACY: f64 = 3.0;

type Failure = String;

fn fail(e: impl std::fmt::Display) -> Failure {
    e.to_string()
}

/// A CSV file of the out directory, as rows of strings (the header dropped), if it exists.
fn read_csv(path: &Path) -> Option<Vec<Vec<String>>> {
    let text = std::fs::read_to_string(path).ok()?;
    Some(
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect(),
    )
}

fn number(s: &str) -> Result<f64, Failure> {
    s.trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))
}

fn write(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// One curve of the accuracy figure: a master's error at each step.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    fn orders(&self) -> Vec<f64> {
        self.points
            .windows(2)
            .map(|w| (w[0].1 / w[1].1).ln() / (w[0].0 / w[1].0).ln())
            .collect()
    }
}

/// The error at 3 s per scheme and step, libcosim's from its CSV; `accuracy.csv`.
fn accuracy(system: &System, out: &Path, steps: &[f64]) -> Result<Vec<Series>, Failure> {
    let reference = monolithic(system, &[T_ACCURACY])[0];
    let mut csv = format!(
        "master,h,y,psi,error\nmonolithic,0,{:e},{:e},0\n",
        reference[Y], reference[PSI]
    );
    let mut series = Vec::new();
    if let Some(rows) = read_csv(&out.join("libcosim_accuracy.csv")) {
        let mut points = Vec::new();
        for r in rows.iter().filter(|r| r[0] == "ssp") {
            let (h, y, psi) = (number(&r[1])?, number(&r[2])?, number(&r[3])?);
            let e = shimmy_error((y, psi), &reference);
            let _ = writeln!(csv, "libcosim (SSP),{h:e},{y:e},{psi:e},{e:e}");
            points.push((h, e));
        }
        series.push(Series {
            name: "libcosim (fixed step, held)".into(),
            points,
        });
    }
    for scheme in &SCHEMES {
        let mut points = Vec::new();
        for &h in steps {
            let run =
                cosimulate(system, scheme.options, scheme.order, h, T_ACCURACY).map_err(fail)?;
            let e = shimmy_error(run.end(), &reference);
            let (y, psi) = run.end();
            let _ = writeln!(csv, "\"{}\",{h:e},{y:e},{psi:e},{e:e}", scheme.name);
            points.push((h, e));
        }
        series.push(Series {
            name: scheme.name.into(),
            points,
        });
    }
    write(&out.join("accuracy.csv"), &csv)?;
    Ok(series)
}

/// 10 s at 1 ms: the monolithic solution, the own master held and extrapolated, libcosim's OSP run.
fn trajectories(system: &System, out: &Path) -> Result<Vec<(String, Trajectory)>, Failure> {
    let h = 1e-3;
    let held = cosimulate(system, HELD, None, h, 10.0).map_err(fail)?;
    let extrapolated = cosimulate(system, EXTRAPOLATED, None, h, 10.0).map_err(fail)?;
    let z = monolithic(system, &held.t);
    let mono = Trajectory {
        t: held.t.clone(),
        y: z.iter().map(|z| z[Y]).collect(),
        psi: z.iter().map(|z| z[PSI]).collect(),
    };
    let mut runs = vec![
        ("monolithic".to_owned(), mono),
        ("own Jacobi, held".to_owned(), held),
        ("own Jacobi, extrapolated".to_owned(), extrapolated),
    ];
    if let Some(rows) = read_csv(&out.join("libcosim_trajectory.csv")) {
        let mut lc = Trajectory::default();
        for r in &rows {
            lc.t.push(number(&r[0])?);
            lc.y.push(number(&r[1])?);
            lc.psi.push(number(&r[2])?);
        }
        runs.push(("libcosim".to_owned(), lc));
    }
    let mut csv = String::from("t");
    for (name, _) in &runs {
        let _ = write!(csv, ",\"y [{name}]\",\"psi [{name}]\"");
    }
    csv.push('\n');
    for i in 0..runs[0].1.t.len() {
        let _ = write!(csv, "{}", runs[0].1.t[i]);
        for (_, r) in &runs {
            let _ = write!(csv, ",{:e},{:e}", r.y[i], r.psi[i]);
        }
        csv.push('\n');
    }
    write(&out.join("trajectories.csv"), &csv)?;
    Ok(runs)
}

/// The caster's effective mass in the loop a_y → F_y: −∂F_y/∂a_y = m − m² l_C²/(J_C + m l_C²) at psi = 0
/// (docs/coupling.md).
fn effective_mass(p: &Parameters) -> f64 {
    p.m - p.m * p.m * p.l_c * p.l_c / p.inertia()
}

/// Whether the scheme carries the system through `t_end` with the strut's mass `m_s`.
fn survives(
    system: &System,
    scheme: &Scheme,
    m_s: f64,
    h: f64,
    t_end: f64,
) -> Result<bool, Failure> {
    let mut s = system.clone();
    s.set_initial("strut", "m_s", m_s).map_err(fail)?;
    match cosimulate(&s, scheme.options, scheme.order, h, t_end) {
        Ok(run) => Ok(run.amplitude_after(0.0) < 1.0),
        Err(Error::Discard { .. }) => Ok(false),
        Err(e) => Err(fail(e)),
    }
}

/// The largest mass ratio m/m_s with which the scheme survives 5 s, by bisection on m_s in [m/8, 4 m], or
/// None if it survives even the lightest strut.
fn critical_ratio(system: &System, scheme: &Scheme, h: f64) -> Result<Option<f64>, Failure> {
    let m = Parameters::default().m;
    let (mut light, mut heavy) = (m / 8.0, 4.0 * m);
    if survives(system, scheme, light, h, 5.0)? {
        return Ok(None);
    }
    if !survives(system, scheme, heavy, h, 5.0)? {
        return Err(format!("{} fails even with m_s = {heavy}", scheme.name));
    }
    while heavy / light > 1.0 + 1e-3 {
        let mid = (light * heavy).sqrt();
        if survives(system, scheme, mid, h, 5.0)? {
            heavy = mid;
        } else {
            light = mid;
        }
    }
    Ok(Some(m / heavy))
}

const ADDED_MASS_STEPS: [f64; 5] = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];

/// The added-mass limit per scheme and step; `added_mass.csv`.
fn added_mass(system: &System, out: &Path) -> Result<Vec<Series>, Failure> {
    let schemes = [
        SCHEMES[0],
        SCHEMES[2],
        Scheme {
            name: "own Gauss-Seidel (strut first), held",
            options: GAUSS_SEIDEL,
            order: STRUT_FIRST,
        },
        Scheme {
            name: "own Jacobi, held, loops solved",
            options: Options {
                solve_loops: true,
                ..HELD
            },
            order: None,
        },
    ];
    let mut csv = String::from("master,h,critical m/m_s\n");
    let mut series = Vec::new();
    for scheme in &schemes {
        let mut points = Vec::new();
        for &h in &ADDED_MASS_STEPS {
            let ratio = critical_ratio(system, scheme, h)?;
            let shown = ratio.map_or("none below m/m_s = 8".to_owned(), |r| format!("{r:.4}"));
            let _ = writeln!(csv, "\"{}\",{h:e},{shown}", scheme.name);
            println!(
                "added mass: {:<44} h = {h:.1e}: critical m/m_s {shown}",
                scheme.name
            );
            if let Some(r) = ratio {
                points.push((h, r));
            }
        }
        series.push(Series {
            name: scheme.name.into(),
            points,
        });
    }
    write(&out.join("added_mass.csv"), &csv)?;
    Ok(series)
}

/// The coupled straight line's boundaries against k_s (log-spaced), each as (k_s, boundaries in V).
pub type Chart = Vec<(f64, Vec<f64>)>;

const V_MAX: f64 = 3.0;

fn stability_chart(out: &Path) -> Result<Chart, Failure> {
    let chart: Chart = (0..=240)
        .map(|i| {
            let k_s = 10f64.powf(2.0 + 6.0 * i as f64 / 240.0);
            let speeds = StrutCaster::with_stiffness(k_s, 1.0)
                .boundaries(V_MAX, 600)
                .iter()
                .map(|b| b.speed)
                .collect();
            (k_s, speeds)
        })
        .collect();
    let mut csv = String::from("k_s,boundary speeds (m/s)\n");
    for (k_s, v) in &chart {
        let list: Vec<String> = v.iter().map(|v| format!("{v:.6}")).collect();
        let _ = writeln!(csv, "{k_s:e},{}", list.join(" "));
    }
    write(&out.join("stability_chart.csv"), &csv)?;
    Ok(chart)
}

/// A co-simulation on one side of a boundary: its growth rate against the leading eigenvalue's real part.
pub struct Confirmation {
    pub speed: f64,
    pub k_s: f64,
    pub predicted: f64,
    pub measured: f64,
}

fn confirm(system: &System, speed: f64, k_s: f64) -> Result<Confirmation, Failure> {
    Ok(Confirmation {
        speed,
        k_s,
        predicted: StrutCaster::with_stiffness(k_s, speed)
            .leading_eigenvalue()
            .re,
        measured: growth_rate(system, speed, k_s).map_err(fail)?,
    })
}

fn confirmations(system: &System, out: &Path) -> Result<Vec<Confirmation>, Failure> {
    let cases = [(1.78, 2e4), (2.0, 2e4), (2.5, 3e3), (2.5, 1e6)];
    let mut csv = String::from("V,k_s,Re lambda (1/s),measured growth rate of max|psi| (1/s)\n");
    let mut all = Vec::new();
    for (speed, k_s) in cases {
        let c = confirm(system, speed, k_s)?;
        let _ = writeln!(csv, "{speed},{k_s:e},{:.4},{:.4}", c.predicted, c.measured);
        all.push(c);
    }
    write(&out.join("confirmation.csv"), &csv)?;
    Ok(all)
}

/// 10 s at 1 ms in the own master, nothing recorded; the wall time of the stepping (the FMUs' unpacking and
/// instantiation left out).
fn run_quietly(system: &System, options: Options) -> Result<f64, Failure> {
    let mut master = Master::new(system, options).map_err(fail)?;
    let start = Instant::now();
    master.run(10.0, 1e-3, |_| Ok(())).map_err(fail)?;
    Ok(start.elapsed().as_secs_f64())
}

/// One FMU of the system fed, step by step, the inputs it received in a coupled run: what it costs by itself.
struct Replay {
    source: PathBuf,
    initial: Vec<(String, f64)>,
    inputs: Vec<&'static str>,
    values: Vec<Vec<f64>>,
}

impl Replay {
    /// The wall time of the steps.
    fn run(&self) -> Result<f64, Failure> {
        let mut slave = Slave::instantiate(&self.source, "replay").map_err(fail)?;
        for (name, value) in &self.initial {
            let vr = slave.variable(name).map_err(fail)?.vr;
            slave.set_reals(&[vr], &[*value]).map_err(fail)?;
        }
        slave.initialize(0.0).map_err(fail)?;
        let vrs = self
            .inputs
            .iter()
            .map(|n| slave.variable(n).map(|v| v.vr))
            .collect::<Result<Vec<_>, _>>()
            .map_err(fail)?;
        let start = Instant::now();
        for (k, values) in self.values.iter().enumerate() {
            slave.set_reals(&vrs, values).map_err(fail)?;
            let t = k as f64 * 1e-3;
            slave.do_step(t, (k + 1) as f64 * 1e-3 - t).map_err(fail)?;
        }
        Ok(start.elapsed().as_secs_f64())
    }
}

/// The inputs each FMU gets at every communication point of the held Jacobi run, as replays.
fn replays(system: &System) -> Result<[Replay; 2], Failure> {
    let mut master = Master::new(system, HELD).map_err(fail)?;
    let probes = [
        ("strut", "V_y"),
        ("strut", "a_y"),
        ("strut", "V"),
        ("caster", "F_y"),
    ]
    .map(|(s, v)| master.probe(s, v));
    let probes: Vec<_> = probes.into_iter().collect::<Result<_, _>>().map_err(fail)?;
    let mut rows = Vec::new();
    let read = |m: &Master| {
        probes
            .iter()
            .map(|p| m.value(*p))
            .collect::<Result<Vec<f64>, _>>()
    };
    rows.push(read(&master).map_err(fail)?);
    master
        .run(10.0, 1e-3, |m| {
            rows.push(read(m)?);
            Ok(())
        })
        .map_err(fail)?;
    rows.pop();
    let sim = |name: &str| system.simulators.iter().find(|s| s.name == name).unwrap();
    let (caster, strut) = (sim("caster"), sim("strut"));
    Ok([
        Replay {
            source: caster.source.clone(),
            initial: caster.initial_values.clone(),
            inputs: vec!["V_y", "a_y", "V"],
            values: rows.iter().map(|r| r[..3].to_vec()).collect(),
        },
        Replay {
            source: strut.source.clone(),
            initial: strut.initial_values.clone(),
            inputs: vec!["F_y"],
            values: rows.iter().map(|r| vec![r[3]]).collect(),
        },
    ])
}

/// Rounds of the wall-time measurement: each round runs every contender once, so a slow spell of the shared
/// machine hits them alike, and each contender's best round counts.
const ROUNDS: usize = 11;

fn cost(system: &System, out: &Path) -> Result<Vec<(String, f64)>, Failure> {
    let mut alone = system.clone();
    alone.simulators.retain(|s| s.name == "caster");
    alone.connections.clear();
    alone.set_initial("caster", "V", 1.0).map_err(fail)?;
    let solved = Options {
        solve_loops: true,
        ..EXTRAPOLATED
    };
    let [caster, strut] = replays(system)?;
    type Contender<'a> = Box<dyn Fn() -> Result<f64, Failure> + 'a>;
    let contenders: [(&str, Contender); 5] = [
        (
            "own master: caster FMU alone, inputs held",
            Box::new(|| run_quietly(&alone, HELD)),
        ),
        (
            "caster FMU fed the coupled run's inputs",
            Box::new(|| caster.run()),
        ),
        (
            "strut FMU fed the coupled run's F_y",
            Box::new(|| strut.run()),
        ),
        (
            "own master: system, Jacobi held",
            Box::new(|| run_quietly(system, HELD)),
        ),
        (
            "own master: system, extrapolated, loops solved",
            Box::new(|| run_quietly(system, solved)),
        ),
    ];
    let mut best = [f64::INFINITY; 5];
    for _ in 0..ROUNDS {
        for (b, (_, run)) in best.iter_mut().zip(&contenders) {
            *b = b.min(run()?);
        }
    }
    let mut rows: Vec<(String, f64)> = contenders
        .iter()
        .zip(best)
        .map(|((what, _), b)| (what.to_string(), b))
        .collect();
    rows.insert(
        4,
        (
            "own master's own share (system minus the two replays)".to_owned(),
            best[3] - best[1] - best[2],
        ),
    );
    if let Some(lc) = read_csv(&out.join("libcosim_cost.csv")) {
        for r in lc {
            rows.push((format!("libcosim: {}", r[0]), number(&r[1])?));
        }
    }
    let mut csv = format!("what,seconds for 10 s at 1 ms (best of {ROUNDS})\n");
    for (what, s) in &rows {
        let _ = writeln!(csv, "\"{what}\",{s:.4}");
    }
    write(&out.join("cost.csv"), &csv)?;
    Ok(rows)
}

fn print_accuracy(series: &[Series]) {
    println!("error at {T_ACCURACY} s against the monolithic model (max of |dy|/1e-4 m and |dpsi|/0.1 rad):");
    for s in series {
        let errors: Vec<String> = s
            .points
            .iter()
            .map(|(h, e)| format!("{h:.0e}: {e:.2e}"))
            .collect();
        let orders: Vec<String> = s.orders().iter().map(|o| format!("{o:.2}")).collect();
        println!(
            "  {:<46} {}  orders {}",
            s.name,
            errors.join("  "),
            orders.join(" ")
        );
    }
}

fn study(system_path: &Path, out: &Path, font: &str, reference_only: bool) -> Result<(), Failure> {
    let system = System::from_osp_file(system_path).map_err(fail)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    if reference_only {
        print_accuracy(&accuracy(&system, out, &[1e-3])?);
        return Ok(());
    }
    figures::use_font(font)?;
    let series = accuracy(&system, out, &STEPS)?;
    print_accuracy(&series);
    figures::accuracy(&out.join("accuracy.png"), &series)?;

    let runs = trajectories(&system, out)?;
    figures::trajectories(&out.join("trajectories.png"), &runs)?;

    let limits = added_mass(&system, out)?;
    let m_eff = effective_mass(&Parameters::default());
    println!(
        "added mass: the caster's effective mass in the loop is {m_eff:.4} kg, so explicit coupling needs \
         m/m_s < {:.4} as h -> 0",
        Parameters::default().m / m_eff
    );
    figures::added_mass(
        &out.join("added_mass.png"),
        &limits,
        Parameters::default().m / m_eff,
    )?;

    let chart = stability_chart(out)?;
    let rigid = caster_wheel::stability::hopf_speeds(&Parameters::default());
    let stiffest = chart
        .last()
        .map(|(k, v)| (*k, v.clone()))
        .unwrap_or_default();
    println!(
        "stability chart: at k_s = {:.0e} N/m the boundaries are {:?} m/s; the rigid strut's are {:?}",
        stiffest.0, stiffest.1, rigid
    );
    let checks = confirmations(&system, out)?;
    for c in &checks {
        println!(
            "confirmation: V = {} m/s, k_s = {:.0e} N/m: Re lambda = {:+.4} 1/s, co-simulated growth of max|psi| \
             {:+.4} 1/s",
            c.speed, c.k_s, c.predicted, c.measured
        );
    }
    figures::stability_chart(
        &out.join("stability_chart.png"),
        (chart[0].0, chart[chart.len() - 1].0),
        &rigid,
        &checks,
        |v, k| StrutCaster::with_stiffness(k, v).leading_eigenvalue().re,
        V_MAX,
    )?;

    for (what, s) in cost(&system, out)? {
        println!("cost: {what:<48} {:.1} ms for 10 s at 1 ms", s * 1e3);
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [system, out, font, rest @ ..] = args.as_slice() else {
        eprintln!("usage: cosim SYSTEM OUT_DIR FONT [--reference]");
        return ExitCode::FAILURE;
    };
    let reference_only = rest.iter().any(|a| a == "--reference");
    match study(
        &PathBuf::from(system),
        &PathBuf::from(out),
        font,
        reference_only,
    ) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cosim: {e}");
            ExitCode::FAILURE
        }
    }
}

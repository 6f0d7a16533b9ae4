//! Every state-dependent FMI 3.0 export of every packaged FMI 3.0 archive, in every state a master can drive it
//! into, for the interfaces it offers, against this file's own transcription of FMI 3.0's state machines (Model Exchange §3.2,
//! Co-Simulation §4.2, with Event Mode) and the one place where the FMU is deliberately more lenient. A refused
//! call must return fmi3Error, say in the log where it would be allowed, and leave the instance in its state (read
//! back from a serialized FMU state); a legal call must not return fmi3Error.

mod support;

use std::ptr::null_mut;

use caster_wheel::variables::RealVar;
use fmi_sys::fmi3::*;
use support::fmi3::{archives3, caster3, Archive3, CsOptions, Fmu, OK};

const ERROR: fmi3Status = fmi3Status_fmi3Error;

/// The states of FMI 3.0 these FMUs reach (no Configuration, Reconfiguration, Clock Activation or Intermediate
/// Update Mode: they have no structural parameters and no clocks, and their callbacks allow no calls).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    Init,
    Event,
    Continuous,
    Step,
    Discarded,
    Terminated,
}
use S::*;

const CS_STATES: [S; 6] = [Instantiated, Init, Event, Step, Discarded, Terminated];
const ME_STATES: [S; 5] = [Instantiated, Init, Event, Continuous, Terminated];

/// The states an interface of `a` reaches: Co-Simulation's Event Mode only where the archive offers it, a
/// discarded step only where its model can fail one.
fn reached(a: &Archive3, me: bool) -> Vec<S> {
    let all: &[S] = if me { &ME_STATES } else { &CS_STATES };
    all.iter()
        .copied()
        .filter(|&s| me || s != Event || a.event_mode)
        .filter(|&s| s != Discarded || a.discard.is_some())
        .collect()
}

/// Where FMI 3.0 allows each function, transcribed from the standard's state machines (the union over both
/// interfaces; a state of the other interface never occurs). `None`: the function belongs to the other
/// interface's state machine only, or to one this FMU does not offer, and is refused everywhere. Co-Simulation
/// enters Event Mode only in an instance created with `eventModeUsed` (`event_mode`).
fn standard(name: &str, me: bool, event_mode: bool) -> &'static [S] {
    const EVERYWHERE: &[S] = &[
        Instantiated,
        Init,
        Event,
        Continuous,
        Step,
        Discarded,
        Terminated,
    ];
    const NOWHERE: &[S] = &[];
    match name {
        "fmi3SetDebugLogging" | "fmi3Reset" => EVERYWHERE,
        "fmi3GetFMUState" | "fmi3SerializedFMUStateSize" | "fmi3GetNumberOfContinuousStates" => {
            EVERYWHERE
        }
        "fmi3GetNumberOfEventIndicators" => EVERYWHERE,
        "fmi3EnterInitializationMode" => &[Instantiated],
        "fmi3ExitInitializationMode" => &[Init],
        "fmi3EnterEventMode" if me || event_mode => &[Continuous, Step],
        "fmi3Terminate" => &[Event, Continuous, Step, Discarded],
        "fmi3GetFloat64" | "fmi3GetInt32" => &[Init, Event, Continuous, Step, Terminated],
        "fmi3SetFloat64" => &[Instantiated, Init, Event, Continuous, Step],
        "fmi3SetInt32" => &[Instantiated, Init, Event, Step],
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
            &[Init, Event, Continuous, Step, Terminated]
        }
        "fmi3EvaluateDiscreteStates" | "fmi3UpdateDiscreteStates" => &[Event],
        "fmi3EnterContinuousTimeMode" if me => &[Event],
        "fmi3CompletedIntegratorStep" | "fmi3SetContinuousStates" if me => &[Continuous],
        "fmi3SetTime" if me => &[Event, Continuous],
        "fmi3GetContinuousStateDerivatives"
        | "fmi3GetEventIndicators"
        | "fmi3GetContinuousStates"
        | "fmi3GetNominalsOfContinuousStates"
            if me =>
        {
            &[Init, Event, Continuous, Terminated]
        }
        "fmi3EnterStepMode" if !me => &[Event],
        "fmi3DoStep" if !me => &[Step],
        "fmi3GetOutputDerivatives" if !me => &[Step, Discarded, Terminated],
        _ => NOWHERE,
    }
}

/// Where the FMU allows more than the table: the values of a discarded step's last valid state can be read, as
/// FMI 2.0's stepFailed allows (the outputs a master needs to report the failure).
fn lenient(name: &str, state: S) -> bool {
    matches!(name, "fmi3GetFloat64" | "fmi3GetInt32") && state == Discarded
}

/// A call with arguments valid in the states where it is legal.
type Probe = fn(&Fmu) -> fmi3Status;

fn probes() -> Vec<(&'static str, Probe)> {
    vec![
        ("fmi3SetDebugLogging", |f| {
            // SAFETY: no categories.
            unsafe {
                f.lib()
                    .fmi3SetDebugLogging(f.instance, true, 0, std::ptr::null())
            }
        }),
        ("fmi3Reset", |f| f.reset()),
        ("fmi3GetFMUState", |f| {
            let mut state: fmi3FMUState = null_mut();
            // SAFETY: a valid slot; the state is freed again.
            unsafe {
                let status = f.lib().fmi3GetFMUState(f.instance, &mut state);
                f.lib().fmi3FreeFMUState(f.instance, &mut state);
                status
            }
        }),
        ("fmi3SerializedFMUStateSize", |f| {
            let mut state: fmi3FMUState = null_mut();
            let mut size = 0;
            // SAFETY: valid slots; the state is freed again.
            unsafe {
                f.lib().fmi3GetFMUState(f.instance, &mut state);
                let status = f
                    .lib()
                    .fmi3SerializedFMUStateSize(f.instance, state, &mut size);
                f.lib().fmi3FreeFMUState(f.instance, &mut state);
                status
            }
        }),
        ("fmi3GetNumberOfContinuousStates", |f| {
            let mut n = 0;
            // SAFETY: a valid output.
            unsafe { f.lib().fmi3GetNumberOfContinuousStates(f.instance, &mut n) }
        }),
        ("fmi3GetNumberOfEventIndicators", |f| {
            let mut n = 0;
            // SAFETY: a valid output.
            unsafe { f.lib().fmi3GetNumberOfEventIndicators(f.instance, &mut n) }
        }),
        ("fmi3EnterInitializationMode", |f| {
            // SAFETY: a live instance.
            unsafe {
                f.lib()
                    .fmi3EnterInitializationMode(f.instance, false, 0.0, 0.0, false, 0.0)
            }
        }),
        ("fmi3ExitInitializationMode", |f| {
            f.exit_initialization_mode()
        }),
        ("fmi3EnterEventMode", |f| f.enter_event_mode()),
        ("fmi3Terminate", |f| f.terminate()),
        ("fmi3GetFloat64", |f| f.try_get(&[f.fmu.output]).0),
        ("fmi3GetInt32", |f| {
            // An Int32 variable where the archive has one; else no variable, and the state machine decides.
            let vr: Vec<u32> = f
                .fmu
                .declared
                .iter()
                .filter(|v| !v.float)
                .map(|v| v.vr)
                .take(1)
                .collect();
            let mut v = vec![0; vr.len()];
            // SAFETY: both arrays hold vr.len() elements.
            unsafe {
                f.lib()
                    .fmi3GetInt32(f.instance, vr.as_ptr(), vr.len(), v.as_mut_ptr(), v.len())
            }
        }),
        ("fmi3SetFloat64", |f| f.set(&[f.fmu.input], &[1.0])),
        ("fmi3SetInt32", |f| {
            // No variable: only the state machine decides.
            // SAFETY: empty arrays.
            unsafe {
                f.lib()
                    .fmi3SetInt32(f.instance, std::ptr::null(), 0, std::ptr::null(), 0)
            }
        }),
        ("fmi3GetDirectionalDerivative", |f| derivative(f, false)),
        ("fmi3GetAdjointDerivative", |f| derivative(f, true)),
        ("fmi3EvaluateDiscreteStates", |f| {
            f.evaluate_discrete_states()
        }),
        ("fmi3UpdateDiscreteStates", |f| f.update_discrete_states().0),
        ("fmi3EnterContinuousTimeMode", |f| {
            f.enter_continuous_time_mode()
        }),
        ("fmi3CompletedIntegratorStep", |f| {
            let (mut enter, mut terminate) = (false, false);
            // SAFETY: valid outputs.
            unsafe {
                f.lib()
                    .fmi3CompletedIntegratorStep(f.instance, false, &mut enter, &mut terminate)
            }
        }),
        ("fmi3SetContinuousStates", |f| {
            let mut x = vec![0.0; f.fmu.states];
            if let Some(first) = x.first_mut() {
                *first = 0.1;
            }
            // SAFETY: x holds the number of states.
            unsafe {
                f.lib()
                    .fmi3SetContinuousStates(f.instance, x.as_ptr(), x.len())
            }
        }),
        ("fmi3SetTime", |f| {
            // SAFETY: a live instance.
            unsafe { f.lib().fmi3SetTime(f.instance, 0.0) }
        }),
        ("fmi3GetContinuousStateDerivatives", |f| {
            fill(f, f.fmu.states, &f.lib().fmi3GetContinuousStateDerivatives)
        }),
        ("fmi3GetEventIndicators", |f| {
            fill(f, f.fmu.indicators, &f.lib().fmi3GetEventIndicators)
        }),
        ("fmi3GetContinuousStates", |f| {
            fill(f, f.fmu.states, &f.lib().fmi3GetContinuousStates)
        }),
        ("fmi3GetNominalsOfContinuousStates", |f| {
            fill(f, f.fmu.states, &f.lib().fmi3GetNominalsOfContinuousStates)
        }),
        ("fmi3EnterStepMode", |f| f.enter_step_mode()),
        ("fmi3DoStep", |f| f.step(0.0, 1e-3).0),
        ("fmi3GetOutputDerivatives", |f| {
            let (vr, order, mut v) = ([f.fmu.output], [1], [0.0]);
            // SAFETY: one element each.
            unsafe {
                f.lib().fmi3GetOutputDerivatives(
                    f.instance,
                    vr.as_ptr(),
                    1,
                    order.as_ptr(),
                    v.as_mut_ptr(),
                    1,
                )
            }
        }),
        ("fmi3EnterConfigurationMode", |f| {
            f.enter_configuration_mode()
        }),
        ("fmi3ExitConfigurationMode", |f| f.exit_configuration_mode()),
    ]
}

/// One of Model Exchange's array getters, into `n` elements.
fn fill<E>(
    f: &Fmu,
    n: usize,
    get: &Result<unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi3Status, E>,
) -> fmi3Status {
    let mut values = vec![0.0; n];
    let Ok(get) = get else {
        panic!("the library exports every FMI 3.0 function");
    };
    // SAFETY: `values` holds n elements.
    unsafe { get(f.instance, values.as_mut_ptr(), n) }
}

/// The first output of ModelStructure by its first dependency, by the directional or the adjoint function.
fn derivative(f: &Fmu, adjoint: bool) -> fmi3Status {
    let (unknown, known, seed, mut out) =
        ([f.fmu.derivative.0], [f.fmu.derivative.1], [1.0], [0.0]);
    let call = if adjoint {
        f.lib().fmi3GetAdjointDerivative.as_ref().ok()
    } else {
        f.lib().fmi3GetDirectionalDerivative.as_ref().ok()
    };
    // SAFETY: one element each.
    unsafe {
        call.unwrap()(
            f.instance,
            unknown.as_ptr(),
            1,
            known.as_ptr(),
            1,
            seed.as_ptr(),
            1,
            out.as_mut_ptr(),
            1,
        )
    }
}

/// A fresh instance of the interface of `a`, driven into `state` by legal calls (Co-Simulation with Event Mode
/// where the archive offers it).
fn drive(a: &'static Archive3, me: bool, state: S) -> Fmu {
    drive_with(a, me, a.event_mode, state)
}

/// As [`drive`], with Co-Simulation's Event Mode and early return on or off.
fn drive_with(a: &'static Archive3, me: bool, event_mode: bool, state: S) -> Fmu {
    let fmu = if me {
        Fmu::model_exchange_of(a)
    } else {
        Fmu::co_simulation_of(
            a,
            CsOptions {
                event_mode,
                early_return: event_mode,
                request_return: false,
            },
        )
    };
    if state == Instantiated {
        return fmu;
    }
    // SAFETY: a live instance.
    assert_eq!(
        unsafe {
            fmu.lib()
                .fmi3EnterInitializationMode(fmu.instance, false, 0.0, 0.0, false, 0.0)
        },
        OK
    );
    if state == Init {
        return fmu;
    }
    assert_eq!(fmu.exit_initialization_mode(), OK);
    // Without Event Mode, Co-Simulation goes straight to Step Mode.
    let enter_step_mode = || {
        if me || event_mode {
            assert_eq!(fmu.enter_step_mode(), OK);
        }
    };
    match state {
        Event => {}
        Continuous => assert_eq!(fmu.enter_continuous_time_mode(), OK),
        Step => enter_step_mode(),
        Discarded => {
            enter_step_mode();
            let (vr, value) = a.discard.expect("a model that can fail a step");
            assert_eq!(fmu.set(&[vr], &[value]), OK);
            assert_eq!(fmu.step(0.0, 1e-3).0, fmi3Status_fmi3Discard, "{}", a.file);
        }
        Terminated => assert_eq!(fmu.terminate(), OK),
        Instantiated | Init => unreachable!(),
    }
    fmu.take_log();
    fmu
}

/// The runtime's code for each state, as serialized FMU states record it (the body's second byte).
fn code(state: S) -> u8 {
    match state {
        Instantiated => 0,
        Init => 1,
        Event => 2,
        Continuous => 3,
        Step => 4,
        Discarded => 5,
        Terminated => 7,
    }
}

#[test]
fn every_state_dependent_export_in_every_state_follows_the_standards_table() {
    let (mut checked, mut expected) = (0, 0);
    for a in archives3() {
        for me in [false, true]
            .into_iter()
            .filter(|&me| !me || a.model_exchange)
        {
            let states = reached(a, me);
            expected += states.len() * probes().len();
            for &state in &states {
                for (name, probe) in probes() {
                    let fmu = drive(a, me, state);
                    let status = probe(&fmu);
                    let legal =
                        standard(name, me, a.event_mode).contains(&state) || lenient(name, state);
                    let interface = format!("{} {}", a.file, if me { "ME" } else { "CS" });
                    if legal {
                        assert_ne!(
                            status,
                            ERROR,
                            "{interface} {name} in {state:?}: {:?}",
                            fmu.take_log()
                        );
                    } else {
                        assert_eq!(
                            status, ERROR,
                            "{interface} {name} in {state:?} must be refused"
                        );
                        let log = fmu.take_log().join("\n");
                        // Configuration Mode is refused everywhere: by the state machine, or where the standard would
                        // allow it, because there is none; Event Mode in Co-Simulation without eventModeUsed, so.
                        let why = log.contains("not allowed in")
                            || log.contains("no Configuration Mode")
                            || log.contains("so it has no Event Mode");
                        assert!(why, "{interface} {name} in {state:?}: {log}");
                        let bytes = support::fmi3::serialize(&fmu);
                        assert_eq!(
                            bytes[a.state_body_offset() + 1],
                            code(state),
                            "{interface} {name} in {state:?} changed the state"
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, expected);
    // The caster in both interfaces' eleven states, the strut and the trolley in Co-Simulation without Event
    // Mode (four states, and the trolley's discarded step), the car in Model Exchange's five and Co-Simulation's
    // five without Event Mode.
    assert_eq!(expected, (11 + 4 + 5 + 10) * probes().len());
}

/// fmusim and OMSimulator read every variable of the description, locals included, by value reference, at
/// every output point: in one call for all of them and one per variable. Each must answer in every state where
/// FMI 3.0 allows reads, in both interfaces, with the same value either way, and leave the state as it was.
#[test]
fn every_declared_variable_reads_wherever_the_standard_allows_reads() {
    for name in [
        "time",
        "psi",
        "regime",
        "z_qL",
        "z_rolling_speed",
        "der(qL)",
    ] {
        caster3().variable(name);
    }
    let mut read = 0;
    for a in archives3() {
        let floats: Vec<u32> = a
            .declared
            .iter()
            .filter(|v| v.float)
            .map(|v| v.vr)
            .collect();
        let ints: Vec<u32> = a
            .declared
            .iter()
            .filter(|v| !v.float)
            .map(|v| v.vr)
            .collect();
        let steps = |event_mode: bool| -> Vec<S> {
            [Init, Event, Step, Discarded, Terminated]
                .into_iter()
                .filter(|&s| s != Event || event_mode)
                .filter(|&s| s != Discarded || a.discard.is_some())
                .collect()
        };
        let mut cases = vec![("CS", false, false, steps(false))];
        if a.event_mode {
            cases.push(("CS with Event Mode", false, true, steps(true)));
        }
        if a.model_exchange {
            cases.push(("ME", true, false, vec![Init, Event, Continuous, Terminated]));
        }
        for (interface, me, event_mode, states) in cases {
            for state in states {
                let fmu = drive_with(a, me, event_mode, state);
                let before = support::fmi3::serialize(&fmu);
                let (status, together) = fmu.try_get(&floats);
                assert_eq!(
                    status,
                    OK,
                    "{} {interface} in {state:?}: {:?}",
                    a.file,
                    fmu.take_log()
                );
                for (v, value) in a.declared.iter().filter(|v| v.float).zip(&together) {
                    let (status, alone) = fmu.try_get(&[v.vr]);
                    let what = format!("{} {interface} {} in {state:?}", a.file, v.name);
                    assert_eq!(status, OK, "{what}: {:?}", fmu.take_log());
                    assert_eq!(alone[0].to_bits(), value.to_bits(), "{what}");
                    assert!(value.is_finite(), "{what} = {value}");
                    read += 1;
                }
                let (status, values) = fmu.try_get_int32(&ints);
                assert_eq!(
                    status,
                    OK,
                    "{} {interface} Int32 in {state:?}: {:?}",
                    a.file,
                    fmu.take_log()
                );
                assert!(!values.contains(&i32::MIN), "{} {values:?}", a.file);
                // The caster's tyre region is one of its codes (0 before initialization).
                if a.file == caster3().file {
                    let regime = caster_wheel::variables::IntegerVar::regime.vr();
                    let at = ints.iter().position(|&vr| vr == regime).expect("regime");
                    assert!((-2..=2).contains(&values[at]), "{values:?}");
                }
                assert_eq!(
                    support::fmi3::serialize(&fmu),
                    before,
                    "{} {interface} reads in {state:?} changed the state",
                    a.file
                );
            }
        }
    }
    // The caster in 13 states; the strut in 3, the trolley in 4 (Co-Simulation without Event Mode); the car in
    // 8 (Model Exchange's four and Co-Simulation's four without Event Mode).
    let floats = |a: &Archive3| a.declared.iter().filter(|v| v.float).count();
    let all = archives3();
    assert_eq!(
        read,
        13 * floats(&all[0]) + 3 * floats(&all[1]) + 4 * floats(&all[2]) + 8 * floats(&all[3])
    );
}

/// In Co-Simulation the event indicators mean what they mean in Model Exchange: the switching functions of the
/// current state (q_L, q_L ∓ q_crit), the margin to the domain limit and the rolling speed V cos ψ + V_y sin ψ
/// (docs/model.md, docs/coupling.md), here evaluated from the outputs the FMU reports beside them.
#[test]
fn co_simulation_event_indicators_are_the_switching_functions_of_the_current_state() {
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: false,
        early_return: false,
        request_return: false,
    });
    fmu.init(&[(RealVar::psi, 0.1)], 10.0);
    let value = |name: &str| {
        let v = caster3().variable(name);
        fmu.get(&[v.vr])[0]
    };
    let mut t = 0.0;
    let mut sides = std::collections::BTreeSet::new();
    for _ in 0..80 {
        assert_eq!(fmu.step(t, 0.05).0, OK);
        t += 0.05;
        let (ql, psi, q_crit) = (value("qL"), value("psi"), value("q_crit"));
        assert!(q_crit > 0.0);
        assert_eq!(value("time"), t);
        assert_eq!(value("z_qL"), ql);
        assert!((value("z_qL_minus_q_crit") - (ql - q_crit)).abs() <= 1e-18);
        assert!((value("z_qL_plus_q_crit") - (ql + q_crit)).abs() <= 1e-18);
        // The domain ends at a slip angle of atan(100): |q_L| = 100 sigma (docs/model.md).
        assert!((value("z_domain") - (100.0 * value("sigma") - ql.abs())).abs() <= 1e-15);
        assert!((value("z_rolling_speed") - value("V") * psi.cos()).abs() <= 1e-15);
        sides.insert(ql > 0.0);
    }
    // The run crosses q_L = 0 both ways, so the signs are not those of one region only.
    assert_eq!(sides.len(), 2, "{sides:?}");
}

//! The packaged FMI 3.0 FMU (`target/fmu/fmi3/CasterWheel.fmu`) through fmi-sys's FMI 3.0 bindings, as a C master
//! calls it: FMI 3.0's state machine, early return at every event against the FMI 2.0 FMU's logged event times,
//! handling events inside the step, the intermediate-update callback, FMU-state serialization, adjoint
//! derivatives against finite differences, and bad input.

mod support;

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use caster_wheel::variables::{RealVar, DESCRIPTION, GUID, TIME_VR};
use fmi_sys::fmi3::*;
use support::fmi2::{Options, Steps};
use support::fmi3::{lib, log_message, restore, serialize, CsOptions, Environment, Fmu, OK};
const ERROR: fmi3Status = fmi3Status_fmi3Error;
const DISCARD: fmi3Status = fmi3Status_fmi3Discard;

const START: [(RealVar, f64); 1] = [(RealVar::psi, 0.1)];
const STOP: f64 = 4.0;
const H: f64 = 0.01;

/// The FMI 2.0 FMU's run of the same experiment (with its logged events).
fn fmi2_run() -> support::fmi2::Trajectory {
    let options = Options {
        start_values: START.to_vec(),
        stop: STOP,
        steps: Steps::Fixed(H),
        ..Options::default()
    };
    support::fmi2::simulate(support::fmi2::packaged(), &options).unwrap()
}

/// [`fmi2_run`]'s logged event times and final states.
fn fmi2_reference() -> (Vec<f64>, [f64; 3]) {
    let traj = fmi2_run();
    let last = traj.last();
    (traj.event_times(), [last[0], last[1], last[2]])
}

/// The grid's next point after `t` (the points are k·H, computed by multiplication as the FMI 2.0 run does).
fn next_point(t: f64) -> f64 {
    let k = (t / H + 1e-9).floor() + 1.0;
    (k * H).min(STOP)
}

#[test]
fn with_event_mode_the_step_returns_at_every_event_at_the_fmi2_fmus_logged_times() {
    let (reference, final_states) = fmi2_reference();
    assert!(reference.len() >= 5, "{} events", reference.len());
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: true,
        early_return: true,
        request_return: false,
    });
    fmu.init(&START, STOP);
    // eventModeUsed: Event Mode after initialization; DoStep is refused there.
    assert_eq!(fmu.step(0.0, H).0, ERROR);
    assert!(fmu.last_log().contains("Event Mode"), "{}", fmu.last_log());
    assert_eq!(fmu.update_discrete_states(), (OK, false));
    assert_eq!(fmu.enter_step_mode(), OK);
    let mut t = 0.0;
    let mut events = Vec::new();
    while t < STOP {
        let target = next_point(t);
        let (status, event, terminate, early, last) = fmu.step(t, target - t);
        assert_eq!(status, OK, "{}", fmu.last_log());
        assert!(!terminate);
        assert_eq!(event, early, "every early return is an event to handle");
        if event {
            assert!(
                last > t && last < target,
                "the event at {last} lies inside ({t}, {target})"
            );
            assert_eq!(fmu.get(&[TIME_VR])[0], last);
            let before = fmu.regime();
            assert_eq!(fmu.enter_event_mode(), OK);
            assert_eq!(
                fmu.regime(),
                before,
                "Event Mode starts with the values before the event"
            );
            assert_eq!(fmu.update_discrete_states(), (OK, false));
            let after = fmu.regime();
            assert_ne!(after, before, "the regime changes at {last}");
            assert_eq!(fmu.enter_step_mode(), OK);
            events.push(last);
        } else {
            assert_eq!(last, target);
        }
        t = last;
    }
    assert_eq!(events.len(), reference.len(), "{events:?}\n{reference:?}");
    let worst = events
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // The FMI 2.0 log prints 15 decimals.
    assert!(worst < 1e-14, "event times differ by {worst:e} s");
    let states = fmu.states();
    for (a, b) in states.iter().zip(final_states) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1e-3),
            "{states:?} against {final_states:?}"
        );
    }
    // The intermediate-update callback was told of every event, with the right to return early.
    let updates = fmu.env.updates.lock().unwrap().clone();
    assert_eq!(updates.iter().map(|u| u.0).collect::<Vec<_>>(), events);
    assert!(updates.iter().all(|u| u.1));
}

#[test]
fn without_event_mode_events_are_handled_inside_the_step_as_fmi2_does() {
    let reference = fmi2_run();
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: false,
        early_return: false,
        request_return: true,
    });
    fmu.init(&START, STOP);
    for (k, w) in reference.time.windows(2).enumerate() {
        let (status, event, _, early, last) = fmu.step(w[0], w[1] - w[0]);
        assert_eq!((status, event, early, last), (OK, false, false, w[1]));
        let [psi, omega, ql] = fmu.states();
        let row = reference.values[k + 1];
        assert_eq!(
            [psi, omega, ql],
            [row[0], row[1], row[2]],
            "bit for bit at t = {}",
            w[1]
        );
        assert_eq!(fmu.regime(), reference.regime[k + 1]);
    }
    // The callback hears of every event, but may not stop the step (earlyReturnAllowed = false).
    let updates = fmu.env.updates.lock().unwrap().clone();
    assert_eq!(updates.len(), reference.event_times().len());
    assert!(updates.iter().all(|u| !u.1));
    // Terminate, then the FMU refuses to step, naming the state.
    assert_eq!(fmu.terminate(), OK);
    assert_eq!(fmu.step(STOP, H).0, ERROR);
    assert!(
        fmu.last_log().contains("in Terminated"),
        "{}",
        fmu.last_log()
    );
}

#[test]
fn the_intermediate_update_callback_can_stop_the_step_at_an_event() {
    let (reference, _) = fmi2_reference();
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: false,
        early_return: true,
        request_return: true,
    });
    fmu.init(&START, STOP);
    let mut t = 0.0;
    let mut returns = Vec::new();
    while t < STOP {
        let target = next_point(t);
        let (status, event, _, early, last) = fmu.step(t, target - t);
        assert_eq!(status, OK);
        assert!(
            !event,
            "without Event Mode the FMU handles the event itself"
        );
        if early {
            // The regime is already the one after the event.
            let before = fmu.regime();
            returns.push((last, before));
        }
        t = last;
    }
    let times: Vec<f64> = returns.iter().map(|r| r.0).collect();
    assert_eq!(times.len(), reference.len());
    assert!(times
        .iter()
        .zip(&reference)
        .all(|(a, b)| (a - b).abs() < 1e-14));
    assert!(returns.windows(2).all(|w| w[0].1 != w[1].1), "{returns:?}");
}

#[test]
fn a_serialized_state_taken_in_event_mode_restores_there_in_another_instance() {
    let first = at_first_event_in_event_mode();
    let t = first.get(&[TIME_VR])[0];
    let bytes = serialize(&first);
    // The rest of the run, once from the original and once from a copy made in a fresh instance.
    let finish = |fmu: &Fmu| {
        let before = fmu.regime();
        fmu.update_discrete_states();
        assert_ne!(fmu.regime(), before);
        fmu.enter_step_mode();
        let mut t = fmu.get(&[TIME_VR])[0];
        let mut events = 0;
        while t < 1.0 {
            let (status, event, _, _, last) = fmu.step(t, next_point(t) - t);
            assert_eq!(status, OK);
            if event {
                fmu.handle_event();
                events += 1;
            }
            t = last;
        }
        (fmu.states(), events)
    };
    let second = Fmu::co_simulation(CsOptions {
        event_mode: true,
        early_return: true,
        request_return: false,
    });
    assert_eq!(restore(&second, &bytes), OK, "{}", second.last_log());
    // Restored in Event Mode: stepping is refused until Step Mode.
    assert_eq!(second.step(t, H).0, ERROR);
    let (a, b) = (finish(&first), finish(&second));
    assert_eq!(a, b, "the copy continues bit for bit");
    assert!(a.1 > 0);

    // Corrupted bytes are refused with a reason, and the instance keeps its state.
    let before = second.states();
    let mut corrupt = bytes.clone();
    let middle = corrupt.len() / 2;
    corrupt[middle] ^= 0x40;
    assert_eq!(restore(&second, &corrupt), ERROR);
    assert!(
        second.last_log().contains("checksum"),
        "{}",
        second.last_log()
    );
    assert_eq!(second.states(), before);
    // A state from a Co-Simulation instance does not fit a Model Exchange one.
    let me = Fmu::model_exchange();
    assert_eq!(restore(&me, &bytes), ERROR);
    assert!(me.last_log().contains("CoSimulation"), "{}", me.last_log());
    // The state records its standard: the FMI 2.0 front end refuses it, saying why.
    let fmi2 = support::fmi2::raw::Inst::new(true);
    let mut state = null_mut();
    // SAFETY: a live FMI 2.0 instance; the bytes and the slot are valid.
    let status = unsafe {
        support::fmi2::raw::lib().fmi2DeSerializeFMUstate(
            fmi2.c,
            bytes.as_ptr() as *const c_char,
            bytes.len(),
            &mut state,
        )
    };
    assert_eq!(status, fmi_sys::fmi2::fmi2Status_fmi2Error);
    assert!(
        fmi2.log()
            .iter()
            .any(|m| m.contains("taken from an instance of FMI 3.0")),
        "{:?}",
        fmi2.log()
    );
}

/// Steps an instance with Event Mode to its first event and enters Event Mode there.
fn at_first_event_in_event_mode() -> Fmu {
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: true,
        early_return: true,
        request_return: false,
    });
    fmu.init(&START, STOP);
    fmu.leave_event_mode();
    let mut t = 0.0;
    loop {
        let (status, event, _, _, last) = fmu.step(t, next_point(t) - t);
        assert_eq!(status, OK);
        t = last;
        if event {
            break;
        }
    }
    assert_eq!(fmu.enter_event_mode(), OK);
    fmu
}

/// An instance created without `eventModeUsed` has no Event Mode: a state taken in Event Mode (or by an instance
/// that may hold an event for Event Mode) is refused, by bytes and by handle, with the reason, and the instance
/// goes on from where it was. A state of an instance without Event Mode restores into one with it.
#[test]
fn a_state_from_event_mode_is_refused_by_an_instance_without_event_mode() {
    let plain = CsOptions {
        event_mode: false,
        early_return: false,
        request_return: false,
    };
    let saved_in_event_mode = at_first_event_in_event_mode();
    let bytes = serialize(&saved_in_event_mode);
    let target = Fmu::co_simulation(plain);
    target.init(&START, STOP);
    assert_eq!(target.step(0.0, H).0, OK);
    let before = serialize(&target);
    assert_eq!(restore(&target, &bytes), ERROR);
    let log = target.last_log();
    assert!(log.contains("eventModeUsed = false"), "{log}");
    assert!(log.contains("eventMode"), "{log}");
    // By handle: a state taken from the other instance.
    let mut state: fmi3FMUState = null_mut();
    // SAFETY: live instances; the slot is valid and the state is freed again.
    unsafe {
        assert_eq!(
            lib().fmi3GetFMUState(saved_in_event_mode.instance, &mut state),
            OK
        );
        assert_eq!(lib().fmi3SetFMUState(target.instance, state), ERROR);
        assert_eq!(
            lib().fmi3FreeFMUState(saved_in_event_mode.instance, &mut state),
            OK
        );
    }
    assert!(target.last_log().contains("eventModeUsed = false"));
    // Nothing changed, and the instance steps on.
    assert_eq!(serialize(&target), before);
    assert_eq!(target.step(H, H).0, OK);

    // The other way round is well defined: Step Mode without an event is a state of both kinds of instance.
    let source = Fmu::co_simulation(plain);
    source.init(&START, STOP);
    let mut t = 0.0;
    while t < 0.5 {
        assert_eq!(source.step(t, 0.01).0, OK);
        t += 0.01;
    }
    let with_events = Fmu::co_simulation(CsOptions {
        event_mode: true,
        early_return: false,
        request_return: false,
    });
    assert_eq!(
        restore(&with_events, &serialize(&source)),
        OK,
        "{}",
        with_events.last_log()
    );
    assert_eq!(with_events.get(&[TIME_VR]), source.get(&[TIME_VR]));
    assert_eq!(with_events.states(), source.states());
    assert_eq!(with_events.step(t, 0.01).0, OK);
}

#[test]
fn model_exchange_matches_the_fmi2_interfaces_indicators_and_adjoint_derivatives() {
    let fmu = Fmu::model_exchange();
    fmu.init(&[(RealVar::psi, 0.1), (RealVar::Omega, 0.3)], STOP);
    assert_eq!(fmu.update_discrete_states(), (OK, false));
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    let (mut nx, mut nz) = (0, 0);
    // SAFETY: a live instance; the outputs are valid locals.
    unsafe {
        assert_eq!(
            lib().fmi3GetNumberOfContinuousStates(fmu.instance, &mut nx),
            OK
        );
        assert_eq!(
            lib().fmi3GetNumberOfEventIndicators(fmu.instance, &mut nz),
            OK
        );
    }
    assert_eq!((nx, nz), (3, caster_wheel::model_exchange::INDICATORS));
    // The event indicators as variables (ModelStructure's EventIndicator elements) equal the function's.
    let mut z = vec![0.0; nz];
    // SAFETY: as above.
    assert_eq!(
        unsafe { lib().fmi3GetEventIndicators(fmu.instance, z.as_mut_ptr(), nz) },
        OK
    );
    let by_vr: Vec<u32> = (0..nz as u32)
        .map(|i| DESCRIPTION.event_indicator_vr(i as usize))
        .collect();
    assert_eq!(fmu.get(&by_vr), z);

    // Adjoint derivatives against central differences of the derivatives in the state (independent of the
    // analytic Jacobian they come from).
    let unknowns = [
        RealVar::der_psi.vr(),
        RealVar::der_Omega.vr(),
        RealVar::der_qL.vr(),
    ];
    let knowns = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];
    let seed = [0.7, -1.3, 2.1];
    let mut sensitivity = [0.0; 3];
    // SAFETY: the arrays hold their lengths.
    let status = unsafe {
        lib().fmi3GetAdjointDerivative(
            fmu.instance,
            unknowns.as_ptr(),
            3,
            knowns.as_ptr(),
            3,
            seed.as_ptr(),
            3,
            sensitivity.as_mut_ptr(),
            3,
        )
    };
    assert_eq!(status, OK, "{}", fmu.last_log());
    let x0 = fmu.states();
    let derivatives = |x: [f64; 3]| {
        let mut dx = [0.0; 3];
        // SAFETY: the arrays hold three elements.
        unsafe {
            assert_eq!(
                lib().fmi3SetContinuousStates(fmu.instance, x.as_ptr(), 3),
                OK
            );
            assert_eq!(
                lib().fmi3GetContinuousStateDerivatives(fmu.instance, dx.as_mut_ptr(), 3),
                OK
            );
        }
        dx
    };
    for j in 0..3 {
        let step = 1e-6 * x0[j].abs().max(1e-3);
        let (mut up, mut down) = (x0, x0);
        up[j] += step;
        down[j] -= step;
        let (fu, fd) = (derivatives(up), derivatives(down));
        let expected: f64 = (0..3)
            .map(|i| seed[i] * (fu[i] - fd[i]) / (2.0 * step))
            .sum();
        assert!(
            (sensitivity[j] - expected).abs() <= 1e-6 * expected.abs().max(1.0),
            "column {j}: {} against {expected}",
            sensitivity[j]
        );
    }
    // Co-Simulation calls are refused in a Model Exchange instance, naming the interface.
    assert_eq!(fmu.enter_step_mode(), ERROR);
    assert!(
        fmu.last_log().contains("Model Exchange instance"),
        "{}",
        fmu.last_log()
    );
}

#[test]
fn bad_input_gets_an_error_that_names_it_and_changes_nothing() {
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode: false,
        early_return: false,
        request_return: false,
    });
    // Before initialization: DoStep is out of sequence.
    assert_eq!(fmu.step(0.0, H).0, ERROR);
    assert!(
        fmu.last_log().contains("not allowed in Instantiated"),
        "{}",
        fmu.last_log()
    );
    // A negative mass and a NaN, each named with its value; nothing is set.
    assert_eq!(fmu.set(&[RealVar::m.vr()], &[-1.0]), ERROR);
    assert!(fmu.last_log().contains("m = -1"), "{}", fmu.last_log());
    assert_eq!(
        fmu.set(&[RealVar::l.vr(), RealVar::a.vr()], &[0.2, f64::NAN]),
        ERROR
    );
    assert!(fmu.last_log().contains("NaN"), "{}", fmu.last_log());
    fmu.init(&[], STOP);
    assert_eq!(
        fmu.get(&[RealVar::l.vr()])[0],
        RealVar::l.start().unwrap(),
        "the refused call set nothing"
    );
    // Unknown value references, the time variable, and a count that does not match.
    assert_eq!(fmu.set(&[999], &[1.0]), ERROR);
    assert!(fmu.last_log().contains("999"), "{}", fmu.last_log());
    assert_eq!(fmu.set(&[TIME_VR], &[1.0]), ERROR);
    assert!(fmu.last_log().contains("independent"), "{}", fmu.last_log());
    // SAFETY: the arrays are valid for what is passed (nValues claims more than the one value, and is refused
    // before anything is read).
    let status = unsafe {
        lib().fmi3SetFloat64(
            fmu.instance,
            [RealVar::V.vr()].as_ptr(),
            1,
            [1.0].as_ptr(),
            2,
        )
    };
    assert_eq!(status, ERROR);
    assert!(fmu.last_log().contains("nValues = 2"), "{}", fmu.last_log());
    // Types the FMU has none of.
    let mut b = [false];
    // SAFETY: both arrays hold one element.
    let status =
        unsafe { lib().fmi3GetBoolean(fmu.instance, [0u32].as_ptr(), 1, b.as_mut_ptr(), 1) };
    assert_eq!(status, ERROR);
    // A step that does not start where the FMU is, and one of negative size.
    assert_eq!(fmu.step(0.5, H).0, ERROR);
    assert_eq!(fmu.step(0.0, -H).0, ERROR);
    // NULL outputs of DoStep are refused.
    // SAFETY: NULL outputs are what is tested; the FMU checks them before writing.
    let status = unsafe {
        lib().fmi3DoStep(
            fmu.instance,
            0.0,
            H,
            false,
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
        )
    };
    assert_eq!(status, ERROR);
    assert!(fmu.last_log().contains("NULL"), "{}", fmu.last_log());
    // Configuration Mode and Scheduled Execution are not offered.
    assert_eq!(fmu.enter_configuration_mode(), ERROR);
    // Nothing was lost: the run goes on from t = 0.
    let (status, _, _, _, last) = fmu.step(0.0, H);
    assert_eq!((status, last), (OK, H));

    // A carrier that heads backwards with the wheel trailing forwards would roll it backwards: Discard,
    // terminateSimulation, and the last valid time, where the input changed.
    assert_eq!(fmu.set(&[RealVar::V.vr()], &[-1.0]), OK);
    let (status, _, terminate, _, last) = fmu.step(H, 1.0);
    assert_eq!(status, DISCARD, "{}", fmu.last_log());
    assert!(terminate && (H..H + 1e-6).contains(&last), "{last}");
    assert!(
        fmu.last_log().contains("rolling speed"),
        "{}",
        fmu.last_log()
    );
    assert_eq!(fmu.get(&[TIME_VR])[0], last);
    assert_eq!(
        fmu.step(last, H).0,
        ERROR,
        "Step Discarded: no further step"
    );
    assert!(
        fmu.last_log().contains("Step Discarded"),
        "{}",
        fmu.last_log()
    );
    assert_eq!(fmu.terminate(), OK);
    // fmi3Reset brings back a usable instance.
    assert_eq!(fmu.reset(), OK);
    fmu.init(&[], STOP);
    assert_eq!(fmu.step(0.0, H).0, OK);
    fmu.take_log();
}

#[test]
fn instantiation_refuses_a_wrong_token_and_scheduled_execution() {
    let env = Box::<Environment>::default();
    let envp = &*env as *const Environment as fmi3InstanceEnvironment;
    let name = CString::new("bad").unwrap();
    let token = CString::new("{not-this-build}").unwrap();
    // SAFETY: the strings and the environment live for the calls.
    let (cs, se) = unsafe {
        (
            lib().fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                null(),
                false,
                false,
                false,
                false,
                null(),
                0,
                envp,
                Some(log_message),
                None,
            ),
            lib().fmi3InstantiateScheduledExecution(
                name.as_ptr(),
                CString::new(GUID).unwrap().as_ptr(),
                null(),
                false,
                false,
                envp,
                Some(log_message),
                None,
                None,
                None,
            ),
        )
    };
    assert!(cs.is_null() && se.is_null());
    let log = env.log.lock().unwrap().clone();
    assert!(
        log[0].1.contains("instantiationToken") && log[0].1.contains("{not-this-build}"),
        "{log:?}"
    );
    assert!(log[1].1.contains("Scheduled"), "{log:?}");
    // SAFETY: a C string from the library.
    let version = unsafe { CStr::from_ptr(lib().fmi3GetVersion()) };
    assert_eq!(version.to_str(), Ok("3.0"));
}

/// An event exactly on a step's end must be handled in Event Mode, but the step reached its end: it is no early
/// return (FMI 3.0 §4.2.2, `earlyReturn`: the step ended before `currentCommunicationPoint +
/// communicationStepSize`).
#[test]
fn an_event_on_the_step_s_end_needs_handling_but_is_no_early_return() {
    let options = CsOptions {
        event_mode: true,
        early_return: true,
        request_return: false,
    };
    // The first event's time, from a run that returns there.
    let t_event = at_first_event_in_event_mode().get(&[TIME_VR])[0];
    // A second instance takes one step from the start that ends there: the events do not depend on how a run is
    // cut into steps.
    let second = Fmu::co_simulation(options);
    second.init(&START, STOP);
    second.leave_event_mode();
    assert_eq!(0.0 + t_event, t_event);
    let (status, event, terminate, early, last) = second.step(0.0, t_event);
    assert_eq!(status, OK, "{}", second.last_log());
    assert!(event, "the event at the step's end needs handling");
    assert!(!early, "a step that reached its end did not return early");
    assert!(!terminate);
    assert_eq!(last, t_event);
    // Inside a step the same event is an early return.
    let third = Fmu::co_simulation(options);
    third.init(&START, STOP);
    third.leave_event_mode();
    let (_, event, _, early, last) = third.step(0.0, 2.0 * t_event);
    assert!(event && early);
    assert_eq!(last, t_event);
}

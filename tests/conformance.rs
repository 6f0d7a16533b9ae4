//! What every archive the bundle writes must do at its C ABI, whatever its model: the FMI 2.0 checks the runtime
//! makes for all of them, run on each (the state machines are in `fmi2_state_machines.rs`, over every archive
//! too). Values: an unknown value reference, a variable of another type, a computed variable set, a non-finite
//! value, each refused with a message that names it, and the refused call changes nothing. FMU states: a state
//! restored goes on bit for bit; cut, damaged, another archive's, or forged with a matching checksum, it is
//! refused and the instance keeps its own.

mod support;

use fmi_sys::fmi2::*;
use support::fmi2::raw::{archives, Archive, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// A Co-Simulation instance of `a` after ten steps of 10 ms.
fn stepped(a: &'static Archive) -> Inst {
    let inst = Inst::of(a, fmi2Type_fmi2CoSimulation, false);
    assert_eq!(inst.setup(Some(10.0)), OK, "{}", a.file);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(f64::from(k) * 0.01, 0.01), OK, "{}", a.file);
    }
    inst
}

/// Every Real's bits.
fn values(inst: &Inst) -> Vec<u64> {
    let (status, v) = inst.get_real(&inst.fmu.reals);
    assert_eq!(status, OK, "{}", inst.fmu.file);
    v.into_iter().map(f64::to_bits).collect()
}

fn logged(inst: &Inst, needle: &str) -> bool {
    inst.log().iter().any(|m| m.contains(needle))
}

#[test]
fn every_archive_refuses_bad_values_naming_them_and_changes_nothing() {
    for a in archives() {
        let inst = stepped(a);
        let before = values(&inst);
        let unknown = a.reals.iter().max().unwrap() + 1000;
        let (status, _) = inst.get_real(&[unknown]);
        assert_eq!(status, ERROR, "{}", a.file);
        assert!(
            logged(
                &inst,
                &format!("value reference {unknown} names no Real variable")
            ),
            "{}",
            a.file
        );
        // A Real output is computed: setting it is refused; NaN for an input too.
        assert_eq!(
            inst.set_real(&[a.input, a.outputs[a.outputs.len() - 1]], &[1.0, 1.0]),
            ERROR
        );
        assert!(logged(&inst, "refused"), "{}", a.file);
        assert_eq!(inst.set_real(&[a.input], &[f64::NAN]), ERROR, "{}", a.file);
        assert!(logged(&inst, "it must be finite"), "{}", a.file);
        let mut v = [0];
        // SAFETY: `c` is live; the arrays hold one element.
        let status = unsafe {
            a.binding()
                .fmi2GetInteger(inst.c, &a.output, 1, v.as_mut_ptr())
        };
        assert_eq!(status, ERROR, "{}: a Real read as an Integer", a.file);
        assert!(logged(&inst, "names no Integer variable"), "{}", a.file);
        // Nothing of the refused calls arrived: the input kept its value, the run goes on.
        assert_eq!(values(&inst), before, "{}", a.file);
        assert_eq!(inst.do_step(0.1, 0.01), OK, "{}", a.file);
    }
}

#[test]
fn every_archive_s_directional_derivatives_are_of_outputs_by_inputs_as_a_difference_of_the_outputs_gives(
) {
    for a in archives() {
        let inst = stepped(a);
        // An output by the input it depends on (ModelStructure), against a central difference through SetReal.
        let (output, known) = a.derivative;
        let (status, partial) = inst.directional(&[output], &[known], &[1.0]);
        assert_eq!(status, OK, "{}", a.file);
        if a.inputs.contains(&known) {
            let (_, v0) = inst.get_real(&[known]);
            let h = 1e-4 * v0[0].abs().max(1.0);
            let at = |v: f64| {
                assert_eq!(inst.set_real(&[known], &[v]), OK, "{}", a.file);
                inst.get_real(&[output]).1[0]
            };
            let difference = (at(v0[0] + h) - at(v0[0] - h)) / (2.0 * h);
            at(v0[0]);
            let scale = partial[0].abs().max(1e-12);
            assert!(
                (difference - partial[0]).abs() <= 1e-5 * scale,
                "{}: {output} by {known}: {} against the difference {difference}",
                a.file,
                partial[0]
            );
        }
        // Every output by every input is finite.
        let seed = vec![1.0; a.inputs.len()];
        let (status, all) = inst.directional(&a.outputs, &a.inputs, &seed);
        assert_eq!(status, OK, "{}", a.file);
        assert!(all.iter().all(|v| v.is_finite()), "{}: {all:?}", a.file);
        // An input is no unknown, a computed output no known: refused, naming the variable.
        let (status, _) = inst.directional(&[a.input], &[a.input], &[1.0]);
        assert_eq!(status, ERROR, "{}: an input as the unknown", a.file);
        assert!(logged(&inst, "refused as an unknown"), "{}", a.file);
        // The last output that is no state (a state, which depends on itself, is a known: the Car's speed).
        let description = &a.fmu.archive.description;
        let last = *a
            .outputs
            .iter()
            .rev()
            .find(|&&o| !description.dependencies(o).is_some_and(|d| d.contains(&o)))
            .unwrap();
        let (status, _) = inst.directional(&[output], &[last], &[1.0]);
        assert_eq!(status, ERROR, "{}: the output {last} as a known", a.file);
        assert!(logged(&inst, "refused as a known"), "{}", a.file);
        assert_eq!(inst.do_step(0.1, 0.01), OK, "{}", a.file);
    }
}

#[test]
fn initializing_the_caster_and_the_car_differentiate_by_their_parameters() {
    // FMI 2.0 §2.1.9: in Initialization Mode the knowns include the initial="exact" variables; the caster and the
    // car offer those partials (OMSimulator asks the car for them), the strut and the trolley refuse, naming why.
    for a in archives() {
        let inst = Inst::of(a, fmi2Type_fmi2CoSimulation, false);
        assert_eq!(inst.setup(Some(10.0)), OK);
        assert_eq!(inst.enter_init(), OK);
        let (output, _) = a.derivative;
        let (status, partial) = inst.directional(&[output], &[a.parameter], &[1.0]);
        if a.file == "CasterWheel.fmu" || a.file == "Car.fmu" {
            assert_eq!(status, OK, "{}", a.file);
            assert!(partial[0].is_finite(), "{}", a.file);
        } else {
            assert_eq!(status, ERROR, "{}", a.file);
            assert!(logged(&inst, "offers no partials"), "{}", a.file);
        }
        assert_eq!(inst.exit_init(), OK, "{}", a.file);
    }
}

#[test]
fn every_archive_s_state_goes_on_bit_for_bit_and_refuses_bytes_no_instance_wrote() {
    for a in archives() {
        let inst = stepped(a);
        let bytes = inst.serialize();
        let other = stepped(a);
        assert_eq!(other.do_step(0.1, 0.01), OK);
        assert_eq!(other.restore(&bytes), OK, "{}", a.file);
        assert_eq!(values(&other), values(&inst), "{}: restored", a.file);
        assert_eq!(other.do_step(0.1, 0.01), OK);
        assert_eq!(inst.do_step(0.1, 0.01), OK);
        assert_eq!(values(&other), values(&inst), "{}: after a step", a.file);
        let kept = values(&other);
        // Cut anywhere, one bit flipped anywhere: refused, and the instance keeps its state.
        for cut in (0..bytes.len()).step_by(7) {
            assert_eq!(
                other.restore(&bytes[..cut]),
                ERROR,
                "{} cut at {cut}",
                a.file
            );
        }
        for at in (0..bytes.len()).step_by(5) {
            let mut flipped = bytes.clone();
            flipped[at] ^= 0x10;
            assert_eq!(
                other.restore(&flipped),
                ERROR,
                "{}: byte {at} flipped",
                a.file
            );
        }
        assert_eq!(values(&other), kept, "{}", a.file);
        // A body that parses but that no instance can hold, its checksum made to match: the model's first number
        // (every model's is a mass) negative, or NaN. The model's part follows the runtime's: the interface, the
        // state, the standard, the options (4 bytes), the start time, the stop time's flag and value, the
        // tolerance (8 + 1 + 8 + 8).
        let model = a.state_body_offset() + 4 + 8 + 1 + 8 + 8;
        for mass in [-1.0f64, f64::NAN] {
            let mut forged = bytes.clone();
            forged[model..model + 8].copy_from_slice(&mass.to_le_bytes());
            assert_eq!(
                other.restore(&support::reseal(forged)),
                ERROR,
                "{}: mass {mass}",
                a.file
            );
            assert!(
                logged(&other, "no instance can be in this state"),
                "{}: mass {mass}",
                a.file
            );
        }
        assert_eq!(values(&other), kept, "{}", a.file);
        assert_eq!(other.do_step(0.11, 0.01), OK, "{}", a.file);
    }
}

#[test]
fn no_archive_takes_another_archive_s_state() {
    let states: Vec<Vec<u8>> = archives().iter().map(|a| stepped(a).serialize()).collect();
    for (i, a) in archives().iter().enumerate() {
        let inst = stepped(a);
        for (j, bytes) in states.iter().enumerate().filter(|(j, _)| *j != i) {
            assert_eq!(
                inst.restore(bytes),
                ERROR,
                "{} took {}'s state",
                a.file,
                archives()[j].file
            );
        }
        assert_eq!(inst.do_step(0.1, 0.01), OK);
    }
}

#[test]
fn every_archive_takes_an_input_derivative_of_each_input_and_refuses_others_naming_them() {
    for a in archives() {
        let (inst, twin) = (stepped(a), stepped(a));
        // A zero derivative of every input is the inputs held, bit for bit.
        for &vr in &a.inputs {
            assert_eq!(
                inst.set_input_derivatives(&[vr], &[0.0]),
                OK,
                "{}: input {vr}",
                a.file
            );
        }
        assert_eq!(inst.do_step(0.1, 0.01), OK, "{}", a.file);
        assert_eq!(twin.do_step(0.1, 0.01), OK, "{}", a.file);
        assert_eq!(
            values(&inst),
            values(&twin),
            "{}: zero input derivatives",
            a.file
        );
        // Not finite, or of an output: refused, naming it, and the next step is the twin's.
        let input = a.inputs[0];
        assert_eq!(
            inst.set_input_derivatives(&[input], &[f64::NAN]),
            ERROR,
            "{}",
            a.file
        );
        assert!(
            logged(&inst, "= NaN refused: it must be finite"),
            "{}",
            a.file
        );
        assert_eq!(
            inst.set_input_derivatives(&[a.output], &[1.0]),
            ERROR,
            "{}",
            a.file
        );
        assert!(logged(&inst, "is not an input"), "{}", a.file);
        assert_eq!(inst.do_step(0.11, 0.01), OK, "{}", a.file);
        assert_eq!(twin.do_step(0.11, 0.01), OK, "{}", a.file);
        assert_eq!(
            values(&inst),
            values(&twin),
            "{}: after the refusals",
            a.file
        );
    }
}

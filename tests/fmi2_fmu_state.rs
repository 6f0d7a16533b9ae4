//! FMU states through the C ABI: restoring and continuing equals the uninterrupted run bit for bit, in the same
//! instance, a new instance and a new process; bad bytes are refused and change nothing.

mod support;

use caster_wheel::variables::RealVar;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS};
use fmi::traits::FmiStatus as _;

const H: f64 = 1e-3;
const STATES: [u32; 3] = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];

/// A fresh instance, initialized when `initialize`; returns it with its name (for its log).
fn instance(initialize: bool) -> (InstanceCS, String) {
    let name = support::unique_name("state");
    let mut inst = support::fmi2::packaged()
        .instantiate_cs(&name, false, false)
        .unwrap();
    if initialize {
        inst.setup_experiment(None, 0.0, Some(10.0)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    (inst, name)
}

/// Steps k = from..to (communication points k·H) and returns the state bits after each.
fn run(inst: &mut InstanceCS, from: usize, to: usize) -> Vec<[u64; 3]> {
    (from..to)
        .map(|k| {
            inst.do_step(k as f64 * H, (k + 1) as f64 * H - k as f64 * H, true)
                .unwrap();
            read(inst)
        })
        .collect()
}

fn read(inst: &mut InstanceCS) -> [u64; 3] {
    let mut x = [0.0; 3];
    inst.get_real(&STATES, &mut x).unwrap();
    x.map(f64::to_bits)
}

#[test]
fn restore_and_continue_equals_the_uninterrupted_run_in_the_same_and_a_new_instance() {
    let (mut inst, _) = instance(true);
    run(&mut inst, 0, 3000);
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let uninterrupted = run(&mut inst, 3000, 10_000);

    inst.set_fmu_state(&saved).ok().unwrap();
    assert_eq!(run(&mut inst, 3000, 10_000), uninterrupted, "same instance");

    let (mut other, _) = instance(false);
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(run(&mut other, 3000, 10_000), uninterrupted, "new instance");
}

#[test]
fn get_fmu_state_into_an_existing_state_overwrites_it() {
    let (mut inst, _) = instance(true);
    run(&mut inst, 0, 1000);
    let saved = inst.get_fmu_state().unwrap();
    run(&mut inst, 1000, 2500);
    inst.update_fmu_state(&saved).ok().unwrap();
    let later = run(&mut inst, 2500, 4000);
    inst.set_fmu_state(&saved).ok().unwrap();
    assert_eq!(
        run(&mut inst, 2500, 4000),
        later,
        "the state now holds t = 2.5 s, not 1 s"
    );
}

const CHILD_STATE: &str = "CASTER_WHEEL_TEST_STATE";
const CHILD_OUT: &str = "CASTER_WHEEL_TEST_OUT";

#[test]
#[cfg_attr(
    target_arch = "aarch64",
    ignore = "starts a child of this test binary, which qemu-user cannot without binfmt_misc"
)]
fn restore_in_another_process_equals_the_uninterrupted_run() {
    let (mut inst, _) = instance(true);
    run(&mut inst, 0, 3000);
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let uninterrupted = run(&mut inst, 3000, 10_000);

    let dir = std::env::temp_dir().join(support::unique_name(&format!(
        "cw-state-{}",
        std::process::id()
    )));
    std::fs::create_dir_all(&dir).unwrap();
    let (state_file, out_file) = (dir.join("state.bin"), dir.join("out.bin"));
    std::fs::write(&state_file, &bytes).unwrap();
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_process_restores_a_state",
            "--test-threads",
            "1",
        ])
        .env(CHILD_STATE, &state_file)
        .env(CHILD_OUT, &out_file)
        .status()
        .unwrap();
    assert!(status.success());
    let out = std::fs::read(&out_file).unwrap();
    let got: Vec<[u64; 3]> = out
        .chunks_exact(24)
        .map(|c| {
            std::array::from_fn(|i| u64::from_le_bytes(c[8 * i..8 * i + 8].try_into().unwrap()))
        })
        .collect();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(got, uninterrupted);
}

#[test]
#[ignore = "the other process of restore_in_another_process_equals_the_uninterrupted_run"]
fn child_process_restores_a_state() {
    let (Some(state_file), Some(out_file)) =
        (std::env::var_os(CHILD_STATE), std::env::var_os(CHILD_OUT))
    else {
        panic!("run by restore_in_another_process_equals_the_uninterrupted_run, which sets {CHILD_STATE}");
    };
    let bytes = std::fs::read(state_file).unwrap();
    let (mut inst, _) = instance(false);
    let state = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&state).ok().unwrap();
    let out: Vec<u8> = run(&mut inst, 3000, 10_000)
        .iter()
        .flatten()
        .flat_map(|b| b.to_le_bytes())
        .collect();
    std::fs::write(out_file, out).unwrap();
}

#[test]
fn bad_bytes_are_refused_with_a_reason_and_leave_the_instance_unchanged() {
    let (mut inst, name) = instance(true);
    run(&mut inst, 0, 3000);
    let saved = inst.get_fmu_state().unwrap();
    let good = inst.serialize_fmu_state(&saved).unwrap();
    let before = read(&mut inst);
    support::fmi2::take_messages(&name);

    let mut other_version = good.clone();
    other_version[8] ^= 0x02;
    let mut other_model = good.clone();
    other_model[24 + 1] ^= 0x01;
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (support::reseal(other_version), "format version"),
        (support::reseal(other_model), "GUID"),
        (good[..good.len() - 1].to_vec(), "truncated"),
        (good[..40].to_vec(), "truncated"),
        ([good.as_slice(), &[0]].concat(), "too long"),
        (Vec::new(), "truncated"),
        (b"not a state at all, just text".to_vec(), "magic"),
    ];
    // Every bit of every byte. Header fields are checked before the checksum, with their own reasons; a flip in
    // the body or in the checksum itself is a checksum mismatch.
    let guid_end = 24 + caster_wheel::variables::GUID.len();
    for i in 0..good.len() {
        for bit in 0..8 {
            let mut flipped = good.clone();
            flipped[i] ^= 1 << bit;
            let reason = match i {
                0..8 => "magic",
                8..16 => "format version",
                16..24 => "",
                _ if i < guid_end => "GUID",
                _ if i < guid_end + 8 => "",
                _ => "checksum mismatch",
            };
            cases.push((flipped, reason));
        }
    }
    assert!(cases.len() > 8 * 500);
    for (bytes, reason) in &cases {
        assert!(
            inst.deserialize_fmu_state(bytes).is_err(),
            "accepted bytes of length {}",
            bytes.len()
        );
        let log = support::fmi2::take_messages(&name);
        let line = log
            .iter()
            .find(|(l, _)| *l == log::Level::Error)
            .map(|(_, m)| m.as_str())
            .unwrap_or("");
        assert!(
            line.starts_with("fmi2DeSerializeFMUstate: ") && line.contains(reason),
            "{line:?} lacks {reason:?}"
        );
    }
    assert_eq!(read(&mut inst), before);
    inst.do_step(3.0, H, true).unwrap();
}

#[test]
fn after_a_blow_up_set_fmu_state_lets_the_master_continue() {
    let name = support::unique_name("blowup");
    let mut inst = support::fmi2::packaged()
        .instantiate_cs(&name, false, false)
        .unwrap();
    inst.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    inst.set_real(
        &[RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()],
        &[1.5, 10.0, 6.0],
    )
    .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let saved = inst.get_fmu_state().unwrap();
    assert!(matches!(
        inst.do_step(0.0, 5.0, true),
        Err(fmi::fmi2::Fmi2Error::Discard)
    ));
    assert!(inst.terminated().unwrap());
    let last = inst.last_successful_time().unwrap();
    assert!(last > 0.0 && last < 5.0);
    assert!(read(&mut inst)
        .iter()
        .all(|b| f64::from_bits(*b).is_finite()));
    // The same run in the Rust library ends at the same last valid time with the same state.
    let mut sim = caster_wheel::simulation::Simulation::new(
        caster_wheel::params::Parameters::default(),
        6.0,
        caster_wheel::dynamics::State::new(1.5, 10.0, 0.0),
        0.0,
        caster_wheel::variables::DEFAULT_TOLERANCE,
    );
    let err = sim.advance_to(5.0, |_| false).unwrap_err();
    assert_eq!(err.last_time(), last);
    assert_eq!(sim.time(), last);
    assert_eq!(
        read(&mut inst),
        sim.state()
            .as_slice()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()[..]
    );
    // Back to t = 0, where the master can take smaller steps (or change V) and go on.
    inst.set_fmu_state(&saved).ok().unwrap();
    assert!(!inst.terminated().unwrap());
    let mut t = 0.0;
    while t + 0.01 < last {
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
}

/// A Model Exchange instance in Continuous-Time Mode at t = 0 from the start values.
fn me_instance() -> fmi::fmi2::instance::InstanceME {
    use fmi::fmi2::instance::ModelExchange as _;
    let mut inst = support::fmi2::packaged()
        .instantiate_me(&support::unique_name("me-state"), false, false)
        .unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut flags = fmi::EventFlags::default();
    inst.new_discrete_states(&mut flags).unwrap();
    inst.enter_continuous_time_mode().unwrap();
    inst
}

/// `n` forward-Euler steps of `H` from step `from`, with an event iteration wherever an indicator changes sign;
/// returns the state bits, the regime and the shimmy monitors' bits after each step.
fn euler_me(
    inst: &mut fmi::fmi2::instance::InstanceME,
    from: usize,
    n: usize,
) -> Vec<([u64; 3], i32, [u64; 3])> {
    use caster_wheel::model_exchange::INDICATORS;
    use caster_wheel::variables::{IntegerVar, RealVar};
    use fmi::fmi2::instance::ModelExchange as _;
    let mut x = [0.0; 3];
    inst.get_continuous_states(&mut x).unwrap();
    let mut z = [0.0; INDICATORS];
    inst.get_event_indicators(&mut z).unwrap();
    let monitors = [
        RealVar::psi_max,
        RealVar::t_psi_max,
        RealVar::shimmy_amplitude,
    ]
    .map(RealVar::vr);
    (from..from + n)
        .map(|k| {
            let mut dx = [0.0; 3];
            inst.get_derivatives(&mut dx).unwrap();
            x = std::array::from_fn(|i| x[i] + H * dx[i]);
            inst.set_time((k + 1) as f64 * H).unwrap();
            inst.set_continuous_states(&x).unwrap();
            let mut z_new = [0.0; INDICATORS];
            inst.get_event_indicators(&mut z_new).unwrap();
            if z.iter().zip(&z_new).any(|(a, b)| (*a > 0.0) != (*b > 0.0)) {
                inst.enter_event_mode().unwrap();
                let mut flags = fmi::EventFlags::default();
                inst.new_discrete_states(&mut flags).unwrap();
                inst.enter_continuous_time_mode().unwrap();
            }
            z = z_new;
            let mut regime = [0];
            inst.get_integer(&[IntegerVar::regime.vr()], &mut regime)
                .unwrap();
            let mut shimmy = [0.0; 3];
            inst.get_real(&monitors, &mut shimmy).unwrap();
            (x.map(f64::to_bits), regime[0], shimmy.map(f64::to_bits))
        })
        .collect()
}

#[test]
fn a_model_exchange_state_restores_bit_for_bit_in_the_same_and_a_new_instance() {
    let mut inst = me_instance();
    let first = euler_me(&mut inst, 0, 2000);
    // By 2 s the shimmy has crossed qL = 0: the saved region is not the initial one any more.
    assert!(first.iter().any(|(_, r, _)| *r != first[0].1));
    // ... and the monitors have seen extrema and a complete period: they are part of what is saved.
    assert!(f64::from_bits(first[1999].2[2]).is_finite());
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let uninterrupted = euler_me(&mut inst, 2000, 3000);

    inst.set_fmu_state(&saved).ok().unwrap();
    assert_eq!(
        euler_me(&mut inst, 2000, 3000),
        uninterrupted,
        "same instance"
    );
    let mut other = me_instance();
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(
        euler_me(&mut other, 2000, 3000),
        uninterrupted,
        "new instance"
    );
}

#[test]
fn a_state_of_one_interface_is_refused_by_the_other_and_changes_nothing() {
    use fmi_sys::fmi2::*;
    use support::fmi2::raw::{caster, lib, Inst};
    let me = Inst::of(caster(), fmi2Type_fmi2ModelExchange, false);
    let cs = Inst::new(false);
    assert_eq!(cs.setup(None), 0);
    assert_eq!(cs.enter_init(), 0);
    assert_eq!(cs.exit_init(), 0);
    assert_eq!(cs.do_step(0.0, 0.5), 0);
    let before = cs.get_real(&STATES).1;
    cs.log();
    // SAFETY: both components are live; buffers hold the sizes passed.
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(lib().fmi2GetFMUstate(me.c, &mut s), 0);
        // A handle of the ME instance, handed to the CS instance.
        assert_eq!(lib().fmi2SetFMUstate(cs.c, s), fmi2Status_fmi2Error);
        assert!(cs
            .log()
            .iter()
            .any(|m| m.contains("taken from a ModelExchange instance")));
        // Its bytes, deserialized by the CS instance.
        let mut size = 0;
        assert_eq!(lib().fmi2SerializedFMUstateSize(me.c, s, &mut size), 0);
        let mut bytes = vec![0 as std::ffi::c_char; size];
        assert_eq!(
            lib().fmi2SerializeFMUstate(me.c, s, bytes.as_mut_ptr(), size),
            0
        );
        let mut back: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(cs.c, bytes.as_ptr(), size, &mut back),
            fmi2Status_fmi2Error
        );
        assert!(back.is_null());
        assert!(cs
            .log()
            .iter()
            .any(|m| m.contains("taken from a ModelExchange instance")));
        lib().fmi2FreeFMUstate(me.c, &mut s);
    }
    assert_eq!(cs.get_real(&STATES).1, before);
    assert_eq!(
        cs.do_step(0.5, 0.1),
        0,
        "the CS instance goes on where it was"
    );
}

#[test]
fn deserializing_into_an_existing_handle_overwrites_it_in_place() {
    use fmi_sys::fmi2::*;
    use support::fmi2::raw::{lib, Inst};
    let inst = Inst::new(false);
    assert_eq!(inst.setup(None), 0);
    assert_eq!(inst.enter_init(), 0);
    assert_eq!(inst.exit_init(), 0);
    assert_eq!(inst.do_step(0.0, 0.3), 0);
    // SAFETY: `c` is live; buffers hold the sizes passed.
    unsafe {
        let mut early: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut early), 0);
        let handle = early;
        assert_eq!(inst.do_step(0.3, 0.3), 0);
        let late_values = inst.get_real(&STATES).1;
        let mut late: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut late), 0);
        let mut size = 0;
        assert_eq!(lib().fmi2SerializedFMUstateSize(inst.c, late, &mut size), 0);
        let mut bytes = vec![0 as std::ffi::c_char; size];
        assert_eq!(
            lib().fmi2SerializeFMUstate(inst.c, late, bytes.as_mut_ptr(), size),
            0
        );
        // Back to 0.3 s, then the 0.6 s bytes into the 0.3 s handle.
        assert_eq!(lib().fmi2SetFMUstate(inst.c, early), 0);
        assert_ne!(inst.get_real(&STATES).1, late_values);
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(inst.c, bytes.as_ptr(), size, &mut early),
            0
        );
        assert_eq!(early, handle, "the handle is reused");
        assert_eq!(lib().fmi2SetFMUstate(inst.c, early), 0);
        assert_eq!(inst.get_real(&STATES).1, late_values);
        let mut t = 0.0;
        assert_eq!(
            lib().fmi2GetRealStatus(inst.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            0
        );
        assert_eq!(t, 0.6);
        lib().fmi2FreeFMUstate(inst.c, &mut early);
        lib().fmi2FreeFMUstate(inst.c, &mut late);
    }
}

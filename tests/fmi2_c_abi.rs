//! The raw C ABI of the packaged library, called the way a careless master might: a table of bad inputs, bad
//! arguments, instantiation, and memory over many instances. Each refusal must be logged with the call, the
//! variable and the value. (Every export in every state: `tests/fmi2_state_machines.rs`.)

mod support;

use std::ptr::{null, null_mut};

use caster_wheel::variables::{IntegerVar, RealVar, GUID};
use fmi_sys::fmi2::*;
use support::fmi2::raw::{callbacks, caster, instantiate, lib, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// `value` as the FMU prints it.
fn shown(value: f64) -> String {
    format!("{value}")
}

#[test]
fn each_bad_parameter_value_is_refused_with_the_call_the_variable_and_the_value() {
    let positive = [
        RealVar::m,
        RealVar::J_C,
        RealVar::a,
        RealVar::sigma,
        RealVar::f1,
        RealVar::f2,
        RealVar::f3,
        RealVar::m1,
    ];
    let non_negative = [
        RealVar::k_t,
        RealVar::d_t,
        RealVar::m2,
        RealVar::m3,
        RealVar::m4,
    ];
    let mut cases: Vec<(RealVar, f64)> = Vec::new();
    for v in positive
        .iter()
        .chain(&non_negative)
        .chain(&[RealVar::l, RealVar::l_C])
    {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            cases.push((*v, bad));
        }
    }
    cases.extend(positive.iter().flat_map(|v| [(*v, 0.0), (*v, -1.0)]));
    cases.extend(non_negative.iter().map(|v| (*v, -1e-3)));
    cases.extend([
        // Inputs may have any sign (a carrier heads any way) but must be finite.
        (RealVar::V, f64::NAN),
        (RealVar::V_y, f64::INFINITY),
        (RealVar::a_x, f64::NAN),
        (RealVar::a_y, f64::NEG_INFINITY),
        (RealVar::theta, f64::NAN),
        (RealVar::theta_dot, f64::INFINITY),
    ]);
    for state in [RealVar::psi, RealVar::Omega, RealVar::qL] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            cases.push((state, bad));
        }
    }
    for (var, bad) in cases {
        let inst = Inst::new(false);
        assert_eq!(inst.enter_init(), OK);
        let before = inst.get_real(&[var.vr()]).1[0];
        assert_eq!(
            inst.set_real(&[var.vr()], &[bad]),
            ERROR,
            "{} = {bad}",
            var.name()
        );
        let log = inst.log();
        let want = format!("fmi2SetReal: {} = {}", var.name(), shown(bad));
        assert!(
            log.iter().any(|m| m.starts_with(&want)),
            "{want:?} not in {log:?}"
        );
        assert_eq!(
            inst.get_real(&[var.vr()]).1[0].to_bits(),
            before.to_bits(),
            "{} changed",
            var.name()
        );
    }
}

/// Rules on several parameters judge the set the importer made, at fmi2ExitInitializationMode, whatever order
/// the values came in: f2 = f3 = 1e-6 (q_crit = 0.33 m) is accepted, each value of it alone against the defaults
/// would not be; f2 = 1e-6 with f3 = 1e6 (q_crit = 3.3e-13 m) and l_C = 1e200 (J_C + m l_C² overflows) are refused
/// there, naming every parameter involved, with the instance left in Initialization Mode to be corrected.
#[test]
fn rules_on_several_parameters_are_checked_on_the_whole_set_in_either_order() {
    let (f2, f3, l_c) = (RealVar::f2.vr(), RealVar::f3.vr(), RealVar::l_C.vr());
    /// The values set, in order, and the refusal ExitInitializationMode logs (none: accepted).
    type Case<'a> = (&'a [(u32, f64)], Option<&'a str>);
    let cases: [Case; 5] = [
        (&[(f2, 1e-6), (f3, 1e-6)], None),
        (&[(f3, 1e-6), (f2, 1e-6)], None),
        (
            &[(f2, 1e-6), (f3, 1e6)],
            Some("parameters f2 = 1e-6, f3 = 1000000 are invalid together"),
        ),
        (
            &[(f3, 1e6), (f2, 1e-6)],
            Some("parameters f2 = 1e-6, f3 = 1000000 are invalid together"),
        ),
        (
            &[(l_c, 1e200)],
            Some("parameters l_C = 1e200, m = 5.236, J_C = 0.164 are invalid together"),
        ),
    ];
    for (values, refusal) in cases {
        let inst = Inst::new(false);
        assert_eq!(inst.setup(None), OK);
        assert_eq!(inst.enter_init(), OK);
        for &(vr, value) in values {
            assert_eq!(inst.set_real(&[vr], &[value]), OK, "{values:?}");
        }
        match refusal {
            None => {
                assert_eq!(inst.exit_init(), OK, "{values:?}: {:?}", inst.log());
                assert_eq!(inst.do_step(0.0, 1.0), OK);
            }
            Some(want) => {
                assert_eq!(inst.exit_init(), ERROR, "{values:?}");
                let log = inst.log();
                assert!(
                    log.iter().any(|m| m.contains(want)),
                    "{want:?} not in {log:?}"
                );
                // Still in Initialization Mode: the value corrected, the set is accepted.
                assert_eq!(inst.set_real(&[f3], &[1e-6]), OK);
                assert_eq!(inst.set_real(&[l_c], &[0.069]), OK);
                assert_eq!(inst.exit_init(), OK, "{:?}", inst.log());
            }
        }
    }
}

#[test]
fn bad_arguments_to_set_get_and_do_step_are_refused_and_logged() {
    let inst = Inst::new(false);
    assert_eq!(inst.setup(Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    let expect = |status: fmi2Status, needle: &str| {
        assert_eq!(status, ERROR, "{needle}");
        let log = inst.log();
        assert!(
            log.iter().any(|m| m.contains(needle)),
            "{needle:?} not in {log:?}"
        );
    };
    expect(
        inst.set_real(&[999], &[1.0]),
        "fmi2SetReal: value reference 999 names no Real variable",
    );
    expect(
        inst.get_real(&[IntegerVar::regime.vr()]).0,
        "it belongs to the Integer variable regime",
    );
    // SAFETY: NULL arrays with nvr > 0 are what is under test; the FMU must not read them.
    unsafe {
        expect(
            lib().fmi2SetReal(inst.c, &RealVar::d_t.vr(), 1, null()),
            "fmi2SetReal: value is NULL",
        );
        expect(
            lib().fmi2GetReal(inst.c, null(), 2, null_mut()),
            "fmi2GetReal: vr is NULL",
        );
    }
    assert_eq!(inst.exit_init(), OK);
    expect(
        inst.set_real(&[RealVar::d_t.vr()], &[0.5]),
        "fmi2SetReal: d_t = 0.5 refused: d_t is a fixed parameter",
    );
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        expect(
            inst.do_step(0.0, h),
            &format!("fmi2DoStep: communicationStepSize = {}", shown(h)),
        );
    }
    expect(
        inst.do_step(5.0, 0.1),
        "fmi2DoStep: currentCommunicationPoint = 5 refused",
    );
    expect(inst.do_step(0.0, 2.0), "goes past stopTime = 1");

    assert_eq!(inst.do_step(0.0, 0.5), OK, "the refusals changed nothing");
    // The window for a drifting communication point: 1e-9 relative to max(|t|, 1 s), on both sides.
    expect(
        inst.do_step(0.5 + 1.01e-9, 0.1),
        "refused: the FMU is at t = 0.5",
    );
    assert_eq!(inst.do_step(0.5 + 0.99e-9, 0.1), OK, "just inside, ahead");
    let t = 0.5 + 0.99e-9 + 0.1;
    expect(
        inst.do_step(t - 1.01e-9, 0.1),
        "refused: the FMU is at t = ",
    );
    assert_eq!(inst.do_step(t - 0.99e-9, 0.1), OK, "just inside, behind");
}

#[test]
fn instantiate_refuses_what_it_cannot_use_and_accepts_every_resource_uri_spelling() {
    let refused = |name: Option<&str>, kind: fmi2Type, guid: &str, key: &str, needle: &str| {
        let c = instantiate(name, kind, guid, None, &callbacks(), false);
        assert!(c.is_null(), "{needle}");
        let log = support::fmi2::take_messages(key);
        assert!(
            log.iter()
                .any(|(_, m)| m.starts_with("fmi2Instantiate: ") && m.contains(needle)),
            "{log:?}"
        );
    };
    let name = support::unique_name("guid");
    refused(
        Some(&name),
        fmi2Type_fmi2CoSimulation,
        "{00000000-0000-0000-0000-000000000000}",
        &name,
        "fmuGUID",
    );
    let name = support::unique_name("type");
    refused(Some(&name), 7, GUID, &name, "fmuType = 7");
    refused(
        None,
        fmi2Type_fmi2CoSimulation,
        GUID,
        "",
        "instanceName is NULL or empty",
    );
    refused(
        Some(""),
        fmi2Type_fmi2CoSimulation,
        GUID,
        "",
        "instanceName is NULL or empty",
    );
    // A NULL logger logs nowhere; the instance works, and refuses bad input without a logger to tell.
    let no_logger = fmi2CallbackFunctions {
        logger: None,
        ..callbacks()
    };
    for kind in [fmi2Type_fmi2CoSimulation, fmi2Type_fmi2ModelExchange] {
        let c = instantiate(Some("quiet"), kind, GUID, None, &no_logger, true);
        assert!(!c.is_null());
        let quiet = Inst {
            c,
            name: "quiet".to_owned(),
            fmu: caster(),
        };
        assert_eq!(quiet.set_real(&[RealVar::m.vr()], &[-1.0]), ERROR);
        assert_eq!(quiet.setup(Some(1.0)), OK);
        assert_eq!(quiet.enter_init(), OK);
        assert_eq!(quiet.exit_init(), OK);
        if kind == fmi2Type_fmi2CoSimulation {
            assert_eq!(quiet.do_step(0.0, 0.5), OK);
            assert_eq!(quiet.do_step(0.0, 0.5), ERROR, "a far communication point");
        }
        assert!(quiet.log().is_empty());
    }
    assert!(instantiate(
        Some("x"),
        fmi2Type_fmi2CoSimulation,
        GUID,
        None,
        null(),
        false
    )
    .is_null());

    for uri in [
        "file:///tmp/my%20fmu/resources",
        "file:////tmp/my%20fmu/resources",
        "file:/tmp/my%20fmu/resources",
    ] {
        let name = support::unique_name("uri");
        let c = instantiate(
            Some(&name),
            fmi2Type_fmi2CoSimulation,
            GUID,
            Some(uri),
            &callbacks(),
            true,
        );
        assert!(!c.is_null(), "{uri}");
        let log = support::fmi2::take_messages(&name);
        assert!(
            log.iter()
                .any(|(_, m)| m.contains("\"/tmp/my fmu/resources\"")),
            "{uri}: {log:?}"
        );
        // SAFETY: `c` is live and freed once.
        unsafe { lib().fmi2FreeInstance(c) };
    }
    // SAFETY: freeing NULL is a no-op by the standard.
    unsafe { lib().fmi2FreeInstance(null_mut()) };
}

/// Resident set size of this process, bytes (Linux).
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
#[cfg_attr(
    not(all(target_os = "linux", target_arch = "x86_64")),
    ignore = "reads /proc/self/statm, which under qemu and wine is the emulator's or absent"
)]
fn ten_thousand_instantiate_free_cycles_do_not_grow_resident_memory() {
    let cycle = || {
        let inst = Inst::new(false);
        assert_eq!(inst.setup(None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        assert_eq!(inst.do_step(0.0, 0.01), OK);
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: `c` is live; the state is freed in the same cycle.
        unsafe {
            assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut s), OK);
            assert_eq!(lib().fmi2FreeFMUstate(inst.c, &mut s), OK);
        }
    };
    // Warm up: allocator arenas, the log capture's map, lazily loaded pages of the library.
    (0..1000).for_each(|_| cycle());
    let before = resident_bytes();
    (0..10_000).for_each(|_| cycle());
    let grown = resident_bytes().saturating_sub(before);
    eprintln!("resident memory: {before} bytes before 10,000 cycles, grown by {grown}");
    // A leak of even 100 bytes a cycle would show as 1 MB.
    assert!(
        grown < 512 * 1024,
        "resident memory grew by {grown} bytes over 10,000 cycles"
    );
}

const CHILD_NULL_FUNCTIONS: &str = "CASTER_WHEEL_CHILD_NULL_FUNCTIONS";

/// With no callback structure there is no logger to tell: the refusal goes to stderr. The call runs in a child
/// process of this test binary, whose stderr is read back.
#[test]
#[cfg_attr(
    target_arch = "aarch64",
    ignore = "starts a child of this test binary, which qemu-user cannot without binfmt_misc"
)]
fn instantiate_with_null_functions_says_why_on_stderr() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_instantiates_with_null_functions",
            "--test-threads",
            "1",
            "--nocapture",
        ])
        .env(CHILD_NULL_FUNCTIONS, "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("CasterWheel: fmi2Instantiate: functions is NULL; no instance created"),
        "{stderr}"
    );
}

#[test]
#[ignore = "the child process of instantiate_with_null_functions_says_why_on_stderr"]
fn child_instantiates_with_null_functions() {
    assert!(
        std::env::var_os(CHILD_NULL_FUNCTIONS).is_some(),
        "run by its parent test"
    );
    assert!(instantiate(
        Some("x"),
        fmi2Type_fmi2CoSimulation,
        GUID,
        None,
        null(),
        false
    )
    .is_null());
}

//! The vertical load input F_z through the C ABI (docs/load.md), each property against something computed apart:
//! - a constant load is the tyre given at that load: the brush parameters by the Magic Formula's published
//!   sin(2 arctan) form, set as parameters of an FMU at its nominal load;
//! - a load changed at a communication point restarts the run there: the same as an FMU initialized at that
//!   point with the new load;
//! - a lifted wheel passes no force and holds qL, and the caster's yaw then decays as the king-pin damper alone
//!   makes it, exp(−d_t t / J);
//! - a load that shrinks the relaxation length until qL lies outside the domain discards the step and keeps the
//!   state;
//! - the memory tyre follows the load to the steady state the brush tyre has there, and a lifted one passes
//!   nothing and touches down as an instance started there.
//!
//! Needs `target/fmu/CasterWheel.fmu` (`cargo xtask bundle`).

mod support;

use caster_wheel::params::Parameters;
use caster_wheel::variables::{IntegerVar, RealVar};
use fmi_sys::fmi2::*;
use support::fmi2::raw::Inst;

const OK: fmi2Status = fmi2Status_fmi2OK;

/// An initialized Co-Simulation instance with these Reals and Integers set before initialization.
/// The relative tolerance of the runs: runs that restart at different points agree to it.
const TOLERANCE: f64 = 1e-11;

fn started(reals: &[(RealVar, f64)], integers: &[(IntegerVar, i32)]) -> Inst {
    let inst = Inst::new(false);
    for (v, x) in integers {
        assert_eq!(inst.set_integer(&[v.vr()], &[*x]), OK);
    }
    let (vrs, values): (Vec<u32>, Vec<f64>) = reals.iter().map(|(v, x)| (v.vr(), *x)).unzip();
    assert_eq!(inst.set_real(&vrs, &values), OK, "{:?}", inst.log());
    assert_eq!(inst.setup_with(Some(TOLERANCE), None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log());
    inst
}

fn reals(inst: &Inst, vars: &[RealVar]) -> Vec<f64> {
    let (status, v) = inst.get_real(&vars.iter().map(|v| v.vr()).collect::<Vec<_>>());
    assert_eq!(status, OK);
    v
}

/// psi, Omega, qL, F, M, alpha.
const WATCHED: [RealVar; 6] = support::fmi2::RECORDED;

/// Two runs' values agree to the runs' tolerance.
fn agree(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        for (u, v) in x.iter().zip(y) {
            assert!(
                (u - v).abs() <= 1e-9 * (1.0 + v.abs()),
                "{what}, step {k}: {x:?} against {y:?}"
            );
        }
    }
}

/// Steps of `h` from `t0` to `t1`, the watched values after each.
fn run(inst: &Inst, t0: f64, t1: f64, h: f64) -> Vec<Vec<f64>> {
    let n = ((t1 - t0) / h).round() as usize;
    (0..n)
        .map(|k| {
            assert_eq!(inst.do_step(t0 + k as f64 * h, h), OK, "{:?}", inst.log());
            reals(inst, &WATCHED)
        })
        .collect()
}

/// The brush parameters of Table 1's brush tyre at load `f_z` from those at the nominal load: μF_z in
/// proportion, C by p_Ky1 F_z0 sin(2 arctan(F_z / (p_Ky2 F_z0))) (Pacejka 2012, eq. 4.E25), a ∝ √F_z, σ with C.
fn at_load(f_z: f64) -> [(RealVar, f64); 4] {
    let (f_z0, p_ky2) = (180.0, 1.7);
    let mf = |f: f64| (2.0 * (f / (p_ky2 * f_z0)).atan()).sin();
    let c = mf(f_z) / mf(f_z0);
    let p = Parameters::default();
    [
        (RealVar::C_alpha, 180.3 * c),
        (RealVar::F_slide, 180.0 * f_z / f_z0),
        (RealVar::a, p.a * (f_z / f_z0).sqrt()),
        (RealVar::sigma, p.sigma * c),
    ]
}

#[test]
fn a_constant_load_is_the_brush_tyre_given_at_that_load() {
    for f_z in [70.0, 260.0, 420.0] {
        let loaded = started(&[(RealVar::F_z, f_z)], &[(IntegerVar::tyre_input, 1)]);
        let given = started(&at_load(f_z), &[(IntegerVar::tyre_input, 1)]);
        let (a, b) = (run(&loaded, 0.0, 3.0, 0.01), run(&given, 0.0, 3.0, 0.01));
        agree(&a, &b, &format!("F_z = {f_z}"));
        // And it is not the nominal tyre's run.
        let nominal = run(
            &started(&[], &[(IntegerVar::tyre_input, 1)]),
            0.0,
            3.0,
            0.01,
        );
        assert!((a[299][0] - nominal[299][0]).abs() > 1e-4, "F_z = {f_z}");
    }
}

#[test]
fn a_load_set_at_a_communication_point_restarts_the_run_there() {
    let stepped = started(&[], &[(IntegerVar::tyre_input, 1)]);
    run(&stepped, 0.0, 1.0, 0.01);
    let at = reals(&stepped, &[RealVar::psi, RealVar::Omega, RealVar::qL]);
    assert_eq!(stepped.set_real(&[RealVar::F_z.vr()], &[300.0]), OK);
    let after = run(&stepped, 1.0, 3.0, 0.01);
    // An instance that starts at 1 s from that state at the new load.
    let fresh = Inst::new(false);
    assert_eq!(fresh.set_integer(&[IntegerVar::tyre_input.vr()], &[1]), OK);
    let vrs = [RealVar::psi, RealVar::Omega, RealVar::qL, RealVar::F_z].map(|v| v.vr());
    assert_eq!(fresh.set_real(&vrs, &[at[0], at[1], at[2], 300.0]), OK);
    assert_eq!(fresh.setup_from(1.0, Some(TOLERANCE), None), OK);
    assert_eq!(fresh.enter_init(), OK);
    assert_eq!(fresh.exit_init(), OK);
    let want = run(&fresh, 1.0, 3.0, 0.01);
    agree(&after, &want, "after the load step");
}

#[test]
fn a_lifted_wheel_passes_no_force_holds_ql_and_yaws_on_its_damper_alone() {
    for tyre in [0, 1] {
        let inst = started(&[], &[(IntegerVar::tyre_input, tyre)]);
        run(&inst, 0.0, 1.0, 0.01);
        let at = reals(&inst, &[RealVar::Omega, RealVar::qL]);
        assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[0.0]), OK);
        let lifted = run(&inst, 1.0, 2.0, 0.01);
        let p = Parameters::default();
        let j = p.j_c + p.m * p.l_c * p.l_c;
        for (k, row) in lifted.iter().enumerate() {
            let t = (k + 1) as f64 * 0.01;
            assert_eq!((row[3], row[4]), (0.0, 0.0), "F and M lifted");
            assert_eq!(row[2], at[1], "qL held");
            // k_t = 0 and the carrier at rest: J Omega' = −d_t Omega.
            let want = at[0] * (-p.d_t * t / j).exp();
            assert!(
                (row[1] - want).abs() < 1e-9 * (1.0 + want.abs()),
                "tyre {tyre}, t = {t}: {} against {want}",
                row[1]
            );
        }
        // Back on the ground, it rolls on from the held qL.
        assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[180.0]), OK);
        let back = run(&inst, 2.0, 2.1, 0.01);
        assert!(back[9][3] != 0.0 && back[9][2] != at[1]);
    }
}

#[test]
fn a_load_that_puts_ql_outside_the_domain_discards_the_step_and_keeps_the_state() {
    let inst = started(&[(RealVar::qL, 0.3)], &[(IntegerVar::tyre_input, 1)]);
    run(&inst, 0.0, 0.5, 0.01);
    let before = reals(&inst, &WATCHED);
    // Just above the lift threshold, sigma is 0.15% of its nominal: 100 sigma < |qL|.
    assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[0.2]), OK);
    let status = inst.do_step(0.5, 0.01);
    assert_eq!(status, fmi2Status_fmi2Discard);
    let log = inst.log().join("\n");
    assert!(
        log.contains("F_z") && log.contains("outside the domain"),
        "{log}"
    );
    assert_eq!(
        reals(&inst, &[RealVar::psi, RealVar::Omega, RealVar::qL]),
        before[..3]
    );
}

/// A carrier running at 3 m/s with a sideways drift of 0.05 m/s, the king pin on a spring of 2 N m/rad and a
/// damper of 3 N m s/rad: the caster settles at a slip angle the spring holds, where any brush tyre, with memory
/// or without, gives eqs. 5-6.
const DRIFTING: [(RealVar, f64); 4] = [
    (RealVar::V, 3.0),
    (RealVar::V_y, 0.05),
    (RealVar::k_t, 2.0),
    (RealVar::d_t, 3.0),
];

#[test]
fn the_memory_tyre_follows_its_load_to_the_brush_model_s_steady_state_there() {
    // The memory tyre and the semi-stationary brush tyre share their steady rolling (eqs. 5-6 with the brush
    // coefficients at the load): two runs through load steps up and down settle to the same yaw and loads at
    // each load, which the load moves.
    let mut set = DRIFTING.to_vec();
    set.push((RealVar::qL, 0.0));
    let with = |tyre: i32| started(&set, &[(IntegerVar::tyre_input, tyre)]);
    let (memory, brush) = (with(2), with(1));
    let mut t = 0.0;
    let mut settled = Vec::new();
    // The bristle stiffness k = C / (2 a²) of the brush at a load, by the law (`at_load`).
    let stiffness = |f_z: f64| {
        let p = at_load(f_z);
        p[0].1 / (2.0 * p[2].1 * p[2].1)
    };
    let mut load = 180.0;
    for f_z in [180.0, 320.0, 60.0] {
        let before = reals(&memory, &[RealVar::F])[0];
        assert_eq!(memory.set_real(&[RealVar::F_z.vr()], &[f_z]), OK);
        if f_z > load {
            // At the step, a heavier load keeps the deformation on the ground (nothing slides at this slip but a
            // sliver at the trailing edge, which then sticks): the force scales with the bristle stiffness.
            let after = reals(&memory, &[RealVar::F])[0];
            let want = before * stiffness(f_z) / stiffness(load);
            assert!((after / want - 1.0).abs() < 1e-4, "{after} against {want}");
        }
        load = f_z;
        for inst in [&memory, &brush] {
            assert_eq!(
                inst.set_real(&[RealVar::F_z.vr()], &[f_z]),
                OK,
                "{:?}",
                inst.log()
            );
        }
        let (a, b) = (
            run(&memory, t, t + 3.0, 0.01),
            run(&brush, t, t + 3.0, 0.01),
        );
        t += 3.0;
        let (a, b) = (a.last().unwrap(), b.last().unwrap());
        // psi, Omega, qL, F, M, alpha: the memory tyre has no qL. Its patch lays a bristle a cell, which leaves a
        // ripple of 1e-7 rad/s on the settled yaw rate and 1e-4 on the yaw.
        for k in [0, 3, 4, 5] {
            assert!(
                (a[k] / b[k] - 1.0).abs() < 1e-3,
                "F_z = {f_z}, {k}: {a:?} against {b:?}"
            );
        }
        assert!(
            a[1].abs() < 1e-5 && b[1].abs() < 1e-5,
            "settled: {a:?} {b:?}"
        );
        settled.push(a[0]);
    }
    // The settled yaw moves with the load by far more than the two tyres differ.
    for pair in settled.windows(2) {
        assert!((pair[1] / pair[0] - 1.0).abs() > 0.02, "{settled:?}");
    }
}

#[test]
fn a_lifted_memory_tyre_passes_nothing_and_touches_down_on_an_undeformed_patch() {
    let inst = started(&[(RealVar::qL, 0.0)], &[(IntegerVar::tyre_input, 2)]);
    run(&inst, 0.0, 1.0, 0.01);
    assert_eq!(
        inst.set_real(&[RealVar::F_z.vr()], &[0.0]),
        OK,
        "{:?}",
        inst.log()
    );
    let omega0 = reals(&inst, &[RealVar::Omega])[0];
    let lifted = run(&inst, 1.0, 1.5, 0.01);
    // Off the ground: no force and no torque, and the yaw rate decays by the king-pin damper alone,
    // J dΩ/dt = −d_t Ω (k_t = 0).
    let p = Parameters::default();
    for (k, values) in lifted.iter().enumerate() {
        assert_eq!((values[3], values[4]), (0.0, 0.0), "step {k}");
        let t = 0.01 * (k + 1) as f64;
        let want = omega0 * (-p.d_t * t / p.inertia()).exp();
        assert!(
            (values[1] - want).abs() < 1e-8 * omega0.abs(),
            "step {k}: {} against {want}",
            values[1]
        );
    }
    // Back on the ground at 150 N: as an instance started there, at that yaw and load (its patch laid undeformed).
    let at = reals(&inst, &[RealVar::psi, RealVar::Omega]);
    assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[150.0]), OK);
    let now = reals(&inst, &WATCHED);
    assert!(
        now[3].abs() < 1e-12 && now[4].abs() < 1e-12,
        "an undeformed patch: {now:?}"
    );
    let after = run(&inst, 1.5, 3.0, 0.01);
    let fresh = Inst::new(false);
    assert_eq!(fresh.set_integer(&[IntegerVar::tyre_input.vr()], &[2]), OK);
    let vrs = [RealVar::psi, RealVar::Omega, RealVar::qL, RealVar::F_z].map(|v| v.vr());
    assert_eq!(fresh.set_real(&vrs, &[at[0], at[1], 0.0, 150.0]), OK);
    assert_eq!(fresh.setup_from(1.5, Some(TOLERANCE), None), OK);
    assert_eq!(fresh.enter_init(), OK);
    assert_eq!(fresh.exit_init(), OK, "{:?}", fresh.log());
    // Not to the bit: the two patches lie at different ground points, and whether the bristle laid exactly at the
    // trailing edge counts as in or past is the rounding's (a sliver of a cell, 1e-4 of the loads here).
    for (k, (x, y)) in after.iter().zip(run(&fresh, 1.5, 3.0, 0.01)).enumerate() {
        for (j, (u, v)) in x.iter().zip(&y).enumerate() {
            let scale = [0.01, 0.01, 1.0, 0.1, 0.01, 0.01][j];
            assert!(
                (u - v).abs() < 1e-3 * scale,
                "touched down, step {k}: {x:?} against {y:?}"
            );
        }
    }
    // The FMU state round-trips a lifted wheel.
    assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[0.0]), OK);
    let bytes = inst.serialize();
    assert_eq!(inst.restore(&bytes), OK, "{:?}", inst.log());
}

#[test]
fn the_memory_tyre_refuses_the_load_as_a_known_of_its_directional_derivatives() {
    // Its loads are not differentiable in the load: a lighter load takes the sliding bristles down with the
    // limit, a heavier one leaves them where they are (they stick), so the two sides' slopes differ.
    let inst = started(
        &[DRIFTING[0], DRIFTING[1], (RealVar::qL, 0.0)],
        &[(IntegerVar::tyre_input, 2)],
    );
    run(&inst, 0.0, 0.37, 0.01);
    let (status, _) = inst.directional(&[RealVar::F.vr()], &[RealVar::F_z.vr()], &[1.0]);
    assert_ne!(status, OK);
    assert!(
        inst.log().join("\n").contains("F_z refused as a known"),
        "{:?}",
        inst.log()
    );
    let (status, _) = inst.directional(&[RealVar::F.vr()], &[RealVar::psi.vr()], &[1.0]);
    assert_eq!(status, OK, "{:?}", inst.log());
}

#[test]
fn the_directional_derivatives_in_the_load_are_its_differences() {
    // The FMU's ∂/∂F_z against central differences of the outputs it gives at F_z ± h, set through fmi2SetReal.
    let inst = started(&[], &[(IntegerVar::tyre_input, 1)]);
    run(&inst, 0.0, 0.7, 0.01);
    let unknowns = [
        RealVar::F,
        RealVar::M,
        RealVar::alpha,
        RealVar::F_y,
        RealVar::der_Omega,
        RealVar::der_qL,
    ];
    let vrs: Vec<u32> = unknowns.iter().map(|v| v.vr()).collect();
    let (status, got) = inst.directional(&vrs, &[RealVar::F_z.vr()], &[1.0]);
    assert_eq!(status, OK, "{:?}", inst.log());
    let h = 1e-3;
    let at = |f_z: f64| {
        assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[f_z]), OK);
        reals(&inst, &unknowns)
    };
    let (plus, minus) = (at(180.0 + h), at(180.0 - h));
    at(180.0);
    for (k, v) in unknowns.iter().enumerate() {
        let want = (plus[k] - minus[k]) / (2.0 * h);
        assert!(
            (got[k] - want).abs() < 1e-5 * (1.0 + want.abs()),
            "d{v:?}/dF_z: {} against {want}",
            got[k]
        );
        assert!(want.abs() > 1e-8, "{v:?} depends on the load");
    }
}

#[test]
fn in_model_exchange_a_lifted_wheel_holds_ql_and_passes_nothing() {
    let inst = Inst::of(
        support::fmi2::raw::caster(),
        fmi2Type_fmi2ModelExchange,
        false,
    );
    let vrs = [RealVar::qL, RealVar::Omega, RealVar::F_z].map(|v| v.vr());
    assert_eq!(inst.set_real(&vrs, &[0.02, 0.4, 0.0]), OK);
    assert_eq!(inst.setup(None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log());
    let [f, m, dq, domega] = reals(
        &inst,
        &[RealVar::F, RealVar::M, RealVar::der_qL, RealVar::der_Omega],
    )[..] else {
        panic!("four values")
    };
    let p = Parameters::default();
    assert_eq!((f, m, dq), (0.0, 0.0, 0.0));
    // k_t = 0 and the carrier at rest: the damper alone.
    let want = -p.d_t * 0.4 / (p.j_c + p.m * p.l_c * p.l_c);
    assert!((domega - want).abs() < 1e-12, "{domega} against {want}");
    // On the ground again, the tyre pulls.
    assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[180.0]), OK);
    assert!(reals(&inst, &[RealVar::F])[0] > 0.0);
}

/// The caster braked and pushed sideways on a carrier, with its centre of gravity between J and the wheel above
/// the hitch: what own_loads = 1 needs (the reals) and the carrier's accelerations.
const PITCHED: [(RealVar, f64); 7] = [
    (RealVar::l_C, 0.04),
    (RealVar::h_C, 0.3),
    (RealVar::h_H, 0.1),
    (RealVar::a_x, -2.0),
    (RealVar::a_y, 0.5),
    (RealVar::psi, 0.2),
    (RealVar::Omega, 1.5),
];

/// The nose load by moments about the axle's contact instead of about J, as the monolithic car and trailer has
/// it (`systems::car_trailer::loads::loads_in_motion`): the weight at l − l_C ahead, the inertial force at h_C,
/// and the hitch's force along the heading at h_H, which is the caster's −m a_t (no force along the heading at
/// the free-rolling wheel).
fn nose_load_about_the_axle(m: f64, l: f64, l_c: f64, h_c: f64, h_h: f64, a_t: f64) -> f64 {
    let g = 9.806_65;
    let f_h = -m * a_t;
    (m * g * (l - l_c) - m * a_t * h_c - f_h * h_h) / l
}

#[test]
fn with_own_loads_the_tyre_is_at_the_axle_load_and_the_hitch_carries_the_rest() {
    let p = Parameters::default();
    let own = started(
        &PITCHED,
        &[(IntegerVar::tyre_input, 1), (IntegerVar::own_loads, 1)],
    );
    // At the start: the nose load by the other moment balance, with the centre of gravity's acceleration along
    // the heading, a_J·e_t + l_C Ω².
    let (psi, omega) = (0.2_f64, 1.5);
    let a_t = -2.0 * psi.cos() + 0.5 * psi.sin() + 0.04 * omega * omega;
    let want = nose_load_about_the_axle(p.m, p.l, 0.04, 0.3, 0.1, a_t);
    let got = reals(&own, &[RealVar::F_hz])[0];
    assert!(
        (got - want).abs() < 1e-12 * want.abs(),
        "{got} against {want}"
    );
    // Over a run the tyre is at the axle load held over each step, as an FMU whose F_z is set to it at each
    // communication point: the same steps to rounding.
    let given = started(&PITCHED, &[(IntegerVar::tyre_input, 1)]);
    let h = 0.01;
    let mut loads = Vec::new();
    for k in 0..100 {
        let t = f64::from(k) * h;
        let axle = p.m * 9.806_65 - reals(&own, &[RealVar::F_hz])[0];
        loads.push(axle);
        assert_eq!(given.set_real(&[RealVar::F_z.vr()], &[axle]), OK);
        assert_eq!(own.do_step(t, h), OK, "{:?}", own.log());
        assert_eq!(given.do_step(t, h), OK, "{:?}", given.log());
        let (a, b) = (reals(&own, &WATCHED), reals(&given, &WATCHED));
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                "step {k}: {a:?} against {b:?}"
            );
        }
    }
    // The load moved with the swing (the caster's l_C Ω² and its heading), and the input F_z was not read.
    let (lo, hi) = loads
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    assert!(hi - lo > 1e-3 * hi, "{lo} .. {hi}");
    let before = reals(&own, &[RealVar::F, RealVar::der_Omega]);
    assert_eq!(own.set_real(&[RealVar::F_z.vr()], &[1.0]), OK);
    assert_eq!(reals(&own, &[RealVar::F, RealVar::der_Omega]), before);
}

#[test]
fn own_loads_off_give_no_hitch_load_and_on_are_refused_where_the_load_cannot_follow() {
    let off = started(&PITCHED, &[(IntegerVar::tyre_input, 1)]);
    assert_eq!(reals(&off, &[RealVar::F_hz])[0], 0.0);
    let inst = Inst::new(false);
    assert_ne!(inst.set_integer(&[IntegerVar::own_loads.vr()], &[2]), OK);
    assert!(
        inst.log().join("\n").contains("own_loads = 2 refused"),
        "{:?}",
        inst.log()
    );
    // The memory tyre follows the input F_z only; Model Exchange would need the load's derivatives in the state.
    for (kind, tyre, needle) in [
        (fmi2Type_fmi2CoSimulation, 2, "refused with tyre_input = 2"),
        (fmi2Type_fmi2ModelExchange, 1, "refused in Model Exchange"),
    ] {
        let inst = Inst::of(support::fmi2::raw::caster(), kind, false);
        for (v, x) in [(IntegerVar::tyre_input, tyre), (IntegerVar::own_loads, 1)] {
            assert_eq!(inst.set_integer(&[v.vr()], &[x]), OK);
        }
        assert_eq!(inst.setup(None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_ne!(inst.exit_init(), OK);
        assert!(inst.log().join("\n").contains(needle), "{:?}", inst.log());
    }
    let inst = Inst::new(false);
    assert_ne!(inst.set_real(&[RealVar::h_C.vr()], &[-0.1]), OK);
    assert!(
        inst.log().join("\n").contains("h_C = -0.1"),
        "{:?}",
        inst.log()
    );
}

#[test]
fn the_hitch_load_s_directional_derivatives_are_its_differences() {
    let inst = started(
        &PITCHED,
        &[(IntegerVar::tyre_input, 1), (IntegerVar::own_loads, 1)],
    );
    run(&inst, 0.0, 0.3, 0.01);
    for (known, h) in [(RealVar::a_x, 1e-4), (RealVar::a_y, 1e-4)] {
        let (status, got) = inst.directional(&[RealVar::F_hz.vr()], &[known.vr()], &[1.0]);
        assert_eq!(status, OK, "{:?}", inst.log());
        let x0 = reals(&inst, &[known])[0];
        let at = |x: f64| {
            assert_eq!(inst.set_real(&[known.vr()], &[x]), OK);
            reals(&inst, &[RealVar::F_hz])[0]
        };
        let want = (at(x0 + h) - at(x0 - h)) / (2.0 * h);
        at(x0);
        assert!(
            (got[0] - want).abs() < 1e-6 * want.abs(),
            "dF_hz/d{known:?}: {} against {want}",
            got[0]
        );
        assert!(want.abs() > 1e-3, "{known:?}");
    }
    // The other inputs, and the load input, move it not at all (ModelStructure: psi, Omega, a_x, a_y).
    let before = reals(&inst, &[RealVar::F_hz])[0];
    for known in [
        RealVar::V,
        RealVar::V_y,
        RealVar::theta,
        RealVar::theta_dot,
        RealVar::F_z,
    ] {
        let x0 = reals(&inst, &[known])[0];
        assert_eq!(inst.set_real(&[known.vr()], &[x0 * 1.01 + 0.01]), OK);
        assert_eq!(reals(&inst, &[RealVar::F_hz])[0], before, "{known:?}");
        assert_eq!(inst.set_real(&[known.vr()], &[x0]), OK);
    }
}

/// The stiff brush tyre of the load ramps (C_alpha twenty times Table 1's: q_crit 18 mm at 180 N, not 0.36 m, so
/// that the shimmy slides), started at ψ = 0.2 rad and V = 1 m/s.
const STIFF: [(RealVar, f64); 3] = [
    (RealVar::C_alpha, 20.0 * 180.3),
    (RealVar::psi, 0.2),
    (RealVar::V, 1.0),
];

/// Steps of `h` to `t_end` through the load `f_z(t)`, set at each communication point; with `rate`, its derivative
/// there too. The watched values at the end, and the crossings of |qL| = q_crit logged.
fn through_load(
    h: f64,
    t_end: f64,
    f_z: impl Fn(f64) -> f64,
    rate: Option<f64>,
) -> (Vec<f64>, usize) {
    let inst = Inst::new(true);
    assert_eq!(inst.set_integer(&[IntegerVar::tyre_input.vr()], &[1]), OK);
    let (vrs, values): (Vec<u32>, Vec<f64>) = STIFF.iter().map(|(v, x)| (v.vr(), *x)).unzip();
    assert_eq!(inst.set_real(&vrs, &values), OK);
    assert_eq!(inst.setup_with(Some(TOLERANCE), None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log());
    let n = (t_end / h).round() as usize;
    let mut crossings = 0;
    for k in 0..n {
        let t = k as f64 * h;
        assert_eq!(inst.set_real(&[RealVar::F_z.vr()], &[f_z(t)]), OK);
        if let Some(rate) = rate {
            assert_eq!(
                inst.set_input_derivatives(&[RealVar::F_z.vr()], &[rate]),
                OK
            );
        }
        assert_eq!(inst.do_step(t, h), OK, "{:?}", inst.log());
        crossings += inst.log().iter().filter(|m| m.contains("q_crit")).count();
    }
    (reals(&inst, &WATCHED), crossings)
}

#[test]
fn with_its_derivative_the_load_moves_the_tyre_inside_the_step_and_without_it_converges_there_at_order_1(
) {
    // Lightening from 180 N to 100 N over 4 s: q_crit shrinks with the load, and the shimmy slides more and more.
    let ramp = |t: f64| 180.0 - 20.0 * t;
    let (coarse, crossings) = through_load(0.5, 4.0, ramp, Some(-20.0));
    let (fine, _) = through_load(0.01, 4.0, ramp, Some(-20.0));
    assert!(crossings >= 10, "{crossings} crossings of |qL| = q_crit");
    // However the master cuts the ramp, the same run: the surfaces move inside the steps.
    let cut = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(cut < 1e-8, "{coarse:?} against {fine:?}");
    // Held over each step, the load converges to the ramp's run at order 1 in the step.
    let held: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&h| (through_load(h, 4.0, ramp, None).0[0] - coarse[0]).abs())
        .collect();
    for w in held.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((0.8..1.25).contains(&order), "order {order} from {held:?}");
    }
    assert!(held[2] > 1e3 * cut, "held {held:?}, cut {cut}");
}

#[test]
fn a_load_ramp_to_zero_lifts_the_wheel_when_it_crosses_the_threshold_not_at_a_communication_point()
{
    // 180 N at −180 N/s: below LIFT_FRACTION F_z0 = 0.18 N from 0.999 s on.
    let ramp = |t: f64| 180.0 - 180.0 * t;
    let (coarse, _) = through_load(0.4, 1.6, ramp, Some(-180.0));
    let (fine, _) = through_load(0.01, 1.6, ramp, Some(-180.0));
    let cut = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(cut < 3e-8, "{coarse:?} against {fine:?}");
    // Lifted: F = M = 0.
    assert_eq!((coarse[3], coarse[4]), (0.0, 0.0));
    // Held over the steps, the wheel lifts at the communication point after the threshold (1.2 s, not 0.999 s).
    let (held, _) = through_load(0.4, 1.6, ramp, None);
    assert!(
        (held[0] - coarse[0]).abs() > 1e3 * cut,
        "{held:?} against {coarse:?}"
    );
}

#[test]
fn the_output_derivatives_carry_the_load_s_and_a_saved_state_keeps_it_for_the_step() {
    let stepped = || {
        let inst = started(&STIFF, &[(IntegerVar::tyre_input, 1)]);
        run(&inst, 0.0, 1.0, 0.01);
        inst
    };
    let (ramped, held) = (stepped(), stepped());
    let rate = 500.0;
    assert_eq!(
        ramped.set_input_derivatives(&[RealVar::F_z.vr()], &[rate]),
        OK
    );
    // Over a short step the two runs part by the load's rate times its partials.
    let saved = ramped.serialize();
    let dt = 1e-5;
    // (M is 0 there: the tyre slides; F_y, the force on the carrier across its track, is F turned by psi.)
    for var in [RealVar::F, RealVar::F_y] {
        let (_, with) = ramped.output_derivative(var.vr());
        let (_, without) = held.output_derivative(var.vr());
        let derivative_part = with - without;
        let restored = stepped();
        assert_eq!(restored.restore(&saved), OK);
        assert_eq!(restored.do_step(1.0, dt), OK);
        let other = stepped();
        assert_eq!(other.do_step(1.0, dt), OK);
        let (a, b) = (reals(&restored, &[var])[0], reals(&other, &[var])[0]);
        let difference = (a - b) / dt;
        assert!(
            derivative_part.abs() > 1e-2,
            "{}: {derivative_part}",
            var.name()
        );
        assert!(
            (difference - derivative_part).abs() < 1e-3 * derivative_part.abs(),
            "{}: the runs part at {difference}, the derivatives say {derivative_part}",
            var.name()
        );
    }
}

#[test]
fn a_load_derivative_that_shrinks_the_domain_past_ql_discards_the_step_naming_it() {
    // Past a thousand nominal loads C, and σ with it, has fallen far past its peak (sin(2 arctan x) → 2/x): the domain
    // |qL| ≤ 100 σ closes in on qL inside the step.
    let inst = started(&STIFF, &[(IntegerVar::tyre_input, 1)]);
    run(&inst, 0.0, 0.5, 0.01);
    assert_eq!(
        inst.set_input_derivatives(&[RealVar::F_z.vr()], &[1e12]),
        OK
    );
    assert_eq!(inst.do_step(0.5, 0.01), fmi2Status_fmi2Discard);
    let log = inst.log().join("\n");
    assert!(
        log.contains("F_z ramping from 180 N at its derivative 1000000000000 N/s"),
        "{log}"
    );
    assert!(log.contains("left the model's domain"), "{log}");
}

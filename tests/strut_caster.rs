//! The bundled coupled system (the caster on its strut: two FMUs, `target/systems/strut_caster/`) in the
//! project's own master (`fmi-master`), against the monolithic Lagrangian model (`systems::strut_caster`):
//! - each scheme converges at its order;
//! - explicit coupling is stable exactly while the strut outweighs the caster's effective mass in the loop
//!   a_y → F_y (a closed form from the parameters), and solving the loop removes the limit;
//! - co-simulations on both sides of a Hopf boundary of the coupled linearisation grow and decay at its rate.

mod support;

use caster_wheel::params::Parameters;
use fmi_master::{Algorithm, Error, Options};
use support::system::{cosimulate, growth_rate, monolithic, shimmy_error, system};
use systems::strut_caster::StrutCaster;
use systems::PiecewiseSystem;

const T_END: f64 = 3.0;
const HELD: Options = Options {
    algorithm: Algorithm::Jacobi,
    extrapolate: false,
    solve_loops: false,
};

fn orders(options: Options, order: Option<&[&str]>) -> (Vec<f64>, Vec<f64>) {
    let system = system();
    let reference = monolithic(&system, &[T_END])[0];
    let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
        .iter()
        .map(|&h| {
            let run = cosimulate(&system, options, order, h, T_END).unwrap();
            shimmy_error(run.end(), &reference)
        })
        .collect();
    let orders = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    (errors, orders)
}

#[test]
fn each_scheme_of_the_own_master_converges_to_the_monolithic_model_at_its_order() {
    let extrapolated = Options {
        extrapolate: true,
        ..HELD
    };
    let gauss_seidel = Options {
        algorithm: Algorithm::GaussSeidel,
        ..HELD
    };
    let cases: [(&str, Options, Option<&[&str]>, f64); 5] = [
        ("Jacobi, held", HELD, None, 1.0),
        ("Jacobi, extrapolated", extrapolated, None, 2.0),
        (
            "Jacobi, extrapolated, loops solved",
            Options {
                solve_loops: true,
                ..extrapolated
            },
            None,
            2.0,
        ),
        ("Gauss-Seidel (caster first), held", gauss_seidel, None, 1.0),
        (
            "Gauss-Seidel (strut first), extrapolated",
            Options {
                extrapolate: true,
                ..gauss_seidel
            },
            Some(&["strut", "caster"]),
            2.0,
        ),
    ];
    for (name, options, order, expected) in cases {
        let (errors, measured) = orders(options, order);
        eprintln!("{name}: errors {errors:.3?}, orders {measured:.2?}");
        for o in measured {
            assert!(
                (o - expected).abs() < 0.15,
                "{name}: order {o} where {expected} is expected ({errors:?})"
            );
        }
    }
}

/// −∂F_y/∂a_y at psi = 0 from the parameters (docs/coupling.md): the mass the loop a_y → F_y → a_y passes round.
fn effective_mass() -> f64 {
    let p = Parameters::default();
    p.m - p.m * p.m * p.l_c * p.l_c / p.inertia()
}

fn run_with_strut_mass(m_s: f64, options: Options, h: f64) -> Result<f64, Error> {
    let mut s = system();
    s.set_initial("strut", "m_s", m_s).unwrap();
    let run = cosimulate(&s, options, None, h, 5.0)?;
    let reference = monolithic(&s, &[5.0])[0];
    Ok(shimmy_error(run.end(), &reference))
}

#[test]
fn explicit_coupling_needs_a_strut_heavier_than_the_caster_s_effective_mass_and_a_solved_loop_does_not(
) {
    let m_eff = effective_mass();
    // The delayed loop multiplies a_y by ∂F_y/∂a_y / m_s = −m_eff/m_s at every step.
    run_with_strut_mass(1.05 * m_eff, HELD, 1e-3).expect("a strut 5 % heavier survives");
    match run_with_strut_mass(0.95 * m_eff, HELD, 1e-3) {
        Err(Error::Discard { instance, .. }) => assert_eq!(instance, "caster"),
        other => panic!("a strut 5 % lighter must blow up, not {other:?}"),
    }
    // Solved at each communication point, the loop has no such limit, and the scheme converges at order 1.
    let solved = Options {
        solve_loops: true,
        ..HELD
    };
    for m_s in [0.95 * m_eff, 0.2 * m_eff] {
        let coarse = run_with_strut_mass(m_s, solved, 1e-3).unwrap();
        let fine = run_with_strut_mass(m_s, solved, 5e-4).unwrap();
        let order = (coarse / fine).log2();
        eprintln!(
            "loops solved, m_s = {m_s:.3}: errors {coarse:.3e}, {fine:.3e}, order {order:.2}"
        );
        assert!(
            (order - 1.0).abs() < 0.2,
            "m_s = {m_s}: {coarse} then {fine}"
        );
    }
}

#[test]
fn co_simulations_either_side_of_the_flexible_strut_s_upper_boundary_grow_and_decay_at_its_rate() {
    let system = system();
    let k_s = 2e4;
    let model = |speed| StrutCaster::with_stiffness(k_s, speed);
    let boundaries = model(1.0).boundaries(3.0, 600);
    let upper = boundaries.last().unwrap().speed;
    let rigid = caster_wheel::stability::hopf_speeds(&Parameters::default())[1];
    assert!(
        upper > rigid + 0.1,
        "the flexible strut moves the boundary up: {upper} vs {rigid}"
    );
    // Between the two boundaries the rigid strut would be stable and the flexible one is not.
    for speed in [0.5 * (rigid + upper), upper + 0.1] {
        let predicted = model(speed).leading_eigenvalue().re;
        let measured = growth_rate(&system, speed, k_s).unwrap();
        eprintln!("V = {speed:.3}: Re lambda {predicted:+.4}, measured {measured:+.4}");
        assert_eq!(measured > 0.0, predicted > 0.0, "V = {speed}");
        assert!(
            (measured - predicted).abs() < 0.2 * predicted.abs(),
            "V = {speed}: growth {measured} against Re lambda {predicted}"
        );
    }
}

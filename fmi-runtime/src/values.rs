//! What the standard says about a value before any model sees it, from the generated description: whether a value
//! reference names a variable of the type asked for, whether the variable may be set in the instance's state
//! (FMI 2.0 §2.2.7, the table of `fmi2SetXXX`; FMI 3.0 §2.4.7.1 is the same for the variables an FMU of this
//! runtime declares), whether a Real is finite, which variables take input derivatives and have output
//! derivatives. A model's `check_real` is then left with its own rules (a mass > 0).

use crate::description::{Description, Initial, ValueType, Variable};
use crate::{Causality, ModelState, Problem, Variability};

/// "value reference 7 names no Integer variable of this model: it belongs to the Real variable f2".
pub fn unknown_reference(description: &Description, vr: u32, type_name: &str) -> Problem {
    let others = description.variables.iter().filter(|v| v.vr == vr);
    let actually = match others.map(|v| (v.value_type, v.name)).next() {
        Some((value_type, name)) => {
            format!("it belongs to the {} variable {name}", value_type.name())
        }
        None => "no variable has it".to_owned(),
    };
    Problem::error(format!(
        "value reference {vr} names no {type_name} variable of this model: {actually}"
    ))
}

/// The variable of `value_type` with value reference `vr`, or the refusal that names what `vr` is.
pub fn lookup(
    description: &Description,
    vr: u32,
    value_type: ValueType,
) -> Result<&'static Variable, Problem> {
    description
        .variable(vr, value_type)
        .ok_or_else(|| unknown_reference(description, vr, value_type.name()))
}

/// Whether `vr` names an Integer variable and no Real: one no directional derivative is taken with respect to.
pub fn is_discrete(description: &Description, vr: u32) -> bool {
    description.variable(vr, ValueType::Real).is_none()
        && description
            .variables
            .iter()
            .any(|v| v.vr == vr && v.value_type != ValueType::Real)
}

/// Whether `value` may be set to the variable `vr` of `value_type` in `state`: inputs at any time, fixed
/// parameters and initial="exact" (or "approx") variables before ExitInitializationMode, tunable parameters at
/// any time, nothing the FMU computes; a Real only finite. `value` is for the message.
pub fn check_settable(
    description: &Description,
    vr: u32,
    value_type: ValueType,
    value: &dyn std::fmt::Display,
    finite: bool,
    state: ModelState,
) -> Result<&'static Variable, Problem> {
    let var = lookup(description, vr, value_type)?;
    let name = var.name;
    let before_init = matches!(
        state,
        ModelState::Instantiated | ModelState::InitializationMode
    );
    let initial_value = matches!(var.initial, Some(Initial::Exact | Initial::Approx));
    match var.causality {
        Causality::Input => {}
        Causality::Parameter if var.variability == Variability::Tunable => {}
        Causality::Parameter if !before_init => {
            return Err(Problem::error(format!(
                "{name} = {value} refused: {name} is a fixed parameter, settable only before \
                 ExitInitializationMode (the instance is in state {state})"
            )))
        }
        Causality::Parameter => {}
        Causality::Output | Causality::Local if initial_value && !before_init => {
            return Err(Problem::error(format!(
                "{name} = {value} refused: {name} is a state with initial=\"exact\", settable only before \
                 ExitInitializationMode (the instance is in state {state})"
            )))
        }
        Causality::Output | Causality::Local if initial_value => {}
        Causality::Output | Causality::Local | Causality::CalculatedParameter => {
            return Err(Problem::error(format!(
                "{name} = {value} refused: {name} is computed by the FMU and cannot be set"
            )))
        }
    }
    if !finite {
        return Err(Problem::error(format!(
            "{name} = {value} refused: it must be finite"
        )));
    }
    Ok(var)
}

/// Whether `vr` takes an input derivative: a Real input, and the derivative finite.
pub fn check_input_derivative(
    description: &Description,
    vr: u32,
    value: f64,
) -> Result<&'static Variable, Problem> {
    let var = lookup(description, vr, ValueType::Real)?;
    if var.causality != Causality::Input {
        return Err(Problem::error(format!(
            "d{}/dt refused: {} is not an input, and only inputs take input derivatives",
            var.name, var.name
        )));
    }
    if !value.is_finite() {
        return Err(Problem::error(format!(
            "d{}/dt = {value} refused: it must be finite",
            var.name
        )));
    }
    Ok(var)
}

/// Whether `vr` has an output derivative: a Real output.
pub fn check_output(description: &Description, vr: u32) -> Result<&'static Variable, Problem> {
    let var = lookup(description, vr, ValueType::Real)?;
    if var.causality != Causality::Output {
        return Err(Problem::error(format!(
            "{} is not an output: it has no output derivative",
            var.name
        )));
    }
    Ok(var)
}

/// Whether a directional derivative may be asked with these `unknowns` and `knowns` in `state` (FMI 2.0 §2.1.9,
/// FMI 3.0 §2.2.11): every reference a Real variable; each unknown an output or a calculated parameter, each known
/// an input, or in Initialization Mode a variable with initial="exact" when the model offers partials with
/// respect to its parameters (`parameter_partials`). In an FMU with continuous states the states and their
/// derivatives are knowns and unknowns too: the description does not say which variables they are, so there the
/// model checks the references itself (the caster does, naming what it differentiates).
pub fn check_directional(
    description: &Description,
    state: ModelState,
    parameter_partials: bool,
    unknowns: &[u32],
    knowns: &[u32],
) -> Result<(), Problem> {
    if description.states > 0 {
        return Ok(());
    }
    let initializing = state == ModelState::InitializationMode;
    for &vr in knowns {
        let var = lookup(description, vr, ValueType::Real)?;
        let exact = var.initial == Some(Initial::Exact);
        let legal =
            var.causality == Causality::Input || (initializing && parameter_partials && exact);
        if !legal {
            let also = if parameter_partials {
                ", and in Initialization Mode the variables with initial=\"exact\""
            } else {
                " (this FMU offers no partials with respect to its parameters)"
            };
            return Err(Problem::error(format!(
                "{} refused as a known of a directional derivative: the knowns are the inputs{also}",
                var.name
            )));
        }
    }
    for &vr in unknowns {
        let var = lookup(description, vr, ValueType::Real)?;
        let legal = matches!(
            var.causality,
            Causality::Output | Causality::CalculatedParameter
        );
        if !legal {
            return Err(Problem::error(format!(
                "{} refused as an unknown of a directional derivative: the unknowns are the outputs and the \
                 calculated parameters",
                var.name
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::Variable;

    const fn var(
        name: &'static str,
        vr: u32,
        value_type: ValueType,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
    ) -> Variable {
        Variable {
            name,
            vr,
            value_type,
            causality,
            variability,
            initial,
        }
    }

    const VARIABLES: [Variable; 7] = [
        var(
            "m",
            0,
            ValueType::Real,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
        ),
        var(
            "u",
            1,
            ValueType::Real,
            Causality::Input,
            Variability::Continuous,
            None,
        ),
        var(
            "x",
            2,
            ValueType::Real,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Exact),
        ),
        var(
            "y",
            3,
            ValueType::Real,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
        ),
        var(
            "n",
            3,
            ValueType::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
        ),
        var(
            "k",
            4,
            ValueType::Real,
            Causality::Parameter,
            Variability::Tunable,
            Some(Initial::Exact),
        ),
        var(
            "mode",
            5,
            ValueType::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
        ),
    ];

    const DESCRIPTION: Description = Description {
        guid: "",
        model_identifier: "m",
        model_exchange: false,
        states: 0,
        event_indicators: 0,
        last_value_reference: 5,
        max_input_derivative_order: 1,
        max_output_derivative_order: 1,
        default_start_time: 0.0,
        default_tolerance: 1e-9,
        fmi3: None,
        variables: &VARIABLES,
    };

    fn settable(
        vr: u32,
        value_type: ValueType,
        value: f64,
        state: ModelState,
    ) -> Result<&'static str, String> {
        check_settable(
            &DESCRIPTION,
            vr,
            value_type,
            &value,
            value.is_finite(),
            state,
        )
        .map(|v| v.name)
        .map_err(|p| p.message)
    }

    #[test]
    fn only_a_reference_that_names_an_integer_and_no_real_is_discrete() {
        assert!(is_discrete(&DESCRIPTION, 5));
        // n shares its reference with the Real y: the Real is meant; 9 names nothing.
        assert!(!is_discrete(&DESCRIPTION, 3));
        assert!(!is_discrete(&DESCRIPTION, 4));
        assert!(!is_discrete(&DESCRIPTION, 9));
    }

    /// The table of `fmi2SetReal` in FMI 2.0 §2.2.7 for the combinations the codegen admits.
    #[test]
    fn what_may_be_set_follows_causality_variability_initial_and_state() {
        use ModelState::*;
        for state in [Instantiated, InitializationMode] {
            for vr in [0, 1, 2, 4] {
                assert!(
                    settable(vr, ValueType::Real, 1.0, state).is_ok(),
                    "{vr} in {state}"
                );
            }
        }
        for state in [StepComplete, EventMode, ContinuousTimeMode] {
            assert_eq!(settable(1, ValueType::Real, 1.0, state), Ok("u"));
            assert_eq!(settable(4, ValueType::Real, 1.0, state), Ok("k"));
            let fixed = settable(0, ValueType::Real, 1.0, state).unwrap_err();
            assert!(
                fixed.starts_with("m = 1 refused: m is a fixed parameter"),
                "{fixed}"
            );
            let exact = settable(2, ValueType::Real, 1.0, state).unwrap_err();
            assert!(
                exact.contains("x is a state with initial=\"exact\""),
                "{exact}"
            );
            assert!(settable(3, ValueType::Integer, 1.0, state).is_err());
        }
        let computed = settable(3, ValueType::Real, 1.0, Instantiated).unwrap_err();
        assert_eq!(
            computed,
            "y = 1 refused: y is computed by the FMU and cannot be set"
        );
        let nan = settable(1, ValueType::Real, f64::NAN, StepComplete).unwrap_err();
        assert_eq!(nan, "u = NaN refused: it must be finite");
        assert_eq!(settable(3, ValueType::Integer, 2.0, Instantiated), Ok("n"));
    }

    #[test]
    fn an_unknown_reference_says_what_the_reference_is() {
        let message = |vr, t| unknown_reference(&DESCRIPTION, vr, t).message;
        assert_eq!(
            message(3, "Boolean"),
            "value reference 3 names no Boolean variable of this model: it belongs to the Real variable y"
        );
        assert_eq!(
            message(9, "Real"),
            "value reference 9 names no Real variable of this model: no variable has it"
        );
        assert_eq!(
            DESCRIPTION.variable(3, ValueType::Integer).map(|v| v.name),
            Some("n")
        );
        assert_eq!(DESCRIPTION.variable(5, ValueType::Real), None);
    }

    #[test]
    fn input_derivatives_go_to_inputs_and_output_derivatives_come_from_outputs() {
        assert_eq!(
            check_input_derivative(&DESCRIPTION, 1, 2.0)
                .ok()
                .map(|v| v.name),
            Some("u")
        );
        assert!(check_input_derivative(&DESCRIPTION, 1, f64::INFINITY).is_err());
        assert!(check_input_derivative(&DESCRIPTION, 0, 2.0).is_err());
        assert_eq!(
            check_output(&DESCRIPTION, 3).ok().map(|v| v.name),
            Some("y")
        );
        assert!(check_output(&DESCRIPTION, 1).is_err());
    }

    #[test]
    fn directional_derivatives_are_of_outputs_with_respect_to_inputs_and_initializing_to_exact_variables(
    ) {
        use ModelState::*;
        let check = |state, partials, unknowns: &[u32], knowns: &[u32]| {
            check_directional(&DESCRIPTION, state, partials, unknowns, knowns)
                .map_err(|p| p.message)
        };
        assert_eq!(check(StepComplete, false, &[2, 3], &[1]), Ok(()));
        let parameter = check(StepComplete, true, &[3], &[0]).unwrap_err();
        assert!(parameter.starts_with("m refused as a known"), "{parameter}");
        // Initializing, the exact variables are knowns if the model offers their partials.
        assert_eq!(check(InitializationMode, true, &[3], &[0, 2, 1]), Ok(()));
        let offered = check(InitializationMode, false, &[3], &[0]).unwrap_err();
        assert!(offered.contains("offers no partials"), "{offered}");
        // The calculated y is never a known, an input never an unknown, an Integer neither.
        assert!(check(InitializationMode, true, &[3], &[3]).is_err());
        let input = check(StepComplete, false, &[1], &[1]).unwrap_err();
        assert!(input.starts_with("u refused as an unknown"), "{input}");
        assert!(check(StepComplete, false, &[2], &[9]).is_err());
        // With continuous states the model decides.
        let with_states = Description {
            states: 1,
            ..DESCRIPTION
        };
        assert!(check_directional(&with_states, StepComplete, false, &[1], &[0]).is_ok());
    }
}

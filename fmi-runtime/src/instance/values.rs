//! Reading and setting variables: all-or-nothing setters checked by [`crate::values`] first, input and output
//! derivatives, directional derivatives.

use super::Instance;
use crate::description::ValueType;
use crate::model::{CoSimulation, Model};
use crate::problem::Problem;
use crate::values;

impl<M: Model> Instance<M> {
    /// `fmi2GetReal`. One pass: on an unknown reference the call fails and the values are unspecified.
    #[inline]
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Problem> {
        self.model.get_reals(vrs, values, self.state)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<(), Problem> {
        for (value, &vr) in values.iter_mut().zip(vrs) {
            *value = self.model.get_integer(vr, self.state)?;
        }
        Ok(())
    }

    /// `fmi2SetReal`: all or nothing. Every value is checked before any is applied, so a refused call leaves the
    /// instance exactly as it was.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Problem> {
        for (&vr, &value) in vrs.iter().zip(values) {
            values::check_settable(
                &M::DESCRIPTION,
                vr,
                ValueType::Real,
                &value,
                value.is_finite(),
                self.state,
            )?;
            self.model.check_real(vr, value, self.state)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_real(vr, value);
        }
        Ok(())
    }

    /// `fmi2SetInteger`: all or nothing.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Problem> {
        for (&vr, &value) in vrs.iter().zip(values) {
            values::check_settable(
                &M::DESCRIPTION,
                vr,
                ValueType::Integer,
                &value,
                true,
                self.state,
            )?;
            self.model.check_integer(vr, value, self.state)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        Ok(())
    }

    /// `fmi2SetRealInputDerivatives`: all or nothing, orders up to [`Description::max_input_derivative_order`](crate::Description::max_input_derivative_order).
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), Problem>
    where
        M: CoSimulation,
    {
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            if !(1..=M::DESCRIPTION.max_input_derivative_order).contains(&order) {
                return Err(Problem::error(format!(
                    "order = {order} for value reference {vr} refused: input derivatives of order 1 to {} are \
                     supported",
                    M::DESCRIPTION.max_input_derivative_order
                )));
            }
            values::check_input_derivative(&M::DESCRIPTION, vr, value)?;
            self.model.check_input_derivative(vr, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_input_derivative(vr, value);
        }
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives`, orders up to [`Description::max_output_derivative_order`](crate::Description::max_output_derivative_order).
    pub fn get_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<(), Problem>
    where
        M: CoSimulation,
    {
        for ((value, &vr), &order) in values.iter_mut().zip(vrs).zip(orders) {
            if !(1..=M::DESCRIPTION.max_output_derivative_order).contains(&order) {
                return Err(Problem::error(format!(
                    "order = {order} for value reference {vr} refused: output derivatives of order 1 to {} are \
                     provided",
                    M::DESCRIPTION.max_output_derivative_order
                )));
            }
            values::check_output(&M::DESCRIPTION, vr)?;
            *value = self.model.output_derivative(vr)?;
        }
        Ok(())
    }

    /// `fmi2GetBoolean`, `fmi2SetBoolean`, `fmi2GetString`, `fmi2SetString`: the runtime's models have no such
    /// variables.
    pub fn no_variables_of_type(&self, type_name: &str, vrs: &[u32]) -> Result<(), Problem> {
        match vrs.first() {
            Some(&vr) => Err(M::unknown_reference(vr, type_name)),
            None => Ok(()),
        }
    }

    /// `fmi2GetDirectionalDerivative` (and FMI 3.0's). Lenient where an importer asks for partials with respect
    /// to a discrete variable (OMSimulator, with respect to the Integer parameters an initial unknown's
    /// dependencies list): a Real unknown has none, so such knowns are left out, with their seeds (the standard's
    /// knowns are Reals, FMI 2.0 §2.1.9).
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), Problem> {
        let discrete = |vr: &u32| crate::values::is_discrete(&M::DESCRIPTION, *vr);
        if knowns.iter().any(discrete) {
            let (knowns, seeds): (Vec<u32>, Vec<f64>) = knowns
                .iter()
                .zip(dv_known)
                .filter(|(vr, _)| !discrete(vr))
                .unzip();
            return self.directional_derivative(unknowns, &knowns, &seeds, dv_unknown);
        }
        crate::values::check_directional(
            &M::DESCRIPTION,
            self.state,
            M::PARAMETER_PARTIALS,
            unknowns,
            knowns,
        )?;
        self.model
            .directional_derivative(self.state, unknowns, knowns, dv_known, dv_unknown)
    }
}

//! The FMU's variables: the Rust side generated from modelDescription.xml by `build.rs` (through the runtime's
//! codegen), and the one place that maps each of them to the model. The matches below are exhaustive on purpose: a variable added to the XML that
//! the model does not know is a compile error here.

use crate::dynamics::{Carrier, Dynamics, State, OMEGA, PSI, QL};
use crate::memory_simulation::forces;
use crate::params::{Parameters, Settings, TyreInput};
use crate::shimmy::Shimmy;
use crate::tyre::Region;

pub use fmi_runtime::{Causality, Variability};

include!(concat!(env!("OUT_DIR"), "/variables.rs"));

/// The field of the Real parameter `which`: one arm per parameter of the XML, so that a parameter renamed,
/// added or removed there fails to compile here.
pub fn parameter_mut(settings: &mut Settings, which: Parameter) -> &mut f64 {
    let params = &mut settings.params;
    match which {
        Parameter::m => &mut params.m,
        Parameter::J_C => &mut params.j_c,
        Parameter::k_t => &mut params.k_t,
        Parameter::d_t => &mut params.d_t,
        Parameter::a => &mut params.a,
        Parameter::sigma => &mut params.sigma,
        Parameter::f1 => &mut params.f1,
        Parameter::f2 => &mut params.f2,
        Parameter::f3 => &mut params.f3,
        Parameter::m1 => &mut params.m1,
        Parameter::m2 => &mut params.m2,
        Parameter::m3 => &mut params.m3,
        Parameter::m4 => &mut params.m4,
        Parameter::l => &mut params.l,
        Parameter::l_C => &mut params.l_c,
        Parameter::C_alpha => &mut settings.c_alpha,
        Parameter::F_slide => &mut settings.f_slide,
        Parameter::F_z0 => &mut settings.f_z0,
        Parameter::p_Ky2 => &mut settings.peak_load_ratio,
        Parameter::h_C => &mut settings.pitch.h_c,
        Parameter::h_H => &mut settings.pitch.h_h,
        Parameter::g => &mut settings.pitch.gravity,
    }
}

/// The value of the Real parameter `which`.
pub fn parameter(settings: &Settings, which: Parameter) -> f64 {
    let mut copy = *settings;
    *parameter_mut(&mut copy, which)
}

/// Everything a variable's value is read from: parameters, the input, the state and its tyre region.
#[derive(Clone, Copy, Debug)]
pub struct ValueSource<'a> {
    /// The parameters as set (possibly not yet validated, before initialization ends).
    pub settings: &'a Settings,
    /// The model's parameters they give ([`Settings::resolved`]).
    pub params: Parameters,
    /// The carrier's motion (the inputs).
    pub carrier: Carrier,
    /// State (ψ, Ω, q_L).
    pub state: &'a State,
    /// Tyre region the outputs are computed with.
    pub region: Region,
    /// The shimmy monitors (nothing yet before initialization).
    pub shimmy: &'a Shimmy,
    /// The experiment's start time, which the monitors' times show before they are defined.
    pub start: f64,
    /// With the memory tyre (`tyre_input` = 2), its patch's loads at this state, and the straight line's critical
    /// speeds with it.
    pub memory: Option<MemoryContact<'a>>,
    /// The vertical load input F_z, N.
    pub load: f64,
    /// Whether the wheel is lifted at that load (its tyre passes nothing).
    pub lifted: bool,
}

/// What the memory tyre's outputs are read from: its patch's loads at the state, and its critical speeds.
#[derive(Clone, Copy, Debug)]
pub struct MemoryContact<'a> {
    pub loads: tyre::memory::PatchLoads,
    /// The run, which computes the critical speeds once; before one, each read computes them.
    pub run: Option<&'a crate::memory_simulation::MemorySimulation>,
}

impl MemoryContact<'_> {
    /// Before initialization: the undeformed patch.
    pub fn undeformed() -> MemoryContact<'static> {
        MemoryContact {
            loads: tyre::memory::PatchLoads {
                force: 0.0,
                torque: 0.0,
                sliding_fraction: 0.0,
            },
            run: None,
        }
    }
}

impl ValueSource<'_> {
    /// The model at this source: its parameters, lifted or not.
    pub fn dynamics(&self) -> Dynamics {
        Dynamics::new(self.params).with_lifted(self.lifted)
    }

    /// The value of a Real variable.
    pub fn real(&self, var: RealVar) -> f64 {
        let p = &self.params;
        let tyre = || match &self.memory {
            Some(m) => forces(&m.loads),
            None => self.dynamics().tyre_forces(self.region, self.state[QL]),
        };
        match var {
            RealVar::m
            | RealVar::J_C
            | RealVar::k_t
            | RealVar::d_t
            | RealVar::a
            | RealVar::sigma
            | RealVar::f1
            | RealVar::f2
            | RealVar::f3
            | RealVar::m1
            | RealVar::m2
            | RealVar::m3
            | RealVar::m4
            | RealVar::l
            | RealVar::l_C
            | RealVar::C_alpha
            | RealVar::F_slide
            | RealVar::F_z0
            | RealVar::p_Ky2
            | RealVar::h_C
            | RealVar::h_H
            | RealVar::g => parameter(
                self.settings,
                var.parameter().expect("one of the parameters"),
            ),
            RealVar::F_z => self.load,
            RealVar::V => self.carrier.v,
            RealVar::V_y => self.carrier.v_y,
            RealVar::a_x => self.carrier.a_x,
            RealVar::a_y => self.carrier.a_y,
            RealVar::theta => self.carrier.theta,
            RealVar::theta_dot => self.carrier.theta_dot,
            RealVar::F_x => self.loads().f_x,
            RealVar::F_y => self.loads().f_y,
            RealVar::T_z => self.loads().t_z,
            RealVar::psi_rel => self.state[PSI] - self.carrier.theta,
            RealVar::psi => self.state[PSI],
            RealVar::Omega => self.state[OMEGA],
            RealVar::qL => self.state[QL],
            RealVar::F => tyre().force,
            RealVar::M => tyre().torque,
            RealVar::alpha => match self.memory {
                // The contact centre's slip: its lateral speed w + l Omega over its rolling speed.
                Some(_) => {
                    let (sin, cos) = self.state[PSI].sin_cos();
                    let c = &self.carrier;
                    let w = c.v * sin - c.v_y * cos + p.l * self.state[OMEGA];
                    (w / (c.v * cos + c.v_y * sin)).atan()
                }
                None => (self.state[QL] / p.sigma).atan(),
            },
            RealVar::sliding_fraction => match &self.memory {
                Some(m) => m.loads.sliding_fraction,
                None if self.lifted => 0.0,
                None => (self.state[QL].abs() / p.q_crit()).min(1.0),
            },
            // The calculated parameters are those at the nominal load: fixed, as the load input is not.
            RealVar::q_crit => self.settings.resolved().q_crit(),
            // The brush model's F(q_crit) is its sliding force exactly; the polynomial would give it rounded.
            RealVar::muFz => match self.settings.tyre_input {
                TyreInput::Coefficients => p.mu_fz(),
                TyreInput::Brush | TyreInput::Memory => self.settings.f_slide,
            },
            RealVar::V_hopf_lower => self.critical_speeds().0,
            RealVar::V_hopf_upper => self.critical_speeds().1,
            // Not defined yet: 0, with the start time for the times. Importers drop or refuse NaN (OMSimulator
            // drops every result row with one), so a value not defined yet is finite and told apart otherwise: an
            // extremum lies after the start time, and shimmy_periods counts the periods (docs/model.md).
            RealVar::psi_max => self.shimmy.max.map_or(0.0, |(_, psi)| psi),
            RealVar::t_psi_max => self.shimmy.max.map_or(self.start, |(t, _)| t),
            RealVar::psi_min => self.shimmy.min.map_or(0.0, |(_, psi)| psi),
            RealVar::t_psi_min => self.shimmy.min.map_or(self.start, |(t, _)| t),
            RealVar::shimmy_amplitude => self.shimmy.amplitude.unwrap_or(0.0),
            RealVar::shimmy_period => self.shimmy.period.unwrap_or(0.0),
            RealVar::shimmy_growth => self.shimmy.growth.unwrap_or(0.0),
            RealVar::loads_a_x => self.carrier.a_x,
            RealVar::loads_a_y => self.carrier.a_y,
            RealVar::dFx_da_x | RealVar::dFx_da_y | RealVar::dFy_da_x | RealVar::dFy_da_y => {
                let (i, j) = effective_mass_entry(var).expect("an effective-mass entry");
                self.dynamics().acceleration_partials(self.state[PSI]).0[i][j]
            }
            RealVar::F_hz => match self.settings.pitch.on {
                true => self.own_loads().hitch,
                false => 0.0,
            },
            RealVar::der_psi | RealVar::der_Omega | RealVar::der_qL => {
                let index = derivative_index(var).expect("a derivative variable");
                self.rhs()[index]
            }
        }
    }

    /// The value of `var` at the state `x` and the inputs `carrier`, the memory tyre's patch loads being `loads`
    /// there (its derivatives by differences, which move the state and the inputs and recompute the patch's).
    pub fn real_at(
        &self,
        var: RealVar,
        x: &State,
        carrier: Carrier,
        loads: tyre::memory::PatchLoads,
    ) -> f64 {
        let memory = self.memory.map(|m| MemoryContact { loads, ..m });
        ValueSource {
            state: x,
            carrier,
            memory,
            ..*self
        }
        .real(var)
    }

    /// dx/dt at the state.
    pub fn rhs(&self) -> State {
        let d = self.dynamics();
        match &self.memory {
            Some(m) => d.rhs_with_forces(&self.carrier, self.state, &forces(&m.loads)),
            None => d.rhs_carried(self.region, &self.carrier, self.state),
        }
    }

    /// The straight line's critical speeds (`V_hopf_lower`, `V_hopf_upper`) with the tyre in use.
    fn critical_speeds(&self) -> (f64, f64) {
        match &self.memory {
            Some(MemoryContact { run: Some(run), .. }) => run.critical_speeds(),
            // Before the run: at the load it will start with, as its run's are at its start load.
            Some(MemoryContact { run: None, .. }) => {
                let at = self.settings.at_load(&self.settings.load_law(), self.load);
                let tyre = crate::memory_stability::MemoryTyre {
                    cornering_stiffness: at.c_alpha,
                    a: at.params.a,
                };
                crate::memory_stability::critical_speeds(&at.resolved(), &tyre)
            }
            None => crate::stability::critical_speeds(&self.settings.resolved()),
        }
    }

    /// The caster's own axle and hitch loads at this state and carrier ([`crate::pitch::Pitch::loads`]).
    pub fn own_loads(&self) -> crate::pitch::OwnLoads {
        self.settings
            .pitch
            .loads(&self.params, &self.carrier, self.state)
    }

    /// The loads on the carrier at the king pin.
    pub fn loads(&self) -> crate::dynamics::Loads {
        let d = self.dynamics();
        match &self.memory {
            Some(m) => {
                let omega_dot = self.rhs()[OMEGA];
                d.loads_with_force(&self.carrier, self.state, m.loads.force, omega_dot)
            }
            None => d.loads(self.region, &self.carrier, self.state),
        }
    }

    /// The `regime` of the memory tyre: the sign of F, 2 where the whole patch slides (as the other tyres' 2 is
    /// full sliding), 1 otherwise.
    fn memory_regime(loads: &tyre::memory::PatchLoads) -> i32 {
        let level = if loads.sliding_fraction >= 1.0 - 1e-12 {
            2
        } else {
            1
        };
        if loads.force < 0.0 {
            -level
        } else {
            level
        }
    }

    /// The value of an Integer variable.
    pub fn integer(&self, var: IntegerVar) -> i32 {
        match var {
            IntegerVar::regime => match &self.memory {
                Some(m) => Self::memory_regime(&m.loads),
                None => self.region.code(),
            },
            IntegerVar::shimmy_periods => i32::try_from(self.shimmy.periods).unwrap_or(i32::MAX),
            IntegerVar::tyre_input => self.settings.tyre_input as i32,
            IntegerVar::patch_cells => i32::try_from(self.settings.patch_cells).unwrap_or(i32::MAX),
            IntegerVar::own_loads => i32::from(self.settings.pitch.on),
        }
    }
}

/// The state component a Real variable is, if it is one.
pub fn state_index(var: RealVar) -> Option<usize> {
    match var {
        RealVar::psi => Some(PSI),
        RealVar::Omega => Some(OMEGA),
        RealVar::qL => Some(QL),
        _ => None,
    }
}

/// The (row, column) of ∂(F_x, F_y)/∂(a_x, a_y) a Real variable is, if it is one.
pub fn effective_mass_entry(var: RealVar) -> Option<(usize, usize)> {
    match var {
        RealVar::dFx_da_x => Some((0, 0)),
        RealVar::dFx_da_y => Some((0, 1)),
        RealVar::dFy_da_x => Some((1, 0)),
        RealVar::dFy_da_y => Some((1, 1)),
        _ => None,
    }
}

/// The state component whose time derivative a Real variable is, if it is one.
pub fn derivative_index(var: RealVar) -> Option<usize> {
    match var {
        RealVar::der_psi => Some(PSI),
        RealVar::der_Omega => Some(OMEGA),
        RealVar::der_qL => Some(QL),
        _ => None,
    }
}

/// The start state (ψ, Ω, q_L) of modelDescription.xml.
pub fn start_state() -> State {
    let s = |v: RealVar| v.start().unwrap_or(0.0);
    State::new(s(RealVar::psi), s(RealVar::Omega), s(RealVar::qL))
}

/// The start towing speed of modelDescription.xml.
pub fn start_speed() -> f64 {
    RealVar::V.start().unwrap_or(0.0)
}

/// The start values of the carrier inputs of modelDescription.xml.
pub fn start_carrier() -> Carrier {
    Carrier::from_array(CARRIER_INPUTS.map(|v| v.start().unwrap_or(0.0)))
}

/// The vertical load's start value (modelDescription.xml's).
pub fn start_load() -> f64 {
    RealVar::F_z
        .start()
        .unwrap_or(crate::params::DEFAULT_NOMINAL_LOAD)
}

/// The carrier inputs, in the order of [`Carrier::as_array`].
pub const CARRIER_INPUTS: [RealVar; 6] = [
    RealVar::V,
    RealVar::V_y,
    RealVar::a_x,
    RealVar::a_y,
    RealVar::theta,
    RealVar::theta_dot,
];

/// The position of an input among [`CARRIER_INPUTS`], if it is one.
pub fn input_index(var: RealVar) -> Option<usize> {
    CARRIER_INPUTS.iter().position(|v| *v == var)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_round_trip() {
        let mut seen = std::collections::BTreeSet::new();
        for v in RealVar::ALL {
            assert_eq!(RealVar::from_vr(v.vr()), Some(v));
            assert!(seen.insert(v.vr()));
        }
        for v in IntegerVar::ALL {
            assert_eq!(IntegerVar::from_vr(v.vr()), Some(v));
            assert!(seen.insert(v.vr()), "{v:?} shares a value reference");
            assert_eq!(RealVar::from_vr(v.vr()), None);
        }
    }

    #[test]
    fn parameters_read_back_what_was_set() {
        let mut s = Settings::default();
        for (i, v) in RealVar::ALL
            .into_iter()
            .filter(|v| v.causality() == Causality::Parameter)
            .enumerate()
        {
            *parameter_mut(&mut s, v.parameter().unwrap()) = 1.0 + i as f64;
            let src = ValueSource {
                settings: &s,
                params: s.resolved(),
                carrier: Carrier::default(),
                state: &State::zeros(),
                region: Region::AdhesionPos,
                shimmy: &Shimmy::NONE,
                start: 0.0,
                memory: None,
                load: start_load(),
                lifted: false,
            };
            assert_eq!(src.real(v), 1.0 + i as f64, "{v:?}");
        }
    }

    #[test]
    fn start_values_come_from_the_xml() {
        assert_eq!(start_state(), State::new(0.01, 0.0, 0.0));
        assert_eq!(start_speed(), 1.0);
        assert_eq!(MODEL_IDENTIFIER, "CasterWheel");
        assert!(MODEL_DESCRIPTION.contains(GUID));
    }

    #[test]
    fn the_xml_declares_table_1_as_the_model_s_default_parameters() {
        // The model keeps its own Table 1 (it imports nothing of the FMI description); the two must agree.
        let p = Settings::default();
        let parameters: Vec<RealVar> = RealVar::ALL
            .into_iter()
            .filter(|v| v.causality() == Causality::Parameter)
            .collect();
        assert_eq!(
            parameters,
            Parameter::ALL.map(Parameter::var),
            "the XML's parameters"
        );
        for q in Parameter::ALL {
            assert_eq!(q.var().start(), Some(parameter(&p, q)), "{}", q.name());
            // The model's refusals name a parameter as the XML does.
            let refused = Settings::check_one(|s| *parameter_mut(s, q) = f64::NAN).unwrap_err();
            assert_eq!(refused.name(), q.name());
        }
        assert_eq!(
            IntegerVar::tyre_input.start(),
            Some(p.tyre_input as i32),
            "tyre_input"
        );
    }
}

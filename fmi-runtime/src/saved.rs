//! An FMU state in memory ([`Saved`]: everything of an instance but the importer's logger and resource directory)
//! and its bytes: the instance's part (interface, state, standard, options, experiment) and the model's
//! [`Persist`](crate::persist::Persist) body, inside the self-checking [`envelope`].

use crate::envelope;
use crate::model::{Experiment, Model};
use crate::state_machine::{FmuKind, ModelState};

/// What an FMU state holds: everything of an instance but the importer's logger and resource directory, and
/// what decides which states that instance could reach (its standard and Co-Simulation options).
#[derive(Clone, Debug)]
pub struct Saved<M> {
    pub(crate) kind: FmuKind,
    pub(crate) standard: Standard,
    pub(crate) options: EventOptions,
    pub(crate) state: ModelState,
    pub(crate) experiment: Experiment,
    pub(crate) model: M,
}

impl<M> Saved<M> {
    /// The interface of the instance it was taken from.
    pub fn kind(&self) -> FmuKind {
        self.kind
    }
}

/// The options of `fmi3InstantiateCoSimulation` that change which states a Co-Simulation instance reaches. FMI
/// 2.0 and Model Exchange instances have neither (both false).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EventOptions {
    /// `eventModeUsed`: the instance has an Event Mode, and a step may end with an event for it to handle.
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`: a step may end before its end.
    pub early_return_allowed: bool,
}

impl EventOptions {
    fn code(self) -> u8 {
        u8::from(self.event_mode_used) | (u8::from(self.early_return_allowed) << 1)
    }

    fn from_code(code: u8) -> EventOptions {
        EventOptions {
            event_mode_used: code & 1 != 0,
            early_return_allowed: code & 2 != 0,
        }
    }
}

/// The standard whose state machine an FMU state was taken under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0, whose Co-Simulation also has an Event Mode.
    Fmi3,
}

impl Standard {
    /// The number serialized FMU states store: the standard's major version.
    const fn code(self) -> u8 {
        match self {
            Standard::Fmi2 => 2,
            Standard::Fmi3 => 3,
        }
    }

    fn from_code(code: u8) -> Option<Standard> {
        [Standard::Fmi2, Standard::Fmi3]
            .into_iter()
            .find(|s| s.code() == code)
    }
}

impl std::fmt::Display for Standard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        })
    }
}

/// A state the runtime's state machines enter for this interface, standard and options: stepCanceled and fatal
/// never, each interface only its own modes, Co-Simulation's Event Mode only in FMI 3.0 with `eventModeUsed`.
fn reachable(kind: FmuKind, state: ModelState, standard: Standard, options: EventOptions) -> bool {
    use ModelState as S;
    let cs = kind == FmuKind::CoSimulation;
    match state {
        S::Instantiated | S::InitializationMode | S::Terminated | S::Error => true,
        S::StepComplete | S::StepFailed => cs,
        S::EventMode => !cs || (standard == Standard::Fmi3 && options.event_mode_used),
        S::ContinuousTimeMode => !cs,
        S::StepCanceled | S::Fatal => false,
    }
}

impl<M: Model> Saved<M> {
    /// The serialized form: the runtime's envelope around the interface, the state, the experiment and the model.
    pub fn encode(&self) -> Vec<u8> {
        let mut body = vec![
            u8::from(self.kind == FmuKind::CoSimulation),
            self.state.code(),
            self.standard.code(),
            self.options.code(),
        ];
        body.extend_from_slice(&self.experiment.start.to_le_bytes());
        match self.experiment.stop {
            Some(stop) => {
                body.push(1);
                body.extend_from_slice(&stop.to_le_bytes());
            }
            None => body.push(0),
        }
        body.extend_from_slice(&self.experiment.tolerance.to_le_bytes());
        self.model.save_state(&mut body);
        envelope::seal::<M>(&body)
    }

    /// Reads bytes written by [`Saved::encode`], refusing anything else with a message that says what is wrong.
    pub fn decode(bytes: &[u8]) -> Result<Saved<M>, String> {
        let body = envelope::open::<M>(bytes)?;
        let malformed = |what: &str| format!("the FMU state's body is malformed: {what}");
        let mut r = envelope::Cursor::new(body);
        let mut field = |what: &str| r.u8(what).map_err(|e| malformed(&e));
        let impossible =
            |what: &str, v: u8| malformed(&format!("{what} has the impossible value {v}"));
        let kind = match field("the interface")? {
            1 => FmuKind::CoSimulation,
            0 => FmuKind::ModelExchange,
            v => return Err(impossible("the interface", v)),
        };
        let code = field("the state-machine state")?;
        let state = ModelState::from_code(code)
            .ok_or_else(|| impossible("the state-machine state", code))?;
        let code = field("the standard")?;
        let standard = Standard::from_code(code).ok_or_else(|| impossible("the standard", code))?;
        let code = field("the Co-Simulation options")?;
        // Only an FMI 3.0 Co-Simulation instance has options; two flags.
        let has_options = standard == Standard::Fmi3 && kind == FmuKind::CoSimulation;
        if code > 3 || (code != 0 && !has_options) {
            return Err(impossible("the Co-Simulation options", code));
        }
        let options = EventOptions::from_code(code);
        let inconsistent =
            |what: String| malformed(&format!("no instance can be in this state: {what}"));
        let not_finite = || inconsistent("the experiment's times are not finite".to_owned());
        let start = r.f64("the start time").map_err(|e| malformed(&e))?;
        if !start.is_finite() {
            return Err(not_finite());
        }
        // Checked where it is read: a check of the Option afterwards compiles to a read of None's payload,
        // which valgrind reports as a jump on an uninitialised value.
        let stop = match r.u8("the stop-time flag").map_err(|e| malformed(&e))? {
            0 => None,
            1 => match r.f64("the stop time").map_err(|e| malformed(&e))? {
                stop if stop.is_finite() => Some(stop),
                _ => return Err(not_finite()),
            },
            v => {
                return Err(malformed(&format!(
                    "the stop-time flag has the impossible value {v}"
                )))
            }
        };
        let tolerance = r.f64("the tolerance").map_err(|e| malformed(&e))?;
        let experiment = Experiment {
            start,
            stop,
            tolerance,
        };
        if !reachable(kind, state, standard, options) {
            return Err(inconsistent(format!(
                "a {kind:?} instance of {standard} ({options:?}) is never in state {state}"
            )));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(inconsistent(format!(
                "the tolerance {tolerance} is not positive"
            )));
        }
        let model = M::load_state(r.rest(), kind, state).map_err(|e| malformed(&e))?;
        Ok(Saved {
            kind,
            standard,
            options,
            state,
            experiment,
            model,
        })
    }
}

//! What a call reports back instead of success: a status and the message logged with it.

use crate::logger::Category;

/// The status of a call that did not simply succeed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Done, with something the importer should know.
    Warning,
    /// The step was not completed; status queries say why.
    Discard,
    /// The call was refused or failed; the instance is as before unless the state says otherwise.
    Error,
    /// The instance cannot be used any more.
    Fatal,
}

/// What a call reports back instead of success: a status and the message that is logged with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The status returned to the importer.
    pub status: Status,
    /// The log message (the entry point prefixes the function name).
    pub message: String,
}

impl Problem {
    /// A refused or failed call.
    pub fn error(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Error,
            message: message.into(),
        }
    }

    /// A call that was carried out with a caveat.
    pub fn warning(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Warning,
            message: message.into(),
        }
    }

    /// A step that could not be completed.
    pub fn discard(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Discard,
            message: message.into(),
        }
    }

    /// The log category the message goes to.
    pub fn category(&self) -> Category {
        match self.status {
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }
}

//! Messages to the importer's logger callback, filtered by log category. Every FMU of the runtime declares the
//! categories of [`Category`] in its modelDescription.xml (the build-time part checks that).

use std::ffi::{CStr, CString};

use fmi_sys::fmi2::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2Status_fmi2Discard,
    fmi2Status_fmi2Error, fmi2Status_fmi2Fatal, fmi2Status_fmi2OK, fmi2Status_fmi2Warning,
};
use fmi_sys::fmi3::{fmi3InstanceEnvironment, fmi3LogMessageCallback};

/// A log category of `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Located switching-surface crossings.
    Events,
    /// Calls that return fmi2Warning.
    Warning,
    /// Steps that return fmi2Discard.
    Discard,
    /// Calls that return fmi2Error.
    Error,
    /// Calls that return fmi2Fatal.
    Fatal,
    /// Integrator work, at fmi2Terminate.
    Statistics,
    /// Every call.
    All,
}

impl Category {
    /// Every category, in the order modelDescription.xml declares them.
    pub const ALL: [Category; 7] = [
        Category::Events,
        Category::Warning,
        Category::Discard,
        Category::Error,
        Category::Fatal,
        Category::Statistics,
        Category::All,
    ];

    /// The name in modelDescription.xml, NUL-terminated for the logger callback.
    pub fn c_name(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::Warning => c"logStatusWarning",
            Category::Discard => c"logStatusDiscard",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::Statistics => c"logStatistics",
            Category::All => c"logAll",
        }
    }

    /// The name in modelDescription.xml (one of [`crate::LOG_CATEGORIES`]).
    pub fn name(self) -> &'static str {
        self.c_name().to_str().unwrap_or_default()
    }

    /// The status a message of this category is logged with.
    pub fn status(self) -> fmi2Status {
        match self {
            Category::Events | Category::Statistics | Category::All => fmi2Status_fmi2OK,
            Category::Warning => fmi2Status_fmi2Warning,
            Category::Discard => fmi2Status_fmi2Discard,
            Category::Error => fmi2Status_fmi2Error,
            Category::Fatal => fmi2Status_fmi2Fatal,
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }

    /// The category with this name.
    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The importer's callback: FMI 2.0's takes the instance name and a printf format, FMI 3.0's a plain message.
#[derive(Clone, Copy, Debug)]
enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

impl Callback {
    fn is_some(self) -> bool {
        match self {
            Callback::Fmi2(c) => c.is_some(),
            Callback::Fmi3(c) => c.is_some(),
        }
    }
}

/// The logger callback and environment copied from `fmi2Instantiate` (or an `fmi3Instantiate*`), the instance
/// name, and which categories are on.
#[derive(Debug)]
pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: u8,
}

fn bits(categories: &[Category]) -> u8 {
    categories.iter().fold(0, |acc, c| acc | c.bit())
}

/// What a call that did not return fmi2OK explains: on even with debug logging off, because a master needs to
/// know why a call failed. Naming a category in `fmi2SetDebugLogging(c, false, ...)` still turns it off.
const STATUS_CATEGORIES: [Category; 4] = [
    Category::Warning,
    Category::Discard,
    Category::Error,
    Category::Fatal,
];

/// What debug logging switches on when the importer names no category (`loggingOn` at instantiation,
/// `fmi2SetDebugLogging(c, true, 0, NULL)`): the status categories, the events and the statistics, every one of
/// them a line per event or per run. The call trace (`logAll`) is a line per call, 90,000 in a 30 s run of a
/// system at 1 ms, and only an importer that names it gets it.
const DEBUG_CATEGORIES: [Category; 6] = [
    Category::Events,
    Category::Warning,
    Category::Discard,
    Category::Error,
    Category::Fatal,
    Category::Statistics,
];

impl Logger {
    /// A logger for `instance_name`; with `logging_on` the categories of debug logging are enabled (every one
    /// but the call trace), else only the status categories.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        let enabled = if logging_on {
            bits(&DEBUG_CATEGORIES)
        } else {
            bits(&STATUS_CATEGORIES)
        };
        Logger {
            callback: Callback::Fmi2(callback),
            environment,
            instance_name: to_cstring(instance_name),
            enabled,
        }
    }

    /// [`Logger::new`] for FMI 3.0's callback.
    pub fn fmi3(
        callback: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callback: Callback::Fmi3(callback),
            ..Logger::new(None, environment, instance_name, logging_on)
        }
    }

    /// The instance name.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// `fmi2SetDebugLogging`: the named categories are switched on or off, the others keep their setting (as in
    /// the Reference FMUs). With no names, on means every category but the call trace (which is switched on only
    /// by its name, `logAll`) and off leaves only errors, which must be named to be silenced.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<(), String> {
        let named = categories
            .iter()
            .map(|name| {
                Category::from_name(name).ok_or_else(|| {
                    format!(
                        "unknown log category \"{name}\" (known: {})",
                        Category::ALL.map(Category::name).join(", ")
                    )
                })
            })
            .collect::<Result<Vec<Category>, String>>()?;
        self.enabled = match (categories.is_empty(), logging_on) {
            (true, true) => bits(&DEBUG_CATEGORIES),
            (true, false) => bits(&[Category::Error, Category::Fatal]),
            (false, true) => self.enabled | bits(&named),
            (false, false) => self.enabled & !bits(&named),
        };
        Ok(())
    }

    /// Whether a message of this category would reach the importer (so callers can skip formatting it).
    pub fn enabled(&self, category: Category) -> bool {
        self.callback.is_some() && self.enabled & category.bit() != 0
    }

    /// Sends `message` under `category`.
    pub fn log(&self, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        match self.callback {
            Callback::Fmi2(Some(callback)) => {
                // The message argument is a printf format (FMI 2.0 §2.1.5). Passing the text itself with every
                // '%' doubled, and no variadic arguments, is as safe as "%s" + text and also reaches loggers that
                // cannot read variadic arguments (FMPy's Python callbacks print the format string as it is).
                let message = to_cstring(&message.replace('%', "%%"));
                // SAFETY: the callback came from the importer's fmi2CallbackFunctions; every string is
                // NUL-terminated and lives for the call; the format has no conversion left, so no argument is read.
                unsafe {
                    callback(
                        self.environment,
                        self.instance_name.as_ptr(),
                        category.status(),
                        category.c_name().as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Callback::Fmi3(Some(callback)) => {
                // FMI 3.0's message is plain text (§2.3.1), so nothing is escaped.
                let message = to_cstring(message);
                // SAFETY: the callback came from the importer's fmi3Instantiate* call; both strings are
                // NUL-terminated and live for the call; the status codes of FMI 2.0 and 3.0 coincide (0 to 4).
                unsafe {
                    callback(
                        self.environment,
                        category.status(),
                        category.c_name().as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Callback::Fmi2(None) | Callback::Fmi3(None) => {}
        }
    }
}

/// A C string of `s` with interior NULs replaced, so no message is lost to a stray byte.
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn logger(logging_on: bool) -> Logger {
        // Any non-NULL callback: `enabled` never calls it.
        Logger::new(
            Some(fmi_sys::fmi2::logger::callback_logger_handler),
            std::ptr::null_mut(),
            "t",
            logging_on,
        )
    }

    #[test]
    fn errors_reach_the_importer_with_logging_off_but_events_do_not() {
        let l = logger(false);
        assert!(
            l.enabled(Category::Error)
                && l.enabled(Category::Warning)
                && l.enabled(Category::Discard)
        );
        assert!(!l.enabled(Category::Events) && !l.enabled(Category::All));
    }

    #[test]
    fn debug_logging_without_names_is_everything_but_the_call_trace() {
        let on = logger(true);
        assert!(Category::ALL
            .iter()
            .all(|&c| on.enabled(c) == (c != Category::All)));
        let mut l = logger(false);
        l.set_debug_logging(true, &[]).unwrap();
        assert!(Category::ALL
            .iter()
            .all(|&c| l.enabled(c) == (c != Category::All)));
        l.set_debug_logging(true, &["logAll"]).unwrap();
        assert!(l.enabled(Category::All));
    }

    #[test]
    fn named_categories_switch_alone_and_unknown_names_are_refused() {
        let mut l = logger(false);
        l.set_debug_logging(true, &["logEvents"]).unwrap();
        assert!(
            l.enabled(Category::Events) && !l.enabled(Category::All) && l.enabled(Category::Error)
        );
        l.set_debug_logging(false, &["logStatusWarning"]).unwrap();
        assert!(!l.enabled(Category::Warning) && l.enabled(Category::Events));
        l.set_debug_logging(false, &[]).unwrap();
        assert!(!l.enabled(Category::Events) && l.enabled(Category::Error));
        let err = l
            .set_debug_logging(true, &["logEvents", "logNothing"])
            .unwrap_err();
        assert!(err.contains("logNothing"));
        assert!(
            !l.enabled(Category::Events),
            "a refused call changes nothing"
        );
    }

    #[test]
    fn the_categories_are_the_ones_the_build_part_checks_the_xml_for() {
        assert_eq!(Category::ALL.map(Category::name), crate::LOG_CATEGORIES);
    }
}

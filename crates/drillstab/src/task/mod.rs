//! Tasks: one plain struct per command, shared by every front end.
//!
//! A task owns what a command means apart from how it is asked for: its defaults (the
//! only place they are written: clap and pyo3 take theirs from here), the validation of
//! its arguments against the model, the orchestration of the library calls, and the
//! record of its result. The CLI and the Python package only fill a task from their own
//! syntax, call `run`, and present the outcome; `report::paper` is a client like them.
//!
//! Three values meet in a run, as in argmin's executor: the task (what to compute), the
//! [`DrillingModel`](crate::DrillingModel) (the parameter set, built once) and an
//! [`Observer`] (whoever watches: progress, a request to stop). A failure is one
//! [`TaskError`] whose [`ErrorKind`] the front ends map to their conventions: the CLI's
//! exit codes 2, 1 and 130, Python's `ValueError`, `RuntimeError` and `KeyboardInterrupt`.
//!
//! An argument is named by an [`Arg`], which carries both spellings (`--speed` and
//! `speed`), so that a message names what the user actually wrote.

pub mod chart;
pub mod explain;
pub mod limits;
pub mod point;
pub mod response;
pub mod simulate;
pub mod tune;

pub use chart::{ChartOutcome, ChartTask, KnownNodes};
pub use explain::{DerivedQuantities, ExplainTask};
pub use limits::{SpeedItem, ThresholdTask, WobLimitOutcome, WobLimitTask};
pub use point::{PointOutcome, PointTask};
pub use response::{ResponseResult, ResponseRow, ResponseTask};
pub use simulate::{SimulateOutcome, SimulateTask};
pub use tune::{TuneOutcome, TuneResult, TuneTask};

use crate::units::{parse_quantity, Dimension};
use crate::ModelError;

/// An argument of a task, as each front end spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arg {
    /// The command-line flag, e.g. `--speed`.
    pub flag: &'static str,
    /// The Python keyword, e.g. `speed`.
    pub keyword: &'static str,
}

impl Arg {
    /// An argument spelled `--name` on the command line and `name` in Python (with `-`
    /// for `_`).
    pub const fn new(flag: &'static str, keyword: &'static str) -> Self {
        Self { flag, keyword }
    }

    /// The spelling of `front`.
    pub fn name(&self, front: Front) -> &'static str {
        match front {
            Front::Cli => self.flag,
            Front::Python => self.keyword,
        }
    }
}

/// Which front end a message is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Front {
    /// The command line: arguments are flags.
    Cli,
    /// The Python package: arguments are keywords.
    Python,
}

/// A quantity as the caller gave it: its SI value and how it was written (a text quoted
/// as `"120 rpm"`, a number as the front end shows it), for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Given {
    /// The value in SI units.
    pub value: f64,
    /// How the caller wrote it.
    pub shown: String,
}

impl Given {
    /// A quantity of dimension `dim` from a text with a unit (`"120 rpm"`), refused as
    /// `arg` when it does not parse.
    pub fn parse(arg: Arg, text: &str, dim: Dimension) -> Result<Self, TaskError> {
        let shown = format!("{text:?}");
        match parse_quantity(text, dim) {
            Ok(value) => Ok(Self { value, shown }),
            Err(e) => Err(TaskError::input(arg, shown, e)),
        }
    }

    /// A range `FROM..TO` of quantities of `dim` (`"10 rpm..300 rpm"`) with FROM < TO,
    /// refused as `arg` otherwise; both ends are shown as the whole text.
    pub fn range(arg: Arg, text: &str, dim: Dimension) -> Result<GivenRange, TaskError> {
        let shown = format!("{text:?}");
        let example = crate::units::range_example(dim);
        let (a, b) = crate::units::parse_range(text)
            .map_err(|e| TaskError::input(arg, &shown, format!("{e}; write e.g. \"{example}\"")))?;
        let end = |t: &str| {
            parse_quantity(t, dim).map_err(|e| TaskError::input(arg, format!("{t:?}"), e))
        };
        let (lo, hi) = (end(&a)?, end(&b)?);
        if lo >= hi {
            return Err(reversed_range(arg, shown, dim));
        }
        Ok(GivenRange { lo, hi, shown })
    }

    /// A number in SI units, shown as `shown`.
    pub fn si(value: f64, shown: impl Into<String>) -> Self {
        Self {
            value,
            shown: shown.into(),
        }
    }
}

/// A range of quantities as the caller gave it: its ends in SI (lo < hi) and how it was
/// written.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenRange {
    /// The lower end (SI).
    pub lo: f64,
    /// The upper end (SI).
    pub hi: f64,
    /// How the caller wrote the range.
    pub shown: String,
}

impl GivenRange {
    /// (lo, hi).
    pub fn ends(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }
}

/// The one message for a range of `dim` given to `arg` as `shown` whose ends are reversed
/// or equal.
pub fn reversed_range(arg: Arg, shown: impl Into<String>, dim: Dimension) -> TaskError {
    let example = crate::units::range_example(dim);
    TaskError::input(
        arg,
        shown,
        format!("the upper end must exceed the lower end (FROM..TO, e.g. \"{example}\")"),
    )
}

/// What kind of failure a [`TaskError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// What the caller gave is refused (CLI exit 2, Python `ValueError`).
    Input,
    /// The computation failed (CLI exit 1, Python `RuntimeError`).
    Computation,
    /// The observer asked the task to stop (CLI exit 130, Python `KeyboardInterrupt`).
    Interrupted,
}

/// A failed task: its kind, the argument it is about (if any) and the message.
#[derive(Debug)]
pub struct TaskError(Box<Detail>);

#[derive(Debug)]
struct Detail {
    kind: ErrorKind,
    arg: Option<(Arg, String)>,
    message: String,
    /// The message for Python where it must differ (it names several arguments).
    python: Option<String>,
    source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
}

impl TaskError {
    /// `arg`, given as `shown`, is refused because `why` (which says what is accepted).
    pub fn input(arg: Arg, shown: impl Into<String>, why: impl std::fmt::Display) -> Self {
        Self(Box::new(Detail {
            kind: ErrorKind::Input,
            arg: Some((arg, shown.into())),
            message: why.to_string(),
            python: None,
            source: None,
        }))
    }

    /// An input error that names no single argument (e.g. the parameter set).
    pub fn invalid(message: impl Into<String>) -> Self {
        Self(Box::new(Detail {
            kind: ErrorKind::Input,
            arg: None,
            message: message.into(),
            python: None,
            source: None,
        }))
    }

    /// A failure of the model, in `context` (what was being computed): the caller's when
    /// [`ModelError::is_input`], the computation's otherwise.
    pub fn model(e: ModelError, context: &str) -> Self {
        let input = e.is_input();
        Self(Box::new(Detail {
            kind: if input {
                ErrorKind::Input
            } else {
                ErrorKind::Computation
            },
            arg: None,
            // an input error reads on its own; a failed computation says what failed
            message: if input || context.is_empty() {
                e.to_string()
            } else {
                format!("{context}: {e}")
            },
            python: None,
            source: Some(Box::new(e)),
        }))
    }

    /// An input error whose message names arguments in each front end's spelling.
    pub fn input_per_front(cli: String, python: String) -> Self {
        let mut e = Self::invalid(cli);
        e.0.python = Some(python);
        e
    }

    /// The computation failed for a reason that is no [`ModelError`] (e.g. writing rows).
    pub fn failed(message: impl Into<String>) -> Self {
        let mut e = Self::invalid(message);
        e.0.kind = ErrorKind::Computation;
        e
    }

    /// The task stopped on request; `message` says what is kept.
    pub fn interrupted(message: impl Into<String>) -> Self {
        let mut e = Self::invalid(message);
        e.0.kind = ErrorKind::Interrupted;
        e
    }

    /// The kind of failure.
    pub fn kind(&self) -> ErrorKind {
        self.0.kind
    }

    /// The argument refused, if the error is about one.
    pub fn arg(&self) -> Option<Arg> {
        self.0.arg.as_ref().map(|(a, _)| *a)
    }

    /// The message for `front`: `"{argument} {as given}: {why}"` for a refused argument.
    pub fn message(&self, front: Front) -> String {
        let d = &self.0;
        match (&d.arg, front, &d.python) {
            (Some((arg, shown)), ..) if shown.is_empty() => {
                format!("{}: {}", arg.name(front), d.message)
            }
            (Some((arg, shown)), ..) => format!("{} {shown}: {}", arg.name(front), d.message),
            (None, Front::Python, Some(m)) => m.clone(),
            (None, ..) => d.message.clone(),
        }
    }
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message(Front::Cli))
    }
}

impl std::error::Error for TaskError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0
            .source
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// Whoever watches a task run. Every method has a default that does nothing, so an
/// observer implements only what it shows. Called from worker threads.
pub trait Observer: Sync {
    /// A stage of the work begins, with its number of items when known.
    fn stage(&self, _what: &'static str, _items: Option<u64>) {}
    /// `n` more items of the current stage are done.
    fn advance(&self, _n: u64) {}
    /// The current stage is over.
    fn finish(&self) {}
    /// Whether the caller asks the task to stop; checked between items.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// An observer that shows nothing and never stops a task.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEED: Arg = Arg::new("--speed", "speed");

    #[test]
    fn a_refused_argument_is_named_as_each_front_end_spells_it() {
        let e = Given::parse(SPEED, "12 parsecs", Dimension::AngularVelocity).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Input);
        assert_eq!(e.arg(), Some(SPEED));
        let cli = e.message(Front::Cli);
        let py = e.message(Front::Python);
        assert!(cli.starts_with("--speed \"12 parsecs\": "), "{cli}");
        assert!(py.starts_with("speed \"12 parsecs\": "), "{py}");
        assert_eq!(cli["--speed".len()..], py["speed".len()..]);
    }

    #[test]
    fn a_model_error_is_the_callers_only_when_it_comes_from_the_input() {
        use crate::receptance::ReceptanceError;
        let input = ModelError::Receptance(ReceptanceError::QuasiStatic);
        assert_eq!(TaskError::model(input, "x").kind(), ErrorKind::Input);
        let failed = ModelError::Modes(crate::modes::ModesError::NoSections);
        let e = TaskError::model(failed, "W0_max computation failed");
        assert_eq!(e.kind(), ErrorKind::Computation);
        assert!(e.to_string().starts_with("W0_max computation failed: "));
    }
}

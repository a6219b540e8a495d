//! The one error of the application layer. Every command returns it; each front end maps
//! it once: the command-line tool to its exit status (2 bad input, 1 any other failure),
//! the Python package to `ValueError` or `RuntimeError`, a web server to 400 or 422.

use auv_core::plan::PlanError;
use auv_io::InputError;

/// Why a command did not give its answer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file (or data given in its place) that cannot be used: it names the file, the key
    /// and the reason.
    #[error(transparent)]
    Input(#[from] InputError),
    /// An argument of the request (a flag of the command-line tool, a keyword of the Python
    /// package) that cannot be used. `argument` is its name as the library spells it
    /// (`launch_window`): a front end shows it its own way (`--launch-window`), see
    /// [`Error::message_with`].
    #[error("{argument}: {reason}")]
    Argument {
        /// The argument's name, in snake case.
        argument: String,
        /// Why it is refused.
        reason: String,
    },
    /// A plan of the scenario `src` that could not be made: a current that cannot be
    /// evaluated on the way or an impossible speed (bad input), or a plan that failed its
    /// audit (a failure of the program, never shown as a plan).
    #[error("{src}: {error}")]
    Plan {
        /// The scenario, as errors name it.
        src: String,
        /// What the planner said.
        error: PlanError,
    },
    /// A request that cannot be honoured: bad input whose message names what was asked.
    #[error("{0}")]
    Refused(String),
    /// A failure of the program or of the work (a simulation that diverged, a link that
    /// failed, an output that could not be written).
    #[error("{0}")]
    Failed(String),
}

impl Error {
    /// The argument `argument` (snake case) refused for `reason`.
    pub fn argument(argument: &str, reason: impl std::fmt::Display) -> Self {
        Self::Argument {
            argument: argument.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A planning failure of the scenario `src`.
    pub fn plan(src: &str, error: PlanError) -> Self {
        Self::Plan {
            src: src.to_string(),
            error,
        }
    }

    /// Whether the error comes from the user's input (files, arguments) rather than from a
    /// failure of the program: the command-line tool's exit status 2 (else 1), the Python
    /// package's `ValueError` (else `RuntimeError`).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Input(_) | Self::Argument { .. } | Self::Refused(_) => true,
            Self::Plan { error, .. } => !matches!(error, PlanError::AuditFailed { .. }),
            Self::Failed(_) => false,
        }
    }

    /// The command-line tool's exit status for it: 2 for bad input, 1 for anything else.
    pub fn exit_code(&self) -> u8 {
        if self.is_bad_input() {
            2
        } else {
            1
        }
    }

    /// The message, with an argument named by `name` (the command-line tool: `--{kebab}`).
    ///
    /// ```
    /// let e = auv_app::Error::argument("launch_window", "step must be positive");
    /// assert_eq!(e.to_string(), "launch_window: step must be positive");
    /// let flag = e.message_with(|a| format!("--{}", a.replace('_', "-")));
    /// assert_eq!(flag, "--launch-window: step must be positive");
    /// assert_eq!(e.exit_code(), 2);
    /// ```
    pub fn message_with(&self, name: impl Fn(&str) -> String) -> String {
        match self {
            Self::Argument { argument, reason } => format!("{}: {reason}", name(argument)),
            e => e.to_string(),
        }
    }
}

/// A result of the application layer.
pub type Result<T, E = Error> = std::result::Result<T, E>;

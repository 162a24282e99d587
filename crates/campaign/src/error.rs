//! Why a spec or a campaign request is refused. Each message names the spec key as written
//! and the value.

/// A spec that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS's message.
        message: String,
    },
    /// The text is not TOML (or has a wrong type).
    #[error("{origin}: {message}")]
    Toml {
        /// The file (or `<default>`).
        origin: String,
        /// The parser's message, with the line.
        message: String,
    },
    /// A key that is unknown, missing or not allowed there.
    #[error("{key}: {message}")]
    Key {
        /// The spec key, dotted as written (`vary."plant.rig.x"`, `road.alpha`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A key's value that is not allowed.
    #[error("{key} = {value}: {message}")]
    Value {
        /// The spec key, dotted as written.
        key: String,
        /// The value, as written (numbers in their shortest form).
        value: String,
        /// What is wrong.
        message: String,
    },
    /// The base scenario is invalid.
    #[error("{what}: {message}")]
    Scenario {
        /// `base`.
        what: String,
        /// The scenario's error (names the scenario key).
        message: String,
    },
}

/// A campaign request that cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    /// The spec is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A bad number of runs, threads or a run index.
    #[error("{what} = {value}: {message}")]
    Request {
        /// `runs`, `jobs`, `replay_run`.
        what: &'static str,
        /// The value given.
        value: u64,
        /// What is allowed.
        message: String,
    },
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Pool(String),
    /// Two compared controllers with one name: the rows and the summary know them by name.
    #[error(
        "controllers: {0:?} twice (the rows and the summary know each controller by its name; \
         give each law a name of its own)"
    )]
    DuplicateController(String),
    /// Rows given to the summary that do not belong together.
    #[error("rows: {0}")]
    Rows(String),
}

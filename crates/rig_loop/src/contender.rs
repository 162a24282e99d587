//! Controllers chosen at run time: a built-in by its kind, or a user law made fresh for each
//! run ([`LawFactory`]). What the scorecard, the campaign and the bindings take as "the
//! controllers to compare".

use std::fmt;
use std::sync::Arc;

use abs_rt::controller::{ControllerKind, LawContext, LawOutput, LawPolicy, SlipLaw};
use rig_sim::Scenario;

use crate::closed_loop::ClosedLoop;
use crate::error::SetupError;
use crate::link::Link;
use crate::observer::Observer;
use crate::options::RunOptions;
use crate::summary::RunSummary;

/// A slip law behind a box: a law chosen at run time (std only; the microcontroller build
/// runs a concrete law through static dispatch).
pub struct BoxedLaw(pub Box<dyn SlipLaw + Send>);

impl fmt::Debug for BoxedLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("BoxedLaw").field(&self.0.name()).finish()
    }
}

impl SlipLaw for BoxedLaw {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn policy(&self) -> LawPolicy {
        self.0.policy()
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        self.0.command(ctx)
    }
}

/// A named way to make a fresh law for each run (runs may go to other threads).
#[derive(Clone)]
pub struct LawFactory {
    name: String,
    make: Arc<dyn Fn() -> BoxedLaw + Send + Sync>,
}

impl fmt::Debug for LawFactory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LawFactory")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl LawFactory {
    /// Laws named `name`, each made by `make`.
    pub fn new<L, F>(name: impl Into<String>, make: F) -> Self
    where
        L: SlipLaw + Send + 'static,
        F: Fn() -> L + Send + Sync + 'static,
    {
        Self {
            name: name.into(),
            make: Arc::new(move || BoxedLaw(Box::new(make()))),
        }
    }

    /// The name the runs are labelled with.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A fresh law.
    pub fn make(&self) -> BoxedLaw {
        (self.make)()
    }
}

/// A controller to run: a built-in, or a user law around which `abs_rt`'s controller runs.
#[derive(Debug, Clone)]
pub enum Contender {
    /// A built-in law, configured as the command line configures it for the scenario.
    Builtin(ControllerKind),
    /// A user law, inside the controller configured for the scenario as for `gs` (its
    /// estimator, supervision, fallback, cut-off).
    Law(LawFactory),
}

impl Contender {
    /// The six built-ins, in scorecard order.
    pub fn builtins() -> Vec<Self> {
        ControllerKind::ALL.into_iter().map(Self::Builtin).collect()
    }

    /// The name its runs are labelled with.
    pub fn name(&self) -> &str {
        match self {
            Self::Builtin(kind) => kind.name(),
            Self::Law(factory) => factory.name(),
        }
    }

    /// The built-in kind, if it is one.
    pub fn kind(&self) -> Option<ControllerKind> {
        match self {
            Self::Builtin(kind) => Some(*kind),
            Self::Law(_) => None,
        }
    }

    /// The options of its run on `scenario` (as [`RunOptions::new`], with this built-in's
    /// kind; a user law gets the controller parameters of `gs`).
    pub fn options(&self, scenario: &Scenario) -> Result<RunOptions, SetupError> {
        let options = RunOptions::for_law(scenario.clone())?;
        match self {
            Self::Builtin(kind) => options.kind(*kind),
            Self::Law(_) => Ok(options),
        }
    }

    /// Run it with `options` and `link`, reporting every tick to `observer`.
    pub fn run_with(
        &self,
        options: RunOptions,
        link: impl Link,
        observer: &mut impl Observer,
    ) -> Result<RunSummary, SetupError> {
        Ok(match self {
            Self::Builtin(_) => ClosedLoop::new(options)?.with_link(link).run(observer),
            Self::Law(factory) => ClosedLoop::with_law(options, factory.make())?
                .with_link(link)
                .run(observer),
        })
    }

    /// Its run on `scenario` (options of [`Contender::options`], nothing between the rig
    /// and the controller).
    pub fn run(
        &self,
        scenario: &Scenario,
        observer: &mut impl Observer,
    ) -> Result<RunSummary, SetupError> {
        self.run_with(self.options(scenario)?, crate::link::Direct, observer)
    }
}

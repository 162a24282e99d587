//! Slip laws written in Python: any object with a `command(obs)` method, run by `abs_rt`'s
//! controller on its braking ticks as a [`SlipLaw`] (the GIL taken for each call).
//!
//! The object may also have `reset()` (called before each run and at each brake onset) and
//! these attributes, read once when the run is set up:
//! * `name` (str): the name of its runs (default: the class name);
//! * `supervised` (bool, default `True`): `False` declares an unsupervised baseline, as
//!   the built-in `none` is;
//! * `mu_source` (`"estimated"` or `"true"`, default `"estimated"`): where the controller's
//!   `mu_hat` comes from (`"true"`: the plant's, as for `oracle`; simulation only);
//! * `command_unit` (`"torque_nm"` or `"duty"`, default `"torque_nm"`): what `command`
//!   returns, a brake torque in N m or a PWM duty in [0, 1].
//!
//! `command` returns a float. A non-finite value (or a duty outside [0, 1]) is answered by
//! the controller's safe action for that tick and counted (`law_invalid_ticks`); the run
//! goes on. An exception (or a value that is not a real number) stops the run after the
//! tick: the engine's interrupt flag is set, the log is finished as at any stop, and the
//! caller raises the exception with a note naming the law, the tick and the time.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use abs_rt::controller::{LawContext, LawOutput, LawPolicy, MuSource, SlipLaw};
use pyo3::exceptions::PyTypeError;
use pyo3::intern;
use pyo3::prelude::*;

use crate::failure::Failure;

/// What a Python law sees on a braking tick: the controller's [`LawContext`] as plain
/// attributes, in SI units, under the names of `absrig.fields()` where a field exists.
#[pyclass(frozen, get_all, name = "Observation", module = "absrig")]
#[derive(Debug, Clone)]
pub struct Observation {
    /// Tick of the inputs (1 ms each).
    pub tick: u64,
    /// `tick * period_s` (s).
    pub time_s: f64,
    /// Control period (s).
    pub period_s: f64,
    /// Braking ticks of this brake application, this one included.
    pub braking_ticks: u64,
    /// Time since brake onset (s).
    pub time_since_onset_s: f64,
    /// The estimated slip has not reached `target_slip` since the brake request.
    pub onset: bool,
    /// Estimated slip.
    pub slip_hat: f64,
    /// Slip reference (ramped to `target_slip` after onset).
    pub slip_ref: f64,
    /// Slip target lambda*.
    pub target_slip: f64,
    /// Fraction of the start shaping reached, in [0, 1].
    pub ramp: f64,
    /// Estimated upper-wheel speed (rad/s).
    pub est_upper_omega_rad_s: f64,
    /// Estimated road-wheel speed (rad/s).
    pub est_lower_omega_rad_s: f64,
    /// Estimated road speed (m/s).
    pub road_speed_hat_m_s: f64,
    /// Estimated road-wheel acceleration (rad/s^2).
    pub est_lower_accel_rad_s2: f64,
    /// Road parameter estimate.
    pub alpha_hat: f64,
    /// The controller's scheduling friction.
    pub mu_hat: f64,
    /// Instantaneous friction of the estimated state.
    pub est_mu_inst: f64,
    /// The estimator's brake-torque state (N m).
    pub est_brake_torque_nm: f64,
    /// Normal force of the estimated state (N).
    pub est_normal_force_n: f64,
    /// The duty the controller commanded on the last tick (in force during this one).
    pub last_duty: f64,
    /// The least brake torque the actuator models give for the duties commanded (N m).
    pub torque_least_nm: f64,
    /// The largest (N m).
    pub torque_largest_nm: f64,
    /// Brake impulse commanded but not yet delivered (N m s).
    pub pending_impulse_nm_s: f64,
    /// The brake's largest torque (N m).
    pub max_torque_nm: f64,
    /// The plant's true scheduling friction (simulation only).
    pub in_true_mu: f64,
}

#[pymethods]
impl Observation {
    fn __repr__(&self) -> String {
        format!(
            "Observation(tick={}, slip_hat={}, slip_ref={}, mu_hat={}, road_speed_hat_m_s={})",
            self.tick, self.slip_hat, self.slip_ref, self.mu_hat, self.road_speed_hat_m_s
        )
    }
}

impl Observation {
    fn of(ctx: &LawContext<'_>) -> Self {
        Self {
            tick: ctx.tick,
            time_s: ctx.tick as f64 * ctx.period_s,
            period_s: ctx.period_s,
            braking_ticks: ctx.braking_ticks,
            time_since_onset_s: ctx.time_since_onset_s,
            onset: ctx.onset,
            slip_hat: ctx.slip,
            slip_ref: ctx.slip_ref,
            target_slip: ctx.target_slip,
            ramp: ctx.ramp,
            est_upper_omega_rad_s: ctx.upper_omega_rad_s,
            est_lower_omega_rad_s: ctx.lower_omega_rad_s,
            road_speed_hat_m_s: ctx.road_speed_m_s,
            est_lower_accel_rad_s2: ctx.lower_accel_rad_s2,
            alpha_hat: ctx.alpha_hat,
            mu_hat: ctx.mu_hat,
            est_mu_inst: ctx.instantaneous_mu,
            est_brake_torque_nm: ctx.brake_torque_hat_nm,
            est_normal_force_n: ctx.normal_force_n,
            last_duty: ctx.last_duty,
            torque_least_nm: ctx.torque_least_nm,
            torque_largest_nm: ctx.torque_largest_nm,
            pending_impulse_nm_s: ctx.pending_impulse_nm_s,
            max_torque_nm: ctx.max_torque_nm(),
            in_true_mu: ctx.true_mu,
        }
    }
}

/// The attribute that makes a law panic in Rust at a tick: a hook for the test that a Rust
/// panic under a Python call arrives as `RuntimeError`.
const PANIC_HOOK: &str = "_absrig_test_panic_at_tick";

/// What a Python law declares, read once from its attributes (module docs).
#[derive(Debug, Clone)]
pub struct LawSpec {
    /// The name of its runs.
    pub name: String,
    policy: LawPolicy,
    duty: bool,
    has_reset: bool,
    panic_at_tick: Option<u64>,
}

impl LawSpec {
    /// The declarations of `law` (given as the argument `what`, e.g. `controller` or
    /// `controllers[2]`); a `TypeError` or `ValueError` naming the argument and the attribute
    /// for anything else than the documented values.
    pub fn of(law: &Bound<'_, PyAny>, what: &str) -> Result<Self, Failure> {
        let py = law.py();
        let shown = || {
            let text = law
                .repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| "?".into());
            let ty = law
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            format!("{what} = {text} ({ty})")
        };
        let command = law.getattr_opt(intern!(py, "command"))?;
        if !command.is_some_and(|c| c.is_callable()) {
            return Err(Failure::Type(format!(
                "{}: expected a controller name or an object with a command(obs) method",
                shown()
            )));
        }
        let text_attr = |attr: &str, default: &str| -> Result<String, Failure> {
            match law.getattr_opt(attr)? {
                None => Ok(default.to_string()),
                Some(v) => v.extract::<String>().map_err(|_| {
                    Failure::Type(format!("{}: attribute {attr} must be a str", shown()))
                }),
            }
        };
        let class_name = law.get_type().name()?.to_string();
        let name = text_attr("name", &class_name)?;
        let supervised = match law.getattr_opt("supervised")? {
            None => true,
            Some(v) => v.extract::<bool>().map_err(|_| {
                Failure::Type(format!("{}: attribute supervised must be a bool", shown()))
            })?,
        };
        let mu_source = match text_attr("mu_source", "estimated")?.as_str() {
            "estimated" => MuSource::Estimated,
            "true" => MuSource::True,
            other => {
                return Err(Failure::Value(format!(
                    "{}: mu_source = {other:?}: use \"estimated\" or \"true\"",
                    shown()
                )));
            }
        };
        let duty = match text_attr("command_unit", "torque_nm")?.as_str() {
            "torque_nm" => false,
            "duty" => true,
            other => {
                return Err(Failure::Value(format!(
                    "{}: command_unit = {other:?}: use \"torque_nm\" or \"duty\"",
                    shown()
                )));
            }
        };
        let has_reset = law
            .getattr_opt(intern!(py, "reset"))?
            .is_some_and(|r| r.is_callable());
        let panic_at_tick = match law.getattr_opt(PANIC_HOOK)? {
            None => None,
            Some(v) => Some(v.extract::<u64>()?),
        };
        Ok(Self {
            name,
            policy: LawPolicy {
                supervised,
                mu_source,
            },
            duty,
            has_reset,
            panic_at_tick,
        })
    }
}

/// Where the copies of a law in a scorecard or a campaign leave the first exception any of
/// them raised.
pub type FailureSlot = Arc<Mutex<Option<PyErr>>>;

/// A Python law as a [`SlipLaw`].
#[derive(Debug)]
pub struct PyLaw {
    law: Py<PyAny>,
    spec: LawSpec,
    /// The first exception the law raised (with its note); the run stops after it.
    failure: Option<PyErr>,
    /// Set when the law fails: the engine's interrupt flag.
    stop: Arc<AtomicBool>,
    /// Shared with the other copies of the law, if any.
    shared: Option<FailureSlot>,
}

impl PyLaw {
    /// `law` as declared by `spec`, stopping the run through `stop` when it fails.
    pub fn new(law: Py<PyAny>, spec: LawSpec, stop: Arc<AtomicBool>) -> Self {
        Self {
            law,
            spec,
            failure: None,
            stop,
            shared: None,
        }
    }

    /// A law that failed before it ran (its copy could not be made): every command is
    /// answered by the safe action, and `err` is its failure.
    pub fn failed(
        py: Python<'_>,
        law: Py<PyAny>,
        spec: LawSpec,
        stop: Arc<AtomicBool>,
        err: PyErr,
    ) -> Self {
        let mut made = Self::new(law, spec, stop);
        made.fail(py, err, "__deepcopy__", None);
        made
    }

    /// A law that is not called: every command is answered by the safe action (another copy
    /// failed; its failure is the one raised).
    pub fn inert(law: Py<PyAny>, spec: LawSpec, stop: Arc<AtomicBool>) -> Self {
        let mut made = Self::new(law, spec, stop);
        made.failure = Some(pyo3::exceptions::PyRuntimeError::new_err(
            "another copy of the law failed",
        ));
        made
    }

    /// The same, leaving its first exception in `slot` too (if the slot is still empty).
    pub fn sharing_failure(mut self, slot: FailureSlot) -> Self {
        if let Some(e) = &self.failure {
            Python::attach(|py| store_first(&slot, e.clone_ref(py)));
        }
        self.shared = Some(slot);
        self
    }

    /// The exception that stopped the run, if one did.
    pub fn take_failure(&mut self) -> Option<PyErr> {
        self.failure.take()
    }

    fn fail(&mut self, py: Python<'_>, err: PyErr, method: &str, tick: Option<(u64, f64)>) {
        if self.failure.is_some() {
            return;
        }
        let at = match tick {
            Some((tick, time_s)) => format!(" at tick {tick} (t = {time_s:.3} s)"),
            None => String::new(),
        };
        let note = format!("in {}.{method}(){at}, run by absrig", self.spec.name);
        // the note is extra information: an exception that refuses it is raised as it is
        let _ = err.value(py).call_method1(intern!(py, "add_note"), (note,));
        if let Some(slot) = &self.shared {
            store_first(slot, err.clone_ref(py));
        }
        self.failure = Some(err);
        self.stop.store(true, Ordering::Relaxed);
    }

    fn call_command(&mut self, ctx: &LawContext<'_>) -> f64 {
        Python::attach(|py| {
            let obs = Observation::of(ctx);
            let at = Some((obs.tick, obs.time_s));
            let result = self
                .law
                .call_method1(py, intern!(py, "command"), (obs,))
                .and_then(|v| {
                    v.extract::<f64>(py).map_err(|_| {
                        let shown = v
                            .bind(py)
                            .repr()
                            .map(|r| r.to_string())
                            .unwrap_or_else(|_| "?".into());
                        PyTypeError::new_err(format!(
                            "command() returned {shown}: expected a float ({})",
                            if self.spec.duty {
                                "a duty in [0, 1]"
                            } else {
                                "a brake torque in N m"
                            }
                        ))
                    })
                });
            match result {
                Ok(x) => x,
                Err(e) => {
                    self.fail(py, e, "command", at);
                    f64::NAN
                }
            }
        })
    }
}

impl SlipLaw for PyLaw {
    fn name(&self) -> &str {
        &self.spec.name
    }

    fn policy(&self) -> LawPolicy {
        self.spec.policy
    }

    fn reset(&mut self) {
        if !self.spec.has_reset || self.failure.is_some() {
            return;
        }
        Python::attach(|py| {
            if let Err(e) = self.law.call_method0(py, intern!(py, "reset")) {
                self.fail(py, e, "reset", None);
            }
        });
    }

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        if self.spec.panic_at_tick.is_some_and(|t| ctx.tick >= t) {
            panic!(
                "a deliberate panic of the test hook {PANIC_HOOK} at tick {}",
                ctx.tick
            );
        }
        // after a failure the run ends with this tick: the safe action answers it
        let x = if self.failure.is_some() {
            f64::NAN
        } else {
            self.call_command(ctx)
        };
        if self.spec.duty {
            LawOutput::duty(x)
        } else {
            LawOutput::torque(x)
        }
    }
}

/// `err` into `slot` unless it holds one already (a poisoned lock is taken as it is).
fn store_first(slot: &FailureSlot, err: PyErr) {
    let mut first = slot
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    first.get_or_insert(err);
}

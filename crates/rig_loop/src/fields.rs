//! The one definition of a tick's telemetry: every column that any log, table or array
//! carries, with its unit, its channel group and how to read it from a [`TickRecord`].
//!
//! The CSV files of `absrig run`, `open-loop` and `estimate`, the replay test's columns and
//! the future MCAP channels and numpy arrays all select from [`FIELDS`] by name
//! ([`Columns`]), so a column is named and documented once.
//!
//! Naming: the simulator's truth under plain names (`slip`, `mu`, `alpha_true`), the
//! encoder measurement as `*_counts` / `*_meas_*`, the controller's inputs as they reached it
//! as `in_*`, the controller's outputs under the names of `abs_rt::controller::Outputs`
//! (`duty`, `slip_hat`, `mu_hat`, ...), the schedule as `theta1`..`theta6`, and the road
//! estimator's own report as `est_*`. Where a part did not run (no estimator in open loop,
//! nothing delivered), reals read NaN, counts 0 and flags false.

use crate::record::TickRecord;
use abs_rt::EstimatorOutput;
use abs_rt::controller::Inputs;
use abs_rt::road_estimator::{IDX_ALPHA, IDX_TH1, IDX_TH2, IDX_TORQUE, IDX_W1, IDX_W2, IDX_Z};

/// The channel a field belongs to (the future MCAP topic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// The simulator's truth (`/rig/truth`).
    Truth,
    /// What the rig measures (`/rig/measurement`).
    Measurement,
    /// The controller's inputs as they reached it, after any link (`/abs/input`).
    Input,
    /// The controller's outputs (`/abs/control`).
    Control,
    /// The gain schedule (`/abs/schedule`).
    Schedule,
    /// The road estimator's report (`/abs/estimator`).
    Estimator,
    /// Wall-clock timing (`/abs/timing`); not deterministic.
    Timing,
}

impl Group {
    /// Every group, in channel order.
    pub const ALL: [Self; 7] = [
        Self::Truth,
        Self::Measurement,
        Self::Input,
        Self::Control,
        Self::Schedule,
        Self::Estimator,
        Self::Timing,
    ];

    /// Topic-style name.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Truth => "rig/truth",
            Self::Measurement => "rig/measurement",
            Self::Input => "abs/input",
            Self::Control => "abs/control",
            Self::Schedule => "abs/schedule",
            Self::Estimator => "abs/estimator",
            Self::Timing => "abs/timing",
        }
    }
}

/// A field's value type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldType {
    /// `f64`.
    Real,
    /// `i64` (encoder counts).
    Count,
    /// `u64` (ticks, enum codes, nanoseconds).
    Unsigned,
    /// `bool` (written 0 / 1 in CSV).
    Flag,
}

/// How a field is read from a record.
#[derive(Debug, Clone, Copy)]
pub enum Getter {
    /// A real.
    Real(fn(&TickRecord) -> f64),
    /// A signed count.
    Count(fn(&TickRecord) -> i64),
    /// An unsigned integer.
    Unsigned(fn(&TickRecord) -> u64),
    /// A flag.
    Flag(fn(&TickRecord) -> bool),
}

/// One value of one field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A real.
    Real(f64),
    /// A signed count.
    Count(i64),
    /// An unsigned integer.
    Unsigned(u64),
    /// A flag.
    Flag(bool),
}

impl core::fmt::Display for Value {
    /// CSV form: reals in Rust's shortest round-trip form, flags as 0 / 1.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Real(v) => write!(f, "{v}"),
            Self::Count(v) => write!(f, "{v}"),
            Self::Unsigned(v) => write!(f, "{v}"),
            Self::Flag(v) => write!(f, "{}", u8::from(*v)),
        }
    }
}

/// One column of the telemetry.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// Column name, unique.
    pub name: &'static str,
    /// SI unit: `"1"` for dimensionless quantities and flags, `"count"` for encoder counts.
    pub unit: &'static str,
    /// Channel.
    pub group: Group,
    /// What it is.
    pub doc: &'static str,
    /// How to read it.
    pub get: Getter,
}

impl Field {
    /// Its value in a record.
    pub fn value(&self, r: &TickRecord) -> Value {
        match self.get {
            Getter::Real(g) => Value::Real(g(r)),
            Getter::Count(g) => Value::Count(g(r)),
            Getter::Unsigned(g) => Value::Unsigned(g(r)),
            Getter::Flag(g) => Value::Flag(g(r)),
        }
    }

    /// Its value type.
    pub fn field_type(&self) -> FieldType {
        match self.get {
            Getter::Real(_) => FieldType::Real,
            Getter::Count(_) => FieldType::Count,
            Getter::Unsigned(_) => FieldType::Unsigned,
            Getter::Flag(_) => FieldType::Flag,
        }
    }
}

const fn real(
    name: &'static str,
    unit: &'static str,
    group: Group,
    doc: &'static str,
    get: fn(&TickRecord) -> f64,
) -> Field {
    Field {
        name,
        unit,
        group,
        doc,
        get: Getter::Real(get),
    }
}

const fn flag(
    name: &'static str,
    group: Group,
    doc: &'static str,
    get: fn(&TickRecord) -> bool,
) -> Field {
    Field {
        name,
        unit: "1",
        group,
        doc,
        get: Getter::Flag(get),
    }
}

const fn count(
    name: &'static str,
    group: Group,
    doc: &'static str,
    get: fn(&TickRecord) -> i64,
) -> Field {
    Field {
        name,
        unit: "count",
        group,
        doc,
        get: Getter::Count(get),
    }
}

const fn unsigned(
    name: &'static str,
    unit: &'static str,
    group: Group,
    doc: &'static str,
    get: fn(&TickRecord) -> u64,
) -> Field {
    Field {
        name,
        unit,
        group,
        doc,
        get: Getter::Unsigned(get),
    }
}

/// A real of the estimator's report, NaN without an estimator.
fn est(r: &TickRecord, get: fn(&EstimatorOutput) -> f64) -> f64 {
    r.estimator.as_ref().map_or(f64::NAN, get)
}

/// A health flag of the estimator's report, false without an estimator.
fn est_flag(r: &TickRecord, get: fn(&EstimatorOutput) -> bool) -> bool {
    r.estimator.as_ref().is_some_and(get)
}

/// A real of the delivered inputs, NaN when nothing was delivered.
fn input(r: &TickRecord, get: fn(&Inputs) -> f64) -> f64 {
    r.delivered.as_ref().map_or(f64::NAN, get)
}

/// The variance of state `i` in the estimator's covariance, NaN without an estimator.
fn est_var(r: &TickRecord, i: usize) -> f64 {
    r.estimator
        .as_ref()
        .map_or(f64::NAN, |e| e.covariance[(i, i)])
}

use Group::{Control, Estimator, Input, Measurement, Schedule, Timing, Truth};

/// Every telemetry field.
pub static FIELDS: &[Field] = &[
    // --- the tick and the command the plant held
    unsigned(
        "tick",
        "1",
        Truth,
        "tick of the rig (1 after the first step)",
        |r| r.tick,
    ),
    real(
        "time_s",
        "s",
        Truth,
        "time at the end of the tick, tick * T",
        |r| r.sample.truth.time_s,
    ),
    real(
        "duty_applied",
        "1",
        Truth,
        "brake PWM duty held over the tick",
        |r| r.duty_applied,
    ),
    flag(
        "brake_request",
        Truth,
        "the driver requested braking",
        |r| r.brake_request,
    ),
    // --- truth
    real(
        "upper_omega_rad_s",
        "rad/s",
        Truth,
        "upper (car) wheel speed w1",
        |r| r.sample.truth.upper_omega_rad_s,
    ),
    real(
        "lower_omega_rad_s",
        "rad/s",
        Truth,
        "lower (road) wheel speed w2",
        |r| r.sample.truth.lower_omega_rad_s,
    ),
    real("upper_angle_rad", "rad", Truth, "upper wheel angle", |r| {
        r.sample.truth.upper_angle_rad
    }),
    real("lower_angle_rad", "rad", Truth, "road wheel angle", |r| {
        r.sample.truth.lower_angle_rad
    }),
    real("road_speed_m_s", "m/s", Truth, "road speed r2 w2", |r| {
        r.sample.truth.road_speed_m_s
    }),
    real(
        "v_rel_m_s",
        "m/s",
        Truth,
        "relative speed r2 w2 - r1 w1",
        |r| r.sample.truth.v_rel_m_s,
    ),
    real("slip", "1", Truth, "true slip, Eq. (7)", |r| {
        r.sample.truth.slip
    }),
    real(
        "bristle_z_m",
        "m",
        Truth,
        "LuGre bristle deflection z",
        |r| r.sample.truth.bristle_z_m,
    ),
    real(
        "mu",
        "1",
        Truth,
        "instantaneous friction, Eq. (2) / Fn",
        |r| r.sample.truth.mu,
    ),
    real(
        "mu_sched_true",
        "1",
        Truth,
        "true scheduling friction mu(lambda*, v, alpha)",
        |r| r.true_mu_sched,
    ),
    real(
        "normal_force_n",
        "N",
        Truth,
        "normal force Fn, Eq. (8)",
        |r| r.sample.truth.normal_force_n,
    ),
    real(
        "brake_capacity_nm",
        "N m",
        Truth,
        "brake torque capacity M (actuator state)",
        |r| r.sample.truth.brake_capacity_nm,
    ),
    real(
        "brake_torque_nm",
        "N m",
        Truth,
        "brake torque transmitted",
        |r| r.sample.truth.brake_torque_nm,
    ),
    real("motor_torque_nm", "N m", Truth, "drive-motor torque", |r| {
        r.sample.truth.motor_torque_nm
    }),
    real(
        "alpha_true",
        "1",
        Truth,
        "patch-averaged road parameter alpha",
        |r| r.sample.truth.road_alpha,
    ),
    real(
        "road_distance_m",
        "m",
        Truth,
        "road-surface distance since the start",
        |r| r.sample.truth.road_distance_m,
    ),
    flag(
        "locked",
        Truth,
        "upper wheel held still by the brake",
        |r| r.sample.truth.locked,
    ),
    real(
        "kinetic_energy_j",
        "J",
        Truth,
        "kinetic energy of both wheels",
        |r| r.sample.truth.kinetic_energy_j,
    ),
    real(
        "tire_dissipated_j",
        "J",
        Truth,
        "energy dissipated by tire friction since the start",
        |r| r.sample.truth.tire_dissipated_j,
    ),
    real(
        "brake_dissipated_j",
        "J",
        Truth,
        "energy dissipated by the brake since the start",
        |r| r.sample.truth.brake_dissipated_j,
    ),
    real(
        "bearing_dissipated_j",
        "J",
        Truth,
        "energy dissipated by the bearings since the start",
        |r| r.sample.truth.bearing_dissipated_j,
    ),
    real(
        "motor_work_j",
        "J",
        Truth,
        "work of the drive motor since the start",
        |r| r.sample.truth.motor_work_j,
    ),
    flag(
        "command_rejected",
        Truth,
        "the tick's command was not finite and was replaced",
        |r| r.sample.truth.command_rejected,
    ),
    flag(
        "lever_guard",
        Truth,
        "the lever denominator of Eq. (8) was clamped",
        |r| r.sample.truth.lever_guard,
    ),
    // --- measurement
    count(
        "upper_counts",
        Measurement,
        "upper-wheel encoder count",
        |r| r.sample.measured.upper_counts,
    ),
    count(
        "lower_counts",
        Measurement,
        "road-wheel encoder count",
        |r| r.sample.measured.lower_counts,
    ),
    real(
        "upper_speed_meas_rad_s",
        "rad/s",
        Measurement,
        "upper-wheel speed by differencing the counts over the tick",
        |r| r.sample.measured.upper_speed_rad_s,
    ),
    real(
        "lower_speed_meas_rad_s",
        "rad/s",
        Measurement,
        "road-wheel speed by differencing the counts over the tick",
        |r| r.sample.measured.lower_speed_rad_s,
    ),
    // --- what reached the controller
    flag(
        "delivered",
        Input,
        "the link delivered a sample to the controller this tick",
        |r| r.delivered.is_some(),
    ),
    unsigned("in_tick", "1", Input, "tick of the delivered sample", |r| {
        r.delivered.map_or(0, |i| i.tick)
    }),
    count("in_upper_counts", Input, "delivered upper count", |r| {
        r.delivered.map_or(0, |i| i.upper_counts)
    }),
    count(
        "in_lower_counts",
        Input,
        "delivered road-wheel count",
        |r| r.delivered.map_or(0, |i| i.lower_counts),
    ),
    flag("in_brake_request", Input, "delivered brake request", |r| {
        r.delivered.is_some_and(|i| i.brake_request)
    }),
    real(
        "in_true_mu",
        "1",
        Input,
        "delivered true friction (oracle)",
        |r| input(r, |i| i.true_mu),
    ),
    // --- controller outputs
    real(
        "duty",
        "1",
        Control,
        "brake PWM duty for the next tick",
        |r| r.outputs.duty,
    ),
    real(
        "torque_cmd_nm",
        "N m",
        Control,
        "commanded brake torque before the actuator inverse",
        |r| r.outputs.torque_cmd_nm,
    ),
    real(
        "torque_ff_nm",
        "N m",
        Control,
        "feedforward tau* of Eq. (15), ramped",
        |r| r.outputs.torque_ff_nm,
    ),
    real("slip_hat", "1", Control, "estimated slip", |r| {
        r.outputs.slip_hat
    }),
    real("slip_ref", "1", Control, "slip reference", |r| {
        r.outputs.slip_ref
    }),
    real("mu_hat", "1", Control, "scheduling friction used", |r| {
        r.outputs.mu_hat
    }),
    real("alpha_hat", "1", Control, "road parameter estimate", |r| {
        r.outputs.alpha_hat
    }),
    real(
        "road_speed_hat_m_s",
        "m/s",
        Control,
        "estimated road speed",
        |r| r.outputs.road_speed_hat_m_s,
    ),
    real(
        "gain_integral",
        "N m/s",
        Control,
        "gain on the slip integral x1",
        |r| r.outputs.gain[0],
    ),
    real("gain_slip", "N m", Control, "gain on the slip error", |r| {
        r.outputs.gain[1]
    }),
    real(
        "gain_torque",
        "1",
        Control,
        "gain on the torque deviation",
        |r| r.outputs.gain[2],
    ),
    real(
        "integral_s",
        "s",
        Control,
        "integral of the slip error x1",
        |r| r.outputs.integral_s,
    ),
    unsigned(
        "phase",
        "1",
        Control,
        "controller phase: 0 idle, 1 braking, 2 released below the cut-off, 3 fallback law (a supervision check tripped)",
        |r| u64::from(r.outputs.phase as u8),
    ),
    flag("saturated", Control, "torque command at a limit", |r| {
        r.outputs.flags.saturated
    }),
    flag(
        "clamped",
        Control,
        "a scheduling parameter was clamped",
        |r| r.outputs.flags.clamped,
    ),
    flag(
        "estimator_degraded",
        Control,
        "estimator degraded: last good schedule held",
        |r| r.outputs.flags.estimator_degraded,
    ),
    flag(
        "stale_input",
        Control,
        "the input tick did not advance by one",
        |r| r.outputs.flags.stale_input,
    ),
    flag(
        "non_finite",
        Control,
        "a non-finite value was replaced",
        |r| r.outputs.flags.non_finite,
    ),
    flag(
        "below_cutoff",
        Control,
        "released below the cut-off speed",
        |r| r.outputs.flags.below_cutoff,
    ),
    flag(
        "gain_held",
        Control,
        "the schedule failed: last gain held",
        |r| r.outputs.flags.gain_held,
    ),
    flag(
        "law_invalid",
        Control,
        "the law's command was invalid: the safe action ran",
        |r| r.outputs.flags.law_invalid,
    ),
    flag("fault", Control, "any fault flag (Flags::fault)", |r| {
        r.outputs.flags.fault()
    }),
    // --- schedule
    real(
        "theta1",
        "rad/s",
        Schedule,
        "theta1 = omega2 (before clamping)",
        |r| r.outputs.theta[0],
    ),
    real("theta2", "1/m", Schedule, "theta2 = S(mu), Eq. (13)", |r| {
        r.outputs.theta[1]
    }),
    real(
        "theta3",
        "1/(N m s^3)",
        Schedule,
        "theta3 = omega2 g*(S), g* = C3 S + C4 (ERRATA 7)",
        |r| r.outputs.theta[2],
    ),
    real(
        "theta4",
        "rad/s^2",
        Schedule,
        "theta4 = d omega2 / dt",
        |r| r.outputs.theta[3],
    ),
    real("theta5", "1/(m s)", Schedule, "theta5 = dS/dt", |r| {
        r.outputs.theta[4]
    }),
    real(
        "theta6",
        "1/(N m s^4)",
        Schedule,
        "theta6 = d theta3 / dt",
        |r| r.outputs.theta[5],
    ),
    // --- estimator report
    real("est_alpha", "1", Estimator, "alpha_hat", |r| {
        est(r, |e| e.road_alpha)
    }),
    real(
        "est_alpha_std",
        "1",
        Estimator,
        "standard deviation of alpha_hat",
        |r| est(r, |e| e.road_alpha_std),
    ),
    real(
        "est_mu_sched",
        "1",
        Estimator,
        "scheduling friction mu(lambda*, v_hat, alpha_hat)",
        |r| est(r, |e| e.scheduling_mu),
    ),
    real(
        "est_mu_inst",
        "1",
        Estimator,
        "instantaneous friction of the estimated state, Eq. (2)",
        |r| est(r, |e| e.instantaneous_mu),
    ),
    real("est_slip", "1", Estimator, "slip estimate, Eq. (7)", |r| {
        est(r, |e| e.slip)
    }),
    real(
        "est_normal_force_n",
        "N",
        Estimator,
        "normal force of the estimated state, Eq. (8)",
        |r| est(r, |e| e.normal_force_n),
    ),
    real(
        "est_lower_accel_rad_s2",
        "rad/s^2",
        Estimator,
        "road-wheel acceleration of the estimated state, Eq. (6)",
        |r| est(r, |e| e.lower_accel_rad_s2),
    ),
    real(
        "est_bristle_z_m",
        "m",
        Estimator,
        "estimated bristle deflection",
        |r| est(r, |e| e.state.bristle_z_m),
    ),
    real(
        "est_upper_omega_rad_s",
        "rad/s",
        Estimator,
        "estimated upper wheel speed",
        |r| est(r, |e| e.state.upper_omega_rad_s),
    ),
    real(
        "est_lower_omega_rad_s",
        "rad/s",
        Estimator,
        "estimated road wheel speed",
        |r| est(r, |e| e.state.lower_omega_rad_s),
    ),
    real(
        "est_brake_torque_nm",
        "N m",
        Estimator,
        "estimated brake torque capacity M",
        |r| est(r, |e| e.state.brake_torque_nm),
    ),
    real(
        "est_upper_angle_rad",
        "rad",
        Estimator,
        "estimated upper wheel angle",
        |r| est(r, |e| e.state.upper_angle_rad),
    ),
    real(
        "est_lower_angle_rad",
        "rad",
        Estimator,
        "estimated road wheel angle",
        |r| est(r, |e| e.state.lower_angle_rad),
    ),
    real(
        "est_var_z",
        "m^2",
        Estimator,
        "covariance diagonal: z",
        |r| est_var(r, IDX_Z),
    ),
    real(
        "est_var_upper_omega",
        "rad^2/s^2",
        Estimator,
        "covariance diagonal: omega1",
        |r| est_var(r, IDX_W1),
    ),
    real(
        "est_var_lower_omega",
        "rad^2/s^2",
        Estimator,
        "covariance diagonal: omega2",
        |r| est_var(r, IDX_W2),
    ),
    real(
        "est_var_alpha",
        "1",
        Estimator,
        "covariance diagonal: alpha",
        |r| est_var(r, IDX_ALPHA),
    ),
    real(
        "est_var_torque",
        "N^2 m^2",
        Estimator,
        "covariance diagonal: M",
        |r| est_var(r, IDX_TORQUE),
    ),
    real(
        "est_var_upper_angle",
        "rad^2",
        Estimator,
        "covariance diagonal: theta1",
        |r| est_var(r, IDX_TH1),
    ),
    real(
        "est_var_lower_angle",
        "rad^2",
        Estimator,
        "covariance diagonal: theta2",
        |r| est_var(r, IDX_TH2),
    ),
    real(
        "est_nis",
        "1",
        Estimator,
        "NIS of the measurement update (NaN without one this tick)",
        |r| r.estimator.and_then(|e| e.nis).unwrap_or(f64::NAN),
    ),
    flag(
        "est_initializing",
        Estimator,
        "the filter is not running yet",
        |r| est_flag(r, |e| e.health.initializing),
    ),
    flag(
        "est_input_rejected",
        Estimator,
        "non-finite duty rejected",
        |r| est_flag(r, |e| e.health.input_rejected),
    ),
    flag(
        "est_measurement_rejected",
        Estimator,
        "measurement update skipped or gated out",
        |r| est_flag(r, |e| e.health.measurement_rejected),
    ),
    flag(
        "est_predict_failed",
        Estimator,
        "predict step failed",
        |r| est_flag(r, |e| e.health.predict_failed),
    ),
    flag("est_update_failed", Estimator, "update step failed", |r| {
        est_flag(r, |e| e.health.update_failed)
    }),
    flag(
        "est_covariance_repaired",
        Estimator,
        "a covariance needed symmetrization or jitter",
        |r| est_flag(r, |e| e.health.covariance_repaired),
    ),
    flag(
        "est_covariance_reset",
        Estimator,
        "the covariance was reset after a failure",
        |r| est_flag(r, |e| e.health.covariance_reset),
    ),
    flag(
        "est_alpha_at_bound",
        Estimator,
        "alpha_hat on a box bound",
        |r| est_flag(r, |e| e.health.alpha_at_bound),
    ),
    flag(
        "est_wheel_locked",
        Estimator,
        "estimated upper wheel locked",
        |r| est_flag(r, |e| e.health.wheel_locked),
    ),
    flag(
        "est_encoder_fault",
        Estimator,
        "the encoder looks broken",
        |r| est_flag(r, |e| e.health.encoder_fault),
    ),
    flag("est_degraded", Estimator, "any degraded health flag", |r| {
        est_flag(r, |e| e.health.degraded())
    }),
    // --- timing
    unsigned(
        "step_ns",
        "ns",
        Timing,
        "wall time of Controller::step (0 when it did not run)",
        |r| r.step_ns,
    ),
    unsigned(
        "late_ns",
        "ns",
        Timing,
        "how late the wall-clock pacer woke (0 when not paced)",
        |r| r.late_ns,
    ),
];

/// The field called `name`.
pub fn field(name: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.name == name)
}

/// The fields of one group, in table order.
pub fn group(group: Group) -> impl Iterator<Item = &'static Field> {
    FIELDS.iter().filter(move |f| f.group == group)
}

/// An unknown column name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown telemetry field '{0}'")]
pub struct UnknownField(pub String);

/// A selection of fields, in order: the columns of one table.
#[derive(Debug, Clone)]
pub struct Columns(Vec<&'static Field>);

impl Columns {
    /// The fields named, in that order.
    pub fn named(names: &[&str]) -> Result<Self, UnknownField> {
        names
            .iter()
            .map(|n| field(n).ok_or_else(|| UnknownField((*n).to_string())))
            .collect::<Result<Vec<_>, _>>()
            .map(Self)
    }

    /// Every field.
    pub fn all() -> Self {
        Self(FIELDS.iter().collect())
    }

    /// The fields, in order.
    pub fn fields(&self) -> &[&'static Field] {
        &self.0
    }

    /// The closed-loop trajectory of `absrig run --csv` (and of the replay test).
    pub fn closed_loop() -> Self {
        Self::known(CLOSED_LOOP)
    }

    /// The trajectory of `absrig open-loop --csv`.
    pub fn open_loop() -> Self {
        Self::known(OPEN_LOOP)
    }

    /// The trajectory of `absrig estimate --csv`.
    pub fn estimate() -> Self {
        Self::known(ESTIMATE)
    }

    /// The header line (names joined by commas, no newline).
    pub fn header(&self) -> String {
        self.0.iter().map(|f| f.name).collect::<Vec<_>>().join(",")
    }

    fn known(names: &[&str]) -> Self {
        Self(
            names
                .iter()
                .filter_map(|n| field(n))
                .collect::<Vec<&'static Field>>(),
        )
    }
}

/// Columns of `absrig run --csv`.
pub const CLOSED_LOOP: &[&str] = &[
    "time_s",
    "duty",
    "slip",
    "slip_hat",
    "slip_ref",
    "road_speed_m_s",
    "upper_omega_rad_s",
    "lower_omega_rad_s",
    "mu",
    "mu_sched_true",
    "mu_hat",
    "alpha_true",
    "alpha_hat",
    "brake_torque_nm",
    "torque_cmd_nm",
    "torque_ff_nm",
    "normal_force_n",
    "locked",
    "saturated",
    "clamped",
];

/// Columns of `absrig open-loop --csv`.
pub const OPEN_LOOP: &[&str] = &[
    "time_s",
    "duty_applied",
    "upper_omega_rad_s",
    "lower_omega_rad_s",
    "road_speed_m_s",
    "slip",
    "mu",
    "normal_force_n",
    "brake_capacity_nm",
    "brake_torque_nm",
    "alpha_true",
    "road_distance_m",
    "locked",
    "upper_counts",
    "lower_counts",
    "upper_speed_meas_rad_s",
    "lower_speed_meas_rad_s",
];

/// Columns of `absrig estimate --csv`.
pub const ESTIMATE: &[&str] = &[
    "time_s",
    "alpha_true",
    "est_alpha",
    "est_alpha_std",
    "mu_sched_true",
    "est_mu_sched",
    "mu",
    "est_mu_inst",
    "slip",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_every_table_resolves() {
        for (i, a) in FIELDS.iter().enumerate() {
            assert!(
                FIELDS[i + 1..].iter().all(|b| b.name != a.name),
                "{} twice",
                a.name
            );
            assert!(!a.doc.is_empty() && !a.unit.is_empty(), "{}", a.name);
        }
        for table in [CLOSED_LOOP, OPEN_LOOP, ESTIMATE] {
            let cols = Columns::named(table).unwrap();
            assert_eq!(cols.fields().len(), table.len());
        }
        assert!(Columns::named(&["nope"]).is_err());
        assert_eq!(
            Columns::closed_loop().header(),
            "time_s,duty,slip,slip_hat,slip_ref,road_speed_m_s,upper_omega_rad_s,lower_omega_rad_s,mu,mu_sched_true,mu_hat,alpha_true,alpha_hat,brake_torque_nm,torque_cmd_nm,torque_ff_nm,normal_force_n,locked,saturated,clamped"
        );
    }
}

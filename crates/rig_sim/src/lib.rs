//! # Simulator of the two-wheel ABS laboratory rig
//!
//! A deterministic, sans-I/O simulation of the Inteco "ABS laboratory setup" of the seed
//! paper (sections 2 and 3.2, Eq. 5-8): the upper (car) wheel with its disc brake, the lower
//! (road) wheel with its drive motor, the balance lever, LuGre tire friction with a road
//! parameter alpha, and the two encoders. Rig figures and pitfalls: `shared/seed/ERRATA.md`
//! (the rig table, items 4, 8, 12, 13, 15, 16).
//!
//! * [`Simulator::step`] advances one control tick: `&Command -> Sample`, where the sample
//!   separates what the rig measures ([`Measurement`]: encoder counts and differenced speeds)
//!   from the simulator's truth ([`Truth`]).
//! * [`PlantParams`] is the plant's own parameter set, kept apart from what estimators and
//!   controllers carry. [`Scenario`] files (TOML) hold the initial speed, road profile, stop
//!   conditions, plant overrides and plant faults ([`faults`]: the actuator, brake and road
//!   wheel ones act in the simulator, [`Simulator::with_faults`]); [`Scenario::builtin`] gives `dry`, `wet`, `frozen`,
//!   `wet-to-frozen` and `frozen-to-wet`.
//! * [`Command::ideal_slip`] and [`Simulator::engage_ideal_slip`] hold the slip at exactly a
//!   given value with an ideal brake without lag or saturation (the tire still follows the
//!   LuGre dynamics and the lever Eq. (8)): the reference stop of an ABS controller.
//!
//! The simulator advances one tick per call and never loops on its own: runs (constant duty,
//! ideal slip, closed loop) are driven by the engine of the `rig_loop` crate, which depends on
//! this one.
//!
//! Sign convention: that of `lugre` (`v_rel = r2 w2 - r1 w1 >= 0` and `mu >= 0` in braking),
//! with Eq. (5), (6), (8) as printed (ERRATA 4).
//!
//! Determinism: transcendental functions come from the pure-Rust `libm` crate, like the
//! `no_std` crates, not from the platform's C library (whose `exp`, `sin`, `log` may pick
//! CPU-specific code paths that differ in the last bit). The same seed therefore gives the
//! same run on every machine, which the replay tests rely on.
#![deny(missing_docs)]

pub mod faults;
pub mod fmt;
mod params;
mod rng;
mod road;
mod scenario;
mod sim;

pub use faults::{FaultKindName, FaultSpec, PlantFault, PlantFaultKind, Wheel};
pub use params::{
    ActuatorParams, DEFAULT_PERIOD_S, DEFAULT_SUBSTEPS, ENCODER_NOISE_STREAM, FrictionParams,
    NoiseParams, PlantParams, Range, RigParams, SensorParams, plant_ranges, ranges, validate_rig,
};
pub use rng::SplitMix64;
pub use road::{RoadChange, RoadProfile, RoadTransition};
pub use scenario::{BUILTIN_SCENARIOS, Scenario, StopSpec};
pub use sim::{
    Command, Drive, FreeRolling, InitialState, Measurement, Sample, Simulator, StopConditions,
    StopReason, Truth,
};

/// An unusable parameter or scenario. Messages name the key, the value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A number outside its allowed range (NaN and infinities included).
    #[error("{key} = {}: outside the allowed range {allowed}", fmt::number(*.value))]
    OutOfRange {
        /// Dotted key, e.g. `rig.upper_inertia_kg_m2`.
        key: String,
        /// Offending value.
        value: f64,
        /// Allowed range, e.g. `(0, 10]`.
        allowed: String,
    },
    /// A key whose value is not allowed for another reason.
    #[error("{key}: {message}")]
    Invalid {
        /// Dotted key.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The LuGre parameter set is invalid.
    #[error("friction.lugre.{message}")]
    Friction {
        /// The LuGre crate's message (names the field).
        message: String,
    },
    /// The grippiest road of the scenario needs more friction than the lever of Eq. (8)
    /// takes: `mu_static / alpha + sigma2 v0` (the sliding friction at the initial speed
    /// `v0`) must stay within `0.9 tan(phi)`, where `sin phi - mu cos phi` keeps 10% of
    /// `sin phi` (the lever turns singular at `mu = tan phi`).
    #[error(
        "{road_key} = {}: this road needs friction up to mu = {} (mu_static / alpha + sigma2 v \
         at the initial speed), but the lever of Eq. (8) at {lever_key} = {} turns singular at \
         mu = tan(phi) = {} and takes mu up to 0.9 tan(phi) = {}: {}",
        fmt::number(*.alpha),
        fmt::number(round_sig(*.mu_needed, 3, f64::round)),
        fmt::number(*.angle_deg),
        fmt::number(round_sig(.angle_deg.to_radians().tan(), 3, f64::round)),
        fmt::number(round_sig(0.9 * .angle_deg.to_radians().tan(), 3, f64::round)),
        lever_remedy(*.alpha_min, *.angle_min_deg, .lever_key, .mu_static_key)
    )]
    LeverSingular {
        /// The grippiest road's key (`road.initial_alpha`, `road.changes[i].alpha`).
        road_key: String,
        /// Its alpha.
        alpha: f64,
        /// The friction it needs.
        mu_needed: f64,
        /// The lever angle's key, as written (`plant.rig.lever_angle_deg`).
        lever_key: String,
        /// The lever angle (degrees).
        angle_deg: f64,
        /// `mu_static`'s key, as written.
        mu_static_key: String,
        /// The smallest alpha this rig takes (infinite if none).
        alpha_min: f64,
        /// The smallest lever angle that takes this road (degrees; NaN if none).
        angle_min_deg: f64,
    },
    /// A value of the plant parameter file that a scenario names (`rig_file`) is invalid.
    #[error("{path}: {error}")]
    RigFile {
        /// The file, as the scenario names it.
        path: String,
        /// What is wrong (keys as written in that file).
        error: Box<ConfigError>,
    },
    /// The TOML text could not be parsed (unknown key, wrong type, syntax).
    #[error("{path}: {message}")]
    Toml {
        /// File name (or `<string>`).
        path: String,
        /// The parser's message (names the key and the line), bounded ([`fmt::toml_error`]).
        message: String,
    },
    /// The file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// File name.
        path: String,
        /// The OS's message.
        message: String,
    },
    /// Unknown built-in scenario name.
    #[error("unknown scenario '{}': use a built-in name ({}) or a .toml file", fmt::cut(.name, fmt::ECHO_MAX_CHARS), BUILTIN_SCENARIOS.join(", "))]
    UnknownScenario {
        /// The name given.
        name: String,
    },
}

/// `x` rounded to `digits` significant digits by `round` (`f64::ceil` for a bound that must
/// pass, `f64::round` for a figure in a message).
pub(crate) fn round_sig(x: f64, digits: i32, round: fn(f64) -> f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    round(x * scale) / scale
}

/// What to change when the lever does not take the grippiest road.
fn lever_remedy(
    alpha_min: f64,
    angle_min_deg: f64,
    lever_key: &str,
    mu_static_key: &str,
) -> String {
    let alpha = if alpha_min <= lugre::ALPHA_MAX {
        format!("use alpha >= {} on this rig", fmt::number(alpha_min))
    } else {
        format!(
            "no alpha in [{}, {}] is possible on this rig",
            fmt::number(lugre::ALPHA_MIN),
            fmt::number(lugre::ALPHA_MAX)
        )
    };
    let angle = if angle_min_deg <= ranges::LEVER_ANGLE_DEG.hi {
        format!(", or {lever_key} >= {}", fmt::number(angle_min_deg))
    } else {
        String::new()
    };
    format!("{alpha}{angle}, or a lower {mu_static_key}")
}

//! # The rig's equations
//!
//! `#![no_std]`, no `alloc`, `f64`, transcendental functions through [`libm`] (so that the
//! host and a microcontroller compute the same bits). The equations of the Inteco two-wheel
//! ABS rig that the plant (`rig_sim`), the road estimator and controller (`abs_rt`), the
//! offline synthesis (`lmi_offline`) and the closed-loop tools (`rig_loop`) all use, written
//! once, as pure functions over parameter structs. Each owner keeps its own parameter
//! values (a scenario can give the estimator a rig that differs from the simulated one);
//! only the equations are shared.
//!
//! ## Sign convention
//!
//! That of `lugre` (ERRATA 4): `v_rel = r2 w2 - r1 w1 >= 0` in braking, slip
//! `lambda = v_rel / (r2 w2)` (Eq. 7), friction coefficient `mu >= 0` in braking, and
//! Eq. (5), (6), (8), (13) as printed. Wheel speeds are rad/s, forward positive.
//!
//! ## Contents
//!
//! * [`RigMechanics`]: radii, inertias, bearings, lever (the documented rig:
//!   [`RigMechanics::INTECO`]); the bearing torques of Eq. (5), (6), the lever's `sin`/`cos`,
//!   the static normal force, the constants of Eq. (17) ([`RigMechanics::slip_constants`]).
//! * [`Lever`]: the lever of Eq. (8) and (13) with its `sin phi`, `cos phi` precomputed; the
//!   guarded denominator of Eq. (8) ([`Lever::denominator`], a [`LeverDenominator`]) and
//!   `S(mu)` of Eq. (13) ([`Lever::s_of_mu`]).
//! * [`RigModel`]: a rig with its lever and reciprocal inertias precomputed; the normal force
//!   of Eq. (8), the wheel accelerations of Eq. (5), (6), and the [`WheelLoads`] with the
//!   brake turning ([`RigModel::turning_loads`]) or holding the wheel still
//!   ([`RigModel::locked_loads`], ERRATA 12).
//! * [`BrakeActuator`]: the brake's first-order lag and static map `b(u)` (ERRATA 13, rig
//!   table), its inverse, and the exact lag factors over a step ([`ActuatorLag`]).
//! * [`SlipConstants`]: the slip dynamics of Eq. (10)-(12) written with the constants of
//!   Eq. (17) (ERRATA 7): the input function `g(lambda)`, and the equilibrium torque of
//!   Eq. (15) with the sign of ERRATA 5.
//!
//! ## Names (ERRATA 14)
//!
//! `lever_length_m` is the lever `L` of Eq. (8), (13) (not the contact patch of Eq. 4),
//! `lever_angle_deg` its angle phi (the paper's theta, not the scheduling parameters), and
//! [`SlipConstants::input_gain`] the input function `g` of Eq. (12) (not the Stribeck curve).
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

mod actuator;
mod lanes;
mod loads;
mod mechanics;
mod slip;

pub use actuator::{ActuatorLag, BrakeActuator};
pub use loads::{RigModel, WheelLoads};
pub use mechanics::{LEVER_FLOOR_FRACTION, Lever, LeverDenominator, RigMechanics};
pub use slip::SlipConstants;

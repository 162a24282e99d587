"""The telemetry of one run as numpy arrays: :class:`Run`."""

from __future__ import annotations

from typing import Any, Iterator

import numpy as np
import numpy.typing as npt

Float64Array = npt.NDArray[np.float64]
Int64Array = npt.NDArray[np.int64]
UInt64Array = npt.NDArray[np.uint64]
BoolArray = npt.NDArray[np.bool_]


class Run:
    """One run: every telemetry column as a 1-D numpy array, plus its summary.

    The columns are the fields of ``rig_loop::fields::FIELDS`` (see :func:`absrig.fields`
    for each one's unit, channel and meaning), one element per control tick of
    ``period_s`` = 1 ms: ``time_s`` is the time base (s, the end of each tick, brake onset
    at 0), ``tick`` its integer count. Units are SI (``[1]`` marks a dimensionless value or
    a flag). Reach a column as an attribute (``run.slip``) or by name (``run["slip"]``).
    Where a part did not run (no controller in open loop, nothing delivered on a tick),
    reals are NaN, counts 0 and flags False. ``step_ns`` and ``late_ns`` are wall-clock
    timings and differ from run to run; every other column is deterministic.

    Attributes:
        summary: the report of the command line for the same run, as ``json.loads`` gives
            it: ``absrig run --json`` for :func:`absrig.simulate`, ``absrig estimate --json``
            for :func:`absrig.estimate`.
        events: the run's discrete moments, in order: dicts with ``tick``, ``time_s`` (s),
            ``kind`` (``"brake request"``, ``"road change"``, ``"saturation start"``,
            ``"stop"``, ...) and, by kind, ``active`` (bool), ``boundary_time_s`` (s) and
            ``alpha_before`` (1), or ``reason``.
        warnings: the caveats found before the run (outside the controller's design box, a
            stop speed below its cut-off, a long run); also in ``summary["warnings"]``.
    """

    summary: dict[str, Any]
    events: list[dict[str, Any]]
    warnings: list[str]

    # One annotation per telemetry field, in table order (tests/test_api.py checks them
    # against absrig.fields()).
    tick: UInt64Array
    """tick of the rig (1 after the first step) [1] (rig/truth)."""
    time_s: Float64Array
    """time at the end of the tick, tick * T [s] (rig/truth)."""
    duty_applied: Float64Array
    """brake PWM duty held over the tick [1] (rig/truth)."""
    brake_request: BoolArray
    """the driver requested braking [1] (rig/truth)."""
    upper_omega_rad_s: Float64Array
    """upper (car) wheel speed w1 [rad/s] (rig/truth)."""
    lower_omega_rad_s: Float64Array
    """lower (road) wheel speed w2 [rad/s] (rig/truth)."""
    upper_angle_rad: Float64Array
    """upper wheel angle [rad] (rig/truth)."""
    lower_angle_rad: Float64Array
    """road wheel angle [rad] (rig/truth)."""
    road_speed_m_s: Float64Array
    """road speed r2 w2 [m/s] (rig/truth)."""
    v_rel_m_s: Float64Array
    """relative speed r2 w2 - r1 w1 [m/s] (rig/truth)."""
    slip: Float64Array
    """true slip, Eq. (7) [1] (rig/truth)."""
    bristle_z_m: Float64Array
    """LuGre bristle deflection z [m] (rig/truth)."""
    mu: Float64Array
    """instantaneous friction, Eq. (2) / Fn [1] (rig/truth)."""
    mu_sched_true: Float64Array
    """true scheduling friction mu(lambda*, v, alpha) [1] (rig/truth)."""
    normal_force_n: Float64Array
    """normal force Fn, Eq. (8) [N] (rig/truth)."""
    brake_capacity_nm: Float64Array
    """brake torque capacity M (actuator state) [N m] (rig/truth)."""
    brake_torque_nm: Float64Array
    """brake torque transmitted [N m] (rig/truth)."""
    motor_torque_nm: Float64Array
    """drive-motor torque [N m] (rig/truth)."""
    alpha_true: Float64Array
    """patch-averaged road parameter alpha [1] (rig/truth)."""
    road_distance_m: Float64Array
    """road-surface distance since the start [m] (rig/truth)."""
    locked: BoolArray
    """upper wheel held still by the brake [1] (rig/truth)."""
    kinetic_energy_j: Float64Array
    """kinetic energy of both wheels [J] (rig/truth)."""
    tire_dissipated_j: Float64Array
    """energy dissipated by tire friction since the start [J] (rig/truth)."""
    brake_dissipated_j: Float64Array
    """energy dissipated by the brake since the start [J] (rig/truth)."""
    bearing_dissipated_j: Float64Array
    """energy dissipated by the bearings since the start [J] (rig/truth)."""
    motor_work_j: Float64Array
    """work of the drive motor since the start [J] (rig/truth)."""
    command_rejected: BoolArray
    """the tick's command was not finite and was replaced [1] (rig/truth)."""
    lever_guard: BoolArray
    """the lever denominator of Eq. (8) was clamped [1] (rig/truth)."""
    upper_counts: Int64Array
    """upper-wheel encoder count [count] (rig/measurement)."""
    lower_counts: Int64Array
    """road-wheel encoder count [count] (rig/measurement)."""
    upper_speed_meas_rad_s: Float64Array
    """upper-wheel speed by differencing the counts over the tick [rad/s] (rig/measurement)."""
    lower_speed_meas_rad_s: Float64Array
    """road-wheel speed by differencing the counts over the tick [rad/s] (rig/measurement)."""
    delivered: BoolArray
    """the link delivered a sample to the controller this tick [1] (abs/input)."""
    in_tick: UInt64Array
    """tick of the delivered sample [1] (abs/input)."""
    in_upper_counts: Int64Array
    """delivered upper count [count] (abs/input)."""
    in_lower_counts: Int64Array
    """delivered road-wheel count [count] (abs/input)."""
    in_brake_request: BoolArray
    """delivered brake request [1] (abs/input)."""
    in_true_mu: Float64Array
    """delivered true friction (oracle) [1] (abs/input)."""
    duty: Float64Array
    """brake PWM duty for the next tick [1] (abs/control)."""
    torque_cmd_nm: Float64Array
    """commanded brake torque before the actuator inverse [N m] (abs/control)."""
    torque_ff_nm: Float64Array
    """feedforward tau* of Eq. (15), ramped [N m] (abs/control)."""
    slip_hat: Float64Array
    """estimated slip [1] (abs/control)."""
    slip_ref: Float64Array
    """slip reference [1] (abs/control)."""
    mu_hat: Float64Array
    """scheduling friction used [1] (abs/control)."""
    alpha_hat: Float64Array
    """road parameter estimate [1] (abs/control)."""
    road_speed_hat_m_s: Float64Array
    """estimated road speed [m/s] (abs/control)."""
    gain_integral: Float64Array
    """gain on the slip integral x1 [N m/s] (abs/control)."""
    gain_slip: Float64Array
    """gain on the slip error [N m] (abs/control)."""
    gain_torque: Float64Array
    """gain on the torque deviation [1] (abs/control)."""
    integral_s: Float64Array
    """integral of the slip error x1 [s] (abs/control)."""
    phase: UInt64Array
    """controller phase: 0 idle, 1 braking, 2 released below the cut-off, 3 fallback law (a supervision check tripped) [1] (abs/control)."""
    saturated: BoolArray
    """torque command at a limit [1] (abs/control)."""
    clamped: BoolArray
    """a scheduling parameter was clamped [1] (abs/control)."""
    estimator_degraded: BoolArray
    """estimator degraded: last good schedule held [1] (abs/control)."""
    stale_input: BoolArray
    """the input tick did not advance by one [1] (abs/control)."""
    non_finite: BoolArray
    """a non-finite value was replaced [1] (abs/control)."""
    below_cutoff: BoolArray
    """released below the cut-off speed [1] (abs/control)."""
    gain_held: BoolArray
    """the schedule failed: last gain held [1] (abs/control)."""
    law_invalid: BoolArray
    """the law's command was invalid: the safe action ran [1] (abs/control)."""
    fault: BoolArray
    """any fault flag (Flags::fault) [1] (abs/control)."""
    theta1: Float64Array
    """theta1 = omega2 (before clamping) [rad/s] (abs/schedule)."""
    theta2: Float64Array
    """theta2 = S(mu), Eq. (13) [1/m] (abs/schedule)."""
    theta3: Float64Array
    """theta3 = omega2 g*(S), g* = C3 S + C4 (ERRATA 7) [1/(N m s^3)] (abs/schedule)."""
    theta4: Float64Array
    """theta4 = d omega2 / dt [rad/s^2] (abs/schedule)."""
    theta5: Float64Array
    """theta5 = dS/dt [1/(m s)] (abs/schedule)."""
    theta6: Float64Array
    """theta6 = d theta3 / dt [1/(N m s^4)] (abs/schedule)."""
    est_alpha: Float64Array
    """alpha_hat [1] (abs/estimator)."""
    est_alpha_std: Float64Array
    """standard deviation of alpha_hat [1] (abs/estimator)."""
    est_mu_sched: Float64Array
    """scheduling friction mu(lambda*, v_hat, alpha_hat) [1] (abs/estimator)."""
    est_mu_inst: Float64Array
    """instantaneous friction of the estimated state, Eq. (2) [1] (abs/estimator)."""
    est_slip: Float64Array
    """slip estimate, Eq. (7) [1] (abs/estimator)."""
    est_normal_force_n: Float64Array
    """normal force of the estimated state, Eq. (8) [N] (abs/estimator)."""
    est_lower_accel_rad_s2: Float64Array
    """road-wheel acceleration of the estimated state, Eq. (6) [rad/s^2] (abs/estimator)."""
    est_bristle_z_m: Float64Array
    """estimated bristle deflection [m] (abs/estimator)."""
    est_upper_omega_rad_s: Float64Array
    """estimated upper wheel speed [rad/s] (abs/estimator)."""
    est_lower_omega_rad_s: Float64Array
    """estimated road wheel speed [rad/s] (abs/estimator)."""
    est_brake_torque_nm: Float64Array
    """estimated brake torque capacity M [N m] (abs/estimator)."""
    est_upper_angle_rad: Float64Array
    """estimated upper wheel angle [rad] (abs/estimator)."""
    est_lower_angle_rad: Float64Array
    """estimated road wheel angle [rad] (abs/estimator)."""
    est_var_z: Float64Array
    """covariance diagonal: z [m^2] (abs/estimator)."""
    est_var_upper_omega: Float64Array
    """covariance diagonal: omega1 [rad^2/s^2] (abs/estimator)."""
    est_var_lower_omega: Float64Array
    """covariance diagonal: omega2 [rad^2/s^2] (abs/estimator)."""
    est_var_alpha: Float64Array
    """covariance diagonal: alpha [1] (abs/estimator)."""
    est_var_torque: Float64Array
    """covariance diagonal: M [N^2 m^2] (abs/estimator)."""
    est_var_upper_angle: Float64Array
    """covariance diagonal: theta1 [rad^2] (abs/estimator)."""
    est_var_lower_angle: Float64Array
    """covariance diagonal: theta2 [rad^2] (abs/estimator)."""
    est_nis: Float64Array
    """NIS of the measurement update (NaN without one this tick) [1] (abs/estimator)."""
    est_initializing: BoolArray
    """the filter is not running yet [1] (abs/estimator)."""
    est_input_rejected: BoolArray
    """non-finite duty rejected [1] (abs/estimator)."""
    est_measurement_rejected: BoolArray
    """measurement update skipped or gated out [1] (abs/estimator)."""
    est_predict_failed: BoolArray
    """predict step failed [1] (abs/estimator)."""
    est_update_failed: BoolArray
    """update step failed [1] (abs/estimator)."""
    est_covariance_repaired: BoolArray
    """a covariance needed symmetrization or jitter [1] (abs/estimator)."""
    est_covariance_reset: BoolArray
    """the covariance was reset after a failure [1] (abs/estimator)."""
    est_alpha_at_bound: BoolArray
    """alpha_hat on a box bound [1] (abs/estimator)."""
    est_wheel_locked: BoolArray
    """estimated upper wheel locked [1] (abs/estimator)."""
    est_encoder_fault: BoolArray
    """the encoder looks broken [1] (abs/estimator)."""
    est_degraded: BoolArray
    """any degraded health flag [1] (abs/estimator)."""
    step_ns: UInt64Array
    """wall time of Controller::step (0 when it did not run) [ns] (abs/timing)."""
    late_ns: UInt64Array
    """how late the wall-clock pacer woke (0 when not paced) [ns] (abs/timing)."""

    def __init__(
        self,
        columns: dict[str, npt.NDArray[Any]],
        summary: dict[str, Any],
        events: list[dict[str, Any]],
        warnings: list[str],
    ) -> None:
        self._columns = columns
        self.summary = summary
        self.events = events
        self.warnings = warnings
        for name, values in columns.items():
            setattr(self, name, values)

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names, in table order."""
        return tuple(self._columns)

    def __getitem__(self, name: str) -> npt.NDArray[Any]:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(f"{name!r}: no such column (see Run.columns)") from None

    def __contains__(self, name: object) -> bool:
        return name in self._columns

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        """The number of ticks."""
        return len(self._columns["tick"])

    def to_dict(self) -> dict[str, npt.NDArray[Any]]:
        """The columns as a dict of arrays (for ``pandas.DataFrame(run.to_dict())``)."""
        return dict(self._columns)

    def __repr__(self) -> str:
        s = self.summary
        name = s.get("scenario", "?")
        who = s.get("controller") or s.get("command", "")
        return f"<absrig.Run {name!r} {who}: {len(self)} ticks, {len(self._columns)} columns>"

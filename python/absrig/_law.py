"""Your own controller: the slip-law protocol and its conformance check.

A slip law is any object with ``command(obs) -> float``; the controller of the rig (the same
estimator, supervision, fallback law, cut-off and output guarantees as for the built-ins)
calls it once per braking tick with an :class:`Observation` and turns the answer into the
brake's PWM duty. See :class:`SlipLaw` for what the object may declare.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

from . import _native

#: What a law sees on a braking tick (SI units; the names of :func:`absrig.fields` where a
#: field exists): ``tick``, ``time_s`` (s), ``period_s`` (s), ``braking_ticks``,
#: ``time_since_onset_s`` (s), ``onset`` (the estimated slip has not reached the target yet
#: in this brake application), ``slip_hat``, ``slip_ref``, ``target_slip``, ``ramp`` (the
#: start shaping's fraction, 0 to 1), ``est_upper_omega_rad_s``, ``est_lower_omega_rad_s``
#: (rad/s), ``road_speed_hat_m_s`` (m/s), ``est_lower_accel_rad_s2`` (rad/s^2),
#: ``alpha_hat``, ``mu_hat`` (the controller's scheduling friction), ``est_mu_inst``,
#: ``est_brake_torque_nm`` (N m), ``est_normal_force_n`` (N), ``last_duty`` (the duty the
#: controller commanded on the last tick), ``torque_least_nm``, ``torque_largest_nm`` (N m:
#: the brake torque the actuator models hold now), ``pending_impulse_nm_s`` (N m s),
#: ``max_torque_nm`` (N m) and ``in_true_mu`` (the plant's true scheduling friction;
#: simulation only).
Observation = _native.Observation


@runtime_checkable
class SlipLaw(Protocol):
    """The protocol of a slip law written in Python (a class that has these; no need to
    inherit from it).

    ``command(obs)`` returns the command for the next tick as a float: a brake torque in N m
    (clamped by the controller to ``[0, obs.max_torque_nm]``: saturation, flagged), or a duty
    in [0, 1] if ``command_unit = "duty"``. A non-finite command (or a duty outside [0, 1]) is
    answered with the controller's safe action for that tick, the fixed-gain LQ law of its
    fallback, flagged ``law_invalid`` and counted in ``summary["law_invalid_ticks"]``; the
    run goes on. An exception in :func:`absrig.simulate` stops the run after the tick and is
    raised with a note naming the tick; in a scorecard, a campaign or :func:`check_law` the
    law's runs go on with the safe action (without calling the law again) and the first
    exception is raised when they are done.

    Optional:
        reset(): called before each run and at each brake onset; afterwards the law must
            behave as when it was made (:func:`check_law` checks it).
        name (str): the name of its runs (default: the class name).
        supervised (bool, default True): False declares an unsupervised baseline, as the
            built-in ``none`` is: the supervision checks (brake work, encoders) and their
            fallback never take over; shown as ``summary["supervised"]``.
        mu_source (``"estimated"`` or ``"true"``, default ``"estimated"``): where
            ``obs.mu_hat`` comes from; ``"true"`` is the plant's friction, as for
            ``oracle`` (simulation only).
        command_unit (``"torque_nm"`` or ``"duty"``, default ``"torque_nm"``).

    Scorecards and campaigns copy the law (``copy.deepcopy``) for each run; a campaign on a
    Dask cluster sends it to the workers by pickle.
    """

    def command(self, obs: Any) -> float: ...


@dataclass
class LawCheck:
    """What :func:`check_law` found."""

    #: The law's name.
    law: str
    #: Every check: dicts with ``name``, ``violation`` (``None`` when it held, else one of
    #: ``"non-finite command"``, ``"coasting under a brake request"``, ``"state leaking from
    #: one run into the next"``, ``"no response to reset"``) and ``detail``.
    checks: list[dict[str, Any]]

    @property
    def violations(self) -> list[dict[str, Any]]:
        """The checks that failed."""
        return [c for c in self.checks if c["violation"] is not None]

    @property
    def passed(self) -> bool:
        """No check failed."""
        return not self.violations


def check_law(law: SlipLaw) -> LawCheck:
    """The conformance check of a law: it runs the law (a copy for each run) on the five
    built-in scenarios and on edge inputs (non-finite parts of the estimate, the wheels at a
    standstill, a saturated brake, the first tick of an application), twice on the same
    scenario, and after a ``reset()`` in the middle of a run, and names each violation:
    a non-finite command, coasting under a brake request (the brake released for 1 s or
    more while the road moves), state leaking from one run into the next, no response to
    reset. Takes a few seconds."""
    if not callable(getattr(law, "command", None)):
        raise TypeError(
            f"law = {law!r} ({type(law).__name__}): expected an object with a command(obs) "
            "method"
        )
    report = json.loads(_native.check_law(law))
    return LawCheck(law=report["law"], checks=report["checks"])


CommandUnit = Literal["torque_nm", "duty"]

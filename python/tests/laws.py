"""Slip laws written in Python for the tests: the built-in ``pi`` and ``none`` restated
with the same floating-point operations in the same order, and deliberately bad laws."""

from __future__ import annotations

import threading
from typing import Any


class PiLaw:
    """The built-in ``pi`` (``abs_rt::controller::PiLaw``): PI on the slip error, its gains
    scheduled with the road-wheel speed, with the LQ laws' anti-windup."""

    name = "py-pi"

    def __init__(
        self, kp_nm: float = 100.0, ki_nm_per_s: float = 800.0, reference_omega_rad_s: float = 140.0
    ) -> None:
        self.kp_nm = kp_nm
        self.ki_nm_per_s = ki_nm_per_s
        self.reference_omega_rad_s = reference_omega_rad_s
        self.integral_s = 0.0

    def reset(self) -> None:
        self.integral_s = 0.0

    def command(self, obs: Any) -> float:
        error = obs.slip_hat - obs.slip_ref
        scale = max(obs.est_lower_omega_rad_s, 1.0) / self.reference_omega_rad_s
        kp = self.kp_nm * scale
        ki = self.ki_nm_per_s * scale
        torque = -kp * error - ki * self.integral_s
        # conditional integration: not while saturated in the direction the error pushes
        high = torque >= obs.max_torque_nm
        low = torque <= 0.0
        if not ((high and error < 0.0) or (low and error > 0.0)):
            self.integral_s += error * obs.period_s
        return torque


class FullBrake:
    """The built-in ``none``: full duty, declared an unsupervised baseline."""

    name = "py-none"
    supervised = False
    command_unit = "duty"

    def command(self, obs: Any) -> float:
        return 1.0


class RaisesAt:
    """Brakes at 3 N m, then raises at tick ``tick``."""

    def __init__(self, tick: int) -> None:
        self.tick = tick

    def command(self, obs: Any) -> float:
        if obs.tick >= self.tick:
            raise ZeroDivisionError("the law's own bug")
        return 3.0


class NanAfter:
    """Brakes at 3 N m for ``ticks`` braking ticks, then answers NaN."""

    def __init__(self, ticks: int) -> None:
        self.ticks = ticks

    def command(self, obs: Any) -> float:
        return 3.0 if obs.braking_ticks < self.ticks else float("nan")


class Panics(PiLaw):
    """``pi`` with the extension's test hook: a Rust panic inside the law at tick 600."""

    _absrig_test_panic_at_tick = 600


class Unpicklable(PiLaw):
    """``pi`` holding a lock, which no pickler can send to a worker."""

    def __init__(self) -> None:
        super().__init__()
        self.lock = threading.Lock()


class Leaky(PiLaw):
    """``pi`` whose reset forgets the integral."""

    name = "leaky"

    def reset(self) -> None:
        pass


class Sleepy(FullBrake):
    """Full duty, 3 ms late every 100th tick."""

    name = "sleepy"
    supervised = True

    def command(self, obs: Any) -> float:
        if obs.tick % 100 == 0:
            import time

            time.sleep(0.003)
        return 0.6

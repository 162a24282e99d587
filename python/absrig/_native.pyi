"""Type stubs of the compiled module ``absrig._native`` (python/src/lib.rs). Use the
package's functions (``absrig.simulate``, ...) rather than these directly: they check
argument types, merge overrides and wrap the results."""

from typing import Any

import numpy as np
import numpy.typing as npt

#: Package version (``absrig --version``).
VERSION: str
#: Control period T of the rig loop (s).
PERIOD_S: float
#: Allowed range of the road parameter alpha (dimensionless).
ALPHA_MIN: float
ALPHA_MAX: float
#: Allowed range of the road speed of the friction curve (km/h).
SPEED_KMH_MIN: float
SPEED_KMH_MAX: float

class Observation:
    """What a Python slip law sees on a braking tick (SI units)."""

    tick: int
    time_s: float
    period_s: float
    braking_ticks: int
    time_since_onset_s: float
    onset: bool
    slip_hat: float
    slip_ref: float
    target_slip: float
    ramp: float
    est_upper_omega_rad_s: float
    est_lower_omega_rad_s: float
    road_speed_hat_m_s: float
    est_lower_accel_rad_s2: float
    alpha_hat: float
    mu_hat: float
    est_mu_inst: float
    est_brake_torque_nm: float
    est_normal_force_n: float
    last_duty: float
    torque_least_nm: float
    torque_largest_nm: float
    pending_impulse_nm_s: float
    max_torque_nm: float
    in_true_mu: float

def simulate(
    scenario: str | dict[str, Any],
    controller: Any = None,
    mcap: str | None = None,
    realtime: bool = False,
) -> tuple[dict[str, npt.NDArray[Any]], str, list[dict[str, Any]], list[str]]:
    """One closed-loop stop: (columns, ``absrig run --json`` text, events, warnings).
    ``controller``: a name, ``None``, or a law (an object with ``command(obs)``)."""

def estimate(
    scenario: str | dict[str, Any],
    duty: float,
    measure: str | None = None,
    model: str | None = None,
    initial_alpha: float | None = None,
) -> tuple[dict[str, npt.NDArray[Any]], str, list[dict[str, Any]], list[str]]:
    """Open-loop estimation: (columns, ``absrig estimate --json`` text, events, warnings)."""

def compare(
    scenarios: list[str | dict[str, Any]] | None = None, controllers: list[Any] | None = None
) -> str:
    """The ``absrig compare --json`` text; ``controllers``: names and laws mixed."""

def replay(path: str, controller: Any = None) -> str:
    """The ``absrig replay --json`` text of a log, with its built-in or a law."""

def check_law(law: Any) -> str:
    """The conformance report of a law as JSON text."""

def scenario_table(scenario: str) -> dict[str, Any]:
    """The TOML table of a built-in scenario or a scenario file."""

def friction_params() -> str:
    """``lugre::LugreParams::RIG`` as JSON text."""

def steady_state_mu(
    alpha: npt.NDArray[np.float64],
    speed_kmh: npt.NDArray[np.float64],
    slip: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """mu of 1-D inputs of a common length n or of length 1 (alpha 1, speed km/h, slip 1)."""

def peak(
    alpha: npt.NDArray[np.float64], speed_kmh: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(slip, mu) of the curve's peak, element by element."""

def fields() -> list[dict[str, str]]:
    """The telemetry fields: name, unit, group, doc, dtype."""

def groups() -> list[str]:
    """The channel groups, in channel order."""

def scenarios() -> list[str]:
    """The built-in scenario names."""

def controllers() -> list[str]:
    """The controller names."""

def road_presets() -> list[tuple[str, float, float]]:
    """Table 2: (name, alpha, mu at slip 0.2 and 50 km/h)."""

def _panic_for_tests() -> None:
    """Panics in Rust: raises RuntimeError."""

def campaign_spec(path: str | None = None) -> tuple[str, str]:
    """The spec's text and origin (the built-in default for ``None``), checked."""
def campaign_rows(
    spec_text: str,
    origin: str,
    seed: int,
    indices: list[int],
    jobs: int = 1,
    controllers: list[Any] | None = None,
) -> str:
    """Runs these indices; their rows as JSON lines (GIL released)."""
def campaign_summary(spec_text: str, origin: str, seed: int, rows_jsonl: str) -> str:
    """The ``absrig campaign --json`` report of these rows."""

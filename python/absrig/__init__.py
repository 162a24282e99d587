"""absrig: anti-lock braking research on the simulated two-wheel laboratory rig.

Python bindings of the Rust workspace (``absrig._native``, pyo3): closed-loop stops with
every controller (:func:`simulate`), the open-loop road estimation (:func:`estimate`), the
scorecard (:func:`compare`), robustness campaigns, on a Dask cluster if given one
(:func:`campaign`), the LuGre friction curve (:func:`steady_state_mu`,
:func:`peak_slip`), MCAP telemetry logs (:func:`read_log`) and the paper's figures
(``python -m absrig.figures --out DIR``), and your own controllers: any object with
``command(obs)`` runs in the same controller, on the same rig, scorecard and campaign as the
built-ins (:class:`SlipLaw`, :func:`check_law`, :func:`replay`). Results are numpy arrays over 1 ms ticks, SI
units, and the summaries are the command line's ``--json`` reports.

>>> import absrig
>>> run = absrig.simulate("wet")
>>> round(run.summary["stop_distance_m"], 3)
18.561
>>> float(run.slip[-1]) < 0.25
True
"""

from ._api import (
    Scorecard,
    compare,
    replay,
    controllers,
    estimate,
    fields,
    friction_params,
    load_scenario,
    peak_slip,
    road_presets,
    scenarios,
    simulate,
    steady_state_mu,
)
from ._campaign import CampaignResult, campaign
from ._law import LawCheck, Observation, SlipLaw, check_law
from ._log import CHANNEL_TOPICS, EVENTS_TOPIC, Log, LogError, read_log
from ._native import PERIOD_S, VERSION
from ._result import Run

#: The package version: that of the Rust workspace, as ``absrig --version`` prints it.
__version__: str = VERSION

__all__ = [
    "CHANNEL_TOPICS",
    "CampaignResult",
    "EVENTS_TOPIC",
    "PERIOD_S",
    "LawCheck",
    "Log",
    "LogError",
    "Observation",
    "Run",
    "Scorecard",
    "SlipLaw",
    "__version__",
    "campaign",
    "check_law",
    "compare",
    "controllers",
    "estimate",
    "fields",
    "friction_params",
    "load_scenario",
    "peak_slip",
    "read_log",
    "replay",
    "road_presets",
    "scenarios",
    "simulate",
    "steady_state_mu",
]

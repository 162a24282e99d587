"""The steady-state LuGre friction in plain numpy: an independent implementation of the
formula of ``lugre::steady_state_mu`` (corrected Eq. 4, ERRATA 1), for the tests (values)
and the benchmark (speed).

    mu = sgn(v_rel) (g / alpha) [1 + Z (exp(-1/Z) - 1)] + sigma2 v_rel
    Z = g (1 - lambda) / (alpha sigma0 L lambda),  v_rel = lambda v,  g = g(v_rel) (Eq. 3)

written with w = 1/Z: the bracket is 1 - (1 - exp(-w)) / w (0 at w = 0, 1 at w = inf).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import numpy.typing as npt


def numpy_steady_state_mu(
    alpha: npt.ArrayLike,
    speed_kmh: npt.ArrayLike,
    slip: npt.ArrayLike,
    params: Mapping[str, float],
) -> npt.NDArray[np.float64]:
    """mu for ``alpha`` (1), ``speed_kmh`` (km/h), ``slip`` (1) in braking (slip in [0, 1]),
    broadcast; ``params`` as ``absrig.friction_params()``."""
    alpha = np.asarray(alpha, dtype=np.float64)
    slip = np.asarray(slip, dtype=np.float64)
    v = np.asarray(speed_kmh, dtype=np.float64) / 3.6
    v_rel = slip * v
    rim = (1.0 - slip) * v
    g = params["mu_coulomb"] + (params["mu_static"] - params["mu_coulomb"]) * np.exp(
        -np.abs(v_rel / params["stribeck_speed_m_s"]) ** params["stribeck_exponent"]
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        w = alpha * params["sigma0_per_m"] * params["patch_length_m"] * np.abs(v_rel) / (g * np.abs(rim))
        fill = np.where(
            w == 0.0, 0.0, np.where(np.isinf(w), 1.0, 1.0 + np.expm1(-w) / w)
        )
    return g / alpha * fill + params["sigma2_s_per_m"] * v_rel

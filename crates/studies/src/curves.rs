//! The steady-state mu-lambda curve of the distributed LuGre model (`absrig curves`).
//!
//! JSON keys (schema 1): `version`, `schema_version`, `schema_minor`, `command` = "curves",
//! `alpha`, `speed_kmh`, `model` = "lugre-distributed-steady-state", `lambda` (slip grid
//! from 0 to 1), `mu` (friction coefficient at each slip), `peak_lambda`, `peak_mu` (the
//! maximum found by golden-section search, not restricted to the grid).

use lugre::{LugreParams, fill_curve, find_peak};
use serde::Serialize;

use crate::report::{Header, fmt_number};

/// Schema version of the `curves` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `curves` report.
#[derive(Debug, Clone, Serialize)]
pub struct CurvesReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Road parameter alpha.
    pub alpha: f64,
    /// Road speed (km/h).
    pub speed_kmh: f64,
    /// Friction model used.
    pub model: &'static str,
    /// Slip grid.
    pub lambda: Vec<f64>,
    /// mu at each slip.
    pub mu: Vec<f64>,
    /// Slip of the peak.
    pub peak_lambda: f64,
    /// mu at the peak.
    pub peak_mu: f64,
}

/// The curve has no peak (it is not finite).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the curve is not finite at alpha = {}", fmt_number(*.alpha))]
pub struct CurveNotFinite {
    /// The road parameter asked for.
    pub alpha: f64,
}

/// The curve at road parameter `alpha` and road speed `speed_kmh` on `points` slips from 0
/// to 1 inclusive (validated by the caller: alpha in `[lugre::ALPHA_MIN, lugre::ALPHA_MAX]`,
/// the speed in `[SPEED_KMH_MIN, SPEED_KMH_MAX]`, at least 2 points).
pub fn curve(alpha: f64, speed_kmh: f64, points: u32) -> Result<CurvesReport, CurveNotFinite> {
    let params = LugreParams::RIG;
    let v = speed_kmh * crate::KMH_TO_M_S;
    let n = points as usize;
    let lambda: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut mu = vec![0.0; n];
    fill_curve(&params, alpha, v, &lambda, &mut mu);
    let peak = find_peak(&params, alpha, v).ok_or(CurveNotFinite { alpha })?;
    Ok(CurvesReport {
        header: Header::new("curves", SCHEMA_VERSION),
        alpha,
        speed_kmh,
        model: "lugre-distributed-steady-state",
        lambda,
        mu,
        peak_lambda: peak.slip,
        peak_mu: peak.mu,
    })
}

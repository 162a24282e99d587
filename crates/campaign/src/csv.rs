//! The rows as one CSV table: `run`, `seed`, `reachable`, `road_changes`, `invalid_draw`,
//! one `draw.<key>` column per drawn key (the union over the rows, sorted; empty where a run
//! has no such key, e.g. fewer road changes), the bound's `bound.wheel_lock_s`,
//! `bound.released_s`, then per controller (in the rows' order) `<name>.<figure>` for every
//! figure of [`RunResult`]. Reals in their shortest round-trip form, empty for `null`;
//! `non_finite` joined with `;`. The scenario files are in the JSON lines, not here.

use crate::draw::DrawValue;
use crate::row::{Row, RunResult, Status};

/// The figure columns of one controller, in order.
const FIGURES: [&str; 16] = [
    "status",
    "stop_reason",
    "stop_distance_m",
    "stop_time_s",
    "slip_rmse",
    "max_slip",
    "wheel_lock_s",
    "recovery_s",
    "alpha_hat_final",
    "mu_hat_abs_err_rms",
    "faults",
    "degraded_ticks",
    "longest_release_s",
    "stop_vs_oracle",
    "stop_vs_none",
    "lock_beyond_bound",
];

fn real(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| format!("{x:?}"))
}

/// Quote a field if it needs it (RFC 4180).
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn figure(r: &RunResult, name: &str) -> String {
    match name {
        "status" => match r.status {
            Status::Ok => "ok".into(),
            Status::Panic => "panic".into(),
            Status::Error => "error".into(),
        },
        "stop_reason" => r.stop_reason.clone().unwrap_or_default(),
        "stop_distance_m" => real(r.stop_distance_m),
        "stop_time_s" => real(r.stop_time_s),
        "slip_rmse" => real(r.slip_rmse),
        "max_slip" => real(r.max_slip),
        "wheel_lock_s" => real(r.wheel_lock_s),
        "recovery_s" => real(r.recovery_s),
        "alpha_hat_final" => real(r.alpha_hat_final),
        "mu_hat_abs_err_rms" => real(r.mu_hat_abs_err_rms),
        "faults" => r.faults.to_string(),
        "degraded_ticks" => r.degraded_ticks.to_string(),
        "longest_release_s" => real(r.longest_release_s),
        "stop_vs_oracle" => real(r.stop_vs_oracle),
        "stop_vs_none" => real(r.stop_vs_none),
        "lock_beyond_bound" => r
            .lock_beyond_bound
            .map_or_else(String::new, |b| b.to_string()),
        _ => String::new(),
    }
}

/// The rows (in the order given) as CSV text with a header line.
pub fn rows_csv(rows: &[Row]) -> String {
    let mut keys: Vec<&str> = rows
        .iter()
        .flat_map(|r| r.draw.keys().map(String::as_str))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    let mut names: Vec<&str> = Vec::new();
    for r in rows.iter().flat_map(|r| &r.results) {
        if !names.contains(&r.controller.as_str()) {
            names.push(&r.controller);
        }
    }
    let mut header: Vec<String> = ["run", "seed", "reachable", "road_changes", "invalid_draw"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend(keys.iter().map(|k| format!("draw.{k}")));
    header.extend(["bound.wheel_lock_s".into(), "bound.released_s".into()]);
    for n in &names {
        header.extend(FIGURES.iter().map(|f| format!("{n}.{f}")));
    }
    let mut out = header
        .iter()
        .map(|h| field(h))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for row in rows {
        let mut cells = vec![
            row.run.to_string(),
            row.seed.to_string(),
            row.reachable.map_or_else(String::new, |b| b.to_string()),
            row.road_changes.to_string(),
            row.invalid_draw.clone().unwrap_or_default(),
        ];
        cells.extend(keys.iter().map(|k| match row.draw.get(*k) {
            None => String::new(),
            Some(DrawValue::Integer(i)) => i.to_string(),
            Some(DrawValue::Real(x)) => format!("{x:?}"),
            Some(DrawValue::Name(s)) => s.clone(),
        }));
        let b = row.bound.as_ref();
        cells.push(real(b.and_then(|b| b.wheel_lock_s)));
        cells.push(real(b.and_then(|b| b.released_s)));
        for n in &names {
            match row.result(n) {
                Some(r) => cells.extend(FIGURES.iter().map(|f| figure(r, f))),
                None => cells.extend(FIGURES.iter().map(|_| String::new())),
            }
        }
        out.push_str(&cells.iter().map(|c| field(c)).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    out
}

//! The campaign spec: the nominal scenario every draw starts from, the distribution of each
//! varied key, the road's draws, and the controllers compared.
//!
//! ## TOML format
//!
//! ```toml
//! name = "default"                 # label of the campaign (default: the file stem)
//! controllers = ["gs", "lqr-fixed", "pi"]  # compared on the same draws (default these
//!                                  # three); `oracle`, `none` and the bound always run
//!
//! [base]                           # the nominal scenario: any keys of a scenario file
//! initial_speed_kmh = 50.0         # (crates/rig_sim/src/scenario.rs), `rig_file` excepted;
//! [base.road]                      # [base.road] initial_alpha is required, as in a file
//! initial_alpha = 0.5
//! [base.stop]
//! time_limit_s = 30.0
//!
//! [vary]                           # one entry per varied key: the dotted scenario key
//! "plant.rig.upper_inertia_kg_m2" = { scale = [0.9, 1.1] }   # and its distribution
//!
//! [road]                           # optional: the road's draws (below)
//! alpha = { log_uniform = [0.11, 2.0] }
//! changes = { choice = [0, 1, 2, 3] }
//! trigger = { choice = ["time", "distance"] }
//! at_time_s = { uniform = [0.2, 4.0] }
//! at_distance_m = { uniform = [1.0, 40.0] }
//! transition = { choice = ["blend", "step"] }
//! ```
//!
//! Distributions (`lo <= hi`, finite):
//!
//! * `{ uniform = [lo, hi] }`: the value, uniform in `[lo, hi]`;
//! * `{ log_uniform = [lo, hi] }`: the value, log-uniform (`0 < lo`);
//! * `{ scale = [lo, hi] }`: the base value times a factor uniform in `[lo, hi]`
//!   (`+-10%` is `[0.9, 1.1]`);
//! * `{ log_scale = [lo, hi] }`: the base value times a log-uniform factor (`x0.5 to x2` is
//!   `[0.5, 2]`: halving and doubling equally likely);
//! * `{ offset = [lo, hi] }`: the base value plus an offset uniform in `[lo, hi]`;
//! * `{ choice = [a, b, ...] }`: one of the values (numbers or names), each equally likely.
//!
//! `scale`, `log_scale` and `offset` need the key's base value: every key of `[plant]`,
//! `initial_speed_kmh` and `[stop]` has one (the documented rig's, or the base's own);
//! `[estimator]` keys take absolute distributions only. Keys under `road.` are drawn by the
//! `[road]` table, not by `[vary]`.
//!
//! The road table: `alpha` is drawn for the initial road and for each change independently
//! (so changes go both ways, slippery to grippy as well as grippy to slippery); `changes`
//! is the number of changes (integers); each change gets a `trigger` (`"time"` or
//! `"distance"`) and its `at_time_s` (s after brake onset) or `at_distance_m` (m of road);
//! the triggers of one kind are sorted. `transition` is the scenario's `[road] transition`.
//! Without a `[road]` table, the base's road is kept.
//!
//! Every draw also gets its own plant noise seed (`plant.noise.seed`, drawn like the rest).
//!
//! ## Checks
//!
//! [`Spec::parse`] refuses an unknown key, a malformed distribution, a key the scenario does
//! not have, and a distribution whose ends (or any choice) make an invalid scenario or
//! controller: each error names the spec key as written and the value.

use std::collections::BTreeMap;

use abs_rt::controller::ControllerKind;
use rig_sim::Scenario;

use crate::error::SpecError;

/// How one key is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform in `[lo, hi]`.
    Uniform(f64, f64),
    /// Log-uniform in `[lo, hi]`, `lo > 0`.
    LogUniform(f64, f64),
    /// The base value times a uniform factor in `[lo, hi]`.
    Scale(f64, f64),
    /// The base value times a log-uniform factor in `[lo, hi]`, `lo > 0`.
    LogScale(f64, f64),
    /// The base value plus a uniform offset in `[lo, hi]`.
    Offset(f64, f64),
    /// One of these values (numbers or names).
    Choice(Vec<toml::Value>),
}

impl Dist {
    /// The distribution needs the key's base value.
    pub fn relative(&self) -> bool {
        matches!(
            self,
            Self::Scale(..) | Self::LogScale(..) | Self::Offset(..)
        )
    }

    /// Values at which the distribution is checked: both ends (for a relative one, applied
    /// to `base`), or every choice.
    fn corners(&self, base: Option<f64>) -> Vec<toml::Value> {
        let b = base.unwrap_or(f64::NAN);
        let pair = |lo: f64, hi: f64| vec![toml::Value::Float(lo), toml::Value::Float(hi)];
        match self {
            Self::Uniform(lo, hi) | Self::LogUniform(lo, hi) => pair(*lo, *hi),
            Self::Scale(lo, hi) | Self::LogScale(lo, hi) => pair(b * lo, b * hi),
            Self::Offset(lo, hi) => pair(b + lo, b + hi),
            Self::Choice(values) => values.clone(),
        }
    }
}

/// The road's draws (the spec's `[road]` table).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadDraws {
    /// alpha of the initial road and of each change.
    pub alpha: Dist,
    /// Number of changes (integer values).
    pub changes: Dist,
    /// `"time"` or `"distance"`, per change.
    pub trigger: Dist,
    /// Time of a time-triggered change (s after brake onset).
    pub at_time_s: Dist,
    /// Distance of a distance-triggered change (m of road surface).
    pub at_distance_m: Dist,
    /// `"blend"` or `"step"`; `None` keeps the base's.
    pub transition: Option<Dist>,
}

/// A parsed and checked campaign spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Label.
    pub name: String,
    /// Where it came from (a file name, or `<default>`), for messages.
    pub origin: String,
    /// The controllers compared (besides `oracle`, `none` and the bound).
    pub controllers: Vec<ControllerKind>,
    /// The nominal scenario table as written (`[base]`).
    pub base: toml::Table,
    /// Every key of the base scenario with its value (defaults filled in), for the base
    /// values of relative distributions.
    pub(crate) full: toml::Table,
    /// The varied keys, in the file's (sorted) order.
    pub vary: BTreeMap<String, Dist>,
    /// The road's draws.
    pub road: Option<RoadDraws>,
}

/// The default spec, checked in as `campaigns/default.toml`.
pub const DEFAULT_SPEC: &str = include_str!("../../../campaigns/default.toml");

/// Its origin in messages.
pub const DEFAULT_ORIGIN: &str = "campaigns/default.toml (built in)";

/// The controllers compared when the spec does not say.
pub const DEFAULT_CONTROLLERS: [ControllerKind; 3] = [
    ControllerKind::GainScheduled,
    ControllerKind::LqrFixed,
    ControllerKind::Pi,
];

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => rig_sim::fmt::number(*x),
        toml::Value::String(s) => format!("{s:?}"),
        other => rig_sim::fmt::cut(&other.to_string(), rig_sim::fmt::ECHO_MAX_CHARS).into_owned(),
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A distribution table `{ kind = [..] }`, `key` naming it in errors.
fn parse_dist(key: &str, v: &toml::Value) -> Result<Dist, SpecError> {
    let bad = |message: String| SpecError::Value {
        key: key.to_string(),
        value: value_text(v),
        message,
    };
    let kinds = "one of uniform, log_uniform, scale, log_scale, offset, choice";
    let table = v.as_table().ok_or_else(|| {
        bad(format!(
            "expected a table {{ kind = [..] }} with kind {kinds}"
        ))
    })?;
    if table.len() != 1 {
        return Err(bad(format!("expected exactly one kind, {kinds}")));
    }
    let (kind, args) = table.iter().next().expect("one entry");
    let list = args
        .as_array()
        .ok_or_else(|| bad(format!("{kind}: expected a list")))?;
    if kind == "choice" {
        if list.is_empty() {
            return Err(bad("choice: expected at least one value".into()));
        }
        for item in list {
            if !matches!(
                item,
                toml::Value::Float(_) | toml::Value::Integer(_) | toml::Value::String(_)
            ) {
                return Err(bad(format!(
                    "choice: {} is neither a number nor a name",
                    value_text(item)
                )));
            }
            if number(item).is_some_and(|x| !x.is_finite()) {
                return Err(bad(format!("choice: {} is not finite", value_text(item))));
            }
        }
        return Ok(Dist::Choice(list.clone()));
    }
    let pair: Vec<f64> = list.iter().filter_map(number).collect();
    let [lo, hi] = pair[..] else {
        return Err(bad(format!("{kind}: expected two numbers [lo, hi]")));
    };
    if list.len() != 2 || !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(bad(format!(
            "{kind}: expected two finite numbers [lo, hi] with lo <= hi"
        )));
    }
    let positive = |d: Dist| {
        if lo > 0.0 {
            Ok(d)
        } else {
            Err(bad(format!("{kind}: needs lo > 0")))
        }
    };
    match kind.as_str() {
        "uniform" => Ok(Dist::Uniform(lo, hi)),
        "log_uniform" => positive(Dist::LogUniform(lo, hi)),
        "scale" => Ok(Dist::Scale(lo, hi)),
        "log_scale" => positive(Dist::LogScale(lo, hi)),
        "offset" => Ok(Dist::Offset(lo, hi)),
        other => Err(bad(format!("unknown kind {other:?} (use {kinds})"))),
    }
}

/// The value at dotted `path` in `table`.
pub(crate) fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut value = table.get(parts.next()?)?;
    for part in parts {
        value = value.as_table()?.get(part)?;
    }
    Some(value)
}

/// Set dotted `path` in `table` to `value`, creating the tables on the way.
pub(crate) fn set(table: &mut toml::Table, path: &str, value: toml::Value) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().expect("a key");
    let mut t = table;
    for part in parts {
        let entry = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        t = entry.as_table_mut().expect("a table");
    }
    t.insert(last.to_string(), value);
}

impl Spec {
    /// The built-in default spec (`campaigns/default.toml`).
    pub fn default_spec() -> Result<Self, SpecError> {
        Self::parse(DEFAULT_SPEC, DEFAULT_ORIGIN)
    }

    /// Read and parse a spec file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse and check a spec from TOML text; `origin` names it in messages (and, read as a
    /// path, gives the name when the spec has none: its file stem).
    pub fn parse(text: &str, origin: &str) -> Result<Self, SpecError> {
        let doc: toml::Table = toml::from_str(text).map_err(|e| SpecError::Toml {
            origin: origin.to_string(),
            message: rig_sim::fmt::toml_error(text, &e),
        })?;
        for key in doc.keys() {
            if !["name", "controllers", "base", "vary", "road"].contains(&key.as_str()) {
                return Err(SpecError::Key {
                    key: key.clone(),
                    message: "unknown key (allowed: name, controllers, base, vary, road)".into(),
                });
            }
        }
        let name = match doc.get("name") {
            None => std::path::Path::new(origin)
                .file_stem()
                .map_or_else(|| "campaign".into(), |s| s.to_string_lossy().into_owned()),
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(SpecError::Value {
                    key: "name".into(),
                    value: value_text(other),
                    message: "expected a string".into(),
                });
            }
        };
        let controllers = parse_controllers(doc.get("controllers"))?;
        let base = match doc.get("base") {
            Some(toml::Value::Table(t)) => t.clone(),
            Some(other) => {
                return Err(SpecError::Value {
                    key: "base".into(),
                    value: value_text(other),
                    message: "expected a table (a scenario)".into(),
                });
            }
            None => {
                return Err(SpecError::Key {
                    key: "base".into(),
                    message: "missing: the nominal scenario of every draw".into(),
                });
            }
        };
        if base.contains_key("rig_file") {
            return Err(SpecError::Key {
                key: "base.rig_file".into(),
                message: "a spec's base gives the plant as [base.plant], not as a rig file".into(),
            });
        }
        let scenario = scenario_of(&base, "base")?;
        let full = toml::Table::try_from(&scenario).map_err(|e| SpecError::Key {
            key: "base".into(),
            message: format!("cannot be written as TOML: {e}"),
        })?;
        let mut vary = BTreeMap::new();
        if let Some(v) = doc.get("vary") {
            let table = v.as_table().ok_or_else(|| SpecError::Value {
                key: "vary".into(),
                value: value_text(v),
                message: "expected a table of dotted scenario keys".into(),
            })?;
            for (key, d) in table {
                let shown = format!("vary.\"{key}\"");
                let dist = parse_dist(&shown, d)?;
                if key.starts_with("road.") || key == "road" {
                    return Err(SpecError::Key {
                        key: shown,
                        message: "the road is drawn by the [road] table".into(),
                    });
                }
                if key == "name" || key == "controller" || key == "rig_file" {
                    return Err(SpecError::Key {
                        key: shown,
                        message: "not a key a campaign varies".into(),
                    });
                }
                let is_estimator = key.starts_with("estimator.");
                let base_value = lookup(&full, key);
                if !is_estimator && base_value.is_none_or(|v| v.is_table()) {
                    return Err(SpecError::Key {
                        key: shown,
                        message: "not a key of a scenario (see crates/rig_sim/src/scenario.rs)"
                            .into(),
                    });
                }
                let base_number = base_value.and_then(number);
                if dist.relative() && base_number.is_none() {
                    return Err(SpecError::Key {
                        key: shown,
                        message: "scale, log_scale and offset need a numeric base value, which \
                                  this key does not have (use uniform, log_uniform or choice)"
                            .into(),
                    });
                }
                vary.insert(key.clone(), dist);
            }
        }
        let road = doc.get("road").map(parse_road).transpose()?;
        let spec = Self {
            name,
            origin: origin.to_string(),
            controllers,
            base,
            full,
            vary,
            road,
        };
        spec.check_corners()?;
        Ok(spec)
    }

    /// The base value of dotted `key` (defaults filled in), if it is a number.
    pub fn base_number(&self, key: &str) -> Option<f64> {
        lookup(&self.full, key).and_then(number)
    }

    /// Every distribution at its ends (every choice), one key at a time on the base
    /// scenario: the scenario and the controllers' parameters must be valid there.
    fn check_corners(&self) -> Result<(), SpecError> {
        for (key, dist) in &self.vary {
            for value in dist.corners(self.base_number(key)) {
                let value = crate::draw::typed_like(lookup(&self.full, key), value);
                let mut table = self.base.clone();
                set(&mut table, key, value.clone());
                let fail = |message: String| SpecError::Value {
                    key: format!("vary.\"{key}\""),
                    value: value_text(&value),
                    message,
                };
                let scenario = Scenario::from_toml_str(
                    &toml::to_string(&table).map_err(|e| fail(e.to_string()))?,
                    "the draw",
                    true,
                )
                .map_err(|e| fail(e.to_string()))?;
                for kind in self.all_kinds() {
                    rig_loop::config::controller_params(kind, &scenario)
                        .map_err(|e| fail(e.to_string()))?;
                }
            }
        }
        if let Some(road) = &self.road {
            road.check(&self.base)?;
        }
        Ok(())
    }

    /// Every controller a draw runs with `extra` compared too: the spec's, then `extra`,
    /// then `oracle` and `none` (for the stop-distance ratios and the bound) unless among
    /// them already.
    pub fn contenders(&self, extra: &[rig_loop::Contender]) -> Vec<rig_loop::Contender> {
        let mut all: Vec<rig_loop::Contender> = self
            .controllers
            .iter()
            .map(|k| rig_loop::Contender::Builtin(*k))
            .chain(extra.iter().cloned())
            .collect();
        for k in [ControllerKind::Oracle, ControllerKind::None] {
            if !all.iter().any(|c| c.kind() == Some(k)) {
                all.push(rig_loop::Contender::Builtin(k));
            }
        }
        all
    }

    /// Every controller a draw runs: the compared ones, then `oracle` and `none` (for the
    /// stop-distance ratios and the bound) unless compared already.
    pub fn all_kinds(&self) -> Vec<ControllerKind> {
        let mut kinds = self.controllers.clone();
        for k in [ControllerKind::Oracle, ControllerKind::None] {
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
        kinds
    }
}

fn parse_controllers(v: Option<&toml::Value>) -> Result<Vec<ControllerKind>, SpecError> {
    let Some(v) = v else {
        return Ok(DEFAULT_CONTROLLERS.to_vec());
    };
    let bad = |message: String| SpecError::Value {
        key: "controllers".into(),
        value: value_text(v),
        message,
    };
    let list = v
        .as_array()
        .ok_or_else(|| bad("expected a list of controller names".into()))?;
    let mut out = Vec::new();
    for item in list {
        let kind = item
            .as_str()
            .and_then(ControllerKind::from_name)
            .ok_or_else(|| {
                bad(format!(
                    "{}: unknown controller (use one of {})",
                    value_text(item),
                    rig_loop::config::controller_names().join(", ")
                ))
            })?;
        if out.contains(&kind) {
            return Err(bad(format!("{} is listed twice", kind.name())));
        }
        out.push(kind);
    }
    if out.is_empty() {
        return Err(bad("expected at least one controller".into()));
    }
    Ok(out)
}

/// The scenario of a table, validated, errors naming `what`.
fn scenario_of(table: &toml::Table, what: &str) -> Result<Scenario, SpecError> {
    let text = toml::to_string(table).map_err(|e| SpecError::Key {
        key: what.into(),
        message: format!("cannot be written as TOML: {e}"),
    })?;
    Scenario::from_toml_str(&text, what, true).map_err(|e| SpecError::Scenario {
        what: what.into(),
        message: e.to_string(),
    })
}

fn parse_road(v: &toml::Value) -> Result<RoadDraws, SpecError> {
    let table = v.as_table().ok_or_else(|| SpecError::Value {
        key: "road".into(),
        value: value_text(v),
        message: "expected a table".into(),
    })?;
    let allowed = [
        "alpha",
        "changes",
        "trigger",
        "at_time_s",
        "at_distance_m",
        "transition",
    ];
    for key in table.keys() {
        if !allowed.contains(&key.as_str()) {
            return Err(SpecError::Key {
                key: format!("road.{key}"),
                message: format!("unknown key (allowed: {})", allowed.join(", ")),
            });
        }
    }
    let get = |key: &str| -> Result<Option<Dist>, SpecError> {
        table
            .get(key)
            .map(|v| parse_dist(&format!("road.{key}"), v))
            .transpose()
    };
    let required = |key: &str| -> Result<Dist, SpecError> {
        get(key)?.ok_or_else(|| SpecError::Key {
            key: format!("road.{key}"),
            message: "missing".into(),
        })
    };
    let changes = get("changes")?.unwrap_or(Dist::Choice(vec![toml::Value::Integer(0)]));
    let road = RoadDraws {
        alpha: required("alpha")?,
        trigger: get("trigger")?.unwrap_or(Dist::Choice(vec![toml::Value::String("time".into())])),
        at_time_s: get("at_time_s")?.unwrap_or(Dist::Uniform(0.5, 0.5)),
        at_distance_m: get("at_distance_m")?.unwrap_or(Dist::Uniform(5.0, 5.0)),
        transition: get("transition")?,
        changes,
    };
    for (key, dist) in [
        ("alpha", &road.alpha),
        ("at_time_s", &road.at_time_s),
        ("at_distance_m", &road.at_distance_m),
    ] {
        if dist.relative() {
            return Err(SpecError::Key {
                key: format!("road.{key}"),
                message: "use uniform, log_uniform or choice (the road has no base value)".into(),
            });
        }
    }
    let Dist::Choice(counts) = &road.changes else {
        return Err(SpecError::Key {
            key: "road.changes".into(),
            message: "use choice = [whole numbers]".into(),
        });
    };
    for c in counts {
        if !c.as_integer().is_some_and(|n| (0..=16).contains(&n)) {
            return Err(SpecError::Value {
                key: "road.changes".into(),
                value: value_text(c),
                message: "expected whole numbers in [0, 16]".into(),
            });
        }
    }
    for (key, dist, names) in [
        ("trigger", Some(&road.trigger), &["time", "distance"][..]),
        (
            "transition",
            road.transition.as_ref(),
            &["blend", "step"][..],
        ),
    ] {
        let Some(dist) = dist else { continue };
        let Dist::Choice(values) = dist else {
            return Err(SpecError::Key {
                key: format!("road.{key}"),
                message: format!("use choice = [{}]", names.join(", ")),
            });
        };
        for v in values {
            if !v.as_str().is_some_and(|s| names.contains(&s)) {
                return Err(SpecError::Value {
                    key: format!("road.{key}"),
                    value: value_text(v),
                    message: format!("expected one of {}", names.join(", ")),
                });
            }
        }
    }
    Ok(road)
}

impl RoadDraws {
    /// alphas and triggers at their ends, one at a time on the base scenario.
    fn check(&self, base: &toml::Table) -> Result<(), SpecError> {
        for (key, dist) in [
            ("alpha", &self.alpha),
            ("at_time_s", &self.at_time_s),
            ("at_distance_m", &self.at_distance_m),
        ] {
            for value in dist.corners(None) {
                let mut table = base.clone();
                let road = match key {
                    "alpha" => format!(
                        "initial_alpha = {}\n[[changes]]\nat_time_s = 1\nalpha = {}\n",
                        value_text(&value),
                        value_text(&value)
                    ),
                    "at_time_s" => format!(
                        "initial_alpha = 0.5\n[[changes]]\nat_time_s = {}\nalpha = 1\n",
                        value_text(&value)
                    ),
                    _ => format!(
                        "initial_alpha = 0.5\n[[changes]]\nat_distance_m = {}\nalpha = 1\n",
                        value_text(&value)
                    ),
                };
                let road: toml::Table = toml::from_str(&road).map_err(|e| SpecError::Value {
                    key: format!("road.{key}"),
                    value: value_text(&value),
                    message: e.to_string(),
                })?;
                table.insert("road".into(), toml::Value::Table(road));
                scenario_of(&table, "the draw").map_err(|e| SpecError::Value {
                    key: format!("road.{key}"),
                    value: value_text(&value),
                    message: match e {
                        SpecError::Scenario { message, .. } => message,
                        other => other.to_string(),
                    },
                })?;
            }
        }
        Ok(())
    }
}

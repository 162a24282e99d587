//! One draw: the scenario of run `index` of a campaign with seed `seed`, a function of
//! `(seed, index)` and the spec alone.
//!
//! Every drawn key has its own generator, `SplitMix64` seeded with
//! `mix(mix(seed) + index) ^ fnv1a(key)` (`mix` is SplitMix64's output function, `fnv1a` the
//! 64-bit FNV-1a hash of the key as the row names it): no draw depends on another, on the
//! order of the keys, on which thread runs it or on the other runs. Adding a key to a spec
//! leaves the other keys' values of every run as they were.

use std::collections::BTreeMap;

use rig_sim::{Scenario, SplitMix64};
use serde::{Deserialize, Serialize};

use crate::spec::{Dist, Spec, set};

/// A drawn value, as the row records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DrawValue {
    /// An integer (encoder counts, a seed, a number of changes).
    Integer(i64),
    /// A real number.
    Real(f64),
    /// A name (a friction model, a trigger).
    Name(String),
}

impl DrawValue {
    fn of(v: &toml::Value) -> Self {
        match v {
            toml::Value::Integer(i) => Self::Integer(*i),
            toml::Value::Float(x) => Self::Real(*x),
            toml::Value::String(s) => Self::Name(s.clone()),
            other => Self::Name(other.to_string()),
        }
    }

    /// The value as a number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Self::Integer(i) => Some(*i as f64),
            Self::Real(x) => Some(*x),
            Self::Name(_) => None,
        }
    }
}

/// The scenario of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Run index.
    pub index: u64,
    /// Every drawn key with its value (dotted scenario keys; the road's as
    /// `road.initial_alpha`, `road.changes[i].alpha`, ...).
    pub values: BTreeMap<String, DrawValue>,
    /// The scenario file of the run (the base with the drawn values): `absrig run
    /// --scenario FILE` runs exactly this.
    pub toml: String,
    /// The scenario parsed from `toml`, or why it is invalid (a combination of values the
    /// corner checks of the spec did not see).
    pub scenario: Result<Scenario, String>,
}

/// SplitMix64's output function.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64-bit FNV-1a.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The generator of `key` in run `index` of a campaign with seed `seed`.
pub fn key_stream(seed: u64, index: u64, key: &str) -> SplitMix64 {
    SplitMix64::new(mix(mix(seed).wrapping_add(index)) ^ fnv1a(key))
}

/// A uniform number in (0, 1) for `key`.
fn unit(seed: u64, index: u64, key: &str) -> f64 {
    key_stream(seed, index, key).next_open01()
}

/// `v` as the type of `like` (a whole number for an integer key, a real for a real key).
pub(crate) fn typed_like(like: Option<&toml::Value>, v: toml::Value) -> toml::Value {
    match (like, v) {
        (Some(toml::Value::Integer(_)), toml::Value::Float(x)) if x.is_finite() => {
            toml::Value::Integer(x.round() as i64)
        }
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    }
}

/// A sample of `dist` from the uniform number `u` in (0, 1), `base` the key's base value.
fn sample(dist: &Dist, base: Option<f64>, u: f64) -> toml::Value {
    let lin = |lo: f64, hi: f64| lo + (hi - lo) * u;
    let log = |lo: f64, hi: f64| {
        if lo == hi {
            lo
        } else {
            libm::exp(libm::log(lo) + (libm::log(hi) - libm::log(lo)) * u)
        }
    };
    let b = base.unwrap_or(f64::NAN);
    let real = match dist {
        Dist::Uniform(lo, hi) => lin(*lo, *hi),
        Dist::LogUniform(lo, hi) => log(*lo, *hi),
        Dist::Scale(lo, hi) => b * lin(*lo, *hi),
        Dist::LogScale(lo, hi) => b * log(*lo, *hi),
        Dist::Offset(lo, hi) => b + lin(*lo, *hi),
        Dist::Choice(values) => {
            let i = ((u * values.len() as f64) as usize).min(values.len() - 1);
            return values[i].clone();
        }
    };
    toml::Value::Float(real)
}

impl Spec {
    /// The draw of run `index` of a campaign with seed `seed`.
    pub fn draw(&self, seed: u64, index: u64) -> Draw {
        let mut table = self.base.clone();
        let mut values = BTreeMap::new();
        let mut put = |table: &mut toml::Table, key: &str, v: toml::Value| {
            values.insert(key.to_string(), DrawValue::of(&v));
            set(table, key, v);
        };
        for (key, dist) in &self.vary {
            let base = self.base_number(key);
            let like = crate::spec::lookup(&self.full, key).cloned();
            let v = typed_like(like.as_ref(), sample(dist, base, unit(seed, index, key)));
            put(&mut table, key, v);
        }
        if let Some(road) = &self.road {
            let draw = |key: &str, dist: &Dist| sample(dist, None, unit(seed, index, key));
            let alpha0 = draw("road.initial_alpha", &road.alpha);
            let count = draw("road.changes", &road.changes)
                .as_integer()
                .unwrap_or(0)
                .max(0) as usize;
            values.insert("road.changes".into(), DrawValue::Integer(count as i64));
            let (mut by_time, mut by_distance) = (Vec::new(), Vec::new());
            for i in 0..count {
                let k = |what: &str| format!("road.change{i}.{what}");
                let alpha = draw(&k("alpha"), &road.alpha);
                let trigger = draw(&k("trigger"), &road.trigger);
                if trigger.as_str() == Some("distance") {
                    let at = draw(&k("at_distance_m"), &road.at_distance_m);
                    by_distance.push((at.as_float().unwrap_or(0.0), alpha));
                } else {
                    let at = draw(&k("at_time_s"), &road.at_time_s);
                    by_time.push((at.as_float().unwrap_or(0.0), alpha));
                }
            }
            by_time.sort_by(|a, b| a.0.total_cmp(&b.0));
            by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut road_table = match table.get("road") {
                Some(toml::Value::Table(t)) => t.clone(),
                _ => toml::Table::new(),
            };
            values.insert("road.initial_alpha".into(), DrawValue::of(&alpha0));
            road_table.insert("initial_alpha".into(), alpha0);
            if let Some(t) = &road.transition {
                let v = draw("road.transition", t);
                values.insert("road.transition".into(), DrawValue::of(&v));
                road_table.insert("transition".into(), v);
            }
            let mut changes = Vec::new();
            let triggers = by_time
                .into_iter()
                .map(|c| ("at_time_s", c))
                .chain(by_distance.into_iter().map(|c| ("at_distance_m", c)));
            for (j, (trigger, (at, alpha))) in triggers.enumerate() {
                values.insert(format!("road.changes[{j}].{trigger}"), DrawValue::Real(at));
                values.insert(format!("road.changes[{j}].alpha"), DrawValue::of(&alpha));
                let mut c = toml::Table::new();
                c.insert(trigger.into(), toml::Value::Float(at));
                c.insert("alpha".into(), alpha);
                changes.push(toml::Value::Table(c));
            }
            road_table.insert("changes".into(), toml::Value::Array(changes));
            table.insert("road".into(), toml::Value::Table(road_table));
        }
        // each run its own plant noise (brake torque, encoder), in [0, 2^63)
        let noise_seed = (key_stream(seed, index, "plant.noise.seed").next_u64() >> 1) as i64;
        values.insert("plant.noise.seed".into(), DrawValue::Integer(noise_seed));
        set(
            &mut table,
            "plant.noise.seed",
            toml::Value::Integer(noise_seed),
        );
        table.insert(
            "name".into(),
            toml::Value::String(format!("{}-run-{index}", self.name)),
        );
        let toml = toml::to_string(&table).unwrap_or_default();
        let scenario = Scenario::from_toml_str(&toml, &format!("run {index}"), true)
            .map_err(|e| e.to_string());
        Draw {
            index,
            values,
            toml,
            scenario,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_by_seed_index_and_key() {
        let a = key_stream(1, 0, "x").next_u64();
        assert_ne!(a, key_stream(2, 0, "x").next_u64());
        assert_ne!(a, key_stream(1, 1, "x").next_u64());
        assert_ne!(a, key_stream(1, 0, "y").next_u64());
        assert_eq!(a, key_stream(1, 0, "x").next_u64());
    }

    #[test]
    fn samples_stay_in_their_ranges() {
        for i in 0..200 {
            let u = unit(7, i, "k");
            let v = sample(&Dist::LogUniform(0.11, 2.0), None, u)
                .as_float()
                .unwrap();
            assert!((0.11..=2.0).contains(&v), "{v}");
            let s = sample(&Dist::LogScale(0.5, 2.0), Some(20.37), u)
                .as_float()
                .unwrap();
            assert!((10.185..=40.74).contains(&s), "{s}");
            let o = sample(&Dist::Offset(-2.0, 2.0), Some(65.61), u)
                .as_float()
                .unwrap();
            assert!((63.61..=67.61).contains(&o), "{o}");
            let c = sample(
                &Dist::Choice(vec![toml::Value::Integer(1), toml::Value::Integer(2)]),
                None,
                u,
            );
            assert!(matches!(c.as_integer(), Some(1 | 2)));
        }
        assert_eq!(
            typed_like(Some(&toml::Value::Integer(2)), toml::Value::Float(2.6)),
            toml::Value::Integer(3)
        );
    }
}

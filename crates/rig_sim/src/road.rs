//! Road profiles: alpha as a function of time or of distance travelled by the road surface.
//!
//! A road change is not a step under the tire (ERRATA 15): the boundary enters the contact
//! patch at the leading edge and crosses it in `L_patch / v` (18 ms at 50 km/h). The plant
//! therefore sees the patch-averaged road parameter
//! `alpha_eff(s) = alpha_0 + sum_k (alpha_k - alpha_{k-1}) clamp((s - s_k) / L_patch, 0, 1)`,
//! with `s` the distance the road surface has travelled (m) and `s_k` where boundary `k`
//! entered the patch. A time-triggered change enters the patch at the distance reached at that
//! time. Blending alpha linearly over the patch keeps the size of the `sigma1 dz/dt` spike
//! bounded (a true step makes it spike toward the lever's singularity, `mu -> tan phi`); the
//! impulse of the reversal, `sigma1` times the change of the bristle deflection, is the same
//! either way (see `examples/road_change_study.rs`).
//!
//! [`RoadTransition::Step`] switches the blend off (the whole change at once when the
//! boundary enters the patch), to reproduce studies that use a step, such as ERRATA 15 and 16.

use serde::{Deserialize, Serialize};

use crate::ConfigError;
use crate::params::{Range, ranges};

/// One change of road surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadChange {
    /// Time after the start of the run (brake onset) at which the boundary reaches the
    /// contact patch (s). Exactly one of `at_time_s` and `at_distance_m` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_time_s: Option<f64>,
    /// Road-surface distance from the start of the run at which the boundary reaches the
    /// contact patch (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_distance_m: Option<f64>,
    /// Road parameter alpha after the change.
    pub alpha: f64,
}

/// How a road change passes under the tire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoadTransition {
    /// Default: alpha blends linearly while the boundary crosses the contact patch
    /// (ERRATA 15).
    #[default]
    Blend,
    /// The whole change at once when the boundary reaches the patch (a step in alpha).
    Step,
}

/// Road parameter alpha along the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadProfile {
    /// alpha at the start (0.11 dry, 0.5 wet, 1.0 frozen).
    pub initial_alpha: f64,
    /// Changes. Each happens at its own trigger, in the order they occur; time- and
    /// distance-triggered changes may be mixed (each kind listed in its trigger order).
    #[serde(default)]
    pub changes: Vec<RoadChange>,
    /// How each change passes under the tire (TOML `transition = "blend" | "step"`).
    #[serde(default)]
    pub transition: RoadTransition,
}

impl RoadProfile {
    /// A uniform road.
    pub fn constant(alpha: f64) -> Self {
        Self {
            initial_alpha: alpha,
            changes: Vec::new(),
            transition: RoadTransition::Blend,
        }
    }

    /// One change at a time (s) after the start.
    pub fn step_at_time(alpha_before: f64, time_s: f64, alpha_after: f64) -> Self {
        Self {
            initial_alpha: alpha_before,
            changes: vec![RoadChange {
                at_time_s: Some(time_s),
                at_distance_m: None,
                alpha: alpha_after,
            }],
            transition: RoadTransition::Blend,
        }
    }

    /// Smallest alpha on the profile (the grippiest road).
    pub fn smallest_alpha(&self) -> f64 {
        self.grippiest("road").1
    }

    /// The grippiest road (smallest alpha, the first of equals): its key, prefixed with
    /// `table` (`road.initial_alpha`, `road.changes[i].alpha`), and its alpha.
    pub fn grippiest(&self, table: &str) -> (String, f64) {
        let mut best = (None, self.initial_alpha);
        for (i, c) in self.changes.iter().enumerate() {
            if c.alpha < best.1 {
                best = (Some(i), c.alpha);
            }
        }
        let key = match best.0 {
            Some(i) => format!("{table}.changes[{i}].alpha"),
            None => format!("{table}.initial_alpha"),
        };
        (key, best.1)
    }

    /// Check alphas and triggers against their ranges ([`crate::ranges`]); `table`
    /// prefixes key names in messages. Changes of one trigger kind come in the order they
    /// occur; time- and distance-triggered changes may be mixed.
    pub fn validate(&self, table: &str) -> Result<(), ConfigError> {
        ranges::ALPHA.check(&format!("{table}.initial_alpha"), self.initial_alpha)?;
        let mut last_time = 0.0f64;
        let mut last_distance = 0.0f64;
        for (i, c) in self.changes.iter().enumerate() {
            let k = format!("{table}.changes[{i}]");
            ranges::ALPHA.check(&format!("{k}.alpha"), c.alpha)?;
            match (c.at_time_s, c.at_distance_m) {
                (Some(t), None) => {
                    in_order(&format!("{k}.at_time_s"), t, ranges::AT_TIME_S, last_time)?;
                    last_time = t;
                }
                (None, Some(d)) => {
                    let key = format!("{k}.at_distance_m");
                    in_order(&key, d, ranges::AT_DISTANCE_M, last_distance)?;
                    last_distance = d;
                }
                _ => {
                    return Err(ConfigError::Invalid {
                        key: k,
                        message: "give exactly one of at_time_s and at_distance_m".into(),
                    });
                }
            }
        }
        Ok(())
    }
}

/// A trigger inside its range and not before the previous one of its kind.
fn in_order(key: &str, value: f64, range: Range, last: f64) -> Result<(), ConfigError> {
    range.check(key, value)?;
    if value < last {
        return Err(ConfigError::OutOfRange {
            key: key.to_string(),
            value,
            allowed: format!(
                "{} (changes of one trigger kind in the order they occur)",
                Range::closed(last, range.hi)
            ),
        });
    }
    Ok(())
}

/// Run-time state of a profile: where each boundary entered the patch.
///
/// Each change happens at its own trigger, and the changes are applied in the order they
/// occur (a distance-triggered change listed after a time-triggered one may come first):
/// a time-triggered boundary enters the patch where the road is when its time comes, a
/// distance-triggered one at its own distance, and boundaries that come in the same call
/// are taken in the order of where they entered (list order for equals). Entries never go
/// backwards, and each step is the difference to the alpha of the change before it, so the
/// patch-averaged alpha is a convex combination of the profile's alphas: it stays within
/// their smallest and largest.
#[derive(Debug, Clone)]
pub(crate) struct RoadState {
    initial_alpha: f64,
    changes: Vec<RoadChange>,
    /// Indices of the time-triggered changes, in list order (which validation keeps in time
    /// order).
    by_time: Vec<usize>,
    /// Indices of the distance-triggered changes, in list order (in distance order).
    by_distance: Vec<usize>,
    next_time: usize,
    next_distance: usize,
    /// `(distance where the boundary entered the patch, alpha step)` for the boundaries that
    /// have entered, in the order they entered; capacity reserved up front so the step path
    /// never allocates.
    entered: Vec<(f64, f64)>,
    last_alpha: f64,
    last_entry_m: f64,
    /// Length over which a change blends (m); 0 for [`RoadTransition::Step`].
    blend_length_m: f64,
    /// Time (s) and road distance (m) from which the changes' triggers count: the end of
    /// the last driven tick (free rolling before brake onset), else 0.
    origin_t_s: f64,
    origin_m: f64,
}

impl RoadState {
    pub(crate) fn new(profile: &RoadProfile, patch_length_m: f64) -> Self {
        let kind = |time: bool| {
            profile
                .changes
                .iter()
                .enumerate()
                .filter(|(_, c)| {
                    if time {
                        c.at_time_s.is_some()
                    } else {
                        c.at_time_s.is_none() && c.at_distance_m.is_some()
                    }
                })
                .map(|(i, _)| i)
                .collect::<Vec<_>>()
        };
        Self {
            initial_alpha: profile.initial_alpha,
            changes: profile.changes.clone(),
            by_time: kind(true),
            by_distance: kind(false),
            next_time: 0,
            next_distance: 0,
            entered: Vec::with_capacity(profile.changes.len()),
            last_alpha: profile.initial_alpha,
            last_entry_m: f64::NEG_INFINITY,
            blend_length_m: match profile.transition {
                RoadTransition::Blend => patch_length_m,
                RoadTransition::Step => 0.0,
            },
            origin_t_s: 0.0,
            origin_m: 0.0,
        }
    }

    /// The road wheel is driven (free rolling before brake onset): no change is registered,
    /// and the triggers count from time `t_s` and distance `s_m`.
    pub(crate) fn hold_at(&mut self, t_s: f64, s_m: f64) {
        self.origin_t_s = t_s;
        self.origin_m = s_m;
    }

    /// Register the boundaries reached at time `t_s` and distance `s_m`.
    pub(crate) fn advance_to(&mut self, t_s: f64, s_m: f64) {
        loop {
            // the next change of each kind, if its trigger is reached: (list index, entry)
            let time = self.by_time.get(self.next_time).and_then(|&i| {
                let at = self.changes[i].at_time_s? + self.origin_t_s;
                (t_s >= at).then_some((i, s_m))
            });
            let distance = self.by_distance.get(self.next_distance).and_then(|&i| {
                let at = self.changes[i].at_distance_m? + self.origin_m;
                (s_m >= at).then_some((i, at))
            });
            let (i, entry) = match (time, distance) {
                (Some(t), Some(d)) => {
                    if (d.1, d.0) < (t.1, t.0) {
                        self.next_distance += 1;
                        d
                    } else {
                        self.next_time += 1;
                        t
                    }
                }
                (Some(t), None) => {
                    self.next_time += 1;
                    t
                }
                (None, Some(d)) => {
                    self.next_distance += 1;
                    d
                }
                (None, None) => break,
            };
            let entry = entry.max(self.last_entry_m);
            let alpha = self.changes[i].alpha;
            self.entered.push((entry, alpha - self.last_alpha));
            self.last_alpha = alpha;
            self.last_entry_m = entry;
        }
    }

    /// Patch-averaged alpha at road distance `s_m`.
    pub(crate) fn alpha_at(&self, s_m: f64) -> f64 {
        let mut alpha = self.initial_alpha;
        for &(entry, delta) in &self.entered {
            let fraction = if self.blend_length_m > 0.0 {
                ((s_m - entry) / self.blend_length_m).clamp(0.0, 1.0)
            } else if s_m > entry {
                // left-continuous like the blend: the tick-end sample at which the boundary
                // arrives still shows the old road, the next sub-step the new one
                1.0
            } else {
                0.0
            };
            alpha += delta * fraction;
        }
        alpha
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_blends_over_the_patch() {
        let profile = RoadProfile::step_at_time(0.5, 0.5, 1.0);
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.4, 5.0);
        assert_eq!(st.alpha_at(5.0), 0.5);
        st.advance_to(0.5, 6.0);
        assert_eq!(st.alpha_at(6.0), 0.5);
        assert!((st.alpha_at(6.125) - 0.75).abs() < 1e-12);
        assert_eq!(st.alpha_at(6.25), 1.0);
        assert_eq!(st.alpha_at(100.0), 1.0);
    }

    #[test]
    fn distance_trigger_uses_its_own_distance() {
        let profile = RoadProfile {
            initial_alpha: 1.0,
            changes: vec![RoadChange {
                at_time_s: None,
                at_distance_m: Some(3.0),
                alpha: 0.5,
            }],
            transition: RoadTransition::Blend,
        };
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.1, 3.1);
        assert!((st.alpha_at(3.1) - 0.8).abs() < 1e-12);
    }

    #[test]
    fn step_transition_changes_at_once() {
        let profile = RoadProfile {
            transition: RoadTransition::Step,
            ..RoadProfile::step_at_time(0.5, 0.5, 1.0)
        };
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.4, 5.0);
        assert_eq!(st.alpha_at(5.0), 0.5);
        st.advance_to(0.5, 6.0);
        assert_eq!(st.alpha_at(6.0), 0.5);
        assert_eq!(st.alpha_at(6.0001), 1.0);
        assert_eq!(st.alpha_at(100.0), 1.0);
    }

    #[test]
    fn step_transition_with_a_distance_trigger() {
        let profile = RoadProfile {
            initial_alpha: 1.0,
            changes: vec![RoadChange {
                at_time_s: None,
                at_distance_m: Some(3.0),
                alpha: 0.5,
            }],
            transition: RoadTransition::Step,
        };
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.1, 2.9);
        assert_eq!(st.alpha_at(2.95), 1.0);
        st.advance_to(0.11, 3.1);
        // the boundary entered at its own distance, 3.0 m
        assert_eq!(st.alpha_at(3.0), 1.0);
        assert_eq!(st.alpha_at(3.05), 0.5);
    }

    #[test]
    fn transition_in_toml() {
        let p: RoadProfile = toml::from_str("initial_alpha = 0.5").unwrap();
        assert_eq!(p.transition, RoadTransition::Blend);
        let p: RoadProfile = toml::from_str("initial_alpha = 0.5\ntransition = \"step\"").unwrap();
        assert_eq!(p.transition, RoadTransition::Step);
        let err = toml::from_str::<RoadProfile>("initial_alpha = 0.5\ntransition = \"ramp\"")
            .unwrap_err()
            .to_string();
        assert!(err.contains("ramp") && err.contains("blend"), "{err}");
    }

    #[test]
    fn validation() {
        assert!(RoadProfile::constant(0.5).validate("road").is_ok());
        let err = RoadProfile::constant(f64::NAN)
            .validate("road")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("road.initial_alpha") && err.contains("NaN"),
            "{err}"
        );
        let both = RoadProfile {
            initial_alpha: 0.5,
            changes: vec![RoadChange {
                at_time_s: Some(1.0),
                at_distance_m: Some(1.0),
                alpha: 1.0,
            }],
            transition: RoadTransition::Blend,
        };
        assert!(
            both.validate("road")
                .unwrap_err()
                .to_string()
                .contains("exactly one")
        );
    }

    #[test]
    fn mixed_triggers_happen_in_the_order_they_occur() {
        // the profile: the distance change (5 m) comes before the time change (0.5 s)
        let profile = RoadProfile {
            initial_alpha: 0.5,
            changes: vec![
                RoadChange {
                    at_time_s: Some(0.5),
                    at_distance_m: None,
                    alpha: 1.0,
                },
                RoadChange {
                    at_time_s: None,
                    at_distance_m: Some(5.0),
                    alpha: 0.3,
                },
            ],
            transition: RoadTransition::Blend,
        };
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.36, 5.1);
        assert!((st.alpha_at(5.1) - (0.5 - 0.2 * 0.4)).abs() < 1e-12);
        assert!((st.alpha_at(6.0) - 0.3).abs() < 1e-12);
        st.advance_to(0.5, 6.9);
        assert!((st.alpha_at(6.9) - 0.3).abs() < 1e-12);
        assert!((st.alpha_at(7.025) - 0.65).abs() < 1e-12);
        assert!((st.alpha_at(8.0) - 1.0).abs() < 1e-12);
        // both reached in one call: taken in the order they entered the patch
        let mut st = RoadState::new(&profile, 0.25);
        st.advance_to(0.5, 6.9);
        assert!((st.alpha_at(6.9) - 0.3).abs() < 1e-12);
        assert!((st.alpha_at(100.0) - 1.0).abs() < 1e-12);
    }

    /// A road profile mixing time and distance triggers, each kind in order.
    fn mixed_profile() -> impl Strategy<Value = (RoadProfile, f64)> {
        let change = (any::<bool>(), 0.0..3.0f64, 0.05..2.0f64);
        (
            0.05..2.0f64,
            proptest::collection::vec(change, 0..8),
            any::<bool>(),
            0.01..1.0f64,
        )
            .prop_map(|(initial_alpha, raw, step, patch)| {
                let (mut t, mut d) = (0.0, 0.0);
                let changes = raw
                    .into_iter()
                    .map(|(by_time, gap, alpha)| {
                        if by_time {
                            t += gap * 0.2;
                            RoadChange {
                                at_time_s: Some(t),
                                at_distance_m: None,
                                alpha,
                            }
                        } else {
                            d += gap;
                            RoadChange {
                                at_time_s: None,
                                at_distance_m: Some(d),
                                alpha,
                            }
                        }
                    })
                    .collect();
                let transition = if step {
                    RoadTransition::Step
                } else {
                    RoadTransition::Blend
                };
                let profile = RoadProfile {
                    initial_alpha,
                    changes,
                    transition,
                };
                (profile, patch)
            })
    }

    use proptest::prelude::*;

    proptest! {
        // seeded, no regression files: every run checks the same cases
        #![proptest_config(ProptestConfig {
            cases: 512,
            failure_persistence: None,
            rng_seed: proptest::test_runner::RngSeed::Fixed(15),
            ..ProptestConfig::default()
        })]

        /// However time and distance triggers mix, the patch-averaged alpha stays within the
        /// smallest and largest alpha of the profile, and ends at the last change to occur.
        #[test]
        fn alpha_stays_within_the_profiles_alphas(
            (profile, patch) in mixed_profile(),
            speeds in proptest::collection::vec(0.0..20.0f64, 1..400),
        ) {
            prop_assert!(profile.validate("road").is_ok());
            let alphas = profile.changes.iter().map(|c| c.alpha).chain([profile.initial_alpha]);
            let lo = alphas.clone().fold(f64::INFINITY, f64::min);
            let hi = alphas.fold(f64::NEG_INFINITY, f64::max);
            let mut st = RoadState::new(&profile, patch);
            let (mut t, mut s) = (0.0, 0.0);
            st.advance_to(t, s);
            let h = 0.01;
            for v in speeds {
                t += h;
                s += v * h;
                st.advance_to(t, s);
                for probe in [s, s + 0.3 * patch, s + 2.0 * patch] {
                    let a = st.alpha_at(probe);
                    prop_assert!(a >= lo - 1e-12 && a <= hi + 1e-12, "alpha {a} at {probe} m outside [{lo}, {hi}]");
                }
            }
            // once every change has happened, far past the last entry: the last one's alpha
            if st.next_time == st.by_time.len() && st.next_distance == st.by_distance.len() {
                let far = st.alpha_at(s + 1e3);
                prop_assert!((far - st.last_alpha).abs() < 1e-9, "{far} vs {}", st.last_alpha);
            }
        }
    }
}

//! Plant faults as a scenario writes them (`[[faults]]`), and the plant-side ones as the
//! simulator applies them.
//!
//! ```toml
//! [[faults]]
//! kind = "brake-fraction"   # required: one of the kinds below
//! at_time_s = 0.5           # required: start, after brake onset (s), [0, 600]
//! duration_s = 0.3          # optional: how long (s), (0, 600]; default: to the end of the run
//! fraction = 0.5            # the kind's parameters (below)
//! ```
//!
//! Time 0 is brake onset, as for `road.changes[].at_time_s`: after the scenario's
//! `free_rolling_s` (`P = round(free_rolling_s / T)` driven ticks). A fault starting at `t`
//! acts on the control ticks that begin at or after `t` (ticks `P + round(t / T) + 1` on,
//! counting the run's first tick as 1): the plant from time `t` on, the encoders from the
//! first sample taken after `t`. A duration covers
//! `max(1, round(duration_s / T))` ticks. Faults may overlap; their effects compose
//! (fractions and lag factors multiply, drag torques add, encoder faults act in file order).
//!
//! | kind | what fails | parameters | where |
//! |---|---|---|---|
//! | `actuator-stuck` | the brake actuator's torque capacity freezes at its value (a seized valve or piston): the duty no longer moves it | none | plant (`rig_sim`) |
//! | `actuator-slow` | the actuator's time constant `1 / c31` is multiplied by `lag_factor` (a clogged line) | `lag_factor`, [1, 20] | plant |
//! | `brake-fraction` | the brake transmits `fraction` of its capacity (glazed or wet pads): turning, and as the most it can hold a locked wheel with | `fraction`, [0, 1] | plant |
//! | `road-wheel-standstill` | the road wheel's bearing seizes: an extra Coulomb torque `torque_nm` against its rotation (added to `M20` of Eq. 6), which brings it to standstill; it never turns it backwards | `torque_nm`, (0, 10] N m | plant |
//! | `encoder-bias` | one encoder's count jumps by a fixed offset (a missed index or a slipped disc) | `wheel`; exactly one of `offset_counts` (integer, [-1048576, 1048576]) and `offset_rad` ([-2 pi, 2 pi] rad, rounded to whole counts of the plant's encoder) | link (`rig_loop`) |
//! | `encoder-scale` | one encoder counts `scale` times its true increments from the fault's start (X1/X2/X4 decoding mixed up, lost pulses) | `wheel`, `scale` [0.25, 4] | link |
//! | `encoder-stopped` | one encoder's count stops changing (a cut wire, a dead sensor): it holds the last count read before the fault | `wheel` | link |
//!
//! `wheel` is `"upper"` (the braked car wheel) or `"lower"` (the road wheel). A key that is
//! not a parameter of the fault's kind is refused, as is a missing parameter.
//!
//! Ranges (reasons): `lag_factor` up to 20 makes the rig's 49 ms lag about 1 s, the slowest
//! brake `actuator.rate_per_s` allows; `torque_nm` up to 10 N m is about the brake's
//! 9.03 N m (the road wheel alone, from 50 km/h, would stop in 0.36 s); an offset of up to
//! one revolution (the finest encoder allowed has 1048576 counts); a scale from a quarter
//! (X1 read as X4) to four times.

use serde::{Deserialize, Serialize};

use crate::ConfigError;
use crate::params::Range;

/// The plausible range of every numeric fault key (see the module docs for the reasons).
pub mod fault_ranges {
    use crate::params::Range;

    /// `faults[].at_time_s` (s): within the longest time limit.
    pub const AT_TIME_S: Range = Range::closed(0.0, 600.0);
    /// `faults[].duration_s` (s): up to the longest time limit.
    pub const DURATION_S: Range = Range::above(0.0, 600.0);
    /// `faults[].lag_factor` (`actuator-slow`): the time constant times 1 to 20.
    pub const LAG_FACTOR: Range = Range::closed(1.0, 20.0);
    /// `faults[].fraction` (`brake-fraction`): a fraction of the brake's torque.
    pub const FRACTION: Range = Range::closed(0.0, 1.0);
    /// `faults[].torque_nm` (`road-wheel-standstill`, N m): up to about the brake's 9.03 N m.
    pub const TORQUE_NM: Range = Range::above(0.0, 10.0);
    /// `faults[].offset_counts` (`encoder-bias`): up to one revolution of the finest encoder.
    pub const OFFSET_COUNTS: Range = Range::closed(-1_048_576.0, 1_048_576.0);
    /// `faults[].offset_rad` (`encoder-bias`, rad): up to one revolution.
    pub const OFFSET_RAD: Range = Range::closed(-core::f64::consts::TAU, core::f64::consts::TAU);
    /// `faults[].scale` (`encoder-scale`): X1 read as X4 to X4 read as X1.
    pub const SCALE: Range = Range::closed(0.25, 4.0);
}

/// Which encoder (or wheel).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wheel {
    /// The upper (car) wheel, the braked one.
    Upper,
    /// The lower (road) wheel.
    Lower,
}

/// The kinds of fault a scenario can inject (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKindName {
    /// The actuator's capacity freezes.
    ActuatorStuck,
    /// The actuator's time constant is multiplied by `lag_factor`.
    ActuatorSlow,
    /// The brake transmits `fraction` of its capacity.
    BrakeFraction,
    /// An extra torque `torque_nm` brakes the road wheel to standstill.
    RoadWheelStandstill,
    /// One encoder's count is offset.
    EncoderBias,
    /// One encoder counts `scale` times its increments.
    EncoderScale,
    /// One encoder's count stops changing.
    EncoderStopped,
}

impl FaultKindName {
    /// Every kind, in the order of the module docs.
    pub const ALL: [Self; 7] = [
        Self::ActuatorStuck,
        Self::ActuatorSlow,
        Self::BrakeFraction,
        Self::RoadWheelStandstill,
        Self::EncoderBias,
        Self::EncoderScale,
        Self::EncoderStopped,
    ];

    /// The name in a scenario file (`actuator-stuck`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::ActuatorStuck => "actuator-stuck",
            Self::ActuatorSlow => "actuator-slow",
            Self::BrakeFraction => "brake-fraction",
            Self::RoadWheelStandstill => "road-wheel-standstill",
            Self::EncoderBias => "encoder-bias",
            Self::EncoderScale => "encoder-scale",
            Self::EncoderStopped => "encoder-stopped",
        }
    }

    /// The parameters this kind takes (besides `kind`, `at_time_s`, `duration_s`).
    pub fn parameters(self) -> &'static [&'static str] {
        match self {
            Self::ActuatorStuck => &[],
            Self::ActuatorSlow => &["lag_factor"],
            Self::BrakeFraction => &["fraction"],
            Self::RoadWheelStandstill => &["torque_nm"],
            Self::EncoderBias => &["wheel", "offset_counts", "offset_rad"],
            Self::EncoderScale => &["wheel", "scale"],
            Self::EncoderStopped => &["wheel"],
        }
    }

    /// Acts in the plant (`rig_sim`) rather than between the rig and the controller.
    pub fn is_plant_side(self) -> bool {
        matches!(
            self,
            Self::ActuatorStuck
                | Self::ActuatorSlow
                | Self::BrakeFraction
                | Self::RoadWheelStandstill
        )
    }
}

/// One `[[faults]]` entry as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// What fails.
    pub kind: FaultKindName,
    /// Start, after brake onset (s).
    pub at_time_s: f64,
    /// How long (s); `None`: to the end of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// `actuator-slow`: the time constant's factor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag_factor: Option<f64>,
    /// `brake-fraction`: the fraction of the capacity transmitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction: Option<f64>,
    /// `road-wheel-standstill`: the extra torque on the road wheel (N m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_nm: Option<f64>,
    /// Encoder faults: which encoder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<Wheel>,
    /// `encoder-bias`: the offset in counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_counts: Option<i64>,
    /// `encoder-bias`: the offset in radians (rounded to whole counts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_rad: Option<f64>,
    /// `encoder-scale`: the factor on the count's increments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
}

impl FaultSpec {
    /// A fault of `kind` from `at_time_s` to the end, without parameters (set them).
    pub fn new(kind: FaultKindName, at_time_s: f64) -> Self {
        Self {
            kind,
            at_time_s,
            duration_s: None,
            lag_factor: None,
            fraction: None,
            torque_nm: None,
            wheel: None,
            offset_counts: None,
            offset_rad: None,
            scale: None,
        }
    }

    /// The parameters that are given, by name.
    fn given(&self) -> [(&'static str, bool); 7] {
        [
            ("lag_factor", self.lag_factor.is_some()),
            ("fraction", self.fraction.is_some()),
            ("torque_nm", self.torque_nm.is_some()),
            ("wheel", self.wheel.is_some()),
            ("offset_counts", self.offset_counts.is_some()),
            ("offset_rad", self.offset_rad.is_some()),
            ("scale", self.scale.is_some()),
        ]
    }

    /// Check the fault `faults[index]`: its times and parameters against their ranges
    /// ([`fault_ranges`]), no parameter of another kind, none missing.
    pub fn validate(&self, key: &str) -> Result<(), ConfigError> {
        use fault_ranges as r;
        r::AT_TIME_S.check(&format!("{key}.at_time_s"), self.at_time_s)?;
        if let Some(d) = self.duration_s {
            r::DURATION_S.check(&format!("{key}.duration_s"), d)?;
        }
        let kind = self.kind;
        let takes = kind.parameters();
        for (name, given) in self.given() {
            if given && !takes.contains(&name) {
                let allowed = if takes.is_empty() {
                    "none".to_string()
                } else {
                    takes.join(", ")
                };
                return Err(ConfigError::Invalid {
                    key: format!("{key}.{name}"),
                    message: format!(
                        "not a parameter of kind '{}' (its parameters: {allowed})",
                        kind.name()
                    ),
                });
            }
        }
        // named by the kind's key, which is in the file (the missing one is not)
        let missing = |name: &str| ConfigError::Invalid {
            key: format!("{key}.kind"),
            message: format!("'{}' needs {name}, which is missing", kind.name()),
        };
        let need = |value: Option<f64>, name: &str, range: Range| -> Result<(), ConfigError> {
            let v = value.ok_or_else(|| missing(name))?;
            range.check(&format!("{key}.{name}"), v)
        };
        match kind {
            FaultKindName::ActuatorStuck => {}
            FaultKindName::ActuatorSlow => need(self.lag_factor, "lag_factor", r::LAG_FACTOR)?,
            FaultKindName::BrakeFraction => need(self.fraction, "fraction", r::FRACTION)?,
            FaultKindName::RoadWheelStandstill => {
                need(self.torque_nm, "torque_nm", r::TORQUE_NM)?;
            }
            FaultKindName::EncoderBias => {
                self.wheel.ok_or_else(|| missing("wheel"))?;
                match (self.offset_counts, self.offset_rad) {
                    (Some(c), None) => {
                        r::OFFSET_COUNTS.check(&format!("{key}.offset_counts"), c as f64)?;
                    }
                    (None, Some(rad)) => r::OFFSET_RAD.check(&format!("{key}.offset_rad"), rad)?,
                    _ => {
                        return Err(ConfigError::Invalid {
                            key: format!("{key}.kind"),
                            message: "'encoder-bias' needs exactly one of offset_counts and \
                                      offset_rad"
                                .into(),
                        });
                    }
                }
            }
            FaultKindName::EncoderScale => {
                self.wheel.ok_or_else(|| missing("wheel"))?;
                need(self.scale, "scale", r::SCALE)?;
            }
            FaultKindName::EncoderStopped => {
                self.wheel.ok_or_else(|| missing("wheel"))?;
            }
        }
        Ok(())
    }

    /// The ticks it acts on at control period `period_s` when brake onset follows
    /// `onset_tick` ticks of free rolling: `(first, count)`, the run's first tick counted as
    /// 1; `count` is `u64::MAX` for a fault to the end of the run.
    pub fn ticks(&self, period_s: f64, onset_tick: u64) -> (u64, u64) {
        let first = onset_tick + (self.at_time_s / period_s).round() as u64 + 1;
        let count = self
            .duration_s
            .map_or(u64::MAX, |d| ((d / period_s).round() as u64).max(1));
        (first, count)
    }

    /// The plant-side fault, if this is one (with its ticks, [`FaultSpec::ticks`]).
    pub fn plant_fault(&self, period_s: f64, onset_tick: u64) -> Option<PlantFault> {
        let kind = match self.kind {
            FaultKindName::ActuatorStuck => PlantFaultKind::ActuatorStuck,
            FaultKindName::ActuatorSlow => PlantFaultKind::ActuatorSlow {
                lag_factor: self.lag_factor?,
            },
            FaultKindName::BrakeFraction => PlantFaultKind::BrakeFraction {
                fraction: self.fraction?,
            },
            FaultKindName::RoadWheelStandstill => PlantFaultKind::RoadWheelDrag {
                torque_nm: self.torque_nm?,
            },
            _ => return None,
        };
        let (start_tick, ticks) = self.ticks(period_s, onset_tick);
        Some(PlantFault {
            kind,
            start_tick,
            ticks,
        })
    }
}

/// What a plant fault does while it is active.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantFaultKind {
    /// The actuator's capacity stays where it is.
    ActuatorStuck,
    /// The actuator's time constant times `lag_factor` (its rate `c31` divided by it).
    ActuatorSlow {
        /// Factor on the time constant.
        lag_factor: f64,
    },
    /// The brake transmits `fraction` of its capacity.
    BrakeFraction {
        /// Fraction transmitted.
        fraction: f64,
    },
    /// An extra Coulomb torque against the road wheel's rotation (N m).
    RoadWheelDrag {
        /// The torque (N m).
        torque_nm: f64,
    },
}

/// One plant fault over the ticks `[start_tick, start_tick + ticks)` (the first tick is 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantFault {
    /// What it does.
    pub kind: PlantFaultKind,
    /// The first tick it acts on.
    pub start_tick: u64,
    /// How many ticks (`u64::MAX`: to the end).
    pub ticks: u64,
}

impl PlantFault {
    /// It acts on tick `tick`.
    pub fn active(&self, tick: u64) -> bool {
        tick >= self.start_tick && tick - self.start_tick < self.ticks
    }
}

/// Check every fault of a scenario, naming `faults[i]`.
pub(crate) fn validate_all(faults: &[FaultSpec]) -> Result<(), ConfigError> {
    for (i, f) in faults.iter().enumerate() {
        f.validate(&format!("faults[{i}]"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    const ROAD: &str = "[road]\ninitial_alpha = 0.5\n";

    fn parse(faults: &str) -> Result<Scenario, ConfigError> {
        Scenario::from_toml_str(&format!("{ROAD}{faults}"), "t.toml", true)
    }

    fn err(faults: &str) -> String {
        parse(faults).unwrap_err().to_string()
    }

    #[test]
    fn every_kind_parses_with_its_parameters_and_round_trips() {
        let text = "[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = 0.5\nduration_s = 0.2\n\
                    [[faults]]\nkind = \"actuator-slow\"\nat_time_s = 0.5\nlag_factor = 10\n\
                    [[faults]]\nkind = \"brake-fraction\"\nat_time_s = 1\nfraction = 0\n\
                    [[faults]]\nkind = \"road-wheel-standstill\"\nat_time_s = 1\ntorque_nm = 2\n\
                    [[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"lower\"\noffset_counts = -200\n\
                    [[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"upper\"\noffset_rad = 0.5\n\
                    [[faults]]\nkind = \"encoder-scale\"\nat_time_s = 1\nwheel = \"upper\"\nscale = 2\n\
                    [[faults]]\nkind = \"encoder-stopped\"\nat_time_s = 1\nwheel = \"upper\"\n";
        let s = parse(text).unwrap();
        assert_eq!(s.faults.len(), 8);
        assert_eq!(s.faults[1].lag_factor, Some(10.0));
        assert_eq!(s.faults[4].offset_counts, Some(-200));
        assert_eq!(s.faults[5].wheel, Some(Wheel::Upper));
        // four plant-side ones, at 1 ms: from tick round(t / T) + 1
        let plant = s.plant_faults();
        assert_eq!(plant.len(), 4);
        assert_eq!(plant[0].kind, PlantFaultKind::ActuatorStuck);
        assert_eq!((plant[0].start_tick, plant[0].ticks), (501, 200));
        assert_eq!((plant[3].start_tick, plant[3].ticks), (1001, u64::MAX));
        assert!(!plant[0].active(500) && plant[0].active(501) && plant[0].active(700));
        assert!(!plant[0].active(701));
        let back = Scenario::from_toml_str(&toml::to_string(&s).unwrap(), "t", true).unwrap();
        assert_eq!(back, s);
        // after 0.3 s of free rolling, the times count from brake onset
        let mut rolled = s.clone();
        rolled.free_rolling_s = 0.3;
        assert_eq!(rolled.onset_tick(), 300);
        assert_eq!(rolled.plant_faults()[0].start_tick, 801);
        // no faults: nothing written
        let plain = toml::to_string(&parse("").unwrap()).unwrap();
        assert!(!plain.contains("faults"), "{plain}");
    }

    #[test]
    fn errors_name_the_key_as_written_and_the_value() {
        let f = "[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = 0.5\n";
        assert_eq!(
            err(&format!(
                "{f}[[faults]]\nkind = \"brake-fraction\"\nat_time_s = 1\nfraction = 1.5\n"
            )),
            "faults[1].fraction = 1.5: outside the allowed range [0, 1]"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = -1\n"),
            "faults[0].at_time_s = -1: outside the allowed range [0, 600]"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = 1\nduration_s = 0\n"),
            "faults[0].duration_s = 0: outside the allowed range (0, 600]"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"actuator-slow\"\nat_time_s = 1\nlag_factor = nan\n"),
            "faults[0].lag_factor = NaN: outside the allowed range [1, 20]"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"road-wheel-standstill\"\nat_time_s = 1\ntorque_nm = 0\n"),
            "faults[0].torque_nm = 0: outside the allowed range (0, 10]"
        );
        assert_eq!(
            err(
                "[[faults]]\nkind = \"encoder-scale\"\nat_time_s = 1\nwheel = \"upper\"\nscale = 5\n"
            ),
            "faults[0].scale = 5: outside the allowed range [0.25, 4]"
        );
        assert_eq!(
            err(
                "[[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"upper\"\noffset_counts = 2000000\n"
            ),
            "faults[0].offset_counts = 2000000: outside the allowed range [-1048576, 1048576]"
        );
        assert_eq!(
            err(
                "[[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"upper\"\noffset_rad = 7\n"
            ),
            "faults[0].offset_rad = 7: outside the allowed range [-6.283185307179586, 6.283185307179586]"
        );
        // a parameter of another kind, a missing one, both offsets
        assert_eq!(
            err("[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = 1\nfraction = 0.5\n"),
            "faults[0].fraction: not a parameter of kind 'actuator-stuck' (its parameters: none)"
        );
        assert_eq!(
            err(
                "[[faults]]\nkind = \"brake-fraction\"\nat_time_s = 1\nwheel = \"upper\"\nfraction = 0.5\n"
            ),
            "faults[0].wheel: not a parameter of kind 'brake-fraction' (its parameters: fraction)"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"brake-fraction\"\nat_time_s = 1\n"),
            "faults[0].kind: 'brake-fraction' needs fraction, which is missing"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"encoder-stopped\"\nat_time_s = 1\n"),
            "faults[0].kind: 'encoder-stopped' needs wheel, which is missing"
        );
        assert_eq!(
            err("[[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"upper\"\n"),
            "faults[0].kind: 'encoder-bias' needs exactly one of offset_counts and offset_rad"
        );
        // unknown keys and kinds, wrong types, a missing start: the TOML parser names them
        for (text, needle) in [
            (
                "kind = \"actuator-stuck\"\nat_time_s = 1\nfractoin = 0.5\n",
                "unknown field `fractoin`",
            ),
            (
                "kind = \"brake-failure\"\nat_time_s = 1\n",
                "unknown variant `brake-failure`",
            ),
            (
                "kind = \"encoder-stopped\"\nat_time_s = 1\nwheel = \"middle\"\n",
                "unknown variant `middle`",
            ),
            (
                "kind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"upper\"\noffset_counts = 1.5\n",
                "offset_counts",
            ),
            ("kind = \"actuator-stuck\"\n", "missing field `at_time_s`"),
            ("at_time_s = 1\n", "missing field `kind`"),
        ] {
            let e = err(&format!("[[faults]]\n{text}"));
            assert!(e.starts_with("t.toml: TOML parse error"), "{e}");
            assert!(e.contains(needle), "{needle}: {e}");
        }
        assert!(err("faults = 3\n").contains("faults"));
    }

    #[test]
    fn the_simulator_applies_plant_faults_on_their_ticks_only() {
        use crate::{Command, Drive};
        let run = |faults: &str, duty: fn(u64) -> f64| {
            let s = parse(faults).unwrap();
            let mut sim = s.simulator();
            (1..=600u64)
                .map(|k| {
                    sim.step(&Command {
                        brake_duty: duty(k),
                        drive: Drive::Released,
                        ideal_slip: None,
                    })
                    .truth
                })
                .collect::<Vec<_>>()
        };
        let step_up = |k: u64| if k < 300 { 0.5 } else { 0.6 };
        let sound = run("", step_up);
        // stuck from 0.3 s: the capacity stays at tick 300's start value
        let stuck = run(
            "[[faults]]\nkind = \"actuator-stuck\"\nat_time_s = 0.299\n",
            step_up,
        );
        assert_eq!(stuck[..299], sound[..299]);
        assert!(
            stuck[299..]
                .iter()
                .all(|t| t.brake_capacity_nm == sound[298].brake_capacity_nm)
        );
        assert!(sound[599].brake_capacity_nm > sound[298].brake_capacity_nm + 1.0);
        // a fifth of the torque while the fault lasts (0.1 s), then the whole again
        let fraction = run(
            "[[faults]]\nkind = \"brake-fraction\"\nat_time_s = 0.2\nduration_s = 0.1\nfraction = 0.2\n",
            |_| 0.45,
        );
        let sound_45 = run("", |_| 0.45);
        assert_eq!(fraction[..200], sound_45[..200]);
        let t = fraction[250];
        assert!(
            (t.brake_torque_nm - 0.2 * t.brake_capacity_nm).abs() < 1e-12,
            "{t:?}"
        );
        assert!((fraction[350].brake_torque_nm - fraction[350].brake_capacity_nm).abs() < 1e-12);
        // slower actuator: the step up of the duty takes longer
        let slow = run(
            "[[faults]]\nkind = \"actuator-slow\"\nat_time_s = 0.299\nlag_factor = 10\n",
            step_up,
        );
        assert_eq!(slow[..299], sound[..299]);
        let rise = |ts: &[crate::Truth]| ts[349].brake_capacity_nm - ts[298].brake_capacity_nm;
        assert!(
            rise(&slow) < 0.2 * rise(&sound),
            "{} {}",
            rise(&slow),
            rise(&sound)
        );
        // the road wheel's drag: it decelerates faster, and never turns backwards
        let drag = run(
            "[[faults]]\nkind = \"road-wheel-standstill\"\nat_time_s = 0\ntorque_nm = 10\n",
            |_| 0.0,
        );
        assert!(drag[300].lower_omega_rad_s < sound_coast_w2(&parse("").unwrap()) - 50.0);
        assert!(drag[599].lower_omega_rad_s < 1.0, "{:?}", drag[599]);
        assert!(drag.iter().all(|t| t.lower_omega_rad_s >= 0.0));
        // the energy balance holds with the faults: the seized bearing's torque is bearing
        // dissipation, the weaker brake's is brake dissipation
        for run in [&drag, &fraction, &stuck, &slow] {
            let (a, b) = (run[0], run[599]);
            let dissipated = |t: &crate::Truth| {
                t.tire_dissipated_j + t.brake_dissipated_j + t.bearing_dissipated_j - t.motor_work_j
            };
            let lost = a.kinetic_energy_j - b.kinetic_energy_j;
            let booked = dissipated(&b) - dissipated(&a);
            assert!(
                (lost - booked).abs() <= 1e-4 * a.kinetic_energy_j,
                "lost {lost} J, dissipated {booked} J"
            );
        }
    }

    /// The road wheel's speed after 0.3 s with the brake released and no fault.
    fn sound_coast_w2(s: &Scenario) -> f64 {
        let mut sim = s.simulator();
        let mut w2 = 0.0;
        for _ in 0..301 {
            w2 = sim
                .step(&crate::Command {
                    brake_duty: 0.0,
                    drive: crate::Drive::Released,
                    ideal_slip: None,
                })
                .truth
                .lower_omega_rad_s;
        }
        w2
    }
}

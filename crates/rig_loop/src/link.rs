//! Links: what sits between the rig and the controller. The rig's sample travels to the
//! controller through [`Link::to_controller`] (a fault may alter it, repeat an old one or
//! lose it), and the controller's duty travels to the brake through [`Link::to_plant`].
//!
//! [`Direct`] changes nothing. [`Fault`] is one fault over a window of ticks, as the fault
//! tests inject them; links compose with [`LinkExt::then`] (the first link sits next to the
//! rig). Windows count the rig's ticks (the sample's `tick`, 1 after the first step).

use abs_rt::controller::Inputs;
pub use rig_sim::Wheel;

/// What sits between the rig and the controller.
pub trait Link {
    /// The sample of rig tick `tick` (the controller's inputs built from it, or `None` if an
    /// earlier link lost it) on its way to the controller; returns what arrives.
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs>;

    /// The duty the controller commanded, on its way to the brake for rig tick `tick` (the
    /// tick about to be simulated); returns what the brake receives.
    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        let _ = tick;
        duty
    }

    /// Forget what a previous run left (the engine calls it at the start of every run).
    fn reset(&mut self) {}
}

impl<L: Link + ?Sized> Link for &mut L {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        (**self).to_controller(tick, inputs)
    }
    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        (**self).to_plant(tick, duty)
    }
    fn reset(&mut self) {
        (**self).reset();
    }
}

/// A boxed link; `Box<dyn Link + Send>` keeps the engine `Send` (a rayon campaign moves runs
/// across threads).
impl<L: Link + ?Sized> Link for Box<L> {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        (**self).to_controller(tick, inputs)
    }
    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        (**self).to_plant(tick, duty)
    }
    fn reset(&mut self) {
        (**self).reset();
    }
}

/// Everything passes unchanged.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Direct;

impl Link for Direct {
    fn to_controller(&mut self, _tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        inputs
    }
}

/// `first` next to the rig, then `second` next to the controller: samples go through
/// `first` then `second`, commands through `second` then `first`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Chain<A, B> {
    /// The link next to the rig.
    pub first: A,
    /// The link next to the controller.
    pub second: B,
}

impl<A: Link, B: Link> Link for Chain<A, B> {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        let inputs = self.first.to_controller(tick, inputs);
        self.second.to_controller(tick, inputs)
    }
    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        let duty = self.second.to_plant(tick, duty);
        self.first.to_plant(tick, duty)
    }
    fn reset(&mut self) {
        self.first.reset();
        self.second.reset();
    }
}

/// Composition of links.
pub trait LinkExt: Link + Sized {
    /// This link next to the rig, `next` after it towards the controller.
    fn then<B: Link>(self, next: B) -> Chain<Self, B> {
        Chain {
            first: self,
            second: next,
        }
    }
}

impl<L: Link> LinkExt for L {}

/// What a [`Fault`] does while it is active.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The encoder counts read off by these counts (a spike; a negative offset on both is a
    /// backward glitch).
    CountOffset {
        /// Added to the upper count.
        upper: i64,
        /// Added to the road-wheel count.
        lower: i64,
    },
    /// The samples never reach the controller (the brake keeps the last duty).
    Lost,
    /// The last sample that passed before the fault arrives again instead (the rig's clock
    /// stalls).
    Repeated,
    /// The true friction fed to `oracle` reads this value (NaN, say).
    TrueMu(f64),
    /// The brake receives duty 0 whatever the controller commands.
    BrakeReleased,
    /// One encoder counts `scale` times its true increments from the fault's start: its
    /// count reads `c0 + round(scale (c - c0))`, `c0` the count of the last sample before
    /// the fault (a scenario's `encoder-scale`).
    CountScale {
        /// Which encoder.
        wheel: Wheel,
        /// Factor on the increments.
        scale: f64,
    },
    /// One encoder's count stops changing: it reads the count of the last sample before the
    /// fault (a scenario's `encoder-stopped`).
    CountStopped {
        /// Which encoder.
        wheel: Wheel,
    },
}

/// One fault over the rig ticks `[start_tick, start_tick + ticks)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What it does.
    pub kind: FaultKind,
    /// First rig tick it acts on.
    pub start_tick: u64,
    /// How many ticks it lasts (`u64::MAX`: to the end).
    pub ticks: u64,
    /// The last sample that passed while the fault was not repeating (for `Repeated`).
    last_passed: Option<Inputs>,
    /// The last sample that arrived while the fault was not active, as it arrived (the
    /// anchor of `CountScale` and `CountStopped`).
    before: Option<Inputs>,
}

impl Fault {
    /// `kind` over `ticks` rig ticks from `start_tick`.
    pub const fn new(kind: FaultKind, start_tick: u64, ticks: u64) -> Self {
        Self {
            kind,
            start_tick,
            ticks,
            last_passed: None,
            before: None,
        }
    }

    /// The fault acts on rig tick `tick`.
    pub fn active(&self, tick: u64) -> bool {
        tick >= self.start_tick && tick - self.start_tick < self.ticks
    }
}

impl Link for Fault {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        let active = self.active(tick);
        let mut inputs = inputs?;
        if !active {
            self.before = Some(inputs);
        }
        let anchor = self.before.unwrap_or(inputs);
        if active {
            match self.kind {
                FaultKind::CountOffset { upper, lower } => {
                    inputs.upper_counts += upper;
                    inputs.lower_counts += lower;
                }
                FaultKind::Lost => {
                    self.last_passed = Some(inputs);
                    return None;
                }
                FaultKind::Repeated => return Some(self.last_passed.unwrap_or(inputs)),
                FaultKind::TrueMu(mu) => inputs.true_mu = mu,
                FaultKind::BrakeReleased => {}
                FaultKind::CountScale { wheel, scale } => {
                    let (count, c0) = counts(&mut inputs, &anchor, wheel);
                    *count = c0 + (scale * (*count - c0) as f64).round() as i64;
                }
                FaultKind::CountStopped { wheel } => {
                    let (count, c0) = counts(&mut inputs, &anchor, wheel);
                    *count = c0;
                }
            }
        }
        self.last_passed = Some(inputs);
        Some(inputs)
    }

    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        if self.kind == FaultKind::BrakeReleased && self.active(tick) {
            0.0
        } else {
            duty
        }
    }

    fn reset(&mut self) {
        self.last_passed = None;
        self.before = None;
    }
}

/// `wheel`'s count in `inputs` (to change) and in `anchor`.
fn counts<'a>(inputs: &'a mut Inputs, anchor: &Inputs, wheel: Wheel) -> (&'a mut i64, i64) {
    match wheel {
        Wheel::Upper => (&mut inputs.upper_counts, anchor.upper_counts),
        Wheel::Lower => (&mut inputs.lower_counts, anchor.lower_counts),
    }
}

/// Links in a row, the first next to the rig (a scenario's encoder faults, in file order).
/// Empty: everything passes unchanged.
impl<L: Link> Link for Vec<L> {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        self.iter_mut()
            .fold(inputs, |inputs, link| link.to_controller(tick, inputs))
    }
    fn to_plant(&mut self, tick: u64, duty: f64) -> f64 {
        self.iter_mut()
            .rev()
            .fold(duty, |duty, link| link.to_plant(tick, duty))
    }
    fn reset(&mut self) {
        for link in self.iter_mut() {
            link.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(tick: u64) -> Option<Inputs> {
        Some(Inputs {
            tick,
            upper_counts: 10 * tick as i64,
            lower_counts: 11 * tick as i64,
            brake_request: true,
            true_mu: 0.17,
        })
    }

    #[test]
    fn faults_act_on_their_window_only() {
        let mut spike = Fault::new(
            FaultKind::CountOffset {
                upper: 1000,
                lower: 0,
            },
            5,
            1,
        );
        assert_eq!(spike.to_controller(4, inputs(4)), inputs(4));
        assert_eq!(
            spike.to_controller(5, inputs(5)).unwrap().upper_counts,
            1050
        );
        assert_eq!(spike.to_controller(6, inputs(6)), inputs(6));

        let mut lost = Fault::new(FaultKind::Lost, 2, 2);
        let got: Vec<bool> = (1..=4)
            .map(|k| lost.to_controller(k, inputs(k)).is_some())
            .collect();
        assert_eq!(got, [true, false, false, true]);

        let mut stall = Fault::new(FaultKind::Repeated, 3, 2);
        let ticks: Vec<u64> = (1..=5)
            .map(|k| stall.to_controller(k, inputs(k)).unwrap().tick)
            .collect();
        assert_eq!(ticks, [1, 2, 2, 2, 5]);

        // a new run starts without the old one's samples
        stall.reset();
        assert_eq!(stall.to_controller(3, inputs(3)).unwrap().tick, 3);

        let mut release = Fault::new(FaultKind::BrakeReleased, 10, u64::MAX);
        assert_eq!(
            (release.to_plant(9, 0.7), release.to_plant(10, 0.7)),
            (0.7, 0.0)
        );
    }

    #[test]
    fn encoder_faults_scale_or_hold_the_count_from_the_last_sample_before() {
        let mut scale = Fault::new(
            FaultKind::CountScale {
                wheel: Wheel::Upper,
                scale: 0.5,
            },
            3,
            2,
        );
        let got: Vec<(i64, i64)> = (1..=5)
            .map(|k| {
                let i = scale.to_controller(k, inputs(k)).unwrap();
                (i.upper_counts, i.lower_counts)
            })
            .collect();
        // anchored at tick 2's 20 counts: 20 + 0.5 * 10, 20 + 0.5 * 20; then true again
        assert_eq!(got, [(10, 11), (20, 22), (25, 33), (30, 44), (50, 55)]);

        let mut stopped = Fault::new(
            FaultKind::CountStopped {
                wheel: Wheel::Lower,
            },
            2,
            u64::MAX,
        );
        let lower: Vec<i64> = (1..=4)
            .map(|k| stopped.to_controller(k, inputs(k)).unwrap().lower_counts)
            .collect();
        assert_eq!(lower, [11, 11, 11, 11]);
        stopped.reset();
        assert_eq!(
            stopped.to_controller(3, inputs(3)).unwrap().lower_counts,
            33
        );

        let mut row = vec![
            Fault::new(FaultKind::BrakeReleased, 1, 1),
            Fault::new(FaultKind::Lost, 2, 1),
        ];
        assert_eq!((row.to_plant(1, 0.7), row.to_plant(2, 0.7)), (0.0, 0.7));
        assert!(row.to_controller(2, inputs(2)).is_none());
        assert_eq!(Vec::<Fault>::new().to_controller(2, inputs(2)), inputs(2));
    }

    #[test]
    fn chains_run_in_order() {
        let mut chain = Fault::new(FaultKind::TrueMu(f64::NAN), 1, 1)
            .then(Fault::new(FaultKind::Lost, 2, 1))
            .then(Direct);
        assert!(chain.to_controller(1, inputs(1)).unwrap().true_mu.is_nan());
        assert!(chain.to_controller(2, inputs(2)).is_none());
        assert_eq!(chain.to_controller(3, inputs(3)), inputs(3));
    }
}

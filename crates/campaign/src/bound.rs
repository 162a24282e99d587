//! The physical bound of a draw: the best any controller through this brake can do at its
//! road changes.
//!
//! The bound run is `oracle` (scheduled on the true friction) with the brake released at
//! every road change: from the tick after the one during which a boundary entered the
//! contact patch (the first duty that can act on the new road, as the "release" controller
//! of `examples/road_change_study.rs` does) until the true slip is back at or below its level
//! and not rising: at the end of a tick, the slip at most `max(target, slip at the end of
//! the change's tick)` and at most the slip of the tick before. The level is the target, or
//! the slip the controller held when the change came if that was higher (a plant whose radii
//! differ from the controller's model holds a true slip above the target). After that
//! `oracle` brakes again. A change during a release restarts it. After a change to a grippier road the slip falls at once, so the release lasts
//! one tick; after a change to a more slippery road it lasts while the wheel is above the
//! target (locked or not). More brake torque only ever slows the upper wheel further, so no
//! controller through the same brake, learning of the change when it happens, holds the
//! wheel above the target (or locked) for less time: the bound's `wheel_lock_s` is the
//! least lock time of the draw (up to `oracle`'s own behaviour between the changes), and
//! `lock_runs_beyond_bound` counts the runs whose lock lasts longer than it plus
//! [`LOCK_MARGIN_S`].
//!
//! The engine's seams do it: an observer sees the road change (an event of the truth) and
//! the slip at the end of each tick, and a link between the controller and the brake
//! ([`rig_loop::Link::to_plant`]) gives duty 0 while the release lasts; they share one
//! state.

use std::cell::RefCell;
use std::rc::Rc;

use abs_rt::controller::Inputs;
use rig_loop::{Event, EventKind, Link, Observer, TickRecord};

/// Lock time allowed beyond the bound's before a run counts as `lock_runs_beyond_bound`
/// (s): 50 ms.
pub const LOCK_MARGIN_S: f64 = 0.05;

#[derive(Debug, Default)]
struct State {
    releasing: bool,
    /// Ticks released in the current release.
    released_ticks: u64,
    /// Ticks released over the run.
    total_ticks: u64,
    last_slip: f64,
    /// The slip at or below which the current release ends.
    level: f64,
}

/// The link that releases the brake (shares its state with [`ReleaseWatch`]).
#[derive(Debug, Clone)]
pub struct ReleaseAtChanges {
    state: Rc<RefCell<State>>,
}

/// The observer that starts and ends the releases.
#[derive(Debug, Clone)]
pub struct ReleaseWatch {
    state: Rc<RefCell<State>>,
    target: f64,
}

/// A link and its observer for a run with target slip `target`.
pub fn release_at_changes(target: f64) -> (ReleaseAtChanges, ReleaseWatch) {
    let state = Rc::new(RefCell::new(State::default()));
    (
        ReleaseAtChanges {
            state: Rc::clone(&state),
        },
        ReleaseWatch { state, target },
    )
}

impl ReleaseWatch {
    /// Ticks during which the brake was released over the run.
    pub fn total_released_ticks(&self) -> u64 {
        self.state.borrow().total_ticks
    }
}

impl Link for ReleaseAtChanges {
    fn to_controller(&mut self, _tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        inputs
    }

    fn to_plant(&mut self, _tick: u64, duty: f64) -> f64 {
        let mut s = self.state.borrow_mut();
        if s.releasing {
            s.released_ticks += 1;
            s.total_ticks += 1;
            0.0
        } else {
            duty
        }
    }

    fn reset(&mut self) {
        *self.state.borrow_mut() = State::default();
    }
}

impl Observer for ReleaseWatch {
    fn on_event(&mut self, event: &Event) {
        if matches!(event.kind, EventKind::RoadChange { .. }) {
            let mut s = self.state.borrow_mut();
            s.releasing = true;
            s.released_ticks = 0;
            s.level = f64::NAN;
        }
    }

    fn on_tick(&mut self, record: &TickRecord) {
        let slip = record.sample.truth.slip;
        let mut s = self.state.borrow_mut();
        if s.releasing && s.level.is_nan() {
            // the change's own tick: its slip sets the level
            s.level = self.target.max(slip);
        } else if s.releasing && s.released_ticks > 0 && slip <= s.level && slip <= s.last_slip {
            s.releasing = false;
        }
        s.last_slip = slip;
    }
}

//! The clock policy: run as fast as possible, or pace the loop against the wall clock at one
//! tick per control period (`absrig run --realtime`). Pacing only waits; it never changes
//! what the loop computes, and its figures stay out of the metrics.

use std::time::{Duration, Instant};

use serde::Serialize;

/// How the loop is timed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Pacing {
    /// Every tick right after the previous one (simulations, tests, campaigns).
    #[default]
    AsFastAsPossible,
    /// The controller of tick `k` runs no earlier than `(k - 1) T` after the start, as on the
    /// rig: sleep to within [`WallClock::SPIN`] of the deadline, then spin.
    WallClock,
}

/// Pacing report of a [`Pacing::WallClock`] run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RealtimeReport {
    /// 99th percentile of the wake-up lateness (us).
    pub jitter_us_p99: f64,
    /// Largest wake-up lateness (us).
    pub jitter_us_max: f64,
    /// Ticks whose work finished after their deadline.
    pub deadline_misses: u64,
}

/// The wall-clock pacer of [`Pacing::WallClock`].
#[derive(Debug, Clone)]
pub struct WallClock {
    start: Instant,
    lateness_us: Vec<f64>,
    misses: u64,
}

impl WallClock {
    /// How long before a deadline the pacer stops sleeping and spins: OS sleeps overshoot
    /// by tens of microseconds.
    pub const SPIN: Duration = Duration::from_micros(200);

    /// Starts the clock now.
    pub fn start() -> Self {
        Self {
            start: Instant::now(),
            lateness_us: Vec::new(),
            misses: 0,
        }
    }

    fn at(&self, time_s: f64) -> Instant {
        self.start + Duration::try_from_secs_f64(time_s.max(0.0)).unwrap_or(Duration::MAX / 4)
    }

    /// Waits until `time_s` after the start (the start of the tick whose sample has just
    /// arrived), records how late it woke and returns it (ns).
    pub fn wait_until(&mut self, time_s: f64) -> u64 {
        let deadline = self.at(time_s);
        let now = Instant::now();
        if now + Self::SPIN < deadline {
            std::thread::sleep(deadline - now - Self::SPIN);
        }
        while Instant::now() < deadline {
            std::hint::spin_loop();
        }
        let late = Instant::now().saturating_duration_since(deadline);
        self.lateness_us.push(late.as_secs_f64() * 1e6);
        u64::try_from(late.as_nanos()).unwrap_or(u64::MAX)
    }

    /// Counts a miss if the tick's work ended after `deadline_s`.
    pub fn finished_by(&mut self, deadline_s: f64) {
        if Instant::now() > self.at(deadline_s) {
            self.misses += 1;
        }
    }

    /// The report so far.
    pub fn report(&self) -> RealtimeReport {
        let mut late = self.lateness_us.clone();
        late.sort_by(f64::total_cmp);
        RealtimeReport {
            jitter_us_p99: crate::metrics::percentile(&late, 0.99).unwrap_or(0.0),
            jitter_us_max: late.last().copied().unwrap_or(0.0),
            deadline_misses: self.misses,
        }
    }
}

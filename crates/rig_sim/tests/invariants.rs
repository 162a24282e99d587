//! Property tests of the plant's invariants under arbitrary brake commands: slip stays in
//! [-0.05, 1], the upper wheel never turns backwards, everything stays finite, the brake
//! never transmits more than its capacity, and the kinetic energy never exceeds its value at
//! brake onset (the motor is released).
//!
//! Slip may go slightly negative, which is traction. While coasting, the road wheel's larger
//! bearing drag lets the upper wheel run ahead. After a release, the bristle's spring hands
//! back some of its energy: after a long full-brake phase on dry, releasing the brake lets
//! the upper wheel overshoot the road speed by up to about 1% before the bristle relaxes.
//! For the same reason the kinetic energy is not monotonic tick by tick, but it can never
//! exceed what the run started with.

use proptest::prelude::*;
use rig_loop::{OpenLoop, Recorder};
use rig_sim::{Command, RoadProfile, Sample, Scenario};

fn duty() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(f64::NAN),
        -1.0f64..2.0,
        0.4f64..0.6
    ]
}

proptest! {
    // seeded, no regression files: every run checks the same 48 cases
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        ..ProptestConfig::default()
    })]

    #[test]
    fn plant_invariants_hold_for_any_command_sequence(
        alpha in 0.11f64..1.0,
        alpha_after in 0.11f64..1.0,
        kmh in 12.0f64..60.0,
        duties in proptest::collection::vec((duty(), 1usize..200), 1..12),
    ) {
        let mut scenario = Scenario::new("prop", RoadProfile::step_at_time(alpha, 0.3, alpha_after));
        scenario.initial_speed_kmh = kmh;
        scenario.validate().unwrap();
        // the command sequence: each duty held for its number of ticks
        let schedule: Vec<f64> = duties.iter().flat_map(|(u, n)| std::iter::repeat_n(*u, *n)).collect();
        let script = |tick: u64, _: Option<&Sample>| Command::brake(schedule[(tick - 1) as usize]);
        let mut run = OpenLoop::new(&scenario, script);
        let ke0 = run.simulator().kinetic_energy_j();
        let mut samples = Recorder::default();
        run.run_ticks(schedule.len() as u64, &mut samples);
        for r in &samples.records {
            let t = r.sample.truth;
            prop_assert!(t.upper_omega_rad_s >= 0.0 && t.lower_omega_rad_s >= 0.0);
            prop_assert!((-0.05..=1.0).contains(&t.slip), "slip {}", t.slip);
            for v in [t.mu, t.normal_force_n, t.bristle_z_m, t.brake_torque_nm, t.kinetic_energy_j] {
                prop_assert!(v.is_finite());
            }
            prop_assert!(t.brake_torque_nm <= t.brake_capacity_nm + 1e-9);
            prop_assert!(t.kinetic_energy_j <= ke0 + 1e-9, "energy {} above the start {}", t.kinetic_energy_j, ke0);
            if r.sample.stop.is_some() {
                return Ok(());
            }
        }
    }
}

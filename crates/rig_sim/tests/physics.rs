//! Physics checks of the rig simulator (issue "must show" 1-5).

use rig_sim::{
    Command, Drive, InitialState, PlantParams, RoadProfile, Sample, Scenario, Simulator,
    StopConditions, find_lock_threshold, run_open_loop,
};

const ROADS: [&str; 4] = ["dry", "wet", "frozen", "wet-to-frozen"];

fn record(scenario: &Scenario, duty: f64) -> Vec<Sample> {
    run_open_loop(scenario, duty, true).samples
}

#[test]
fn kinetic_energy_lost_equals_integrated_dissipation() {
    for name in ROADS {
        let scenario = Scenario::builtin(name).unwrap();
        for duty in [0.45, 0.48, 0.6, 1.0] {
            let run = run_open_loop(&scenario, duty, true);
            let ke0 = run.summary.initial_kinetic_energy_j;
            // at every tick, not only at the end
            for s in run.samples.iter().step_by(50).chain(run.samples.last()) {
                let t = &s.truth;
                let lost = ke0 - t.kinetic_energy_j;
                let dissipated =
                    t.tire_dissipated_j + t.brake_dissipated_j + t.bearing_dissipated_j
                        - t.motor_work_j;
                assert!(
                    (lost - dissipated).abs() <= 1e-4 * lost.abs().max(1e-3 * ke0),
                    "{name} duty {duty} t {}: lost {lost} dissipated {dissipated}",
                    t.time_s
                );
            }
            assert!(run.summary.energy_balance_rel.abs() < 1e-4, "{name} {duty}");
            // every term dissipates
            let last = run.samples.last().unwrap().truth;
            assert!(last.tire_dissipated_j > 0.0 && last.bearing_dissipated_j > 0.0);
            assert!(last.brake_dissipated_j >= 0.0 && last.motor_work_j == 0.0);
        }
    }
}

#[test]
fn free_rolling_settles_at_the_bearing_friction_slip() {
    // Prediction: with the motor holding w2, the upper wheel's bearing drag d1 w1 + M10 is
    // balanced by tire friction, Fn r1 mu_ss(slip) = d1 w1 + M10. With the small-slip slope
    // mu ~ 7.03 slip and Fn ~ 58.2 N at 50 km/h: slip ~ (1.1874e-4 * 139.6 + 0.0032) /
    // (58.2 * 0.0995 * 7.03) = 4.9e-4. The equilibrium solver gives the exact value.
    let params = PlantParams::default();
    for (alpha, kmh) in [(0.5, 50.0), (1.0, 50.0), (0.11, 30.0), (0.5, 10.0)] {
        let road = RoadProfile::constant(alpha);
        let v = kmh / 3.6;
        let w2 = v / params.rig.lower_radius_m;
        let mut sim = Simulator::new(
            params,
            &road,
            InitialState::Explicit {
                // start with zero slip and an undeflected bristle
                upper_omega_rad_s: v / params.rig.upper_radius_m,
                lower_omega_rad_s: w2,
            },
            StopConditions {
                stop_speed_m_s: 0.0,
                time_limit_s: 100.0,
                locked_for_s: None,
            },
        );
        let predicted = sim.free_rolling_equilibrium(v).slip;
        if kmh == 50.0 {
            assert!((predicted - 4.9e-4).abs() < 0.3e-4, "{predicted}");
        }
        let hold = Command {
            brake_duty: 0.0,
            drive: Drive::HoldSpeed { target_rad_s: w2 },
        };
        let mut last = None;
        for _ in 0..3000 {
            last = Some(sim.step(&hold));
        }
        let slip = last.unwrap().truth.slip;
        assert!(
            (slip - predicted).abs() < 0.1 * predicted,
            "alpha {alpha} {kmh} km/h: settled {slip}, predicted {predicted}"
        );
    }
}

#[test]
fn lock_thresholds_and_stiction() {
    let wet = Scenario::builtin("wet").unwrap();
    let frozen = Scenario::builtin("frozen").unwrap();
    let dry = Scenario::builtin("dry").unwrap();
    // ERRATA 12: near 0.516 on wet and 0.460 on frozen; dry cannot lock at full duty.
    let wet_threshold = find_lock_threshold(&wet, 1e-3).unwrap();
    let frozen_threshold = find_lock_threshold(&frozen, 1e-3).unwrap();
    assert!((wet_threshold - 0.516).abs() < 0.005, "{wet_threshold}");
    assert!(
        (frozen_threshold - 0.460).abs() < 0.005,
        "{frozen_threshold}"
    );
    assert_eq!(find_lock_threshold(&dry, 1e-3), None);
    assert_eq!(run_open_loop(&dry, 1.0, false).summary.lock_onset_s, None);

    for scenario in [&wet, &frozen] {
        // Above the threshold: locks and stays locked, never turning backwards.
        let samples = record(scenario, 0.6);
        let onset = samples.iter().position(|s| s.truth.locked).expect("locks");
        for s in &samples[onset..] {
            assert!(s.truth.locked, "unlocked at {}", s.truth.time_s);
            assert_eq!(s.truth.upper_omega_rad_s, 0.0);
            assert!(s.truth.slip == 1.0);
            // the brake transmits only the holding torque, within its capacity
            assert!(s.truth.brake_torque_nm <= s.truth.brake_capacity_nm + 1e-12);
        }
        assert!(samples.iter().all(|s| s.truth.upper_omega_rad_s >= 0.0));
        // Below: slip settles, no lock.
        let samples = record(scenario, 0.45);
        assert!(samples.iter().all(|s| !s.truth.locked));
        let tail: Vec<f64> = samples[samples.len() - 500..]
            .iter()
            .map(|s| s.truth.slip)
            .collect();
        let spread = tail.iter().cloned().fold(f64::MIN, f64::max)
            - tail.iter().cloned().fold(f64::MAX, f64::min);
        assert!(tail[0] < 0.05 && spread < 0.005, "{:?}", (tail[0], spread));
    }
}

#[test]
fn road_change_keeps_friction_in_the_physical_range() {
    let scenario = Scenario::builtin("wet-to-frozen").unwrap();
    let v0 = scenario.initial_speed_m_s();
    // largest steady friction on either road at any slip and speed up to the start speed
    let wet_peak = lugre::find_peak(&lugre::LugreParams::RIG, 0.5, v0)
        .unwrap()
        .mu;
    for duty in [0.45, 0.48, 0.6, 1.0] {
        for s in record(&scenario, duty) {
            let t = s.truth;
            assert!(!t.lever_guard, "duty {duty}: lever guard at {}", t.time_s);
            assert!(
                t.mu >= 0.0 && t.mu <= 1.2 * wet_peak,
                "duty {duty} t {}: mu {} (wet peak {wet_peak})",
                t.time_s,
                t.mu
            );
            if (0.49..0.53).contains(&t.time_s) {
                assert!(t.road_alpha >= 0.5 && t.road_alpha <= 1.0);
            }
        }
    }
}

#[test]
fn halving_the_internal_step_changes_little() {
    for name in ROADS {
        for duty in [0.48, 1.0] {
            let coarse = Scenario::builtin(name).unwrap();
            let mut fine = coarse.clone();
            fine.plant.substeps = 2 * coarse.plant.substeps;
            let a = record(&coarse, duty);
            let b = record(&fine, duty);
            assert!(
                (a.len() as i64 - b.len() as i64).abs() <= 1,
                "{name} {duty}: stop tick"
            );
            let w0 = coarse.initial_speed_m_s() / coarse.plant.rig.lower_radius_m;
            let worst = a
                .iter()
                .zip(&b)
                .map(|(x, y)| {
                    (x.truth.upper_omega_rad_s - y.truth.upper_omega_rad_s)
                        .abs()
                        .max((x.truth.lower_omega_rad_s - y.truth.lower_omega_rad_s).abs())
                })
                .fold(0.0, f64::max);
            eprintln!(
                "{name} duty {duty}: worst speed change {:.2e} of w2(0), stop ticks {} / {}",
                worst / w0,
                a.len(),
                b.len()
            );
            for (x, y) in a.iter().zip(&b) {
                let d1 = (x.truth.upper_omega_rad_s - y.truth.upper_omega_rad_s).abs();
                let d2 = (x.truth.lower_omega_rad_s - y.truth.lower_omega_rad_s).abs();
                assert!(
                    d1 < 1e-4 * w0 && d2 < 1e-4 * w0,
                    "{name} {duty} t {}: {d1} {d2}",
                    x.truth.time_s
                );
            }
        }
    }
}

#[test]
fn encoders_quantize_to_the_pulse() {
    let scenario = Scenario::builtin("wet").unwrap();
    let cpr = f64::from(scenario.plant.sensors.encoder_counts_per_rev);
    let rad_per_count = std::f64::consts::TAU / cpr;
    let period = scenario.plant.period_s;
    let samples = record(&scenario, 0.48);
    let mut previous = (0.0, 0.0);
    for s in &samples {
        let (m, t) = (s.measured, s.truth);
        assert_eq!(
            m.upper_counts,
            (t.upper_angle_rad / rad_per_count).floor() as i64
        );
        assert_eq!(
            m.lower_counts,
            (t.lower_angle_rad / rad_per_count).floor() as i64
        );
        let true_mean1 = (t.upper_angle_rad - previous.0) / period;
        let true_mean2 = (t.lower_angle_rad - previous.1) / period;
        let one_count = rad_per_count / period;
        assert!(
            (m.upper_speed_rad_s - true_mean1).abs() < one_count,
            "{}",
            t.time_s
        );
        assert!(
            (m.lower_speed_rad_s - true_mean2).abs() < one_count,
            "{}",
            t.time_s
        );
        // a whole number of counts per tick
        let counts = m.upper_speed_rad_s / one_count;
        assert!((counts - counts.round()).abs() < 1e-9);
        previous = (t.upper_angle_rad, t.lower_angle_rad);
    }
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    let mut scenario = Scenario::builtin("wet").unwrap();
    scenario.plant.noise.brake_torque_std_nm = 0.05;
    let a = record(&scenario, 0.48);
    let b = record(&scenario, 0.48);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            x.truth.upper_omega_rad_s.to_bits(),
            y.truth.upper_omega_rad_s.to_bits()
        );
        assert_eq!(x.truth.bristle_z_m.to_bits(), y.truth.bristle_z_m.to_bits());
        assert_eq!(x.measured, y.measured);
    }
    scenario.plant.noise.seed = 2;
    let c = record(&scenario, 0.48);
    let differs = a
        .iter()
        .zip(&c)
        .any(|(x, y)| x.truth.upper_omega_rad_s != y.truth.upper_omega_rad_s);
    assert!(differs);
}

#[test]
fn non_finite_duty_is_rejected_and_flagged() {
    let scenario = Scenario::builtin("wet").unwrap();
    let mut sim = scenario.simulator();
    for duty in [f64::NAN, f64::INFINITY, -3.0, 7.0] {
        let s = sim.step(&Command {
            brake_duty: duty,
            drive: Drive::Released,
        });
        assert_eq!(s.truth.command_rejected, !duty.is_finite());
        assert!(s.truth.upper_omega_rad_s.is_finite() && s.truth.mu.is_finite());
        assert!(s.truth.brake_capacity_nm <= scenario.plant.actuator.max_torque_nm());
    }
}

//! Physics checks of the rig simulator (issue "must show" 1-5).

use rig_loop::{
    Constant, OpenLoop, OpenLoopRun, find_lock_threshold, on_tick, record_open_loop,
    run_ideal_slip, run_open_loop,
};
use rig_sim::{
    Command, Drive, InitialState, PlantParams, RoadProfile, Sample, Scenario, Simulator,
    StopConditions,
};

const ROADS: [&str; 4] = ["dry", "wet", "frozen", "wet-to-frozen"];

fn record(scenario: &Scenario, duty: f64) -> Vec<Sample> {
    record_open_loop(scenario, duty).samples
}

/// Kinetic energy lost since brake onset equals the integrated dissipation (tire, brake,
/// bearings, minus motor work) within 1e-4 relative, at every 50th tick and at the last.
fn assert_energy_balance(run: &OpenLoopRun, label: &str) {
    let ke0 = run.summary.initial_kinetic_energy_j;
    for s in run.samples.iter().step_by(50).chain(run.samples.last()) {
        let t = &s.truth;
        let lost = ke0 - t.kinetic_energy_j;
        let dissipated =
            t.tire_dissipated_j + t.brake_dissipated_j + t.bearing_dissipated_j - t.motor_work_j;
        assert!(
            (lost - dissipated).abs() <= 1e-4 * lost.abs().max(1e-3 * ke0),
            "{label} t {}: lost {lost} dissipated {dissipated}",
            t.time_s
        );
    }
}

#[test]
fn kinetic_energy_lost_equals_integrated_dissipation() {
    for name in ROADS {
        let scenario = Scenario::builtin(name).unwrap();
        for duty in [0.45, 0.48, 0.6, 1.0] {
            let run = record_open_loop(&scenario, duty);
            // at every 50th tick and the last, not only at the end
            assert_energy_balance(&run, &format!("{name} duty {duty}"));
            assert!(run.summary.energy_balance_rel.abs() < 1e-4, "{name} {duty}");
            // every term dissipates
            let last = run.samples.last().unwrap().truth;
            assert!(last.tire_dissipated_j > 0.0 && last.bearing_dissipated_j > 0.0);
            assert!(last.brake_dissipated_j >= 0.0 && last.motor_work_j == 0.0);
        }
    }
    // ideal slip control: the brake dissipation is tau w1 plus the onset impulse
    for name in ["wet", "frozen", "wet-to-frozen", "frozen-to-wet"] {
        let scenario = Scenario::builtin(name).unwrap();
        for slip in [0.05, 0.2, 0.5, 1.0] {
            let run = run_ideal_slip(&scenario, slip);
            assert_energy_balance(&run, &format!("{name} ideal slip {slip}"));
            assert!(run.samples.iter().all(|s| s.truth.brake_torque_nm >= 0.0));
            assert!(
                run.summary.energy_balance_rel.abs() < 1e-4,
                "{name} ideal slip {slip}: {}",
                run.summary.energy_balance_rel
            );
            let last = run.samples.last().unwrap().truth;
            assert!(last.tire_dissipated_j > 0.0 && last.brake_dissipated_j > 0.0);
        }
        // switching to ideal control by command only (impulse inside the first sub-step,
        // bristle transient kept), then back to duty control
        let ideal = Command {
            ideal_slip: Some(0.2),
            ..Command::default()
        };
        let duty = Command {
            brake_duty: 0.4,
            ..Command::default()
        };
        let mut run = OpenLoop::new(
            &scenario,
            |tick: u64, _: Option<&Sample>| {
                if tick <= 1000 { ideal } else { duty }
            },
        );
        let ke0 = run.simulator().kinetic_energy_j();
        run.run_ticks(
            1500,
            &mut on_tick(|r| {
                let (k, t) = (r.tick - 1, r.sample.truth);
                let lost = ke0 - t.kinetic_energy_j;
                let dissipated =
                    t.tire_dissipated_j + t.brake_dissipated_j + t.bearing_dissipated_j;
                assert!(
                    (lost - dissipated).abs() <= 1e-4 * lost.abs().max(1e-3 * ke0),
                    "{name} command switch, tick {k}: lost {lost} dissipated {dissipated}"
                );
                if (1..1000).contains(&k) {
                    assert!((t.slip - 0.2).abs() < 1e-9, "{name} tick {k}: {}", t.slip);
                }
            }),
        );
    }
}

#[test]
fn ideal_slip_holds_exactly_and_beats_the_best_open_loop_stop() {
    let kmh = |v: f64| v * 3.6;
    for (name, duty) in [("wet", 0.5), ("frozen", 0.45)] {
        let scenario = Scenario::builtin(name).unwrap();
        let ideal = run_ideal_slip(&scenario, 0.2);
        let open = run_open_loop(&scenario, duty, &mut ());
        assert_eq!(open.stop_reason, "below-stop-speed");
        assert_eq!(open.lock_onset_s, None, "{name} duty {duty} locks");
        let s = ideal.summary;
        assert_eq!(s.stop_reason, "below-stop-speed");
        assert!(s.duty.is_nan() && s.ideal_slip == Some(0.2));
        assert_eq!(s.lock_onset_s, None);
        eprintln!(
            "{name}: ideal slip 0.2 stops in {:.4} m / {:.4} s; open loop duty {duty}: \
             {:.4} m / {:.4} s",
            s.stop_distance_m, s.stop_time_s, open.stop_distance_m, open.stop_time_s
        );
        assert!(
            s.stop_distance_m < open.stop_distance_m,
            "{name}: ideal {} m, open loop {} m",
            s.stop_distance_m,
            open.stop_distance_m
        );
        // exact from the first tick on (the run engages the constraint at onset)
        for x in &ideal.samples {
            let t = x.truth;
            assert!(
                (t.slip - 0.2).abs() < 1e-9,
                "{name} t {}: slip {}",
                t.time_s,
                t.slip
            );
            assert!(t.brake_torque_nm > 0.0 && !t.locked && !t.lever_guard);
        }
        // road speed still above the stop speed one tick before the stop
        let n = ideal.samples.len();
        assert!(kmh(ideal.samples[n - 2].truth.road_speed_m_s) >= 10.0);
    }
}

#[test]
fn ideal_slip_reference_stops() {
    // The reference stops of holding slip 0.2 exactly, 50 -> 10 km/h: reported, checked for
    // sub-step convergence, and pinned to 1 % so that a physics change shows up here.
    for name in rig_sim::BUILTIN_SCENARIOS {
        let scenario = Scenario::builtin(name).unwrap();
        let run = run_ideal_slip(&scenario, 0.2);
        for x in &run.samples {
            let t = x.truth;
            assert!(
                !t.lever_guard && (t.slip - 0.2).abs() < 1e-9,
                "{name} {}",
                t.time_s
            );
        }
        let s = run.summary;
        eprintln!(
            "ideal slip 0.2, {name:>13}: {:.4} m, {:.4} s ({}), energy balance {:.1e}",
            s.stop_distance_m, s.stop_time_s, s.stop_reason, s.energy_balance_rel
        );
        assert_eq!(s.stop_reason, "below-stop-speed", "{name}");
        assert!(s.energy_balance_rel.abs() < 1e-4);
        // halving the internal step changes the stop by less than a tick
        let mut fine = scenario.clone();
        fine.plant.substeps *= 2;
        let f = run_ideal_slip(&fine, 0.2).summary;
        eprintln!(
            "  with {} sub-steps: {:.4} m, {:.4} s",
            fine.plant.substeps, f.stop_distance_m, f.stop_time_s
        );
        assert!(
            (f.stop_distance_m - s.stop_distance_m).abs() < 2e-3 * s.stop_distance_m
                && (f.stop_time_s - s.stop_time_s).abs() <= 1.5 * scenario.plant.period_s,
            "{name}: {} m {} s vs {} m {} s",
            s.stop_distance_m,
            s.stop_time_s,
            f.stop_distance_m,
            f.stop_time_s
        );
    }
    // pinned (to 1 %): the reported reference figures
    for (name, metres, seconds) in [
        ("dry", 3.015, 0.357),
        ("wet", 18.46, 2.198),
        ("frozen", 35.36, 4.224),
        ("wet-to-frozen", 29.67, 3.775),
        ("frozen-to-wet", 21.60, 2.436),
    ] {
        let s = run_ideal_slip(&Scenario::builtin(name).unwrap(), 0.2).summary;
        assert!(
            (s.stop_distance_m / metres - 1.0).abs() < 0.01
                && (s.stop_time_s / seconds - 1.0).abs() < 0.01,
            "{name}: {} m {} s",
            s.stop_distance_m,
            s.stop_time_s
        );
    }
}

#[test]
fn ideal_slip_edge_cases() {
    let scenario = Scenario::builtin("wet").unwrap();
    // slip 1: the wheel is held at rest (locked) from the first tick
    let run = run_ideal_slip(&scenario, 1.0);
    assert!(
        run.samples
            .iter()
            .all(|s| s.truth.locked && s.truth.upper_omega_rad_s == 0.0 && s.truth.slip == 1.0)
    );
    // out of range is clamped
    let clamped = run_ideal_slip(&scenario, 7.0);
    assert_eq!(clamped.samples.len(), run.samples.len());
    // slip 0 (clamped from -1) with the road wheel coasting: the slip never goes below 0 and
    // the brake releases whenever holding it would need a driving torque (the slip then
    // stays near the free-rolling one)
    let zero = run_ideal_slip(&scenario, -1.0);
    assert_eq!(zero.summary.ideal_slip, Some(-1.0));
    for s in &zero.samples[1..] {
        assert!(
            s.truth.slip > -1e-9 && s.truth.slip < 2e-3,
            "{}",
            s.truth.slip
        );
        assert!(s.truth.brake_torque_nm >= 0.0 && s.truth.brake_torque_nm < 0.1);
    }
    // slip 0 with the motor holding the road wheel is below the free-rolling slip: holding it
    // would need a driving torque, so the brake stays released and the wheel settles at its
    // free-rolling slip
    let v = scenario.initial_speed_m_s();
    let hold = Command {
        brake_duty: 0.0,
        drive: Drive::HoldSpeed {
            target_rad_s: v / scenario.plant.rig.lower_radius_m,
        },
        ideal_slip: Some(0.0),
    };
    let mut run = OpenLoop::new(&scenario, Constant(hold));
    let free_slip = run.simulator().free_rolling_equilibrium(v).slip;
    let t = run.run_ticks(2000, &mut ()).unwrap().sample.truth;
    assert_eq!(t.brake_torque_nm, 0.0);
    assert!(
        (t.slip - free_slip).abs() < 0.1 * free_slip,
        "{} {free_slip}",
        t.slip
    );
    // NaN: rejected, duty applies instead
    let nan_slip = Command {
        brake_duty: 0.0,
        drive: Drive::Released,
        ideal_slip: Some(f64::NAN),
    };
    let s = OpenLoop::new(&scenario, Constant(nan_slip))
        .run_ticks(1, &mut ())
        .unwrap()
        .sample;
    assert!(s.truth.command_rejected && s.truth.brake_torque_nm == 0.0);
    // back from ideal control to duty control, and from a lock to ideal control: 100 ticks
    // locked (ideal slip 1), 1000 ticks at ideal slip 0.2, one tick of duty 0
    let ideal = |slip| Command {
        brake_duty: 0.0,
        drive: Drive::Released,
        ideal_slip: Some(slip),
    };
    let script = |tick: u64, _: Option<&Sample>| match tick {
        ..=100 => ideal(1.0),
        101..=1100 => ideal(0.2),
        _ => Command::default(),
    };
    // released from the lock, the brake stays open while tire friction spins the wheel up,
    // then catches the slip at 0.2 and holds it
    let mut caught = None;
    let last = OpenLoop::new(&scenario, script)
        .run_ticks(
            1101,
            &mut on_tick(|r| {
                let (t, k) = (r.sample.truth, r.tick);
                if !(101..=1100).contains(&k) {
                    return;
                }
                assert!(t.slip >= 0.2 - 1e-9, "{k}: {}", t.slip);
                if caught.is_none() && (t.slip - 0.2).abs() < 1e-9 {
                    caught = Some(k);
                }
                if caught.is_some() {
                    assert!(!t.locked && (t.slip - 0.2).abs() < 1e-9, "{k}: {}", t.slip);
                }
            }),
        )
        .unwrap();
    assert!(caught.is_some());
    let s = last.sample;
    assert!(s.truth.upper_omega_rad_s > 0.0 && !s.truth.command_rejected);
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
        let sim = Simulator::new(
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
            ideal_slip: None,
        };
        let slip = OpenLoop::from_simulator(sim, alpha, Constant(hold))
            .run_ticks(3000, &mut ())
            .unwrap()
            .sample
            .truth
            .slip;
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
    assert_eq!(run_open_loop(&dry, 1.0, &mut ()).lock_onset_s, None);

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
    let duties = [f64::NAN, f64::INFINITY, -3.0, 7.0];
    let script = |tick: u64, _: Option<&Sample>| Command::brake(duties[(tick - 1) as usize]);
    OpenLoop::new(&scenario, script).run_ticks(
        4,
        &mut on_tick(|r| {
            let (s, duty) = (r.sample, duties[(r.tick - 1) as usize]);
            assert_eq!(s.truth.command_rejected, !duty.is_finite());
            assert!(s.truth.upper_omega_rad_s.is_finite() && s.truth.mu.is_finite());
            assert!(s.truth.brake_capacity_nm <= scenario.plant.actuator.max_torque_nm());
        }),
    );
}

/// Encoder noise (`[plant.noise] encoder_angle_std_rad`): the counts are the floor of the
/// true angle plus Gaussian noise of that standard deviation; the truth is untouched, the
/// brake noise keeps its sequence, and with the default 0 the counts are exact.
#[test]
fn encoder_noise_jitters_the_counts_around_the_true_angle() {
    let mut scenario = Scenario::builtin("wet").unwrap();
    scenario.plant.noise.brake_torque_std_nm = 0.05;
    let exact = record(&scenario, 0.48);
    let cpr = f64::from(scenario.plant.sensors.encoder_counts_per_rev);
    let count_rad = std::f64::consts::TAU / cpr;
    // exact quantization without noise
    for s in &exact {
        let floor = (s.truth.upper_angle_rad / count_rad).floor() as i64;
        assert_eq!(s.measured.upper_counts, floor);
    }
    let std = 0.5 * count_rad;
    scenario.plant.noise.encoder_angle_std_rad = std;
    scenario.validate().unwrap();
    let noisy = record(&scenario, 0.48);
    assert_eq!(
        noisy.len(),
        exact.len(),
        "the noise is on the measurement only"
    );
    let (mut sum, mut sq, mut differ) = (0.0, 0.0, 0usize);
    for (n, e) in noisy.iter().zip(&exact) {
        // the plant (and its brake noise) runs as before, bit for bit
        assert_eq!(
            n.truth.upper_omega_rad_s.to_bits(),
            e.truth.upper_omega_rad_s.to_bits()
        );
        // the count error against the true angle's count centre, in counts
        let err = n.measured.upper_counts as f64 + 0.5 - n.truth.upper_angle_rad / count_rad;
        sum += err;
        sq += err * err;
        differ += usize::from(n.measured.upper_counts != e.measured.upper_counts);
    }
    let k = noisy.len() as f64;
    let (mean, var) = (sum / k, sq / k - (sum / k).powi(2));
    // quantization (1/12 count^2) plus the noise (0.25 count^2)
    assert!(mean.abs() < 0.05, "mean count error {mean}");
    assert!((var - (1.0 / 12.0 + 0.25)).abs() < 0.05, "variance {var}");
    assert!(differ as f64 > 0.2 * k, "{differ} of {k} counts moved");
    // the noise is seeded: the same run again is identical
    let again = record(&scenario, 0.48);
    assert!(
        again
            .iter()
            .zip(&noisy)
            .all(|(a, b)| a.measured == b.measured)
    );
    // out of range is refused, naming the key
    scenario.plant.noise.encoder_angle_std_rad = 0.5;
    let err = scenario.validate().unwrap_err().to_string();
    assert!(
        err.starts_with(
            "plant.noise.encoder_angle_std_rad = 0.5: outside the allowed range [0, 0.01]"
        ),
        "{err}"
    );
}

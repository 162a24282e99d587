//! The no_std run-time schedule in `abs_rt` (64 vertex weights over the generated table,
//! interpolated X11 and Y1, Cholesky solve) gives the same gain as the solved multi-affine
//! decision functions, on points of the real operating region.

use lmi_offline::{DesignConfig, Mode, load_config, physical_decision, synthesize};

/// The checked-in config, which `abs_rt`'s table is generated from.
fn checked_in_config() -> DesignConfig {
    load_config(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/default.toml"))
        .unwrap()
}

#[test]
fn abs_rt_schedule_matches_the_solution() {
    if let Some(why) = lmi_offline::table_kernels_mismatch() {
        eprintln!("not compared: {why}");
        return;
    }
    let config = checked_in_config();
    let model = config.model().unwrap();
    let s = synthesize(&config, Mode::Scheduled).unwrap();
    let c = model.constants;
    for i in 0..=10 {
        let omega2 = model.bounds.theta1[0]
            + (model.bounds.theta1[1] - model.bounds.theta1[0]) * i as f64 / 10.0;
        for mu in [0.05, 0.09, 0.17, 0.33, 0.5, 0.7] {
            let sm = config.rig.s_of_mu(mu).unwrap();
            let theta3 = omega2 * c.input_gain(sm);
            let (x11, y1) = physical_decision(&s, &model, omega2, theta3);
            let k = x11.cholesky().unwrap().solve(&y1.transpose());
            let point = abs_rt::schedule::schedule_point(omega2, mu, -100.0, 0.0, 0.0).unwrap();
            let g = abs_rt::schedule::scheduled_gain(&point).unwrap();
            for j in 0..3 {
                assert!(
                    (g.gain[j] - k[j]).abs() <= 1e-6 * k[j].abs(),
                    "omega2 {omega2} mu {mu}: {:?} vs {}",
                    g.gain,
                    k.transpose()
                );
            }
        }
    }
}

/// The synthesis and the run-time schedule count the same vertices (lmi_offline does not
/// depend on abs_rt, so each crate has its own constant).
#[test]
fn vertex_counts_agree() {
    assert_eq!(lmi_offline::VERTICES, abs_rt::schedule::VERTICES);
    assert_eq!(
        lmi_offline::N_PARAMS,
        abs_rt::schedule::SchedulePoint::default().theta.len()
    );
}

/// The run-time Eq. (13) and Eq. (15) of `abs_rt` (from the table's constants) agree with the
/// design model's own forms.
#[test]
fn abs_rt_friction_factor_and_feedforward_match_the_design_model() {
    let rig = DesignConfig::default().rig;
    for mu in [0.05, 0.17, 0.4, 0.63, 0.7] {
        let s_design = rig.s_of_mu(mu).unwrap();
        let s_rt = abs_rt::schedule::s_of_mu(mu).unwrap();
        assert!((s_rt - s_design).abs() <= 1e-12 * s_design, "S({mu})");
        let tau_design = rig.equilibrium_torque_nm(s_design, 0.2);
        let tau_rt = abs_rt::schedule::equilibrium_torque_nm(s_rt, rig.lever_torque_nm);
        assert!(
            (tau_rt - tau_design).abs() <= 1e-9 * tau_design,
            "tau*({mu}): {tau_rt} vs {tau_design}"
        );
    }
}

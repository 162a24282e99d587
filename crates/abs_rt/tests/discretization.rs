//! Stability of the discrete process model at T = 1 ms over the operating range (ERRATA 9).
//!
//! The full Jacobian of `f` is block triangular (alpha and M are not driven by the other
//! states; nothing is driven by the angles), so its eigenvalues are those of the
//! `[z, omega1, omega2]` block plus `1` (alpha), `exp(-c31 T)` (M) and `1, 1` (angles). The
//! test differentiates `f` numerically (central differences) and computes the eigenvalues of
//! that block with nalgebra (test only; the crate itself does not need them).

use abs_rt::EstimatorParams;
use abs_rt::road_estimator::{
    Discretization, IDX_TORQUE, IDX_W1, IDX_W2, IDX_Z, ProcessModel, StateVector,
};
use lugre::DynamicModel;
use nalgebra::Matrix3;

const KMH: f64 = 1.0 / 3.6;
const ALPHAS: [f64; 3] = [0.11, 0.5, 1.0];
const SLIPS: [f64; 12] = [
    0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 0.99,
];
const SPEEDS_KMH: [f64; 5] = [10.0, 20.0, 30.0, 40.0, 50.0];

/// Operating point: steady bristle, brake torque at the static equilibrium of the upper wheel
/// (capped by the actuator), duty that holds that torque.
fn operating_point(
    p: &EstimatorParams,
    alpha: f64,
    slip: f64,
    speed_kmh: f64,
) -> (StateVector, f64) {
    let v = speed_kmh * KMH;
    let r = &p.rig;
    let w2 = v / r.lower_radius_m;
    let w1 = (1.0 - slip) * v / r.upper_radius_m;
    let v_rel = slip * v;
    let rate = p
        .friction_model
        .relaxation_rate(&p.lugre, alpha, v_rel, (1.0 - slip) * v);
    let z = v_rel / rate;
    let mu = p.friction_model.steady_state_mu(&p.lugre, alpha, slip, v);
    let model = rig_model::RigModel::new(r);
    let fn_static = model.normal_force_n(&model.lever_denominator(mu), 0.0);
    let torque = (fn_static * r.upper_radius_m * mu).min(p.actuator.static_torque_nm(1.0));
    let duty = ((torque + p.actuator.offset_nm) / p.actuator.gain_nm).clamp(0.0, 1.0);
    let mut x = StateVector::zeros();
    x[IDX_Z] = z;
    x[IDX_W1] = w1;
    x[IDX_W2] = w2;
    x[3] = alpha;
    x[IDX_TORQUE] = torque;
    (x, duty)
}

/// The [z, w1, w2] block of the discrete Jacobian.
fn jacobian(model: &ProcessModel, x: &StateVector, duty: f64) -> Matrix3<f64> {
    let idx = [IDX_Z, IDX_W1, IDX_W2];
    let mut j = Matrix3::zeros();
    for (c, &k) in idx.iter().enumerate() {
        let h = 1e-6 * x[k].abs().max(if k == IDX_Z { 1e-4 } else { 1.0 });
        let mut xp = *x;
        let mut xm = *x;
        xp[k] += h;
        xm[k] -= h;
        let fp = model.transition(&xp, duty);
        let fm = model.transition(&xm, duty);
        for (r, &i) in idx.iter().enumerate() {
            j[(r, c)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    j
}

/// Spectral radius of the [z, w1, w2] block of the discrete Jacobian.
fn spectral_radius(model: &ProcessModel, x: &StateVector, duty: f64) -> f64 {
    jacobian(model, x, duty)
        .complex_eigenvalues()
        .iter()
        .map(|e| (e.re * e.re + e.im * e.im).sqrt())
        .fold(0.0, f64::max)
}

/// Largest real part of the continuous-time eigenvalues (1/s): `(J_h - I) / h` with a tiny
/// step `h` of the same (consistent) scheme.
fn continuous_growth(params: &EstimatorParams, x: &StateVector, duty: f64) -> f64 {
    let h = 1e-6;
    let fine = ProcessModel::new(&EstimatorParams {
        period_s: h,
        ..*params
    });
    let a = (jacobian(&fine, x, duty) - Matrix3::identity()) / h;
    a.complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::MIN, f64::max)
}

struct Sweep {
    /// largest rho / exp(max(growth, 0) T): 1 means no growth beyond the physical one
    worst_exact: f64,
    worst_exact_rho: f64,
    worst_exact_at: (f64, f64, f64),
    /// (alpha, speed, slip, rho_euler, T a) where forward Euler has rho > 1 + 1e-3
    euler_unstable: Vec<(f64, f64, f64, f64, f64)>,
    points: usize,
}

fn sweep(friction: DynamicModel) -> Sweep {
    let base = EstimatorParams {
        friction_model: friction,
        ..EstimatorParams::DEFAULT
    };
    let exact = ProcessModel::new(&base);
    let euler = ProcessModel::new(&EstimatorParams {
        discretization: Discretization::ForwardEuler,
        ..base
    });
    let mut s = Sweep {
        worst_exact: 0.0,
        worst_exact_rho: 0.0,
        worst_exact_at: (0.0, 0.0, 0.0),
        euler_unstable: Vec::new(),
        points: 0,
    };
    for &alpha in &ALPHAS {
        for &kmh in &SPEEDS_KMH {
            for &slip in &SLIPS {
                let (x, duty) = operating_point(&base, alpha, slip, kmh);
                let rho = spectral_radius(&exact, &x, duty);
                let physical = (continuous_growth(&base, &x, duty).max(0.0) * base.period_s).exp();
                s.points += 1;
                s.worst_exact_rho = s.worst_exact_rho.max(rho);
                if rho / physical > s.worst_exact {
                    s.worst_exact = rho / physical;
                    s.worst_exact_at = (alpha, kmh, slip);
                }
                let rho_e = spectral_radius(&euler, &x, duty);
                if rho_e > physical + 1e-3 {
                    let v = kmh * KMH;
                    let ta = base.period_s
                        * friction.relaxation_rate(&base.lugre, alpha, slip * v, (1.0 - slip) * v);
                    s.euler_unstable.push((alpha, kmh, slip, rho_e, ta));
                }
            }
        }
    }
    s
}

#[test]
fn exact_bristle_midpoint_is_stable_everywhere_forward_euler_is_not() {
    for friction in [DynamicModel::AverageLumped, DynamicModel::PointContact] {
        let s = sweep(friction);
        println!(
            "{friction:?}: {} points; exact bristle + midpoint: largest spectral radius {:.6}, largest rho / exp(T max(Re lambda_c, 0)) {:.6} at alpha {}, {} km/h, slip {}",
            s.points,
            s.worst_exact_rho,
            s.worst_exact,
            s.worst_exact_at.0,
            s.worst_exact_at.1,
            s.worst_exact_at.2
        );
        println!(
            "  forward Euler (Eq. 27) numerically unstable (rho > exp(T max(Re lambda_c, 0)) + 1e-3) at {} points [slip(rho, T a)]:",
            s.euler_unstable.len()
        );
        for &alpha in &ALPHAS {
            for &kmh in &SPEEDS_KMH {
                let bad: Vec<String> = s
                    .euler_unstable
                    .iter()
                    .filter(|e| e.0 == alpha && e.1 == kmh)
                    .map(|e| format!("{}({:.2}, Ta {:.1})", e.2, e.3, e.4))
                    .collect();
                if !bad.is_empty() {
                    println!("    alpha {alpha}, {kmh} km/h: slip {}", bad.join(" "));
                }
            }
        }
        // The exact-bristle scheme: no growth beyond the physical one. The continuous model is
        // itself unstable right of the mu-slip peak (ERRATA 11), which gives
        // rho = exp(lambda T) slightly above 1 (at most 1.0032 for the lumped model; 1.020
        // for the point-contact model, whose mu falls with slip everywhere); nothing like
        // Euler's.
        assert!(
            s.worst_exact <= 1.0 + 1e-4,
            "{friction:?}: {}",
            s.worst_exact
        );
        let physical_bound = match friction {
            DynamicModel::AverageLumped => 1.005,
            DynamicModel::PointContact => 1.03,
        };
        assert!(
            s.worst_exact_rho <= physical_bound,
            "{friction:?}: {}",
            s.worst_exact_rho
        );
        assert!(!s.euler_unstable.is_empty());
        // forward Euler must fail on frozen at high slip (ERRATA 9)
        assert!(s.euler_unstable.iter().any(|e| e.0 == 1.0 && e.2 >= 0.5));
    }
}

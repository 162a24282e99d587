//! Golden test against filterpy 2.0.0 (see tests/golden/gen_filterpy_golden.py).

mod common;

use common::{Pendulum, assert_close};
use ukf::nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use ukf::{MerweParams, Ukf, UpdateSigmas};

const CSV: &str = include_str!("golden/filterpy_pendulum.csv");
const COLUMNS: usize = 4 + 2 * 24 + 3;

/// Parses the CSV (comment lines start with `#`, then one header line).
fn rows() -> Vec<Vec<f64>> {
    let mut lines = CSV
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), COLUMNS);
    assert_eq!(header[4], "r_xprior0");
    assert_eq!(header[28], "p_xprior0");
    assert_eq!(header[COLUMNS - 1], "r_nis");
    lines
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|t| t.trim().parse::<f64>().unwrap())
                .collect();
            assert_eq!(v.len(), COLUMNS);
            v
        })
        .collect()
}

fn vec3(v: &[f64]) -> Vector3<f64> {
    Vector3::from_row_slice(&v[..3])
}

/// Row-major 3x3 as written by numpy's ravel.
fn mat3(v: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&v[..9])
}

fn filter(mode: UpdateSigmas) -> Ukf<3, 2> {
    let x0 = Vector3::new(0.8, 0.0, 0.05);
    let p0 = Matrix3::from_diagonal(&Vector3::new(0.2, 0.5, 0.01));
    let q = Matrix3::new(1e-6, 0.0, 0.0, 0.0, 4e-4, 1e-6, 0.0, 1e-6, 1e-6);
    let r = Matrix2::new(4e-4, 1e-5, 1e-5, 2.5e-3);
    let params = MerweParams {
        spread_alpha: 0.5,
        prior_beta: 2.0,
        secondary_kappa: 0.0,
    };
    let mut f = Ukf::new(x0, p0, q, r, params).unwrap();
    f.set_update_sigmas(mode);
    f
}

fn check(mode: UpdateSigmas, offset: usize) {
    let rows = rows();
    assert_eq!(rows.len(), 200);
    let model = Pendulum::GOLDEN;
    let mut f = filter(mode);
    let tol = 1e-9;
    for (k, row) in rows.iter().enumerate() {
        let (dt, u) = (row[0], row[1]);
        let z = Vector2::new(row[2], row[3]);
        let o = offset;
        f.predict(&model, &u, dt).unwrap();
        assert_close(
            f.x_prior(),
            &vec3(&row[o..]),
            tol,
            &format!("{mode:?} x_prior {k}"),
        );
        assert_close(
            f.p_prior(),
            &mat3(&row[o + 3..]),
            tol,
            &format!("{mode:?} P_prior {k}"),
        );
        let rep = f.update(&model, &z).unwrap();
        assert!(rep.accepted);
        assert_close(
            f.x_post(),
            &vec3(&row[o + 12..]),
            tol,
            &format!("{mode:?} x_post {k}"),
        );
        assert_close(
            f.p_post(),
            &mat3(&row[o + 15..]),
            tol,
            &format!("{mode:?} P_post {k}"),
        );
        if mode == UpdateSigmas::Redraw {
            let y = Vector2::new(row[52], row[53]);
            assert_close(&rep.innovation, &y, tol, &format!("y {k}"));
            assert!(
                (rep.nis - row[54]).abs() <= 1e-8 * (1.0 + row[54]),
                "nis {k}"
            );
            assert_eq!(f.nis(), Some(rep.nis));
        }
    }
}

#[test]
fn matches_filterpy_2_0_0_redraw() {
    check(UpdateSigmas::Redraw, 4);
}

#[test]
fn matches_filterpy_1_4_5_style_reuse_of_propagated_points() {
    check(UpdateSigmas::ReusePropagated, 28);
}

#[test]
fn the_two_modes_differ() {
    // guards against the golden file accidentally containing the same run twice
    let rows = rows();
    let diff = (rows[10][4 + 15] - rows[10][28 + 15]).abs();
    assert!(diff > 1e-9, "{diff}");
}

/// The factor of `P0` that `Ukf::new` (and `reset_covariance`) keep from their positive-
/// definiteness check is the one `predict` would compute: the first predict gives the same
/// bits as one after `set_params`, which drops the factor and makes `predict` factor `P0`.
#[test]
fn the_construction_factor_is_the_one_predict_computes() {
    for mode in [UpdateSigmas::Redraw, UpdateSigmas::Deferred] {
        let mut kept = filter(mode);
        let mut fresh = filter(mode);
        let params = *fresh.params();
        fresh.set_params(params).unwrap();
        let mut reset = filter(mode);
        reset.reset_covariance(*reset.p()).unwrap();
        for f in [&mut kept, &mut fresh, &mut reset] {
            f.predict(&Pendulum::GOLDEN, &0.3, 0.01).unwrap();
        }
        for other in [&fresh, &reset] {
            assert_eq!(kept.x().as_slice(), other.x().as_slice(), "{mode:?}");
            assert_eq!(kept.p().as_slice(), other.p().as_slice(), "{mode:?}");
        }
    }
}

/// The same for a correlated covariance set by `reset_covariance` and for an update before
/// any predict (which draws its points from the kept factor), compared bit for bit.
#[test]
fn the_kept_factor_serves_updates_before_a_predict_and_correlated_resets() {
    let p_corr = Matrix3::new(0.2, 0.05, 0.01, 0.05, 0.5, -0.02, 0.01, -0.02, 0.01);
    let z = Vector2::new(0.7, 0.1);
    let bits = |f: &Ukf<3, 2>| -> Vec<u64> {
        f.x()
            .iter()
            .chain(f.p().iter())
            .map(|v| v.to_bits())
            .collect()
    };
    for mode in [
        UpdateSigmas::Redraw,
        UpdateSigmas::ReusePropagated,
        UpdateSigmas::Deferred,
    ] {
        let mut kept = filter(mode);
        kept.reset_covariance(p_corr).unwrap();
        let mut fresh = filter(mode);
        fresh.reset_covariance(p_corr).unwrap();
        let params = *fresh.params();
        fresh.set_params(params).unwrap();
        for f in [&mut kept, &mut fresh] {
            f.update(&Pendulum::GOLDEN, &z).unwrap();
            f.predict(&Pendulum::GOLDEN, &0.3, 0.01).unwrap();
            f.update(&Pendulum::GOLDEN, &z).unwrap();
        }
        assert_eq!(bits(&kept), bits(&fresh), "{mode:?}");
    }
}

//! AR noise model, whiteness statistics, LS and IV against statsmodels and closed forms.

mod common;

use common::tol;

use common::{floats, test_signal, vectors};
use idim::diagnostics::{WhitenessSettings, autocorrelation, ljung_box, whiteness};
use idim::estimation::{
    CovarianceForm, VarianceConvention, ar_order_by_aic, fit_ar, iv_solve, least_squares, prefilter,
};
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[test]
fn aic_order_and_ar2_coefficients_match_statsmodels() {
    // AR(2) D = [1, -1.5, 0.7] from make_vectors.py; statsmodels' ar_select_order(ic="aic")
    // over 1..10 on the common sample, and AutoReg's refit of the chosen order.
    let v = vectors();
    let case = &v["ar2_aic"];
    let e = floats(&case["series"]);
    let model = ar_order_by_aic(&e, 10).unwrap();
    assert_eq!(
        model.order as u64,
        case["order"].as_u64().unwrap(),
        "AIC values {:?}",
        model.aic
    );
    assert_eq!(model.order, 2);
    let params = floats(&case["params"]);
    let bse = floats(&case["bse"]);
    for j in 0..2 {
        assert!(
            (-model.d[j + 1] - params[j]).abs() < tol::REFERENCE,
            "coefficient {j}"
        );
        assert!(
            (model.std_errors[j] - bse[j]).abs() < 1e-3 * bse[j],
            "standard error {j}"
        );
    }
    for (j, truth) in [-1.5, 0.7].iter().enumerate() {
        let z = (model.d[j + 1] - truth) / model.std_errors[j];
        assert!(
            z.abs() < 3.0,
            "d{} = {} is {z:.2} standard errors from {truth}",
            j + 1,
            model.d[j + 1]
        );
    }
    // AIC differences between orders equal statsmodels' (same common sample).
    let sm = case["aic_by_order"].as_object().unwrap();
    let sm2 = sm["2"].as_f64().unwrap();
    for (p, value) in sm {
        let p: usize = p.parse().unwrap();
        if p == 0 {
            continue; // statsmodels also scores the white model; idim searches 1..10
        }
        let ours = model.aic[p - 1] - model.aic[1];
        assert!(
            (ours - (value.as_f64().unwrap() - sm2)).abs() < 1e-6,
            "AIC({p}) − AIC(2)"
        );
    }
    // The inverse filter whitens the series.
    let white = prefilter(&model.d, &e);
    let w = whiteness(&white, &WhitenessSettings::default(), model.order);
    assert!(
        w.ljung_box.p_value.unwrap() > 0.01,
        "filtered residual still coloured: {:?}",
        w.ljung_box
    );
    assert_eq!(model.reflected_roots, 0);
    assert!((model.gain(0.0) - (1.0 - 1.5 + 0.7)).abs() < 0.05);
}

#[test]
fn ar_least_squares_matches_statsmodels_autoreg() {
    let v = vectors();
    let z = test_signal(4000);
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let z: Vec<f64> = z.iter().map(|x| x - mean).collect();
    // statsmodels gives ε(t) = Σ a_i ε(t−i); D = [1, −a_1, …].
    let d = fit_ar(&z, 3).unwrap().d;
    let reference = floats(&v["autoreg_3"]["params"]);
    for i in 0..3 {
        assert!(
            (d[i + 1] + reference[i]).abs() < tol::REFERENCE,
            "coefficient {i}: {} vs {}",
            -d[i + 1],
            reference[i]
        );
    }
}

#[test]
fn ljung_box_matches_statsmodels() {
    let v = vectors();
    let lb = &v["ljung_box"];
    let x = test_signal(3001);
    let e: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let r = autocorrelation(&e, 20);
    let ours = ljung_box(&r, e.len(), 20, 0);
    let q = lb["q"].as_f64().unwrap();
    assert!((ours.q - q).abs() < tol::REFERENCE * q, "{} vs {q}", ours.q);
    let p = lb["p"].as_f64().unwrap();
    assert!((ours.p_value.unwrap() - p).abs() <= tol::ROUNDING + tol::REFERENCE * p);
    let ours3 = ljung_box(&r, e.len(), 20, 3);
    assert_eq!(ours3.dof, 17);
    let p3 = lb["p_model_df_3"].as_f64().unwrap();
    assert!((ours3.p_value.unwrap() - p3).abs() <= tol::ROUNDING + tol::REFERENCE * p3);
}

#[test]
fn white_noise_has_about_five_percent_of_lags_outside_the_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let e: Vec<f64> = (0..5000).map(|_| StandardNormal.sample(&mut rng)).collect();
    let w = whiteness(&e, &WhitenessSettings::default(), 0);
    assert!(w.outside <= 8, "{} of 50 lags outside ±2/√N", w.outside);
    assert!((w.bound - 2.0 / (5000f64).sqrt()).abs() < 1e-15);
    assert!(w.ljung_box.p_value.unwrap() > 0.001);
}

fn regression_case() -> (DMatrix<f64>, DVector<f64>, Vec<f64>) {
    let n = 400;
    let theta = [2.0, -0.5, 3.0];
    let w = DMatrix::from_fn(n, 3, |i, j| match j {
        0 => (i as f64 * 0.05).sin(),
        1 => (i as f64 * 0.011).cos(),
        _ => 1.0,
    });
    let noise = DVector::from_fn(n, |i, _| 0.01 * (((i * 7919) % 97) as f64 / 97.0 - 0.5));
    let y = &w * DVector::from_column_slice(&theta) + noise;
    (w, y, theta.to_vec())
}

#[test]
fn least_squares_matches_the_normal_equations() {
    let (w, y, _) = regression_case();
    let fit = least_squares(&w, &y, VarianceConvention::Unbiased, CovarianceForm::White).unwrap();
    let wtw = w.transpose() * &w;
    let normal = wtw.clone().try_inverse().unwrap() * (w.transpose() * &y);
    for j in 0..3 {
        assert!((fit.theta[j] - normal[j]).abs() < 1e-10);
    }
    let e = &y - &w * &normal;
    let sigma2 = e.norm_squared() / (400.0 - 3.0);
    let cov = wtw.try_inverse().unwrap() * sigma2;
    for j in 0..3 {
        assert!(
            (fit.covariance[(j, j)] - cov[(j, j)]).abs()
                < tol::ROUNDING * cov[(j, j)].abs().max(1e-300) + 1e-18
        );
    }
}

#[test]
fn iv_with_the_regressors_as_instruments_is_least_squares() {
    let (w, y, truth) = regression_case();
    let ls = least_squares(&w, &y, VarianceConvention::Unbiased, CovarianceForm::White).unwrap();
    let iv = iv_solve(
        &w,
        &w,
        &y,
        VarianceConvention::Unbiased,
        CovarianceForm::White,
        "test",
        1,
    )
    .unwrap();
    for (j, t) in truth.iter().enumerate() {
        assert!((iv.theta[j] - ls.theta[j]).abs() < 1e-10);
        assert!((iv.theta[j] - t).abs() < 1e-2);
        assert!(
            (iv.covariance[(j, j)] - ls.covariance[(j, j)]).abs()
                < tol::REFERENCE * ls.covariance[(j, j)]
        );
        assert!(
            (iv.covariance_sym[(j, j)] - ls.covariance[(j, j)]).abs()
                < tol::REFERENCE * ls.covariance[(j, j)]
        );
    }
}

#[test]
fn iv_refuses_singular_instruments() {
    let (w, y, _) = regression_case();
    let mut z = w.clone();
    let c0 = z.column(0).clone_owned();
    z.set_column(1, &c0);
    let err = iv_solve(
        &z,
        &w,
        &y,
        VarianceConvention::Unbiased,
        CovarianceForm::White,
        "IDIM-IV",
        4,
    )
    .unwrap_err();
    assert!(err.to_string().contains("iteration 4"), "{err}");
}

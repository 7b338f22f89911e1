//! Filters, zero-phase filtering, differences and decimation against scipy's values
//! (tests/reference/vectors.json) and closed-form cases (docs/method.md §12.4).

mod common;

use common::tol;

use common::{floats, max_rel_diff, test_signal, vectors};
use idim::signal::{
    Decimator, FilterForm, LinearFilter, TransferFunction, butterworth_lowpass, chebyshev1_lowpass,
    decimated_len, decimation_start, diffcent, filtfilt, filtfilt_with, trim,
};

#[test]
fn butterworth_coefficients_match_scipy() {
    let v = vectors();
    for case in v["butter"].as_array().unwrap() {
        let wn = case["wn"].as_f64().unwrap();
        let (b, a) = butterworth_lowpass(4, wn).unwrap().to_transfer_function();
        assert!(
            max_rel_diff(&b, &floats(&case["b"])) < tol::ROUNDING,
            "b at wn {wn}: {b:?}"
        );
        assert!(
            max_rel_diff(&a, &floats(&case["a"])) < tol::ROUNDING,
            "a at wn {wn}: {a:?}"
        );
    }
}

#[test]
fn chebyshev_coefficients_match_scipy_and_ripple_is_005_db() {
    let v = vectors();
    for case in v["cheby1"].as_array().unwrap() {
        let nd = case["nd"].as_f64().unwrap();
        let sos = chebyshev1_lowpass(8, 0.05, 0.8 / nd).unwrap();
        let (b, a) = sos.to_transfer_function();
        assert!(
            max_rel_diff(&b, &floats(&case["b"])) < tol::REFERENCE,
            "b for nd {nd}"
        );
        assert!(
            max_rel_diff(&a, &floats(&case["a"])) < 1e-11,
            "a for nd {nd}"
        );
        for w in [0.0, 0.8 / nd] {
            let db = 20.0 * sos.magnitude(w).log10();
            assert!(
                (db + 0.05).abs() < tol::REFERENCE,
                "|H| at {w} is {db} dB, expected -0.05 dB"
            );
        }
    }
    // Largest pole radius (docs/method.md §5.5).
    assert!((chebyshev1_lowpass(8, 0.05, 0.08).unwrap().max_pole_radius() - 0.98205).abs() < 5e-6);
    assert!(
        (chebyshev1_lowpass(8, 0.05, 0.8 / 3.0)
            .unwrap()
            .max_pole_radius()
            - 0.94804)
            .abs()
            < 5e-6
    );
}

#[test]
fn filtfilt_matches_scipy_with_matlab_padding() {
    let v = vectors();
    let case = &v["filtfilt_butter_0p12"];
    let x = test_signal(2000);
    let sos = butterworth_lowpass(4, 0.12).unwrap();
    for filter in [
        LinearFilter::Sos(sos.clone()),
        LinearFilter::Tf(TransferFunction::from_sos(&sos)),
    ] {
        let y = filtfilt_with(&filter, &x).unwrap();
        assert!(max_rel_diff(&y[..20], &floats(&case["y_head"])) < tol::ROUNDING);
        assert!(max_rel_diff(&y[990..1010], &floats(&case["y_mid"])) < tol::ROUNDING);
        assert!(max_rel_diff(&y[1980..], &floats(&case["y_tail"])) < tol::ROUNDING);
    }
}

#[test]
fn filtfilt_keeps_a_constant_and_a_ramp() {
    let filter = butterworth_lowpass(4, 0.12).unwrap();
    let constant = vec![3.25; 1000];
    let y = filtfilt(&filter, &constant).unwrap();
    assert!(y.iter().all(|v| (v - 3.25).abs() < tol::ROUNDING));
    let ramp: Vec<f64> = (0..2000).map(|k| 0.5 + 1e-3 * k as f64).collect();
    let y = filtfilt(&filter, &ramp).unwrap();
    // docs/method.md §12.4 gives ≈ 1e-10 here (measured 1.3e-10); wrong initial conditions
    // would leave an edge transient of ≈ 1e-3.
    let interior = max_rel_diff(&y[100..1900], &ramp[100..1900]);
    assert!(
        interior < tol::REFERENCE,
        "interior relative error {interior}"
    );
    let ends = max_rel_diff(&y, &ramp);
    assert!(ends < 1e-3, "end relative error {ends}");
}

#[test]
fn filtfilt_refuses_a_signal_shorter_than_its_padding() {
    let filter = butterworth_lowpass(4, 0.12).unwrap();
    let err = filtfilt(&filter, &[1.0; 12]).unwrap_err();
    assert!(err.to_string().contains("12 samples"), "{err}");
}

#[test]
fn decimation_lengths_and_phase_follow_matlab() {
    assert_eq!(
        (decimated_len(24741, 10), decimation_start(24741, 10)),
        (2475, 0)
    );
    assert_eq!(
        (decimated_len(24741, 3), decimation_start(24741, 3)),
        (8247, 2)
    );
    assert_eq!(
        (decimated_len(24792, 10), decimation_start(24792, 10)),
        (2480, 1)
    );
}

#[test]
fn decimate_matches_scipy_sosfiltfilt_with_matlab_phase() {
    let v = vectors();
    let x = test_signal(2000);
    for nd in [3usize, 10] {
        let case = &v[format!("decimate_{nd}")];
        let y = Decimator::new(nd).unwrap().apply(&x).unwrap();
        assert_eq!(y.len(), case["len"].as_u64().unwrap() as usize);
        assert_eq!(
            decimation_start(2000, nd),
            case["start"].as_u64().unwrap() as usize
        );
        assert!(
            max_rel_diff(&y[..10], &floats(&case["head"])) < 1e-10,
            "nd {nd} head"
        );
        assert!(
            max_rel_diff(&y[y.len() - 10..], &floats(&case["tail"])) < 1e-10,
            "nd {nd} tail"
        );
        let tf = Decimator::with_edge(nd, 0.8 / nd as f64, FilterForm::TransferFunction)
            .unwrap()
            .apply(&x)
            .unwrap();
        assert!(
            max_rel_diff(&tf, &y) < 1e-6,
            "transfer-function form departs from sections for nd {nd}"
        );
    }
}

#[test]
fn decimate_scales_a_constant_by_the_chebyshev_dc_gain() {
    // Even-order Chebyshev I: |H(0)| = -0.05 dB, so filtfilt scales a constant by 10^(-0.1/20).
    let y = Decimator::new(10).unwrap().apply(&vec![1.0; 3000]).unwrap();
    let expected = 10f64.powf(-2.0 * 0.05 / 20.0);
    assert!(
        y.iter().all(|v| (v - expected).abs() < tol::REFERENCE),
        "{} vs {expected}",
        y[5]
    );
}

#[test]
fn diffcent_is_exact_for_a_quadratic_inside() {
    let ts = 1e-3;
    let a = 0.7;
    let y: Vec<f64> = (0..500).map(|k| a * (k as f64 * ts).powi(2)).collect();
    let dd = diffcent(&diffcent(&y, ts), ts);
    for v in &dd[2..498] {
        assert!((v - 2.0 * a).abs() < 1e-6, "{v}");
    }
}

#[test]
fn trim_drops_both_borders() {
    let x: Vec<f64> = (0..10).map(f64::from).collect();
    assert_eq!(trim(&x, 2, 3), &[2.0, 3.0, 4.0, 5.0, 6.0]);
    assert!(trim(&x, 5, 5).is_empty());
}

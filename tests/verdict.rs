//! The verdict (which estimate to report) follows its rules on real results whose state is
//! set as a session produces it (issue 18): only for methods that ran to a stop, never for
//! a diverged or implausible one, never AIV while the warnings say model error, one rounding
//! of the σ gap in every wording, and a borderline band near the limit.

use idim::embedded::default_dataset;
use idim::estimation::StopReason;
use idim::identify::identify;
use idim::result::{Method, MethodResult, Warning};
use idim::settings::RawSettings;
use idim::warnings::{BORDERLINE_BAND, DISAGREEMENT_LIMIT, verdict};

fn results() -> Vec<MethodResult> {
    results_of(&Method::ALL)
}

/// The results of `methods` on the embedded data with the defaults.
fn results_of(methods: &[Method]) -> Vec<MethodResult> {
    let data = default_dataset().unwrap();
    let settings = RawSettings::default()
        .validate(data.sample_rate(), &data.scalars)
        .unwrap();
    identify(&data, &settings, methods).unwrap().results
}

fn of(results: &mut [MethodResult], m: Method) -> &mut MethodResult {
    results.iter_mut().find(|r| r.method == m).unwrap()
}

fn warn(r: &mut MethodResult, code: &'static str) {
    r.warnings.push(Warning {
        code,
        message: String::new(),
    });
}

#[test]
fn the_embedded_data_give_aiv_with_one_rounding() {
    let r = results();
    let v = verdict(&r).expect("a verdict");
    assert_eq!(v.report(), Some(Method::Aiv));
    let (name, z) = v.gap.clone().unwrap();
    let gap = format!("{z:.1} σ on {name}");
    for text in [v.sentence(), v.short(), v.tiny()] {
        assert!(text.contains(&gap), "`{gap}` not in `{text}`");
    }
}

#[test]
fn no_verdict_while_a_method_is_running_or_absent() {
    let mut r = results();
    of(&mut r, Method::Aiv).estimate.stop.stop_reason = StopReason::InProgress;
    assert!(verdict(&r).is_none(), "AIV still in its IV stage");
    let r: Vec<MethodResult> = results()
        .into_iter()
        .filter(|r| r.method != Method::Iv)
        .collect();
    assert!(verdict(&r).is_none(), "IV reset to θ⁰");
}

#[test]
fn a_diverged_or_implausible_method_is_never_reported() {
    let mut r = results();
    of(&mut r, Method::Aiv).estimate.stop.stop_reason = StopReason::Diverged {
        iteration: 3,
        why: "singular".into(),
    };
    let v = verdict(&r).unwrap();
    assert_eq!(v.report(), Some(Method::Iv));
    assert!(v.sentence().contains("AIV diverged"), "{}", v.sentence());
    warn(of(&mut r, Method::Iv), "implausible");
    let v = verdict(&r).unwrap();
    assert_eq!(v.report(), None, "{}", v.sentence());
    let mut r = results();
    of(&mut r, Method::Aiv).estimate.theta[0] = f64::NAN;
    assert_eq!(verdict(&r).unwrap().report(), Some(Method::Iv));
}

/// Issue 34: `ar_dc_gain` alone said "the residual is mostly model error" and reported IV
/// on data of another simulator whose noise was slow and whose model was right, where AIV
/// was within its σ. A notch at DC is what slow noise asks for: it no longer decides.
#[test]
fn a_noise_model_that_notches_dc_does_not_decide_alone() {
    let mut r = results();
    warn(of(&mut r, Method::Aiv), "ar_dc_gain");
    let v = verdict(&r).unwrap();
    assert_eq!(v.report(), Some(Method::Aiv), "{}", v.sentence());
    assert!(!v.sentence().contains("model error"), "{}", v.sentence());
}

/// AIV biased beyond its σ by its own derivatives (on the record's noise-free twin) is not
/// reported; IV is, with the reason.
#[test]
fn aiv_biased_by_its_derivatives_is_not_reported() {
    let mut r = results();
    warn(of(&mut r, Method::Aiv), "derivative_bias");
    let v = verdict(&r).unwrap();
    assert_eq!(v.report(), Some(Method::Iv), "{}", v.sentence());
    assert!(v.sentence().contains("derivative_bias"), "{}", v.sentence());
    let mut r = results();
    warn(of(&mut r, Method::Iv), "derivative_bias");
    assert_eq!(verdict(&r).unwrap().report(), Some(Method::Aiv));
}

#[test]
fn never_aiv_while_the_residual_is_model_error() {
    for code in ["model_error", "offset_missing"] {
        let mut r = results();
        warn(of(&mut r, Method::Aiv), code);
        let v = verdict(&r).unwrap();
        assert_eq!(v.report(), Some(Method::Iv), "{code}");
        assert!(v.sentence().contains("model error"), "{}", v.sentence());
        assert!(!v.short().contains("report AIV"), "{}", v.short());
    }
}

#[test]
fn a_gap_near_the_limit_is_borderline() {
    let mut r = results();
    // Scale AIV's σ so that its largest gap lands on chosen values around the limit.
    let v0 = verdict(&r).unwrap();
    let (_, z0) = v0.gap.unwrap();
    for (target, borderline, report) in [
        (DISAGREEMENT_LIMIT - 1.0, false, Method::Aiv),
        (
            DISAGREEMENT_LIMIT - BORDERLINE_BAND / 2.0,
            true,
            Method::Aiv,
        ),
        (DISAGREEMENT_LIMIT + BORDERLINE_BAND / 2.0, true, Method::Iv),
        (DISAGREEMENT_LIMIT + 2.0, false, Method::Iv),
    ] {
        let aiv = of(&mut r, Method::Aiv).clone();
        let fresh = results();
        let base = fresh.iter().find(|m| m.method == Method::Aiv).unwrap();
        let cross = base.iv_cross_check.as_ref().unwrap();
        let mut moved = aiv;
        // Move AIV's estimates away from the cross-check by `target` combined σ on every
        // parameter, keeping σ.
        for j in 0..moved.estimate.theta.len() {
            let s = (base.estimate.std[j].powi(2) + cross.std[j].powi(2)).sqrt();
            moved.estimate.theta[j] = cross.theta[j] + target * s;
        }
        *of(&mut r, Method::Aiv) = moved;
        let v = verdict(&r).unwrap();
        let (_, z) = v.gap.clone().unwrap();
        assert!(
            (z - target).abs() < 1e-9,
            "{z} against {target} (start {z0})"
        );
        assert_eq!(v.borderline, borderline, "{target}: {}", v.sentence());
        assert_eq!(v.report(), Some(report), "{target}: {}", v.sentence());
        if borderline {
            assert!(v.sentence().contains("near the"), "{}", v.sentence());
        }
    }
}

/// The lap share counts only the rows solved on: a repeating spike in rows left out (a
/// standstill below the low-speed cut) does not make the residual model error.
#[test]
fn the_lap_share_counts_only_the_rows_kept() {
    use idim::warnings::{lap_repeat_share, lap_repeat_share_of_kept};
    let period = 50;
    // White-ish noise (a fixed pseudo-random sequence) plus a spike at phase 10 of each lap.
    let mut state = 12345u64;
    let e: Vec<f64> = (0..period * 8)
        .map(|k| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            let noise = ((state >> 33) as f64 / (1u64 << 31) as f64) - 0.5;
            noise + if k % period == 10 { 50.0 } else { 0.0 }
        })
        .collect();
    let all = lap_repeat_share(&e, period).unwrap();
    let kept: Vec<bool> = (0..e.len()).map(|k| k % period != 10).collect();
    let solved = lap_repeat_share_of_kept(&e, period, Some(&kept)).unwrap();
    assert!(all > 0.9, "{all}");
    assert!(solved < 0.3, "{solved}");
}

fn results_with_didim() -> Vec<MethodResult> {
    results_of(&Method::EVERY)
}

#[test]
fn didim_is_weighed_against_iv_and_reported_when_neither_iv_nor_aiv_can_be() {
    let mut r = results_with_didim();
    let v = verdict(&r).expect("a verdict");
    assert_eq!(
        v.report(),
        Some(Method::Aiv),
        "DIDIM does not change the choice"
    );
    let (name, z) = v.didim_gap.clone().expect("DIDIM's gap to IV");
    assert!(z <= DISAGREEMENT_LIMIT, "{name}: {z}");
    assert!(
        v.sentence()
            .contains(&format!("DIDIM agrees with IV ({z:.1} σ on {name})")),
        "{}",
        v.sentence()
    );
    // DIDIM far from IV: said, with what it means.
    let iv_m = of(&mut r, Method::Iv).estimate.clone();
    let didim = of(&mut r, Method::Didim);
    didim.estimate.theta[0] = iv_m.theta[0] + 10.0 * iv_m.std[0].max(1e-9) * 2.0;
    let v = verdict(&r).unwrap();
    assert!(
        v.sentence().contains("DIDIM disagrees with IV"),
        "{}",
        v.sentence()
    );
    // Neither IV nor AIV usable: DIDIM is the one reported.
    let mut r = results_with_didim();
    for m in [Method::Iv, Method::Aiv] {
        of(&mut r, m).estimate.stop.stop_reason = StopReason::CapReached;
    }
    assert_eq!(verdict(&r).unwrap().report(), Some(Method::Didim));
    // DIDIM still running: no gap is given.
    let mut r = results_with_didim();
    of(&mut r, Method::Didim).estimate.stop.stop_reason = StopReason::InProgress;
    assert!(verdict(&r).unwrap().didim_gap.is_none());
}

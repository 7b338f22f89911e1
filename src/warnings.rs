//! Warnings attached to results: the signs that an estimate, or its standard deviation,
//! should not be trusted as it stands ("Read this first", item 5, R4).
//!
//! Each warning has a stable code (for scripts) and one sentence saying what it means for
//! the user.

use crate::choice::Choice;
use crate::estimation::{ArModel, CovarianceForm, StopReason};
use crate::number_format::round_to_significant;
pub use crate::result::Warning;
use crate::result::{CrossCheck, Method, MethodResult};

/// |D(e^{i0})| below this: the noise model notches out the low frequencies.
pub const DC_GAIN_LIMIT: f64 = 0.2;
/// AIV's unfiltered residual RMS above this multiple of IV's.
pub const RESIDUAL_RATIO_LIMIT: f64 = 1.1;
/// Share of the residual that repeats from lap to lap above which it is model error.
pub const MODEL_ERROR_SHARE_LIMIT: f64 = 0.5;
/// Ljung–Box p-value below which LS's or IV's residual is said not to be white (AIV's
/// whiteness is what its noise model is for, and its own warnings speak of it).
pub const WHITENESS_P_LIMIT: f64 = 1e-3;
/// |θ_AIV − θ_IV| / √(σ²_AIV + σ²_IV) above which the two disagree.
pub const DISAGREEMENT_LIMIT: f64 = 3.0;

fn warning(code: &'static str, message: String) -> Warning {
    Warning { code, message }
}

/// Computes and attaches every warning to `results`.
pub fn attach(results: &mut [MethodResult], cross: Option<CrossCheck>) {
    let iv = results.iter().find(|r| r.method == Method::Iv).cloned();
    for r in results.iter_mut() {
        if r.method == Method::Aiv {
            r.iv_cross_check = cross.clone();
        }
        let mut w = r.identifiability.clone();
        w.extend(own_warnings(r));
        if r.method == Method::Aiv {
            w.extend(against_iv(r, iv.as_ref()));
        }
        r.warnings = w;
    }
}

/// How far AIV is from IV on the same derivatives: the parameter with the largest
/// difference in combined standard deviations, and that number.
pub fn aiv_iv_gap<'a>(aiv: &'a MethodResult, iv: Option<&MethodResult>) -> Option<(&'a str, f64)> {
    let (theta, std): (&[f64], &[f64]) = match (&aiv.iv_cross_check, iv) {
        (Some(c), _) => (&c.theta, &c.std),
        (None, Some(iv)) if iv.derivatives == aiv.derivatives && iv.names == aiv.names => {
            (&iv.estimate.theta, &iv.estimate.std)
        }
        _ => return None,
    };
    gaps(&aiv.names, &aiv.estimate, (theta, std)).max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Each parameter's distance between `estimate` and `(theta, std)` in combined standard
/// deviations, |θ₁ − θ₂| / √(σ₁² + σ₂²), with its name (as far as both go).
fn gaps<'a, 'b>(
    names: &'a [String],
    estimate: &'b crate::result::EstimateSummary,
    (theta, std): (&'b [f64], &'b [f64]),
) -> impl Iterator<Item = (&'a str, f64)> {
    names
        .iter()
        .enumerate()
        .filter(move |(j, _)| *j < theta.len() && *j < estimate.theta.len())
        .map(move |(j, name)| {
            let s = (estimate.std[j].powi(2) + std[j].powi(2)).sqrt();
            (name.as_str(), (estimate.theta[j] - theta[j]).abs() / s)
        })
}

/// Half-width of the band around [`DISAGREEMENT_LIMIT`] in which a gap is borderline.
pub const BORDERLINE_BAND: f64 = 0.5;

/// Warnings that say the residual is model error rather than noise. (`ar_dc_gain` said so
/// until 2026-12-25; on data of a simulator that is not idim's, with slow noise and a right
/// model, AIV's σ held where it fired: a notch at DC is what slow noise asks for.)
const MODEL_ERROR_CODES: [&str; 3] = ["model_error", "position_periodic", "offset_missing"];

/// Which estimate to report and why. Given only when IV and AIV have both run to a stop;
/// never for a method that diverged, cycled, hit its cap or is implausible, and never AIV
/// while the warnings say the residual is model error (AIV's σ then rest on a noise model
/// of what is not noise).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The method to report, if either can be.
    pub report: Option<Method>,
    /// The parameter on which AIV and IV are farthest apart, and by how many combined σ
    /// (rounded to one decimal everywhere it is shown).
    pub gap: Option<(String, f64)>,
    /// The residual is mostly model error (it repeats from lap to lap, or the noise model
    /// notches out DC).
    pub model_error: bool,
    /// Part of that model error is a constant force the model lacks (`offset_missing`):
    /// the first thing to try.
    pub offset_missing: bool,
    /// The gap lies within [`BORDERLINE_BAND`] of the limit.
    pub borderline: bool,
    /// Why a method cannot be reported: `AIV diverged`, `IV is implausible`, ….
    pub unusable: Vec<String>,
    /// When DIDIM ran: the parameter on which it is farthest from IV, and by how many
    /// combined σ (both are consistent when the model and the controller are right, so a
    /// gap says the closed-loop simulation does not reproduce the data); None when DIDIM
    /// did not run, is still running, or cannot be reported.
    pub didim_gap: Option<(String, f64)>,
}

impl Verdict {
    /// The method to report (None: neither).
    pub fn report(&self) -> Option<Method> {
        self.report
    }

    /// AIV is reported: AIV and IV agree and nothing speaks against AIV's σ.
    pub fn agree(&self) -> bool {
        self.report == Some(Method::Aiv)
    }

    fn gap_text(&self) -> Option<String> {
        self.gap
            .as_ref()
            .map(|(name, z)| format!("{z:.1} σ on {name}"))
    }

    /// The verdict as a sentence (the table and the JSON report), with what DIDIM says
    /// when it ran.
    pub fn sentence(&self) -> String {
        format!("{}{}", self.main_sentence(), self.didim_clause())
    }

    /// What DIDIM adds to the verdict: its agreement with IV, or not.
    fn didim_clause(&self) -> String {
        match &self.didim_gap {
            None => String::new(),
            Some((name, z)) if *z <= DISAGREEMENT_LIMIT => {
                format!("; DIDIM agrees with IV ({z:.1} σ on {name})")
            }
            Some((name, z)) => format!(
                "; DIDIM disagrees with IV by {z:.1} σ on {name}: the loop simulated with the \
                 model and the declared controller does not reproduce the data (look at both)"
            ),
        }
    }

    fn main_sentence(&self) -> String {
        let gap = self.gap_text().unwrap_or_default();
        let near = if self.borderline {
            format!(", near the {DISAGREEMENT_LIMIT:.1} σ limit: check with another setting")
        } else {
            String::new()
        };
        match (self.report, self.model_error) {
            (None, _) => format!("no estimate to report: {}", self.unusable.join(", ")),
            (Some(Method::Aiv), _) => format!(
                "AIV and IV agree within their σ (largest gap {gap}{near}): report AIV, whose σ accounts for the coloured noise"
            ),
            (Some(m), true) => format!(
                "the residual is mostly model error, so AIV's σ do not hold (AIV–IV gap {gap}){}: report {}, and look at the model ({}the residual against position and speed, another friction model)",
                self.unusable_text(),
                m.key().to_uppercase(),
                if self.offset_missing {
                    "turn --offset on; "
                } else {
                    ""
                }
            ),
            (Some(m), false) if !self.unusable.is_empty() => {
                format!(
                    "{}: report {}",
                    self.unusable.join(", "),
                    m.key().to_uppercase()
                )
            }
            (Some(Method::Didim), _) => format!(
                "{}: report DIDIM, the one iterative estimate left",
                self.unusable.join(", ")
            ),
            (Some(m), false) => format!(
                "AIV disagrees with IV by {gap}{near}: report {}",
                m.key().to_uppercase()
            ),
        }
    }

    fn unusable_text(&self) -> String {
        if self.unusable.is_empty() {
            String::new()
        } else {
            format!("; {}", self.unusable.join(", "))
        }
    }

    /// The verdict in the fewest words (a narrow pane).
    pub fn tiny(&self) -> String {
        match (self.report, self.gap.clone()) {
            (None, _) => "no estimate to report".into(),
            (Some(m), Some((name, z))) => {
                format!("report {} ({z:.1} σ on {name})", m.key().to_uppercase())
            }
            (Some(m), None) => format!("report {}", m.key().to_uppercase()),
        }
    }

    /// The verdict in a few words with DIDIM's agreement with IV, when it ran (a wide
    /// pane; [`Verdict::short`] where it does not fit).
    pub fn short_with_didim(&self) -> Option<String> {
        let (name, z) = self.didim_gap.as_ref()?;
        let word = if *z <= DISAGREEMENT_LIMIT {
            "agrees with"
        } else {
            "disagrees with"
        };
        Some(format!(
            "{}; DIDIM {word} IV ({z:.1} σ on {name})",
            self.short()
        ))
    }

    /// The verdict in a few words (the interface).
    pub fn short(&self) -> String {
        let gap = self.gap_text().unwrap_or_default();
        let near = if self.borderline { ", borderline" } else { "" };
        match (self.report, self.model_error) {
            (None, _) => format!("no estimate to report: {}", self.unusable.join(", ")),
            (Some(Method::Aiv), _) => format!("report AIV: agrees with IV ({gap}{near})"),
            (Some(m), true) => format!(
                "report {}: model error, AIV's σ do not hold ({gap})",
                m.key().to_uppercase()
            ),
            (Some(m), false) if !self.unusable.is_empty() => {
                format!(
                    "report {}: {}",
                    m.key().to_uppercase(),
                    self.unusable.join(", ")
                )
            }
            (Some(m), false) => {
                format!("report {}: AIV off by {gap}{near}", m.key().to_uppercase())
            }
        }
    }
}

/// Why `r` cannot be reported, if it cannot: it stopped without converging, its estimate
/// is implausible or not finite, or (AIV) its own derivatives bias it beyond its σ.
fn unusable(r: &MethodResult) -> Option<String> {
    let title = r.method.key().to_uppercase();
    let why = match &r.estimate.stop.stop_reason {
        StopReason::Diverged { .. } => "diverged",
        StopReason::Cycling { .. } => "cycles",
        StopReason::CapReached => "stopped at its iteration cap",
        StopReason::Direct | StopReason::Converged | StopReason::InProgress => {
            let finite = r
                .estimate
                .theta
                .iter()
                .chain(&r.estimate.std)
                .all(|v| v.is_finite());
            if !finite {
                "has no finite estimate"
            } else if r.warnings.iter().any(|w| w.code == "implausible") {
                "is implausible"
            } else if r.method == Method::Aiv
                && r.warnings.iter().any(|w| w.code == "derivative_bias")
            {
                "is biased beyond its σ by its own derivatives (derivative_bias)"
            } else {
                return None;
            }
        }
    };
    Some(format!("{title} {why}"))
}

/// The verdict of a set of results: None until IV and AIV have both run to a stop.
pub fn verdict<'a>(results: impl IntoIterator<Item = &'a MethodResult>) -> Option<Verdict> {
    let (mut aiv, mut iv, mut didim) = (None, None, None);
    for r in results {
        match r.method {
            Method::Aiv => aiv = Some(r),
            Method::Iv => iv = Some(r),
            Method::Didim => didim = Some(r),
            Method::Ls => {}
        }
    }
    let (aiv, iv) = (aiv?, iv?);
    let running = |r: &MethodResult| r.estimate.stop.stop_reason == StopReason::InProgress;
    if running(aiv) || running(iv) {
        return None;
    }
    let (aiv_bad, iv_bad) = (unusable(aiv), unusable(iv));
    let model_error = aiv
        .warnings
        .iter()
        .any(|w| MODEL_ERROR_CODES.contains(&w.code));
    let gap = aiv_iv_gap(aiv, Some(iv))
        .filter(|(_, z)| z.is_finite())
        .map(|(name, z)| (name.to_string(), z));
    let agree = gap.as_ref().is_some_and(|(_, z)| *z <= DISAGREEMENT_LIMIT);
    let report = match (&aiv_bad, &iv_bad) {
        (Some(_), Some(_)) => None,
        (Some(_), None) => Some(Method::Iv),
        (None, Some(_)) if model_error => None,
        (None, Some(_)) => Some(Method::Aiv),
        (None, None) if agree && !model_error => Some(Method::Aiv),
        (None, None) => Some(Method::Iv),
    }
    .or_else(|| {
        // Neither AIV nor IV can be reported (not a model error's doing): DIDIM, if it can.
        let both_bad = aiv_bad.is_some() && iv_bad.is_some();
        didim
            .filter(|d| both_bad && unusable(d).is_none())
            .map(|_| Method::Didim)
    });
    Some(Verdict {
        report,
        model_error,
        offset_missing: aiv.warnings.iter().any(|w| w.code == "offset_missing"),
        borderline: gap
            .as_ref()
            .is_some_and(|(_, z)| (z - DISAGREEMENT_LIMIT).abs() <= BORDERLINE_BAND),
        gap,
        unusable: [aiv_bad, iv_bad].into_iter().flatten().collect(),
        didim_gap: didim.and_then(|d| didim_iv_gap(d, iv)),
    })
}

/// The parameter on which DIDIM is farthest from IV, in combined σ; None while DIDIM runs,
/// when either cannot be reported, or when their models differ.
fn didim_iv_gap(didim: &MethodResult, iv: &MethodResult) -> Option<(String, f64)> {
    let running = didim.estimate.stop.stop_reason == StopReason::InProgress;
    if running || unusable(didim).is_some() || unusable(iv).is_some() || didim.names != iv.names {
        return None;
    }
    gaps(
        &didim.names,
        &didim.estimate,
        (&iv.estimate.theta, &iv.estimate.std),
    )
    .filter(|(_, z)| z.is_finite())
    .max_by(|a, b| a.1.total_cmp(&b.1))
    .map(|(name, z)| (name.to_string(), z))
}

fn own_warnings(r: &MethodResult) -> Vec<Warning> {
    let mut out = Vec::new();
    let title = r.method.title();
    out.extend(stop_warning(title, &r.estimate.stop.stop_reason));
    // With the lag-window covariance the σ take the residual's autocorrelation into
    // account, so its colour does not make them understate the uncertainty.
    if let Some(p) = r.estimate.whiteness.ljung_box.p_value
        && r.method != Method::Aiv
        && p < WHITENESS_P_LIMIT
        && r.estimate.covariance_form == CovarianceForm::White
    {
        out.push(warning(
            "not_white",
            format!(
                "{title}'s residual is not white (Ljung–Box p {}): its σ assume white noise and understate the uncertainty.",
                crate::number_format::p_value_text(Some(p))
            ),
        ));
    }
    if r.history.iter().any(|h| h.mass_floored) {
        out.push(warning(
            "mass_floored",
            format!("{title}: an iterate had a non-positive mass; its instruments were simulated with a 1 kg floor."),
        ));
    }
    if let Some(m) = &r.noise_model {
        out.extend(noise_model_warnings(m));
    }
    // At the search's top the likelihood asks the smoother to pass everything: the position
    // is smooth down to its encoder step, which is no fault and needs no action. Only the
    // bottom, where the smoothing is as strong as the search allows, is worth a word.
    if let Some(irw) = &r.irw
        && irw.pass1.on_bound
        && irw.pass1.nvr_sample < 1.0
    {
        out.push(warning(
                "nvr_on_bound",
                format!("IRWSM position pass: the ML noise variance ratio is at the bottom of its search (NVR {:.3e}): the derivatives are smoothed as much as the search allows, not as much as the data ask; compare with --derivatives butterworth.", irw.pass1.nvr_sample),
            ));
    }
    if let Some(share) = r.model_error_share
        && share > MODEL_ERROR_SHARE_LIMIT
        && r.method == Method::Aiv
    {
        out.push(warning(
                "model_error",
                format!(
                    "{:.0} % of the residual repeats from lap to lap: it is deterministic, not noise (a force the model lacks, or derivative error where the acceleration jumps), and the noise model absorbs it as if it were noise; look at the residual against position and speed{}.",
                    100.0 * share,
                    if r.names.iter().any(|n| n == "Fv") { ", and try --friction asymmetric if it differs by direction" } else { "" }
                ),
            ));
    }
    out
}

/// The warning a method's stop calls for: the cap, a cycle or a failure.
fn stop_warning(title: &str, reason: &StopReason) -> Option<Warning> {
    match reason {
        StopReason::CapReached => Some(warning(
            "cap_reached",
            format!(
                "{title} stopped at the iteration cap before converging: the estimate is the last iterate, not a fixed point."
            ),
        )),
        StopReason::Cycling { period } => Some(warning(
            "cycling",
            format!(
                "{title} cycles with period {period} instead of converging: the estimate depends on where the cycle was stopped."
            ),
        )),
        StopReason::Diverged { iteration, why } => Some(warning(
            "diverged",
            format!(
                "{title} failed at iteration {iteration} ({why}); the last good iterate is reported."
            ),
        )),
        StopReason::Direct | StopReason::Converged | StopReason::InProgress => None,
    }
}

/// What the AR noise model's fit says about the residual: mostly slow, or not whitened at
/// the largest order allowed.
fn noise_model_warnings(m: &ArModel) -> Vec<Warning> {
    let mut out = Vec::new();
    if m.gain_dc < DC_GAIN_LIMIT {
        out.push(warning(
            "ar_dc_gain",
            format!(
                "AR noise model gain at DC is {:.3} (< {DC_GAIN_LIMIT}): the noise model finds the residual mostly slow, so AIV weighs little the slow, \
                 constant-speed rows that separate Fv from Fc; that is right for slow noise, but a slow force the model lacks would pass for noise: compare with IV.",
                m.gain_dc
            ),
        ));
    }
    let max = m.aic.len();
    if max > 0 && m.order == max {
        out.push(warning(
            "ar_order_at_max",
            format!("the AIC chose the largest AR order allowed ({max}): the residual is not fully whitened; raising max AR order may help but risks undoing the decimate filter."),
        ));
    }
    out
}

/// The rms of IV's unfiltered residual on AIV's regression: the cross-check's, or the table
/// IV's when it uses AIV's derivatives (a residual on other derivatives is not comparable).
fn iv_residual_rms(aiv: &MethodResult, iv: Option<&MethodResult>) -> Option<f64> {
    match (&aiv.iv_cross_check, iv) {
        (Some(c), _) => Some(c.residual_rms),
        (None, Some(iv)) if iv.derivatives == aiv.derivatives && iv.names == aiv.names => {
            iv.history.last().map(|h| h.residual_rms)
        }
        _ => None,
    }
}

fn against_iv(aiv: &MethodResult, iv: Option<&MethodResult>) -> Vec<Warning> {
    let mut out = Vec::new();
    let basis = match &aiv.iv_cross_check {
        Some(c) => format!(
            " (IV recomputed on AIV's {} derivatives)",
            c.derivatives.name()
        ),
        None => String::new(),
    };
    if let (Some(a), Some(i)) = (
        aiv.history.last().map(|h| h.residual_rms),
        iv_residual_rms(aiv, iv),
    ) && a > RESIDUAL_RATIO_LIMIT * i
    {
        out.push(warning(
                "residual_ratio",
                format!("AIV's unfiltered residual is {:.2}× IV's{basis}: AIV fits the data worse than IV, report IV beside it.", a / i),
            ));
    }
    if let Some((name, z)) = aiv_iv_gap(aiv, iv).filter(|g| g.1 > DISAGREEMENT_LIMIT) {
        out.push(warning(
            "aiv_iv_disagree",
            format!("AIV and IV differ by {z:.1} combined standard deviations on {name}{basis}: at least one of the two standard deviations is wrong or the model is misspecified."),
        ));
    }
    out
}

/// The smallest period (in samples, at least 100) over which the reference repeats exactly,
/// with at least two complete laps; None if it does not repeat.
pub fn reference_period(qg: &[f64]) -> Option<usize> {
    let n = qg.len();
    let range = qg.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - qg.iter().copied().fold(f64::INFINITY, f64::min);
    if !(range > 0.0) {
        return None;
    }
    let tol = 1e-9 * range;
    (100..=n / 2).find(|&p| {
        (qg[p] - qg[0]).abs() <= tol
            && (qg[p + 1] - qg[1]).abs() <= tol
            && (0..n - p).all(|k| (qg[k + p] - qg[k]).abs() <= tol)
    })
}

/// Share of the variance of `e` explained by its lap-synchronous mean over complete laps of
/// `period` samples; None with fewer than two laps.
pub fn lap_repeat_share(e: &[f64], period: usize) -> Option<f64> {
    lap_repeat_share_of_kept(e, period, None)
}

/// [`lap_repeat_share`] over the samples `kept` marks (None: all): a phase of the lap
/// counts where at least two laps keep it, and only its kept samples enter.
pub fn lap_repeat_share_of_kept(e: &[f64], period: usize, kept: Option<&[bool]>) -> Option<f64> {
    if period == 0 {
        return None;
    }
    let laps = e.len() / period;
    if laps < 2 {
        return None;
    }
    let keep = |k: usize| kept.is_none_or(|m| m.get(k).copied().unwrap_or(false));
    // Per phase: the sum and count of its kept samples.
    let mut sums = vec![(0.0, 0usize); period];
    for k in (0..laps * period).filter(|&k| keep(k)) {
        sums[k % period].0 += e[k];
        sums[k % period].1 += 1;
    }
    let used: Vec<usize> = (0..laps * period)
        .filter(|&k| keep(k) && sums[k % period].1 >= 2)
        .collect();
    if used.is_empty() {
        return None;
    }
    let mean = used.iter().map(|&k| e[k]).sum::<f64>() / used.len() as f64;
    let total: f64 = used.iter().map(|&k| (e[k] - mean).powi(2)).sum();
    let repeating: f64 = used
        .iter()
        .map(|&k| {
            let (s, n) = sums[k % period];
            (s / n as f64 - mean).powi(2)
        })
        .sum();
    (total > 0.0).then(|| repeating / total)
}

/// F statistic above which a spatial peak is a ripple (correct-model simulations reach
/// 10-20; a 1 N ripple at 2.5 mm in the `real` noise gives 100, DATA_EMPS 100).
pub const RIPPLE_F_STATISTIC: f64 = 40.0;
/// Share of the residual variance (on the rows it is fitted on) a ripple must explain.
pub const RIPPLE_VARIANCE_SHARE: f64 = 0.05;
/// Largest direction mismatch of a ripple: the sinusoids fitted on each direction differ by
/// less than their mean amplitude. A force of the position is the same both ways
/// (DATA_EMPS: 0.37-0.43, DATA_EMPS_PULSES: 0.01); the filter transients a dwell
/// trajectory leaves at the same places each lap, which reach F = 40 on noise-free
/// correct-model data, are not (0.65-0.71). See docs/model.md.
pub const RIPPLE_DIRECTION_MISMATCH: f64 = 0.5;
/// Relative distance of periods within which the model's ripple term is the peak's.
const SAME_PERIOD: f64 = 0.02;

/// The share of the Stribeck velocity above which a low-speed cut leaves out the rows that
/// determine Fs: at vs/2 the Stribeck column exp(−|q̇/vs|^δ) is still 0.78 of its full
/// size (δ = 2), and at vs it is 0.37.
pub const STRIBECK_CUT_SHARE: f64 = 0.5;

/// The cut the warning proposes, as a share of the Stribeck velocity (the column at 0.94).
pub const STRIBECK_CUT_PROPOSED: f64 = 0.25;

/// A warning when the low-speed cut at `cut` (the `fraction` of the top speed) is above
/// half a Stribeck term's velocity: the rows where the term acts are not solved on. On the
/// speed ladder with vs = 10 mm/s the default cut (20 mm/s) gave Fs 6.8 / 10.7 / 7.2 (LS,
/// IV, AIV) against 10; at vs/4, 9.6 / 9.7 / 9.9, DIDIM 10.0 (docs/model.md).
pub fn stribeck_cut_warning(
    model: &crate::model::Model,
    cut: f64,
    fraction: f64,
) -> Option<Warning> {
    let vs = model
        .columns()
        .iter()
        .filter_map(|c| match c.kind {
            crate::model::ColumnKind::Stribeck { velocity, .. } => Some(velocity),
            _ => None,
        })
        .fold(f64::INFINITY, f64::min);
    if !(vs.is_finite() && cut > STRIBECK_CUT_SHARE * vs) {
        return None;
    }
    // Down to the low-speed knob's step of 0.01 where it can, so that the value proposed is
    // one the interface shows.
    let quarter = fraction * STRIBECK_CUT_PROPOSED * vs / cut;
    let proposed = if quarter >= 0.01 {
        (quarter * 100.0).floor() / 100.0
    } else {
        round_to_significant(quarter, 1)
    };
    Some(warning(
        "stribeck_cut",
        format!(
            "the low-speed cut leaves out the rows below {} m/s, more than half the Stribeck velocity ({} m/s), \
             where the Stribeck term acts: Fs rests on the few rows above; lower --low-speed to {} (at most a quarter of the Stribeck velocity)",
            crate::number_format::number_text(round_to_significant(cut, 2)),
            crate::number_format::number_text(vs),
            crate::number_format::number_text(proposed)
        ),
    ))
}

/// Decimated rows the `stribeck_margin` warning proposes to leave out on each side of the
/// rows below the low-speed cut. On the speed ladder (100 runs, `real` noise, cut 0.005) AIV's
/// Fs is −5.0 % with none, −2.0 % with 2, −0.6 % with 3 and 5, −0.4 % with 8, its spread
/// growing with the rows left out (docs/model.md).
pub const STRIBECK_MARGIN_PROPOSED: usize = 3;

/// The `stribeck_margin` warning: the model has a Stribeck term and the low-speed cut leaves
/// no margin (`margin` rows) beside the rows it leaves out. Those rows are where a move
/// starts or stops, and they carry the force that held the axis at rest, which the decimate
/// filter spreads into them and which no column describes; the Stribeck column, which acts
/// there, takes it.
pub fn stribeck_margin_warning(margin: usize) -> Option<Warning> {
    if margin > 0 {
        return None;
    }
    Some(warning(
        "stribeck_margin",
        format!(
            "the rows beside those below the low-speed cut carry the force that held the axis at rest, \
             which the decimate filter spreads into them, and the Stribeck term, which acts there, takes it \
             (AIV most, whose prefilter weighs those rows): set --low-speed-margin {STRIBECK_MARGIN_PROPOSED}"
        ),
    ))
}

/// The `ripple_alignment` warning (LS, IV and AIV, whose columns take the measured
/// derivatives): the model has a ripple term and the derivatives are aligned `zoh`, whose
/// acceleration takes the velocity at the samples as a central difference, with gain
/// sin(ωTs)/(ωTs) (1.05 % low at 40 Hz, the `good` decimate band's edge). A ripple's force
/// lies up there at speed (harmonic k of period P at k·v/P Hz), and the part of it the loop
/// does not follow is then partly missing from M·q̈. `zoh4` takes a fourth-order velocity
/// at the samples instead (gain 0.99987 at 40 Hz). 100 runs under `real` noise, a
/// two-harmonic 2.5 mm ripple: AIV's largest bias −1.02 % with `zoh`, 0.33 % with `zoh4`
/// (docs/model.md).
pub fn ripple_alignment_warning(
    model: &crate::model::Model,
    alignment: crate::smoothing::SlopeAlignment,
    fp: f64,
    fs: f64,
) -> Option<Warning> {
    let ripple = model.columns().iter().any(|c| c.kind.is_ripple());
    if !ripple || alignment != crate::smoothing::SlopeAlignment::Zoh {
        return None;
    }
    let x = std::f64::consts::TAU * fp / fs;
    let loss = 1.0 - x.sin() / x;
    Some(warning(
        "ripple_alignment",
        format!(
            "the zoh acceleration takes the velocity at the samples as a central difference, {:.2} % low at the \
             decimate band's edge ({} Hz), where a ripple's force lies at speed, and the ripple's amplitudes take \
             the error: set --alignment zoh4",
            100.0 * loss,
            crate::number_format::number_text(round_to_significant(fp, 3)),
        ),
    ))
}

/// Share of the residual's sum of squares above which an omitted offset is named: the
/// share a ripple must explain to be named ([`RIPPLE_VARIANCE_SHARE`]).
pub const OFFSET_VARIANCE_SHARE: f64 = RIPPLE_VARIANCE_SHARE;

/// The false-alarm rate of the offset's t test ([`crate::omitted_offset`]), two-sided.
pub const OFFSET_FALSE_ALARM: f64 = 0.001;

/// The |t| above which the blocks of the record agree on an offset: Student's t quantile
/// with `BLOCKS − 1` degrees of freedom at [`OFFSET_FALSE_ALARM`] (4.78 for ten blocks).
pub fn offset_t_limit() -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    let dof = (crate::omitted_offset::BLOCKS - 1) as f64;
    StudentsT::new(0.0, 1.0, dof)
        .map(|t| t.inverse_cdf(1.0 - OFFSET_FALSE_ALARM / 2.0))
        .unwrap_or(f64::INFINITY)
}

/// A bias, in σ of its parameter, from which the σ no longer cover an estimate's error: at
/// one σ of bias the error's rms is √2 σ, past the level a χ² test of N(0, 1) errors over 20
/// records holds (docs/validation.md, "The warnings' precision").
pub const DERIVATIVE_BIAS_LIMIT: f64 = 1.0;

/// The `derivative_bias` warning: on the record's noise-free twin (simulated at the
/// estimate, through the same derivatives, filters and noise model) the method comes out
/// more than [`DERIVATIVE_BIAS_LIMIT`] of its σ away from the estimate on a parameter
/// ([`crate::estimation::derivative_bias`]); the parameters past it are named, largest first.
pub fn derivative_bias_warning(
    method: Method,
    names: &[String],
    estimate: &crate::result::EstimateSummary,
    bias: &[f64],
) -> Option<Warning> {
    let mut past: Vec<(&str, f64, f64)> = names
        .iter()
        .zip(bias)
        .zip(estimate.theta.iter().zip(&estimate.std))
        .filter(|(_, (_, std))| std.is_finite() && **std > 0.0)
        .map(|((name, b), (theta, std))| (name.as_str(), b / std, 100.0 * b / theta.abs()))
        .filter(|(_, z, _)| z.abs() > DERIVATIVE_BIAS_LIMIT)
        .collect();
    past.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let said: Vec<String> = past
        .iter()
        .take(3)
        .map(|(name, z, pct)| {
            let pct = crate::number_format::number_text(round_to_significant(*pct, 2));
            let sign = if pct.starts_with('-') { "" } else { "+" };
            format!("{name} {sign}{pct} % ({z:+.1} σ)")
        })
        .collect();
    (!said.is_empty()).then(|| {
        warning(
            "derivative_bias",
            format!(
                "on this record's noise-free twin (the loop simulated at {title}'s estimate, through the same derivatives, filters and noise model) {title} comes out {}: its derivatives fall short near the band's edge, which biases it beyond its σ; a lower fp shrinks that shortfall (so does --alignment zoh4).",
                said.join(", "),
                title = method.title()
            ),
        )
    })
}

/// The `offset_missing` warning: the model has no offset, and one would take a share of
/// the residual ([`crate::omitted_offset`]). DATA_EMPS with the default model: LS's
/// offset would be −3.3 N, and adding it takes LS's relative error from 7.1 % to 3.4 %.
pub fn offset_missing_warning(
    model: &crate::model::Model,
    omitted: Option<crate::omitted_offset::OmittedOffset>,
) -> Option<Warning> {
    let o = omitted.filter(|o| {
        o.share > OFFSET_VARIANCE_SHARE
            && o.t_statistic.abs() > offset_t_limit()
            && !model.has_offset()
    })?;
    Some(warning(
        "offset_missing",
        format!(
            "an offset of {} N would take {:.0} % of the residual's variance, the same in every tenth of the record (t = {:.1}), and the model has none: turn --offset on",
            crate::number_format::number_text(round_to_significant(o.force, 3)),
            100.0 * o.share,
            o.t_statistic
        ),
    ))
}

/// The Butterworth cut-off, as a multiple of the decimate band's edge fp, below which the
/// velocity inside a Stribeck column is named: at 3·fp the order-4 filtfilt loses 0.015 %
/// at fp, at the paper's 1.5·fp (60 against 40 Hz) 3.8 %.
pub const STRIBECK_FQ_SHARE: f64 = 3.0;

/// DIDIM, stepped with the simulated regressor as its Jacobian (the paper's step), that
/// stopped without converging: the full Gauss–Newton step is the setting to try. On a term
/// whose column changes fast with position (a short-period ripple) the regressor step can
/// leave the truth as an unstable fixed point, and the output error then grows from its
/// least (docs/model.md); the message gives both.
pub fn didim_jacobian_warning(
    jacobian: crate::estimation::DidimJacobian,
    stop: &StopReason,
    history: &[crate::estimation::IterationRecord],
) -> Option<Warning> {
    let unsettled = matches!(stop, StopReason::CapReached | StopReason::Cycling { .. });
    if jacobian != crate::estimation::DidimJacobian::Regressor || !unsettled {
        return None;
    }
    let least = history
        .iter()
        .min_by(|a, b| a.residual_rms.total_cmp(&b.residual_rms))?;
    let last = history.last()?;
    Some(warning(
        "didim_jacobian",
        format!(
            "DIDIM did not converge with the simulated regressor as its Jacobian (rms output error {} at iteration {}, its least; {} at iteration {}): try --didim-jacobian sensitivity, the full Gauss–Newton step",
            significant(least.residual_rms),
            least.iteration,
            significant(last.residual_rms),
            last.iteration
        ),
    ))
}

/// `x` to four significant digits, for messages.
fn significant(x: f64) -> String {
    format!("{}", round_to_significant(x, 4))
}

/// The `stribeck_fq` warning (LS and IV, whose columns take the Butterworth velocity): the
/// cut-off `fq` is under [`STRIBECK_FQ_SHARE`] × `fp`, so the filtered velocity is low
/// inside the band the decimation keeps, and the Stribeck column, which turns on at low
/// speed, takes the error. On the speed ladder (vs = 10 mm/s, Fs = 10 N, the `emps` noise,
/// the cut at vs/5) LS's Fs was −3.5 % at fq = 60 Hz, −1.5 % at 80, −0.7 % at 120 and
/// 0.0 % at 200, with fp = 40 Hz; AIV's and DIDIM's did not move (docs/model.md).
pub fn stribeck_fq_warning(fq: f64, fp: f64, order: usize) -> Option<Warning> {
    if !(fq < STRIBECK_FQ_SHARE * fp) {
        return None;
    }
    // filtfilt squares the magnitude: |H(f)|² = 1 / (1 + (f/fq)^(2n)).
    let gain = 1.0 / (1.0 + (fp / fq).powi(2 * order as i32));
    Some(warning(
        "stribeck_fq",
        format!(
            "the Butterworth cut-off (--fq {} Hz) is under {STRIBECK_FQ_SHARE}× the decimate band's edge ({} Hz): \
             its velocity is {:.1} % low there, and the Stribeck column, which turns on at low speed, takes the error; raise --fq to {}",
            crate::number_format::number_text(fq),
            crate::number_format::number_text(round_to_significant(fp, 3)),
            100.0 * (1.0 - gain),
            crate::number_format::number_text((STRIBECK_FQ_SHARE * fp).ceil())
        ),
    ))
}

/// Whether a spatial peak is a ripple: it stands out of the noise, explains a share of the
/// residual, and is the same in both directions (a force of the position).
pub fn is_ripple(peak: &crate::residual_map::SpatialPeak) -> bool {
    peak.f_statistic >= RIPPLE_F_STATISTIC
        && peak.variance_share >= RIPPLE_VARIANCE_SHARE
        && peak
            .direction_mismatch
            .is_some_and(|m| m < RIPPLE_DIRECTION_MISMATCH)
}

/// Whether `terms` have a ripple of the period `period`: a term of h harmonics has the
/// periods P, P/2, … P/h, and a peak at one of them is the term's (misfitted, as by a
/// DIDIM that did not converge), not a force it lacks.
pub fn ripple_modelled(terms: &[crate::model::Term], period_of_peak: f64) -> bool {
    terms.iter().any(|t| match t {
        crate::model::Term::Ripple { period, harmonics } => {
            (1..=*harmonics).any(|k| (period / k as f64 / period_of_peak - 1.0).abs() < SAME_PERIOD)
        }
        _ => false,
    })
}

/// The `position_periodic` warning: the residual has a position-periodic part the model
/// has no ripple term for. It names the term to add.
pub fn position_periodic_warning(
    model: &crate::model::Model,
    map: &crate::residual_map::ResidualMap,
) -> Option<Warning> {
    let peak = map.spatial_peak?;
    if !is_ripple(&peak) || ripple_modelled(model.terms(), peak.period_m) {
        return None;
    }
    let period = format!("{:.3e}", peak.period_m);
    Some(Warning {
        code: "position_periodic",
        message: format!(
            "a {:.2} mm position-periodic residual of {:.2} N ({:.0} % of the residual where it \
             shows, F = {:.0}): a force the model lacks (screw, cogging); try --model \"{} + \
             ripple(period = {period})\"",
            peak.period_m * 1e3,
            peak.amplitude_n,
            100.0 * peak.variance_share,
            peak.f_statistic,
            model.text()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(text: &str) -> crate::model::Model {
        crate::model::Model::new(crate::model::parse_terms(text).unwrap()).unwrap()
    }

    /// The warning fires above half the Stribeck velocity, not below, and never for a model
    /// without the term; it proposes a quarter of it, down to the knob's 0.01 step.
    #[test]
    fn a_cut_above_half_the_stribeck_velocity_is_named() {
        let stribeck = model("inertia + viscous + coulomb + stribeck(velocity = 0.01)");
        // A 0.2 m/s top speed: 0.1 of it is 0.02 m/s, twice vs.
        let w = stribeck_cut_warning(&stribeck, 0.02, 0.1).expect("above vs/2");
        assert_eq!(w.code, "stribeck_cut");
        assert!(w.message.contains("below 0.02 m/s"), "{}", w.message);
        assert!(w.message.contains("--low-speed to 0.01 "), "{}", w.message);
        assert!(stribeck_cut_warning(&stribeck, 0.004, 0.02).is_none());
        // A slower Stribeck term: a quarter is below the knob's step.
        let slow = model("inertia + viscous + coulomb + stribeck(velocity = 0.001)");
        let w = stribeck_cut_warning(&slow, 0.02, 0.1).unwrap();
        assert!(w.message.contains("--low-speed to 0.001 "), "{}", w.message);
        let plain = model("inertia + viscous + coulomb");
        assert!(stribeck_cut_warning(&plain, 0.02, 0.1).is_none());
    }

    /// The Butterworth velocity is named under 3·fp, with its loss at fp and the cut-off
    /// to raise it to, and not at or above.
    #[test]
    fn a_butterworth_too_close_to_the_band_is_named_for_stribeck() {
        let w = stribeck_fq_warning(60.0, 40.0, 4).expect("1.5 fp");
        assert_eq!(w.code, "stribeck_fq");
        assert!(w.message.contains("(--fq 60 Hz)"), "{}", w.message);
        assert!(w.message.contains("3.8 % low"), "{}", w.message);
        assert!(w.message.ends_with("raise --fq to 120"), "{}", w.message);
        assert!(stribeck_fq_warning(120.0, 40.0, 4).is_none());
        assert!(stribeck_fq_warning(f64::NAN, 40.0, 4).is_none());
    }

    /// A Stribeck model with no margin beside the cut is told the margin to set, and not
    /// once it has one.
    #[test]
    fn no_margin_beside_the_cut_is_named_for_stribeck() {
        let w = stribeck_margin_warning(0).expect("no margin");
        assert_eq!(w.code, "stribeck_margin");
        assert!(
            w.message.ends_with("set --low-speed-margin 3"),
            "{}",
            w.message
        );
        assert!(stribeck_margin_warning(1).is_none());
    }

    /// A ripple model aligned zoh is told to take zoh4, with the central difference's loss
    /// at the band's edge; not once it has, nor a model without a ripple.
    #[test]
    fn a_ripple_under_the_zoh_alignment_is_told_zoh4() {
        use crate::smoothing::SlopeAlignment;
        let ripple = model("inertia + viscous + coulomb + ripple(period = 2.5e-3)");
        let w = ripple_alignment_warning(&ripple, SlopeAlignment::Zoh, 40.0, 1000.0).unwrap();
        assert_eq!(w.code, "ripple_alignment");
        assert!(w.message.contains("1.05 % low"), "{}", w.message);
        assert!(w.message.contains("(40 Hz)"), "{}", w.message);
        assert!(w.message.ends_with("set --alignment zoh4"), "{}", w.message);
        for other in [SlopeAlignment::Zoh4, SlopeAlignment::Centred] {
            assert!(ripple_alignment_warning(&ripple, other, 40.0, 1000.0).is_none());
        }
        let plain = model("inertia + viscous + coulomb + position");
        assert!(ripple_alignment_warning(&plain, SlopeAlignment::Zoh, 40.0, 1000.0).is_none());
    }

    /// The offset is named above its share of the residual when the record's tenths agree
    /// on it, with the force it would take and the flag, and never for a model that has one.
    #[test]
    fn an_omitted_offset_is_named_above_its_share() {
        use crate::omitted_offset::OmittedOffset;
        let plain = model("inertia + viscous + coulomb");
        let large = OmittedOffset {
            force: -3.2345,
            share: 0.77,
            t_statistic: -21.1,
        };
        let w = offset_missing_warning(&plain, Some(large)).expect("77 % of the residual");
        assert_eq!(w.code, "offset_missing");
        assert!(
            w.message
                .starts_with("an offset of -3.23 N would take 77 %"),
            "{}",
            w.message
        );
        assert!(w.message.ends_with("turn --offset on"), "{}", w.message);
        let small = OmittedOffset {
            force: -0.1,
            share: 0.01,
            t_statistic: -21.1,
        };
        assert!(offset_missing_warning(&plain, Some(small)).is_none());
        // A share that the record's tenths do not agree on is slow noise, not an offset.
        let drifting = OmittedOffset {
            t_statistic: 3.0,
            ..large
        };
        assert!(offset_missing_warning(&plain, Some(drifting)).is_none());
        assert!(
            (offset_t_limit() - 4.781).abs() < 1e-3,
            "{}",
            offset_t_limit()
        );
        assert!(offset_missing_warning(&plain, None).is_none());
        let with_offset = model("inertia + viscous + coulomb + offset");
        assert!(offset_missing_warning(&with_offset, Some(large)).is_none());
    }

    /// A peak at a ripple term's second harmonic is the term's: no advice to add it again
    /// (DIDIM on a two-harmonic ripple, cap reached, had said "try … + ripple(period =
    /// 1.250e-3)" for the model's own P/2). A period no harmonic has still warns.
    #[test]
    fn a_peak_at_a_modelled_harmonic_is_not_a_missing_force() {
        let ripple = model("inertia + viscous + coulomb + ripple(period = 2.5e-3, harmonics = 2)");
        let map = |period_m: f64| crate::residual_map::ResidualMap {
            spatial_peak: Some(crate::residual_map::SpatialPeak {
                period_m,
                amplitude_n: 25.0,
                variance_share: 0.89,
                rows: 1000,
                f_statistic: 3444.0,
                direction_mismatch: Some(0.01),
            }),
            by_position: vec![],
            by_velocity: vec![],
        };
        assert!(position_periodic_warning(&ripple, &map(1.25e-3)).is_none());
        assert!(position_periodic_warning(&ripple, &map(2.5e-3)).is_none());
        let w = position_periodic_warning(&ripple, &map(0.8e-3)).expect("no harmonic at 0.8 mm");
        assert!(
            w.message.contains("ripple(period = 8.000e-4)"),
            "{}",
            w.message
        );
    }

    #[test]
    fn values_round_to_significant_digits() {
        assert_eq!(round_to_significant(0.019771057, 2), 0.02);
        assert_eq!(round_to_significant(1234.5, 2), 1200.0);
        assert_eq!(round_to_significant(0.0, 2), 0.0);
    }
}

//! Models compared on one data set: which of several declared models the data support,
//! and which generalises.
//!
//! Each model is identified with IV and AIV under the same settings. IV's fit gives the
//! residual variance s² on the N rows solved on, AIC = N ln s² + 2b and BIC = N ln s² +
//! b ln N (both assume a white residual, which IV's rarely is: they rank, they do not test),
//! and the share of the residual that repeats from lap to lap; the AIV–IV gap says whether
//! the noise model took up what the model lacks; and with a second data set, IV's estimate
//! cross-tested on it (the IDIM and simulated-force errors of `validate`).

use serde::Serialize;

use crate::dataset::Dataset;
use crate::error::{Error, Result};
use crate::identify::identify;
use crate::result::{Method, MethodResult};
use crate::settings::Settings;
use crate::validate::validate_results;
use crate::warnings::aiv_iv_gap;

/// One model's numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelComparison {
    /// The model's terms.
    pub model: String,
    /// Parameters b.
    pub parameters: usize,
    /// Rows IV solved on, N.
    pub rows: usize,
    /// IV's residual variance, N².
    pub residual_variance: f64,
    pub aic: f64,
    pub bic: f64,
    /// Share of IV's residual that repeats from lap to lap (periodic references).
    pub lap_share: Option<f64>,
    /// The parameter on which AIV and IV differ most, and by how many combined σ.
    pub aiv_iv_gap: Option<(String, f64)>,
    /// IV's estimate on the other data set: IDIM and simulated-force relative errors, %.
    pub cross_test_idim_error_pct: Option<f64>,
    pub cross_test_force_error_pct: Option<f64>,
}

/// Every model of `settings` (one [`Settings`] per model) identified on `data`, and
/// cross-tested on `other` when given.
pub fn compare_models(
    data: &Dataset,
    other: Option<&Dataset>,
    settings: &[Settings],
) -> Result<Vec<ModelComparison>> {
    settings
        .iter()
        .map(|s| compare_one(data, other, s))
        .collect()
}

fn compare_one(
    data: &Dataset,
    other: Option<&Dataset>,
    settings: &Settings,
) -> Result<ModelComparison> {
    let id = identify(data, settings, &[Method::Iv, Method::Aiv])?;
    let of = |m: Method| id.results.iter().find(|r| r.method == m);
    let iv = of(Method::Iv).ok_or_else(|| failed(&id.failures, settings))?;
    let e = &iv.estimate;
    let (n, b) = (e.samples_used as f64, e.theta.len() as f64);
    let log_likelihood_term = n * e.residual_variance.ln();
    let cross = match other {
        Some(test) => Some(cross_test(&id.data, test, settings, iv)?),
        None => None,
    };
    Ok(ModelComparison {
        model: settings.model().text(),
        parameters: e.theta.len(),
        rows: e.samples_used,
        residual_variance: e.residual_variance,
        aic: log_likelihood_term + 2.0 * b,
        bic: log_likelihood_term + b * n.ln(),
        lap_share: iv.model_error_share,
        aiv_iv_gap: of(Method::Aiv)
            .and_then(|aiv| aiv_iv_gap(aiv, Some(iv)))
            .map(|(name, z)| (name.to_string(), z)),
        cross_test_idim_error_pct: cross.map(|c| c.0),
        cross_test_force_error_pct: cross.map(|c| c.1),
    })
}

/// IV's IDIM and simulated-force errors on `test`, %.
fn cross_test(
    train: &crate::identify::DataSummary,
    test: &Dataset,
    settings: &Settings,
    iv: &MethodResult,
) -> Result<(f64, f64)> {
    let v = validate_results(train.clone(), test, settings, vec![iv.clone()])?;
    let r = &v.results[0];
    Ok((r.idim_rel_error_pct, r.force_rel_error_pct))
}

fn failed(failures: &[crate::identify::MethodFailure], settings: &Settings) -> Error {
    let why = failures
        .iter()
        .find(|f| f.method == Method::Iv)
        .map_or_else(|| "no result".to_string(), |f| f.error.clone());
    Error::setting(
        "model",
        format!(
            "IV gave no result with the model `{}`: {why}",
            settings.model().text()
        ),
    )
}

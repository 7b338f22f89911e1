//! Can the data identify the model? Signs that an estimate, however small its σ, is not
//! supported by the data: a parameter whose regressor column is (almost) never excited,
//! columns that cannot be told apart (the condition number of the column-normalised
//! regression), physically impossible values, a jump in the measured position, a
//! Butterworth cut-off that filters the motion itself away. Each is a [`Warning`] with a
//! stable code; they apply to every method, LS included.

use nalgebra::DMatrix;

use crate::model::{Model, SignConstraint};
use crate::result::Warning;

/// Share of the rows in which a column must be non-zero for its parameter to count as
/// excited (Coulomb and asymmetric columns are zero while the axis stands or moves the
/// other way).
pub const MIN_EXCITED_SHARE: f64 = 0.02;
/// Share of the viscous regressor's norm below which one direction of motion counts as
/// absent (asymmetric friction).
pub const MIN_DIRECTION_SHARE: f64 = 0.05;
/// Condition number of the column-normalised regression above which parameters cannot be
/// told apart (the EMPS data give 2 to 4).
pub const MAX_SCALED_CONDITION: f64 = 1e3;
/// Speed between two samples above which a change of the measured position is a jump, m/s
/// (the EMPS axis moves at up to 0.13 m/s).
pub const MAX_PLAUSIBLE_SPEED: f64 = 100.0;
/// RMS share of the motion that the Butterworth filter may remove before its cut-off is
/// below the motion itself.
pub const MAX_FILTER_LOSS: f64 = 0.05;

fn warning(code: &'static str, message: String) -> Warning {
    Warning { code, message }
}

/// Parameters the regression `w` (the columns of `model`) does not support.
pub fn regression_warnings(model: &Model, w: &DMatrix<f64>) -> Vec<Warning> {
    let mut out = Vec::new();
    let rows = w.nrows().max(1);
    let columns = model.columns();
    let mut idle: Vec<&str> = columns
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let excited = w.column(*j).iter().filter(|v| v.abs() > 0.0).count();
            (excited as f64) < MIN_EXCITED_SHARE * rows as f64
        })
        .map(|(_, c)| c.name.as_str())
        .collect();
    // Friction split by direction: one direction of motion much less present than the
    // other (measured on the velocity columns of each direction).
    let direction_norm = |d: i8| {
        columns
            .iter()
            .position(|c| c.kind.is_velocity() && c.kind.direction() == d)
            .map(|j| w.column(j).norm())
    };
    if let (Some(plus), Some(minus)) = (direction_norm(1), direction_norm(-1))
        && plus.min(minus) < MIN_DIRECTION_SHARE * plus.max(minus)
    {
        let weaker = if plus < minus { 1 } else { -1 };
        for c in columns.iter().filter(|c| c.kind.direction() == weaker) {
            if !idle.contains(&c.name.as_str()) {
                idle.push(&c.name);
            }
        }
    }
    if !idle.is_empty() {
        out.push(warning(
            "not_excited",
            format!(
                "the data do not excite {}: their regressor is zero in nearly every row (e.g. no motion \
                 in one direction for asymmetric friction), so their estimates mean nothing",
                idle.join(", ")
            ),
        ));
    }
    let names = model.names();
    if let Some((cond, tangled)) = scaled_condition(&names, w)
        && cond > MAX_SCALED_CONDITION
    {
        out.push(warning(
            "ill_conditioned",
            format!(
                "the data cannot tell {} apart (condition number {cond:.1e} of the normalised \
                 regression): the estimates and their σ are not to be trusted; excite the axis \
                 with more varied motion",
                tangled.join(" and ")
            ),
        ));
    }
    out
}

/// The condition number of `w` with unit-norm columns, and the parameters of the direction
/// that is worst determined.
pub(crate) fn scaled_condition(names: &[String], w: &DMatrix<f64>) -> Option<(f64, Vec<String>)> {
    let mut scaled = w.clone();
    for mut c in scaled.column_iter_mut() {
        let n = c.norm();
        if n > 0.0 {
            c /= n;
        }
    }
    if !scaled.iter().all(|v| v.is_finite()) {
        return None;
    }
    let r = scaled.qr().r();
    let svd = nalgebra::SVD::try_new(r, false, true, f64::EPSILON, 10_000)?;
    let (max, min) = (svd.singular_values.max(), svd.singular_values.min());
    let cond = if min > 0.0 { max / min } else { f64::INFINITY };
    let k = svd.singular_values.imin();
    let v_t = svd.v_t?;
    let worst = v_t.row(k);
    let tangled = names
        .iter()
        .enumerate()
        .filter(|(j, _)| worst[*j].abs() > 0.3)
        .map(|(_, n)| n.to_string())
        .collect();
    Some((cond, tangled))
}

/// Values no physical axis has: a mass that is not positive, negative friction (each
/// column's sign constraint).
pub fn estimate_warnings(model: &Model, theta: &[f64]) -> Vec<Warning> {
    let impossible: Vec<String> = model
        .columns()
        .iter()
        .zip(theta)
        .filter(|(c, v)| match c.sign {
            SignConstraint::Positive => !(**v > 0.0),
            SignConstraint::NonNegative => **v < 0.0,
            SignConstraint::Free => false,
        })
        .map(|(c, v)| format!("{} = {v:.4}", c.name))
        .collect();
    if impossible.is_empty() {
        return vec![];
    }
    vec![warning(
        "implausible",
        format!(
            "{}: no physical axis has these (a mass must be positive, friction not negative); \
             the data or the settings do not identify the model",
            impossible.join(", ")
        ),
    )]
}

/// A jump of the measured position faster than any motion of the axis (a glitch).
pub fn data_warnings(qm: &[f64], ts: f64) -> Vec<Warning> {
    let jump = qm
        .windows(2)
        .enumerate()
        .map(|(k, w)| (k, (w[1] - w[0]).abs() / ts))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    if jump.1 <= MAX_PLAUSIBLE_SPEED {
        return vec![];
    }
    vec![warning(
        "position_jump",
        format!(
            "the measured position jumps by {:.3e} m between samples {} and {} (a speed of {:.1e} m/s): \
             a glitch in qm distorts every derivative near it",
            jump.1 * ts,
            jump.0,
            jump.0 + 1,
            jump.1
        ),
    )]
}

/// A Butterworth cut-off so low that the filter removes part of the motion itself.
pub fn filter_warnings(qm: &[f64], filtered: &[f64], fq: f64) -> Vec<Warning> {
    let mean = qm.iter().sum::<f64>() / qm.len().max(1) as f64;
    let motion: f64 = qm.iter().map(|q| (q - mean).powi(2)).sum::<f64>().sqrt();
    let lost: f64 = qm
        .iter()
        .zip(filtered)
        .map(|(q, f)| (q - f).powi(2))
        .sum::<f64>()
        .sqrt();
    let share = lost / motion.max(f64::MIN_POSITIVE);
    if share <= MAX_FILTER_LOSS {
        return vec![];
    }
    vec![warning(
        "fq_below_motion",
        format!(
            "the Butterworth filter at {} Hz removes {:.0} % (RMS) of the motion itself: the LS/IV \
             derivatives are those of another trajectory; raise fq",
            crate::number_format::number_text(fq),
            100.0 * share
        ),
    )]
}

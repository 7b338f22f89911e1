//! The constant force a model without an offset leaves in its residual.
//!
//! An unmodelled constant force (the EMPS benchmark's own reference model has an offset of
//! −3.16 N) shows as a residual mean. None of the residual's other checks names it: its
//! colour is the noise model's business, the lap repetition is computed about the mean,
//! and the spatial periodogram looks for periods. So the default model, which has no
//! offset, gave no sign of one on DATA_EMPS, where adding it halves LS's residual.
//!
//! The statistic is the least-squares test of adding a constant column to the regression
//! of the rows solved on: the part of the unit column that the model's columns cannot
//! explain, p = (I − W(WᵀW)⁻¹Wᵀ)·1, fitted to the residual e. The offset it would take is
//! pᵀe / pᵀp, and the share of the residual's sum of squares it would remove is
//! (pᵀe)² / (pᵀp · eᵀe). For LS, whose residual is orthogonal to W, that share is exactly
//! what the added column removes; for IV, AIV and DIDIM it is the same projection of their
//! own residual.
//!
//! A share alone cannot tell an offset from slow noise: a disturbance that drifts over
//! seconds has a mean over one record too, and on data of a simulator that is not idim's
//! (a 1 Hz band-limited force, no offset) the share passed 5 % in some records. An offset is
//! the same in every part of the record, a drift's mean is not, so the offset's t statistic
//! is taken over [`BLOCKS`] contiguous blocks of the rows (the cluster-robust
//! variance of one regressor, each block a cluster): it holds however slow the noise is, as
//! long as a block is longer than the noise's memory.

use nalgebra::{DMatrix, DVector};

/// What an offset column would take out of a residual.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OmittedOffset {
    /// The constant force an added offset column would fit, in the force's unit.
    pub force: f64,
    /// The share of the residual's sum of squares it would remove (0–1).
    pub share: f64,
    /// The force over its standard error from the spread of [`BLOCKS`] contiguous blocks of
    /// the rows (Student's t with `BLOCKS − 1` degrees of freedom when there is
    /// no offset).
    pub t_statistic: f64,
}

/// The share of the unit column that must lie outside the model's columns for an offset to
/// be told apart from them: with Coulomb friction per direction (Fc+ and Fc−) the constant
/// is their difference on every moving row, and only the smoothed reversals are left.
pub const OUTSIDE_SHARE_MIN: f64 = 0.1;

/// Contiguous blocks of rows the offset's t statistic is taken over.
pub const BLOCKS: usize = 10;

/// The offset the residual `e` of the regressor rows `w` leaves unexplained, or None when
/// the model's columns (nearly) contain a constant or the rows are too few or degenerate.
pub fn omitted_offset(w: &DMatrix<f64>, e: &DVector<f64>) -> Option<OmittedOffset> {
    omitted_column(
        w,
        e,
        &DVector::from_element(w.nrows(), 1.0),
        e.norm_squared(),
    )
}

/// [`omitted_offset`] for any candidate `column` (a robot joint's offset is 1 on that
/// joint's rows of the stacked regression and 0 on the others'): the value the column
/// would take, and the share it would remove of `total`, the sum of squares it is judged
/// against (the joint's own rows' for a joint).
pub fn omitted_column(
    w: &DMatrix<f64>,
    e: &DVector<f64>,
    column: &DVector<f64>,
    total: f64,
) -> Option<OmittedOffset> {
    omitted_columns(w, e, &[(column.clone(), total)])
        .into_iter()
        .next()
        .flatten()
}

/// [`omitted_column`] for several candidates on the same rows, each with its `total`: the
/// normal equations of `w` are factored once for all of them.
pub fn omitted_columns(
    w: &DMatrix<f64>,
    e: &DVector<f64>,
    candidates: &[(DVector<f64>, f64)],
) -> Vec<Option<OmittedOffset>> {
    let n = w.nrows();
    let normal = (n > w.ncols() && e.len() == n)
        .then(|| w.tr_mul(w).cholesky())
        .flatten();
    candidates
        .iter()
        .map(|(column, total)| {
            let normal = normal.as_ref()?;
            if column.len() != n {
                return None;
            }
            let outside = column - w * normal.solve(&w.tr_mul(column));
            let size = outside.norm_squared();
            let usable = outside.iter().all(|x| x.is_finite())
                && size >= OUTSIDE_SHARE_MIN * column.norm_squared()
                && *total > 0.0
                && total.is_finite();
            usable.then(|| {
                let score = outside.dot(e);
                let force = score / size;
                OmittedOffset {
                    force,
                    share: score * score / (size * total),
                    t_statistic: force / block_standard_error(&outside, e, force),
                }
            })
        })
        .collect()
}

/// The standard error of the offset `force` fitted by the projected column `outside` to
/// `e`: the cluster-robust variance Σ_b (s_b − force·q_b)² / (Σ q_b)², with s_b = Σ p·e and
/// q_b = Σ p² over block b of the rows (contiguous, [`BLOCKS`] of them), times B/(B − 1).
/// A robot's stacked rows hold one joint after another, so a joint's offset column lies in
/// a few of the blocks: its warning keeps to the share (src/robot/warnings.rs).
fn block_standard_error(outside: &DVector<f64>, e: &DVector<f64>, force: f64) -> f64 {
    let size = outside.len().div_ceil(BLOCKS).max(1);
    let (mut spread, mut weight, mut blocks) = (0.0, 0.0, 0.0);
    for (p, e) in outside
        .as_slice()
        .chunks(size)
        .zip(e.as_slice().chunks(size))
    {
        let s: f64 = p.iter().zip(e).map(|(p, e)| p * e).sum();
        let q: f64 = p.iter().map(|p| p * p).sum();
        spread += (s - force * q).powi(2);
        weight += q;
        blocks += 1.0;
    }
    (spread * blocks / (blocks - 1.0)).sqrt() / weight
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of a velocity and its sign on a back-and-forth motion.
    fn rows(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, 2, |k, j| {
            let v = (k as f64 * 0.05).sin();
            if j == 0 { v } else { v.signum() }
        })
    }

    #[test]
    fn a_constant_residual_is_taken_whole() {
        let w = rows(400);
        // A residual that is a constant plus something the columns explain would be
        // removed by LS; the constant's part outside the columns is what is left.
        let e = DVector::from_element(400, -3.0);
        let o = omitted_offset(&w, &e).expect("the columns hold no constant");
        // p is a projection of 1, so pᵀ1 = pᵀp: the fit takes the constant whole, and the
        // share it removes is the part of the unit column outside the columns, pᵀp / n.
        let ones = DVector::from_element(400, 1.0);
        let p = &ones - &w * w.tr_mul(&w).cholesky().unwrap().solve(&w.tr_mul(&ones));
        assert!((o.force + 3.0).abs() < 1e-12, "{o:?}");
        assert!((o.share - p.norm_squared() / 400.0).abs() < 1e-12, "{o:?}");
        assert!(o.share > 0.8, "{o:?}");
    }

    /// An offset is the same in every block of the record: its t is large. A slow drift
    /// with a mean over the record (seven-tenths of a period of a sine) takes a share too,
    /// but its blocks disagree: its t is small.
    #[test]
    fn the_blocks_tell_an_offset_from_a_drift() {
        let w = rows(4000);
        let wiggle = |k: usize| 0.3 * (k as f64 * 1.7).cos();
        let offset = DVector::from_fn(4000, |k, _| -3.0 + wiggle(k));
        let o = omitted_offset(&w, &offset).unwrap();
        assert!(o.t_statistic < -50.0, "{o:?}");
        let drift = DVector::from_fn(4000, |k, _| {
            (2.0 * std::f64::consts::PI * 0.7 * k as f64 / 4000.0).sin() + wiggle(k)
        });
        let o = omitted_offset(&w, &drift).unwrap();
        assert!(o.share > 0.05, "the drift has a mean: {o:?}");
        assert!(o.t_statistic.abs() < 4.78, "{o:?}");
    }

    #[test]
    fn a_residual_without_a_mean_gives_a_small_share() {
        let w = rows(400);
        let e = DVector::from_fn(400, |k, _| (k as f64 * 1.7).cos());
        let o = omitted_offset(&w, &e).unwrap();
        assert!(o.share < 0.05, "{o:?}");
    }

    #[test]
    fn columns_that_hold_a_constant_give_none() {
        // Coulomb per direction: their difference is 1 on every moving row.
        let w = DMatrix::from_fn(400, 2, |k, j| {
            let s = (k as f64 * 0.05).sin().signum();
            if j == 0 {
                s * (1.0 + s) / 2.0
            } else {
                s * (1.0 - s) / 2.0
            }
        });
        let e = DVector::from_element(400, 1.0);
        assert_eq!(omitted_offset(&w, &e), None);
    }

    #[test]
    fn degenerate_input_gives_none() {
        let w = DMatrix::zeros(3, 2);
        assert_eq!(omitted_offset(&w, &DVector::zeros(3)), None);
        let w = rows(100);
        assert_eq!(omitted_offset(&w, &DVector::zeros(100)), None);
        assert_eq!(omitted_offset(&w, &DVector::zeros(99)), None);
    }
}

//! The base regressor's columns along a motion, per joint: what LS's rows and every
//! iteration's instruments are decimated from.
//!
//! Why a type of its own: a joint's row of the regressor is zero in every column whose
//! leading parameter is of a body the joint does not carry or another joint's term (on UR5,
//! 150 of 312 joint columns). Those are not stored: at full length a 20 s record's columns
//! are 50 MB a simulation, and the zeroed allocations and their page faults were a tenth of
//! an identification's time. An unreached column decimates to zeros without being filtered,
//! as a stored column of zeros does.

use nalgebra::DMatrix;
use rayon::prelude::*;

use super::base_parameters::BaseParameters;
use super::dynamics::DynamicsScratch;
use super::model::RobotModel;
use crate::error::Result;
use crate::signal::{Decimator, decimated_len, trim};

/// Samples a core fills at a time.
const CHUNK: usize = 1024;

/// The base regressor's columns at every sample of a motion, per joint; a column the
/// joint's row cannot reach is not stored.
#[derive(Debug, Clone)]
pub(crate) struct BaseColumns {
    samples: usize,
    /// `[joint][column]`: the column's samples, None where the joint's row is zero.
    joints: Vec<Vec<Option<Vec<f64>>>>,
}

impl BaseColumns {
    /// The columns along `motion` (each joint's position, velocity and acceleration). The
    /// samples are cut in chunks, every core filling its chunks' part of each column.
    pub(crate) fn of_motion(
        model: &RobotModel,
        base: &BaseParameters,
        motion: &[[Vec<f64>; 3]],
    ) -> Self {
        let samples = motion.first().map_or(0, |m| m[0].len());
        let reached = reached_columns(model, base);
        let mut joints: Vec<Vec<Option<Vec<f64>>>> = reached
            .iter()
            .map(|columns| {
                (0..base.rank())
                    .map(|c| columns.contains(&c).then(|| vec![0.0; samples]))
                    .collect()
            })
            .collect();
        let chunks = samples.div_ceil(CHUNK);
        // parts[chunk][joint][i]: the chunk's slice of the joint's i-th reached column.
        let mut parts: Vec<Vec<Vec<&mut [f64]>>> = (0..chunks)
            .map(|_| (0..joints.len()).map(|_| Vec::new()).collect())
            .collect();
        for (j, joint) in joints.iter_mut().enumerate() {
            for column in joint.iter_mut().flatten() {
                for (chunk, slice) in column.chunks_mut(CHUNK).enumerate() {
                    parts[chunk][j].push(slice);
                }
            }
        }
        parts
            .into_par_iter()
            .enumerate()
            .for_each(|(chunk, mut part)| {
                fill_base_columns(model, base, &reached, motion, chunk * CHUNK, &mut part);
            });
        BaseColumns { samples, joints }
    }

    /// Joint j's `leading` series (of the motion's length) and then its columns, each
    /// trimmed by `border` samples at both ends and decimated side by side; an unreached
    /// column as the zeros it decimates to.
    pub(crate) fn decimated(
        &self,
        j: usize,
        leading: &[&[f64]],
        border: usize,
        decimator: &Decimator,
    ) -> Result<Vec<Vec<f64>>> {
        let joint = &self.joints[j];
        let series: Vec<&[f64]> = leading
            .iter()
            .copied()
            .chain(joint.iter().flatten().map(Vec::as_slice))
            .map(|s| trim(s, border, border))
            .collect();
        let rows = decimated_len(trim_len(self.samples, border), decimator.factor());
        let mut stored = decimator.apply_columns(&series)?.into_iter();
        let mut out: Vec<Vec<f64>> = stored.by_ref().take(leading.len()).collect();
        out.extend(joint.iter().map(|column| match column {
            Some(_) => stored.next().expect("a decimated series per stored column"),
            None => vec![0.0; rows],
        }));
        Ok(out)
    }
}

/// The length [`trim`] leaves of `samples` with `border` cut at both ends.
fn trim_len(samples: usize, border: usize) -> usize {
    samples.saturating_sub(2 * border)
}

/// For each joint, the base columns its row of the regressor can be non-zero in: those
/// whose leading parameter is of a body the joint carries, or one of the joint's terms (or
/// of a motor's that turns with the joint).
fn reached_columns(model: &RobotModel, base: &BaseParameters) -> Vec<Vec<usize>> {
    let chain = &model.chain;
    let layout = model.layout();
    let carries = |j: usize, mut b: usize| loop {
        if b == j {
            return true;
        }
        match chain.joints[b].parent {
            Some(p) => b = p,
            None => return false,
        }
    };
    (0..chain.dof())
        .map(|j| {
            base.parameters
                .iter()
                .enumerate()
                .filter(|(_, p)| {
                    let (owner, is_body) = layout.owner(p.leading);
                    if is_body {
                        carries(j, owner)
                    } else {
                        layout.term_reaches(p.leading, j)
                    }
                })
                .map(|(c, _)| c)
                .collect()
        })
        .collect()
}

/// The reached base columns at the samples from `start`, into `part[joint][i]` (the
/// joint's i-th reached column's slice).
fn fill_base_columns(
    model: &RobotModel,
    base: &BaseParameters,
    reached: &[Vec<usize>],
    motion: &[[Vec<f64>; 3]],
    start: usize,
    part: &mut [Vec<&mut [f64]>],
) {
    let n = model.chain.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let layout = model.layout();
    let mut scratch = DynamicsScratch::new(&model.chain);
    let mut full = DMatrix::zeros(n, layout.count());
    let len = part.iter().flatten().map(|s| s.len()).next().unwrap_or(0);
    for i in 0..len {
        let k = start + i;
        for (j, m) in motion.iter().enumerate() {
            (q[j], qd[j], qdd[j]) = (m[0][k], m[1][k], m[2][k]);
        }
        model.regressor_into(&layout, &mut scratch, (&q, &qd, &qdd), &mut full);
        for (j, slices) in part.iter_mut().enumerate() {
            for (slice, &c) in slices.iter_mut().zip(&reached[j]) {
                slice[i] = full[(j, base.parameters[c].leading)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unreached column's zeros and a stored column's decimate alike, and the leading
    /// series come first.
    #[test]
    fn an_unreached_column_decimates_to_the_zeros_of_a_stored_one() {
        let samples = 200;
        let ramp: Vec<f64> = (0..samples).map(|k| (k as f64 * 0.05).sin()).collect();
        let columns = BaseColumns {
            samples,
            joints: vec![vec![Some(ramp.clone()), None, Some(vec![0.0; samples])]],
        };
        let decimator = Decimator::new(4).expect("a decimator");
        let out = columns
            .decimated(0, &[&ramp], 10, &decimator)
            .expect("decimated");
        let expected = decimator
            .apply_columns(&[
                trim(&ramp, 10, 10),
                trim(&ramp, 10, 10),
                &[0.0; 180],
                &[0.0; 180],
            ])
            .expect("decimated");
        assert_eq!(out, expected);
        assert_eq!(out[2].len(), 45);
    }
}

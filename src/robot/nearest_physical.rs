//! The physical robot nearest an estimate: the standard parameters of links that a real
//! body can have (each link's pseudo-inertia positive semidefinite: mass ≥ 0, inertia about
//! the centre of mass with its triangle inequalities) and of joint terms of the sign they
//! must have (armature, friction ≥ 0), whose base parameters are nearest the estimate in
//! the metric of its own covariance C: min (Kφ − β̂)ᵀ C⁻¹ (Kφ − β̂).
//!
//! Why: the base parameters are combinations of the standard ones, so a base estimate is
//! physical when some physical standard set leads it; whether one does cannot be read off
//! the base values. The distance answers it in σ: 0 when a physical robot gives the
//! estimate itself; [`PhysicalDistance::p_value`] bounds the chance that noise takes a
//! physical robot's estimate as far. For LS with white-residual σ the same minimum is the constrained least squares
//! (its cost is the weighted residual's increase over LS's, over σ²).
//!
//! How: the set is convex (J is linear in φ) and so is the cost, a semidefinite program.
//! Clarabel, the conic solver made for it, needs BLAS and LAPACK for its semidefinite cone
//! in Rust (a system library the quick start would have to install), and the
//! log-Cholesky parametrisation (Rucker & Wensing 2022) searched by Levenberg–Marquardt
//! crawled here (400 iterations short of the minimum on the planar arm), so this is the
//! textbook barrier method (Boyd & Vandenberghe, ch. 11): Newton's method on the cost plus
//! a weight times each link's log-det divergence from its URDF body, the weight cut tenfold
//! a stage. The divergence is the barrier that keeps every iterate physical and, once the
//! weight is small, only the tie-break in the directions the data do not see: there the
//! result stays near the URDF, where the bare infimum can need a first link of 10⁵ kg.
//! Clarabel on the same problems (`tests/reference/nearest_physical.py`) finds the infimum;
//! idim's distance is at or above it, within 0.6 % (docs/validation.md).

use nalgebra::{DMatrix, DVector, Matrix4};

use super::base_parameters::BaseParameters;
use super::identify::RobotEstimate;
use super::model::RobotModel;
use super::pseudo_inertia::{
    floored_pseudo_inertia, pseudo_inertia, standard_of_pseudo_inertia, unit_pseudo_inertias,
};
use crate::model::SignConstraint;

/// How a joint's parameters are searched.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBlock {
    /// The first of the body's ten standard parameters.
    pub body: usize,
    /// The joint's terms: (standard parameter index, sign constraint).
    pub terms: Vec<(usize, SignConstraint)>,
}

/// The search's problem in matrices: residual M φ − c with M = C^{-½} K, c = C^{-½} β̂.
#[derive(Debug, Clone)]
pub struct WhitenedProblem {
    pub m: DMatrix<f64>,
    pub c: DVector<f64>,
}

/// The nearest physical robot and how far it is.
#[derive(Debug, Clone, PartialEq)]
pub struct NearestPhysical {
    /// Its standard parameters, in the model's order (its base parameters are
    /// [`BaseParameters::values`] of them).
    pub standard: Vec<f64>,
    /// √((Kφ − β̂)ᵀ C⁻¹ (Kφ − β̂)): the estimate's distance to it in its σ.
    pub sigmas: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// The joints' blocks of `model`'s standard parameters, in its order.
pub fn joint_blocks(model: &RobotModel) -> Vec<JointBlock> {
    model
        .parameter_offsets()
        .iter()
        .take(model.chain.dof())
        .enumerate()
        .map(|(j, &body)| JointBlock {
            body,
            terms: model
                .joint_columns(j)
                .iter()
                .enumerate()
                .map(|(k, c)| (body + 10 + k, c.sign))
                .collect(),
        })
        .collect()
}

/// The base map K (base × standard) of `base`.
pub fn base_map(base: &BaseParameters) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(base.rank(), base.standard_names.len());
    for (row, p) in base.parameters.iter().enumerate() {
        for &(i, c) in &p.terms {
            k[(row, i)] = c;
        }
    }
    k
}

/// The whitened problem of the estimate `beta` with covariance `covariance` under the base
/// map `k` (a covariance that is not positive definite is floored on its eigenvalues).
pub fn whitened(k: &DMatrix<f64>, beta: &[f64], covariance: &DMatrix<f64>) -> WhitenedProblem {
    let beta = DVector::from_column_slice(beta);
    match covariance.clone().cholesky() {
        Some(chol) => {
            let l = chol.l();
            let diagonal = "a Cholesky factor has a positive diagonal";
            WhitenedProblem {
                m: l.solve_lower_triangular(k).expect(diagonal),
                c: l.solve_lower_triangular(&beta).expect(diagonal),
            }
        }
        None => {
            let eigen = covariance.clone().symmetric_eigen();
            let largest = eigen.eigenvalues.max().max(f64::MIN_POSITIVE);
            let inverse_root = eigen
                .eigenvalues
                .map(|v| 1.0 / v.max(1e-12 * largest).sqrt());
            let w = DMatrix::from_diagonal(&inverse_root) * eigen.eigenvectors.transpose();
            WhitenedProblem {
                m: &w * k,
                c: &w * beta,
            }
        }
    }
}

/// The standard parameters of the URDF's bodies (`prior`) with the base values `beta` put
/// on each base parameter's leading one: a start that leads the estimate exactly.
pub fn start_on_estimate(base: &BaseParameters, prior: &[f64], beta: &[f64]) -> Vec<f64> {
    let mut start = prior.to_vec();
    for (p, (&target, now)) in base
        .parameters
        .iter()
        .zip(beta.iter().zip(base.values(prior)))
    {
        start[p.leading] += target - now;
    }
    start
}

/// The path's last stage: the divergence's weight times the barrier's parameter (4 a body,
/// 1 a term) at most this share of the cost, max(1, distance²). At the centre of a stage
/// the cost is within weight × parameter of the physical set's lowest (Boyd &
/// Vandenberghe, §11.2.2), so the distance is within 10⁻⁴ of it relative (or of 1 σ²);
/// a lower weight would let the directions the data do not see run to the infinite masses
/// the infimum can need (a conic solver on the planar arm's pushed estimate went to a
/// 4·10⁵ kg first link for the last 0.002 σ).
const PATH_PRECISION: f64 = 1e-4;

/// A stage ends when Newton's decrement (the cost it still expects to gain) is below this
/// share of the cost (a few hundred times a double's rounding of it).
const DECREMENT: f64 = 1e-13;

/// Newton iterations a stage may take.
const STAGE_ITERATIONS: usize = 200;

/// The nearest physical robot to the whitened estimate `problem`, searched from `start`
/// with the URDF's standard parameters `prior` as the tie-break in the directions the data
/// do not see; each joint's block is constrained as `blocks` say, but for the joint `free`,
/// when given (how much of the distance is its).
pub fn nearest_physical(
    problem: &WhitenedProblem,
    blocks: &[JointBlock],
    (start, prior): (&[f64], &[f64]),
    free: Option<usize>,
) -> NearestPhysical {
    let barrier = Barrier::new(blocks, prior, start, free);
    let mut phi = barrier.strictly_physical(start);
    let mut iterations = 0;
    let mut converged = true;
    let cost =
        |phi: &[f64]| (&problem.m * DVector::from_column_slice(phi) - &problem.c).norm_squared();
    let mut weight = cost(&phi).max(1.0);
    loop {
        let stage = newton_stage(problem, &barrier, weight, phi);
        phi = stage.0;
        iterations += stage.1;
        converged &= stage.2;
        if weight * barrier.parameter() <= PATH_PRECISION * cost(&phi).max(1.0) {
            break;
        }
        weight /= 10.0;
    }
    let r = &problem.m * DVector::from_column_slice(&phi) - &problem.c;
    NearestPhysical {
        sigmas: r.norm(),
        iterations,
        converged,
        standard: phi,
    }
}

/// Newton's method on ‖Mφ − c‖² + weight · D(φ) from `phi`, with a backtracking line search
/// that stays inside the physical set: the point, the iterations, whether it converged.
fn newton_stage(
    problem: &WhitenedProblem,
    barrier: &Barrier,
    weight: f64,
    mut phi: Vec<f64>,
) -> (Vec<f64>, usize, bool) {
    let objective = |phi: &[f64]| -> Option<f64> {
        let r = &problem.m * DVector::from_column_slice(phi) - &problem.c;
        Some(r.norm_squared() + weight * barrier.divergence(phi)?)
    };
    let Some(mut value) = objective(&phi) else {
        // Only a start of numbers that are not finite is outside: nothing to search.
        return (phi, 0, false);
    };
    for iteration in 1..=STAGE_ITERATIONS {
        let Some((step, decrement)) = newton_step(problem, barrier, weight, &phi) else {
            return (phi, iteration, false);
        };
        if decrement / 2.0 <= DECREMENT * (1.0 + value) {
            return (phi, iteration, true);
        }
        let Some((next, next_value)) = backtrack(&phi, &step, value, decrement, &objective) else {
            return (phi, iteration, true);
        };
        (phi, value) = (next, next_value);
    }
    (phi, STAGE_ITERATIONS, false)
}

/// The Newton step at `phi` and the decrease it promises, −gᵀstep. The Hessian is
/// 2MᵀM + w SᵀS and the gradient 2Mᵀr + w Sᵀe (S, e the divergence's square root,
/// [`Barrier::square_root`]), so the step is the least squares min ‖A·step + b‖ of the
/// stacked A = [√2 M; √w S], b = [√2 r; √w e], solved by QR: forming the Hessian would
/// square a condition number that a body near the boundary already makes large.
fn newton_step(
    problem: &WhitenedProblem,
    barrier: &Barrier,
    weight: f64,
    phi: &[f64],
) -> Option<(DVector<f64>, f64)> {
    let r = &problem.m * DVector::from_column_slice(phi) - &problem.c;
    let (s, e) = barrier.square_root(phi);
    let (rows, n) = (problem.m.nrows(), phi.len());
    let mut a = DMatrix::zeros(rows + s.nrows(), n);
    let mut b = DVector::zeros(rows + s.nrows());
    let (data, prior) = (std::f64::consts::SQRT_2, weight.sqrt());
    a.rows_mut(0, rows).copy_from(&(&problem.m * data));
    a.rows_mut(rows, s.nrows()).copy_from(&(&s * prior));
    b.rows_mut(0, rows).copy_from(&(&r * data));
    b.rows_mut(rows, s.nrows()).copy_from(&(&e * prior));
    let gradient = a.tr_mul(&b);
    let qr = a.qr();
    let step = -qr.r().solve_upper_triangular(&qr.q().tr_mul(&b))?;
    let decrement = -gradient.dot(&step);
    (decrement.is_finite() && step.iter().all(|v| v.is_finite())).then_some((step, decrement))
}

/// The longest step t·`step` (t = 1, ½, ¼, …) that stays physical and lowers the objective
/// by Armijo's share of the decrease it promises; None when none does (the start is the
/// minimum to the precision of doubles).
fn backtrack(
    phi: &[f64],
    step: &DVector<f64>,
    value: f64,
    decrement: f64,
    objective: &impl Fn(&[f64]) -> Option<f64>,
) -> Option<(Vec<f64>, f64)> {
    let mut t = 1.0;
    for _ in 0..60 {
        let trial: Vec<f64> = phi
            .iter()
            .zip(step.iter())
            .map(|(p, d)| p + t * d)
            .collect();
        if let Some(trial_value) = objective(&trial)
            && trial_value <= value - 0.25 * t * decrement
        {
            return Some((trial, trial_value));
        }
        t *= 0.5;
    }
    None
}

/// D(φ): each constrained link's log-det divergence from its URDF body, tr(P⁻¹J) − log
/// det(P⁻¹J) − 4, each constrained term's tr − log of its own, and a square for the free
/// parameters: the barrier that keeps the search physical and the tie-break in the
/// directions the data do not see (Lee, Wensing & Park, "Geometric robot dynamic
/// identification", IEEE T-RO 2020).
struct Barrier {
    /// (first standard index, P⁻¹) of each constrained body.
    bodies: Vec<(usize, Matrix4<f64>)>,
    /// (standard index, prior value) of each constrained term.
    terms: Vec<(usize, f64)>,
    /// (standard index, start value) of each free parameter.
    free: Vec<(usize, f64)>,
    units: [Matrix4<f64>; 10],
    /// A start body's eigenvalues are at least this.
    floor: f64,
}

impl Barrier {
    fn new(blocks: &[JointBlock], prior: &[f64], start: &[f64], free: Option<usize>) -> Self {
        let largest = blocks
            .iter()
            .map(|b| {
                pseudo_inertia(&body_of(prior, b.body))
                    .symmetric_eigen()
                    .eigenvalues
                    .amax()
            })
            .fold(0.0_f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let floor = 1e-6 * largest;
        let mut barrier = Barrier {
            bodies: Vec::new(),
            terms: Vec::new(),
            free: Vec::new(),
            units: unit_pseudo_inertias(),
            floor,
        };
        for (j, block) in blocks.iter().enumerate() {
            if free == Some(j) {
                barrier
                    .free
                    .extend((block.body..block.body + 10).map(|i| (i, start[i])));
                barrier
                    .free
                    .extend(block.terms.iter().map(|&(i, _)| (i, start[i])));
                continue;
            }
            let p = floored_pseudo_inertia(&pseudo_inertia(&body_of(prior, block.body)), floor);
            let inverse = p
                .try_inverse()
                .expect("a floored pseudo-inertia is invertible");
            barrier.bodies.push((block.body, inverse));
            for &(i, sign) in &block.terms {
                match sign {
                    SignConstraint::Free => barrier.free.push((i, start[i])),
                    _ => barrier.terms.push((i, start[i].abs().max(TERM_FLOOR))),
                }
            }
        }
        barrier
    }

    /// The barrier's parameter: 4 for each body (its pseudo-inertia's order), 1 a term.
    fn parameter(&self) -> f64 {
        (4 * self.bodies.len() + self.terms.len()) as f64
    }

    /// `phi` with each constrained body floored and each constrained term put above zero.
    fn strictly_physical(&self, phi: &[f64]) -> Vec<f64> {
        let mut out = phi.to_vec();
        for &(first, _) in &self.bodies {
            let j = floored_pseudo_inertia(&pseudo_inertia(&body_of(phi, first)), self.floor);
            out[first..first + 10].copy_from_slice(&standard_of_pseudo_inertia(&j));
        }
        for &(i, prior) in &self.terms {
            out[i] = phi[i].max(1e-3 * prior);
        }
        out
    }

    /// D(φ), or None outside the physical set.
    fn divergence(&self, phi: &[f64]) -> Option<f64> {
        let mut d = 0.0;
        for (first, p_inverse) in &self.bodies {
            let j = pseudo_inertia(&body_of(phi, *first));
            let chol = j.cholesky()?;
            let log_det = 2.0 * chol.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
            d += (p_inverse * j).trace() - log_det - p_inverse.determinant().ln();
        }
        for &(i, prior) in &self.terms {
            if phi[i] <= 0.0 {
                return None;
            }
            d += phi[i] / prior - (phi[i] / prior).ln();
        }
        for &(i, start) in &self.free {
            d += (phi[i] - start).powi(2);
        }
        Some(d)
    }

    /// S and e with ∇²D = SᵀS and ∇D = Sᵀe at a physical `phi`. A body's block is
    /// ⟨Sₐ, S_b⟩ = tr(J⁻¹AₐJ⁻¹A_b) with Sₐ = L⁻¹AₐL⁻ᵀ (J = LLᵀ, Aₐ = ∂J/∂φₐ) and
    /// e = LᵀP⁻¹L − 𝟙, sixteen rows (its entries); a term's is 1/φ and φ/p − 1; a free
    /// parameter's √2 and √2·(φ − start).
    fn square_root(&self, phi: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let rows = 16 * self.bodies.len() + self.terms.len() + self.free.len();
        let (mut s, mut e) = (DMatrix::zeros(rows, phi.len()), DVector::zeros(rows));
        let mut at = 0;
        for (first, p_inverse) in &self.bodies {
            let j = pseudo_inertia(&body_of(phi, *first));
            let l = j
                .cholesky()
                .expect("a physical point's bodies are positive definite")
                .l();
            let l_inverse = l.try_inverse().expect("a Cholesky factor is invertible");
            for (a, unit) in self.units.iter().enumerate() {
                let sa = l_inverse * unit * l_inverse.transpose();
                for (k, v) in sa.iter().enumerate() {
                    s[(at + k, first + a)] = *v;
                }
            }
            let ea = l.transpose() * p_inverse * l - Matrix4::identity();
            for (k, v) in ea.iter().enumerate() {
                e[at + k] = *v;
            }
            at += 16;
        }
        for &(i, prior) in &self.terms {
            s[(at, i)] = 1.0 / phi[i];
            e[at] = phi[i] / prior - 1.0;
            at += 1;
        }
        for &(i, start) in &self.free {
            s[(at, i)] = std::f64::consts::SQRT_2;
            e[at] = std::f64::consts::SQRT_2 * (phi[i] - start);
            at += 1;
        }
        (s, e)
    }
}

/// A constrained term's prior when its start is zero (the URDF gives no friction).
const TERM_FLOOR: f64 = 1e-6;

fn body_of(p: &[f64], first: usize) -> [f64; 10] {
    p[first..first + 10]
        .try_into()
        .expect("a body has ten parameters")
}

/// How far an estimate is from every physical robot, and which joints' links and terms
/// hold the distance.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalDistance {
    pub nearest: NearestPhysical,
    /// The constraints' dimensions: 4 for a link (its pseudo-inertia's order), 1 for each
    /// armature or friction; in all, and per joint.
    pub dimensions: usize,
    pub joint_dimensions: Vec<usize>,
    /// When the distance is above [`super::verdict::AGREEMENT_SIGMAS`]: per joint, the
    /// distance with that joint's link and terms left unconstrained.
    pub without_joint: Vec<f64>,
}

/// What the search for an estimate works on: the whitened estimate, the joints' blocks and
/// the URDF's standard parameters (the tie-break).
struct EstimateSearch {
    problem: WhitenedProblem,
    blocks: Vec<JointBlock>,
    prior: Vec<f64>,
}

impl EstimateSearch {
    /// The search for `estimate` of `model`'s base parameters `base`; None when the
    /// estimate or its covariance holds a number that is not finite.
    fn of(model: &RobotModel, base: &BaseParameters, estimate: &RobotEstimate) -> Option<Self> {
        let covariance = DMatrix::from_row_iterator(
            estimate.covariance_matrix.len(),
            estimate.covariance_matrix.len(),
            estimate.covariance_matrix.iter().flatten().copied(),
        );
        let finite = estimate
            .theta
            .iter()
            .chain(covariance.iter())
            .all(|v| v.is_finite());
        finite.then(|| EstimateSearch {
            problem: whitened(&base_map(base), &estimate.theta, &covariance),
            blocks: joint_blocks(model),
            prior: model.urdf_parameters(),
        })
    }

    /// The nearest physical robot, from the URDF's bodies moved onto the estimate's base
    /// values `theta`.
    fn nearest(&self, base: &BaseParameters, theta: &[f64]) -> NearestPhysical {
        let start = start_on_estimate(base, &self.prior, theta);
        nearest_physical(&self.problem, &self.blocks, (&start, &self.prior), None)
    }

    /// The distance from `nearest` with joint `j`'s link and terms unconstrained.
    fn without_joint(&self, nearest: &NearestPhysical, j: usize) -> f64 {
        let from = (&nearest.standard[..], &self.prior[..]);
        nearest_physical(&self.problem, &self.blocks, from, Some(j)).sigmas
    }
}

/// The physical robot nearest `estimate` of `model`'s base parameters `base`, from the
/// URDF's bodies (None when the estimate holds a number that is not finite): the search
/// alone, for a start (the joints' shares of [`physical_distance`] not asked).
pub fn nearest_physical_robot(
    model: &RobotModel,
    base: &BaseParameters,
    estimate: &RobotEstimate,
) -> Option<NearestPhysical> {
    Some(EstimateSearch::of(model, base, estimate)?.nearest(base, &estimate.theta))
}

/// The base values a closed-loop simulation of `estimate` runs at: its own, or, when its
/// inertia matrix is not positive definite along its record (no physical robot's: a loop
/// at it can diverge), those of the physical robot nearest it, with that robot's distance
/// in σ. IV's, AIV's and DIDIM's iterations start there, and `validate` simulates there.
pub fn simulation_values(
    model: &RobotModel,
    base: &BaseParameters,
    estimate: &RobotEstimate,
) -> (Vec<f64>, Option<f64>) {
    if estimate.non_physical_postures.is_empty() {
        return (estimate.theta.clone(), None);
    }
    match nearest_physical_robot(model, base, estimate) {
        Some(n) => (base.values(&n.standard), Some(n.sigmas)),
        None => (estimate.theta.clone(), None),
    }
}

/// The physical robot nearest `estimate` of `model`'s base parameters `base`, from the
/// URDF's bodies, and when it is over 3 σ away, the distance left with each joint free.
pub fn physical_distance(
    model: &RobotModel,
    base: &BaseParameters,
    estimate: &RobotEstimate,
) -> PhysicalDistance {
    let Some(search) = EstimateSearch::of(model, base, estimate) else {
        return PhysicalDistance {
            nearest: NearestPhysical {
                standard: Vec::new(),
                sigmas: f64::NAN,
                iterations: 0,
                converged: false,
            },
            dimensions: 0,
            joint_dimensions: Vec::new(),
            without_joint: Vec::new(),
        };
    };
    let nearest = search.nearest(base, &estimate.theta);
    let without_joint = if nearest.sigmas > super::verdict::AGREEMENT_SIGMAS {
        (0..search.blocks.len())
            .map(|j| search.without_joint(&nearest, j))
            .collect()
    } else {
        Vec::new()
    };
    let joint_dimensions: Vec<usize> = search.blocks.iter().map(block_dimensions).collect();
    PhysicalDistance {
        nearest,
        dimensions: joint_dimensions.iter().sum(),
        joint_dimensions,
        without_joint,
    }
}

/// A joint's constraint dimensions: its link's 4, and one for each constrained term.
fn block_dimensions(block: &JointBlock) -> usize {
    4 + block
        .terms
        .iter()
        .filter(|(_, sign)| *sign != SignConstraint::Free)
        .count()
}

impl PhysicalDistance {
    /// At most the chance that an estimate of a physical robot is this far from every
    /// physical one: the tail of χ² with as many degrees of freedom as the constraints
    /// have dimensions. The squared distance of an estimate to a convex set that holds
    /// the truth is at most a χ² of that many (the chi-bar-squared bound; Shapiro 1988):
    /// a conservative p, so that a robot whose wrists lie near the boundary (small inertias,
    /// no friction) is not called impossible for noise (idim's independent UR5 records
    /// gave distances of 0.8–4.1 σ on a physical truth).
    pub fn p_value(&self) -> f64 {
        crate::diagnostics::chi_squared_sf(self.nearest.sigmas.powi(2), self.dimensions as f64)
    }

    /// The same bound on the part of the squared distance that joint `j`'s link and terms
    /// hold, d² − d²(without joint j's constraints), over its own dimensions; None when the
    /// distance was too small for the joints to be searched.
    pub fn joint_p_value(&self, j: usize) -> Option<f64> {
        let without = self.without_joint.get(j)?;
        let held = (self.nearest.sigmas.powi(2) - without.powi(2)).max(0.0);
        Some(crate::diagnostics::chi_squared_sf(
            held,
            self.joint_dimensions[j] as f64,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One body and one friction term, at a physical point away from the prior.
    fn barrier() -> (Barrier, Vec<f64>) {
        let blocks = vec![JointBlock {
            body: 0,
            terms: vec![
                (10, SignConstraint::NonNegative),
                (11, SignConstraint::Free),
            ],
        }];
        let body = crate::robot::BodyInertia::from_com(
            2.0,
            nalgebra::Vector3::new(0.1, -0.05, 0.2),
            nalgebra::Matrix3::new(0.03, 0.001, 0.0, 0.001, 0.025, 0.002, 0.0, 0.002, 0.02),
        )
        .dynamic_parameters();
        let mut prior = body.to_vec();
        prior.extend([0.5, 0.0]);
        let mut phi: Vec<f64> = body.iter().map(|p| p * 1.3).collect();
        phi.extend([0.8, 0.3]);
        (Barrier::new(&blocks, &prior, &prior, None), phi)
    }

    /// ∇D = Sᵀe, the square root's promise, against central differences of D.
    #[test]
    fn the_square_root_gives_the_divergence_s_gradient() {
        let (barrier, phi) = barrier();
        let (s, e) = barrier.square_root(&phi);
        let gradient = s.tr_mul(&e);
        for k in 0..phi.len() {
            let h = 1e-6 * phi[k].abs().max(1e-3);
            let (mut plus, mut minus) = (phi.clone(), phi.clone());
            plus[k] += h;
            minus[k] -= h;
            let numeric = (barrier.divergence(&plus).unwrap()
                - barrier.divergence(&minus).unwrap())
                / (2.0 * h);
            let tolerance = 1e-5 * numeric.abs().max(1.0);
            assert!(
                (numeric - gradient[k]).abs() < tolerance,
                "φ{k}: {numeric} against {}",
                gradient[k]
            );
        }
    }

    /// A body outside the physical set has no divergence: the line search stays inside.
    #[test]
    fn outside_the_physical_set_there_is_no_divergence() {
        let (barrier, mut phi) = barrier();
        phi[0] = -1.0;
        assert!(barrier.divergence(&phi).is_none());
        let (barrier, mut phi) = self::barrier();
        phi[10] = -0.1;
        assert!(barrier.divergence(&phi).is_none());
    }
}

//! Base parameters: the combinations of the standard parameters that the joint efforts
//! determine, by the numerical QR method (Gautier 1990).
//!
//! Many standard parameters do not act on the efforts (the first link's mass on a base
//! that does not move) or act only in fixed combinations (a link's mass and the inertia of
//! the link before it). The regressor stacked at random states shows which: its QR
//! decomposition with column pivoting, W P = Q R, has as many diagonal entries of R above a
//! tolerance as the efforts have independent parameters (the rank r). The first r pivoted
//! columns are the base columns; every other column is a combination of them,
//! W₂ = W₁ R₁⁻¹ R₂, so W χ = W₁ (χ₁ + R₁⁻¹ R₂ χ₂): each base parameter is one standard
//! parameter plus a linear combination of the dropped ones.
//!
//! The tolerance is relative, √ε·|R₁₁| (1.5e-8 of the largest). numpy's `matrix_rank`
//! default, max(rows, columns)·ε·|R₁₁| (8e-14 of it at 360 rows), is fooled by a
//! URDF's rounded numbers: the TX40's writes π/2 as `1.57079632679`, and the column that
//! exact π/2 makes a combination of others is then independent by 1.1e-12 of the largest, a
//! 53rd base parameter (`IaR.joint_2`, of value 5e-7) that no record can determine. On the
//! robots here every structural |Rᵢᵢ| is above 1e-2 of the largest and every dependent one
//! below 1e-11: √ε, the usual rank threshold for numbers that carry about half a double's
//! digits, lies in that gap with room on both sides. The test suite compares the rank with
//! scipy's QR on pinocchio's regressor.

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};
use serde::Serialize;

use super::chain::Chain;
use super::dynamics::regressor;

/// The random states the commands find a robot's base parameters at, and their seed.
pub const BASE_STATES: usize = 60;
pub const BASE_SEED: u64 = 1;

/// The rank tolerance on |Rᵢᵢ|, relative to |R₁₁| (the module's documentation says why).
pub const RANK_TOLERANCE: f64 = 1.4901161193847656e-8; // √ε

/// Coefficients smaller than this (in the standard parameters' units) are rounding, not
/// structure, and are left out of a definition.
const COEFFICIENT_FLOOR: f64 = 1e-11;

/// A joint state (q, q̇, q̈) at which the regressor is evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

/// One base parameter: a standard parameter and the dropped ones regrouped onto it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaseParameter {
    /// The leading standard parameter's name, `R` appended to the parameter when others
    /// are regrouped onto it (Khalil's notation: `IzzR.shoulder_pan_joint`).
    pub name: String,
    /// The leading standard parameter's index.
    #[serde(skip)]
    pub leading: usize,
    /// (standard parameter index, coefficient), the leading one first with coefficient 1.
    #[serde(skip)]
    pub terms: Vec<(usize, f64)>,
}

/// The name of the joint a base parameter belongs to: its name is its leading standard
/// parameter's, `<param>.<joint>` (R appended to the parameter when others regroup onto
/// it), and the parameter itself has no dot.
pub fn joint_of_name(name: &str) -> &str {
    name.split_once('.').map_or(name, |(_, joint)| joint)
}

/// The base parameters of a regressor, and how they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    pub standard_names: Vec<String>,
    pub parameters: Vec<BaseParameter>,
    /// The tolerance on |Rᵢᵢ| that decided the rank.
    pub tolerance: f64,
    /// The gap the tolerance lies in, relative to |R₁₁|: the smallest |Rᵢᵢ| kept, and the
    /// largest left out (0 when every column is a base column).
    pub smallest_kept: f64,
    pub largest_left_out: f64,
    /// The rows and states of the stacked regressor.
    pub rows: usize,
    /// The standard parameters asked to lead a base parameter that cannot (they do not act
    /// on the efforts, or only in a combination with others asked before them).
    pub not_leading: Vec<String>,
}

impl BaseParameters {
    /// The base parameters of the columns of `stacked` (any regressor, rows from many
    /// states), whose standard parameters are named `names`.
    pub fn of_regressor(stacked: &DMatrix<f64>, names: Vec<String>) -> Self {
        assert_eq!(stacked.ncols(), names.len(), "a name per column");
        let qr = stacked.clone().col_piv_qr();
        let r = qr.r();
        let order = pivot_order(&qr, stacked.ncols());
        let tolerance = RANK_TOLERANCE * r[(0, 0)].abs();
        let rank = (0..r.nrows().min(r.ncols()))
            .take_while(|&i| r[(i, i)].abs() > tolerance)
            .count();
        let relative = |i: usize| r[(i, i)].abs() / r[(0, 0)].abs();
        let smallest_kept = if rank > 0 { relative(rank - 1) } else { 0.0 };
        let largest_left_out = (rank..r.nrows().min(r.ncols()))
            .map(relative)
            .fold(0.0, f64::max);
        let regrouping = regrouping_coefficients(&r, rank);
        let mut parameters: Vec<BaseParameter> = (0..rank)
            .map(|k| {
                let mut terms = vec![(order[k], 1.0)];
                for (j, &dropped) in order[rank..].iter().enumerate() {
                    let c = regrouping[(k, j)];
                    if c.abs() > COEFFICIENT_FLOOR {
                        terms.push((dropped, c));
                    }
                }
                BaseParameter {
                    name: base_name(&names[order[k]], terms.len() > 1),
                    leading: order[k],
                    terms,
                }
            })
            .collect();
        parameters.sort_by_key(|p| p.leading);
        BaseParameters {
            standard_names: names,
            parameters,
            tolerance,
            smallest_kept,
            largest_left_out,
            rows: stacked.nrows(),
            not_leading: Vec::new(),
        }
    }

    /// [`BaseParameters::of_regressor`] with the standard parameters `preferred` leading
    /// base parameters where they can (a paper's representatives, so that the table lines
    /// up with it): each in turn leads when its column is independent of those before it
    /// (its part outside their span above the rank tolerance, the criterion the pivoted
    /// decomposition applies to |Rᵢᵢ|); the pivoted decomposition of the other columns'
    /// parts outside the preferred ones' span picks the rest. The rank is the same; every
    /// dropped column is regrouped on the leading ones by least squares. Those that cannot
    /// lead are listed in `not_leading`.
    pub fn of_regressor_preferring(
        stacked: &DMatrix<f64>,
        names: Vec<String>,
        preferred: &[usize],
    ) -> Self {
        let plain = Self::of_regressor(stacked, names);
        if preferred.is_empty() {
            return plain;
        }
        let (leading, not_leading) =
            preferred_leading(stacked, preferred, plain.rank(), plain.tolerance);
        let dropped: Vec<usize> = (0..stacked.ncols())
            .filter(|c| !leading.contains(c))
            .collect();
        let coefficients = stacked
            .select_columns(&leading)
            .svd(true, true)
            .solve(&stacked.select_columns(&dropped), f64::EPSILON)
            .expect("an SVD with both factors solves");
        let mut parameters: Vec<BaseParameter> = leading
            .iter()
            .enumerate()
            .map(|(k, &lead)| {
                let mut terms = vec![(lead, 1.0)];
                for (j, &d) in dropped.iter().enumerate() {
                    let c = coefficients[(k, j)];
                    if c.abs() > COEFFICIENT_FLOOR {
                        terms.push((d, c));
                    }
                }
                BaseParameter {
                    name: base_name(&plain.standard_names[lead], terms.len() > 1),
                    leading: lead,
                    terms,
                }
            })
            .collect();
        parameters.sort_by_key(|p| p.leading);
        BaseParameters {
            not_leading: not_leading
                .iter()
                .map(|&i| plain.standard_names[i].clone())
                .collect(),
            parameters,
            ..plain
        }
    }

    /// The base parameters of a chain's rigid-body regressor, from `states` seeded random
    /// states inside its joint limits.
    pub fn of_chain(chain: &Chain, states: usize, seed: u64) -> Self {
        let stacked = stacked_regressor(chain, &random_states(chain, states, seed));
        Self::of_regressor(&stacked, chain.standard_names())
    }

    /// The base parameters of a robot model (the links' and the joints' terms), from
    /// `states` seeded random states.
    pub fn of_model(model: &super::RobotModel, states: usize, seed: u64) -> Self {
        let states = random_states(&model.chain, states, seed);
        let n = model.chain.dof();
        let p = model.parameter_count();
        let mut stacked = DMatrix::zeros(n * states.len(), p);
        for (k, s) in states.iter().enumerate() {
            stacked
                .view_mut((k * n, 0), (n, p))
                .copy_from(&model.regressor(&s.q, &s.qd, &s.qdd));
        }
        Self::of_regressor_preferring(&stacked, model.parameter_names(), &model.preferred_leading)
    }

    pub fn rank(&self) -> usize {
        self.parameters.len()
    }

    pub fn names(&self) -> Vec<String> {
        self.parameters.iter().map(|p| p.name.clone()).collect()
    }

    /// The base parameters' values for the standard parameters `standard`.
    pub fn values(&self, standard: &[f64]) -> Vec<f64> {
        self.parameters
            .iter()
            .map(|p| p.terms.iter().map(|&(i, c)| c * standard[i]).sum())
            .collect()
    }

    /// The columns of `full` (a regressor in the standard parameters) that the base
    /// parameters multiply.
    pub fn base_regressor(&self, full: &DMatrix<f64>) -> DMatrix<f64> {
        let leading: Vec<usize> = self.parameters.iter().map(|p| p.leading).collect();
        full.select_columns(&leading)
    }

    /// A base parameter's definition, `Izz.j1 + 0.425·m.j2 + …`.
    pub fn definition_text(&self, parameter: &BaseParameter) -> String {
        let mut text = String::new();
        for (k, &(index, c)) in parameter.terms.iter().enumerate() {
            let name = &self.standard_names[index];
            text.push_str(&match (k, c) {
                (0, _) => name.clone(),
                (_, c) if c < 0.0 => format!(" − {}·{name}", fmt_coefficient(-c)),
                (_, c) => format!(" + {}·{name}", fmt_coefficient(c)),
            });
        }
        text
    }
}

fn fmt_coefficient(c: f64) -> String {
    if (c - 1.0).abs() < 1e-12 {
        "1".to_string()
    } else {
        format!("{c:.6}")
    }
}

fn base_name(standard: &str, regrouped: bool) -> String {
    match (regrouped, standard.split_once('.')) {
        (true, Some((param, joint))) => format!("{param}R.{joint}"),
        (true, None) => format!("{standard}R"),
        (false, _) => standard.to_string(),
    }
}

/// The column order of the pivoted decomposition: position k holds the original column.
fn pivot_order(
    qr: &nalgebra::linalg::ColPivQR<f64, nalgebra::Dyn, nalgebra::Dyn>,
    columns: usize,
) -> Vec<usize> {
    let mut indices = DMatrix::from_fn(1, columns, |_, j| j as f64);
    qr.p().permute_columns(&mut indices);
    indices.iter().map(|&x| x as usize).collect()
}

/// The leading columns of `stacked` with `preferred` first where they are independent,
/// `rank` in all; and the preferred ones that are not.
fn preferred_leading(
    stacked: &DMatrix<f64>,
    preferred: &[usize],
    rank: usize,
    tolerance: f64,
) -> (Vec<usize>, Vec<usize>) {
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    let outside = |basis: &[nalgebra::DVector<f64>], column: nalgebra::DVector<f64>| {
        // Gram–Schmidt twice: once is not orthogonal enough in floating point.
        (0..2).fold(column, |v, _| {
            basis.iter().fold(v, |v, b| {
                let along = b.dot(&v);
                v - b * along
            })
        })
    };
    let (mut leading, mut not_leading) = (Vec::new(), Vec::new());
    for &p in preferred {
        let part = outside(&basis, stacked.column(p).into_owned());
        let norm = part.norm();
        if norm > tolerance && leading.len() < rank {
            basis.push(part / norm);
            leading.push(p);
        } else {
            not_leading.push(p);
        }
    }
    let others: Vec<usize> = (0..stacked.ncols())
        .filter(|c| !leading.contains(c))
        .collect();
    let mut parts = stacked.select_columns(&others);
    for mut column in parts.column_iter_mut() {
        let part = outside(&basis, column.clone_owned());
        column.copy_from(&part);
    }
    let order = pivot_order(&parts.clone().col_piv_qr(), others.len());
    leading.extend(order.iter().take(rank - leading.len()).map(|&k| others[k]));
    (leading, not_leading)
}

/// R₁⁻¹ R₂: how each dropped column is made of the base columns.
fn regrouping_coefficients(r: &DMatrix<f64>, rank: usize) -> DMatrix<f64> {
    let columns = r.ncols();
    let r1 = r.view((0, 0), (rank, rank)).into_owned();
    let r2 = r.view((0, rank), (rank, columns - rank)).into_owned();
    r1.solve_upper_triangular(&r2)
        .expect("the first rank diagonal entries are above the tolerance")
}

/// `count` states with q uniform inside the joint limits (within ±π), q̇ in ±2 and q̈ in
/// ±5 (per second, per second squared), from the seed.
pub fn random_states(chain: &Chain, count: usize, seed: u64) -> Vec<JointState> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Uniform::new(-1.0, 1.0).expect("a valid interval");
    let mut draw = move |half: f64, centre: f64| centre + half * unit.sample(&mut rng);
    (0..count)
        .map(|_| {
            let q = chain
                .joints
                .iter()
                .map(|j| {
                    let (lo, hi) = j.sampling_range();
                    draw((hi - lo) / 2.0, (hi + lo) / 2.0)
                })
                .collect();
            let qd = (0..chain.dof()).map(|_| draw(2.0, 0.0)).collect();
            let qdd = (0..chain.dof()).map(|_| draw(5.0, 0.0)).collect();
            JointState { q, qd, qdd }
        })
        .collect()
}

/// The chain's regressor at each state, one block of n rows per state.
pub fn stacked_regressor(chain: &Chain, states: &[JointState]) -> DMatrix<f64> {
    let n = chain.dof();
    let mut stacked = DMatrix::zeros(n * states.len(), 10 * n);
    for (k, s) in states.iter().enumerate() {
        let w = regressor(chain, &s.q, &s.qd, &s.qdd);
        stacked.view_mut((k * n, 0), (n, 10 * n)).copy_from(&w);
    }
    stacked
}

//! The inverse dynamic model of one prismatic axis: parameters, regressor row and the
//! three-valued sign (docs/method.md §1, §5.1).
//!
//! `τ = φ(q̇, q̈) θ` with, for symmetric friction, `φ = [q̈, q̇, sgn q̇ (, 1)]` and
//! `θ = [M, Fv, Fc (, OF)]`; for asymmetric friction (the benchmark's
//! `Script_IDIM_LS_Asym_Fric.m`) `φ = [q̈, q̇(1+s)/2, s(1+s)/2, q̇(1−s)/2, s(1−s)/2]` and
//! `θ = [M, Fv+, Fc+, Fv−, Fc−]`. The same columns, with a smooth sign, give the friction
//! force of the simulated plant, so the instruments use "the same equations as the
//! observation matrix" [P §3.3].

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Sign as MATLAB's `sign`: +1, −1, or 0 at zero (never `f64::signum`, which gives ±1 at ±0).
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

crate::choice_enum! {
    /// Friction model of the axis.
    pub enum Friction default Symmetric {
        /// Viscous and Coulomb friction, the same in both directions (the paper's model).
        Symmetric = "symmetric",
        /// Separate viscous and Coulomb coefficients for positive and negative speed.
        Asymmetric = "asymmetric",
    }
}

crate::choice_enum! {
    /// How the Coulomb column of a regressor row is formed from its velocity.
    pub enum CoulombColumn default Sign {
        /// sgn(q̇) of the sample (the paper and the benchmark script): a reversal is placed
        /// at the nearest sample.
        Sign = "sign",
        /// The mean of sgn(q̇) over the sample's period, q̇ taken linear in it (slope q̈),
        /// so a reversal inside the period counts for the fraction of it on each side:
        /// `clip(2 q̇ / (|q̈| Ts), −1, 1)`. The period is the one the velocity stands for in
        /// the alignment in use (centred on the sample for centred derivatives, the
        /// interval [t_k, t_k+1) for zoh).
        Interval = "interval",
    }
}

/// The mean of sgn(v(t)) over a period of length `ts` centred on a sample where the velocity
/// is `v` and the acceleration `a` (v linear over the period); sgn(v) when the velocity keeps
/// its sign throughout.
pub fn interval_sign(v: f64, a: f64, ts: f64) -> f64 {
    let half_swing = a.abs() * ts / 2.0;
    if v.abs() >= half_swing {
        sgn(v)
    } else {
        v / half_swing
    }
}

/// The mean of max(v(t), 0) over the same period: the velocity of the positive direction's
/// viscous column.
fn interval_positive_part(v: f64, a: f64, ts: f64) -> f64 {
    let half_swing = a.abs() * ts / 2.0;
    if v >= half_swing {
        v
    } else if v <= -half_swing {
        0.0
    } else {
        let u = v / half_swing;
        half_swing * (1.0 + u) * (1.0 + u) / 4.0
    }
}

/// Which parameters the model has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelSpec {
    pub friction: Friction,
    /// Constant offset force `OF` (symmetric friction only).
    pub offset: bool,
}

impl ModelSpec {
    /// Validates the combination: an offset is not identifiable together with Fc+ and Fc−.
    pub fn new(friction: Friction, offset: bool) -> Result<Self> {
        if offset && friction == Friction::Asymmetric {
            return Err(Error::setting(
                "offset",
                "an offset cannot be identified together with asymmetric Coulomb friction \
                 (the columns 1, s(1+s)/2 and s(1-s)/2 are linearly dependent while moving); \
                 drop --offset or use --friction symmetric",
            ));
        }
        Ok(ModelSpec { friction, offset })
    }

    /// Number of parameters b.
    pub fn len(&self) -> usize {
        match self.friction {
            Friction::Symmetric => 3 + usize::from(self.offset),
            Friction::Asymmetric => 5,
        }
    }

    /// A model always has parameters; provided for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Parameter names, in θ order (the JSON keys).
    pub fn names(&self) -> &'static [&'static str] {
        match (self.friction, self.offset) {
            (Friction::Symmetric, false) => &["M", "Fv", "Fc"],
            (Friction::Symmetric, true) => &["M", "Fv", "Fc", "offset"],
            (Friction::Asymmetric, _) => &["M", "Fv+", "Fc+", "Fv-", "Fc-"],
        }
    }

    /// Units of each parameter, in θ order.
    pub fn units(&self) -> &'static [&'static str] {
        match (self.friction, self.offset) {
            (Friction::Symmetric, false) => &["kg", "N/(m/s)", "N"],
            (Friction::Symmetric, true) => &["kg", "N/(m/s)", "N", "N"],
            (Friction::Asymmetric, _) => &["kg", "N/(m/s)", "N", "N/(m/s)", "N"],
        }
    }

    /// Writes the regressor row φ(q̇, q̈) with sign value `s` into `row` (length `len()`).
    ///
    /// For the observation matrix `s = sgn(q̇)`; the simulator passes a smooth sign.
    pub fn regressor_row(&self, qdd: f64, qd: f64, s: f64, row: &mut [f64]) {
        row[0] = qdd;
        match self.friction {
            Friction::Symmetric => {
                row[1] = qd;
                row[2] = s;
                if self.offset {
                    row[3] = 1.0;
                }
            }
            Friction::Asymmetric => {
                let (pos, neg) = ((1.0 + s) / 2.0, (1.0 - s) / 2.0);
                row[1] = qd * pos;
                row[2] = s * pos;
                row[3] = qd * neg;
                row[4] = s * neg;
            }
        }
    }

    /// Friction (plus offset) force `Σ_{j≥1} θ_j φ_j(q̇, s)`.
    pub fn friction_force(&self, theta: &[f64], qd: f64, s: f64) -> f64 {
        match self.friction {
            Friction::Symmetric => {
                let offset = if self.offset { theta[3] } else { 0.0 };
                theta[1] * qd + theta[2] * s + offset
            }
            Friction::Asymmetric => {
                let (pos, neg) = ((1.0 + s) / 2.0, (1.0 - s) / 2.0);
                pos * (theta[1] * qd + theta[2] * s) + neg * (theta[3] * qd + theta[4] * s)
            }
        }
    }

    /// The row φ with the Coulomb columns as means over the sample's period of length `ts`
    /// ([`CoulombColumn::Interval`]): the sign column is [`interval_sign`]; the asymmetric
    /// columns are the fraction of the period on each side and the mean of each side's
    /// velocity.
    pub fn interval_regressor_row(&self, qdd: f64, qd: f64, ts: f64, row: &mut [f64]) {
        let s = interval_sign(qd, qdd, ts);
        match self.friction {
            Friction::Symmetric => self.regressor_row(qdd, qd, s, row),
            Friction::Asymmetric => {
                let positive = interval_positive_part(qd, qdd, ts);
                row[0] = qdd;
                row[1] = positive;
                row[2] = (1.0 + s) / 2.0;
                row[3] = qd - positive;
                row[4] = -(1.0 - s) / 2.0;
            }
        }
    }

    /// Regression columns φ_j over whole series of acceleration and velocity, sampled every
    /// `ts`, with the Coulomb columns formed as `column` says.
    pub fn regressor_columns(
        &self,
        qdd: &[f64],
        qd: &[f64],
        column: CoulombColumn,
        ts: f64,
    ) -> Vec<Vec<f64>> {
        let b = self.len();
        let mut cols = vec![Vec::with_capacity(qd.len()); b];
        let mut row = vec![0.0; b];
        for (&a, &v) in qdd.iter().zip(qd) {
            match column {
                CoulombColumn::Sign => self.regressor_row(a, v, sgn(v), &mut row),
                CoulombColumn::Interval => self.interval_regressor_row(a, v, ts, &mut row),
            }
            for (c, r) in cols.iter_mut().zip(&row) {
                c.push(*r);
            }
        }
        cols
    }

    /// The EMPS benchmark's published parameters for this model: `Simulation_EMPS.m`
    /// (M 95.1089, Fv 203.5034, Fc 20.3935, OF −3.1648) and `Script_IDIM_LS_Asym_Fric.m`
    /// (M 95.1540, Fv+ 166.7061, Fc+ 20.1440, Fv− 240.4236, Fc− 20.6277). The default truth
    /// of simulations.
    pub fn published_parameters(&self) -> Vec<f64> {
        match (self.friction, self.offset) {
            (Friction::Symmetric, false) => vec![95.1089, 203.5034, 20.3935],
            (Friction::Symmetric, true) => vec![95.1089, 203.5034, 20.3935, -3.1648],
            (Friction::Asymmetric, _) => vec![95.1540, 166.7061, 20.1440, 240.4236, 20.6277],
        }
    }

    /// Parameter vector from user values in θ order, checked for length and a positive mass.
    pub fn parameters(&self, values: &[f64]) -> Result<Vec<f64>> {
        if values.len() != self.len() {
            return Err(Error::setting(
                "params",
                format!(
                    "expected {} values ({}), found {}",
                    self.len(),
                    self.names().join(","),
                    values.len()
                ),
            ));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(Error::setting("params", format!("value {v} is not finite")));
        }
        if values[0] <= 0.0 {
            return Err(Error::setting(
                "params",
                format!("the mass M must be positive, found {}", values[0]),
            ));
        }
        Ok(values.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_is_zero_at_both_zeros() {
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-0.0), 0.0);
        assert_eq!(sgn(1e-300), 1.0);
        assert_eq!(sgn(-1e-300), -1.0);
    }

    #[test]
    fn asymmetric_row_splits_by_direction() {
        let m = ModelSpec::new(Friction::Asymmetric, false).unwrap();
        let mut row = [0.0; 5];
        m.regressor_row(2.0, 0.5, 1.0, &mut row);
        assert_eq!(row, [2.0, 0.5, 1.0, 0.0, 0.0]);
        m.regressor_row(2.0, -0.5, -1.0, &mut row);
        assert_eq!(row, [2.0, 0.0, 0.0, -0.5, -1.0]);
    }

    /// The interval mean of the sign on a known crossing: v(t) = a·(t − t0) over a period
    /// of 1 ms centred on 0 with the crossing at t0 = 0.2 ms: +1 for 0.3 ms, −1 for 0.7 ms.
    #[test]
    fn interval_sign_is_the_period_mean_on_a_known_crossing() {
        let (a, ts, t0) = (2.0, 1e-3, 0.2e-3);
        let v = a * (0.0 - t0);
        let expected = (0.3 - 0.7) / 1.0;
        assert!((interval_sign(v, a, ts) - expected).abs() < 1e-12);
        // Brute force over a fine grid agrees, for both slopes.
        for &(v, a) in &[(-4e-4, 2.0), (3e-4, -1.5), (1e-5, 0.1), (-2e-3, 1.0)] {
            let n = 200_000;
            let (mut sum, mut pos) = (0.0, 0.0);
            for i in 0..n {
                let t = -ts / 2.0 + ts * (i as f64 + 0.5) / n as f64;
                let vt: f64 = v + a * t;
                sum += sgn(vt);
                pos += vt.max(0.0);
            }
            let (mean, mean_pos) = (sum / n as f64, pos / n as f64);
            assert!((interval_sign(v, a, ts) - mean).abs() < 1e-4, "{v} {a}");
            assert!(
                (interval_positive_part(v, a, ts) - mean_pos).abs() < 1e-8,
                "{v} {a}"
            );
        }
        // Far from a reversal it is the sign.
        assert_eq!(interval_sign(0.1, 1.0, ts), 1.0);
        assert_eq!(interval_sign(-0.1, 1.0, ts), -1.0);
    }

    #[test]
    fn offset_with_asymmetric_friction_is_refused() {
        let err = ModelSpec::new(Friction::Asymmetric, true).unwrap_err();
        assert!(
            err.to_string().contains("not be identified")
                || err.to_string().contains("cannot be identified")
        );
    }
}

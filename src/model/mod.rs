//! The inverse dynamic model of one axis: a [`Model`] of declared [`Term`]s, the regressor
//! columns they give, and the three-valued sign (docs/method.md §1, §5.1).
//!
//! The model is data, so that one declaration (`--model "inertia + viscous + coulomb +
//! ripple(period = 2.5e-3)"`, `grammar`) reaches the regressors, the simulated plant and
//! the reports alike. The default is the paper's:
//! `τ = φ(q̇, q̈) θ` with, for symmetric friction, `φ = [q̈, q̇, sgn q̇ (, 1)]` and
//! `θ = [M, Fv, Fc (, OF)]`; for asymmetric friction (the benchmark's
//! `Script_IDIM_LS_Asym_Fric.m`) `φ = [q̈, q̇(1+s)/2, s(1+s)/2, q̇(1−s)/2, s(1−s)/2]` and
//! `θ = [M, Fv+, Fc+, Fv−, Fc−]`. The same columns, with a smooth sign, give the friction
//! force of the simulated plant, so the instruments use "the same equations as the
//! observation matrix" [P §3.3].

mod grammar;
mod term;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
pub use grammar::{TERM_NAMES, Terms, parse_terms, term_example, term_text, terms_text};
pub use term::{Column, ColumnKind, Motion, SignConstraint, Term};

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
pub(crate) fn interval_positive_part(v: f64, a: f64, ts: f64) -> f64 {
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

/// A model of the axis: its terms, and the regressor columns they give, laid out once.
///
/// Column order: the declared terms' columns in order, the inertia first wherever it is
/// declared, and the terms split by direction laid out by direction, every forward column
/// then every backward one (`viscous(directions = 2) + coulomb(directions = 2)` gives
/// Fv+ Fc+ Fv− Fc−, the order of the benchmark's `Script_IDIM_LS_Asym_Fric.m` and of
/// `--friction asymmetric` before terms were declared).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    terms: Vec<Term>,
    columns: Vec<Column>,
}

/// What the default model (`inertia + viscous + coulomb`) starts from.
pub const DEFAULT_TERMS: &[Term] = &[
    Term::Inertia,
    Term::Viscous { directions: 1 },
    Term::Coulomb { directions: 1 },
];

impl Model {
    /// The model of `terms`, checked: each term at most once, an inertia, and no offset
    /// beside Coulomb friction split by direction (the columns 1, s(1+s)/2 and s(1−s)/2 are
    /// linearly dependent while moving).
    pub fn new(terms: Vec<Term>) -> Result<Self> {
        for (i, t) in terms.iter().enumerate() {
            if terms[..i].iter().any(|u| u.name() == t.name()) {
                return Err(Error::setting(
                    "model",
                    format!("the term `{}` is given twice", t.name()),
                ));
            }
        }
        if terms.contains(&Term::Armature) {
            return Err(Error::setting(
                "model",
                "`armature` is a robot joint's term (the rotor inertia beside the links'); an \
                 axis's moving mass is its `inertia`",
            ));
        }
        if !terms.contains(&Term::Inertia) {
            return Err(Error::setting(
                "model",
                format!(
                    "the model `{}` has no `inertia`: the closed loop cannot be simulated without a mass",
                    terms_text(&terms)
                ),
            ));
        }
        if terms.contains(&Term::Offset) && terms.contains(&Term::Coulomb { directions: 2 }) {
            return Err(Error::setting(
                "offset",
                "an offset cannot be identified together with asymmetric Coulomb friction \
                 (the columns 1, s(1+s)/2 and s(1-s)/2 are linearly dependent while moving); \
                 drop --offset or use --friction symmetric",
            ));
        }
        let columns = layout(&terms);
        Ok(Model { terms, columns })
    }

    /// The model of the two shorthands: friction symmetric (Fv, Fc) or asymmetric (Fv±,
    /// Fc±), with or without an offset.
    pub fn classic(friction: Friction, offset: bool) -> Result<Self> {
        Model::new(DEFAULT_TERMS.to_vec())?
            .with_friction(friction)?
            .with_offset(offset)
    }

    /// The same model with viscous and Coulomb friction split by direction (asymmetric) or
    /// not; a model without them gains both.
    pub fn with_friction(&self, friction: Friction) -> Result<Self> {
        let directions = match friction {
            Friction::Symmetric => 1,
            Friction::Asymmetric => 2,
        };
        let mut terms = self.terms.clone();
        for (present, make) in [
            (
                terms.iter().position(|t| matches!(t, Term::Viscous { .. })),
                Term::Viscous { directions },
            ),
            (
                terms.iter().position(|t| matches!(t, Term::Coulomb { .. })),
                Term::Coulomb { directions },
            ),
        ] {
            match present {
                Some(i) => terms[i] = make,
                None => terms.push(make),
            }
        }
        Model::new(terms)
    }

    /// The same model with or without the offset term.
    pub fn with_offset(&self, offset: bool) -> Result<Self> {
        if offset == self.has_offset() {
            return Ok(self.clone());
        }
        let mut terms: Vec<Term> = self
            .terms
            .iter()
            .copied()
            .filter(|t| *t != Term::Offset)
            .collect();
        if offset {
            terms.push(Term::Offset);
        }
        Model::new(terms)
    }

    /// The terms, as declared.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The regressor columns, in θ order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The canonical text of the model (reads back to the same model).
    pub fn text(&self) -> String {
        terms_text(&self.terms)
    }

    /// Asymmetric when viscous or Coulomb friction is split by direction.
    pub fn friction(&self) -> Friction {
        if self.terms.iter().any(Term::is_split) {
            Friction::Asymmetric
        } else {
            Friction::Symmetric
        }
    }

    /// True when the model has the offset term.
    pub fn has_offset(&self) -> bool {
        self.terms.contains(&Term::Offset)
    }

    /// True when every term is one of inertia, viscous, Coulomb and offset (the friction
    /// law the simulated plant integrates in closed form).
    pub fn is_classic(&self) -> bool {
        self.columns.iter().all(|c| c.kind.is_classic())
    }

    /// Number of parameters b.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// A model always has parameters; provided for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// Parameter names, in θ order (the JSON keys).
    pub fn names(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.name.clone()).collect()
    }

    /// Units of each parameter, in θ order.
    pub fn units(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.unit.clone()).collect()
    }

    /// Regression columns φ_j over whole series of position, velocity and acceleration,
    /// sampled every `ts`, with the sign columns formed as `column` says.
    pub fn regressor_columns(
        &self,
        (q, qd, qdd): (&[f64], &[f64], &[f64]),
        column: CoulombColumn,
        ts: f64,
    ) -> Vec<Vec<f64>> {
        let n = q.len().min(qd.len()).min(qdd.len());
        let (q, qd, qdd) = (&q[..n], &qd[..n], &qdd[..n]);
        // Column by column: the states themselves are copied, the rest evaluated sample by
        // sample (the same value a row at that sample gives, without its every field).
        self.columns
            .iter()
            .map(|c| match c.kind {
                ColumnKind::Acceleration => qdd.to_vec(),
                ColumnKind::Velocity => qd.to_vec(),
                ColumnKind::Constant => vec![1.0; n],
                ColumnKind::Sign if column == CoulombColumn::Sign => {
                    qd.iter().map(|&v| sgn(v)).collect()
                }
                kind => q
                    .iter()
                    .zip(qd)
                    .zip(qdd)
                    .map(|((&p, &v), &a)| {
                        kind.value(&match column {
                            CoulombColumn::Sign => Motion::pointwise(p, v, a, sgn(v)),
                            CoulombColumn::Interval => Motion::interval(p, v, a, ts),
                        })
                    })
                    .collect(),
            })
            .collect()
    }

    /// The columns whose sum is the velocity (the low-speed cut's speed); empty without a
    /// viscous term.
    pub fn velocity_columns(&self) -> Vec<usize> {
        (0..self.len())
            .filter(|&j| self.columns[j].kind.is_velocity())
            .collect()
    }

    /// The EMPS benchmark's published parameters for this model: `Simulation_EMPS.m`
    /// (M 95.1089, Fv 203.5034, Fc 20.3935, OF −3.1648) and, for friction split by
    /// direction, `Script_IDIM_LS_Asym_Fric.m` (M 95.1540, Fv+ 166.7061, Fc+ 20.1440,
    /// Fv− 240.4236, Fc− 20.6277); 0 for the terms the benchmark does not have (see
    /// [`Model::is_classic`]). The default truth of simulations.
    pub fn published_parameters(&self) -> Vec<f64> {
        let split = self.friction() == Friction::Asymmetric;
        self.columns
            .iter()
            .map(|c| match c.kind {
                ColumnKind::Acceleration if split => 95.1540,
                ColumnKind::Acceleration => 95.1089,
                ColumnKind::Velocity => 203.5034,
                ColumnKind::Sign => 20.3935,
                ColumnKind::Constant => -3.1648,
                ColumnKind::VelocityForward => 166.7061,
                ColumnKind::SignForward => 20.1440,
                ColumnKind::VelocityBackward => 240.4236,
                ColumnKind::SignBackward => 20.6277,
                _ => 0.0,
            })
            .collect()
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

/// The columns of `terms` in θ order (see [`Model`]).
fn layout(terms: &[Term]) -> Vec<Column> {
    let mut columns: Vec<Column> = Term::Inertia.columns();
    let split: Vec<Column> = terms
        .iter()
        .filter(|t| t.is_split())
        .flat_map(Term::columns)
        .collect();
    let mut split_placed = false;
    for t in terms.iter().filter(|t| **t != Term::Inertia) {
        if t.is_split() {
            if !split_placed {
                columns.extend(split.iter().filter(|c| c.kind.direction() > 0).cloned());
                columns.extend(split.iter().filter(|c| c.kind.direction() < 0).cloned());
                split_placed = true;
            }
        } else {
            columns.extend(t.columns());
        }
    }
    columns
}

impl Default for Model {
    fn default() -> Self {
        Model::new(DEFAULT_TERMS.to_vec()).expect("the default model is valid")
    }
}

/// A model read back from a report: its terms, or (a report written before terms were
/// declared) its friction and offset.
impl<'de> Deserialize<'de> for Model {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Written {
            #[serde(default)]
            friction: Friction,
            #[serde(default)]
            offset: bool,
            terms: Option<Terms>,
        }
        let w = Written::deserialize(deserializer)?;
        match w.terms {
            Some(t) => Model::new(t.0),
            None => Model::classic(w.friction, w.offset),
        }
        .map_err(serde::de::Error::custom)
    }
}

/// In reports a model is its friction, its offset (the fields of the two shorthands) and
/// its terms' canonical text.
impl Serialize for Model {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("Model", 3)?;
        s.serialize_field("friction", &self.friction())?;
        s.serialize_field("offset", &self.has_offset())?;
        s.serialize_field("terms", &self.text())?;
        s.end()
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
        let m = Model::classic(Friction::Asymmetric, false).unwrap();
        assert_eq!(m.names(), ["M", "Fv+", "Fc+", "Fv-", "Fc-"]);
        let columns = m.regressor_columns(
            (&[0.0, 0.0], &[0.5, -0.5], &[2.0, 2.0]),
            CoulombColumn::Sign,
            1e-3,
        );
        let row = |k: usize| columns.iter().map(|c| c[k]).collect::<Vec<f64>>();
        assert_eq!(row(0), [2.0, 0.5, 1.0, 0.0, 0.0]);
        assert_eq!(row(1), [2.0, 0.0, 0.0, -0.5, -1.0]);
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
        let err = Model::classic(Friction::Asymmetric, true).unwrap_err();
        assert!(
            err.to_string().contains("not be identified")
                || err.to_string().contains("cannot be identified")
        );
    }

    #[test]
    fn the_shorthands_are_terms() {
        let m = Model::classic(Friction::Symmetric, true).unwrap();
        assert_eq!(m.text(), "inertia + viscous + coulomb + offset");
        assert_eq!(m.names(), ["M", "Fv", "Fc", "offset"]);
        let declared = Model::new(
            parse_terms("viscous + inertia + coulomb(directions = 2) + viscous(directions = 2)")
                .unwrap(),
        )
        .ok();
        assert!(declared.is_none(), "viscous twice is refused");
        let m = Model::new(
            parse_terms("coulomb(directions = 2) + inertia + ripple(period = 1e-3) + viscous(directions = 2)")
                .unwrap(),
        )
        .unwrap();
        assert_eq!(
            m.names(),
            [
                "M",
                "Fc+",
                "Fv+",
                "Fc-",
                "Fv-",
                "ripple_sin1",
                "ripple_cos1"
            ]
        );
        assert_eq!(m.friction(), Friction::Asymmetric);
        assert_eq!(
            m.with_friction(Friction::Symmetric).unwrap().names(),
            ["M", "Fc", "ripple_sin1", "ripple_cos1", "Fv"]
        );
        assert!(Model::new(vec![Term::Offset]).is_err(), "no inertia");
    }
}

//! The terms a model of the axis is declared from, and the regressor columns each gives.
//!
//! A term is a physical effect (inertia, viscous friction, a position-periodic ripple, …);
//! a column is one function of the motion that the force is linear in, with the name, unit
//! and sign constraint of its parameter. Every part of the program that needs the model
//! (the regressors of LS, IV and AIV, the simulated plant, the identifiability checks, the
//! low-speed cut, θ⁰, the reports) reads these columns, never a column index or a name.

use std::f64::consts::TAU;

/// One term of a model, with its numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Term {
    /// M q̈ (M).
    Inertia,
    /// Viscous friction, Fv q̇; with two directions Fv+ and Fv− for q̇ > 0 and q̇ < 0.
    Viscous { directions: u8 },
    /// Coulomb friction, Fc sgn q̇; with two directions Fc+ and Fc−.
    Coulomb { directions: u8 },
    /// A constant force (offset).
    Offset,
    /// Coulomb friction through a smooth sign, Fc tanh(q̇/v) (`coulomb(smooth = v)`): the
    /// law a real joint's friction is often fitted with, the same function in the
    /// regressor and in the simulated plant.
    SmoothCoulomb { velocity: f64 },
    /// Stribeck friction, Fs exp(−|q̇/vs|^δ) sgn q̇ (Fs).
    Stribeck { velocity: f64, shape: f64 },
    /// A position-periodic force, Σₖ aₖ sin(2πkq/P) + bₖ cos(2πkq/P), k = 1…h
    /// (ripple_sin1, ripple_cos1, …): screw, cogging or encoder ripple.
    Ripple { period: f64, harmonics: usize },
    /// A polynomial force of the position, Σₖ Kₖ qᵏ, k = 1…d (K1 …): a spring, or the
    /// gravity of a tilted linear axis (K1 q with an offset).
    Position { degree: usize },
    /// The gravity of a rotary axis, G_sin sin q + G_cos cos q.
    Gravity,
    /// Quadratic (aerodynamic, fluid) friction, Fv2 q̇|q̇|.
    QuadraticViscous,
    /// A robot joint's rotor (armature) inertia seen through its gear, Ia q̈ (Ia). A
    /// robot's links give their own inertia; an axis's inertia is its `inertia` term.
    Armature,
}

/// The sign a parameter must have on a physical axis (the `implausible` check).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignConstraint {
    /// Strictly positive (a mass).
    Positive,
    /// Not negative (friction).
    NonNegative,
    /// Either sign (an offset, a ripple amplitude, a spring that may push either way).
    Free,
}

/// The function of the motion a column is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColumnKind {
    /// q̈.
    Acceleration,
    /// q̇.
    Velocity,
    /// q̇ while moving forward (q̇ (1+s)/2 pointwise).
    VelocityForward,
    /// q̇ while moving backward.
    VelocityBackward,
    /// The sign s of q̇.
    Sign,
    /// The sign while moving forward (s (1+s)/2 pointwise).
    SignForward,
    /// The sign while moving backward (s (1−s)/2 pointwise).
    SignBackward,
    /// 1.
    Constant,
    /// tanh(q̇/v).
    SmoothSign { velocity: f64 },
    /// exp(−|q̇/vs|^δ) s.
    Stribeck { velocity: f64, shape: f64 },
    /// sin(2πkq/P).
    RippleSin { period: f64, harmonic: usize },
    /// cos(2πkq/P).
    RippleCos { period: f64, harmonic: usize },
    /// qᵈ.
    PositionPower { degree: usize },
    /// sin q.
    GravitySin,
    /// cos q.
    GravityCos,
    /// q̇|q̇|.
    VelocitySquared,
}

/// One regressor column: what it is, and its parameter's name, unit and sign.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub kind: ColumnKind,
    pub name: String,
    pub unit: String,
    pub sign: SignConstraint,
}

/// The motion at one sample, with the sign-dependent parts formed once (pointwise from a
/// sign value, or as means over the sample's period: see [`Motion::interval`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub q: f64,
    pub qd: f64,
    pub qdd: f64,
    /// The sign of q̇ (sgn, a smooth sign, or its period mean).
    pub s: f64,
    /// The velocity while moving forward and backward.
    pub velocity_parts: [f64; 2],
    /// The sign while moving forward and backward.
    pub sign_parts: [f64; 2],
}

impl Motion {
    /// The motion with the sign value `s` (sgn q̇ for the observation matrix, a smooth sign
    /// in the simulator): the direction parts are q̇ (1±s)/2 and s (1±s)/2.
    pub fn pointwise(q: f64, qd: f64, qdd: f64, s: f64) -> Self {
        let (pos, neg) = ((1.0 + s) / 2.0, (1.0 - s) / 2.0);
        Motion {
            q,
            qd,
            qdd,
            s,
            velocity_parts: [qd * pos, qd * neg],
            sign_parts: [s * pos, s * neg],
        }
    }

    /// The motion with the sign columns as means over a period of length `ts` (q̇ linear in
    /// it): the sign is [`interval_sign`](super::interval_sign), the direction parts the
    /// fraction of the period on each side and the mean of each side's velocity.
    pub fn interval(q: f64, qd: f64, qdd: f64, ts: f64) -> Self {
        let s = super::interval_sign(qd, qdd, ts);
        let positive = super::interval_positive_part(qd, qdd, ts);
        Motion {
            q,
            qd,
            qdd,
            s,
            velocity_parts: [positive, qd - positive],
            sign_parts: [(1.0 + s) / 2.0, -(1.0 - s) / 2.0],
        }
    }
}

impl ColumnKind {
    /// The column's value at `m`.
    pub fn value(&self, m: &Motion) -> f64 {
        match *self {
            ColumnKind::Acceleration => m.qdd,
            ColumnKind::Velocity => m.qd,
            ColumnKind::VelocityForward => m.velocity_parts[0],
            ColumnKind::VelocityBackward => m.velocity_parts[1],
            ColumnKind::Sign => m.s,
            ColumnKind::SignForward => m.sign_parts[0],
            ColumnKind::SignBackward => m.sign_parts[1],
            ColumnKind::Constant => 1.0,
            ColumnKind::SmoothSign { velocity } => (m.qd / velocity).tanh(),
            ColumnKind::Stribeck { velocity, shape } => {
                (-(m.qd / velocity).abs().powf(shape)).exp() * m.s
            }
            ColumnKind::RippleSin { period, harmonic } => {
                (TAU * harmonic as f64 * m.q / period).sin()
            }
            ColumnKind::RippleCos { period, harmonic } => {
                (TAU * harmonic as f64 * m.q / period).cos()
            }
            ColumnKind::PositionPower { degree } => m.q.powi(degree as i32),
            ColumnKind::GravitySin => m.q.sin(),
            ColumnKind::GravityCos => m.q.cos(),
            ColumnKind::VelocitySquared => m.qd * m.qd.abs(),
        }
    }

    /// True for the columns of the friction law the simulated plant integrates in closed
    /// form (viscous, Coulomb, offset) and the inertia; the others are the plant's
    /// "extra" forces.
    pub fn is_classic(&self) -> bool {
        matches!(
            self,
            ColumnKind::Acceleration
                | ColumnKind::Velocity
                | ColumnKind::VelocityForward
                | ColumnKind::VelocityBackward
                | ColumnKind::Sign
                | ColumnKind::SignForward
                | ColumnKind::SignBackward
                | ColumnKind::Constant
        )
    }

    /// True for a ripple's sine and cosine columns.
    pub fn is_ripple(&self) -> bool {
        matches!(
            self,
            ColumnKind::RippleSin { .. } | ColumnKind::RippleCos { .. }
        )
    }

    /// True for the columns that depend on the position only (at rest they still push).
    pub fn is_positional(&self) -> bool {
        self.is_ripple()
            || matches!(
                self,
                ColumnKind::PositionPower { .. }
                    | ColumnKind::GravitySin
                    | ColumnKind::GravityCos
                    | ColumnKind::Constant
            )
    }

    /// True for the columns that are the velocity in some direction (the low-speed cut's
    /// speed is their sum).
    pub fn is_velocity(&self) -> bool {
        matches!(
            self,
            ColumnKind::Velocity | ColumnKind::VelocityForward | ColumnKind::VelocityBackward
        )
    }

    /// True for the columns of one direction of motion: 1 forward, −1 backward, 0 both.
    pub fn direction(&self) -> i8 {
        match self {
            ColumnKind::VelocityForward | ColumnKind::SignForward => 1,
            ColumnKind::VelocityBackward | ColumnKind::SignBackward => -1,
            _ => 0,
        }
    }
}

fn column(kind: ColumnKind, name: impl Into<String>, unit: &str, sign: SignConstraint) -> Column {
    Column {
        kind,
        name: name.into(),
        unit: unit.to_string(),
        sign,
    }
}

impl Term {
    /// The term's name in the model grammar and the JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Term::Inertia => "inertia",
            Term::Viscous { .. } => "viscous",
            Term::Coulomb { .. } | Term::SmoothCoulomb { .. } => "coulomb",
            Term::Offset => "offset",
            Term::Stribeck { .. } => "stribeck",
            Term::Ripple { .. } => "ripple",
            Term::Position { .. } => "position",
            Term::Gravity => "gravity",
            Term::QuadraticViscous => "quadratic_viscous",
            Term::Armature => "armature",
        }
    }

    /// True for a viscous or Coulomb term split by direction.
    pub fn is_split(&self) -> bool {
        matches!(
            self,
            Term::Viscous { directions: 2 } | Term::Coulomb { directions: 2 }
        )
    }

    /// The term's columns, in order: for a term split by direction the forward column then
    /// the backward one.
    pub fn columns(&self) -> Vec<Column> {
        use ColumnKind as K;
        use SignConstraint::{Free, NonNegative, Positive};
        let (viscous, force) = ("N/(m/s)", "N");
        match *self {
            Term::Inertia => vec![column(K::Acceleration, "M", "kg", Positive)],
            Term::Viscous { directions: 2 } => vec![
                column(K::VelocityForward, "Fv+", viscous, NonNegative),
                column(K::VelocityBackward, "Fv-", viscous, NonNegative),
            ],
            Term::Viscous { .. } => vec![column(K::Velocity, "Fv", viscous, NonNegative)],
            Term::Coulomb { directions: 2 } => vec![
                column(K::SignForward, "Fc+", force, NonNegative),
                column(K::SignBackward, "Fc-", force, NonNegative),
            ],
            Term::Coulomb { .. } => vec![column(K::Sign, "Fc", force, NonNegative)],
            Term::SmoothCoulomb { velocity } => {
                vec![column(K::SmoothSign { velocity }, "Fc", force, NonNegative)]
            }
            Term::Offset => vec![column(K::Constant, "offset", force, Free)],
            Term::Stribeck { velocity, shape } => {
                vec![column(K::Stribeck { velocity, shape }, "Fs", force, Free)]
            }
            Term::Ripple { period, harmonics } => (1..=harmonics)
                .flat_map(|harmonic| {
                    [
                        column(
                            K::RippleSin { period, harmonic },
                            format!("ripple_sin{harmonic}"),
                            force,
                            Free,
                        ),
                        column(
                            K::RippleCos { period, harmonic },
                            format!("ripple_cos{harmonic}"),
                            force,
                            Free,
                        ),
                    ]
                })
                .collect(),
            Term::Position { degree } => (1..=degree)
                .map(|d| {
                    let unit = if d == 1 {
                        "N/m".to_string()
                    } else {
                        format!("N/m^{d}")
                    };
                    column(K::PositionPower { degree: d }, format!("K{d}"), &unit, Free)
                })
                .collect(),
            Term::Gravity => vec![
                column(K::GravitySin, "G_sin", force, Free),
                column(K::GravityCos, "G_cos", force, Free),
            ],
            Term::QuadraticViscous => {
                vec![column(K::VelocitySquared, "Fv2", "N/(m/s)^2", NonNegative)]
            }
            Term::Armature => vec![column(K::Acceleration, "Ia", "kg", NonNegative)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_of_the_split_terms_are_forward_then_backward() {
        let names: Vec<String> = Term::Viscous { directions: 2 }
            .columns()
            .into_iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(names, ["Fv+", "Fv-"]);
        let ripple = Term::Ripple {
            period: 2.5e-3,
            harmonics: 2,
        };
        let names: Vec<String> = ripple.columns().into_iter().map(|c| c.name).collect();
        assert_eq!(
            names,
            ["ripple_sin1", "ripple_cos1", "ripple_sin2", "ripple_cos2"]
        );
    }

    #[test]
    fn column_values_at_a_known_motion() {
        let m = Motion::pointwise(0.625e-3, -0.2, 3.0, -1.0);
        let v = |k: ColumnKind| k.value(&m);
        assert_eq!(v(ColumnKind::VelocityForward), -0.0);
        assert_eq!(v(ColumnKind::VelocityBackward), -0.2);
        assert_eq!(v(ColumnKind::SignBackward), -1.0);
        assert_eq!(v(ColumnKind::VelocitySquared), -0.2 * 0.2);
        let sin1 = v(ColumnKind::RippleSin {
            period: 2.5e-3,
            harmonic: 1,
        });
        assert!((sin1 - 1.0).abs() < 1e-15, "a quarter period: {sin1}");
        let stribeck = v(ColumnKind::Stribeck {
            velocity: 0.2,
            shape: 2.0,
        });
        assert!((stribeck + (-1.0f64).exp()).abs() < 1e-15);
    }
}

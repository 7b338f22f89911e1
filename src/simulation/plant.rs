//! The rigid axis `M q̈ = τ + d − friction(q̇) − OF` and its RK4 integrator, with the
//! closed-form map of the periods where the Coulomb sign is saturated.

use super::{ACCELERATION_LIMIT, MASS_FLOOR};
use crate::model::{ColumnKind, Model, Motion, sgn};

/// The plant's right-hand side with its coefficients unpacked once per run (the
/// integrator calls it 40 times per sample).
pub(super) struct Plant {
    inv_mass: f64,
    /// 1/ε of the smooth sign; 0 for the exact sign.
    inv_eps: f64,
    /// Static friction over Coulomb friction (≥ 1) of the exact, sticking plant.
    static_ratio: f64,
    friction: FrictionCoefficients,
    /// The model's other forces (Stribeck, position, gravity, quadratic): each column with
    /// its parameter. Empty for the classic friction law.
    extra: Vec<(ColumnKind, f64)>,
    /// The model's ripple forces, one per period (evaluated by a harmonic recurrence: the
    /// integrator calls them 40 times per sample).
    ripples: Vec<RippleForce>,
    /// Σ Fs of the Stribeck columns: the friction at rest beyond Coulomb's.
    stribeck_at_rest: f64,
}

/// Ten (`substeps`) RK4 steps of the plant while the sign is saturated at ±1, where the
/// ODE is linear, `v' = λ v + c`: one affine map `x ← A x + B c` on x = (q, v), composed
/// once per run. It is the same RK4 arithmetic in closed form (equal to rounding).
#[derive(Debug, Clone, Copy)]
pub(super) struct SaturatedMap {
    lambda: f64,
    a: [[f64; 2]; 2],
    b: [f64; 2],
}

impl SaturatedMap {
    pub(super) fn new(lambda: f64, h: f64, substeps: usize) -> Self {
        let z = h * lambda;
        let r = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        let s = 1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0;
        let w = h * h / 6.0 * (3.0 + z + z * z / 4.0);
        // One step: q' = q + (h + w λ) v + w c;  v' = r v + h s c.
        let step_a = [[1.0, h + w * lambda], [0.0, r]];
        let step_b = [w, h * s];
        let (mut a, mut b) = ([[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0]);
        for _ in 0..substeps {
            let na = [
                [
                    step_a[0][0] * a[0][0] + step_a[0][1] * a[1][0],
                    step_a[0][0] * a[0][1] + step_a[0][1] * a[1][1],
                ],
                [
                    step_a[1][0] * a[0][0] + step_a[1][1] * a[1][0],
                    step_a[1][0] * a[0][1] + step_a[1][1] * a[1][1],
                ],
            ];
            let nb = [
                step_a[0][0] * b[0] + step_a[0][1] * b[1] + step_b[0],
                step_a[1][0] * b[0] + step_a[1][1] * b[1] + step_b[1],
            ];
            (a, b) = (na, nb);
        }
        SaturatedMap { lambda, a, b }
    }

    pub(super) fn apply(&self, q: f64, v: f64, c: f64) -> (f64, f64) {
        (
            self.a[0][0] * q + self.a[0][1] * v + self.b[0] * c,
            self.a[1][0] * q + self.a[1][1] * v + self.b[1] * c,
        )
    }
}

enum FrictionCoefficients {
    Symmetric {
        fv: f64,
        fc: f64,
        offset: f64,
    },
    Asymmetric {
        fv_pos: f64,
        fc_pos: f64,
        fv_neg: f64,
        fc_neg: f64,
        offset: f64,
    },
}

impl FrictionCoefficients {
    /// The classic columns' coefficients: symmetric unless a column is split by direction
    /// (a term not split then counts for both directions).
    fn of(model: &Model, theta: &[f64]) -> Self {
        let mut c = [0.0; 7]; // fv, fc, offset, fv+, fc+, fv-, fc-
        for (col, &t) in model.columns().iter().zip(theta) {
            match col.kind {
                ColumnKind::Velocity => c[0] = t,
                ColumnKind::Sign => c[1] = t,
                ColumnKind::Constant => c[2] = t,
                ColumnKind::VelocityForward => c[3] = t,
                ColumnKind::SignForward => c[4] = t,
                ColumnKind::VelocityBackward => c[5] = t,
                ColumnKind::SignBackward => c[6] = t,
                _ => {}
            }
        }
        let split = model.columns().iter().any(|col| col.kind.direction() != 0);
        if !split {
            return FrictionCoefficients::Symmetric {
                fv: c[0],
                fc: c[1],
                offset: c[2],
            };
        }
        let has = |k: ColumnKind| model.columns().iter().any(|col| col.kind == k);
        let (fv_pos, fv_neg) = if has(ColumnKind::Velocity) {
            (c[0], c[0])
        } else {
            (c[3], c[5])
        };
        let (fc_pos, fc_neg) = if has(ColumnKind::Sign) {
            (c[1], c[1])
        } else {
            (c[4], c[6])
        };
        FrictionCoefficients::Asymmetric {
            fv_pos,
            fc_pos,
            fv_neg,
            fc_neg,
            offset: c[2],
        }
    }
}

impl Plant {
    pub(super) fn new(model: &Model, theta: &[f64], eps: f64, static_ratio: f64) -> Self {
        let (ripple_columns, extra): (Vec<Weighted>, Vec<Weighted>) = model
            .columns()
            .iter()
            .zip(theta)
            .filter(|(c, _)| !c.kind.is_classic())
            .map(|(c, &t)| (c.kind, t))
            .partition(|(k, _)| k.is_ripple());
        let stribeck_at_rest = extra
            .iter()
            .filter(|(k, _)| matches!(k, ColumnKind::Stribeck { .. }))
            .map(|(_, t)| t)
            .sum();
        Plant {
            inv_mass: 1.0 / theta[0].max(MASS_FLOOR),
            inv_eps: if eps > 0.0 { 1.0 / eps } else { 0.0 },
            static_ratio,
            friction: FrictionCoefficients::of(model, theta),
            extra,
            ripples: RippleForce::of(&ripple_columns),
            stribeck_at_rest,
        }
    }

    /// True when the model has forces beyond the classic friction law: the closed-form
    /// saturated periods do not apply, and the exact plant holds them over each segment.
    pub(super) fn has_extra_forces(&self) -> bool {
        !(self.extra.is_empty() && self.ripples.is_empty())
    }

    /// The sign the plant uses at velocity `v`: tanh(v/ε), or the exact sign.
    fn sign(&self, v: f64) -> f64 {
        if self.inv_eps > 0.0 {
            smooth_sign(v * self.inv_eps)
        } else {
            sgn(v)
        }
    }

    /// The extra forces at position `q`, velocity `v` and sign `s`.
    pub(super) fn extra_force(&self, q: f64, v: f64, s: f64) -> f64 {
        let m = Motion::pointwise(q, v, 0.0, s);
        let other: f64 = self.extra.iter().map(|(k, t)| t * k.value(&m)).sum();
        other + self.ripple_force(q)
    }

    fn ripple_force(&self, q: f64) -> f64 {
        self.ripples.iter().map(|r| r.force(q)).sum()
    }

    /// The extra forces that act at rest at position `q` (ripple, position, gravity).
    fn extra_force_at_rest(&self, q: f64) -> f64 {
        let m = Motion::pointwise(q, 0.0, 0.0, 0.0);
        let other: f64 = self
            .extra
            .iter()
            .filter(|(k, _)| k.is_positional())
            .map(|(k, t)| t * k.value(&m))
            .sum();
        other + self.ripple_force(q)
    }

    /// Friction force of the classic law (the same columns as the model's viscous,
    /// Coulomb and offset terms).
    fn friction(&self, v: f64) -> f64 {
        let s = self.sign(v);
        match self.friction {
            FrictionCoefficients::Symmetric { fv, fc, offset } => fv * v + fc * s + offset,
            FrictionCoefficients::Asymmetric {
                fv_pos,
                fc_pos,
                fv_neg,
                fc_neg,
                offset,
            } => {
                let (pos, neg) = ((1.0 + s) / 2.0, (1.0 - s) / 2.0);
                pos * (fv_pos * v + fc_pos * s) + neg * (fv_neg * v + fc_neg * s) + offset
            }
        }
    }

    /// The linear form v' = λ v + c of the right-hand side with the sign fixed at `sign`.
    pub(super) fn linear_form(&self, sign: f64, force: f64) -> (f64, f64) {
        match self.friction {
            FrictionCoefficients::Symmetric { fv, fc, offset } => (
                -fv * self.inv_mass,
                (force - fc * sign - offset) * self.inv_mass,
            ),
            FrictionCoefficients::Asymmetric {
                fv_pos,
                fc_pos,
                fv_neg,
                fc_neg,
                offset,
            } => {
                if sign > 0.0 {
                    (
                        -fv_pos * self.inv_mass,
                        (force - fc_pos - offset) * self.inv_mass,
                    )
                } else {
                    (
                        -fv_neg * self.inv_mass,
                        (force + fc_neg - offset) * self.inv_mass,
                    )
                }
            }
        }
    }

    /// At rest at `q` under `force`: the direction the axis breaks away in, or None while
    /// the net force (less the offset and the position's forces) stays within the static
    /// friction force (static_ratio × the friction at rest of that direction: Fc, plus Fs).
    pub(super) fn breakaway(&self, q: f64, force: f64) -> Option<f64> {
        let (net, limit_pos, limit_neg) = match self.friction {
            FrictionCoefficients::Symmetric { fc, offset, .. } => (force - offset, fc, fc),
            FrictionCoefficients::Asymmetric {
                fc_pos,
                fc_neg,
                offset,
                ..
            } => (force - offset, fc_pos, fc_neg),
        };
        let (net, limit_pos, limit_neg) = if self.has_extra_forces() {
            (
                net - self.extra_force_at_rest(q),
                limit_pos + self.stribeck_at_rest,
                limit_neg + self.stribeck_at_rest,
            )
        } else {
            (net, limit_pos, limit_neg)
        };
        if net > self.static_ratio * limit_pos {
            Some(1.0)
        } else if net < -self.static_ratio * limit_neg {
            Some(-1.0)
        } else {
            None
        }
    }

    /// Smallest |q̇| at which the sign is exactly ±1.
    fn saturation_speed(&self) -> f64 {
        if self.inv_eps > 0.0 {
            19.1 / self.inv_eps
        } else {
            0.0
        }
    }

    #[inline]
    pub(super) fn acceleration(&self, q: f64, v: f64, force: f64) -> f64 {
        let resisting = if !self.has_extra_forces() {
            self.friction(v)
        } else {
            self.friction(v) + self.extra_force(q, v, self.sign(v))
        };
        ((force - resisting) * self.inv_mass).clamp(-ACCELERATION_LIMIT, ACCELERATION_LIMIT)
    }

    /// One sampling period in closed form, if the sign stays saturated over all its RK4
    /// stages: same sign at both ends, and both speeds above the saturation speed by more
    /// than two sub-steps of the largest acceleration (the solution is monotone in between).
    pub(super) fn saturated_period(
        &self,
        maps: &[SaturatedMap; 2],
        q: f64,
        v: f64,
        force: f64,
        h: f64,
    ) -> Option<(f64, f64)> {
        let sign = sgn(v);
        if sign == 0.0 {
            return None;
        }
        let map = if sign > 0.0 { &maps[0] } else { &maps[1] };
        let (lambda, c) = self.linear_form(sign, force);
        debug_assert_eq!(lambda, map.lambda);
        let (q1, v1) = map.apply(q, v, c);
        let a_max = (lambda * v + c).abs().max((lambda * v1 + c).abs());
        let margin = self.saturation_speed() + 2.0 * h * a_max;
        let ok =
            sgn(v1) == sign && v.abs() > margin && v1.abs() > margin && a_max < ACCELERATION_LIMIT;
        ok.then_some((q1, v1))
    }

    /// One RK4 step of (q, v); the stage names are the slopes of q (`q2`…) and of v.
    pub(super) fn rk4_step(&self, q: f64, v: f64, force: f64, h: f64) -> (f64, f64) {
        let a1 = self.acceleration(q, v, force);
        let q2 = v + 0.5 * h * a1;
        let v2 = self.acceleration(q + 0.5 * h * v, q2, force);
        let q3 = v + 0.5 * h * v2;
        let v3 = self.acceleration(q + 0.5 * h * q2, q3, force);
        let q4 = v + h * v3;
        let v4 = self.acceleration(q + h * q3, q4, force);
        (
            q + h / 6.0 * (v + 2.0 * q2 + 2.0 * q3 + q4),
            v + h / 6.0 * (a1 + 2.0 * v2 + 2.0 * v3 + v4),
        )
    }
}

/// A column with its parameter.
type Weighted = (ColumnKind, f64);

/// A ripple force of one period, Σₖ aₖ sin(kθ) + bₖ cos(kθ) with θ = 2πq/P.
#[derive(Debug, Clone, PartialEq)]
struct RippleForce {
    period: f64,
    /// (aₖ, bₖ) for k = 1, 2, …
    coefficients: Vec<(f64, f64)>,
}

impl RippleForce {
    /// The ripple columns grouped by period.
    fn of(columns: &[(ColumnKind, f64)]) -> Vec<RippleForce> {
        let mut out: Vec<RippleForce> = Vec::new();
        for &(kind, t) in columns {
            let (period, harmonic, is_sin) = match kind {
                ColumnKind::RippleSin { period, harmonic } => (period, harmonic, true),
                ColumnKind::RippleCos { period, harmonic } => (period, harmonic, false),
                _ => continue,
            };
            let i = match out.iter().position(|r| r.period == period) {
                Some(i) => i,
                None => {
                    out.push(RippleForce {
                        period,
                        coefficients: Vec::new(),
                    });
                    out.len() - 1
                }
            };
            let c = &mut out[i].coefficients;
            if c.len() < harmonic {
                c.resize(harmonic, (0.0, 0.0));
            }
            if is_sin {
                c[harmonic - 1].0 = t;
            } else {
                c[harmonic - 1].1 = t;
            }
        }
        out
    }

    /// The force at `q`: one sin_cos, the higher harmonics by angle addition.
    fn force(&self, q: f64) -> f64 {
        let (s1, c1) = (std::f64::consts::TAU * q / self.period).sin_cos();
        let (mut s, mut c) = (s1, c1);
        let mut total = 0.0;
        for &(a, b) in &self.coefficients {
            total += a * s + b * c;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        total
    }
}

/// tanh(x), skipping the call where it is exactly ±1 in double precision
/// (1 − tanh x < 2e−17 below half an ulp of 1 for |x| ≥ 19.1).
fn smooth_sign(x: f64) -> f64 {
    if x >= 19.1 {
        1.0
    } else if x <= -19.1 {
        -1.0
    } else {
        x.tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Friction, Model};

    /// The closed-form saturated periods agree with plain RK4 sub-steps.
    #[test]
    fn saturated_map_equals_rk4_substeps() {
        let model = Model::classic(Friction::Symmetric, true).unwrap();
        let plant = Plant::new(&model, &[95.1, 203.5, 20.4, -3.2], 1e-4, 1.0);
        let h = 1e-4;
        let (lambda, _) = plant.linear_form(1.0, 0.0);
        let map = SaturatedMap::new(lambda, h, 10);
        let (q0, v0, force) = (0.1, 0.05, 35.0);
        let (_, c) = plant.linear_form(1.0, force);
        let (qm, vm) = map.apply(q0, v0, c);
        let (mut q, mut v) = (q0, v0);
        for _ in 0..10 {
            (q, v) = plant.rk4_step(q, v, force, h);
        }
        assert!(
            (qm - q).abs() < 1e-15 && (vm - v).abs() < 1e-15,
            "{qm} {q} {vm} {v}"
        );
    }

    #[test]
    fn smooth_sign_equals_tanh_everywhere() {
        for i in -4000..=4000 {
            let x = i as f64 * 0.01;
            assert_eq!(smooth_sign(x), x.tanh(), "x = {x}");
        }
    }

    /// The recurrence gives the ripple columns' own sums.
    #[test]
    fn the_ripple_recurrence_equals_the_columns() {
        let model = Model::new(
            crate::model::parse_terms("inertia + ripple(period = 2.5e-3, harmonics = 4)").unwrap(),
        )
        .unwrap();
        let theta = [95.0, 1.0, -0.5, 0.3, 0.2, -0.1, 0.7, 0.05, -0.3];
        let plant = Plant::new(&model, &theta, 1e-4, 1.0);
        for i in 0..1000 {
            let q = -0.1 + i as f64 * 3.1e-4;
            let m = Motion::pointwise(q, 0.0, 0.0, 0.0);
            let direct: f64 = model.columns()[1..]
                .iter()
                .zip(&theta[1..])
                .map(|(c, t)| t * c.kind.value(&m))
                .sum();
            assert!(
                (plant.extra_force(q, 0.0, 0.0) - direct).abs() < 1e-12,
                "q = {q}"
            );
        }
    }
}

//! Exact Coulomb friction with sticking, integrated in closed form between events.
//!
//! Within one sampling period the applied force is held (zero-order hold), so with the sign
//! of q̇ fixed the plant is the linear ODE `v' = λ v + c`, solved exactly. A reversal is an
//! event: the time where v reaches 0 is found in closed form, and there the axis either
//! sticks (the net applied force is within the static friction force, and then it holds
//! until the next period's force) or breaks away in the direction of the force. No
//! regularisation, no sub-steps, no chatter: the reference against which a tanh plant or an
//! estimator's sign column can be judged.
//!
//! A model with forces beyond viscous, Coulomb and offset (Stribeck, ripple, position,
//! gravity, quadratic) is not linear between events: those forces are held over each
//! segment at its start state (as the force of the period is), and at rest the
//! position's forces join the applied force and the Stribeck force the static limit.

use super::plant::Plant;
use crate::model::sgn;

/// Segments per period after which the period is ended at rest (a reversal and a break
/// away take two; more happen only with non-physical parameters).
const MAX_SEGMENTS: usize = 8;

/// The state at the end of a period and the acceleration right after its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ExactPeriod {
    pub q: f64,
    pub v: f64,
    pub qdd_start: f64,
}

/// q and v after `t` of `v' = λ v + c` from (q, v).
pub(super) fn linear_solution(lambda: f64, c: f64, q: f64, v: f64, t: f64) -> (f64, f64) {
    let z = lambda * t;
    if z.abs() < 1e-9 {
        // Series of the exponential solution (exact to rounding for |λt| < 1e-9).
        return (q + v * t + c * t * t / 2.0, v + c * t);
    }
    let v_inf = -c / lambda;
    let growth = z.exp_m1(); // e^{λt} − 1
    (
        q + v_inf * t + (v - v_inf) * growth / lambda,
        v + (v - v_inf) * growth,
    )
}

/// Time at which the solution from v (≠ 0) reaches 0, given that it does within the period.
pub(super) fn zero_crossing_time(lambda: f64, c: f64, v: f64) -> f64 {
    if (lambda * v / c).abs() < 1e-9 {
        return -v / c;
    }
    let v_inf = -c / lambda;
    (v / (v_inf - v)).ln_1p() / lambda
}

/// One period of length `ts` under the held `force`.
pub(super) fn exact_period(plant: &Plant, q: f64, v: f64, force: f64, ts: f64) -> ExactPeriod {
    let (mut q, mut v, mut left) = (q, v, ts);
    let mut qdd_start = None;
    for _ in 0..MAX_SEGMENTS {
        let sign = if v != 0.0 {
            sgn(v)
        } else {
            match plant.breakaway(q, force) {
                Some(s) => s,
                None => {
                    // Stuck: the friction force balances the applied one.
                    qdd_start.get_or_insert(0.0);
                    break;
                }
            }
        };
        // The model's forces beyond the classic law are held over the segment at its start.
        let held = if plant.has_extra_forces() {
            force - plant.extra_force(q, v, sign)
        } else {
            force
        };
        let (lambda, c) = plant.linear_form(sign, held);
        qdd_start.get_or_insert(lambda * v + c);
        let (q_end, v_end) = linear_solution(lambda, c, q, v, left);
        if sgn(v_end) == sign {
            (q, v) = (q_end, v_end);
            break;
        }
        // The velocity reaches 0 within the period (it is monotone on a segment).
        let t = if v == 0.0 {
            0.0
        } else {
            zero_crossing_time(lambda, c, v).clamp(0.0, left)
        };
        q = linear_solution(lambda, c, q, v, t).0;
        v = 0.0;
        left -= t;
        if left <= 0.0 {
            break;
        }
    }
    ExactPeriod {
        q,
        v,
        qdd_start: qdd_start.unwrap_or(0.0),
    }
}

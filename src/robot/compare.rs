//! What moved between two estimates of the same base parameters (the interface's pin and
//! compare): each parameter's change in units of its σ at the pin, largest first, so that a
//! knob's effect reads against the uncertainty it has to beat.

use super::identify::RobotEstimate;

/// One base parameter's change.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterChange {
    pub name: String,
    pub before: f64,
    pub after: f64,
    /// (after − before) / σ at the pin; None when that σ is zero or not finite.
    pub sigmas: Option<f64>,
}

/// The changes from `before` to `after`, largest in σ first (those without a σ last, in
/// order); empty when the two are not of the same base parameters.
pub fn parameter_changes(before: &RobotEstimate, after: &RobotEstimate) -> Vec<ParameterChange> {
    if before.names != after.names {
        return Vec::new();
    }
    let mut changes: Vec<ParameterChange> = before
        .names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (b, a, s) = (before.theta[k], after.theta[k], before.std[k]);
            ParameterChange {
                name: name.clone(),
                before: b,
                after: a,
                sigmas: (s.is_finite() && s > 0.0).then(|| (a - b) / s),
            }
        })
        .collect();
    changes.sort_by(|x, y| {
        let size = |c: &ParameterChange| c.sigmas.map_or(-1.0, f64::abs);
        size(y).total_cmp(&size(x))
    });
    changes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(theta: &[f64], std: &[f64]) -> RobotEstimate {
        RobotEstimate {
            names: vec!["a".into(), "b".into(), "c".into()],
            theta: theta.to_vec(),
            std: std.to_vec(),
            covariance: Default::default(),
            covariance_matrix: vec![],
            joint_sigma: vec![],
            joint_rows: vec![],
            joint_unexplained: vec![],
            non_physical_postures: vec![],
            effort_above_passband: vec![],
            joint_offset: vec![],
            joint_ripple: vec![],
            joint_whiteness_p: vec![],
            inertia_floored: 0,
            condition: 1.0,
            scaled_condition: 1.0,
            tangled: vec![],
        }
    }

    #[test]
    fn changes_are_in_the_pins_sigma_largest_first() {
        let before = estimate(&[1.0, 2.0, 3.0], &[0.1, 1.0, 0.0]);
        let after = estimate(&[1.05, 4.0, 5.0], &[0.2, 1.0, 0.0]);
        let changes = parameter_changes(&before, &after);
        let order: Vec<&str> = changes.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(order, ["b", "a", "c"]);
        assert!((changes[0].sigmas.unwrap() - 2.0).abs() < 1e-12);
        assert!((changes[1].sigmas.unwrap() - 0.5).abs() < 1e-9);
        assert_eq!(changes[2].sigmas, None, "a σ of zero gives no ratio");
        let other = RobotEstimate {
            names: vec!["x".into(), "b".into(), "c".into()],
            ..after
        };
        assert!(parameter_changes(&before, &other).is_empty());
    }
}

//! A motor-side record turned into joint-side signals: the reduction ratios, a coupled
//! transmission as a matrix, and the encoder offsets (`[transmission]` in the robot
//! description).
//!
//! Industrial arms log what their drives see: each motor's encoder angle and its torque.
//! The identification model is written on the joints, so the record is converted once, on
//! reading: with the transmission matrix R (motor angles = R · joint angles, the ratios on
//! its diagonal and a coupling off it, as the Stäubli TX40's wrist, whose sixth motor turns
//! with joints 5 and 6),
//!
//! q = R⁻¹ · q_motor + offset,  τ = Rᵀ · τ_motor,
//!
//! the second by the transmission's power balance (τᵀ q̇ = τ_motorᵀ q̇_motor). A negative
//! ratio is a motor mounted the other way round.
//!
//! A coupled motor's own inertia and friction act on the motor's velocity, not on one
//! joint's: [`Transmission::motor_velocity_weights`] gives the joint-side velocity the
//! motor's terms see, u = (R q)ₘ / Rₘₘ = Σⱼ wⱼ qⱼ, and a force f on u reaches joint j as wⱼ f.

use nalgebra::DMatrix;

/// The smallest reciprocal condition number a transmission matrix may have: below it the
/// joint angles it gives are rounding noise.
const MIN_RECIPROCAL_CONDITION: f64 = 1e-9;

/// A checked transmission of n joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmission {
    /// Motor angles = matrix · joint angles (n × n).
    matrix: DMatrix<f64>,
    inverse: DMatrix<f64>,
    /// Added to each joint's angle after the conversion (the encoders' zero against the
    /// URDF's), rad or m.
    offset: Vec<f64>,
}

impl Transmission {
    /// The transmission of `matrix` (rows: motors, columns: joints, in the chain's order)
    /// and the joints' `offset`; the error says what is wrong with them.
    pub fn new(matrix: DMatrix<f64>, offset: Vec<f64>) -> Result<Self, String> {
        let n = matrix.nrows();
        if matrix.ncols() != n || offset.len() != n {
            return Err(format!(
                "expected a {n} × {n} matrix and {n} offsets, found {} × {} and {}",
                matrix.nrows(),
                matrix.ncols(),
                offset.len()
            ));
        }
        if let Some(v) = matrix.iter().chain(&offset).find(|v| !v.is_finite()) {
            return Err(format!("expected finite numbers, found {v}"));
        }
        if let Some(m) = (0..n).find(|&m| matrix[(m, m)] == 0.0) {
            return Err(format!(
                "motor {}'s ratio (row {0}, column {0}) is 0: every motor drives its own joint",
                m + 1
            ));
        }
        let singular = matrix.clone().svd(false, false).singular_values;
        let condition = singular.min() / singular.max();
        if condition.is_nan() || condition < MIN_RECIPROCAL_CONDITION {
            return Err(format!(
                "the matrix is singular (reciprocal condition {condition:.1e}): no joint angles give the motor angles"
            ));
        }
        let inverse = matrix
            .clone()
            .try_inverse()
            .ok_or_else(|| "the matrix is singular".to_string())?;
        Ok(Transmission {
            matrix,
            inverse,
            offset,
        })
    }

    /// A transmission of reduction ratios alone (a diagonal matrix).
    pub fn of_ratios(ratios: &[f64], offset: Vec<f64>) -> Result<Self, String> {
        Self::new(DMatrix::from_diagonal(&ratios.to_vec().into()), offset)
    }

    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    pub fn offset(&self) -> &[f64] {
        &self.offset
    }

    /// Whether a motor turns with more than its own joint.
    pub fn is_coupled(&self) -> bool {
        let n = self.matrix.nrows();
        (0..n).any(|m| (0..n).any(|j| j != m && self.matrix[(m, j)] != 0.0))
    }

    /// The joints' angles of the motors' `angles` (one series per motor), in place.
    pub fn joint_positions(&self, angles: &mut [Vec<f64>]) {
        map_in_place(&self.inverse, angles);
        for (series, offset) in angles.iter_mut().zip(&self.offset) {
            series.iter_mut().for_each(|v| *v += offset);
        }
    }

    /// The joints' efforts of the motors' `efforts` (τ = Rᵀ τ_motor), in place.
    pub fn joint_efforts(&self, efforts: &mut [Vec<f64>]) {
        map_in_place(&self.matrix.transpose(), efforts);
    }

    /// The motors' angles of the joints' `angles`, in place: R · (q − offset), the record a
    /// motor-side logger writes of the joints' motion (a simulated record as the robot logs it).
    pub fn motor_positions(&self, angles: &mut [Vec<f64>]) {
        for (series, offset) in angles.iter_mut().zip(&self.offset) {
            series.iter_mut().for_each(|v| *v -= offset);
        }
        map_in_place(&self.matrix, angles);
    }

    /// The motors' efforts of the joints' `efforts` (τ_motor = R⁻ᵀ τ), in place.
    pub fn motor_efforts(&self, efforts: &mut [Vec<f64>]) {
        map_in_place(&self.inverse.transpose(), efforts);
    }

    /// Motor m's velocity on the joint side as (joint, weight) pairs: u = Σⱼ wⱼ q̇ⱼ with
    /// wⱼ = Rₘⱼ / Rₘₘ, the joints it turns with.
    pub fn motor_velocity_weights(&self, m: usize) -> Vec<(usize, f64)> {
        let own = self.matrix[(m, m)];
        (0..self.matrix.ncols())
            .filter(|&j| self.matrix[(m, j)] != 0.0)
            .map(|j| (j, self.matrix[(m, j)] / own))
            .collect()
    }
}

/// `series` ← `map` · `series`, sample by sample.
fn map_in_place(map: &DMatrix<f64>, series: &mut [Vec<f64>]) {
    let n = series.len();
    let samples = series.first().map_or(0, Vec::len);
    let mut at = vec![0.0; n];
    for k in 0..samples {
        for (i, out) in at.iter_mut().enumerate() {
            *out = (0..n).map(|j| map[(i, j)] * series[j][k]).sum();
        }
        for (s, v) in series.iter_mut().zip(&at) {
            s[k] = *v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The TX40's transmission (FIGAROH's ratios, motor 6 coupled to joint 5).
    fn tx40() -> Transmission {
        let mut r = DMatrix::from_diagonal(&vec![32.0, 32.0, 45.0, -48.0, 45.0, 32.0].into());
        r[(5, 4)] = 32.0;
        let half_pi = std::f64::consts::FRAC_PI_2;
        Transmission::new(r, vec![0.0, -half_pi, half_pi, 0.0, 0.0, 0.0]).unwrap()
    }

    #[test]
    fn motor_angles_of_known_joint_angles_come_back() {
        let joints = [0.1, 0.2, -0.3, 0.4, 0.5, -0.6];
        // Motor angles written by hand from R: motor 6 = 32·(q5 + q6).
        let motors = [
            3.2,
            32.0 * (0.2 + FRAC),
            45.0 * (-0.3 - FRAC),
            -48.0 * 0.4,
            22.5,
            -3.2,
        ];
        const FRAC: f64 = std::f64::consts::FRAC_PI_2;
        let mut series: Vec<Vec<f64>> = motors.iter().map(|m| vec![*m]).collect();
        tx40().joint_positions(&mut series);
        for (got, want) in series.iter().zip(joints) {
            assert!((got[0] - want).abs() < 1e-14, "{got:?} against {want}");
        }
    }

    #[test]
    fn efforts_follow_the_power_balance() {
        // τ5 = 45 τm5 + 32 τm6, τ6 = 32 τm6: the coupled motor's torque reaches joint 5.
        let mut series: Vec<Vec<f64>> = [1.0, 0.0, 0.0, 0.0, 0.5, 0.25]
            .iter()
            .map(|m| vec![*m])
            .collect();
        tx40().joint_efforts(&mut series);
        let got: Vec<f64> = series.iter().map(|s| s[0]).collect();
        assert_eq!(got, [32.0, 0.0, 0.0, 0.0, 45.0 * 0.5 + 32.0 * 0.25, 8.0]);
    }

    #[test]
    fn the_motor_side_of_the_joint_side_is_the_record() {
        let t = tx40();
        let motors = vec![
            vec![1.0],
            vec![60.0],
            vec![-80.0],
            vec![12.0],
            vec![-3.0],
            vec![7.0],
        ];
        let (mut angles, mut efforts) = (motors.clone(), motors.clone());
        t.joint_positions(&mut angles);
        t.motor_positions(&mut angles);
        t.joint_efforts(&mut efforts);
        t.motor_efforts(&mut efforts);
        for ((a, e), m) in angles.iter().zip(&efforts).zip(&motors) {
            assert!((a[0] - m[0]).abs() < 1e-12 && (e[0] - m[0]).abs() < 1e-12);
        }
    }

    #[test]
    fn the_coupled_motor_sees_both_joints() {
        let t = tx40();
        assert!(t.is_coupled());
        assert_eq!(t.motor_velocity_weights(5), [(4, 1.0), (5, 1.0)]);
        assert_eq!(t.motor_velocity_weights(3), [(3, 1.0)]);
    }

    #[test]
    fn a_singular_or_driverless_matrix_is_refused() {
        let zero_ratio = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 0.0]);
        let e = Transmission::new(zero_ratio, vec![0.0; 2]).unwrap_err();
        assert!(e.contains("motor 2's ratio"), "{e}");
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let e = Transmission::new(singular, vec![0.0; 2]).unwrap_err();
        assert!(e.contains("singular"), "{e}");
        let e = Transmission::of_ratios(&[1.0, f64::NAN], vec![0.0; 2]).unwrap_err();
        assert!(e.contains("finite"), "{e}");
    }
}

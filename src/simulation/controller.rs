//! The PD position controller and the drive of the EMPS loop (docs/method.md §4; "Read this
//! first" item 1 for the benchmark's velocity estimate).

use serde::{Deserialize, Serialize};

/// The PD position controller and drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Position gain, 1/s.
    pub kp: f64,
    /// Velocity gain, V/(m/s).
    pub kv: f64,
    /// Drive gain, N/V.
    pub gtau: f64,
    /// Controller output delay, samples (0 or 1).
    pub delay: usize,
    /// Output saturation, V.
    pub saturation: f64,
}

impl Controller {
    /// EMPS defaults [P §2.2]: kp 160.18, kv 243.45, gτ 35.15, delay 0, ±10 V.
    pub const EMPS: Controller = Controller {
        kp: 160.18,
        kv: 243.45,
        gtau: 35.15,
        delay: 0,
        saturation: 10.0,
    };

    /// The unsaturated PD law for one sample.
    pub fn pd_law(&self, reference: f64, q: f64, q_prev2: f64, ts: f64) -> f64 {
        let velocity = (q - q_prev2) / (2.0 * ts);
        self.kv * (self.kp * (reference - q) - velocity)
    }
}

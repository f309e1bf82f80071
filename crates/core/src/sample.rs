//! What the measuring box records at one instant.

/// One sample of the box: specific force and angular rate in the ISO 8855 body frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Specific force, forward, m/s².
    pub ax: f64,
    /// Specific force, left, m/s².
    pub ay: f64,
    /// Specific force, up, m/s² (≈ +9.81 at rest).
    pub az: f64,
    /// Roll rate, rad/s.
    pub wx: f64,
    /// Pitch rate, rad/s (positive = nose down).
    pub wy: f64,
    /// Yaw rate, rad/s.
    pub wz: f64,
}

impl Sample {
    /// The six channels in log order `ax ay az wx wy wz`.
    pub fn channels(&self) -> [f64; 6] {
        [self.ax, self.ay, self.az, self.wx, self.wy, self.wz]
    }
}

/// Nominal sample rate of the box, Hz.
pub const SAMPLE_RATE_HZ: f64 = 100.0;

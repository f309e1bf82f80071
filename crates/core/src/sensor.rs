//! Sensor effects of a real measuring box: misalignment, gyro bias, noise, engine vibration, range limits
//! and 16-bit quantisation, all reproducible from a seed.

use crate::error::{in_range, non_negative, positive, Result};
use crate::math::{cos, sin};
use crate::rng::Rng;
use crate::sample::Sample;

/// How the box distorts the true motion.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields, default))]
pub struct SensorModel {
    /// Mounting misalignment `[roll, pitch, yaw]`, rad.
    pub misalignment_rad: [f64; 3],
    /// Constant gyro bias `[wx, wy, wz]`, rad/s.
    pub gyro_bias_rad_s: [f64; 3],
    /// Standard deviation of the gyro noise, rad/s.
    pub gyro_noise_rad_s: f64,
    /// Standard deviation of the accelerometer noise, m/s².
    pub accel_noise_m_s2: f64,
    /// Amplitude of the engine vibration in the specific force, m/s².
    pub vibration_m_s2: f64,
    /// Frequency of the engine vibration, Hz.
    pub vibration_hz: f64,
    /// Gyro full scale (± this), rad/s; readings clip there.
    pub gyro_range_rad_s: f64,
    /// Accelerometer full scale (± this), m/s².
    pub accel_range_m_s2: f64,
    /// Resolution in bits over the full scale (0 = no quantisation).
    pub bits: u32,
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Default for SensorModel {
    /// A perfect box: no distortion at all.
    fn default() -> Self {
        Self::ideal()
    }
}

impl SensorModel {
    /// A perfect box.
    pub const fn ideal() -> Self {
        Self {
            misalignment_rad: [0.0; 3],
            gyro_bias_rad_s: [0.0; 3],
            gyro_noise_rad_s: 0.0,
            accel_noise_m_s2: 0.0,
            vibration_m_s2: 0.0,
            vibration_hz: 25.0,
            gyro_range_rad_s: 4.363_323_129_985_824, // 250 °/s
            accel_range_m_s2: 4.0 * crate::math::G,
            bits: 0,
            seed: 0,
        }
    }

    /// A box drawn from the operating envelope: up to ±2° misalignment, gyro bias up to
    /// ±0.01 rad/s, gyro noise 0.005–0.01 rad/s, accelerometer noise 0.02–0.05 m/s², engine vibration,
    /// 16 bits. Everything follows from `seed`.
    pub fn envelope(seed: u64) -> Self {
        let mut r = Rng::fork(seed, 0x5E45);
        let deg = core::f64::consts::PI / 180.0;
        Self {
            misalignment_rad: [r.range(-2.0, 2.0) * deg, r.range(-2.0, 2.0) * deg, r.range(-2.0, 2.0) * deg],
            gyro_bias_rad_s: [r.range(-0.01, 0.01), r.range(-0.01, 0.01), r.range(-0.01, 0.01)],
            gyro_noise_rad_s: r.range(0.005, 0.01),
            accel_noise_m_s2: r.range(0.02, 0.05),
            vibration_m_s2: r.range(0.0, 0.1),
            vibration_hz: r.range(20.0, 45.0),
            bits: 16,
            seed,
            ..Self::ideal()
        }
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for a non-physical setting.
    pub fn validate(&self) -> Result<()> {
        for v in self.misalignment_rad {
            in_range("sensor.misalignment_rad", v, -0.2, 0.2, "must be within ±0.2 rad")?;
        }
        for v in self.gyro_bias_rad_s {
            in_range("sensor.gyro_bias_rad_s", v, -1.0, 1.0, "must be within ±1 rad/s")?;
        }
        non_negative("sensor.gyro_noise_rad_s", self.gyro_noise_rad_s)?;
        non_negative("sensor.accel_noise_m_s2", self.accel_noise_m_s2)?;
        non_negative("sensor.vibration_m_s2", self.vibration_m_s2)?;
        positive("sensor.vibration_hz", self.vibration_hz)?;
        positive("sensor.gyro_range_rad_s", self.gyro_range_rad_s)?;
        positive("sensor.accel_range_m_s2", self.accel_range_m_s2)?;
        in_range("sensor.bits", f64::from(self.bits), 0.0, 32.0, "must be 0 (off) to 32")?;
        Ok(())
    }

    /// A stateful distorter for one run.
    pub fn start(&self) -> SensorState {
        let [r, p, y] = self.misalignment_rad;
        // Rotation from body to box axes, R = Rz(y)·Ry(p)·Rx(r), transposed (box sees body vectors).
        let (sr, cr, sp, cp, sy, cy) = (sin(r), cos(r), sin(p), cos(p), sin(y), cos(y));
        let rot = [
            [cy * cp, sy * cp, -sp],
            [cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr],
            [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr],
        ];
        let phase = Rng::fork(self.seed, 0xF1B).range(0.0, 2.0 * core::f64::consts::PI);
        SensorState { model: *self, rot, rng: Rng::fork(self.seed, 0x0004_015E), phase }
    }
}

/// A [`SensorModel`] running over one log.
#[derive(Clone, Debug)]
pub struct SensorState {
    model: SensorModel,
    rot: [[f64; 3]; 3],
    rng: Rng,
    phase: f64,
}

crate::vector::dispatch! {
    /// [`SensorState::apply`], compiled for the processor's vector width: there, rounding to the converter's
    /// resolution is an instruction, not a call (the same bits on either path).
    pub(crate) fn apply_in_vectors(state: &mut SensorState, s: &Sample) -> Sample {
        state.apply(s)
    }
}

impl SensorState {
    /// Distorts one true sample.
    #[inline(always)]
    pub fn apply(&mut self, s: &Sample) -> Sample {
        let m = &self.model;
        let rotate = |v: [f64; 3], r: &[[f64; 3]; 3]| -> [f64; 3] {
            core::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
        };
        let mut a = rotate([s.ax, s.ay, s.az], &self.rot);
        let mut w = rotate([s.wx, s.wy, s.wz], &self.rot);
        let vib = m.vibration_m_s2 * sin(2.0 * core::f64::consts::PI * m.vibration_hz * s.t + self.phase);
        a[0] += 0.3 * vib;
        a[2] += vib;
        for v in &mut a {
            if m.accel_noise_m_s2 > 0.0 {
                *v += m.accel_noise_m_s2 * self.rng.normal();
            }
            *v = quantise(*v, m.accel_range_m_s2, m.bits);
        }
        for (i, v) in w.iter_mut().enumerate() {
            *v += m.gyro_bias_rad_s[i];
            if m.gyro_noise_rad_s > 0.0 {
                *v += m.gyro_noise_rad_s * self.rng.normal();
            }
            *v = quantise(*v, m.gyro_range_rad_s, m.bits);
        }
        Sample { t: s.t, ax: a[0], ay: a[1], az: a[2], wx: w[0], wy: w[1], wz: w[2] }
    }
}

/// Clips to `±range` and rounds to the resolution of a `bits`-bit converter.
#[inline(always)]
fn quantise(v: f64, range: f64, bits: u32) -> f64 {
    let v = v.clamp(-range, range);
    if bits == 0 {
        return v;
    }
    let lsb = 2.0 * range / (1u64 << bits.min(32)) as f64;
    crate::math::round(v / lsb) * lsb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_box_is_transparent() {
        let s = Sample { t: 0.3, ax: 0.1, ay: -0.2, az: 9.8, wx: 0.01, wy: -0.2, wz: 0.0 };
        assert_eq!(SensorModel::ideal().start().apply(&s), s);
    }

    #[test]
    fn envelope_box_is_reproducible_and_bounded() {
        let m = SensorModel::envelope(3);
        m.validate().unwrap();
        assert!(m.misalignment_rad.iter().all(|v| v.abs() <= 2.0_f64.to_radians()));
        let s = Sample { t: 0.0, ax: 0.0, ay: 0.0, az: 9.81, wx: 0.0, wy: 0.0, wz: 0.0 };
        let a = m.start().apply(&s);
        let b = m.start().apply(&s);
        assert_eq!(a, b);
        assert!((a.az - 9.81).abs() < 0.3);
        // Gyro at rest reads bias + noise only.
        assert!(a.wy.abs() < 0.05);
    }

    #[test]
    fn clipping_at_full_scale() {
        let m = SensorModel { bits: 16, ..SensorModel::ideal() };
        let s = Sample { wy: 10.0, ..Sample::default() };
        let out = m.start().apply(&s);
        assert!((out.wy - m.gyro_range_rad_s).abs() < 1e-3);
    }
}

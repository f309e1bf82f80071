//! The method's settings and where the box is assumed to sit.

use crate::sample::SAMPLE_RATE_HZ;

/// Settings of the method. The defaults are the documented method; change them only for research.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields, default))]
pub struct CriterionConfig {
    /// Distance travelled from an axle's arrival that counts as its excitation, m (standard bump 0.5 m plus
    /// the tire's enveloping reach on both sides).
    pub excitation_distance_m: f64,
    /// Length of the rear oscillation range, s.
    pub rear_oscillation_s: f64,
    /// Upper end of the band searched for ESD maxima, Hz.
    pub max_frequency_hz: f64,
    /// Zero-padded range length, samples (power of two).
    pub padded_samples: usize,
    /// Slowest crossing the method accepts, km/h.
    pub min_speed_kmh: f64,
    /// Fastest crossing the method accepts, km/h.
    pub max_speed_kmh: f64,
    /// Quiet approach window for bias and noise, s.
    pub quiet_s: f64,
    /// Distance before the wheel centre reaches the bump's leading edge at which the detected kick happens
    /// (the tire reaches ahead of its centre), m.
    pub onset_lead_m: f64,
    /// Delay of the detected kick behind the physical one (smoothing and differencing), s.
    pub onset_delay_s: f64,
    /// Where the box sits along the car: this share of the wheelbase behind the front axle (see
    /// [`BOX_BEHIND_FRONT_AXLE_SHARE`]).
    pub box_behind_front_axle_share: f64,
    /// Where the box sits across the car: this far left of the centre line, m; negative on the right (see
    /// [`BOX_LATERAL_OFFSET_M`]: a right-hand-drive car's box behind the driver is at about −0.33 m).
    pub box_left_of_centre_m: f64,
}

impl CriterionConfig {
    /// The body's front and rear end, ahead of and behind the box along the car, m (front negative): the
    /// levers `x` of their vertical accelerations `az + x·dwy/dt` (nose-down pitch lowers the front).
    pub fn end_levers_m(&self, wheelbase_m: f64) -> [f64; 2] {
        let share = self.box_behind_front_axle_share;
        [-share * wheelbase_m, (1.0 - share) * wheelbase_m]
    }

    /// These settings with the box on the right of the centre line (`right`) or on its left, at the same
    /// distance from it.
    #[must_use]
    pub fn with_box_on_the_right(self, right: bool) -> Self {
        let d = self.box_left_of_centre_m.abs();
        Self { box_left_of_centre_m: if right { -d } else { d }, ..self }
    }
}

impl Default for CriterionConfig {
    fn default() -> Self {
        Self {
            excitation_distance_m: 0.75,
            rear_oscillation_s: 2.5,
            max_frequency_hz: 5.0,
            padded_samples: 512,
            min_speed_kmh: 5.0,
            max_speed_kmh: 15.0,
            quiet_s: 0.5,
            // Calibrated by least squares on simulated standard-bump crossings of the example car at
            // 5.3–11.7 km/h (crates/core/examples/detection_study.rs): residual within ±1 sample.
            onset_lead_m: 0.058,
            onset_delay_s: 0.025,
            box_behind_front_axle_share: BOX_BEHIND_FRONT_AXLE_SHARE,
            box_left_of_centre_m: BOX_LATERAL_OFFSET_M,
        }
    }
}

/// Where the box is assumed to sit by default ([`CriterionConfig::box_behind_front_axle_share`]): this share
/// of the wheelbase behind the front axle (the floor behind the
/// driver's seat, 0.55–0.75 in the operating envelope). It places the body's two ends, whose vertical
/// accelerations `az ∓ x·dwy/dt` separate what each axle does from what the other one does.
pub const BOX_BEHIND_FRONT_AXLE_SHARE: f64 = 0.65;

/// Where the box is assumed to sit across the car by default ([`CriterionConfig::box_left_of_centre_m`]):
/// this far left of the centre line, m (behind the driver's seat of a left-hand-drive car; 0.2–0.45 m in
/// the operating envelope).
pub const BOX_LATERAL_OFFSET_M: f64 = 0.33;

impl CriterionConfig {
    /// Samples of the quiet approach ([`CriterionConfig::quiet_s`]) at 100 Hz.
    pub fn quiet_samples(&self) -> usize {
        (self.quiet_s * SAMPLE_RATE_HZ) as usize
    }
}

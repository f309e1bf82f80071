//! Why a log cannot be judged: the criterion refuses rather than guesses.

use crate::math::G;

/// What a refusal of the rear arrival asks for: a drive that pairs the axles, which every refused car of the
/// re-drive study got (`docs/validation.md`, Refusals).
const REDRIVE: &str = "drive again square on at 7–9 km/h";

/// Why a log cannot be judged. Refusing is always better than guessing.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    /// Fewer samples than a crossing needs.
    #[error("the log is too short ({got_s:.2} s) to hold a crossing")]
    TooShort {
        /// Length of the log, s.
        got_s: f64,
    },
    /// More samples than the evaluator was set up for.
    #[error("the log has {samples} samples, more than the {max} this evaluator holds")]
    TooLong {
        /// Samples in the log.
        samples: usize,
        /// Capacity.
        max: usize,
    },
    /// The wheelbase is missing or not physical.
    #[error("the wheelbase {wheelbase_m} m is outside {}–{} m", super::MIN_WHEELBASE_M, super::MAX_WHEELBASE_M)]
    BadWheelbase {
        /// Wheelbase given, m.
        wheelbase_m: f64,
    },
    /// The pitch rate moves before the crossing: no quiet approach to take the bias from.
    #[error(
        "no quiet approach: pitch-rate noise {noise_rad_s:.3} rad/s in the first {window_s} s (needs < 0.05){}",
        noisy_approach_hint(*noise_rad_s)
    )]
    NoisyApproach {
        /// Standard deviation of the pitch rate in the approach window, rad/s.
        noise_rad_s: f64,
        /// Length of that window, s.
        window_s: f64,
    },
    /// No front-axle crossing found.
    #[error("no crossing found: the pitch rate never shows the nose-up excursion of a front axle climbing a bump")]
    NoCrossing,
    /// No crossing in `wy`, but one in `wx`: the box is turned about its z axis.
    #[error(
        "no crossing in the pitch rate `wy`, but one in the roll rate `wx`: the box is turned about its z axis; mount it \
         with x forward and y to the left, or map the columns (--columns)"
    )]
    CrossingInRollAxis,
    /// The first excursion is nose-down: axes inverted, or the car reversed over the bump.
    #[error("the first pitch excursion is nose-down: is the box's pitch axis inverted, or did the car reverse?")]
    WrongDirection,
    /// The front axle was found but not the rear axle. A drive again square on finds it (the re-drive study in
    /// `docs/validation.md`).
    #[error("only one axle found: no rear-axle crossing within the wheelbase's time window; {REDRIVE}")]
    OnlyOneAxle,
    /// The crossing speed is outside the method's range: too slow or too fast.
    #[error(
        "{}: {speed_kmh:.1} km/h, where the method judges {min_kmh}–{max_kmh} km/h; {REDRIVE}",
        if speed_kmh < min_kmh { "too slow" } else { "too fast" }
    )]
    SpeedOutOfRange {
        /// Detected speed, km/h.
        speed_kmh: f64,
        /// Lower bound, km/h.
        min_kmh: f64,
        /// Upper bound, km/h.
        max_kmh: f64,
    },
    /// The log ends before the rear axle's oscillation range does.
    #[error(
        "truncated: the rear axle's oscillation range needs the log to run to {needed_s:.2} s, it ends at {got_s:.2} s"
    )]
    Truncated {
        /// Time the log would need to reach, s.
        needed_s: f64,
        /// Time it reaches, s.
        got_s: f64,
    },
    /// A pushed sample breaks the rules a log's rows keep ([`crate::log::rules`]): a stream is checked sample
    /// by sample as a file is read.
    #[error("sample {index} of the stream: {fault}")]
    BadSample {
        /// 0-based index of the sample among those pushed.
        index: usize,
        /// What is wrong with it.
        fault: crate::log::rules::SampleFault,
    },
    /// A single sample of a channel far off its neighbours: more than a car body can move in 10 ms (see
    /// [`SPIKE_RAD_S`], [`SPIKE_M_S2`]); a loose cable or a faulty box.
    #[error(
        "a spike in `{channel}` at {t_s:.2} s ({value:.3}, its neighbours about {neighbours:.3}): no car body moves \
         like that between two samples; check the box and its cable, then drive again"
    )]
    Spike {
        /// The channel.
        channel: &'static str,
        /// When, s.
        t_s: f64,
        /// The sample's value.
        value: f64,
        /// The mean of its two neighbours.
        neighbours: f64,
    },
    /// A channel holds its extreme for several samples ([`super::gate::PLATEAU_SAMPLES`]): a sensor at the end of
    /// its range, whose clipped peaks would change the verdict.
    #[error(
        "`{channel}` is clipped: it holds {value:.3} for {samples} samples from {t_s:.2} s, the end of the sensor's \
         range; set the box to a wider range (±2 g, ±250 °/s or more) and drive again"
    )]
    Clipped {
        /// The channel.
        channel: &'static str,
        /// The value it holds.
        value: f64,
        /// Where the plateau starts, s.
        t_s: f64,
        /// Its length, samples.
        samples: usize,
    },
    /// The accelerometer at rest does not read +g along z: a log in g, a unit option applied twice, a box
    /// mounted z-down or upside down.
    #[error("az reads {az_m_s2:.2} at rest, where an upright box in m/s² reads +9.81: {}", at_rest_hint(*az_m_s2))]
    AccelerometerAtRest {
        /// Mean `az` over the quiet approach, m/s² as read.
        az_m_s2: f64,
    },
}

/// A box's gyro noise, rad/s: the envelope's is 0.005–0.01; this band leaves room either side.
const GYRO_NOISE_RAD_S: (f64, f64) = (0.002, 0.03);

/// What a noisy approach suggests: a gyro in deg/s read as rad/s has a box's noise times 180/π; otherwise the
/// car was moving before the bump.
fn noisy_approach_hint(noise_rad_s: f64) -> &'static str {
    let as_deg = noise_rad_s.to_radians();
    if (GYRO_NOISE_RAD_S.0..=GYRO_NOISE_RAD_S.1).contains(&as_deg) {
        "; that is a box's noise in deg/s: pass --gyro-unit deg/s (Python: gyro_unit=\"deg/s\")"
    } else {
        "; roll steadily towards the bump, and fix the box firmly"
    }
}

/// A gyro sample this far (rad/s) from the mean of its two neighbours is a spike: 1.5 rad/s in 10 ms is a body
/// acceleration of 150 rad/s², where 300 random crossings of the envelope's corners (`vdamp simulate --random 300
/// --seed 99`) stay below 0.2 rad/s (roll), 0.12 (pitch).
pub const SPIKE_RAD_S: f64 = 1.5;

/// An accelerometer sample this far (m/s²) from the mean of its neighbours is a spike: about 10 g, where the same
/// crossings' bump impacts stay below 20 m/s² (`az`).
pub const SPIKE_M_S2: f64 = 100.0;

/// The share of g the accelerometer at rest may miss it by (a station's slope and the box's tilt take a few per
/// cent; the faults it tells apart are factors of 10 or a sign).
pub const AT_REST_TOLERANCE: f64 = 0.15;

/// Whether `az` at rest is gravity as an upright box in m/s² reads it.
pub fn az_at_rest_is_gravity(az_m_s2: f64) -> bool {
    near(az_m_s2, G)
}

fn near(x: f64, target: f64) -> bool {
    (x / target - 1.0).abs() <= AT_REST_TOLERANCE
}

/// What to do about an accelerometer that reads `az_m_s2` at rest.
fn at_rest_hint(az_m_s2: f64) -> &'static str {
    if near(az_m_s2, 1.0) {
        "the log is in g; pass --accel-unit g (Python: accel_unit=\"g\")"
    } else if near(az_m_s2, G * G) {
        "the log is in m/s² already; leave out --accel-unit g"
    } else if near(-az_m_s2, G) {
        "the box's z axis points down: mount the box upright (z up), or it is upside down"
    } else {
        "check the accelerometer's units and which axis is z"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_accelerometer_at_rest_names_what_is_wrong() {
        let message = |az: f64| Refusal::AccelerometerAtRest { az_m_s2: az }.to_string();
        assert!(az_at_rest_is_gravity(9.81) && az_at_rest_is_gravity(9.81 * 0.9) && !az_at_rest_is_gravity(7.5));
        assert!(message(1.0).contains("pass --accel-unit g"), "{}", message(1.0));
        assert!(message(G * G).contains("leave out --accel-unit g"), "{}", message(G * G));
        assert!(message(-9.8).contains("mount the box upright"), "{}", message(-9.8));
        assert!(message(0.2).contains("check the accelerometer's units"), "{}", message(0.2));
        assert!(message(1.0).starts_with("az reads 1.00 at rest"), "{}", message(1.0));
        let noisy = |noise: f64| Refusal::NoisyApproach { noise_rad_s: noise, window_s: 0.5 }.to_string();
        assert!(noisy(0.008_f64.to_degrees()).contains("pass --gyro-unit deg/s"), "{}", noisy(0.46));
        assert!(noisy(0.08).contains("roll steadily"), "{}", noisy(0.08));
    }
}

//! The pitch-ESD damper criterion: detection of the two axle crossings, the four ranges, their energy
//! spectral densities, the criterion per axle and the verdict; in batch ([`Evaluator::evaluate`]) and
//! streaming ([`StreamingEvaluator::push`]) form.
//!
//! Method (the paper's, with the gaps filled and documented):
//! 1. Gyro bias and noise from the quiet approach (the first `quiet_s` of the log).
//! 2. Front axle: the first sustained nose-up excursion of the (5-sample smoothed, bias-free) pitch rate
//!    locates it; the instant is the kick of the floor's vertical jerk (smoothed `az`) at that excursion.
//! 3. Rear axle: in the window the wheelbase allows (from the front wheels' swing off the bump, and no
//!    sooner than 1.25 × the fastest accepted speed allows, to the slowest accepted speed), the first kick
//!    of the floor (its jerk above the body modes, [`HighPass`] at 4 Hz) that comes with a rise of the body's
//!    rear, jerks the rear end at least half as hard as the front end, and reaches 15 % of the window's
//!    strongest. Logs without `az` fall back to tangent onsets of the
//!    pitch rate (less precise).
//! 4. Speed = wheelbase / time between the onsets; both instants are moved by
//!    `onset_lead_m / speed − onset_delay_s` to the moment the wheel centres are above the bump's leading
//!    edge (calibrated on simulated standard-bump crossings; see [`CriterionConfig::onset_lead_m`]).
//! 5. Ranges: front excitation `[t_f, t_f + D/v)`, front oscillation `[t_f + D/v, t_r)`, rear excitation
//!    `[t_r, t_r + D/v)`, rear oscillation `[t_r + D/v, t_r + D/v + T)` with `D = excitation_distance_m`,
//!    `T = rear_oscillation_s`. Each is zero-padded to `padded_samples` (512 = 5.12 s at 100 Hz).
//! 6. ESD `|Δt·X(f)|²`, maxima up to `max_frequency_hz`; `K = max ESD(oscillation) / max ESD(excitation) ·
//!    (l / 1 m)⁴` per axle, compared with the axle's limit.
//!
//! Everything after [`Evaluator::new`] runs in buffers allocated there: no heap allocation on the
//! evaluation path.

use alloc::vec::Vec;

use crate::sample::{Sample, SAMPLE_RATE_HZ};
use crate::signal::{BandPass, EsdPlan, HighPass, NARROW_DECIMATION};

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
    #[error("the wheelbase {wheelbase_m} m is outside 1.5–4.5 m")]
    BadWheelbase {
        /// Wheelbase given, m.
        wheelbase_m: f64,
    },
    /// The pitch rate moves before the crossing: no quiet approach to take the bias from.
    #[error("no quiet approach: pitch-rate noise {noise_rad_s:.3} rad/s in the first {window_s} s (needs < 0.05)")]
    NoisyApproach {
        /// Standard deviation of the pitch rate in the approach window, rad/s.
        noise_rad_s: f64,
        /// Length of that window, s.
        window_s: f64,
    },
    /// No front-axle crossing found.
    #[error("no crossing found: the pitch rate never shows the nose-up excursion of a front axle climbing a bump")]
    NoCrossing,
    /// The first excursion is nose-down: axes inverted, or the car reversed over the bump.
    #[error("the first pitch excursion is nose-down: is the box's pitch axis inverted, or did the car reverse?")]
    WrongDirection,
    /// The front axle was found but not the rear axle.
    #[error("only one axle found: no rear-axle crossing within the wheelbase's time window")]
    OnlyOneAxle,
    /// The crossing speed is outside the method's range.
    #[error("speed {speed_kmh:.1} km/h is outside the method's {min_kmh}–{max_kmh} km/h")]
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
}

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
            max_speed_kmh: 12.0,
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

/// Number of features of the combined method.
pub const FEATURES: usize = 2 * AXLE_FEATURES + 4 + FLOOR_FEATURES;

/// The windows of the floor's spectrum ([`Evaluation::floor_band_energies`]), around the detected ranges:
/// the front excitation (from 0.1 s before it to 0.2 s after), the front's free motion until the rear
/// wheels arrive, the rear excitation (likewise widened), then 0.2–1.2 s and 1.2–2.2 s after it; then the
/// first two again, of the body's front end: the vertical acceleration `az + x·dwy/dt` at the front lever of
/// [`CriterionConfig::end_levers_m`]. The box behind the driver sits near the point the front wheels' climb
/// moves least (the climb lifts the body and pitches it nose-up about a point behind its centre), so the
/// floor shows the front's motion faintly and the front end shows it whole. Prototype cross-validation on the
/// development set and seed 555's 3000 (logistic regression, 5 folds, three fold seeds): worn axles passed
/// at the intact ones' 99.5 % quantile fell from 14 to 8 (front) and from 51 to 40 (rear) with these two
/// windows; with all five windows at their own axle's end instead of the box, they rose to 36 and 84. Last,
/// the body's rear end in the front's free window and its front end in the rear's free window (0.2–1.2 s
/// after the rear excitation): an oil-empty end keeps swinging while the other axle's evidence is read, and
/// the box mixes that swing with the other end's own motion. The intact axles the combined method failed
/// were nearly all such: a stiff, weakly damped car's (1.6–1.8 Hz, ζ 0.20–0.25) with the other axle worn.
/// On the development set and the 3000, default sweeps of seeds 1 / 2 / 3 cost 56 / 93 / 73 with these two
/// windows against 57 / 99 / 84 without (10 × false fails + false passes).
pub const FLOOR_WINDOW_NAMES: [&str; FLOOR_WINDOWS] = [
    "front_excitation",
    "front_free",
    "rear_excitation",
    "rear_free",
    "rear_late",
    "front_end_excitation",
    "front_end_free",
    "rear_end_front_free",
    "front_end_rear_free",
];

/// Number of windows of the floor's spectrum.
pub const FLOOR_WINDOWS: usize = 9;

/// The octave bands of the floor's spectrum, Hz (`[lo, hi)`): the body modes in the first three, the
/// wheels' climb and hop above. While its wheels climb, an intact damper passes more of their fast motion
/// above 4 Hz to the body (its force grows with the speed of the stroke); afterwards an oil-empty one leaves
/// its end swinging in the body modes and its wheels' hop (8–16 Hz) ringing, which the spring passes on.
/// A suspension friction blurs each of these differently, which is why the model reads them all.
pub const FLOOR_BANDS_HZ: [(f64, f64); 6] = [(0.3, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 8.0), (8.0, 16.0), (16.0, 30.0)];

/// Transform length of the floor's spectrum, samples: 2.56 s at 100 Hz, longer than any window of a crossing
/// in the operating envelope (the longest, the front's free motion, takes 2 s at 5.5 km/h and 3.1 m).
pub const FLOOR_SAMPLES: usize = 256;

/// A band energy below this, (m/s²)²·s, counts as this (the logarithm of an empty band stays finite).
pub const FLOOR_ENERGY_FLOOR: f64 = 1e-12;

/// Number of features of one axle.
pub const AXLE_FEATURES: usize = 12;

/// Names of the combined method's features of a crossing, in order: twelve of the front axle, the same twelve
/// of the rear axle, the four products of the front's and the rear's ln K and end free ratio, then the
/// floor's band energies ([`Evaluation::floor_band_energies`], window by window). The products let the
/// model read one axle's evidence in the light of the other's: behind a worn front axle the body still
/// swings when the rear wheels climb, which makes the rear's ratios look damped.
pub const FEATURE_NAMES: [&str; FEATURES] = concat_names(BASE_FEATURE_NAMES, FLOOR_FEATURE_NAMES);

/// The first [`FEATURE_NAMES`]: the axles' evidence and the products.
const BASE_FEATURE_NAMES: [&str; FEATURES - FLOOR_FEATURES] = [
    "front_ln_k",
    "front_heave_decay",
    "front_end_free_ratio",
    "front_end_late_ratio",
    "front_end_damping",
    "front_ln_end_frequency_hz",
    "front_end_swing_1",
    "front_end_swing_2",
    "front_end_swing_3",
    "front_end_drop_ratio",
    "front_end_rebound_ratio",
    "front_end_rebound_s",
    "rear_ln_k",
    "rear_heave_decay",
    "rear_end_free_ratio",
    "rear_end_late_ratio",
    "rear_end_damping",
    "rear_ln_end_frequency_hz",
    "rear_end_swing_1",
    "rear_end_swing_2",
    "rear_end_swing_3",
    "rear_end_drop_ratio",
    "rear_end_rebound_ratio",
    "rear_end_rebound_s",
    "front_ln_k*rear_ln_k",
    "front_ln_k*rear_end_free_ratio",
    "front_end_free_ratio*rear_ln_k",
    "front_end_free_ratio*rear_end_free_ratio",
];

/// Number of the floor's band energies ([`Evaluation::floor_band_energies`]).
pub const FLOOR_FEATURES: usize = FLOOR_WINDOWS * FLOOR_BANDS_HZ.len();

/// Names of the floor's band energies, window by window: `ln_floor_<window>_<lo>_<hi>_hz` (the last
/// [`FEATURE_NAMES`], and the last columns of the sweep's `crossings.csv`).
pub const FLOOR_FEATURE_NAMES: [&str; FLOOR_FEATURES] = [
    "ln_floor_front_excitation_0.3_1_hz",
    "ln_floor_front_excitation_1_2_hz",
    "ln_floor_front_excitation_2_4_hz",
    "ln_floor_front_excitation_4_8_hz",
    "ln_floor_front_excitation_8_16_hz",
    "ln_floor_front_excitation_16_30_hz",
    "ln_floor_front_free_0.3_1_hz",
    "ln_floor_front_free_1_2_hz",
    "ln_floor_front_free_2_4_hz",
    "ln_floor_front_free_4_8_hz",
    "ln_floor_front_free_8_16_hz",
    "ln_floor_front_free_16_30_hz",
    "ln_floor_rear_excitation_0.3_1_hz",
    "ln_floor_rear_excitation_1_2_hz",
    "ln_floor_rear_excitation_2_4_hz",
    "ln_floor_rear_excitation_4_8_hz",
    "ln_floor_rear_excitation_8_16_hz",
    "ln_floor_rear_excitation_16_30_hz",
    "ln_floor_rear_free_0.3_1_hz",
    "ln_floor_rear_free_1_2_hz",
    "ln_floor_rear_free_2_4_hz",
    "ln_floor_rear_free_4_8_hz",
    "ln_floor_rear_free_8_16_hz",
    "ln_floor_rear_free_16_30_hz",
    "ln_floor_rear_late_0.3_1_hz",
    "ln_floor_rear_late_1_2_hz",
    "ln_floor_rear_late_2_4_hz",
    "ln_floor_rear_late_4_8_hz",
    "ln_floor_rear_late_8_16_hz",
    "ln_floor_rear_late_16_30_hz",
    "ln_floor_front_end_excitation_0.3_1_hz",
    "ln_floor_front_end_excitation_1_2_hz",
    "ln_floor_front_end_excitation_2_4_hz",
    "ln_floor_front_end_excitation_4_8_hz",
    "ln_floor_front_end_excitation_8_16_hz",
    "ln_floor_front_end_excitation_16_30_hz",
    "ln_floor_front_end_free_0.3_1_hz",
    "ln_floor_front_end_free_1_2_hz",
    "ln_floor_front_end_free_2_4_hz",
    "ln_floor_front_end_free_4_8_hz",
    "ln_floor_front_end_free_8_16_hz",
    "ln_floor_front_end_free_16_30_hz",
    "ln_floor_rear_end_front_free_0.3_1_hz",
    "ln_floor_rear_end_front_free_1_2_hz",
    "ln_floor_rear_end_front_free_2_4_hz",
    "ln_floor_rear_end_front_free_4_8_hz",
    "ln_floor_rear_end_front_free_8_16_hz",
    "ln_floor_rear_end_front_free_16_30_hz",
    "ln_floor_front_end_rear_free_0.3_1_hz",
    "ln_floor_front_end_rear_free_1_2_hz",
    "ln_floor_front_end_rear_free_2_4_hz",
    "ln_floor_front_end_rear_free_4_8_hz",
    "ln_floor_front_end_rear_free_8_16_hz",
    "ln_floor_front_end_rear_free_16_30_hz",
];

/// `a` followed by `b` (for constant tables of names).
pub(crate) const fn concat_names<const A: usize, const B: usize, const N: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; N] {
    assert!(A + B == N, "the lengths must add up");
    let mut out = [""; N];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// The worn cases the combined method tells from an intact car, in order: front axle, rear axle, both.
pub const WORN_CASES: [&str; 3] = ["front_oil_empty", "rear_oil_empty", "both_oil_empty"];

/// The combined method's model: [`crate::network::Network`]s of the four cases (intact, and the
/// [`WORN_CASES`]) on a crossing's standardised features `(feature − mean) / scale`, each fitted by
/// [`crate::sweep`] on the sweep's crossings without one fifth of its parameter sets. An axle's score is its
/// log-odds of being worn (the cases that include it against the others), averaged over the networks, minus
/// its threshold; it fails when its score is above 0.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct CombinedModel {
    /// Feature means of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "feature_values"))]
    pub mean: [f64; FEATURES],
    /// Feature standard deviations of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "feature_values"))]
    pub scale: [f64; FEATURES],
    /// The networks whose log-odds are averaged (at least one).
    pub networks: Vec<crate::network::Network>,
    /// `[front, rear]` log-odds above which the axle fails.
    pub thresholds: [f64; 2],
}

/// (De)serialises a model's per-feature values as a list (serde's own arrays stop at 32 elements).
#[cfg(feature = "serde")]
mod feature_values {
    use super::FEATURES;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(values: &[f64; FEATURES], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; FEATURES], D::Error> {
        let values = alloc::vec::Vec::<f64>::deserialize(d)?;
        let len = values.len();
        values.try_into().map_err(|_| D::Error::invalid_length(len, &"one value per feature (FEATURE_NAMES)"))
    }
}

impl CombinedModel {
    /// The features standardised as the networks read them.
    pub fn standardised(&self, features: &[f64; FEATURES]) -> [f64; FEATURES] {
        core::array::from_fn(|i| (features[i] - self.mean[i]) / self.scale[i])
    }

    /// The log-odds `[front, rear]` of each axle being worn, before the thresholds (NaN without networks).
    pub fn log_odds(&self, features: &[f64; FEATURES]) -> [f64; 2] {
        crate::network::mean_axle_log_odds(self.networks.iter(), &self.standardised(features))
    }

    /// The scores `[front, rear]`: log-odds minus thresholds (an axle fails above 0).
    pub fn scores(&self, features: &[f64; FEATURES]) -> [f64; 2] {
        let [f, r] = self.log_odds(features);
        [f - self.thresholds[0], r - self.thresholds[1]]
    }

    /// Heap bytes the model holds.
    pub fn heap_bytes(&self) -> usize {
        self.networks.capacity() * core::mem::size_of::<crate::network::Network>()
            + self.networks.iter().map(crate::network::Network::heap_bytes).sum::<usize>()
    }
}

/// How the verdict is reached from a crossing's evidence.
// The model's standardisation is about a kilobyte held once per evaluator (its networks are on the heap);
// boxing it would allocate for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// The paper's criterion: an axle fails when its K exceeds its [`Limits`] value.
    PaperEsd,
    /// K combined with the motion of the body's two ends in a model of the four cases (see
    /// [`CombinedModel`], [`FEATURE_NAMES`]).
    Combined(CombinedModel),
}

impl Method {
    /// The name used in limit files and JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Method::PaperEsd => "paper_esd",
            Method::Combined(_) => "combined",
        }
    }
}

/// The combined method's features of a crossing from its two axles' results and the floor's band energies,
/// in [`FEATURE_NAMES`] order. Values are bounded (decays to 0–2, log ratios to ±10, damping ratios to
/// −1…1, frequencies floored at 0.1 Hz, energies at [`FLOOR_ENERGY_FLOOR`]) so that no single odd crossing dominates the model's scores. Needs the
/// evidence of `az`: without it the values are NaN and the method is not used (see [`Warnings`]).
pub fn features(
    front: &AxleResult,
    rear: &AxleResult,
    floor: &[[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS],
) -> [f64; FEATURES] {
    let of = |a: &AxleResult| {
        [
            crate::math::ln(a.k.clamp(1e-6, 1e12)),
            bounded(a.heave_decay, 0.0, 2.0),
            bounded(a.end_free_ratio, -10.0, 10.0),
            bounded(a.end_late_ratio, -10.0, 10.0),
            bounded(a.end_damping, -1.0, 1.0),
            crate::math::ln(a.end_frequency_hz.max(0.1)),
            bounded(a.end_swing_ratios[0], -10.0, 10.0),
            bounded(a.end_swing_ratios[1], -10.0, 10.0),
            bounded(a.end_swing_ratios[2], -10.0, 10.0),
            bounded(a.end_drop_ratio, -10.0, 10.0),
            bounded(a.end_rebound_ratio, -10.0, 10.0),
            bounded(a.end_rebound_s, 0.0, 2.0),
        ]
    };
    let (a, b) = (of(front), of(rear));
    let products = [a[0] * b[0], a[0] * b[2], a[2] * b[0], a[2] * b[2]];
    core::array::from_fn(|i| match i {
        _ if i < AXLE_FEATURES => a[i],
        _ if i < 2 * AXLE_FEATURES => b[i - AXLE_FEATURES],
        _ if i < 2 * AXLE_FEATURES + 4 => products[i - 2 * AXLE_FEATURES],
        _ => floor.as_flattened()[i - 2 * AXLE_FEATURES - 4],
    })
}

/// `x` clamped to `[lo, hi]`, NaN kept (a missing value must not pass for a bound).
fn bounded(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        x
    } else {
        x.clamp(lo, hi)
    }
}

/// Limit values of the criterion, one per axle: an axle fails when its K exceeds its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Limits {
    /// Front-axle limit of K.
    pub front: f64,
    /// Rear-axle limit of K.
    pub rear: f64,
}

/// The verdict on the dampers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum Condition {
    /// Both axles pass.
    Intact,
    /// The front axle fails.
    FrontDegraded,
    /// The rear axle fails.
    RearDegraded,
    /// Both axles fail.
    BothDegraded,
}

impl Condition {
    /// The snake_case name used in JSON and labels.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Intact => "intact",
            Condition::FrontDegraded => "front_degraded",
            Condition::RearDegraded => "rear_degraded",
            Condition::BothDegraded => "both_degraded",
        }
    }
}

/// The result for one axle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxleResult {
    /// Criterion value K.
    pub k: f64,
    /// Its limit.
    pub limit: f64,
    /// `k <= limit`.
    pub pass: bool,
    /// ESD maximum of the excitation range, (rad/s)²·s².
    pub excitation_esd_max: f64,
    /// Frequency of that maximum, Hz.
    pub excitation_peak_hz: f64,
    /// ESD maximum of the oscillation range.
    pub oscillation_esd_max: f64,
    /// Frequency of that maximum, Hz.
    pub oscillation_peak_hz: f64,
    /// Free decay of the pitch rate in the oscillation range: the mean ratio of successive half-cycle peaks
    /// (`exp(−πζ/√(1−ζ²))` for a linear oscillator of damping ratio ζ; 0 when it does not oscillate).
    pub pitch_decay: f64,
    /// The same for the floor's vertical acceleration.
    pub heave_decay: f64,
    /// The body's end above this axle (its vertical acceleration, band-passed to the body modes; see
    /// [`BOX_BEHIND_FRONT_AXLE_SHARE`]): ln of its RMS over the axle's oscillation range over its RMS over the
    /// axle's excitation range. NaN without `az`.
    pub end_free_ratio: f64,
    /// ln of the end's RMS over the late rear oscillation range (from [`LATE_START_S`] on) over its RMS over
    /// the axle's excitation range: how much of the motion the axle started is left at the end. NaN without
    /// `az`.
    pub end_late_ratio: f64,
    /// Damping ratio of the end's free oscillation in the axle's oscillation range (a second-order
    /// autoregressive fit; 1 when it does not oscillate). NaN without `az`.
    pub end_damping: f64,
    /// Natural frequency of that fit, Hz (0 when it does not oscillate). NaN without `az`.
    pub end_frequency_hz: f64,
    /// The end's swings after the excitation: ln of its largest excursion in each of the
    /// [`SWING_WINDOWS_S`] after the axle's excitation range over its largest in the excitation range (and
    /// [`SWING_EXCITATION_TAIL_S`] past it), in the band up to [`SWING_BAND_HI_HZ`]. A damper takes most
    /// of the first swing out; a friction alone, only a fixed amount per swing. NaN without `az`.
    pub end_swing_ratios: [f64; 3],
    /// The end's climb and what follows it, in the band up to [`CLIMB_BAND_HI_HZ`] (see
    /// [`CLIMB_SEARCH_S`]): ln of the deepest drop after the climb's peak over that peak. An intact damper
    /// pulls the body down hard while its wheel drops off the bump (rebound, the stiff direction); a friction
    /// pulls with the same force both ways. NaN without `az`.
    pub end_drop_ratio: f64,
    /// ln of the rebound after that drop (the end's highest acceleration) over the drop's depth. NaN without
    /// `az`.
    pub end_rebound_ratio: f64,
    /// Time from the axle's arrival to that rebound's peak, s: a damper's force leads the spring's, so an
    /// intact end rebounds earlier. NaN without `az`.
    pub end_rebound_s: f64,
    /// The combined method's score (the axle fails above 0); `None` under the paper's method.
    pub score: Option<f64>,
}

/// A time range `[start_s, end_s)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Range {
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
}

/// Detected instants and the four ranges.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Instants {
    /// Front axle reaches the bump, s.
    pub front_axle_s: f64,
    /// Rear axle reaches the bump, s.
    pub rear_axle_s: f64,
    /// Front excitation range.
    pub front_excitation: Range,
    /// Front oscillation range.
    pub front_oscillation: Range,
    /// Rear excitation range.
    pub rear_excitation: Range,
    /// Rear oscillation range.
    pub rear_oscillation: Range,
}

/// Non-fatal observations about a crossing: independent flags, serialised as such.
#[allow(clippy::struct_excessive_bools)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Warnings {
    /// Speed outside the nominal 7–9 km/h (but inside the accepted range).
    pub speed_outside_nominal: bool,
    /// The gyro bias is larger than a healthy box's ±0.01 rad/s.
    pub large_gyro_bias: bool,
    /// The log's speed column and wheelbase / time between the axles differ by more than 10 %.
    pub speed_column_disagrees: bool,
    /// The log ends inside the rear oscillation range (but after [`SHORTENED_FRACTION`] of it).
    pub rear_oscillation_shortened: bool,
    /// The combined method was asked for but the log has no `az`, which its evidence needs: the paper's
    /// criterion (K against the limits) judged instead.
    pub paper_method_without_az: bool,
}

/// Share of the window's strongest floor kick that the front wheels' first kick must reach.
const FIRST_KICK_SHARE: f64 = 0.3;

/// The rear wheels' kick is the floor's jerk above this frequency, Hz: the upper edge of the body modes
/// ([`BODY_BAND_HZ`]). Chosen on the development set (`vdamp simulate --random 800 --seed 77`): the raw
/// jerk misplaced 76 of its 800 rear arrivals by more than 0.1 s, a high-pass at 2.5 / 3 / 4 / 5 Hz
/// 56 / 53 / 51 / –; on 3000 more crossings (seed 555) the raw jerk misplaced 297, 3 / 3.5 / 4 / 5 Hz
/// 225 / 218 / 217 / 225.
const KICK_HIGH_PASS_HZ: f64 = BODY_BAND_HZ.1;

/// Share of the window's strongest climb score that the rear wheels' climb must reach.
const REAR_KICK_SHARE: f64 = 0.15;

/// Where the box is assumed to sit by default ([`CriterionConfig::box_behind_front_axle_share`]): this share
/// of the wheelbase behind the front axle (the floor behind the
/// driver's seat, 0.55–0.75 in the operating envelope). It places the body's two ends, whose vertical
/// accelerations `az ∓ x·dwy/dt` separate what each axle does from what the other one does.
pub const BOX_BEHIND_FRONT_AXLE_SHARE: f64 = 0.65;

/// Where the box is assumed to sit across the car by default ([`CriterionConfig::box_left_of_centre_m`]):
/// this far left of the centre line, m (behind the driver's seat of a left-hand-drive car; 0.2–0.45 m in
/// the operating envelope).
pub const BOX_LATERAL_OFFSET_M: f64 = 0.33;

/// The rear wheels' climb lifts the body's rear: the climb score weighs the floor's kick by the rise, over
/// the next 0.1 s, of the vertical velocity of a point this share of the wheelbase behind the box. A point
/// behind the rear axle moves least with a ringing front end's pitch; chosen on the development set
/// (`vdamp simulate --random 800 --seed 77`): 0.35 (the rear axle itself) misplaced 122 of its 746 rear
/// arrivals by more than 0.1 s, 0.65 misplaced 71 and the pitch rate's rise (the previous score) 154.
const REAR_RISE_LEVER_SHARE: f64 = 0.65;

/// A kick of the rear wheels jerks the body's rear end at least this share as hard as its front end; the
/// kicks of a badly damped front (its wheels bouncing, its end ringing) jerk the front end harder.
const REAR_END_JERK_SHARE: f64 = 0.5;

/// The rear wheels cross the same bump as the front ones, so the floor's kicks from the front passage (the
/// climb and, sharper on a high or long bump, the landing behind it) recur at the rear arrival. The front
/// passage's pattern is the high-passed jerk from this many samples before the front kick...
const PATTERN_LEAD: usize = 5;
/// ...to this many after the front wheels' landing kick,
const PATTERN_TAIL: usize = 10;
/// which is the strongest kick this many samples after the front kick (bumps of 300–600 mm at 5–12 km/h).
const LANDING_SEARCH: (usize, usize) = (8, 45);
/// The climb found by the kick and the rear end's rise stands unless the pattern's correlation there is below
/// this share of its best in the rear window. Then the pattern's best place is taken, where the rear end
/// rises as the floor kicks. Chosen with a Python port of the detection (equal to it on every development
/// log), counting the rear arrivals misplaced by more than 0.1 s among the crossings found: on the
/// development set (`vdamp simulate --random 800 --seed 77`) 50 of 797 without the pattern, 30 / 28 / 28 / 30
/// at shares 0.4 / 0.5 / 0.6 / 0.7; on 3000 more crossings (seed 555) 212 of 2992, then 127 / 111 / 111 /
/// 120. Among the logs `vdamp check` judges, the misplaced went from 32 of 779 to 18 of 787 and from 134 of
/// 2914 to 67 of 2948.
const PATTERN_AGREEMENT: f64 = 0.5;

/// The rear search starts at the time the wheelbase takes at this multiple of the fastest accepted speed:
/// a crossing up to that fast is still found, and refused as too fast, while the front wheels' own kicks at
/// an oblique crossing (the second wheel's climb and landing) stay out of the window.
const FASTEST_FOUND_FACTOR: f64 = 1.25;

/// The band of the body modes (heave and pitch of the body on its springs), Hz: below it the box's drift,
/// above it the wheels.
pub const BODY_BAND_HZ: (f64, f64) = (0.4, 4.0);

/// Where the late part of the rear oscillation range starts, s after its start.
pub const LATE_START_S: f64 = 0.8;

/// Upper edge of the narrower band the swings are measured in, Hz: it keeps the body modes (0.8–1.8 Hz)
/// and drops the 3–5 Hz motion of a body whose suspension friction holds it on its tires, which rings on
/// after a crossing whatever the dampers' state (a strong friction locks an intact suspension as well as an
/// oil-empty one) and would hide the swings' decay.
pub const SWING_BAND_HI_HZ: f64 = 2.5;

/// The windows of the swings after an axle's excitation range ends, s: about the first, second and third
/// half-cycle of a body mode.
pub const SWING_WINDOWS_S: [(f64, f64); 3] = [(0.0, 0.35), (0.35, 0.7), (0.7, 1.2)];

/// How far past its excitation range the excitation's swing is looked for, s (the body's answer to the
/// climb peaks a little after the wheels' climb ends).
pub const SWING_EXCITATION_TAIL_S: f64 = 0.15;

/// Upper edge of the band of an end's climb, drop and rebound ([`AxleResult::end_drop_ratio`]): the
/// wheel crosses the bump in about 0.2 s, which the body modes' band would smear, and an oil-empty damper's
/// wheel hop rings at 8–16 Hz, which would bury the rebound. Chosen by the goal's cost on the development
/// set and the 3000 together: at 4 / 5 / 6 / 8 / 12 Hz, 307 / 269 / 269 / 280 / 303 with the default sweep,
/// and 356 / 334 / 378 at 5 / 6 / 8 Hz with `--seed 2`.
pub const CLIMB_BAND_HI_HZ: f64 = 6.0;

/// How long after an axle's arrival its end's climb peaks (searched within the first), then how long after
/// that peak the drop is searched, then how long after the drop the rebound, s.
pub const CLIMB_SEARCH_S: [f64; 3] = [0.2, 0.4, 0.9];

/// Smallest excursion in the climb's ratios, m/s² (far below a bump's, keeps a flat end finite).
const CLIMB_FLOOR_M_S2: f64 = 1e-3;

/// The band-pass length: the stretch of a log the end evidence is filtered over (from 1 s before the front
/// axle's arrival to the end of the rear oscillation range, at most 7.3 s for a 4.5 m wheelbase at 5 km/h)
/// zero-padded to 10.24 s at 100 Hz, a power of two.
const BAND_SAMPLES: usize = 1024;

/// Without `az`, the rear wheels' climb is the first nose-down rise of the pitch rate of at least this
/// share of the window's steepest. On the development set (`vdamp simulate --random 800 --seed 77`, its
/// logs cut to `t,wy`): rear arrivals misplaced by more than 0.1 s 214, refused 171, where the steepest rise
/// (the previous rule, which also asked for twice the noise threshold) misplaced 356 and refused 258.
const PITCH_RISE_SHARE: f64 = 0.5;

/// Share of the rear oscillation range a log must cover; the rest may be cut off by its end.
pub const SHORTENED_FRACTION: f64 = 0.8;

impl Warnings {
    /// Human-readable list.
    pub fn messages(&self) -> impl Iterator<Item = &'static str> {
        [
            (self.speed_outside_nominal, "speed outside the nominal 7-9 km/h"),
            (self.large_gyro_bias, "gyro bias above 0.01 rad/s: check the box"),
            (
                self.speed_column_disagrees,
                "the speed column and wheelbase / time between axles differ by more than 10 %: check the wheelbase",
            ),
            (
                self.paper_method_without_az,
                "the log has no az, which the combined method needs: judged by the paper's criterion (K) instead",
            ),
            (
                self.rear_oscillation_shortened,
                "the log ends inside the rear oscillation range: record at least 3 s after the rear axle's crossing",
            ),
        ]
        .into_iter()
        .filter_map(|(on, m)| on.then_some(m))
    }
}

/// The evaluation of one crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Evaluation {
    /// The verdict.
    pub condition: Condition,
    /// Front axle.
    pub front: AxleResult,
    /// Rear axle.
    pub rear: AxleResult,
    /// Detected speed, m/s.
    pub speed_mps: f64,
    /// Detected instants and ranges.
    pub instants: Instants,
    /// Gyro bias removed from the pitch rate, rad/s.
    pub gyro_bias_rad_s: f64,
    /// Pitch-rate noise in the approach, rad/s.
    pub noise_rad_s: f64,
    /// ln of the energy, (m/s²)²·s, of the floor's vertical acceleration (the box's `az`, its window's mean
    /// removed, Hann-tapered; the body's front end's in the last two windows) in each of the
    /// [`FLOOR_BANDS_HZ`], per window of [`FLOOR_WINDOW_NAMES`]: how much of the crossing the suspension
    /// passes to the body, band by band. NaN without `az`.
    pub floor_band_energies: [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS],
    /// Warnings.
    pub warnings: Warnings,
}

/// Batch evaluator: planned once, then evaluates any number of logs without allocating.
#[derive(Clone, Debug)]
pub struct Evaluator {
    cfg: CriterionConfig,
    limits: Limits,
    method: Method,
    plan: EsdPlan,
    /// The floor spectrum's transforms ([`FLOOR_SAMPLES`]) and the bins of each of its bands.
    floor_plan: EsdPlan,
    floor_bins: [core::ops::Range<usize>; FLOOR_BANDS_HZ.len()],
    capacity: usize,
    pitch: Vec<f64>,
    smooth: Vec<f64>,
    az_smooth: Vec<f64>,
    jerk: Vec<f64>,
    /// The smoothed `az` above the body modes ([`KICK_HIGH_PASS_HZ`]), and its jerk: the rear wheels' kick.
    kick_high_pass: HighPass,
    az_high: Vec<f64>,
    kick: Vec<f64>,
    /// Rear-axle detection score per sample.
    score: Vec<f64>,
    /// Pitch acceleration (derivative of the smoothed pitch rate), rad/s².
    pitch_accel: Vec<f64>,
    /// Band-pass of the end evidence, and its outputs: the vertical acceleration of the body's front and
    /// rear end over the band-passed stretch.
    band: BandPass,
    front_end: Vec<f64>,
    rear_end: Vec<f64>,
    /// The same two ends in the swings' narrower band, at every [`NARROW_DECIMATION`]-th sample.
    front_swing: Vec<f64>,
    rear_swing: Vec<f64>,
    /// The same two ends in the climb's wider band.
    front_climb: Vec<f64>,
    rear_climb: Vec<f64>,
    /// The floor's vertical acceleration on the body's centre line over the band-passed stretch.
    floor_centre: Vec<f64>,
    /// The two ranges transformed together, zero-padded.
    range: Vec<f64>,
    range_pair: Vec<f64>,
    /// ESDs of the last evaluation's four ranges (front excitation, front oscillation, rear excitation,
    /// rear oscillation), kept for plots.
    last: [Vec<f64>; 4],
    /// ESDs of two windows of the floor's spectrum.
    floor_spectra: [Vec<f64>; 2],
}

const DT: f64 = 1.0 / SAMPLE_RATE_HZ;

impl Evaluator {
    /// Sets up an evaluator for logs of up to `capacity` samples.
    pub fn new(cfg: CriterionConfig, limits: Limits, capacity: usize) -> Self {
        let n = cfg.padded_samples.max(2).next_power_of_two();
        Self {
            cfg,
            limits,
            method: Method::PaperEsd,
            plan: EsdPlan::new(n, DT),
            floor_plan: EsdPlan::new(FLOOR_SAMPLES, DT),
            floor_bins: band_bins(1.0 / (FLOOR_SAMPLES as f64 * DT), FLOOR_SAMPLES / 2 + 1),
            capacity,
            pitch: alloc::vec![0.0; capacity],
            smooth: alloc::vec![0.0; capacity],
            az_smooth: alloc::vec![0.0; capacity],
            jerk: alloc::vec![0.0; capacity],
            kick_high_pass: HighPass::new(KICK_HIGH_PASS_HZ, DT),
            az_high: alloc::vec![0.0; capacity],
            kick: alloc::vec![0.0; capacity],
            score: alloc::vec![0.0; capacity],
            pitch_accel: alloc::vec![0.0; capacity],
            band: BandPass::new(BAND_SAMPLES, DT, BODY_BAND_HZ.0, BODY_BAND_HZ.1),
            front_end: alloc::vec![0.0; BAND_SAMPLES],
            rear_end: alloc::vec![0.0; BAND_SAMPLES],
            front_swing: alloc::vec![0.0; BAND_SAMPLES / NARROW_DECIMATION],
            rear_swing: alloc::vec![0.0; BAND_SAMPLES / NARROW_DECIMATION],
            front_climb: alloc::vec![0.0; BAND_SAMPLES],
            rear_climb: alloc::vec![0.0; BAND_SAMPLES],
            floor_centre: alloc::vec![0.0; BAND_SAMPLES],
            range: alloc::vec![0.0; n.max(FLOOR_SAMPLES)],
            range_pair: alloc::vec![0.0; n.max(FLOOR_SAMPLES)],
            last: core::array::from_fn(|_| alloc::vec![0.0; n / 2 + 1]),
            floor_spectra: core::array::from_fn(|_| alloc::vec![0.0; FLOOR_SAMPLES / 2 + 1]),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &CriterionConfig {
        &self.cfg
    }

    /// The limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Replaces the limits (no allocation).
    pub fn set_limits(&mut self, limits: Limits) {
        self.limits = limits;
    }

    /// The method that reaches the verdict (the paper's by default).
    pub fn method(&self) -> &Method {
        &self.method
    }

    /// Chooses the method (no allocation).
    pub fn set_method(&mut self, method: Method) {
        self.method = method;
    }

    /// ESD of range `i` (0 front excitation, 1 front oscillation, 2 rear excitation, 3 rear oscillation) of
    /// the last successful evaluation, bins 0..=N/2; bin `k` is at `k · bin_hz()`.
    pub fn last_spectrum(&self, i: usize) -> &[f64] {
        &self.last[i.min(3)]
    }

    /// Frequency spacing of the spectra, Hz.
    pub fn bin_hz(&self) -> f64 {
        self.plan.df()
    }

    /// The bias-free pitch rate of the last evaluation (first `n` samples of the log).
    pub fn last_pitch_rate(&self, n: usize) -> &[f64] {
        &self.pitch[..n.min(self.pitch.len())]
    }

    /// Heap bytes held by the evaluator's buffers and its method's model.
    pub fn heap_bytes(&self) -> usize {
        let model = match &self.method {
            Method::Combined(m) => m.heap_bytes(),
            Method::PaperEsd => 0,
        };
        model
            + (self.pitch.capacity()
                + self.smooth.capacity()
                + self.az_smooth.capacity()
                + self.jerk.capacity()
                + self.az_high.capacity()
                + self.kick.capacity()
                + self.score.capacity()
                + self.pitch_accel.capacity()
                + self.front_end.capacity()
                + self.rear_end.capacity()
                + self.front_swing.capacity()
                + self.rear_swing.capacity()
                + self.front_climb.capacity()
                + self.rear_climb.capacity()
                + self.floor_centre.capacity()
                + self.range.capacity()
                + self.range_pair.capacity()
                + self.last.iter().chain(&self.floor_spectra).map(Vec::capacity).sum::<usize>())
                * core::mem::size_of::<f64>()
            + self.plan.heap_bytes()
            + self.floor_plan.heap_bytes()
            + self.band.heap_bytes()
    }

    /// Evaluates one crossing of 100 Hz samples.
    ///
    /// # Errors
    /// A [`Refusal`] when the log cannot be judged.
    pub fn evaluate(&mut self, samples: &[Sample], wheelbase_m: f64) -> Result<Evaluation, Refusal> {
        self.evaluate_with_speed(samples, wheelbase_m, None)
    }

    /// Evaluates one crossing whose log has a speed column (m/s per sample): the speed is then the column's
    /// mean between the two axles' arrivals instead of wheelbase / time between them, and a disagreement of
    /// more than 10 % between the two is flagged in the warnings.
    ///
    /// # Errors
    /// A [`Refusal`] when the log cannot be judged.
    pub fn evaluate_with_speed(
        &mut self,
        samples: &[Sample],
        wheelbase_m: f64,
        speed_mps: Option<&[f64]>,
    ) -> Result<Evaluation, Refusal> {
        let n = samples.len();
        if n > self.capacity {
            return Err(Refusal::TooLong { samples: n, max: self.capacity });
        }
        if !(1.5..=4.5).contains(&wheelbase_m) {
            return Err(Refusal::BadWheelbase { wheelbase_m });
        }
        let quiet = (self.cfg.quiet_s * SAMPLE_RATE_HZ) as usize;
        let needed_min = quiet + (3.0 * SAMPLE_RATE_HZ) as usize;
        if n < needed_min {
            return Err(Refusal::TooShort { got_s: n as f64 * DT });
        }
        let detection = self.detect(samples, wheelbase_m, speed_mps)?;
        let cfg = self.cfg;
        let v = detection.speed_mps;
        let exc = cfg.excitation_distance_m / v;
        let t0 = samples[0].t;
        let (tf, tr) = (detection.front_s, detection.rear_s);
        let mut instants = Instants {
            front_axle_s: tf,
            rear_axle_s: tr,
            front_excitation: Range { start_s: tf, end_s: tf + exc },
            front_oscillation: Range { start_s: tf + exc, end_s: tr },
            rear_excitation: Range { start_s: tr, end_s: tr + exc },
            rear_oscillation: Range { start_s: tr + exc, end_s: tr + exc + cfg.rear_oscillation_s },
        };
        let last = samples[n - 1].t;
        let mut rear_oscillation_shortened = false;
        if instants.rear_oscillation.end_s > last + 0.5 * DT {
            // The operating envelope promises 2.5 s after the rear wheels leave the bump, which can end a few
            // tenths of a second before the range does: up to the last fifth of the range may be missing (its
            // spectrum is zero-padded anyway), with a warning.
            let needed = instants.rear_oscillation.start_s + SHORTENED_FRACTION * cfg.rear_oscillation_s;
            if needed > last + 0.5 * DT {
                return Err(Refusal::Truncated { needed_s: needed, got_s: last });
            }
            instants.rear_oscillation.end_s = last + DT;
            rear_oscillation_shortened = true;
        }
        // Two ranges per transform (excitation and oscillation of an axle), into their slots of `last`.
        let spectra = |this: &mut Self, a: Range, b: Range, slot: usize| -> [(f64, f64); 2] {
            // The ranges of the pitch rate as they are: the plan zero-pads them.
            let cut = |r: Range| {
                let (i0, i1) = (sample_index(r.start_s, t0, n), sample_index(r.end_s, t0, n));
                &this.pitch[i0..i1.max(i0)]
            };
            let (a, b) = (cut(a), cut(b));
            let [first, second] = &mut this.last[slot..slot + 2] else { unreachable!("two slots") };
            this.plan.esd_pair(a, b, first, second);
            [this.plan.max_up_to(first, cfg.max_frequency_hz), this.plan.max_up_to(second, cfg.max_frequency_hz)]
        };
        let scale = wheelbase_m * wheelbase_m * wheelbase_m * wheelbase_m;
        let [fe, fo] = spectra(self, instants.front_excitation, instants.front_oscillation, 0);
        let [re, ro] = spectra(self, instants.rear_excitation, instants.rear_oscillation, 2);
        let axle = |exc: (f64, f64), osc: (f64, f64), limit: f64| {
            let k = if exc.0 > 0.0 { osc.0 / exc.0 * scale } else { f64::INFINITY };
            AxleResult {
                k,
                limit,
                pass: k <= limit,
                excitation_esd_max: exc.0,
                excitation_peak_hz: exc.1,
                oscillation_esd_max: osc.0,
                oscillation_peak_hz: osc.1,
                pitch_decay: f64::NAN,
                heave_decay: f64::NAN,
                end_free_ratio: f64::NAN,
                end_late_ratio: f64::NAN,
                end_damping: f64::NAN,
                end_frequency_hz: f64::NAN,
                end_swing_ratios: [f64::NAN; 3],
                end_drop_ratio: f64::NAN,
                end_rebound_ratio: f64::NAN,
                end_rebound_s: f64::NAN,
                score: None,
            }
        };
        let mut front = axle(fe, fo, self.limits.front);
        let mut rear = axle(re, ro, self.limits.rear);
        let index = |t: f64| sample_index(t, t0, n);
        // From the axle's arrival: its climb is the first half-cycle, left out of the ratios (it is forced,
        // not free); the oscillation follows until the next axle's arrival or the range's end.
        let front_span = Range { start_s: tf, end_s: tr };
        let rear_span = Range { start_s: tr, end_s: instants.rear_oscillation.end_s };
        for (a, r) in [(&mut front, front_span), (&mut rear, rear_span)] {
            let (lo, hi) = (index(r.start_s), index(r.end_s));
            a.pitch_decay = half_cycle_decay(&self.smooth[..n], lo, hi, 0.0, 3.0 * detection.noise.max(1e-4));
            a.heave_decay = if detection.has_az {
                half_cycle_decay(&self.az_smooth[..n], lo, hi, detection.az_rest, 0.02)
            } else {
                f64::NAN
            };
        }
        let has_az = detection.has_az;
        let mut floor_band_energies = [[f64::NAN; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];
        if has_az {
            self.end_evidence(samples, &instants, wheelbase_m, &mut front, &mut rear);
            floor_band_energies = self.floor_band_energies(samples, &instants, wheelbase_m);
        }
        if let (Method::Combined(model), true) = (&self.method, has_az) {
            let [sf, sr] = model.scores(&features(&front, &rear, &floor_band_energies));
            front.score = Some(sf);
            rear.score = Some(sr);
            front.pass = !(sf > 0.0);
            rear.pass = !(sr > 0.0);
        }
        let condition = match (front.pass, rear.pass) {
            (true, true) => Condition::Intact,
            (false, true) => Condition::FrontDegraded,
            (true, false) => Condition::RearDegraded,
            (false, false) => Condition::BothDegraded,
        };
        let kmh = v * 3.6;
        Ok(Evaluation {
            condition,
            front,
            rear,
            speed_mps: v,
            instants,
            gyro_bias_rad_s: detection.bias,
            noise_rad_s: detection.noise,
            floor_band_energies,
            warnings: Warnings {
                speed_outside_nominal: !(7.0..=9.0).contains(&kmh),
                large_gyro_bias: detection.bias.abs() > 0.01,
                speed_column_disagrees: detection.speed_column_disagrees,
                rear_oscillation_shortened,
                paper_method_without_az: !has_az && matches!(self.method, Method::Combined(_)),
            },
        })
    }

    /// The evidence of the body's two ends: their vertical accelerations (band-passed together over one
    /// stretch of the log, so that a stream and a finished log give the same numbers), their RMS ratios
    /// between ranges and the damping of their free oscillation. Needs `self.az_smooth` and
    /// `self.pitch_accel` from the detection.
    fn end_evidence(
        &mut self,
        samples: &[Sample],
        r: &Instants,
        wheelbase_m: f64,
        front: &mut AxleResult,
        rear: &mut AxleResult,
    ) {
        let (t0, n) = (samples[0].t, samples.len());
        let index = |t: f64| sample_index(t, t0, n);
        let hi = index(r.rear_oscillation.end_s);
        let lo = index(r.front_axle_s - 1.0).max(hi.saturating_sub(BAND_SAMPLES));
        let m = hi - lo;
        // The floor's vertical acceleration on the body's centre line: the box sits off it, so a roll
        // (strong at oblique crossings) moves it too. Roll acceleration from the 5-sample means of wx.
        let has_wx = samples.iter().all(|s| s.wx.is_finite());
        let offset = self.cfg.box_left_of_centre_m;
        let centre = &mut self.floor_centre[..m];
        // A roll acceleration of 0 where it is not known (no wx, or within three samples of the log's ends).
        for (c, az) in centre.iter_mut().zip(&self.az_smooth[lo..hi]) {
            *c = az - offset * 0.0;
        }
        // The samples whose roll acceleration reaches three samples either side, through windows of the log
        // (no index checks).
        let (a, b) = (lo.max(3), hi.min(n.saturating_sub(3)));
        if has_wx && a < b {
            let windows = samples[a - 3..b + 3].windows(7).zip(&self.az_smooth[a..b]);
            for (c, (s, az)) in centre[a - lo..b - lo].iter_mut().zip(windows) {
                let roll_accel = (s[5].wx + s[6].wx - s[0].wx - s[1].wx) / (10.0 * DT);
                *c = az - offset * roll_accel;
            }
        }
        self.band.apply_with_narrow(
            &self.floor_centre[..m],
            &self.pitch_accel[lo..hi],
            SWING_BAND_HI_HZ,
            &mut self.front_end[..m],
            &mut self.rear_end[..m],
            &mut self.front_swing,
            &mut self.rear_swing,
        );
        self.band.band_again(CLIMB_BAND_HI_HZ, &mut self.front_climb[..m], &mut self.rear_climb[..m]);
        let decimated = m.div_ceil(NARROW_DECIMATION);
        // Now front_end holds the band-passed az and rear_end the band-passed pitch acceleration (and the
        // swing buffers the same in the narrow band).
        let levers = self.cfg.end_levers_m(wheelbase_m);
        into_ends(&mut self.front_end[..m], &mut self.rear_end[..m], levers);
        into_ends(&mut self.front_swing[..decimated], &mut self.rear_swing[..decimated], levers);
        into_ends(&mut self.front_climb[..m], &mut self.rear_climb[..m], levers);
        let window = |range: Range| {
            let (a, b) = (index(range.start_s).clamp(lo, hi) - lo, index(range.end_s).clamp(lo, hi) - lo);
            a..b.max(a)
        };
        let late =
            window(Range { start_s: r.rear_oscillation.start_s + LATE_START_S, end_s: r.rear_oscillation.end_s });
        let ln_ratio = |x: &[f64], num: core::ops::Range<usize>, den: core::ops::Range<usize>| {
            crate::math::ln((rms(&x[num]) + 1e-9) / (rms(&x[den]) + 1e-9))
        };
        let samples_of = |s: f64| (s * SAMPLE_RATE_HZ + 0.5) as usize;
        for (axle, end, swing, climb_band, excitation, oscillation) in [
            (
                front,
                &self.front_end[..m],
                &self.front_swing[..decimated],
                &self.front_climb[..m],
                window(r.front_excitation),
                window(r.front_oscillation),
            ),
            (
                rear,
                &self.rear_end[..m],
                &self.rear_swing[..decimated],
                &self.rear_climb[..m],
                window(r.rear_excitation),
                window(r.rear_oscillation),
            ),
        ] {
            [axle.end_drop_ratio, axle.end_rebound_ratio, axle.end_rebound_s] =
                climb_drop_rebound(climb_band, excitation.start);
            let climb =
                largest_decimated(swing, excitation.start, excitation.end + samples_of(SWING_EXCITATION_TAIL_S));
            for (ratio, (from_s, to_s)) in axle.end_swing_ratios.iter_mut().zip(SWING_WINDOWS_S) {
                let (a, b) = (excitation.end + samples_of(from_s), excitation.end + samples_of(to_s));
                *ratio = crate::math::ln((largest_decimated(swing, a, b) + 1e-9) / (climb + 1e-9));
            }
            axle.end_free_ratio = ln_ratio(end, oscillation.clone(), excitation.clone());
            axle.end_late_ratio = ln_ratio(end, late.clone(), excitation);
            let (damping, frequency_hz) = second_order_mode(&end[oscillation]);
            axle.end_damping = damping;
            axle.end_frequency_hz = frequency_hz;
        }
    }

    /// The floor's band energies ([`Evaluation::floor_band_energies`]), two windows per transform.
    fn floor_band_energies(
        &mut self,
        samples: &[Sample],
        r: &Instants,
        wheelbase_m: f64,
    ) -> [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS] {
        let after = r.rear_oscillation.start_s;
        let front_excitation =
            Range { start_s: r.front_excitation.start_s - 0.1, end_s: r.front_excitation.end_s + 0.2 };
        let front_free = Range { start_s: r.front_excitation.end_s + 0.2, end_s: r.rear_excitation.start_s };
        let rear_free = Range { start_s: after + 0.2, end_s: after + 1.2 };
        let [front_lever, rear_lever] = self.cfg.end_levers_m(wheelbase_m);
        // Each window with the lever, behind the box, of the point whose vertical acceleration it reads.
        let windows = [
            (front_excitation, 0.0),
            (front_free, 0.0),
            (Range { start_s: r.rear_excitation.start_s - 0.1, end_s: after + 0.2 }, 0.0),
            (rear_free, 0.0),
            (Range { start_s: after + 1.2, end_s: after + 2.2 }, 0.0),
            (front_excitation, front_lever),
            (front_free, front_lever),
            (front_free, rear_lever),
            (rear_free, front_lever),
        ];
        let pitch_accel = &self.pitch_accel[..samples.len()];
        let df = self.floor_plan.df();
        let bins = &self.floor_bins;
        let mut energies = [[0.0; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];
        for first in (0..FLOOR_WINDOWS).step_by(2) {
            let (window, lever) = windows[first];
            tapered_floor(samples, (pitch_accel, lever), window, &mut self.range[..FLOOR_SAMPLES]);
            match windows.get(first + 1) {
                Some(&(second, lever)) => {
                    tapered_floor(samples, (pitch_accel, lever), second, &mut self.range_pair[..FLOOR_SAMPLES]);
                }
                None => self.range_pair[..FLOOR_SAMPLES].fill(0.0),
            }
            let [a, b] = &mut self.floor_spectra;
            self.floor_plan.esd_pair(&self.range[..FLOOR_SAMPLES], &self.range_pair[..FLOOR_SAMPLES], a, b);
            for (w, spectrum) in [(first, &*a), (first + 1, &*b)] {
                if let Some(out) = energies.get_mut(w) {
                    *out = band_energies(spectrum, bins, df);
                }
            }
        }
        energies
    }

    /// Finds bias, the two onsets and the speed. Fills `self.pitch` (bias-free) and `self.smooth`.
    fn detect(&mut self, samples: &[Sample], wheelbase_m: f64, column: Option<&[f64]>) -> Result<Detection, Refusal> {
        let n = samples.len();
        let cfg = self.cfg;
        let quiet = (cfg.quiet_s * SAMPLE_RATE_HZ) as usize;
        let mut mean = 0.0;
        for s in &samples[..quiet] {
            mean += s.wy;
        }
        mean /= quiet as f64;
        let mut var = 0.0;
        for s in &samples[..quiet] {
            var += (s.wy - mean) * (s.wy - mean);
        }
        let noise = crate::math::sqrt(var / (quiet as f64 - 1.0));
        if !(noise < 0.05) {
            return Err(Refusal::NoisyApproach { noise_rad_s: noise, window_s: cfg.quiet_s });
        }
        let bias = mean;
        for (p, s) in self.pitch.iter_mut().zip(samples) {
            *p = s.wy - bias;
        }
        let pitch = &self.pitch[..n];
        let smooth = &mut self.smooth[..n];
        moving_average(pitch, smooth);
        let smooth = &self.smooth[..n];
        let threshold = excursion_threshold(|i| smooth[i], quiet);

        // Front axle: the first sustained excursion beyond the threshold must be nose-up.
        let sustained = |i: usize, sign: f64| (0..3).all(|k| i + k < n && smooth[i + k] * sign > threshold);
        let mut cross = None;
        for i in quiet..n {
            if sustained(i, -1.0) {
                cross = Some(i);
                break;
            }
            if sustained(i, 1.0) {
                return Err(Refusal::WrongDirection);
            }
        }
        let cross = cross.ok_or(Refusal::NoCrossing)?;
        let front_peak = first_extremum(smooth, cross, -1.0, 50);
        // The rear search starts once the front wheels are off the bump (the pitch rate's swing back after the
        // nose-up peak) and allows speeds well above the accepted range, so that a too-fast crossing is found
        // and refused as such instead of being mistaken for a slower one.
        let front_swing = first_extremum(smooth, front_peak, 1.0, 80);
        let lag_min = wheelbase_m / (cfg.max_speed_kmh / 3.6 * FASTEST_FOUND_FACTOR);
        let lag_max = wheelbase_m / (cfg.min_speed_kmh / 3.6 * 0.85);
        let has_az = samples.iter().all(|s| s.az.is_finite());
        let (front_onset, rear_onset, az_rest) = if has_az {
            // The floor's vertical jerk: an axle hitting the bump kicks the body up within a few samples,
            // while the free pitch oscillation changes az smoothly. 5-sample smoothing removes engine vibration.
            let jerk = &mut self.jerk[..n];
            for (j, s) in jerk.iter_mut().zip(samples) {
                *j = s.az;
            }
            moving_average(jerk, &mut self.az_smooth[..n]);
            let az = &self.az_smooth[..n];
            let jerk_noise = jerk_of(az, jerk, quiet);
            // The front wheels' climb: the first jerk peak of at least FIRST_KICK_SHARE of the window's
            // strongest. At an oblique crossing the two wheels climb one after the other and the strongest
            // kick can be the first wheel's landing, which follows its climb before the pitch has built up.
            let (f_lo, f_hi) = (cross.saturating_sub(30).max(quiet / 2), (cross + 10).min(n));
            let strongest = argmax(jerk, f_lo, f_hi);
            // A kick is a maximum over ±3 samples (50 ms), so that noise on the rising flank is not one.
            let first_kick = (f_lo.max(3)..f_hi.min(n - 3))
                .find(|&i| {
                    jerk[i] >= FIRST_KICK_SHARE * strongest.1
                        && jerk[i] > 6.0 * jerk_noise
                        && jerk[i - 3..=i + 3].iter().all(|&j| j <= jerk[i])
                })
                .unwrap_or(strongest.0 as usize);
            let front = argmax(jerk, first_kick.saturating_sub(1), (first_kick + 2).min(n));
            let lo = ((front.0 + lag_min / DT) as usize).max(front_swing);
            let hi = ((front.0 + lag_max / DT) as usize).min(n.saturating_sub(3));
            // The rear wheels' climb: a kick of the floor (jerk) while the body's rear rises, and which jerks
            // the rear end at least REAR_END_JERK_SHARE as hard as the front end. The first such peak of at
            // least REAR_KICK_SHARE of the window's strongest is taken: that skips the kick of the rear wheels
            // landing behind the bump (stronger with a worn rear) and the kicks of a badly damped front's
            // wheels and free oscillation (they jerk the front end, and its pitching does not lift the rear).
            let rest = az[..quiet].iter().sum::<f64>() / quiet as f64;
            // The rear wheels' kick is looked for in the jerk above the body modes: behind a badly damped
            // front, or on a heavy car over a high bump, the body's own swing can jerk the floor down harder
            // than the climb jerks it up, and the climb's kick is then a dent in a falling jerk.
            let az_high = &mut self.az_high[..n];
            az_high.copy_from_slice(az);
            self.kick_high_pass.apply_zero_phase(az_high);
            let kick_noise = jerk_of(az_high, &mut self.kick[..n], quiet);
            let kick = &self.kick[..n];
            let pitch_accel = &mut self.pitch_accel[..n];
            // The interior as one pass over two shifted slices, which vectorises; the ends are 0.
            for ((p, ahead), behind) in pitch_accel.iter_mut().skip(1).zip(smooth.iter().skip(2)).zip(smooth) {
                *p = (ahead - behind) / (2.0 * DT);
            }
            (pitch_accel[0], pitch_accel[n - 1]) = (0.0, 0.0);
            let pitch_accel = &self.pitch_accel[..n];
            // Vertical acceleration of the body at `lever` behind the box (nose-down pitch lowers the front).
            let end_accel = |i: usize, lever: f64| az[i] - rest + lever * pitch_accel[i];
            let rise_lever = REAR_RISE_LEVER_SHARE * wheelbase_m;
            let rise = |(a, p): (&f64, &f64)| a - rest + rise_lever * p;
            let score = &mut self.score[..n];
            let mut window = 0.0;
            for i in 0..10.min(n) {
                window += end_accel(i, rise_lever);
            }
            // The samples entering and leaving the window as zipped slices (no index checks), then the
            // last ten, which only leave.
            let sliding = az[10.min(n)..].iter().zip(&pitch_accel[10.min(n)..]).zip(az.iter().zip(pitch_accel));
            for ((s, k), (entering, leaving)) in score.iter_mut().zip(kick).zip(sliding) {
                *s = k.max(0.0) * window.max(0.0);
                window += rise(entering) - rise(leaving);
            }
            for i in n.saturating_sub(10)..n {
                score[i] = kick[i].max(0.0) * window.max(0.0);
                window += -end_accel(i, rise_lever);
            }
            let score = &self.score[..n];
            // Jerk of an end (7-sample means 6 samples apart), at a lever behind the box.
            let end_jerk = |i: usize, lever: f64| {
                let mean = |c: usize| (c - 3..=c + 3).map(|k| end_accel(k, lever)).sum::<f64>() / 7.0;
                (mean(i + 3) - mean(i - 3)) / 6.0
            };
            let [front_lever, rear_lever] = cfg.end_levers_m(wheelbase_m);
            let rear_end_kick = |i: usize| {
                if i < 10 || i + 10 >= n {
                    return true;
                }
                let (mut rear, mut front) = (f64::NEG_INFINITY, 0.0_f64);
                for k in i - 4..=i + 4 {
                    rear = rear.max(end_jerk(k, rear_lever));
                    front = front.max(end_jerk(k, front_lever).abs());
                }
                rear >= REAR_END_JERK_SHARE * front
            };
            if lo + 1 >= hi {
                return Err(Refusal::Truncated {
                    needed_s: samples[0].t + front.0 * DT + lag_max,
                    got_s: samples[n - 1].t,
                });
            }
            let strongest = argmax(score, lo, hi);
            let at = strongest.0 as usize;
            if !(kick[at] > 6.0 * kick_noise) || !(strongest.1 > 0.0) {
                return Err(Refusal::OnlyOneAxle);
            }
            let mut first = at;
            for i in lo.max(1)..hi {
                if score[i] >= REAR_KICK_SHARE * strongest.1
                    && score[i] >= score[i - 1]
                    && score[i] >= score[i + 1]
                    && rear_end_kick(i)
                {
                    first = i;
                    break;
                }
            }
            // The kick itself: the jerk maximum near the score peak.
            let rear = argmax(kick, first.saturating_sub(3), (first + 4).min(n)).0;
            let rear = front_pattern_rear(kick, score, front.0, rear, lo..hi).unwrap_or(rear);
            (front.0, rear, rest)
        } else {
            // Pitch rate only: tangent onsets; the rear is the steepest nose-down rise in its window.
            let front_onset = tangent_onset(smooth, cross.saturating_sub(25).max(quiet / 2), front_peak, -1.0, None);
            let lo = ((front_onset + lag_min / DT) as usize).max(front_swing);
            let hi = ((front_onset + lag_max / DT) as usize).min(n.saturating_sub(10));
            if lo + 1 >= hi {
                return Err(Refusal::Truncated {
                    needed_s: samples[0].t + front_onset * DT + lag_max,
                    got_s: samples[n - 1].t,
                });
            }
            let rise = |i: usize| smooth[(i + 8).min(n - 1)] - smooth[i];
            let mut best = (f64::NEG_INFINITY, lo);
            for i in lo..hi {
                if rise(i) > best.0 {
                    best = (rise(i), i);
                }
            }
            if !(best.0 > threshold) {
                return Err(Refusal::OnlyOneAxle);
            }
            // The first rise of at least PITCH_RISE_SHARE of the strongest: a worn axle's bounce after the
            // climb can rise more steeply than the climb itself.
            let rise_start = (lo.max(1)..hi)
                .find(|&i| rise(i) >= PITCH_RISE_SHARE * best.0 && rise(i) >= rise(i - 1) && rise(i) >= rise(i + 1))
                .unwrap_or(best.1);
            let rear_peak = first_extremum(smooth, rise_start, 1.0, 50);
            let base_lo = rise_start.saturating_sub(20);
            let base_hi = rise_start.saturating_sub(6).max(base_lo + 2);
            let baseline = line_fit(smooth, base_lo, base_hi);
            let rear_onset = tangent_onset(smooth, rise_start.saturating_sub(8), rear_peak, 1.0, Some(baseline));
            (front_onset, rear_onset, f64::NAN)
        };

        let lag = (rear_onset - front_onset) * DT;
        if !(lag > 0.0) {
            return Err(Refusal::OnlyOneAxle);
        }
        let timed = wheelbase_m / lag;
        // A speed column, where the log has one, is the measured speed over the wheelbase's passage.
        let measured = column.and_then(|v| {
            let lo = (front_onset.max(0.0) as usize).min(v.len());
            let hi = ((rear_onset.max(0.0) as usize) + 1).min(v.len());
            (hi > lo).then(|| v[lo..hi].iter().sum::<f64>() / (hi - lo) as f64)
        });
        let speed = measured.filter(|v| *v > 0.0).unwrap_or(timed);
        let speed_column_disagrees = measured.is_some_and(|v| !((v / timed - 1.0).abs() <= 0.1));
        let kmh = speed * 3.6;
        if !(cfg.min_speed_kmh..=cfg.max_speed_kmh).contains(&kmh) {
            return Err(Refusal::SpeedOutOfRange {
                speed_kmh: kmh,
                min_kmh: cfg.min_speed_kmh,
                max_kmh: cfg.max_speed_kmh,
            });
        }
        let lead = cfg.onset_lead_m / speed - cfg.onset_delay_s;
        let t0 = samples[0].t;
        Ok(Detection {
            front_s: t0 + front_onset * DT + lead,
            rear_s: t0 + rear_onset * DT + lead,
            speed_mps: speed,
            bias,
            noise,
            az_rest,
            has_az,
            speed_column_disagrees,
        })
    }
}

struct Detection {
    front_s: f64,
    rear_s: f64,
    speed_mps: f64,
    bias: f64,
    noise: f64,
    /// Mean of the smoothed floor acceleration in the quiet approach, m/s² (NaN without az).
    az_rest: f64,
    /// Whether the log has `az` (and the detection filled `az_smooth` and `pitch_accel`).
    has_az: bool,
    speed_column_disagrees: bool,
}

/// The sample nearest time `t` of a log starting at `t0` with `n` samples, clamped to `0..=n`.
fn sample_index(t: f64, t0: f64, n: usize) -> usize {
    ((((t - t0) / DT) + 0.5).max(0.0) as usize).min(n)
}

/// Writes the vertical acceleration `az + lever·pitch_accel` (the box's own at lever 0) over `window`
/// (clipped to the log and to `out`'s length), its mean removed and Hann-tapered, into `out`, zeros after it.
fn tapered_floor(samples: &[Sample], (pitch_accel, lever): (&[f64], f64), window: Range, out: &mut [f64]) {
    let (t0, n) = (samples[0].t, samples.len());
    let i0 = sample_index(window.start_s, t0, n);
    let len = sample_index(window.end_s, t0, n).saturating_sub(i0).min(out.len());
    let window = samples[i0..i0 + len].iter().zip(&pitch_accel[i0..i0 + len]);
    let value = |(s, p): (&Sample, &f64)| s.az + lever * p;
    let mean = window.clone().map(value).sum::<f64>() / len.max(1) as f64;
    let step = if len > 1 { 2.0 * core::f64::consts::PI / (len - 1) as f64 } else { 0.0 };
    // cos(step·k) by rotation: one sine and cosine per window instead of one per sample.
    let (turn_sin, turn_cos) = (crate::math::sin(step), crate::math::cos(step));
    let (mut sin_k, mut cos_k) = (0.0, 1.0);
    for (v, x) in out[..len].iter_mut().zip(window) {
        *v = (value(x) - mean) * (0.5 - 0.5 * cos_k);
        (sin_k, cos_k) = (sin_k * turn_cos + cos_k * turn_sin, cos_k * turn_cos - sin_k * turn_sin);
    }
    out[len..].fill(0.0);
}

/// The bins of each of the [`FLOOR_BANDS_HZ`] in a one-sided spectrum of `bins` bins `df` apart.
fn band_bins(df: f64, bins: usize) -> [core::ops::Range<usize>; FLOOR_BANDS_HZ.len()] {
    // The first bin at or above a frequency.
    let bin = |f: f64| ((crate::math::ceil(f / df - 1e-9)).max(0.0) as usize).min(bins);
    FLOOR_BANDS_HZ.map(|(lo, hi)| bin(lo)..bin(hi))
}

/// ln of the energy in each band `bins` (of [`band_bins`]) of a one-sided ESD of bin spacing `df` (both
/// signs of frequency: twice the sum of its bins times `df`), floored at [`FLOOR_ENERGY_FLOOR`].
fn band_energies(
    esd: &[f64],
    bins: &[core::ops::Range<usize>; FLOOR_BANDS_HZ.len()],
    df: f64,
) -> [f64; FLOOR_BANDS_HZ.len()] {
    core::array::from_fn(|b| {
        let energy = 2.0 * df * esd[bins[b].clone()].iter().sum::<f64>();
        crate::math::ln(energy.max(FLOOR_ENERGY_FLOOR))
    })
}

/// Turns the band-passed floor acceleration in `front` and pitch acceleration in `rear` into the vertical
/// accelerations of the body's two ends, `az + x·dwy/dt` with the [`CriterionConfig::end_levers_m`].
fn into_ends(front: &mut [f64], rear: &mut [f64], [front_lever, rear_lever]: [f64; 2]) {
    for (f, r) in front.iter_mut().zip(rear.iter_mut()) {
        let (az, pitch_accel) = (*f, *r);
        *f = az + front_lever * pitch_accel;
        *r = az + rear_lever * pitch_accel;
    }
}

/// The level a pitch-rate excursion must pass for 3 samples to count as a crossing: 5 standard deviations
/// of the smoothed (bias-free) pitch rate `smooth(i)` over the approach's first `quiet` samples, at least
/// 0.015 rad/s. The excursion is looked for in the smoothed signal, which has shed most of the raw one's
/// noise and engine vibration: measured against the raw noise, a small car's climb over a low bump at a
/// noisy box stayed below it and its nose-down swing back was taken for a reversed crossing.
fn excursion_threshold(smooth: impl Fn(usize) -> f64, quiet: usize) -> f64 {
    // Interior samples only: their 5-sample means do not reach past the approach.
    let (lo, hi) = (2, quiet.saturating_sub(2).max(4));
    let count = (hi - lo) as f64;
    let mean = (lo..hi).map(&smooth).sum::<f64>() / count;
    let var = (lo..hi).map(|i| (smooth(i) - mean) * (smooth(i) - mean)).sum::<f64>() / (count - 1.0);
    (5.0 * crate::math::sqrt(var)).max(0.015)
}

/// The jerk of `az` (per sample, over three samples, 0 at the ends) into `out`; returns its RMS over the
/// quiet approach's interior `2..quiet`, the noise a kick is measured against.
fn jerk_of(az: &[f64], out: &mut [f64], quiet: usize) -> f64 {
    let n = out.len().min(az.len());
    let out = &mut out[..n];
    if n > 3 {
        // The interior as one pass over two shifted slices, which vectorises.
        for ((o, ahead), behind) in out[1..n - 2].iter_mut().zip(&az[3..n]).zip(&az[..n - 3]) {
            *o = (ahead - behind) / 3.0;
        }
        out[0] = 0.0;
        out[n - 2..].fill(0.0);
    } else {
        out.fill(0.0);
    }
    let mut sum = 0.0;
    for j in &out[2..quiet] {
        sum += j * j;
    }
    crate::math::sqrt(sum / (quiet as f64 - 2.0))
}

/// Centred 5-sample moving average of `x` into `out` (shorter windows at the ends).
fn moving_average(x: &[f64], out: &mut [f64]) {
    let n = out.len().min(x.len());
    let edge = |i: usize| {
        let (lo, hi) = (i.saturating_sub(2), (i + 3).min(n));
        x[lo..hi].iter().fold(0.0, |acc, v| acc + v) / (hi - lo) as f64
    };
    if n < 5 {
        for (i, o) in out.iter_mut().enumerate().take(n) {
            *o = edge(i);
        }
        return;
    }
    // The interior without bounds checks, summed in the edges' order (bit-identical to them).
    for (o, w) in out[2..n - 2].iter_mut().zip(x[..n].windows(5)) {
        *o = w.iter().fold(0.0, |acc, v| acc + v) / 5.0;
    }
    for i in [0, 1, n - 2, n - 1] {
        out[i] = edge(i);
    }
}

/// Mean ratio of successive half-cycle peaks of `x − base` in `x[lo..hi]` (up to four ratios from the
/// first peak on). Half-cycles are delimited by crossings of `±floor` (hysteresis, so noise near zero does
/// not split them); the half-cycle cut off by the range's end is left out. 0 when fewer than two complete
/// half-cycles rise above `floor`: the motion has died out.
fn half_cycle_decay(x: &[f64], lo: usize, hi: usize, base: f64, floor: f64) -> f64 {
    let hi = hi.min(x.len());
    let mut peaks = [0.0_f64; 6];
    let mut count = 0;
    let mut excursions = x[lo.min(hi)..hi].iter().map(|&v| v - base);
    // Nothing counts before the first excursion beyond ±floor; from there on one sign holds until the
    // opposite one's crossing, which alone the loop below tests for.
    let Some((mut sign, first)) = excursions.by_ref().find_map(|d| {
        if d > floor {
            Some((1.0_f64, d))
        } else if d < -floor {
            Some((-1.0, d))
        } else {
            None
        }
    }) else {
        return 0.0;
    };
    let mut peak = 0.0_f64;
    for d in core::iter::once(first).chain(excursions) {
        let crossed = if sign > 0.0 { !(d > floor) && d < -floor } else { d > floor };
        if crossed {
            peaks[count] = peak;
            count += 1;
            if count == peaks.len() {
                break;
            }
            sign = -sign;
            peak = 0.0;
        }
        if d * sign > peak {
            peak = d * sign;
        }
    }
    // The first half-cycle is the forced climb.
    if count < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 2..count {
        sum += peaks[k] / peaks[k - 1];
    }
    sum / (count - 2) as f64
}

/// `[ln(drop / climb), ln(rebound / drop), rebound time]` of an end's acceleration `x` from its axle's
/// arrival at sample `arrival`: the climb is the highest value within the first [`CLIMB_SEARCH_S`], the
/// drop the lowest after it, the rebound the highest after the drop, each in its window (cut at the end
/// of `x`; an arrival past it gives the last sample).
fn climb_drop_rebound(x: &[f64], arrival: usize) -> [f64; 3] {
    let Some(last) = x.len().checked_sub(1) else { return [0.0; 3] };
    let extreme = |from: usize, len_s: f64, highest: bool| {
        let from = from.min(last);
        let to = (from + (len_s * SAMPLE_RATE_HZ + 0.5) as usize).min(x.len());
        let better = |v: f64, best: f64| if highest { v > best } else { v < best };
        (from..to).fold(from, |best, i| if better(x[i], x[best]) { i } else { best })
    };
    let climb = extreme(arrival, CLIMB_SEARCH_S[0], true);
    let drop = extreme(climb, CLIMB_SEARCH_S[1], false);
    let rebound = extreme(drop, CLIMB_SEARCH_S[2], true);
    let depth = (-x[drop]).max(CLIMB_FLOOR_M_S2);
    [
        crate::math::ln(depth / x[climb].max(CLIMB_FLOOR_M_S2)),
        crate::math::ln(x[rebound].max(CLIMB_FLOOR_M_S2) / depth),
        rebound.saturating_sub(arrival) as f64 * DT,
    ]
}

/// Root mean square (0 for an empty slice).
fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    crate::math::sqrt(x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64)
}

/// Damping ratio and natural frequency (Hz) of the least-squares second-order autoregression
/// `x_k = a₁·x_{k−1} + a₂·x_{k−2}` of `x` (band-passed, so without an offset to remove): the oscillator whose free motion sampled at 100 Hz
/// follows it. `(1, 0)` when the fit does not oscillate (real roots) or `x` is shorter than 0.2 s.
fn second_order_mode(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n < 20 {
        return (1.0, 0.0);
    }
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 2..n {
        let (y, y1, y2) = (x[k], x[k - 1], x[k - 2]);
        s11 += y1 * y1;
        s12 += y1 * y2;
        s22 += y2 * y2;
        r1 += y * y1;
        r2 += y * y2;
    }
    let det = s11 * s22 - s12 * s12;
    if !(det > 0.0) {
        return (1.0, 0.0);
    }
    let a1 = (r1 * s22 - r2 * s12) / det;
    let a2 = (s11 * r2 - s12 * r1) / det;
    // Complex roots z = ρ·e^{±iθ} of z² − a₁z − a₂ need a₁² + 4a₂ < 0 (so a₂ < 0).
    if !(a1 * a1 + 4.0 * a2 < 0.0) {
        return (1.0, 0.0);
    }
    let radius = crate::math::sqrt(-a2);
    let theta = crate::math::acos((a1 / (2.0 * radius)).clamp(-1.0, 1.0));
    let (sigma, omega) = (crate::math::ln(radius) / DT, theta / DT);
    let natural = crate::math::sqrt(sigma * sigma + omega * omega);
    (-sigma / natural, natural / (2.0 * core::f64::consts::PI))
}

/// The largest |value| over the samples `a..b` of a signal held at every [`NARROW_DECIMATION`]-th sample
/// (`x[j]` at sample `NARROW_DECIMATION·j`): the largest of the held samples inside, refined by a parabola
/// through its neighbours, taken at its vertex or at the window's end the vertex lies beyond (the held rate is
/// ten samples per cycle of the narrow band's fastest content, so a peak falls between two of them), and of
/// the two ends, interpolated
/// linearly (a decaying swing is largest at its window's start, which a held sample may miss by three).
/// 0 for an empty range.
fn largest_decimated(x: &[f64], a: usize, b: usize) -> f64 {
    let at = |i: usize| {
        let (j, frac) = (i / NARROW_DECIMATION, (i % NARROW_DECIMATION) as f64 / NARROW_DECIMATION as f64);
        match (x.get(j), x.get(j + 1)) {
            (Some(&v), Some(&w)) => (v + frac * (w - v)).abs(),
            (Some(&v), None) => v.abs(),
            _ => 0.0,
        }
    };
    if a >= b {
        return 0.0;
    }
    let (lo, hi) = (a.div_ceil(NARROW_DECIMATION), b.div_ceil(NARROW_DECIMATION).min(x.len()));
    let (mut best, mut peak) = (0.0_f64, None);
    for (j, v) in x.iter().enumerate().take(hi).skip(lo) {
        if v.abs() > best {
            (best, peak) = (v.abs(), Some(j));
        }
    }
    if let Some(j) = peak.filter(|&j| j > 0 && j + 1 < x.len()) {
        let (p, c, q) = (x[j - 1].abs(), best, x[j + 1].abs());
        let curvature = p - 2.0 * c + q;
        if curvature < 0.0 {
            // The parabola at its vertex, or at the window's end the vertex lies beyond (in held samples
            // from j).
            let d = NARROW_DECIMATION as f64;
            let t = (0.5 * (p - q) / curvature).clamp(a as f64 / d - j as f64, (b - 1) as f64 / d - j as f64);
            best = best.max(c + 0.5 * (q - p) * t + 0.5 * curvature * t * t);
        }
    }
    best.max(at(a)).max(at(b - 1))
}

/// The rear arrival the front passage's pattern points to, where it disagrees with `picked` (see
/// [`PATTERN_AGREEMENT`]): the best match of the pattern in `window`, the high-passed jerk `kick`'s maximum
/// beside it, provided the rear end rises there as the floor kicks (`score` above zero). `None` keeps
/// `picked`, also when the log is too short for the pattern.
fn front_pattern_rear(
    kick: &[f64],
    score: &[f64],
    front: f64,
    picked: f64,
    window: core::ops::Range<usize>,
) -> Option<f64> {
    let n = kick.len();
    let front = (front + 0.5) as usize;
    let start = front.checked_sub(PATTERN_LEAD)?;
    if front + LANDING_SEARCH.0 >= n {
        return None;
    }
    let search = front + LANDING_SEARCH.0..(front + LANDING_SEARCH.1).min(n);
    let mut landing = search.start;
    for i in search {
        if kick[i] > kick[landing] {
            landing = i;
        }
    }
    let end = landing + PATTERN_TAIL;
    if end > n {
        return None;
    }
    let pattern = &kick[start..end];
    let len = pattern.len();
    let lo = window.start.max(PATTERN_LEAD);
    let hi = window.end.min((n + PATTERN_LEAD).saturating_sub(len));
    let correlation = |i: usize| -> f64 {
        let mut sum = 0.0;
        for (p, k) in pattern.iter().zip(&kick[i - PATTERN_LEAD..]) {
            sum += p * k;
        }
        sum
    };
    // The correlations at CORRELATION_LANES neighbouring places at once, each summed in `correlation`'s
    // order (so with its bits): the lanes share each pattern value and vectorise.
    let correlations = |i: usize| -> [f64; CORRELATION_LANES] {
        let mut sums = [0.0; CORRELATION_LANES];
        let shifted = kick[i - PATTERN_LEAD..].windows(CORRELATION_LANES);
        for (p, k) in pattern.iter().zip(shifted) {
            for (sum, k) in sums.iter_mut().zip(k) {
                *sum += p * k;
            }
        }
        sums
    };
    let mut best = (f64::NEG_INFINITY, lo);
    let mut keep = |c: f64, i: usize| {
        if c > best.0 {
            best = (c, i);
        }
    };
    let mut i = lo;
    while i + CORRELATION_LANES <= hi {
        for (lane, c) in correlations(i).into_iter().enumerate() {
            keep(c, i + lane);
        }
        i += CORRELATION_LANES;
    }
    for i in i..hi {
        keep(correlation(i), i);
    }
    if !(best.0 > 0.0) {
        return None;
    }
    let near = |at: f64| ((at as usize).saturating_sub(3).max(lo), (at as usize + 4).min(hi));
    let (a, b) = near(picked);
    let at_picked = (a..b).map(correlation).fold(f64::NEG_INFINITY, f64::max);
    if at_picked >= PATTERN_AGREEMENT * best.0 {
        return None;
    }
    let matched = argmax(kick, best.1.saturating_sub(3), (best.1 + 4).min(n)).0;
    let rises = (matched as usize).saturating_sub(3)..(matched as usize + 4).min(n);
    score[rises].iter().any(|&s| s > 0.0).then_some(matched)
}

/// Places of the front passage's pattern correlated at once by [`front_pattern_rear`].
const CORRELATION_LANES: usize = 8;

/// Sub-sample position (parabolic interpolation) and value of the maximum of `x[lo..hi]`.
fn argmax(x: &[f64], lo: usize, hi: usize) -> (f64, f64) {
    let mut best = (lo, f64::NEG_INFINITY);
    for (i, &v) in x.iter().enumerate().take(hi).skip(lo) {
        if v > best.1 {
            best = (i, v);
        }
    }
    let (i, v) = best;
    if i == 0 || i + 1 >= x.len() {
        return (i as f64, v);
    }
    let (a, b, c) = (x[i - 1], v, x[i + 1]);
    let denom = a - 2.0 * b + c;
    let shift = if denom < 0.0 { (0.5 * (a - c) / denom).clamp(-0.5, 0.5) } else { 0.0 };
    (i as f64 + shift, v)
}

/// Index of the first local extremum (minimum for `sign < 0`) after `start`, within `max_len` samples.
fn first_extremum(x: &[f64], start: usize, sign: f64, max_len: usize) -> usize {
    let end = (start + max_len).min(x.len() - 1);
    let mut i = start;
    while i < end && x[i + 1] * sign > x[i] * sign {
        i += 1;
    }
    i
}

/// Least-squares line `(intercept at index 0, slope per sample)` through `x[lo..hi]`.
fn line_fit(x: &[f64], lo: usize, hi: usize) -> (f64, f64) {
    let hi = hi.min(x.len());
    let m = (hi - lo) as f64;
    if m < 2.0 {
        return (x.get(lo).copied().unwrap_or(0.0), 0.0);
    }
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for (i, &y) in x.iter().enumerate().take(hi).skip(lo) {
        let t = i as f64;
        sx += t;
        sy += y;
        sxx += t * t;
        sxy += t * y;
    }
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    ((sy - slope * sx) / m, slope)
}

/// Onset (fractional sample index) of a rise towards `sign`: the tangent at the steepest point of
/// `x[from..=to]` (above `baseline`, if any) extrapolated back to the baseline.
fn tangent_onset(x: &[f64], from: usize, to: usize, sign: f64, baseline: Option<(f64, f64)>) -> f64 {
    let base = |i: f64| baseline.map_or(0.0, |(a, b)| a + b * i);
    let mut best = (0.0, from.max(1));
    for i in from.max(1)..to.min(x.len() - 1) {
        let slope = (x[i + 1] - x[i - 1]) / 2.0 * sign - baseline.map_or(0.0, |(_, b)| b) * sign;
        if slope > best.0 {
            best = (slope, i);
        }
    }
    let (slope, i) = best;
    if slope <= 0.0 {
        return i as f64;
    }
    let height = (x[i] - base(i as f64)) * sign;
    i as f64 - height / slope
}

/// Streaming evaluator for the box: takes one sample at a time in fixed memory and emits the evaluation
/// once the crossing is complete. It gives exactly the numbers of [`Evaluator::evaluate`] on the same log.
#[derive(Clone, Debug)]
pub struct StreamingEvaluator {
    evaluator: Evaluator,
    wheelbase_m: f64,
    buffer: Vec<Sample>,
    len: usize,
    /// The approach's mean pitch rate and the excursion threshold, once the approach is in.
    bias: f64,
    threshold: f64,
    above: usize,
    front_at: Option<usize>,
    next_attempt: usize,
    finished: bool,
}

impl StreamingEvaluator {
    /// Sets up a streaming evaluator holding up to `capacity` samples (≥ 1500 for a 15 s window).
    pub fn new(cfg: CriterionConfig, limits: Limits, wheelbase_m: f64, capacity: usize) -> Self {
        Self {
            evaluator: Evaluator::new(cfg, limits, capacity),
            wheelbase_m,
            buffer: alloc::vec![Sample::default(); capacity],
            len: 0,
            bias: 0.0,
            threshold: f64::INFINITY,
            above: 0,
            front_at: None,
            next_attempt: usize::MAX,
            finished: false,
        }
    }

    /// Chooses the method that reaches the verdict (no allocation).
    pub fn set_method(&mut self, method: Method) {
        self.evaluator.set_method(method);
    }

    /// Forgets everything pushed so far (no allocation).
    pub fn reset(&mut self) {
        self.len = 0;
        self.threshold = f64::INFINITY;
        self.above = 0;
        self.front_at = None;
        self.next_attempt = usize::MAX;
        self.finished = false;
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The samples held: the window the evaluation (once emitted) judged.
    pub fn samples(&self) -> &[Sample] {
        &self.buffer[..self.len]
    }

    /// The batch evaluator inside: after an evaluation was emitted, its [`Evaluator::last_spectrum`] and
    /// [`Evaluator::last_pitch_rate`] belong to it.
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// Heap bytes held (buffers of the evaluator and the sample window).
    pub fn heap_bytes(&self) -> usize {
        self.evaluator.heap_bytes() + self.buffer.capacity() * core::mem::size_of::<Sample>()
    }

    /// The stream has ended: judges what it holds as the batch evaluator judges a log that ends there (a
    /// rear oscillation range cut short by at most a fifth is judged, with a warning; shorter is refused
    /// as truncated), unless the evaluation was emitted already (then `None`, as after it every push).
    pub fn finish(&mut self) -> Option<Result<Evaluation, Refusal>> {
        if self.finished {
            return None;
        }
        self.finished = true;
        Some(self.evaluator.evaluate(&self.buffer[..self.len], self.wheelbase_m))
    }

    /// The bias and excursion threshold of the approach `buffer[..quiet]`, as the batch detection takes them.
    fn approach(&mut self, quiet: usize) {
        let approach = &self.buffer[..quiet];
        self.bias = approach.iter().map(|s| s.wy).sum::<f64>() / quiet as f64;
        let bias = self.bias;
        let smooth = |i: usize| {
            let window = &approach[i.saturating_sub(2)..(i + 3).min(quiet)];
            window.iter().map(|s| s.wy).sum::<f64>() / window.len() as f64 - bias
        };
        self.threshold = excursion_threshold(smooth, quiet);
    }

    /// Takes the next sample. Returns the evaluation (or refusal) once, when the crossing is complete.
    pub fn push(&mut self, sample: Sample) -> Option<Result<Evaluation, Refusal>> {
        if self.finished {
            return None;
        }
        let cfg = self.evaluator.cfg;
        let quiet = (cfg.quiet_s * SAMPLE_RATE_HZ) as usize;
        if self.len == self.buffer.len() {
            if self.front_at.is_some() {
                self.finished = true;
                return Some(Err(Refusal::TooLong { samples: self.len + 1, max: self.buffer.len() }));
            }
            // Still waiting for the bump: keep the newest half as the approach.
            let keep = self.buffer.len() / 2;
            self.buffer.copy_within(self.len - keep.., 0);
            self.len = keep;
            self.approach(quiet.min(keep));
            self.above = 0;
        }
        self.buffer[self.len] = sample;
        self.len += 1;
        if self.len <= quiet {
            if self.len == quiet {
                self.approach(quiet);
            }
            return None;
        }
        if self.front_at.is_none() {
            // A trigger only (the batch evaluation below re-detects everything on the buffer): the batch
            // detection's smoothed pitch rate, two samples late, against 0.9 of its threshold, so that it
            // fires no later than the batch detection finds the excursion.
            let recent = &self.buffer[self.len - 5..self.len];
            let smoothed = recent.iter().map(|s| s.wy).sum::<f64>() / 5.0 - self.bias;
            self.above = if smoothed.abs() > 0.9 * self.threshold { self.above + 1 } else { 0 };
            if self.above >= 3 {
                let front = self.len - 3;
                self.front_at = Some(front);
                let lag_max = self.wheelbase_m / (cfg.min_speed_kmh / 3.6 * 0.85);
                let window = 0.55 / (cfg.min_speed_kmh / 3.6 * 0.85);
                self.next_attempt = front + ((lag_max + window + 0.3) * SAMPLE_RATE_HZ) as usize;
            }
            return None;
        }
        if self.len < self.next_attempt {
            return None;
        }
        match self.evaluator.evaluate(&self.buffer[..self.len], self.wheelbase_m) {
            Err(Refusal::Truncated { needed_s, .. }) => {
                let t0 = self.buffer[0].t;
                let needed = ((needed_s - t0) * SAMPLE_RATE_HZ) as usize + 4;
                if needed <= self.len {
                    self.finished = true;
                    return Some(Err(Refusal::Truncated { needed_s, got_s: sample.t }));
                }
                self.next_attempt = needed;
                None
            }
            // A stream can wait for the whole rear range (the batch evaluator only shortens it for a log that
            // has ended), unless the window is full.
            Ok(e) if e.warnings.rear_oscillation_shortened && self.len < self.buffer.len() => {
                let t0 = self.buffer[0].t;
                let end = e.instants.rear_oscillation.start_s + cfg.rear_oscillation_s;
                self.next_attempt = (((end - t0) * SAMPLE_RATE_HZ) as usize + 4).max(self.len + 1);
                None
            }
            result => {
                self.finished = true;
                Some(result)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor_log(az: impl Fn(f64) -> f64, n: usize) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let t = 0.5 + i as f64 * DT;
                Sample { t, az: az(t), ..Sample::default() }
            })
            .collect()
    }

    #[test]
    fn the_front_passages_pattern_overrules_a_kick_where_it_does_not_recur() {
        // Front climb 1 at sample 40, landing 3 at 60; their copy at 160 and 180; a lone kick at 230, stronger
        // than the climb.
        let mut kick = alloc::vec![0.0; 400];
        for (at, v) in [(40, 1.0), (60, 3.0), (160, 0.8), (180, 2.5), (230, 2.0)] {
            kick[at] = v;
        }
        let rising = alloc::vec![1.0; 400];
        let pick = |picked: f64, score: &[f64]| front_pattern_rear(&kick, score, 40.0, picked, 100..300);
        assert_eq!(pick(230.0, &rising), Some(160.0));
        // Where the pattern agrees, the kick found stands.
        assert_eq!(pick(161.0, &rising), None);
        // The pattern's place must be one where the rear end rises as the floor kicks.
        let mut score = rising.clone();
        score[155..170].fill(0.0);
        assert_eq!(pick(230.0, &score), None);
        // A log that ends inside the front passage's pattern keeps the kick found.
        assert_eq!(front_pattern_rear(&kick[..65], &rising[..65], 40.0, 50.0, 45..60), None);
    }

    #[test]
    fn climb_drop_and_rebound_are_the_extremes_in_their_windows() {
        // Climb peak 2 at 0.1 s, drop -3 at 0.3 s, rebound 1.5 at 0.8 s after an arrival at sample 5; a
        // higher value before the arrival, a deeper one after the drop's window and a higher one after the
        // rebound's are not theirs.
        let mut x = alloc::vec![0.0; 200];
        x[2] = 9.0;
        x[15] = 2.0;
        x[35] = -3.0;
        x[85] = 1.5;
        x[60] = -5.0;
        x[190] = 5.0;
        let [drop, rebound, rebound_s] = climb_drop_rebound(&x, 5);
        assert!((drop - 1.5f64.ln()).abs() < 1e-12, "{drop}");
        assert!((rebound - 0.5f64.ln()).abs() < 1e-12, "{rebound}");
        assert!((rebound_s - 0.8).abs() < 1e-12, "{rebound_s}");
        // A flat end and an arrival past the signal stay finite.
        assert_eq!(climb_drop_rebound(&[0.0; 50], 10), [0.0, 0.0, 0.0]);
        assert!(climb_drop_rebound(&x, 500).iter().all(|v| v.is_finite()));
        assert_eq!(climb_drop_rebound(&[], 0), [0.0; 3]);
    }

    #[test]
    fn floor_band_energies_match_a_naive_dft_and_a_sines_closed_form() {
        let two_pi = 2.0 * core::f64::consts::PI;
        // Three sines in different bands over a 1.3 s window (from 1.0 s) of a log starting at 0.5 s, plus
        // an offset the window's mean takes out.
        let az = |t: f64| {
            9.81 + 0.8 * crate::math::sin(two_pi * 1.5 * t)
                + 0.3 * crate::math::sin(two_pi * 5.9 * t + 0.4)
                + 0.05 * crate::math::cos(two_pi * 11.0 * t)
        };
        let samples = floor_log(az, 400);
        let window = Range { start_s: 1.0, end_s: 2.3 };
        let mut tapered = alloc::vec![0.0; FLOOR_SAMPLES];
        let level = alloc::vec![0.0; samples.len()];
        tapered_floor(&samples, (&level, 0.0), window, &mut tapered);
        let mut plan = EsdPlan::new(FLOOR_SAMPLES, DT);
        let mut esd = alloc::vec![0.0; FLOOR_SAMPLES / 2 + 1];
        plan.esd(&tapered, &mut esd);
        let got = band_energies(&esd, &band_bins(plan.df(), esd.len()), plan.df());
        // The naive DFT of the same segment, tapered by numpy's `hanning` (w_k = 0.5 − 0.5 cos(2πk/(L−1))).
        let (i0, len) = (50, 130);
        let segment: Vec<f64> = (0..len).map(|k| samples[i0 + k].az).collect();
        let mean = segment.iter().sum::<f64>() / len as f64;
        let x: Vec<f64> = segment
            .iter()
            .enumerate()
            .map(|(k, v)| (v - mean) * (0.5 - 0.5 * crate::math::cos(two_pi * k as f64 / (len - 1) as f64)))
            .collect();
        let df = 1.0 / (FLOOR_SAMPLES as f64 * DT);
        for (b, &(lo, hi)) in FLOOR_BANDS_HZ.iter().enumerate() {
            let mut energy = 0.0;
            for bin in 0..=FLOOR_SAMPLES / 2 {
                let f = bin as f64 * df;
                if !(lo..hi).contains(&f) {
                    continue;
                }
                let (mut re, mut im) = (0.0, 0.0);
                for (k, v) in x.iter().enumerate() {
                    let phase = two_pi * (bin * k) as f64 / FLOOR_SAMPLES as f64;
                    re += v * crate::math::cos(phase);
                    im -= v * crate::math::sin(phase);
                }
                energy += 2.0 * DT * DT * (re * re + im * im) * df;
            }
            let want = crate::math::ln(energy.max(FLOOR_ENERGY_FLOOR));
            assert!((got[b] - want).abs() < 1e-9, "band {b}: {} vs {want}", got[b]);
        }
        // Closed form: a sine of amplitude A carries A²/2 per second, the Hann taper keeps 3/8 of it. The
        // taper spreads a sine over ±2/(1.3 s): the 1.5 Hz one over the three body-mode bands together.
        let energy = |bands: core::ops::Range<usize>| got[bands].iter().map(|&e| crate::math::exp(e)).sum::<f64>();
        for (bands, amplitude) in [(0..3, 0.8), (3..4, 0.3), (4..5, 0.05)] {
            let want = amplitude * amplitude / 2.0 * 0.375 * (len - 1) as f64 * DT;
            let ratio = energy(bands.clone()) / want;
            assert!((0.95..1.05).contains(&ratio), "bands {bands:?}: {ratio}");
        }
        // The empty 16–30 Hz band sits far below the others (leakage only), the floor keeps it finite.
        assert!(got[5] < got[4] - 8.0 && got[5] >= crate::math::ln(FLOOR_ENERGY_FLOOR));
        // The front end's windows: az + lever·pitch_accel, the floor of a box sitting at the lever.
        let pitch_accel: Vec<f64> = samples.iter().map(|s| 0.4 * crate::math::sin(two_pi * 2.2 * s.t)).collect();
        let lever = -1.7;
        tapered_floor(&samples, (&pitch_accel, lever), window, &mut tapered);
        let moved: Vec<Sample> =
            samples.iter().zip(&pitch_accel).map(|(s, p)| Sample { az: s.az + lever * p, ..*s }).collect();
        let mut want = alloc::vec![0.0; FLOOR_SAMPLES];
        tapered_floor(&moved, (&level, 0.0), window, &mut want);
        assert!(tapered.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-12));
        assert!((tapered[60] - want[60]).abs() < 1e-12 && tapered[60] != 0.0);
    }

    #[test]
    fn a_floor_window_past_the_log_is_cut_and_an_empty_one_gives_the_floor() {
        let samples = floor_log(|t| 9.81 + crate::math::sin(7.0 * t), 300);
        let mut out = alloc::vec![1.0; FLOOR_SAMPLES];
        let level = alloc::vec![0.0; samples.len()];
        tapered_floor(&samples, (&level, 0.0), Range { start_s: 3.0, end_s: 9.0 }, &mut out);
        assert!(out[..50].iter().any(|&v| v != 0.0) && out[50..].iter().all(|&v| v == 0.0));
        tapered_floor(&samples, (&level, 0.0), Range { start_s: 9.0, end_s: 12.0 }, &mut out);
        assert!(out.iter().all(|&v| v == 0.0));
        let df = 100.0 / FLOOR_SAMPLES as f64;
        let floor = band_energies(&[0.0; FLOOR_SAMPLES / 2 + 1], &band_bins(df, FLOOR_SAMPLES / 2 + 1), df);
        assert!(floor.iter().all(|&v| v == crate::math::ln(FLOOR_ENERGY_FLOOR)));
    }

    #[test]
    fn features_put_the_floor_energies_where_their_names_say() {
        let axle = AxleResult::default();
        let floor: [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS] =
            core::array::from_fn(|w| core::array::from_fn(|b| (10 * w + b) as f64));
        let f = features(&axle, &axle, &floor);
        for (w, window) in FLOOR_WINDOW_NAMES.iter().enumerate() {
            for (b, (lo, hi)) in FLOOR_BANDS_HZ.iter().enumerate() {
                let name = alloc::format!("ln_floor_{window}_{lo}_{hi}_hz");
                let i = FEATURE_NAMES.iter().position(|n| *n == name).unwrap_or_else(|| panic!("{name}"));
                assert_eq!(f[i], (10 * w + b) as f64, "{name}");
            }
        }
    }

    #[test]
    fn largest_of_a_decimated_swing_matches_the_full_rate_one() {
        // A decaying 1.6 Hz swing at 100 Hz, and the same held at every 4th sample: over windows of the
        // swings' lengths at every offset, the held samples give the full-rate largest value within 3 %.
        let full: Vec<f64> = (0..400)
            .map(|i| {
                let t = i as f64 * DT;
                crate::math::exp(-1.2 * t) * crate::math::sin(2.0 * core::f64::consts::PI * 1.6 * t + 0.3)
            })
            .collect();
        let held: Vec<f64> = full.iter().step_by(NARROW_DECIMATION).copied().collect();
        for length in [15, 35, 50] {
            for a in 0..(400 - length) {
                let want = full[a..a + length].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let got = largest_decimated(&held, a, a + length);
                assert!((got - want).abs() <= 0.03 * want.max(0.05), "{a}..{}: {got} vs {want}", a + length);
            }
        }
        assert_eq!(largest_decimated(&held, 10, 10), 0.0);
    }

    #[test]
    fn second_order_mode_recovers_a_sampled_damped_oscillator() {
        // x_k = e^{−ζωt}·cos(ω_d·t) follows a second-order autoregression exactly (no noise), so the fit
        // gives back the oscillator's damping ratio and natural frequency (closed form).
        for (zeta, f) in [(0.05, 1.2), (0.25, 1.5), (0.4, 1.0)] {
            let omega = 2.0 * core::f64::consts::PI * f;
            let damped = omega * crate::math::sqrt(1.0 - zeta * zeta);
            let x: Vec<f64> = (0..300)
                .map(|k| {
                    let t = k as f64 * DT;
                    crate::math::exp(-zeta * omega * t) * crate::math::cos(damped * t)
                })
                .collect();
            let (z, hz) = second_order_mode(&x);
            assert!((z - zeta).abs() < 1e-9 && (hz - f).abs() < 1e-9, "ζ {zeta} → {z}, f {f} → {hz}");
        }
        // A pure decay has real roots; too short a range gives no fit.
        let decay: Vec<f64> = (0..100).map(|k| crate::math::exp(-0.05 * f64::from(k))).collect();
        assert_eq!(second_order_mode(&decay), (1.0, 0.0));
        assert_eq!(second_order_mode(&decay[..10]), (1.0, 0.0));
    }

    #[test]
    fn half_cycle_decay_follows_its_sample_by_sample_definition() {
        // The definition: each sample classified against ±floor, a half-cycle ended by the opposite sign.
        let reference = |x: &[f64], base: f64, floor: f64| {
            let (mut peaks, mut count, mut sign, mut peak) = ([0.0_f64; 6], 0, 0.0_f64, 0.0_f64);
            for &v in x {
                let d = v - base;
                let s = if d > floor {
                    1.0
                } else if d < -floor {
                    -1.0
                } else {
                    0.0
                };
                if s != 0.0 && s != sign {
                    if sign != 0.0 {
                        peaks[count] = peak;
                        count += 1;
                        if count == peaks.len() {
                            break;
                        }
                    }
                    (sign, peak) = (s, 0.0);
                }
                if sign != 0.0 && d * sign > peak {
                    peak = d * sign;
                }
            }
            if count < 3 {
                return 0.0;
            }
            (2..count).map(|k| peaks[k] / peaks[k - 1]).sum::<f64>() / (count - 2) as f64
        };
        let mut rng = crate::rng::Rng::new(11);
        for (decay, noise) in [(0.3, 0.0), (0.8, 0.05), (1.5, 0.2), (0.0, 0.3)] {
            let x: Vec<f64> = (0..300)
                .map(|k| {
                    let t = k as f64 * DT;
                    crate::math::exp(-decay * t) * crate::math::sin(9.0 * t) + noise * rng.normal() + 0.1
                })
                .collect();
            for (lo, hi, floor) in [(0, 300, 0.05), (40, 200, 0.2), (10, 12, 0.01), (0, 300, 2.0)] {
                let got = half_cycle_decay(&x, lo, hi, 0.1, floor);
                let want = reference(&x[lo..hi], 0.1, floor);
                assert_eq!(got.to_bits(), want.to_bits(), "decay {decay}, noise {noise}, {lo}..{hi}, floor {floor}");
            }
        }
    }

    #[test]
    fn rms_and_bounded() {
        assert_eq!(rms(&[]), 0.0);
        assert!((rms(&[3.0, -4.0]) - crate::math::sqrt(12.5)).abs() < 1e-15);
        assert_eq!(bounded(5.0, 0.0, 2.0), 2.0);
        assert!(bounded(f64::NAN, 0.0, 2.0).is_nan());
    }
}

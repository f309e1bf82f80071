//! What the criterion reports of a crossing: the ranges, each axle's evidence, the warnings and the verdict.

use super::floor::FloorEnergies;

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
    /// The verdict of an axle pair that passes (`true`) or fails as given.
    pub fn of_axles(front_passes: bool, rear_passes: bool) -> Self {
        match (front_passes, rear_passes) {
            (true, true) => Condition::Intact,
            (false, true) => Condition::FrontDegraded,
            (true, false) => Condition::RearDegraded,
            (false, false) => Condition::BothDegraded,
        }
    }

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
    /// [`BOX_BEHIND_FRONT_AXLE_SHARE`](super::BOX_BEHIND_FRONT_AXLE_SHARE)): ln of its RMS over the axle's oscillation range over its RMS over the
    /// axle's excitation range. NaN without `az`.
    pub end_free_ratio: f64,
    /// ln of the end's RMS over the late rear oscillation range (from [`LATE_START_S`](super::LATE_START_S) on) over its RMS over
    /// the axle's excitation range: how much of the motion the axle started is left at the end. NaN without
    /// `az`.
    pub end_late_ratio: f64,
    /// Damping ratio of the end's free oscillation in the axle's oscillation range (a second-order
    /// autoregressive fit; 1 when it does not oscillate). NaN without `az`.
    pub end_damping: f64,
    /// Natural frequency of that fit, Hz (0 when it does not oscillate). NaN without `az`.
    pub end_frequency_hz: f64,
    /// The end's swings after the excitation: ln of its largest excursion in each of the
    /// [`SWING_WINDOWS_S`](super::SWING_WINDOWS_S) after the axle's excitation range over its largest in the excitation range (and
    /// [`SWING_EXCITATION_TAIL_S`](super::SWING_EXCITATION_TAIL_S) past it), in the band up to [`SWING_BAND_HI_HZ`](super::SWING_BAND_HI_HZ). A damper takes most
    /// of the first swing out; a friction alone, only a fixed amount per swing. NaN without `az`.
    pub end_swing_ratios: [f64; 3],
    /// The end's climb and what follows it, in the band up to [`CLIMB_BAND_HI_HZ`](super::CLIMB_BAND_HI_HZ) (see
    /// [`CLIMB_SEARCH_S`](super::CLIMB_SEARCH_S)): ln of the deepest drop after the climb's peak over that peak. An intact damper
    /// pulls the body down hard while its wheel drops off the bump (rebound, the stiff direction); a friction
    /// pulls with the same force both ways. NaN without `az`.
    pub end_drop_ratio: f64,
    /// ln of the rebound after that drop (the end's highest acceleration) over the drop's depth. NaN without
    /// `az`.
    pub end_rebound_ratio: f64,
    /// Time from the axle's arrival to that rebound's peak, s: a damper's force leads the spring's, so an
    /// intact end rebounds earlier. NaN without `az`.
    pub end_rebound_s: f64,
    /// The roll rate's RMS (its approach mean removed) over the axle's oscillation range, over the pitch
    /// rate's RMS there: near 0.15 for an intact axle at a square-on crossing in the model, about 4 times that
    /// with one of its absorbers oil-empty (see `criterion::roll`). Read by the side model. NaN without `wx`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_ratio: f64,
    /// The roll rate's largest excursion from its approach mean in that range, rad/s, signed as `wx` (positive
    /// lifts the left side). Read by the side model. NaN without `wx`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_peak_rad_s: f64,
    /// The roll rate's regression on the bias-free pitch rate over the oscillation range (`Σ wx·wy / Σ wy²`):
    /// how much the body rolls with the pitch it rings at. One worn absorber couples the two, with a sign
    /// that names its side; an oblique crossing adds its own share (see `criterion::roll`). NaN without `wx`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_coupling: f64,
    /// The same regression on the floor's vertical acceleration (`az`, its approach mean removed), rad/s per
    /// m/s². NaN without `wx` or `az`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_heave_coupling: f64,
    /// The roll angle the body gained over the axle's excitation range, rad (positive lifts the left side):
    /// at an oblique crossing, the side that climbed first. NaN without `wx`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_climb_rad: f64,
    /// The roll rate's largest excursion over the excitation range, rad/s, signed as `wx`. NaN without `wx`.
    #[cfg_attr(feature = "serde", serde(default = "nan"))]
    pub roll_climb_peak_rad_s: f64,
    /// The combined method's score (the axle fails above 0); `None` under the paper's method.
    pub score: Option<f64>,
    /// The damping estimate: the share of an intact absorber's damping left on this axle (its two corners'
    /// mean), `[5 %, 50 %, 95 %]` of what the sweep's axles of this score kept (the 50 % is the estimate,
    /// the others its 90 % interval); `None` under the paper's method or without the limits file's tables.
    #[cfg_attr(feature = "serde", serde(default))]
    pub damping_left: Option<[f64; 3]>,
    /// The side evidence: the probability that this axle's left corner is the worn one, given that one of
    /// its two is (the limits file's side model on the roll values above; see
    /// [`crate::combined::SideModel`]). `None` under the paper's method, without `wx` or without the model.
    #[cfg_attr(feature = "serde", serde(default))]
    pub left_worn_probability: Option<f64>,
}

/// The value of an evidence field that an older record does not have.
#[cfg(feature = "serde")]
fn nan() -> f64 {
    f64::NAN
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
    /// The log ends inside the rear oscillation range (but after [`SHORTENED_FRACTION`](super::SHORTENED_FRACTION) of it).
    pub rear_oscillation_shortened: bool,
    /// A second crossing follows in the log after the judged one's rear oscillation range: the first is judged.
    pub second_crossing: bool,
    /// The combined method was asked for but the log has no `az`, which its evidence needs: the paper's
    /// criterion (K against the limits) judged instead.
    pub paper_method_without_az: bool,
    /// The combined method was asked for but the log has `az` and no `wx`, whose roll evidence it needs: the
    /// paper's criterion judged instead.
    pub paper_method_without_wx: bool,
}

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
                self.paper_method_without_wx,
                "the log has no wx, whose roll evidence the combined method needs: judged by the paper's criterion (K) instead",
            ),
            (self.second_crossing, "a second crossing follows the first in the log: the first is judged"),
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
    /// [`FLOOR_BANDS_HZ`](super::FLOOR_BANDS_HZ), per window of [`FLOOR_WINDOW_NAMES`](super::FLOOR_WINDOW_NAMES): how much of the crossing the suspension
    /// passes to the body, band by band. NaN without `az`.
    pub floor_band_energies: FloorEnergies,
    /// Warnings.
    pub warnings: Warnings,
}

impl Evaluation {
    /// The four corners' verdicts ([`Corners::of`] the two axles).
    pub fn corners(&self) -> Corners {
        Corners::of(&self.front, &self.rear)
    }
}

/// What vdamp says of one corner's absorber.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum CornerState {
    /// Its axle passes.
    Pass,
    /// Its axle fails, and this corner is the worn one (the likelier of the two by the side evidence, or
    /// either when there is none).
    Fail,
    /// Its axle fails and the side evidence names the other corner. Whether this one is worn too the roll
    /// cannot tell (two worn absorbers roll the body as little as two intact ones): absorbers are replaced
    /// in pairs.
    Partner,
}

impl CornerState {
    /// The snake_case name used in JSON and text.
    pub fn name(self) -> &'static str {
        match self {
            CornerState::Pass => "pass",
            CornerState::Fail => "fail",
            CornerState::Partner => "partner",
        }
    }
}

/// The verdict on one corner: its state and the evidence it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CornerResult {
    /// The corner's state.
    pub state: CornerState,
    /// Its axle's decision value: the combined method's score, or the paper's K.
    pub score: f64,
    /// The value the score fails above: 0 for the score, the limit for K.
    pub threshold: f64,
    /// The probability that this corner is its axle's worn one, given that one of the two is (the side
    /// evidence, [`AxleResult::left_worn_probability`]); `None` without it.
    pub worn_probability: Option<f64>,
}

/// The four corners' verdicts, as the car is seen from above.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Corners {
    /// Front left.
    pub fl: CornerResult,
    /// Front right.
    pub fr: CornerResult,
    /// Rear left.
    pub rl: CornerResult,
    /// Rear right.
    pub rr: CornerResult,
}

impl Corners {
    /// The corner names in [`Corners::as_array`] order.
    pub const NAMES: [&'static str; 4] = ["fl", "fr", "rl", "rr"];

    /// The corners of a judged crossing's two axles. A passing axle's corners pass. A failing axle's
    /// corner with the higher [`AxleResult::left_worn_probability`] fails and its partner is
    /// [`CornerState::Partner`]; without side evidence (or at exactly one half) both fail.
    pub fn of(front: &AxleResult, rear: &AxleResult) -> Self {
        let [fl, fr] = axle_corners(front);
        let [rl, rr] = axle_corners(rear);
        Self { fl, fr, rl, rr }
    }

    /// `[fl, fr, rl, rr]`.
    pub fn as_array(&self) -> [CornerResult; 4] {
        [self.fl, self.fr, self.rl, self.rr]
    }

    /// Whether any corner fails (or is a failing axle's partner).
    pub fn any_fails(&self) -> bool {
        self.as_array().iter().any(|c| c.state != CornerState::Pass)
    }
}

/// `[left, right]` corner verdicts of one axle.
fn axle_corners(axle: &AxleResult) -> [CornerResult; 2] {
    let (score, threshold) = match axle.score {
        Some(score) => (score, 0.0),
        None => (axle.k, axle.limit),
    };
    let left = axle.left_worn_probability;
    let probabilities = [left, left.map(|p| 1.0 - p)];
    let states = if axle.pass {
        [CornerState::Pass; 2]
    } else {
        match left {
            Some(p) if p > 0.5 => [CornerState::Fail, CornerState::Partner],
            Some(p) if p < 0.5 => [CornerState::Partner, CornerState::Fail],
            _ => [CornerState::Fail; 2],
        }
    };
    [0, 1].map(|i| CornerResult { state: states[i], score, threshold, worn_probability: probabilities[i] })
}

#[cfg(test)]
mod corner_tests {
    use super::*;

    fn axle(pass: bool, left: Option<f64>) -> AxleResult {
        AxleResult {
            pass,
            score: Some(if pass { -1.0 } else { 2.0 }),
            left_worn_probability: left,
            ..AxleResult::default()
        }
    }

    #[test]
    fn a_failing_axle_names_its_likelier_corner_and_a_passing_one_none() {
        let c = Corners::of(&axle(false, Some(0.8)), &axle(true, Some(0.1)));
        let states = c.as_array().map(|c| c.state);
        assert_eq!(states, [CornerState::Fail, CornerState::Partner, CornerState::Pass, CornerState::Pass]);
        assert_eq!(c.fr.worn_probability.map(|p| (p * 10.0).round()), Some(2.0));
        assert_eq!((c.fl.score, c.fl.threshold), (2.0, 0.0));
        let c = Corners::of(&axle(true, None), &axle(false, Some(0.3)));
        assert_eq!(c.as_array().map(|c| c.state)[2..], [CornerState::Partner, CornerState::Fail]);
        assert!(c.any_fails());
        // No side evidence: both corners of a failing axle fail.
        let c = Corners::of(&axle(false, None), &axle(true, None));
        assert_eq!(c.as_array().map(|c| c.state)[..2], [CornerState::Fail; 2]);
        assert!(!Corners::of(&axle(true, None), &axle(true, None)).any_fails());
    }

    #[test]
    fn under_the_papers_method_a_corner_shows_its_axles_k_and_limit() {
        let paper = AxleResult { k: 700.0, limit: 594.0, pass: false, ..AxleResult::default() };
        let c = Corners::of(&paper, &paper);
        assert_eq!((c.rl.score, c.rl.threshold, c.rl.state), (700.0, 594.0, CornerState::Fail));
    }
}

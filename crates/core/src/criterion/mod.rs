//! The pitch-ESD damper criterion and the evidence beside it, stage by stage: detection of the two axle
//! crossings ([`detect`]), the four ranges ([`ranges`]), their energy spectral densities and the paper's
//! criterion K per axle ([`esd`]), the motion of the body's two ends ([`ends`]) and the floor's spectrum
//! ([`floor`]). [`Stages`] runs them on one log in buffers planned once; [`crate::evaluator`] turns what
//! they measure into a verdict by a method.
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
//! Everything after [`Stages::new`] runs in buffers allocated there: no heap allocation on the evaluation
//! path.

mod config;
pub mod detect;
pub mod ends;
pub mod esd;
pub mod floor;
pub mod gate;
pub mod ranges;
mod refusal;
mod roll;
mod verdict;

use alloc::vec::Vec;

pub use config::{CriterionConfig, BOX_BEHIND_FRONT_AXLE_SHARE, BOX_LATERAL_OFFSET_M};
pub use ends::{
    BODY_BAND_HZ, CLIMB_BAND_HI_HZ, CLIMB_SEARCH_S, LATE_START_S, SWING_BAND_HI_HZ, SWING_EXCITATION_TAIL_S,
    SWING_WINDOWS_S,
};
pub use floor::{
    FloorEnergies, FLOOR_BANDS_HZ, FLOOR_ENERGY_FLOOR, FLOOR_FEATURES, FLOOR_FEATURE_NAMES, FLOOR_SAMPLES,
    FLOOR_WINDOWS, FLOOR_WINDOW_NAMES,
};
pub use ranges::{sample_index, SHORTENED_FRACTION};
pub use refusal::{Refusal, AT_REST_TOLERANCE, SPIKE_M_S2, SPIKE_RAD_S};
pub use verdict::{
    AxleResult, Condition, CornerResult, CornerState, Corners, Evaluation, Instants, Limits, Range, Warnings,
};

use crate::sample::{Sample, SAMPLE_RATE_HZ};
use crate::signal::{BandPass, EsdPlan, HighPass, NARROW_DECIMATION};

/// The sampling interval of a log, s.
pub(crate) const DT: f64 = 1.0 / SAMPLE_RATE_HZ;

/// Shortest wheelbase the criterion accepts, m (below any passenger car's).
pub const MIN_WHEELBASE_M: f64 = 1.5;
/// Longest wheelbase the criterion accepts, m (above any passenger car's).
pub const MAX_WHEELBASE_M: f64 = 4.5;
/// A log must hold this much after the quiet approach to hold a crossing, s.
pub const MIN_CROSSING_S: f64 = 3.0;

/// What the stages measure of one crossing, before a method turns it into a verdict.
#[allow(clippy::struct_excessive_bools)] // independent observations, each reported as such
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Front axle: K and its spectra, the decays and the end evidence; no limit, score or verdict yet.
    pub front: AxleResult,
    /// Rear axle, likewise.
    pub rear: AxleResult,
    /// Detected speed, m/s.
    pub speed_mps: f64,
    /// Detected instants and ranges.
    pub instants: Instants,
    /// Gyro bias removed from the pitch rate, rad/s.
    pub gyro_bias_rad_s: f64,
    /// Pitch-rate noise in the approach, rad/s.
    pub noise_rad_s: f64,
    /// The floor's band energies ([`Evaluation::floor_band_energies`]); NaN without `az`.
    pub floor_band_energies: FloorEnergies,
    /// Whether the log has `az`, which the end evidence and the floor's spectrum need.
    pub has_az: bool,
    /// Whether the log has `wx`, which the roll evidence needs.
    pub has_wx: bool,
    /// The log's speed column and wheelbase / time between the axles differ by more than 10 %.
    pub speed_column_disagrees: bool,
    /// The log ends inside the rear oscillation range (but after [`SHORTENED_FRACTION`] of it).
    pub rear_oscillation_shortened: bool,
    /// A second crossing follows the judged one ([`detect`]'s test): the first is judged.
    pub second_crossing: bool,
}

/// The criterion's stages with their buffers: planned once for logs of up to `capacity` samples, then
/// measures any number of crossings without allocating.
#[derive(Clone, Debug)]
pub struct Stages {
    cfg: CriterionConfig,
    plan: EsdPlan,
    /// The floor spectrum's transforms ([`FLOOR_SAMPLES`]) and the bins of each of its bands.
    floor_plan: EsdPlan,
    floor_bins: [core::ops::Range<usize>; FLOOR_BANDS_HZ.len()],
    capacity: usize,
    pitch: Vec<f64>,
    smooth: Vec<f64>,
    az_smooth: Vec<f64>,
    jerk: Vec<f64>,
    /// The smoothed `az` above the body modes ([`detect::KICK_HIGH_PASS_HZ`]), and its jerk: the rear
    /// wheels' kick.
    kick_high_pass: HighPass,
    az_high: Vec<f64>,
    kick: Vec<f64>,
    /// Rear-axle detection score per sample.
    score: Vec<f64>,
    /// Pitch acceleration (derivative of the smoothed pitch rate), rad/s².
    pitch_accel: Vec<f64>,
    /// The same above the body modes ([`detect::KICK_HIGH_PASS_HZ`]): with `az_high`, the jerks of the body's
    /// two ends at a kick.
    pitch_accel_high: Vec<f64>,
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
    /// ESDs of the last measurement's four ranges (front excitation, front oscillation, rear excitation,
    /// rear oscillation), kept for plots.
    last: [Vec<f64>; 4],
    /// ESDs of two windows of the floor's spectrum.
    floor_spectra: [Vec<f64>; 2],
}

impl Stages {
    /// Plans the stages for logs of up to `capacity` samples.
    pub fn new(cfg: CriterionConfig, capacity: usize) -> Self {
        let n = cfg.padded_samples.max(2).next_power_of_two();
        Self {
            cfg,
            plan: EsdPlan::new(n, DT),
            floor_plan: EsdPlan::new(FLOOR_SAMPLES, DT),
            floor_bins: floor::band_bins(1.0 / (FLOOR_SAMPLES as f64 * DT), FLOOR_SAMPLES / 2 + 1),
            capacity,
            pitch: alloc::vec![0.0; capacity],
            smooth: alloc::vec![0.0; capacity],
            az_smooth: alloc::vec![0.0; capacity],
            jerk: alloc::vec![0.0; capacity],
            kick_high_pass: HighPass::new(detect::KICK_HIGH_PASS_HZ, DT),
            az_high: alloc::vec![0.0; capacity],
            kick: alloc::vec![0.0; capacity],
            score: alloc::vec![0.0; capacity],
            pitch_accel: alloc::vec![0.0; capacity],
            pitch_accel_high: alloc::vec![0.0; capacity],
            band: BandPass::new(ends::BAND_SAMPLES, DT, BODY_BAND_HZ.0, BODY_BAND_HZ.1),
            front_end: alloc::vec![0.0; ends::BAND_SAMPLES],
            rear_end: alloc::vec![0.0; ends::BAND_SAMPLES],
            front_swing: alloc::vec![0.0; ends::BAND_SAMPLES / NARROW_DECIMATION],
            rear_swing: alloc::vec![0.0; ends::BAND_SAMPLES / NARROW_DECIMATION],
            front_climb: alloc::vec![0.0; ends::BAND_SAMPLES],
            rear_climb: alloc::vec![0.0; ends::BAND_SAMPLES],
            floor_centre: alloc::vec![0.0; ends::BAND_SAMPLES],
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

    /// The longest log, in samples, the stages were planned for.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// ESD of range `i` (0 front excitation, 1 front oscillation, 2 rear excitation, 3 rear oscillation) of
    /// the last successful measurement, bins 0..=N/2; bin `k` is at `k · bin_hz()`.
    pub fn last_spectrum(&self, i: usize) -> &[f64] {
        &self.last[i.min(3)]
    }

    /// Frequency spacing of the spectra, Hz.
    pub fn bin_hz(&self) -> f64 {
        self.plan.df()
    }

    /// The bias-free pitch rate of the last measurement (first `n` samples of the log).
    pub fn last_pitch_rate(&self, n: usize) -> &[f64] {
        &self.pitch[..n.min(self.pitch.len())]
    }

    /// Heap bytes held by the buffers and plans.
    pub fn heap_bytes(&self) -> usize {
        let buffers = [
            &self.pitch,
            &self.smooth,
            &self.az_smooth,
            &self.jerk,
            &self.az_high,
            &self.kick,
            &self.score,
            &self.pitch_accel,
            &self.pitch_accel_high,
            &self.front_end,
            &self.rear_end,
            &self.front_swing,
            &self.rear_swing,
            &self.front_climb,
            &self.rear_climb,
            &self.floor_centre,
            &self.range,
            &self.range_pair,
        ];
        (buffers.iter().map(|b| b.capacity()).sum::<usize>()
            + self.last.iter().chain(&self.floor_spectra).map(Vec::capacity).sum::<usize>())
            * core::mem::size_of::<f64>()
            + self.plan.heap_bytes()
            + self.floor_plan.heap_bytes()
            + self.band.heap_bytes()
    }

    /// Measures one crossing of 100 Hz samples: detection, ranges, K per axle, the decays and, where the
    /// log has `az`, the end evidence and the floor's spectrum. `speed_mps`, a log's speed column, replaces
    /// wheelbase / time between the axles as the speed (see [`detect`]).
    ///
    /// # Errors
    /// A [`Refusal`] when the log cannot be judged.
    pub fn measure(
        &mut self,
        samples: &[Sample],
        wheelbase_m: f64,
        speed_mps: Option<&[f64]>,
    ) -> Result<Measurement, Refusal> {
        let n = samples.len();
        if n > self.capacity {
            return Err(Refusal::TooLong { samples: n, max: self.capacity });
        }
        if !(MIN_WHEELBASE_M..=MAX_WHEELBASE_M).contains(&wheelbase_m) {
            return Err(Refusal::BadWheelbase { wheelbase_m });
        }
        if n < self.cfg.quiet_samples() + (MIN_CROSSING_S * SAMPLE_RATE_HZ) as usize {
            return Err(Refusal::TooShort { got_s: n as f64 * DT });
        }
        // The approach first: a gyro in deg/s read as rad/s is noisy there, and spiky everywhere.
        let approach = detect::smoothing::approach_statistics(samples.iter().map(|s| s.wy), self.cfg.quiet_samples());
        if !(approach.1 < detect::smoothing::MAX_APPROACH_NOISE_RAD_S) {
            return Err(Refusal::NoisyApproach { noise_rad_s: approach.1, window_s: self.cfg.quiet_s });
        }
        gate::check_channels(samples, self.cfg.quiet_samples())?;
        let detection = match self.detect(samples, wheelbase_m, speed_mps, approach) {
            Err(Refusal::NoCrossing)
                if gate::crossing_in_wx(samples, self.cfg.quiet_samples(), &mut self.jerk, &mut self.score) =>
            {
                return Err(Refusal::CrossingInRollAxis);
            }
            detection => detection?,
        };
        let (instants, rear_oscillation_shortened) = ranges::cut(&self.cfg, &detection, samples)?;
        let second_crossing = detection.has_az
            && self.second_crossing(n, &detection, sample_index(instants.rear_oscillation.end_s, samples[0].t, n));
        let (mut front, mut rear) = self.paper_criterion(samples, &instants, wheelbase_m);
        self.decays(samples, &instants, &detection, &mut front, &mut rear);
        let has_wx = samples.iter().all(|s| s.wx.is_finite());
        self.roll_evidence(samples, &instants, has_wx, &mut front, &mut rear);
        let mut floor_band_energies = [[f64::NAN; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];
        if detection.has_az {
            self.end_evidence(samples, &instants, wheelbase_m, has_wx, &mut front, &mut rear);
            floor_band_energies = self.floor_band_energies(samples, &instants, wheelbase_m);
        }
        Ok(Measurement {
            front,
            rear,
            speed_mps: detection.speed_mps,
            instants,
            gyro_bias_rad_s: detection.bias,
            noise_rad_s: detection.noise,
            floor_band_energies,
            has_az: detection.has_az,
            has_wx,
            speed_column_disagrees: detection.speed_column_disagrees,
            rear_oscillation_shortened,
            second_crossing,
        })
    }
}

//! The verdict on a crossing: the criterion's [`Stages`] measure it, a [`Method`] judges each axle
//! (the paper's K against its limits, or the combined method's score), in batch ([`Evaluator::evaluate`])
//! and streaming ([`StreamingEvaluator::push`]) form.
//!
//! Everything after [`Evaluator::new`] runs in buffers allocated there: no heap allocation on the
//! evaluation path.

mod streaming;

pub use streaming::{first_attempt_s, StreamingEvaluator};

use crate::combined::{features, CombinedModel};
use crate::criterion::{Condition, CriterionConfig, Evaluation, Limits, Measurement, Refusal, Stages, Warnings};
use crate::sample::Sample;

/// The methods by name, as limit files, the command line and Python spell them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum MethodName {
    /// The paper's criterion alone.
    PaperEsd,
    /// The combined method.
    Combined,
}

impl MethodName {
    /// Every method, the default first.
    pub const ALL: [MethodName; 2] = [MethodName::Combined, MethodName::PaperEsd];

    /// The name used in limit files and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodName::PaperEsd => "paper_esd",
            MethodName::Combined => "combined",
        }
    }
}

impl core::fmt::Display for MethodName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl core::str::FromStr for MethodName {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        MethodName::ALL.into_iter().find(|m| m.as_str() == s).ok_or(UnknownMethod)
    }
}

/// A method name that is neither `combined` nor `paper_esd`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown method: expected combined or paper_esd")]
pub struct UnknownMethod;

/// How the verdict is reached from a crossing's evidence.
// The model's standardisation is about a kilobyte held once per evaluator (its networks are on the heap);
// boxing it would allocate for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// The paper's criterion: an axle fails when its K exceeds its [`Limits`] value.
    PaperEsd,
    /// K combined with the motion of the body's two ends in a model of the four cases (see
    /// [`CombinedModel`], [`crate::combined::FEATURE_NAMES`]).
    Combined(CombinedModel),
}

impl Method {
    /// The method's name.
    pub fn kind(&self) -> MethodName {
        match self {
            Method::PaperEsd => MethodName::PaperEsd,
            Method::Combined(_) => MethodName::Combined,
        }
    }

    /// The name used in limit files and JSON.
    pub fn name(&self) -> &'static str {
        self.kind().as_str()
    }
}

/// Speeds the paper calls nominal, km/h; outside them (but inside the accepted range) the verdict warns.
pub const NOMINAL_SPEEDS_KMH: (f64, f64) = (7.0, 9.0);

/// A gyro bias beyond this is more than a healthy box's, rad/s.
pub const LARGE_GYRO_BIAS_RAD_S: f64 = 0.01;

/// Batch evaluator: planned once, then evaluates any number of logs without allocating.
#[derive(Clone, Debug)]
pub struct Evaluator {
    stages: Stages,
    limits: Limits,
    method: Method,
}

impl Evaluator {
    /// Sets up an evaluator for logs of up to `capacity` samples, judging by the paper's method.
    pub fn new(cfg: CriterionConfig, limits: Limits, capacity: usize) -> Self {
        Self { stages: Stages::new(cfg, capacity), limits, method: Method::PaperEsd }
    }

    /// The configuration.
    pub fn config(&self) -> &CriterionConfig {
        self.stages.config()
    }

    /// The longest log, in samples, the evaluator was set up for.
    pub fn capacity(&self) -> usize {
        self.stages.capacity()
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
        self.stages.last_spectrum(i)
    }

    /// Frequency spacing of the spectra, Hz.
    pub fn bin_hz(&self) -> f64 {
        self.stages.bin_hz()
    }

    /// The bias-free pitch rate of the last evaluation (first `n` samples of the log).
    pub fn last_pitch_rate(&self, n: usize) -> &[f64] {
        self.stages.last_pitch_rate(n)
    }

    /// Heap bytes held by the evaluator's buffers and its method's model.
    pub fn heap_bytes(&self) -> usize {
        let model = match &self.method {
            Method::Combined(m) => m.heap_bytes(),
            Method::PaperEsd => 0,
        };
        model + self.stages.heap_bytes()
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
        let measured = self.stages.measure(samples, wheelbase_m, speed_mps)?;
        Ok(self.judge(&measured))
    }

    /// The verdict on a measured crossing by the evaluator's method and limits.
    fn judge(&self, m: &Measurement) -> Evaluation {
        let (mut front, mut rear) = (m.front, m.rear);
        for (axle, limit) in [(&mut front, self.limits.front), (&mut rear, self.limits.rear)] {
            axle.limit = limit;
            axle.pass = axle.k <= limit;
        }
        if let (Method::Combined(model), true) = (&self.method, m.has_az && m.has_wx) {
            let [sf, sr] = model.scores(&features(&front, &rear, &m.floor_band_energies));
            front.score = Some(sf);
            rear.score = Some(sr);
            if let Some([df, dr]) = model.damping_left([sf, sr]) {
                front.damping_left = Some(df);
                rear.damping_left = Some(dr);
            }
            if let Some([side_front, side_rear]) = &model.sides {
                front.left_worn_probability = side_front.left_worn_probability(&front, &rear);
                rear.left_worn_probability = side_rear.left_worn_probability(&rear, &front);
            }
            front.pass = !(sf > 0.0);
            rear.pass = !(sr > 0.0);
        }
        let condition = Condition::of_axles(front.pass, rear.pass);
        let kmh = m.speed_mps * 3.6;
        Evaluation {
            condition,
            front,
            rear,
            speed_mps: m.speed_mps,
            instants: m.instants,
            gyro_bias_rad_s: m.gyro_bias_rad_s,
            noise_rad_s: m.noise_rad_s,
            floor_band_energies: m.floor_band_energies,
            warnings: Warnings {
                speed_outside_nominal: !(NOMINAL_SPEEDS_KMH.0..=NOMINAL_SPEEDS_KMH.1).contains(&kmh),
                large_gyro_bias: m.gyro_bias_rad_s.abs() > LARGE_GYRO_BIAS_RAD_S,
                speed_column_disagrees: m.speed_column_disagrees,
                rear_oscillation_shortened: m.rear_oscillation_shortened,
                second_crossing: m.second_crossing,
                paper_method_without_az: !m.has_az && matches!(self.method, Method::Combined(_)),
                paper_method_without_wx: m.has_az && !m.has_wx && matches!(self.method, Method::Combined(_)),
            },
        }
    }
}

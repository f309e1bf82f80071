//! The check path every front end shares: the compiled-in limits, an evaluator sized for the log, the
//! warnings a verdict carries, and the kind of every refusal. The command line and Python only read files
//! and convert; what a log gets judged as is decided here, once.

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use crate::combined::CombinedModel;
use crate::criterion::{
    AxleResult, Condition, Corners, CriterionConfig, Evaluation, FloorEnergies, Instants, Limits, Refusal,
    MAX_WHEELBASE_M, MIN_WHEELBASE_M,
};
use crate::evaluator::{Evaluator, Method};
use crate::log::{Log, LogError, LogErrorKind, ReadOptions};
use crate::validation::report::refusal_kind;

/// The limit values and the combined method's model compiled in: `fixtures/limits/default.json`.
pub const DEFAULT_LIMITS_JSON: &str = include_str!("../../../fixtures/limits/default.json");

/// How reports name the compiled-in limits.
pub const DEFAULT_LIMITS_SOURCE: &str = "built-in (fixtures/limits/default.json)";

/// The service calibration compiled in: `fixtures/limits/service.json`, from `vdamp sweep --single --partial
/// 0.4 --draws 2 --false-fail-weight 100`. Its combined method also learnt one oil-empty absorber and partial
/// oil loss as worn axles: it finds most single worn absorbers, at a lower specificity than the default.
pub const SERVICE_LIMITS_JSON: &str = include_str!("../../../fixtures/limits/service.json");

/// The prefix of a built-in limits file's name where a limits file is asked for (`builtin:service`).
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The compiled-in limits files by name: `axle_pairs` (the default, the paper's case) and `service`.
pub const BUILTIN_LIMITS: [(&str, &str, &str); 2] = [
    ("axle_pairs", DEFAULT_LIMITS_JSON, DEFAULT_LIMITS_SOURCE),
    ("service", SERVICE_LIMITS_JSON, "built-in service calibration (fixtures/limits/service.json)"),
];

/// The text and source name of the built-in limits file that `name` asks for (`builtin:axle_pairs`,
/// `builtin:service`): `None` for a name without the [`BUILTIN_PREFIX`] (a path), `Some(Err(known names))`
/// for an unknown built-in.
pub fn builtin_limits(name: &str) -> Option<Result<(&'static str, &'static str), String>> {
    let wanted = name.strip_prefix(BUILTIN_PREFIX)?;
    Some(BUILTIN_LIMITS.iter().find(|(n, _, _)| *n == wanted).map(|(_, text, source)| (*text, *source)).ok_or_else(
        || {
            let known: Vec<String> =
                BUILTIN_LIMITS.iter().map(|(n, _, _)| alloc::format!("{BUILTIN_PREFIX}{n}")).collect();
            alloc::format!("unknown built-in limits {name:?} (known: {})", known.join(", "))
        },
    ))
}

/// Samples an evaluator is set up for (60 s at 100 Hz); a longer log gets one of its own size.
pub const EVALUATOR_CAPACITY: usize = 6000;

/// The warning of a log without `az`.
pub const NO_AZ_WARNING: &str = "no az column: axles located from the pitch rate alone (less precise)";

/// Why a log was not judged.
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    /// The reader refused the file, or it gives no wheelbase.
    Log(LogError),
    /// The criterion refused the crossing.
    Refusal(Refusal),
}

impl Rejection {
    /// The short kind reports count: `bad_log` for the reader's refusals, the criterion's
    /// [`refusal_kind`] otherwise.
    pub fn kind(&self) -> &'static str {
        match self {
            Rejection::Log(_) => "bad_log",
            Rejection::Refusal(r) => refusal_kind(r),
        }
    }
}

impl core::fmt::Display for Rejection {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Rejection::Log(e) => e.fmt(f),
            Rejection::Refusal(r) => r.fmt(f),
        }
    }
}

/// A judged log: the evaluation and every warning it carries, the log's own first.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    /// The evaluation.
    pub evaluation: Evaluation,
    /// The warnings, as reports print them.
    pub warnings: Vec<&'static str>,
}

/// A file of `len` bytes is refused before it is read when it is over the reader's limit.
///
/// # Errors
/// [`LogErrorKind::TooLarge`], as the reader gives it for bytes over the limit.
pub fn check_size(len: u64, opts: &ReadOptions) -> Result<(), LogError> {
    if len > opts.max_bytes as u64 {
        let len = usize::try_from(len).unwrap_or(usize::MAX);
        return Err(LogError::new(0, LogErrorKind::TooLarge { len, max: opts.max_bytes }));
    }
    Ok(())
}

/// A wheelbase override must be a passenger car's.
///
/// # Errors
/// The message for a wheelbase outside the criterion's range.
pub fn check_wheelbase_override(wheelbase_m: f64) -> Result<(), String> {
    if (MIN_WHEELBASE_M..=MAX_WHEELBASE_M).contains(&wheelbase_m) {
        Ok(())
    } else {
        Err(alloc::format!("{wheelbase_m}: must be between {MIN_WHEELBASE_M} and {MAX_WHEELBASE_M} m"))
    }
}

/// The check path, set up once (limits, method, settings, wheelbase override) for any number of logs.
#[derive(Clone, Debug)]
pub struct Judge {
    evaluator: Evaluator,
    wheelbase_m: Option<f64>,
}

impl Judge {
    /// Sets up the path; `wheelbase_m` overrides the logs' (see [`check_wheelbase_override`]).
    pub fn new(limits: Limits, method: Method, cfg: CriterionConfig, wheelbase_m: Option<f64>) -> Self {
        let mut evaluator = Evaluator::new(cfg, limits, EVALUATOR_CAPACITY);
        evaluator.set_method(method);
        Self { evaluator, wheelbase_m }
    }

    /// The method the logs are judged with.
    pub fn method(&self) -> &Method {
        self.evaluator.method()
    }

    /// The evaluator: after a judged log, its spectra and pitch rate.
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// Judges one log that was read. A log longer than the evaluator holds gets an evaluator of its size
    /// (set-up allocates; judging does not).
    ///
    /// # Errors
    /// [`Rejection::Log`] without a wheelbase, [`Rejection::Refusal`] when the criterion refuses.
    pub fn judge(&mut self, log: &Log) -> Result<Judged, Rejection> {
        let wheelbase_m = log.wheelbase(self.wheelbase_m).map_err(Rejection::Log)?;
        if log.samples.len() > self.evaluator.capacity() {
            let method = self.evaluator.method().clone();
            self.evaluator = Evaluator::new(*self.evaluator.config(), *self.evaluator.limits(), log.samples.len());
            self.evaluator.set_method(method);
        }
        let evaluation = self
            .evaluator
            .evaluate_with_speed(&log.samples, wheelbase_m, log.speed_mps.as_deref())
            .map_err(Rejection::Refusal)?;
        let warnings = warnings_of(&evaluation, log.present[2]);
        Ok(Judged { evaluation, warnings })
    }
}

/// Every warning of an evaluation, as reports print them: [`NO_AZ_WARNING`] for a log without an `az`
/// column, then the evaluation's own.
pub fn warnings_of(evaluation: &Evaluation, has_az_column: bool) -> Vec<&'static str> {
    let mut warnings = Vec::new();
    if !has_az_column {
        warnings.push(NO_AZ_WARNING);
    }
    warnings.extend(evaluation.warnings.messages());
    warnings
}

/// The messages of `warnings` as owned strings (for front ends that keep them).
pub fn owned(warnings: &[&'static str]) -> Vec<String> {
    warnings.iter().map(ToString::to_string).collect()
}

/// What a report says of one log (the per-file object of `vdamp check --format json`, schema
/// `vdamp-check-2`, and of Python's `CheckResult.to_dict()`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Record {
    /// The log's path as given (`None` for a log judged from memory).
    pub file: Option<String>,
    /// `intact`, `front_degraded`, `rear_degraded`, `both_degraded` or `refused`.
    pub verdict: &'static str,
    /// Why the log was refused.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub reason: Option<String>,
    /// Speed, km/h.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub speed_kmh: Option<f64>,
    /// The evaluation of a judged log.
    #[cfg_attr(feature = "serde", serde(flatten, skip_serializing_if = "Option::is_none"))]
    pub evaluation: Option<RecordEvaluation>,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// The judged part of a [`Record`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RecordEvaluation {
    /// Front axle.
    pub front: AxleResult,
    /// Rear axle.
    pub rear: AxleResult,
    /// Detected instants and ranges.
    pub instants: Instants,
    /// Gyro bias removed, rad/s.
    pub gyro_bias_rad_s: f64,
    /// Pitch-rate noise of the approach, rad/s.
    pub noise_rad_s: f64,
    /// ln of the floor's band energies, per window and band.
    pub floor_band_energies: FloorEnergies,
    /// The four corners' verdicts.
    pub corners: Corners,
}

impl Record {
    /// The record of a judged log.
    pub fn judged(file: Option<String>, evaluation: &Evaluation, warnings: &[&'static str]) -> Self {
        let e = evaluation;
        Self {
            file,
            verdict: e.condition.name(),
            reason: None,
            speed_kmh: Some(e.speed_mps * 3.6),
            evaluation: Some(RecordEvaluation {
                front: e.front,
                rear: e.rear,
                instants: e.instants,
                gyro_bias_rad_s: e.gyro_bias_rad_s,
                noise_rad_s: e.noise_rad_s,
                floor_band_energies: e.floor_band_energies,
                corners: e.corners(),
            }),
            warnings: owned(warnings),
        }
    }

    /// The record of a refused log.
    pub fn refused(file: Option<String>, reason: String) -> Self {
        Self { file, verdict: REFUSED, reason: Some(reason), speed_kmh: None, evaluation: None, warnings: Vec::new() }
    }

    /// Whether the log was refused.
    pub fn is_refused(&self) -> bool {
        self.verdict == REFUSED
    }
}

/// The verdict of a log that was not judged.
pub const REFUSED: &str = "refused";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::read;

    fn log(text: &str) -> Log {
        read(text.as_bytes(), &ReadOptions::default()).expect("a valid log")
    }

    #[test]
    fn an_oversized_file_is_the_readers_too_large_and_a_bad_log() {
        let opts = ReadOptions { max_bytes: 100, ..ReadOptions::default() };
        assert!(check_size(100, &opts).is_ok());
        let e = check_size(101, &opts).expect_err("over the limit");
        assert_eq!(e.kind, LogErrorKind::TooLarge { len: 101, max: 100 });
        assert_eq!(Rejection::Log(e).kind(), "bad_log");
    }

    #[test]
    fn a_log_without_wheelbase_is_a_bad_log_and_a_short_one_the_criterions_refusal() {
        let body = (0..50).fold(String::new(), |mut text, i| {
            let _ = core::fmt::Write::write_fmt(&mut text, format_args!("{:.2},0\n", f64::from(i) * 0.01));
            text
        });
        let no_wheelbase = log(&alloc::format!("t,wy\n{body}"));
        let limits = Limits { front: 1.0, rear: 1.0 };
        let mut judge = Judge::new(limits, Method::PaperEsd, CriterionConfig::default(), None);
        let e = judge.judge(&no_wheelbase).expect_err("no wheelbase");
        assert_eq!(e.kind(), "bad_log");
        let mut judge = Judge::new(limits, Method::PaperEsd, CriterionConfig::default(), Some(2.7));
        let e = judge.judge(&no_wheelbase).expect_err("too short");
        assert_eq!(e.kind(), "too_short");
        assert!(e.to_string().contains("too short"), "{e}");
    }

    #[test]
    fn a_wheelbase_override_must_be_a_cars() {
        assert!(check_wheelbase_override(2.7).is_ok());
        assert_eq!(check_wheelbase_override(5.0).unwrap_err(), "5: must be between 1.5 and 4.5 m");
    }
}

/// The verdict on one car from two or more of its crossings (`vdamp check --same-car`): per axle the mean of
/// the crossings' combined-method scores against the threshold 0, the damping estimate from the sweep's
/// pairs of crossings of one car at that mean ([`CombinedModel::same_car_damping_left`]), and the corners
/// by the mean side evidence.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SameCar {
    /// Crossings combined.
    pub crossings: usize,
    /// `intact`, `front_degraded`, `rear_degraded` or `both_degraded`.
    pub verdict: &'static str,
    /// Front axle.
    pub front: SameCarAxle,
    /// Rear axle.
    pub rear: SameCarAxle,
    /// The corners, as for one crossing ([`Corners::of`]).
    pub corners: Corners,
}

/// One axle of a [`SameCar`] verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SameCarAxle {
    /// The mean of the crossings' scores (the axle fails above 0).
    pub score: f64,
    /// `score <= 0`.
    pub pass: bool,
    /// `[5 %, 50 %, 95 %]` of the damping left, from the sweep's same-car pairs; `None` without the tables.
    pub damping_left: Option<[f64; 3]>,
    /// The mean probability that the left corner is the worn one; `None` without side evidence.
    pub left_worn_probability: Option<f64>,
}

/// The same-car verdict on `evaluations` (two or more crossings of one car, judged by `model`'s combined
/// method). `None` with fewer than two, or when one has no combined score (the paper's method, no `az`).
pub fn same_car(evaluations: &[Evaluation], model: &CombinedModel) -> Option<SameCar> {
    if evaluations.len() < 2 || evaluations.iter().any(|e| e.front.score.is_none() || e.rear.score.is_none()) {
        return None;
    }
    let n = evaluations.len() as f64;
    let mean = |f: &dyn Fn(&Evaluation) -> f64| evaluations.iter().map(f).sum::<f64>() / n;
    let scores = [mean(&|e| e.front.score.unwrap_or(f64::NAN)), mean(&|e| e.rear.score.unwrap_or(f64::NAN))];
    let damping = model.same_car_damping_left(scores);
    let side = |of: &dyn Fn(&Evaluation) -> Option<f64>| {
        let values: Vec<f64> = evaluations.iter().filter_map(of).collect();
        (values.len() == evaluations.len()).then(|| values.iter().sum::<f64>() / n)
    };
    let sides = [side(&|e| e.front.left_worn_probability), side(&|e| e.rear.left_worn_probability)];
    let axle = |i: usize| SameCarAxle {
        score: scores[i],
        pass: !(scores[i] > 0.0),
        damping_left: damping.map(|d| d[i]),
        left_worn_probability: sides[i],
    };
    let (front, rear) = (axle(0), axle(1));
    let as_result = |a: &SameCarAxle| AxleResult {
        pass: a.pass,
        score: Some(a.score),
        left_worn_probability: a.left_worn_probability,
        ..AxleResult::default()
    };
    let verdict = Condition::of_axles(front.pass, rear.pass);
    Some(SameCar {
        crossings: evaluations.len(),
        verdict: verdict.name(),
        front,
        rear,
        corners: Corners::of(&as_result(&front), &as_result(&rear)),
    })
}

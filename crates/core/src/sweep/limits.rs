//! The limit file `vdamp sweep` writes (`limits.json`, the format `vdamp check --limits` reads): the limit
//! values, the combined method's model, how they were chosen and the separation margins, as a
//! serde-serialisable [`LimitsFile`] (with the `serde` feature). Serialised through `serde_json::Value`
//! (sorted keys) and pretty-printed, it is the file's text.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write as _;

use super::{AxleLimit, Boxes, LimitDerivation, SweepSpec};
use crate::combined::{CombinedModel, ShareTable, FEATURE_NAMES};
use crate::evaluator::{Method, MethodName};

/// Four significant digits, as a number (the limit file's precision: robust to last-bit differences of the
/// platform's maths library).
pub fn sig(x: f64) -> f64 {
    round_to(x, 3)
}

/// `x` rounded to `decimals + 1` significant digits (through its decimal text, as the file shows it).
fn round_to(x: f64, decimals: usize) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    alloc::format!("{x:.decimals$e}").parse().unwrap_or(x)
}

/// The combined model with six significant digits (the file's precision).
pub fn round_model(m: &CombinedModel) -> CombinedModel {
    let r = |x: f64| round_to(x, 5);
    let tables = |tables: &Option<[ShareTable; 2]>| {
        tables.as_ref().map(|tables| {
            tables.clone().map(|t| ShareTable {
                edges: t.edges.iter().map(|&x| r(x)).collect(),
                shares: t.shares.iter().map(|s| s.map(r)).collect(),
            })
        })
    };
    CombinedModel {
        mean: m.mean.map(r),
        scale: m.scale.map(r),
        networks: m.networks.iter().map(|n| n.map(r)).collect(),
        thresholds: m.thresholds.map(r),
        damping: tables(&m.damping),
        sides: m.sides.as_ref().map(|sides| sides.clone().map(|s| s.map(r))),
        same_car_damping: tables(&m.same_car_damping),
    }
}

/// How one axle's limit was chosen, as the file shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxleSelection {
    /// The limit ([`sig`]).
    pub limit: f64,
    /// Judged crossings with this axle intact.
    pub intact_crossings: usize,
    /// Judged crossings with this axle oil-empty.
    pub oil_empty_crossings: usize,
    /// Intact axles above the limit.
    pub false_fails: usize,
    /// Oil-empty axles at or below the limit.
    pub false_passes: usize,
    /// Largest value of an intact axle.
    pub intact_max: f64,
    /// Smallest value of an oil-empty axle.
    pub oil_empty_min: f64,
    /// `oil_empty_min / intact_max`.
    pub separation: f64,
    /// See [`AxleLimit::margin`].
    pub margin: f64,
    /// Where the sweep's intact axles' K fall: at 5, 25, 50, 75 and 95 % ([`sig`]); absent from older files.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub intact_percentiles: Option<[f64; 5]>,
    /// The same for the oil-empty axles.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub oil_empty_percentiles: Option<[f64; 5]>,
}

/// How the combined method's threshold of one axle was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitSelection {
    /// Judged crossings with this axle intact.
    pub intact_crossings: usize,
    /// Judged crossings with this axle oil-empty.
    pub oil_empty_crossings: usize,
    /// Intact axles scored above 0.
    pub false_fails: usize,
    /// Oil-empty axles scored at or below 0.
    pub false_passes: usize,
    /// Smallest oil-empty score minus the largest intact one.
    pub score_gap: f64,
    /// Where the intact axles' held-out scores fall: at 5, 25, 50, 75 and 95 % ([`sig`]); absent from older
    /// files.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub intact_percentiles: Option<[f64; 5]>,
    /// The same for the oil-empty axles.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub oil_empty_percentiles: Option<[f64; 5]>,
}

/// The `selection` object of the file.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Selection {
    /// Front axle limit.
    pub front: AxleSelection,
    /// Rear axle limit.
    pub rear: AxleSelection,
    /// Front axle combined threshold (absent from a file of the paper's method alone).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub combined_front: Option<FitSelection>,
    /// Rear axle combined threshold (absent from a file of the paper's method alone).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub combined_rear: Option<FitSelection>,
}

/// The limit file.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LimitsFile {
    /// The default method of the file: `combined`, or `paper_esd` for a file without the combined model.
    pub method: MethodName,
    /// Front limit of K ([`sig`]).
    pub front: f64,
    /// Rear limit of K ([`sig`]).
    pub rear: f64,
    /// What sweep the limits come from and how they were chosen.
    pub derivation: String,
    /// The figures of the choice.
    pub selection: Selection,
    /// The combined model ([`round_model`]); `None` for the paper's method alone.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub combined: Option<CombinedModel>,
}

impl LimitsFile {
    /// The file of a whole sweep: `limits` from [`LimitDerivation::derive`] and, for the combined method,
    /// the model and its thresholds' choice from [`LimitDerivation::fit_combined`] (`None`: a file of the
    /// paper's method alone, `"method": "paper_esd"`); `registry` names the registry the sets come from.
    pub fn new(
        spec: &SweepSpec,
        registry: &str,
        derivation: &LimitDerivation,
        limits: &[AxleLimit; 2],
        combined: Option<&(CombinedModel, [AxleLimit; 2])>,
    ) -> Self {
        let axle = |l: &AxleLimit| AxleSelection {
            limit: sig(l.limit),
            intact_crossings: l.intact,
            oil_empty_crossings: l.degraded,
            false_fails: l.false_fails,
            false_passes: l.false_passes,
            intact_max: sig(l.intact_max),
            oil_empty_min: sig(l.degraded_min),
            separation: sig(l.separation),
            margin: sig(l.margin),
            intact_percentiles: Some(l.intact_percentiles.map(sig)),
            oil_empty_percentiles: Some(l.degraded_percentiles.map(sig)),
        };
        let fitted = |l: &AxleLimit| FitSelection {
            intact_crossings: l.intact,
            oil_empty_crossings: l.degraded,
            false_fails: l.false_fails,
            false_passes: l.false_passes,
            score_gap: sig(l.separation),
            intact_percentiles: Some(l.intact_percentiles.map(sig)),
            oil_empty_percentiles: Some(l.degraded_percentiles.map(sig)),
        };
        let mut derivation_text = alloc::format!(
            "vdamp sweep: top {} parameter sets of {registry} x levels {} x cases {} at {:?} km/h, {:?} deg, friction x {:?}, {}, {}: \
             {} crossings judged, {} refused; each axle's limit misjudges the fewest labelled crossings (intact or \
             both absorbers oil-empty; ties: fewer intact axles failed) and sits at the geometric midpoint of its gap",
            spec.sets.len(),
            spec.levels.iter().map(|l| l.name()).collect::<Vec<_>>().join("/"),
            spec.cases.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("/"),
            spec.speeds_kmh,
            spec.angles_deg,
            spec.friction_factors,
            match spec.boxes {
                _ if spec.boxes.is_ideal() => "ideal box".into(),
                Boxes::One(_) => "one noisy box".into(),
                Boxes::Envelope { seed } => alloc::format!("each crossing's own box from the envelope (seed {seed})"),
            },
            match spec.envelope_seed {
                Some(seed) => alloc::format!(
                    "stations' conditions from the envelope (seed {seed}, {} draws per set, angle and level)",
                    spec.draws
                ),
                None => "nominal conditions".into(),
            },
            derivation.judged(),
            derivation.refused(),
        );
        match combined {
            Some((model, _)) => {
                // Writing to a String cannot fail.
                let _ = write!(
                    derivation_text,
                    "; the combined method is {} neural networks of the four cases (intact, {:?}) on the crossing's \
                 standardised features {:?} ({} rectified units, softmax; Adam, {} epochs, batches of {}, step {}, \
                 weight decay {}), each trained without one fold of the parameter sets; each axle's threshold on its \
                 mean log-odds of being worn placed the same way on the held-out log-odds (each crossing's by the \
                 networks that did not see its set), but with a false fail counting {} false passes",
                    model.networks.len(),
                    crate::combined::WORN_CASES,
                    FEATURE_NAMES,
                    crate::combined::network::HIDDEN,
                    super::TRAINING.epochs,
                    super::TRAINING.batch,
                    super::TRAINING.learning_rate,
                    super::TRAINING.weight_decay,
                    spec.false_fail_weight,
                );
            }
            None => derivation_text.push_str("; the paper's method alone (no combined model fitted)"),
        }
        LimitsFile {
            method: if combined.is_some() { MethodName::Combined } else { MethodName::PaperEsd },
            front: sig(limits[0].limit),
            rear: sig(limits[1].limit),
            derivation: derivation_text,
            selection: Selection {
                front: axle(&limits[0]),
                rear: axle(&limits[1]),
                combined_front: combined.map(|(_, fit)| fitted(&fit[0])),
                combined_rear: combined.map(|(_, fit)| fitted(&fit[1])),
            },
            combined: combined.map(|(model, _)| round_model(model)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[cfg(feature = "serde")]
    #[test]
    fn a_limits_text_is_refused_with_file_line_and_column_or_the_rule_it_breaks() {
        use super::{parse_limits, LimitsError, LimitsTextError};
        let e = parse_limits("{\n  \"method\": \"paper_esd\",\n  \"front\": x\n}", "mine.json").unwrap_err();
        assert!(matches!(e, LimitsTextError::Json { line: 3, .. }), "{e:?}");
        assert!(e.to_string().starts_with("mine.json:3:"), "{e}");
        let e = parse_limits(r#"{"method": "paper_esd", "front": -1, "rear": 2}"#, "mine.json").unwrap_err();
        assert_eq!(
            e,
            LimitsTextError::Rules {
                file: "mine.json".into(),
                error: LimitsError::BadLimit { axle: "front", value: -1.0 }
            }
        );
        let ok = parse_limits(r#"{"method": "paper_esd", "front": 3, "rear": 2}"#, "mine.json").expect("valid");
        assert_eq!((ok.front, ok.rear), (3.0, 2.0));
    }

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(123_456.0), 123_500.0);
        assert_eq!(sig(0.000_123_44), 0.000_123_4);
        assert!(sig(f64::NAN).is_nan());
        assert_eq!(sig(0.0), 0.0);
    }
}

/// Why a limit file cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitsError {
    /// The file's (or the requested) method is not one vdamp has.
    #[error("unknown method {0:?} (known: paper_esd, combined)")]
    UnknownMethod(String),
    /// The file's own method is `combined` but it holds no model.
    #[error("method combined needs a `combined` model")]
    MissingModel,
    /// The combined method was asked for a file without a model.
    #[error("the combined method needs a `combined` model (vdamp sweep writes one unless --method paper_esd)")]
    CombinedUnavailable,
    /// A K limit that is not a finite positive number.
    #[error("`{axle}` must be a finite number > 0, not {value}")]
    BadLimit {
        /// `front` or `rear`.
        axle: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Where the sweep's intact and oil-empty axles fell, as a limit file's `selection` gives it: per axle the K
/// values (`front`, `rear`) and the combined method's held-out scores (`combined_front`, `combined_rear`),
/// each at 5, 25, 50, 75 and 95 %. Every part is optional: older files and hand-written ones have none.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
pub struct FleetPercentiles {
    /// The front axle's K.
    #[cfg_attr(feature = "serde", serde(default))]
    pub front: Option<GroupPercentiles>,
    /// The rear axle's K.
    #[cfg_attr(feature = "serde", serde(default))]
    pub rear: Option<GroupPercentiles>,
    /// The front axle's combined score.
    #[cfg_attr(feature = "serde", serde(default))]
    pub combined_front: Option<GroupPercentiles>,
    /// The rear axle's combined score.
    #[cfg_attr(feature = "serde", serde(default))]
    pub combined_rear: Option<GroupPercentiles>,
}

/// One axle's values of the intact and of the oil-empty crossings at 5, 25, 50, 75 and 95 %.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
pub struct GroupPercentiles {
    /// The intact axles'.
    #[cfg_attr(feature = "serde", serde(default))]
    pub intact_percentiles: Option<[f64; 5]>,
    /// The oil-empty axles'.
    #[cfg_attr(feature = "serde", serde(default))]
    pub oil_empty_percentiles: Option<[f64; 5]>,
}

/// A limit file as `vdamp check` and the Python module read it: what [`LimitsFile`] writes, with everything
/// but `method`, `front` and `rear` optional, so that a hand-written file of the paper's method is enough.
/// The front-ends parse the JSON (and name file, line and column); [`LimitsInput::checked`] applies the rules.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(deny_unknown_fields))]
pub struct LimitsInput {
    /// The file's default method: `paper_esd` or `combined`.
    pub method: String,
    /// Front-axle limit of K.
    pub front: f64,
    /// Rear-axle limit of K.
    pub rear: f64,
    /// How the limits were derived.
    #[cfg_attr(feature = "serde", serde(default))]
    pub derivation: String,
    /// Of the derivation's figures, where the sweep's intact and oil-empty axles fall (for reports); the rest
    /// is not read.
    #[cfg(feature = "serde")]
    #[serde(default)]
    pub selection: Option<FleetPercentiles>,
    /// The combined method's model (required for `"method": "combined"`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub combined: Option<CombinedModel>,
}

impl LimitsInput {
    /// The file, once it passes the rules: a known method, its model where the method is `combined`, finite
    /// positive limits.
    ///
    /// # Errors
    /// The first rule the file breaks.
    pub fn checked(self) -> Result<Self, LimitsError> {
        if self.default_method()? == MethodName::Combined && self.combined.is_none() {
            return Err(LimitsError::MissingModel);
        }
        for (axle, value) in [("front", self.front), ("rear", self.rear)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LimitsError::BadLimit { axle, value });
            }
        }
        Ok(self)
    }

    /// Where the sweep's intact and oil-empty axles fell, front and rear, in the value `method` decides by:
    /// the combined score, or K. `None` for an axle the file has no figures for.
    #[cfg(feature = "serde")]
    pub fn fleet_percentiles(&self, method: MethodName) -> [Option<GroupPercentiles>; 2] {
        let Some(s) = &self.selection else { return [None, None] };
        match method {
            MethodName::Combined => [s.combined_front, s.combined_rear],
            MethodName::PaperEsd => [s.front, s.rear],
        }
    }

    /// The K limits.
    pub fn limits(&self) -> crate::criterion::Limits {
        crate::criterion::Limits { front: self.front, rear: self.rear }
    }

    /// The file's own method.
    ///
    /// # Errors
    /// [`LimitsError::UnknownMethod`] for a name vdamp does not have.
    pub fn default_method(&self) -> Result<MethodName, LimitsError> {
        self.method.parse().map_err(|_| LimitsError::UnknownMethod(self.method.clone()))
    }

    /// The method to judge with: `choice` or, for `None`, the file's own.
    ///
    /// # Errors
    /// [`LimitsError::UnknownMethod`] for a file's method vdamp does not have,
    /// [`LimitsError::CombinedUnavailable`] for `combined` with a file that has no model.
    pub fn method(&self, choice: Option<MethodName>) -> Result<Method, LimitsError> {
        match choice.map_or_else(|| self.default_method(), Ok)? {
            MethodName::PaperEsd => Ok(Method::PaperEsd),
            MethodName::Combined => self.combined.clone().map(Method::Combined).ok_or(LimitsError::CombinedUnavailable),
        }
    }
}

/// Why a limit file's text cannot be used, naming where it comes from.
#[cfg(feature = "serde")]
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitsTextError {
    /// Not a limit file's JSON.
    #[error("{file}:{line}:{column}: invalid limits file: {message}")]
    Json {
        /// Where the text comes from.
        file: String,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// JSON of a limit file that breaks one of its rules ([`LimitsInput::checked`]).
    #[error("{file}: {error}")]
    Rules {
        /// Where the text comes from.
        file: String,
        /// The rule broken.
        error: LimitsError,
    },
}

/// Parses and checks a limit file's text; errors name `file` (and line and column for bad JSON).
///
/// # Errors
/// [`LimitsTextError`].
#[cfg(feature = "serde")]
pub fn parse_limits(text: &str, file: &str) -> Result<LimitsInput, LimitsTextError> {
    let input: LimitsInput = serde_json::from_str(text).map_err(|e| LimitsTextError::Json {
        file: file.into(),
        line: e.line(),
        column: e.column(),
        message: alloc::string::ToString::to_string(&e),
    })?;
    input.checked().map_err(|error| LimitsTextError::Rules { file: file.into(), error })
}

#[cfg(feature = "serde")]
impl LimitsFile {
    /// The file's text as `vdamp sweep` writes it: pretty JSON with its keys in sorted order, a final newline.
    ///
    /// # Errors
    /// serde_json's, should the file not serialise.
    pub fn to_json(&self) -> serde_json::Result<String> {
        // Through a `Value`, whose maps sort their keys, so that the file reads the same whatever the field
        // order of the structs.
        let mut text = serde_json::to_string_pretty(&serde_json::to_value(self)?)?;
        text.push('\n');
        Ok(text)
    }
}

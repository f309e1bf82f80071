//! The labels file of a validation set and the report of `vdamp validate` (schema `vdamp-validate-1`,
//! documented in the CLI's `validate` module), pure: the caller reads the files and judges the logs, this
//! module parses the labels text, counts the outcomes ([`Tally`]) and builds the serde-serialisable
//! [`Report`] and the text report.

use alloc::collections::BTreeMap;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::fmt::Write as _;

use super::{
    axle_truths, condition_from_name, AxleTruth, Confusion, CornerConfusion, Rate, CONDITIONS, CORNER_CONDITIONS,
};
use crate::criterion::{Condition, CornerState, Refusal};

/// One row of a labels file.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelRow {
    /// The `file` cell as written.
    pub file: String,
    /// The `condition` cell: a [`Condition::name`], a single corner's ([`CORNER_CONDITIONS`]) or any name
    /// when the damper columns give the truth.
    pub condition: String,
    /// The axles' truth `[front, rear]`: from the `damper_fl` … `damper_rr` columns where the file has them
    /// ([`axle_truths`]), else from the condition's name.
    pub truth: [AxleTruth; 2],
    /// Each corner's share of an intact absorber's damping `[fl, fr, rl, rr]`: the damper columns, or what
    /// the condition's name says (0 oil-empty, 1 intact).
    pub shares: [f64; 4],
    /// Line number in the labels file (1-based).
    pub row: usize,
    /// Column of `file` (1-based), for messages.
    pub file_column: usize,
}

impl LabelRow {
    /// The row `row` of log `file` whose truth is condition `truth` (its `file` in column 1).
    pub fn of_condition(file: &str, truth: Condition, row: usize) -> Self {
        let truth_of_axles = super::condition_truths(truth);
        let shares = shares_of_name(truth.name()).unwrap_or([1.0; 4]);
        Self {
            file: file.to_string(),
            condition: truth.name().to_string(),
            truth: truth_of_axles,
            shares,
            row,
            file_column: 1,
        }
    }
}

/// A labels file that does not parse: where and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelsError {
    /// Line (1-based).
    pub row: usize,
    /// Cell (1-based).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl core::fmt::Display for LabelsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}:{}: {}", self.row, self.column, self.message)
    }
}

/// The non-empty lines of a labels file's text with their 1-based numbers, trimmed, after a byte-order mark.
fn label_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty())
}

/// The damper columns of a labels file, per corner `[FL, FR, RL, RR]`.
pub const DAMPER_COLUMNS: [&str; 4] = ["damper_fl", "damper_fr", "damper_rl", "damper_rr"];

/// The damper shares `[FL, FR, RL, RR]` a condition's name stands for (1 intact, 0 oil-empty), for labels
/// files without damper columns.
fn shares_of_name(name: &str) -> Option<[f64; 4]> {
    if let Some(c) = condition_from_name(name) {
        let worn = super::degraded_axles(c);
        return Some(core::array::from_fn(|i| if worn[i / 2] { 0.0 } else { 1.0 }));
    }
    let corner = CORNER_CONDITIONS.iter().position(|n| *n == name)?;
    Some(core::array::from_fn(|i| if i == corner { 0.0 } else { 1.0 }))
}

/// Parses a labels file's text: CSV without quoting, a header naming at least `file` and `condition`
/// (other columns ignored), one row per log, no file twice. Where the header has the four damper columns
/// ([`DAMPER_COLUMNS`]: each corner's share of an intact absorber's damping, 0–1), they give the truth;
/// else the condition must be one of [`CONDITIONS`] or [`CORNER_CONDITIONS`].
///
/// # Errors
/// [`LabelsError`] naming the row and column at fault.
pub fn parse_labels(text: &str) -> Result<Vec<LabelRow>, LabelsError> {
    let bad = |row: usize, column: usize, message: String| LabelsError { row, column, message };
    let mut lines = label_lines(text);
    let Some((header_row, header)) = lines.next() else {
        return Err(bad(1, 1, "empty labels file: needs a header with `file` and `condition`".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            bad(header_row, 1, format!("the header has no `{name}` column (it needs `file` and `condition`)"))
        })
    };
    let (file_col, condition_col) = (column("file")?, column("condition")?);
    let damper_cols: Option<Vec<usize>> =
        DAMPER_COLUMNS.iter().map(|name| names.iter().position(|n| n == name)).collect();
    let mut rows: Vec<LabelRow> = Vec::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for (row, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            let column = cells.len().min(names.len()) + 1;
            return Err(bad(row, column, format!("{} cells, the header has {}", cells.len(), names.len())));
        }
        let file = cells[file_col];
        if file.is_empty() {
            return Err(bad(row, file_col + 1, "empty `file` cell".into()));
        }
        if let Some(first) = seen.insert(file.to_string(), row) {
            return Err(bad(row, file_col + 1, format!("{file} is listed twice (first in row {first})")));
        }
        let name = cells[condition_col];
        let shares = match &damper_cols {
            Some(cols) => {
                let mut shares = [0.0; 4];
                for (share, &col) in shares.iter_mut().zip(cols) {
                    *share = cells[col].parse::<f64>().ok().filter(|v| (0.0..=1.5).contains(v)).ok_or_else(|| {
                        bad(
                            row,
                            col + 1,
                            format!(
                                "`{}` is {:?}, not a damper share (0 oil-empty … 1 intact)",
                                names[col], cells[col]
                            ),
                        )
                    })?;
                }
                shares
            }
            None => shares_of_name(name).ok_or_else(|| {
                bad(
                    row,
                    condition_col + 1,
                    format!(
                        "unknown condition {name:?} (known: intact, front_degraded, rear_degraded, both_degraded, \
                         fl_degraded, fr_degraded, rl_degraded, rr_degraded; other names need the damper_fl … \
                         damper_rr columns)"
                    ),
                )
            })?,
        };
        let truth = axle_truths(shares);
        rows.push(LabelRow {
            file: file.to_string(),
            condition: name.to_string(),
            truth,
            shares,
            row,
            file_column: file_col + 1,
        });
    }
    if rows.is_empty() {
        return Err(bad(header_row + 1, 1, "no logs listed".into()));
    }
    Ok(rows)
}

/// The cells of column `name` of a labels file's text, one per row of [`parse_labels`] (which the text must
/// pass), e.g. for [`Breakdown::new`].
///
/// # Errors
/// [`LabelsError`] at the header when it has no such column.
pub fn label_column(text: &str, name: &str) -> Result<Vec<String>, LabelsError> {
    let mut lines = label_lines(text);
    let (header_row, header) = lines.next().unwrap_or((1, ""));
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let at = names.iter().position(|n| *n == name).ok_or_else(|| LabelsError {
        row: header_row,
        column: 1,
        message: format!("the header has no `{name}` column (it has: {})", names.join(", ")),
    })?;
    Ok(lines.map(|(_, line)| line.split(',').nth(at).unwrap_or("").trim().to_string()).collect())
}

/// The judged logs of a run grouped by one labels column: where the misjudged ones gather.
#[derive(Clone, Debug, PartialEq)]
pub struct Breakdown {
    /// The column.
    pub column: String,
    /// The groups, by value: bins of a column of numbers (each with its range), or one per name.
    pub groups: Vec<Group>,
}

/// One group of a [`Breakdown`].
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// `low–high` of a bin (as the cells read), or the name.
    pub label: String,
    /// Smallest and largest value of a bin.
    pub range: Option<[f64; 2]>,
    /// Truth × verdict of its judged logs.
    pub confusion: Confusion,
}

impl Breakdown {
    /// Groups the judged logs of `tally` by `cells` (the column `column` of the labels, in labels order,
    /// as [`label_column`] gives them): into `bins` bins of equal counts (the last ones one log more where
    /// they do not divide; ties may straddle two bins) if every judged log's cell is a finite number, else
    /// one group per distinct cell. Refused logs are left out, as from the rates.
    pub fn new(tally: &Tally, cells: &[String], column: &str, bins: usize) -> Self {
        let judged: Vec<(&LogOutcome, &str)> =
            tally.logs.iter().zip(cells).filter(|(l, _)| l.kind.is_none()).map(|(l, c)| (l, c.as_str())).collect();
        let count = |members: &mut dyn Iterator<Item = &LogOutcome>| {
            let mut c = Confusion::default();
            for log in members {
                c.add(log.axle_truth, condition_from_name(log.verdict));
            }
            c
        };
        let values: Option<Vec<f64>> =
            judged.iter().map(|(_, c)| c.parse::<f64>().ok().filter(|v| v.is_finite())).collect();
        let groups = match values {
            Some(values) if !values.is_empty() => {
                let mut order: Vec<usize> = (0..judged.len()).collect();
                order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
                let bins = bins.clamp(1, order.len());
                (0..bins)
                    .map(|b| {
                        let part = &order[b * order.len() / bins..(b + 1) * order.len() / bins];
                        let (first, last) = (part[0], part[part.len() - 1]);
                        Group {
                            label: format!("{}–{}", judged[first].1, judged[last].1),
                            range: Some([values[first], values[last]]),
                            confusion: count(&mut part.iter().map(|&i| judged[i].0)),
                        }
                    })
                    .collect()
            }
            _ => {
                let mut names: BTreeMap<&str, Vec<&LogOutcome>> = BTreeMap::new();
                for &(log, cell) in &judged {
                    names.entry(cell).or_default().push(log);
                }
                names
                    .into_iter()
                    .map(|(name, members)| Group {
                        label: name.to_string(),
                        range: None,
                        confusion: count(&mut members.into_iter()),
                    })
                    .collect()
            }
        };
        Breakdown { column: column.to_string(), groups }
    }

    /// Whether the column's cells are numbers, grouped into bins of equal counts (else one group per name).
    pub fn numeric(&self) -> bool {
        self.groups.first().is_some_and(|g| g.range.is_some())
    }
}

/// A group of the breakdown in the report.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct GroupReport {
    /// `low–high` of a bin, or the name.
    pub label: String,
    /// `[low, high]` of a bin, null for a name.
    pub range: Option<[f64; 2]>,
    /// Judged logs in the group.
    pub judged: usize,
    /// `front` and `rear` rates of the group.
    pub axles: BTreeMap<&'static str, AxleReport>,
    /// Its logs judged exactly.
    pub accuracy: RateReport,
}

/// The breakdown in the report (`by`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BreakdownReport {
    /// The labels column.
    pub column: String,
    /// Bins of equal counts (`true`) or one group per name.
    pub numeric: bool,
    /// The groups.
    pub groups: Vec<GroupReport>,
}

impl From<&Breakdown> for BreakdownReport {
    fn from(b: &Breakdown) -> Self {
        let groups = b
            .groups
            .iter()
            .map(|g| GroupReport {
                label: g.label.clone(),
                range: g.range,
                judged: g.confusion.judged(),
                axles: axle_reports(&g.confusion),
                accuracy: g.confusion.accuracy().into(),
            })
            .collect();
        Self { column: b.column.clone(), numeric: b.numeric(), groups }
    }
}

/// The `front` and `rear` rates of `c`.
fn axle_reports(c: &Confusion) -> BTreeMap<&'static str, AxleReport> {
    ["front", "rear"]
        .into_iter()
        .enumerate()
        .map(|(i, name)| {
            let a = c.axle(i);
            (name, AxleReport { specificity: a.specificity.into(), sensitivity: a.sensitivity.into() })
        })
        .collect()
}

/// The breakdown's text: a row per group, its judged logs, the axles' rates and its misjudged logs.
pub fn breakdown_text(b: &Breakdown) -> String {
    let mut s = String::new();
    let kind = if b.numeric() { "bins of equal counts" } else { "one group per value" };
    let _ = writeln!(s, "\nby {} ({kind}, judged logs):", b.column);
    let width = b.groups.iter().map(|g| g.label.chars().count()).max().unwrap_or(0).max(b.column.len()).max(5);
    let _ = writeln!(
        s,
        "  {:<width$}{:>7}  {:<20}{:<20}{:<20}{:<20}{:>10}",
        b.column, "judged", "front spec.", "front sens.", "rear spec.", "rear sens.", "misjudged"
    );
    let cell = |r: Rate| share(r).unwrap_or_else(|| "n/a".into());
    for g in &b.groups {
        let c = &g.confusion;
        let (f, r) = (c.axle(0), c.axle(1));
        let misjudged = c.judged() - c.accuracy().hits;
        let _ = writeln!(
            s,
            "  {:<width$}{:>7}  {:<20}{:<20}{:<20}{:<20}{:>10}",
            g.label,
            c.judged(),
            cell(f.specificity),
            cell(f.sensitivity),
            cell(r.specificity),
            cell(r.sensitivity),
            misjudged
        );
    }
    s
}

/// The short kind of a refusal, as reports count them (`truncated`, `only_one_axle`, ...).
pub fn refusal_kind(r: &Refusal) -> &'static str {
    match r {
        Refusal::TooShort { .. } => "too_short",
        Refusal::TooLong { .. } => "too_long",
        Refusal::BadWheelbase { .. } => "bad_wheelbase",
        Refusal::NoisyApproach { .. } => "noisy_approach",
        Refusal::NoCrossing => "no_crossing",
        Refusal::WrongDirection => "wrong_direction",
        Refusal::OnlyOneAxle => "only_one_axle",
        Refusal::SpeedOutOfRange { speed_kmh, min_kmh, .. } if speed_kmh < min_kmh => "too_slow",
        Refusal::SpeedOutOfRange { .. } => "too_fast",
        Refusal::Truncated { .. } => "truncated",
        Refusal::AccelerometerAtRest { .. } => "accelerometer_at_rest",
        Refusal::BadSample { .. } => "bad_sample",
        Refusal::Spike { .. } => "spike",
        Refusal::Clipped { .. } => "clipped",
        Refusal::CrossingInRollAxis => "crossing_in_roll_axis",
    }
}

/// The outcome of one log of the set, for finding what the misjudged ones have in common.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LogOutcome {
    /// The `file` cell.
    pub file: String,
    /// Its row in the labels file.
    pub row: usize,
    /// The true condition, as the labels name it.
    pub truth: String,
    /// The axles' truth.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub axle_truth: [AxleTruth; 2],
    /// The verdict, or `refused`.
    pub verdict: &'static str,
    /// Criterion values `[front, rear]` of a judged log.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub k: Option<[f64; 2]>,
    /// Detected speed of a judged log, km/h.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub speed_kmh: Option<f64>,
    /// Short kind of a refusal ([`refusal_kind`], or `unreadable` / `bad_log`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub kind: Option<&'static str>,
    /// The refusal's message.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub reason: Option<String>,
}

/// A judged log: its verdict, `[front, rear]` criterion values, detected speed, km/h, and the corners' states
/// `[fl, fr, rl, rr]`.
pub type JudgedLog = (Condition, [f64; 2], f64, [CornerState; 4]);

/// A refused log: the refusal's kind and message.
pub type RefusedLog = (&'static str, Option<String>);

/// Everything a validation run found.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Truth × verdict.
    pub confusion: Confusion,
    /// Every log, in labels order.
    pub logs: Vec<LogOutcome>,
    /// Corner truth × what vdamp said of the corner.
    pub corners: CornerConfusion,
}

impl Tally {
    /// Counts one log of the set: judged (`(verdict, [front K, rear K], speed km/h, corner states)`) or
    /// refused (`(kind, reason)`).
    pub fn add(&mut self, label: &LabelRow, outcome: Result<JudgedLog, RefusedLog>) {
        let verdict = outcome.as_ref().ok().map(|o| o.0);
        self.confusion.add(label.truth, verdict);
        self.corners.add(label.shares, outcome.as_ref().ok().map(|o| o.3));
        let (k, speed_kmh, kind, reason) = match outcome {
            Ok((_, k, speed, _)) => (Some(k), Some(speed), None, None),
            Err((kind, reason)) => (None, None, Some(kind), reason),
        };
        self.logs.push(LogOutcome {
            file: label.file.clone(),
            row: label.row,
            truth: label.condition.clone(),
            axle_truth: label.truth,
            verdict: verdict.map_or("refused", Condition::name),
            k,
            speed_kmh,
            kind,
            reason,
        });
    }

    /// The refused logs, in labels order.
    pub fn refused(&self) -> impl Iterator<Item = &LogOutcome> {
        self.logs.iter().filter(|l| l.kind.is_some())
    }

    /// Refusals per true condition as the labels name it: every one of [`CONDITIONS`], then the single
    /// corners ([`CORNER_CONDITIONS`]) and other names that the set has, as they first appear: a refusal that falls on worn cars more often than on
    /// intact ones is systematic (a worn car then never gets a verdict), so each condition's share is compared
    /// with the intact cars'.
    pub fn refusals_by_condition(&self) -> Vec<ConditionRefusals> {
        let row_of = |truth: String| ConditionRefusals {
            truth,
            logs: 0,
            refused: 0,
            share: None,
            times_intact: None,
            by_reason: BTreeMap::new(),
        };
        let mut rows: Vec<ConditionRefusals> = CONDITIONS.iter().map(|c| row_of(c.name().to_string())).collect();
        let present = |name: &str| self.logs.iter().any(|l| l.truth == name);
        rows.extend(CORNER_CONDITIONS.iter().filter(|n| present(n)).map(|n| row_of((*n).to_string())));
        for log in &self.logs {
            if !rows.iter().any(|r| r.truth == log.truth) {
                rows.push(row_of(log.truth.clone()));
            }
        }
        for log in &self.logs {
            let Some(row) = rows.iter_mut().find(|r| r.truth == log.truth) else { continue };
            row.logs += 1;
            if let Some(kind) = log.kind {
                row.refused += 1;
                *row.by_reason.entry(kind).or_insert(0) += 1;
            }
        }
        for row in &mut rows {
            row.share = (row.logs > 0).then(|| row.refused as f64 / row.logs as f64);
        }
        let intact = rows[0].share;
        for row in &mut rows {
            row.times_intact = match (row.share, intact) {
                (Some(share), Some(intact)) if intact > 0.0 => Some(share / intact),
                _ => None,
            };
        }
        rows
    }

    /// Refusals counted by kind.
    pub fn by_reason(&self) -> BTreeMap<&'static str, usize> {
        let mut map = BTreeMap::new();
        for kind in self.refused().filter_map(|l| l.kind) {
            *map.entry(kind).or_insert(0) += 1;
        }
        map
    }
}

/// A rate in the report: `rate` is `hits / total` and `interval_95` its exact 95 % interval
/// ([`Rate::interval`]), `None` (null) when nothing was counted.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RateReport {
    /// Hits.
    pub hits: usize,
    /// Counted.
    pub total: usize,
    /// `hits / total`.
    pub rate: Option<f64>,
    /// The true share's exact (Clopper–Pearson) 95 % interval, `[low, high]`.
    pub interval_95: Option<[f64; 2]>,
}

/// The confidence of the reports' intervals.
pub const CONFIDENCE: f64 = 0.95;

impl From<Rate> for RateReport {
    fn from(r: Rate) -> Self {
        Self {
            hits: r.hits,
            total: r.total,
            rate: r.fraction(),
            interval_95: r.interval(CONFIDENCE).map(<[f64; 2]>::from),
        }
    }
}

/// One axle's rates in the report.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AxleReport {
    /// Truly intact axles of judged logs that pass.
    pub specificity: RateReport,
    /// Truly degraded axles of judged logs that fail.
    pub sensitivity: RateReport,
}

/// A row of the confusion matrix, its verdicts in [`VERDICTS`] order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Counts {
    /// Judged intact.
    pub intact: usize,
    /// Judged front degraded.
    pub front_degraded: usize,
    /// Judged rear degraded.
    pub rear_degraded: usize,
    /// Judged both degraded.
    pub both_degraded: usize,
    /// Refused.
    pub refused: usize,
}

/// One true condition's row of the confusion matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ConfusionRow {
    /// The true condition.
    pub truth: &'static str,
    /// Its logs by verdict.
    pub counts: Counts,
    /// Its logs.
    pub total: usize,
}

/// One true condition's refusals ([`Tally::refusals_by_condition`]).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ConditionRefusals {
    /// The true condition.
    pub truth: String,
    /// Its logs.
    pub logs: usize,
    /// Those refused.
    pub refused: usize,
    /// `refused / logs` (null without logs).
    pub share: Option<f64>,
    /// `share` over the intact cars' share (null when no intact car was refused).
    pub times_intact: Option<f64>,
    /// Its refusals by kind.
    pub by_reason: BTreeMap<&'static str, usize>,
}

/// The marginal axles of the report: neither rate counts them.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MarginalReport {
    /// Logs with a marginal axle.
    pub logs: usize,
    /// `front` and `rear`: marginal axles of judged logs that fail.
    pub failed: BTreeMap<&'static str, RateReport>,
}

/// The refusals of the report.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Refusals<'a> {
    /// Refused logs by kind.
    pub by_reason: BTreeMap<&'static str, usize>,
    /// Refusals per true condition.
    pub by_condition: Vec<ConditionRefusals>,
    /// The refused logs.
    pub logs: Vec<&'a LogOutcome>,
}

/// One corner's rates where it alone is worn (a corner at most [`super::WORN_SHARE`] of its damping, its
/// partner at least [`super::INTACT_SHARE`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CornerReport {
    /// Its axle fails, of the judged logs.
    pub axle_fails: RateReport,
    /// The corner is named (it fails, its partner is the partner), of the judged logs.
    pub named: RateReport,
    /// The corner is named, of the judged logs whose axle fails.
    pub named_of_failed: RateReport,
}

/// The report of `vdamp validate --format json`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Report<'a> {
    /// `vdamp-validate-1`.
    pub schema: &'static str,
    /// The criterion method.
    pub method: &'static str,
    /// Where the limits come from.
    pub limits_source: &'a str,
    /// The labels file.
    pub labels: String,
    /// Logs listed.
    pub logs: usize,
    /// Logs judged.
    pub judged: usize,
    /// Logs refused.
    pub refused: usize,
    /// Truth × verdict, one row per condition of [`CONDITIONS`].
    pub confusion: Vec<ConfusionRow>,
    /// `front` and `rear` rates.
    pub axles: BTreeMap<&'static str, AxleReport>,
    /// Judged logs whose verdict is exactly the truth (of those without a marginal axle).
    pub accuracy: RateReport,
    /// Logs with a marginal axle ([`AxleTruth::Marginal`]), and per axle its marginal axles that failed.
    pub marginal: MarginalReport,
    /// Per corner (`fl`, `fr`, `rl`, `rr`), the logs where it alone is worn: its axle fails, it is named,
    /// it is named of those whose axle fails ([`CornerConfusion::alone_worn`]).
    pub corners: BTreeMap<&'static str, CornerReport>,
    /// The refusals.
    pub refusals: Refusals<'a>,
    /// Every log in labels order.
    pub results: &'a [LogOutcome],
    /// The judged logs grouped by a labels column, when asked for ([`Report::with_breakdown`]).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub by: Option<BreakdownReport>,
}

/// Column names of the confusion matrix: the four verdicts and `refused`.
pub const VERDICTS: [&str; 5] = ["intact", "front_degraded", "rear_degraded", "both_degraded", "refused"];

impl<'a> Report<'a> {
    /// The report of a run judged with `method`, limits from `limits_source`, labels from `labels`.
    pub fn new(tally: &'a Tally, method: &'static str, limits_source: &'a str, labels: &str) -> Self {
        let c = &tally.confusion;
        let confusion = CONDITIONS
            .iter()
            .zip(&c.counts)
            .map(|(truth, row)| ConfusionRow {
                truth: truth.name(),
                counts: Counts {
                    intact: row[0],
                    front_degraded: row[1],
                    rear_degraded: row[2],
                    both_degraded: row[3],
                    refused: row[Confusion::REFUSED],
                },
                total: row.iter().sum(),
            })
            .collect();
        let axles = axle_reports(c);
        Report {
            schema: "vdamp-validate-1",
            method,
            limits_source,
            labels: labels.to_string(),
            logs: c.total(),
            judged: c.judged(),
            refused: c.refused(),
            confusion,
            axles,
            accuracy: c.accuracy().into(),
            marginal: MarginalReport {
                logs: c.marginal,
                failed: [("front", c.marginal_failed(0).into()), ("rear", c.marginal_failed(1).into())].into(),
            },
            corners: crate::criterion::Corners::NAMES
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let [fails, named, named_of_failed] = tally.corners.alone_worn(i);
                    (
                        *name,
                        CornerReport {
                            axle_fails: fails.into(),
                            named: named.into(),
                            named_of_failed: named_of_failed.into(),
                        },
                    )
                })
                .collect(),
            refusals: Refusals {
                by_reason: tally.by_reason(),
                by_condition: tally.refusals_by_condition(),
                logs: tally.refused().collect(),
            },
            results: &tally.logs,
            by: None,
        }
    }

    /// The report with the judged logs grouped as `breakdown` groups them (`by` in the JSON).
    #[must_use]
    pub fn with_breakdown(mut self, breakdown: &Breakdown) -> Self {
        self.by = Some(breakdown.into());
        self
    }
}

/// `12.5 % (1/8)`, or `None` when nothing was counted.
fn share(r: Rate) -> Option<String> {
    r.fraction().map(|f| format!("{:.1} % ({}/{})", 100.0 * f, r.hits, r.total))
}

/// `12.5 % (1/8), 95 %: 0.32–52.65`, or `n/a (0/0)`.
fn percent(r: Rate) -> String {
    match (share(r), r.interval(CONFIDENCE)) {
        (Some(share), Some((lo, hi))) => format!("{share}, 95 %: {:.2}–{:.2}", 100.0 * lo, 100.0 * hi),
        _ => format!("n/a ({}/{})", r.hits, r.total),
    }
}

/// The text report after its header lines: confusion matrix, rates, refusals.
pub fn report_text(tally: &Tally) -> String {
    let c = &tally.confusion;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nrows: the axles' truth (an axle is worn when a corner keeps at most {:.0} % of its damping)",
        100.0 * super::WORN_SHARE
    );
    let _ = write!(s, "{:<16}", "truth \\ verdict");
    for v in VERDICTS {
        let _ = write!(s, "{v:>15}");
    }
    let _ = writeln!(s, "{:>8}", "total");
    for (truth, row) in CONDITIONS.iter().zip(&c.counts) {
        let _ = write!(s, "{:<16}", truth.name());
        for n in row {
            let _ = write!(s, "{n:>15}");
        }
        let _ = writeln!(s, "{:>8}", row.iter().sum::<usize>());
    }
    let _ = write!(s, "{:<16}", "total");
    for v in 0..VERDICTS.len() {
        let _ = write!(s, "{:>15}", c.counts.iter().map(|row| row[v]).sum::<usize>());
    }
    let _ = writeln!(s, "{:>8}\n", c.total());
    let _ = writeln!(s, "{:<7}{:<44}sensitivity (degraded axle fails)", "axle", "specificity (intact axle passes)");
    for (i, name) in ["front", "rear"].into_iter().enumerate() {
        let a = c.axle(i);
        let _ = writeln!(s, "{name:<7}{:<44}{}", percent(a.specificity), percent(a.sensitivity));
    }
    let _ = writeln!(s, "accuracy (verdict = truth, of judged logs): {}", percent(c.accuracy()));
    if c.marginal > 0 {
        let _ = writeln!(
            s,
            "marginal (a corner at {:.0}–{:.0} % and none worn; in no rate): {} logs; failed: front {}, rear {}",
            100.0 * super::WORN_SHARE,
            100.0 * super::INTACT_SHARE,
            c.marginal,
            share(c.marginal_failed(0)).unwrap_or_else(|| "n/a".into()),
            share(c.marginal_failed(1)).unwrap_or_else(|| "n/a".into()),
        );
    }
    if tally.corners.has_alone_worn() {
        let _ = writeln!(
            s,
            "one worn absorber (a corner at most {:.0} %, its partner at least {:.0} %), of judged logs:",
            100.0 * super::WORN_SHARE,
            100.0 * super::INTACT_SHARE
        );
        for (i, name) in crate::criterion::Corners::NAMES.iter().enumerate() {
            let [fails, named, of_failed] = tally.corners.alone_worn(i);
            if fails.total > 0 {
                let _ = writeln!(
                    s,
                    "  {}  its axle fails {}; named {}; named of failed {}",
                    name.to_uppercase(),
                    percent(fails),
                    percent(named),
                    share(of_failed).unwrap_or_else(|| "n/a".into())
                );
            }
        }
    }
    let _ = writeln!(s, "(95 %: the true share's exact Clopper–Pearson interval, in %)");
    let _ = writeln!(s, "judged {} of {} logs, refused {}", c.judged(), c.total(), c.refused());
    for (kind, n) in tally.by_reason() {
        let _ = writeln!(s, "  {kind:<20}{n:>6}");
    }
    if tally.refused().next().is_some() {
        let _ = writeln!(s, "refused by condition (share of its logs; times the intact cars' share):");
        for row in tally.refusals_by_condition().iter().filter(|r| r.logs > 0) {
            let share = row.share.map_or_else(String::new, |f| format!("{:.1} %", 100.0 * f));
            let times = row.times_intact.map_or_else(|| "–".to_string(), |x| format!("{x:.1}×"));
            let reasons: Vec<String> = row.by_reason.iter().map(|(k, n)| format!("{k} {n}")).collect();
            let counts = format!("{}/{}", row.refused, row.logs);
            let line = format!("  {:<16}{counts:>9}{share:>9}{times:>8}  {}", row.truth, reasons.join(", "));
            let _ = writeln!(s, "{}", line.trim_end());
        }
        let _ = writeln!(s, "refused logs:");
        for r in tally.refused() {
            let _ = writeln!(s, "  {} ({}): {}", r.file, r.truth, r.reason.as_deref().unwrap_or_default());
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_parse_and_name_row_and_column() {
        let text = "file,mass_kg,condition\nlog-0000.csv,1200,intact\n\nlog-0001.csv,1500,both_degraded\n";
        let rows = parse_labels(text).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[1].file.as_str(), rows[1].truth, rows[1].row), ("log-0001.csv", [AxleTruth::Worn; 2], 4));
        let err = |t: &str| parse_labels(t).unwrap_err().to_string();
        assert!(err("file,condition\na.csv,broken\n").starts_with("2:2: unknown condition \"broken\""));
        assert!(err("file,mass\na.csv,1\n").starts_with("1:1: the header has no `condition` column"));
        assert!(err("file,condition\na.csv\n").starts_with("2:2: 1 cells, the header has 2"));
        assert!(err("file,condition\na.csv,intact\na.csv,intact\n").contains("3:1: a.csv is listed twice"));
        assert!(err("file,condition\n,intact\n").starts_with("2:1: empty `file` cell"));
        assert!(err("").starts_with("1:1: empty labels file"));
        assert!(err("file,condition\n").starts_with("2:1: no logs listed"));
    }

    #[test]
    fn damper_columns_give_each_axle_its_truth() {
        use AxleTruth::{Intact, Marginal, Worn};
        let text = "file,condition,damper_fl,damper_fr,damper_rl,damper_rr\n\
                    a.csv,fl_degraded,0,0.9,0.95,1\n\
                    b.csv,front_partial,0.55,0.58,0.9,0.9\n\
                    c.csv,rear_partial,0.9,0.9,0.5,0.7\n\
                    d.csv,my_own_name,0.9,0.9,0.86,0.84\n";
        let rows = parse_labels(text).unwrap();
        let truths: Vec<[AxleTruth; 2]> = rows.iter().map(|r| r.truth).collect();
        assert_eq!(truths, [[Worn, Intact], [Marginal, Intact], [Intact, Worn], [Intact, Marginal]]);
        assert_eq!(rows[3].condition, "my_own_name");
        // The worn and the intact axles count in the rates, the marginal ones apart.
        let mut tally = Tally::default();
        let corners = [CornerState::Fail, CornerState::Partner, CornerState::Pass, CornerState::Pass];
        for r in &rows {
            tally.add(r, Ok((Condition::FrontDegraded, [1.0, 1.0], 8.0, corners)));
        }
        // Only a.csv has a corner worn alone (FL), and it is named; RL of c.csv has a marginal partner.
        let one = Rate { hits: 1, total: 1 };
        assert_eq!(tally.corners.alone_worn(0), [one; 3]);
        assert!((1..4).all(|c| tally.corners.alone_worn(c)[0].total == 0));
        let fr = tally.corners.row(1, crate::validation::CornerTruth::BesideWorn);
        assert_eq!(fr, [0, 0, 0, 1, 0], "the intact partner of a named corner");
        let c = &tally.confusion;
        assert_eq!(c.axle(0).sensitivity, Rate { hits: 1, total: 1 });
        assert_eq!(c.axle(0).specificity, Rate { hits: 0, total: 2 });
        assert_eq!(c.axle(1).sensitivity, Rate { hits: 0, total: 1 });
        assert_eq!(c.axle(1).specificity, Rate { hits: 2, total: 2 });
        assert_eq!(
            (c.marginal, c.marginal_failed(0), c.marginal_failed(1)),
            (2, Rate { hits: 1, total: 1 }, Rate { hits: 0, total: 1 })
        );
        // Only a and c have a row of the matrix: front worn judged front (exact), rear worn judged front.
        assert_eq!(c.counts[1][1] + c.counts[2][1], 2);
        assert_eq!(c.accuracy(), Rate { hits: 1, total: 2 });
        let text = report_text(&tally);
        assert!(text.contains("marginal (a corner at 50–85 % and none worn; in no rate): 2 logs"), "{text}");
        assert!(text.contains("  FL  its axle fails 100.0 % (1/1), 95 %: 2.50–100.00; named 100.0 % (1/1)"), "{text}");
        let rows = tally.refusals_by_condition();
        assert_eq!(rows.last().map(|r| (r.truth.as_str(), r.logs)), Some(("my_own_name", 1)));
        // Without damper columns a name must say the truth.
        let err = parse_labels("file,condition\na.csv,front_partial\n").unwrap_err();
        assert_eq!((err.row, err.column), (2, 2));
        assert!(err.message.contains("other names need the damper_fl … damper_rr columns"), "{}", err.message);
        let err =
            parse_labels("file,condition,damper_fl,damper_fr,damper_rl,damper_rr\na.csv,x,1,1,-0.1,1\n").unwrap_err();
        assert_eq!((err.row, err.column), (2, 5));
    }

    #[test]
    fn a_breakdown_bins_numbers_by_equal_counts_and_groups_names() {
        let text = "file,speed_kmh,condition,shape\n\
                    a.csv,9.5,intact,cosine\nb.csv,6.0,intact,circular\nc.csv,7.25,front_degraded,cosine\n\
                    d.csv,11,rear_degraded,cosine\ne.csv,8,intact,circular\n";
        let rows = parse_labels(text).unwrap();
        let mut tally = Tally::default();
        let verdicts = [
            Ok((Condition::Intact, [1.0, 1.0], 9.5, [CornerState::Pass; 4])),
            Ok((Condition::FrontDegraded, [1.0, 1.0], 6.0, [CornerState::Pass; 4])),
            Ok((Condition::Intact, [1.0, 1.0], 7.3, [CornerState::Pass; 4])),
            Err(("truncated", None)),
            Ok((Condition::Intact, [1.0, 1.0], 8.0, [CornerState::Pass; 4])),
        ];
        for (r, v) in rows.iter().zip(verdicts) {
            tally.add(r, v);
        }
        let speeds = label_column(text, "speed_kmh").unwrap();
        assert_eq!(speeds, ["9.5", "6.0", "7.25", "11", "8"]);
        // Four judged logs (d is refused) in two bins: 6.0 and 7.25, then 8 and 9.5.
        let b = Breakdown::new(&tally, &speeds, "speed_kmh", 2);
        assert!(b.numeric());
        assert_eq!(b.groups.iter().map(|g| g.label.as_str()).collect::<Vec<_>>(), ["6.0–7.25", "8–9.5"]);
        assert_eq!(b.groups[0].range, Some([6.0, 7.25]));
        let low = &b.groups[0].confusion;
        assert_eq!(
            (low.judged(), low.axle(0).specificity, low.axle(0).sensitivity),
            (2, Rate { hits: 0, total: 1 }, Rate { hits: 0, total: 1 })
        );
        assert_eq!(b.groups[1].confusion.accuracy(), Rate { hits: 2, total: 2 });
        // More bins than logs: one log a bin.
        assert_eq!(Breakdown::new(&tally, &speeds, "speed_kmh", 9).groups.len(), 4);
        let shapes = label_column(text, "shape").unwrap();
        let b = Breakdown::new(&tally, &shapes, "shape", 5);
        assert!(!b.numeric());
        assert_eq!(
            b.groups.iter().map(|g| (g.label.as_str(), g.confusion.judged())).collect::<Vec<_>>(),
            [("circular", 2), ("cosine", 2)]
        );
        let out = breakdown_text(&b);
        assert!(out.contains("by shape (one group per value, judged logs):"), "{out}");
        assert!(out.contains("circular") && out.contains("0.0 % (0/1)"), "{out}");
        let report = Report::new(&tally, "combined", "built-in", "labels.csv").with_breakdown(&b);
        assert_eq!(report.by.as_ref().unwrap().groups[1].judged, 2);
        let err = label_column(text, "mass_kg").unwrap_err();
        assert_eq!((err.row, err.column), (1, 1));
        assert!(
            err.message.contains("no `mass_kg` column (it has: file, speed_kmh, condition, shape)"),
            "{}",
            err.message
        );
    }

    #[test]
    fn text_report_of_hand_made_counts() {
        let mut tally = Tally::default();
        let label = LabelRow::of_condition;
        tally.add(
            &label("a.csv", Condition::Intact, 2),
            Ok((Condition::Intact, [1.0, 2.0], 8.7, [CornerState::Pass; 4])),
        );
        tally.add(
            &label("b.csv", Condition::FrontDegraded, 3),
            Ok((Condition::Intact, [1.0, 2.0], 8.7, [CornerState::Pass; 4])),
        );
        tally.add(&label("x.csv", Condition::RearDegraded, 4), Err(("truncated", Some("too short".into()))));
        let text = report_text(&tally);
        assert!(text.contains("front  100.0 % (1/1), 95 %: 2.50–100.00"), "{text}");
        assert!(text.contains("0.0 % (0/1), 95 %: 0.00–97.50"), "{text}");
        assert!(text.contains("rear   100.0 % (2/2), 95 %: 15.81–100.00"), "{text}");
        assert!(text.contains("n/a (0/0)"), "{text}");
        assert!(text.contains("accuracy (verdict = truth, of judged logs): 50.0 % (1/2), 95 %: 1.26–98.74"), "{text}");
        assert!(text.contains("  truncated                1\n"), "{text}");
        assert!(text.contains("  x.csv (rear_degraded): too short\n"), "{text}");
        let report = Report::new(&tally, "combined", "built-in", "labels.csv");
        assert_eq!((report.logs, report.judged, report.refused), (3, 2, 1));
        assert_eq!(report.refusals.logs.len(), 1);
        assert!(text.contains("  rear_degraded         1/1  100.0 %       –  truncated 1\n"), "{text}");
    }

    #[test]
    fn refusals_by_condition_compare_each_with_the_intact_cars() {
        let mut tally = Tally::default();
        let label = |truth, row: usize| LabelRow::of_condition(&format!("{row}.csv"), truth, row);
        let judged = Ok((Condition::Intact, [1.0, 1.0], 8.0, [CornerState::Pass; 4]));
        for row in 0..4 {
            let intact = if row == 0 { Err(("only_one_axle", None)) } else { judged.clone() };
            tally.add(&label(Condition::Intact, row), intact);
            let worn = if row < 3 { Err(("too_fast", None)) } else { judged.clone() };
            tally.add(&label(Condition::BothDegraded, 10 + row), worn);
        }
        let rows = tally.refusals_by_condition();
        let names: Vec<&str> = CONDITIONS.iter().map(|c| c.name()).collect();
        assert_eq!(rows.iter().map(|r| r.truth.as_str()).collect::<Vec<_>>(), names);
        assert_eq!((rows[0].refused, rows[0].logs, rows[0].share, rows[0].times_intact), (1, 4, Some(0.25), Some(1.0)));
        assert_eq!((rows[3].refused, rows[3].share, rows[3].times_intact), (3, Some(0.75), Some(3.0)));
        assert_eq!(rows[3].by_reason.get("too_fast"), Some(&3));
        assert_eq!((rows[1].logs, rows[1].share, rows[1].times_intact), (0, None, None));
        let text = report_text(&tally);
        assert!(text.contains("  both_degraded         3/4   75.0 %    3.0×  too_fast 3\n"), "{text}");
        assert!(!text.contains("0/0"), "{text}");
    }
}

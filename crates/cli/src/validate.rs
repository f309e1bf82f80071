//! `vdamp validate`: judge every log of a labelled set through exactly the check path of `vdamp check`
//! ([`Checker::check`]) and compare the verdicts with the truth.
//!
//! The labels file is CSV without quoting: a header row naming at least the columns `file` and
//! `condition` (`intact` | `front_degraded` | `rear_degraded` | `both_degraded`), other columns ignored, one
//! row per log, `file` relative to the set's directory. `vdamp simulate --random N --out DIR` writes such a
//! set. A row that does not parse, or a log that is listed but missing, is bad input (exit 2, naming
//! `labels:row:column`); a log that is there but cannot be judged is counted as refused, as `vdamp check`
//! would refuse it. The report is data, not a verdict: exit 0 whenever it was made.
//!
//! JSON schema (`--format json`, `"schema": "vdamp-validate-1"`): an object with
//! - `schema`, `method` (the criterion method, `paper_esd`), `limits_source`, `labels` (the labels file);
//! - `logs`, `judged`, `refused`: counts;
//! - `confusion`: one entry per true condition (`intact`, `front_degraded`, `rear_degraded`,
//!   `both_degraded`, in this order) with `truth`, `counts` (an object: the four verdicts and `refused`, each
//!   a count) and `total`;
//! - `axles`: `front` and `rear`, each with `specificity` (truly intact axles of judged logs that pass) and
//!   `sensitivity` (truly degraded axles of judged logs that fail);
//! - `accuracy`: judged logs whose verdict is exactly the true condition;
//! - `refusals`: `by_reason` (an object: refusal kind → count; kinds as in the criterion's refusals, e.g.
//!   `truncated`, `only_one_axle`, `speed_out_of_range`, or `unreadable` / `bad_log`) and `logs` (the
//!   `results` entries of the refused logs);
//! - `results`: one entry per log in labels order: `file`, `row` of the labels file, `truth`, `verdict` (or
//!   `refused`); for judged logs `k` (`[front, rear]` criterion values) and `speed_kmh` (detected), for
//!   refused logs `kind` and `reason`.
//!
//! Every rate is an object `{"hits": n, "total": n, "rate": hits / total or null when total is 0}`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use vdamp_core::criterion::Condition;
use vdamp_core::log::ReadOptions;
use vdamp_core::validation::{condition_from_name, Confusion, Rate, CONDITIONS};

use crate::check::{load_limits, Checker, Format};
use crate::error::{CliError, CliResult, EXIT_OK};

/// Arguments of `vdamp validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Directory of the set (as `vdamp simulate --random N --out DIR` writes it); log paths are relative to it.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Labels file (CSV with `file` and `condition` columns); default: DIR/labels.csv.
    #[arg(long, value_name = "FILE.csv")]
    pub labels: Option<PathBuf>,
    /// Limit values (JSON with `method`, `front` and `rear`); default: the compiled-in fixtures/limits/default.json.
    #[arg(long, value_name = "FILE.json")]
    pub limits: Option<PathBuf>,
    /// Method (default: the limits file's): `combined` or `paper_esd`.
    #[arg(long, value_enum)]
    pub method: Option<crate::check::MethodArg>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

/// One row of a labels file.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelRow {
    /// The `file` cell as written.
    pub file: String,
    /// The true condition.
    pub truth: Condition,
    /// Line number in the labels file (1-based).
    pub row: usize,
    /// Column of `file` (1-based), for messages.
    pub file_column: usize,
}

/// Parses a labels file's text; errors name `source:row:column`.
pub fn parse_labels(text: &str, source: &str) -> CliResult<Vec<LabelRow>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let bad =
        |row: usize, column: usize, message: String| CliError::input(format!("{source}:{row}:{column}: {message}"));
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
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
        let truth = condition_from_name(cells[condition_col]).ok_or_else(|| {
            bad(
                row,
                condition_col + 1,
                format!(
                    "unknown condition {:?} (known: intact, front_degraded, rear_degraded, both_degraded)",
                    cells[condition_col]
                ),
            )
        })?;
        rows.push(LabelRow { file: file.to_string(), truth, row, file_column: file_col + 1 });
    }
    if rows.is_empty() {
        return Err(bad(header_row + 1, 1, "no logs listed".into()));
    }
    Ok(rows)
}

/// The outcome of one log of the set, for finding what the misjudged ones have in common.
#[derive(Debug, Serialize)]
pub struct LogOutcome {
    /// The `file` cell.
    pub file: String,
    /// Its row in the labels file.
    pub row: usize,
    /// The true condition.
    pub truth: &'static str,
    /// The verdict, or `refused`.
    pub verdict: &'static str,
    /// Criterion values `[front, rear]` of a judged log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<[f64; 2]>,
    /// Detected speed of a judged log, km/h.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_kmh: Option<f64>,
    /// Short kind of a refusal ([`crate::check::refusal_kind`], or `unreadable` / `bad_log`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<&'static str>,
    /// The refusal's message.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Everything a validation run found.
#[derive(Debug, Default)]
pub struct Tally {
    /// Truth × verdict.
    pub confusion: Confusion,
    /// Every log, in labels order.
    pub logs: Vec<LogOutcome>,
}

impl Tally {
    /// The refused logs, in labels order.
    pub fn refused(&self) -> impl Iterator<Item = &LogOutcome> {
        self.logs.iter().filter(|l| l.kind.is_some())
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

#[derive(Serialize)]
struct RateJson {
    hits: usize,
    total: usize,
    rate: Option<f64>,
}

impl From<Rate> for RateJson {
    fn from(r: Rate) -> Self {
        Self { hits: r.hits, total: r.total, rate: r.fraction() }
    }
}

#[derive(Serialize)]
struct AxleJson {
    specificity: RateJson,
    sensitivity: RateJson,
}

/// A row of the confusion matrix, its verdicts in [`VERDICTS`] order.
#[derive(Serialize)]
struct CountsJson {
    intact: usize,
    front_degraded: usize,
    rear_degraded: usize,
    both_degraded: usize,
    refused: usize,
}

#[derive(Serialize)]
struct RowJson {
    truth: &'static str,
    counts: CountsJson,
    total: usize,
}

#[derive(Serialize)]
struct RefusalsJson<'a> {
    by_reason: BTreeMap<&'static str, usize>,
    logs: Vec<&'a LogOutcome>,
}

#[derive(Serialize)]
struct ReportJson<'a> {
    schema: &'static str,
    method: &'static str,
    limits_source: &'a str,
    labels: String,
    logs: usize,
    judged: usize,
    refused: usize,
    confusion: Vec<RowJson>,
    axles: BTreeMap<&'static str, AxleJson>,
    accuracy: RateJson,
    refusals: RefusalsJson<'a>,
    results: &'a [LogOutcome],
}

/// Column names of the confusion matrix: the four verdicts and `refused`.
const VERDICTS: [&str; 5] = ["intact", "front_degraded", "rear_degraded", "both_degraded", "refused"];

/// Runs `vdamp validate`; returns the exit code.
pub fn run(args: &ValidateArgs, quiet: bool, stdout: &mut dyn std::io::Write) -> CliResult<u8> {
    let (limits_file, limits_source) = load_limits(args.limits.as_deref())?;
    let labels_path = args.labels.clone().unwrap_or_else(|| args.dir.join("labels.csv"));
    let source = labels_path.display().to_string();
    let text =
        std::fs::read_to_string(&labels_path).map_err(|e| CliError::input(format!("{source}: cannot read: {e}")))?;
    let rows = parse_labels(&text, &source)?;
    // Every listed log must be there before anything is judged: a set with holes is not the set it claims.
    let paths: Vec<PathBuf> = rows.iter().map(|r| args.dir.join(&r.file)).collect();
    for (r, path) in rows.iter().zip(&paths) {
        if !path.is_file() {
            return Err(CliError::input(format!(
                "{source}:{}:{}: {} is listed but missing",
                r.row,
                r.file_column,
                path.display()
            )));
        }
    }
    let method = limits_file.method(args.method, &limits_source)?;
    let mut checker = Checker::new(&limits_file, &method, None, ReadOptions::default());
    let mut tally = Tally::default();
    let step = (rows.len() / 10).max(1);
    for (k, (r, path)) in rows.iter().zip(&paths).enumerate() {
        let checked = checker.check(path);
        let verdict = checked.judged.as_ref().map(|(e, _)| e.condition);
        tally.confusion.add(r.truth, verdict);
        tally.logs.push(LogOutcome {
            file: r.file.clone(),
            row: r.row,
            truth: r.truth.name(),
            verdict: verdict.map_or("refused", Condition::name),
            k: checked.judged.as_ref().map(|(e, _)| [e.front.k, e.rear.k]),
            speed_kmh: checked.judged.as_ref().map(|(e, _)| e.speed_mps * 3.6),
            kind: verdict.is_none().then(|| checked.refusal_kind.unwrap_or("other_refusal")),
            reason: checked.result.reason,
        });
        if !quiet && ((k + 1) % step == 0 || k + 1 == rows.len()) {
            eprintln!("validate: {}/{} logs", k + 1, rows.len());
        }
    }
    let write_err = |e: std::io::Error| CliError::output(format!("stdout: {e}"));
    let method = checker.method().name();
    match args.format {
        Format::Json => {
            let json = report_json(&tally, method, &limits_source, &source);
            let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::output(e.to_string()))?;
            writeln!(stdout, "{text}").map_err(write_err)?;
        }
        Format::Text => {
            let header = format!(
                "validation of {} logs in {} (labels {source})\nmethod {method}, limits {limits_source}\n",
                rows.len(),
                args.dir.display()
            );
            stdout.write_all(header.as_bytes()).map_err(write_err)?;
            stdout.write_all(report_text(&tally).as_bytes()).map_err(write_err)?;
        }
    }
    Ok(EXIT_OK)
}

fn report_json<'a>(tally: &'a Tally, method: &'static str, limits_source: &'a str, labels: &str) -> ReportJson<'a> {
    let c = &tally.confusion;
    let confusion = CONDITIONS
        .iter()
        .zip(&c.counts)
        .map(|(truth, row)| RowJson {
            truth: truth.name(),
            counts: CountsJson {
                intact: row[0],
                front_degraded: row[1],
                rear_degraded: row[2],
                both_degraded: row[3],
                refused: row[Confusion::REFUSED],
            },
            total: row.iter().sum(),
        })
        .collect();
    let axles = ["front", "rear"]
        .into_iter()
        .enumerate()
        .map(|(i, name)| {
            let a = c.axle(i);
            (name, AxleJson { specificity: a.specificity.into(), sensitivity: a.sensitivity.into() })
        })
        .collect();
    ReportJson {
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
        refusals: RefusalsJson { by_reason: tally.by_reason(), logs: tally.refused().collect() },
        results: &tally.logs,
    }
}

/// `12.5 % (1/8)`, or `n/a (0/0)`.
fn percent(r: Rate) -> String {
    match r.fraction() {
        Some(f) => format!("{:.1} % ({}/{})", 100.0 * f, r.hits, r.total),
        None => format!("n/a ({}/{})", r.hits, r.total),
    }
}

/// The text report after its header lines: confusion matrix, rates, refusals.
pub fn report_text(tally: &Tally) -> String {
    use std::fmt::Write as _;
    let c = &tally.confusion;
    let mut s = String::new();
    let _ = write!(s, "\n{:<16}", "truth \\ verdict");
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
    let _ = writeln!(s, "{:<7}{:<36}sensitivity (degraded axle fails)", "axle", "specificity (intact axle passes)");
    for (i, name) in ["front", "rear"].into_iter().enumerate() {
        let a = c.axle(i);
        let _ = writeln!(s, "{name:<7}{:<36}{}", percent(a.specificity), percent(a.sensitivity));
    }
    let _ = writeln!(s, "accuracy (verdict = truth, of judged logs): {}", percent(c.accuracy()));
    let _ = writeln!(s, "judged {} of {} logs, refused {}", c.judged(), c.total(), c.refused());
    for (kind, n) in tally.by_reason() {
        let _ = writeln!(s, "  {kind:<20}{n:>6}");
    }
    if tally.refused().next().is_some() {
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
        let rows = parse_labels(text, "l.csv").unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[1].file.as_str(), rows[1].truth, rows[1].row), ("log-0001.csv", Condition::BothDegraded, 4));
        let err = |t: &str| parse_labels(t, "l.csv").unwrap_err().message;
        assert!(err("file,condition\na.csv,broken\n").starts_with("l.csv:2:2: unknown condition \"broken\""));
        assert!(err("file,mass\na.csv,1\n").starts_with("l.csv:1:1: the header has no `condition` column"));
        assert!(err("file,condition\na.csv\n").starts_with("l.csv:2:2: 1 cells, the header has 2"));
        assert!(err("file,condition\na.csv,intact\na.csv,intact\n").contains("l.csv:3:1: a.csv is listed twice"));
        assert!(err("file,condition\n,intact\n").starts_with("l.csv:2:1: empty `file` cell"));
        assert!(err("").starts_with("l.csv:1:1: empty labels file"));
        assert!(err("file,condition\n").starts_with("l.csv:2:1: no logs listed"));
    }

    #[test]
    fn text_report_of_hand_made_counts() {
        let mut tally = Tally::default();
        tally.confusion.add(Condition::Intact, Some(Condition::Intact));
        tally.confusion.add(Condition::FrontDegraded, Some(Condition::Intact));
        tally.confusion.add(Condition::RearDegraded, None);
        tally.logs.push(LogOutcome {
            file: "x.csv".into(),
            row: 4,
            truth: "rear_degraded",
            verdict: "refused",
            k: None,
            speed_kmh: None,
            kind: Some("truncated"),
            reason: Some("too short".into()),
        });
        let text = report_text(&tally);
        assert!(text.contains("front  100.0 % (1/1)"), "{text}");
        assert!(text.contains("0.0 % (0/1)"), "{text}");
        assert!(text.contains("rear   100.0 % (2/2)"), "{text}");
        assert!(text.contains("n/a (0/0)"), "{text}");
        assert!(text.contains("accuracy (verdict = truth, of judged logs): 50.0 % (1/2)"), "{text}");
        assert!(text.contains("  truncated                1\n"), "{text}");
        assert!(text.contains("  x.csv (rear_degraded): too short\n"), "{text}");
    }
}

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
//! - `schema`, `method` (`combined` or `paper_esd`), `limits_source`, `labels` (the labels file);
//! - `logs`, `judged`, `refused`: counts;
//! - `confusion`: one entry per true condition (`intact`, `front_degraded`, `rear_degraded`,
//!   `both_degraded`, in this order) with `truth`, `counts` (an object: the four verdicts and `refused`, each
//!   a count) and `total`;
//! - `axles`: `front` and `rear`, each with `specificity` (truly intact axles of judged logs that pass) and
//!   `sensitivity` (truly degraded axles of judged logs that fail);
//! - `accuracy`: judged logs whose verdict is exactly the true condition;
//! - `refusals`: `by_reason` (an object: refusal kind → count; kinds as in the criterion's refusals, e.g.
//!   `truncated`, `only_one_axle`, `too_slow`, `too_fast`, or `unreadable` / `bad_log`), `by_condition` (one
//!   entry per true condition: `truth`, `logs`, `refused`, `share` = refused / logs, `times_intact` = that
//!   share over the intact cars' (null when none of them was refused), `by_reason`) and `logs` (the `results`
//!   entries of the refused logs);
//! - `results`: one entry per log in labels order: `file`, `row` of the labels file, `truth`, `verdict` (or
//!   `refused`); for judged logs `k` (`[front, rear]` criterion values) and `speed_kmh` (detected), for
//!   refused logs `kind` and `reason`.
//!
//! - `by` (with `--by COLUMN`): `column`, `numeric` (bins of equal counts, or one group per name) and
//!   `groups`, each with `label` (`low–high` as the cells read, or the name), `range` (`[low, high]`, null
//!   for a name), `judged`, `axles` and `accuracy` as above, of the group's judged logs.
//!
//! Every rate is an object `{"hits": n, "total": n, "rate": hits / total, "interval_95": [low, high]}`, the
//! last two null when total is 0: `interval_95` is the true share's exact (Clopper–Pearson) two-sided 95 %
//! interval, which the text report shows beside each rate, in %.

use std::path::PathBuf;

use clap::Args;
use vdamp_core::log::ReadOptions;
use vdamp_core::validation::report::{breakdown_text, label_column, Breakdown, LabelsError, Report};
pub use vdamp_core::validation::report::{report_text, LabelRow, Tally};

use crate::check::{load_limits, Checker};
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
    /// `builtin:service` is the compiled-in service calibration, which also finds single worn absorbers
    /// and partial oil loss at a lower specificity (see the README's Accuracy).
    #[arg(long, value_name = "FILE.json")]
    pub limits: Option<PathBuf>,
    /// Method (default: the limits file's): `combined` or `paper_esd`.
    #[arg(long, value_enum)]
    pub method: Option<crate::check::MethodArg>,
    /// Also break the judged logs down by this labels column (e.g. `speed_kmh`, `mass_kg`, `bump_shape`):
    /// numbers into `--bins` bins of equal counts, names one group each; each group's rates per axle.
    #[arg(long, value_name = "COLUMN")]
    pub by: Option<String>,
    /// Bins of `--by` for a numeric column.
    #[arg(long, default_value_t = 5, requires = "by", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    pub bins: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

/// Output format of `vdamp validate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// The report as text.
    Text,
    /// One JSON document (schema `vdamp-validate-1`).
    Json,
}

/// Parses a labels file's text; errors name `source:row:column`.
pub fn parse_labels(text: &str, source: &str) -> CliResult<Vec<LabelRow>> {
    vdamp_core::validation::report::parse_labels(text)
        .map_err(|e: LabelsError| CliError::input(format!("{source}:{e}")))
}

/// Runs `vdamp validate`; returns the exit code.
pub fn run(args: &ValidateArgs, quiet: bool, stdout: &mut dyn std::io::Write) -> CliResult<u8> {
    let (limits_file, limits_source) = load_limits(args.limits.as_deref())?;
    let labels_path = args.labels.clone().unwrap_or_else(|| args.dir.join("labels.csv"));
    let source = labels_path.display().to_string();
    let text = vdamp_core::log::read_text_file(&labels_path)
        .map_err(|e| CliError::input(format!("{source}: cannot read: {e}")))?;
    let rows = parse_labels(&text, &source)?;
    let by = match &args.by {
        Some(column) => Some((
            column.as_str(),
            label_column(&text, column).map_err(|e: LabelsError| CliError::input(format!("{source}:{e} (--by)")))?,
        )),
        None => None,
    };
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
    let method = crate::check::method(&limits_file, args.method, &limits_source)?;
    let mut checker = Checker::new(
        &limits_file,
        &method,
        None,
        ReadOptions::default(),
        vdamp_core::criterion::CriterionConfig::default(),
    );
    let mut tally = Tally::default();
    let step = (rows.len() / 10).max(1);
    for (k, (r, path)) in rows.iter().zip(&paths).enumerate() {
        let checked = checker.check(path);
        let outcome = match &checked.judged {
            Some((e, _)) => {
                Ok((e.condition, [e.front.k, e.rear.k], e.speed_mps * 3.6, e.corners().as_array().map(|c| c.state)))
            }
            None => Err((checked.refusal_kind.unwrap_or("other_refusal"), checked.result.reason)),
        };
        tally.add(r, outcome);
        if !quiet && ((k + 1) % step == 0 || k + 1 == rows.len()) {
            eprintln!("validate: {}/{} logs", k + 1, rows.len());
        }
    }
    let write_err = |e: std::io::Error| CliError::output(format!("stdout: {e}"));
    let method = checker.method().name();
    let breakdown = by.map(|(column, cells)| Breakdown::new(&tally, &cells, column, args.bins));
    match args.format {
        Format::Json => {
            let mut json = Report::new(&tally, method, &limits_source, &source);
            if let Some(b) = &breakdown {
                json = json.with_breakdown(b);
            }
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
            if let Some(b) = &breakdown {
                stdout.write_all(breakdown_text(b).as_bytes()).map_err(write_err)?;
            }
        }
    }
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdamp_core::validation::AxleTruth;

    #[test]
    fn labels_errors_name_the_file_row_and_column() {
        let err = |t: &str| parse_labels(t, "l.csv").unwrap_err().message;
        assert!(err("file,condition\na.csv,broken\n").starts_with("l.csv:2:2: unknown condition \"broken\""));
        let rows = parse_labels("file,condition\na.csv,intact\nb.csv,fr_degraded\n", "l.csv").unwrap();
        assert_eq!(rows[0].truth, [AxleTruth::Intact; 2]);
        assert_eq!(rows[1].truth, [AxleTruth::Worn, AxleTruth::Intact]);
        let bad_share = "file,condition,damper_fl,damper_fr,damper_rl,damper_rr\na.csv,x,1,1,0.4,oil\n";
        let err = parse_labels(bad_share, "l.csv").unwrap_err().message;
        assert!(err.starts_with("l.csv:2:6: `damper_rr` is \"oil\", not a damper share"), "{err}");
    }
}

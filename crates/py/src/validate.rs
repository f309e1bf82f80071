//! `vdamp._vdamp.validate`: every log of a labelled set through the check path of `vdamp.check`, compared
//! with the truth: the report of `vdamp validate --format json` (schema `vdamp-validate-1`, built by the
//! core's [`vdamp_core::validation::report`] for both) as a dict, which the pure-Python
//! `vdamp.validate` wraps in a `ValidationResult`.

use std::path::PathBuf;

use pyo3::prelude::*;
use vdamp_core::log::ReadOptions;
use vdamp_core::validation::report::{
    breakdown_text, label_column, parse_labels, refusal_kind, report_text, Breakdown, Report, Tally,
};

use crate::check::{judge, judge_path, limits_with_source};
use crate::errors::{labels_error, os_error, parameter, parameter_named};
use crate::log::{read_file, Failure};

/// Validates the set in `dir`; returns `(report, text)`: the JSON report as a dict and the text report
/// after its header lines.
#[pyfunction]
#[pyo3(signature = (dir, *, labels = None, limits = None, method = None, by = None, bins = 5))]
#[allow(clippy::needless_pass_by_value)] // pyo3 passes extracted arguments by value
fn validate<'py>(
    py: Python<'py>,
    dir: PathBuf,
    labels: Option<PathBuf>,
    limits: Option<&Bound<'py, PyAny>>,
    method: Option<&str>,
    by: Option<String>,
    bins: i64,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let bins = crate::errors::count(py, "bins", bins)?;
    if by.is_some() && !(1..=100).contains(&bins) {
        return Err(parameter_named(py, format!("bins {bins}: needs 1 to 100"), "bins", bins));
    }
    let (limits_file, limits_source) = limits_with_source(limits)?;
    let method = crate::check::judging_method(py, &limits_file, method)?;
    let labels_path = labels.unwrap_or_else(|| dir.join("labels.csv"));
    let source = labels_path.display().to_string();
    let text = vdamp_core::log::read_text_file(&labels_path).map_err(|e| os_error(&e, &source))?;
    let rows = parse_labels(&text).map_err(|e| labels_error(py, &source, e.row, e.column, &e.message, "Labels"))?;
    let cells = match &by {
        Some(column) => Some(
            label_column(&text, column)
                .map_err(|e| labels_error(py, &source, e.row, e.column, &e.message, "Labels"))?,
        ),
        None => None,
    };
    // Every listed log must be there before anything is judged, as in `vdamp validate`.
    let paths: Vec<PathBuf> = rows.iter().map(|r| dir.join(&r.file)).collect();
    for (r, path) in rows.iter().zip(&paths) {
        if !path.is_file() {
            let message = format!("{} is listed but missing", path.display());
            return Err(labels_error(py, &source, r.row, r.file_column, &message, "MissingLog"));
        }
    }
    let method_name = method.name();
    let tally = py.detach(|| {
        let mut path_judge = judge_path(&limits_file, method, vdamp_core::criterion::CriterionConfig::default(), None);
        let mut tally = Tally::default();
        for (r, path) in rows.iter().zip(&paths) {
            let outcome = read_file(path, &ReadOptions::default()).and_then(|log| judge(&log, &mut path_judge));
            let outcome = match outcome {
                Ok(j) => {
                    let e = &j.evaluation;
                    Ok((e.condition, [e.front.k, e.rear.k], e.speed_mps * 3.6, e.corners().as_array().map(|c| c.state)))
                }
                Err(failure) => {
                    let kind = match &failure {
                        Failure::Io(_) => "unreadable",
                        Failure::Log(_) => "bad_log",
                        Failure::Refusal(r) => refusal_kind(r),
                    };
                    Err((kind, Some(failure.reason())))
                }
            };
            tally.add(r, outcome);
        }
        tally
    });
    let mut report = Report::new(&tally, method_name, &limits_source, &source);
    let mut text = report_text(&tally);
    if let (Some(column), Some(cells)) = (&by, &cells) {
        let breakdown = Breakdown::new(&tally, cells, column, bins);
        text.push_str(&breakdown_text(&breakdown));
        report = report.with_breakdown(&breakdown);
    }
    let json = serde_json::to_string(&report).map_err(|e| parameter(e.to_string()))?;
    Ok((crate::convert::from_json(py, &json)?, text))
}

/// Adds `validate`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    Ok(())
}

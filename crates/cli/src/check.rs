//! `vdamp check`: judge the dampers of one or more logged crossings.
//!
//! JSON schema (`--format json`, `"schema": "vdamp-check-2"`): an object with `schema`, `method`,
//! `limits_source` and `results`, one entry per log in argument order:
//! `file`, `verdict` (`intact` | `front_degraded` | `rear_degraded` | `both_degraded` | `refused`),
//! `reason` (refused only), and for judged logs `speed_kmh`, `front` and `rear` (`k`, `limit`, `pass`,
//! `excitation_esd_max`, `excitation_peak_hz`, `oscillation_esd_max`, `oscillation_peak_hz`, the decays,
//! end evidence and roll evidence (`roll_ratio`, `roll_peak_rad_s`, `roll_coupling`, `roll_heave_coupling`,
//! `roll_climb_rad`, `roll_climb_peak_rad_s`) of `vdamp_core::criterion::AxleResult`, the combined method's
//! `score`, `null` under the paper's, its damping estimate `damping_left`, `[5 %, 50 %, 95 %]` of the
//! damping share left, and its side evidence `left_worn_probability`, each `null` under the paper's or
//! without the limits file's tables), `instants` (`front_axle_s`, `rear_axle_s` and the four ranges with
//! `start_s`, `end_s`), `gyro_bias_rad_s`, `noise_rad_s`, `floor_band_energies` (9 windows × 6 bands of
//! `vdamp_core::criterion::Evaluation::floor_band_energies`, `null`s without `az`), `corners` (`fl`, `fr`,
//! `rl`, `rr`, each with `state` `pass` | `fail` | `partner`, `score`, `threshold` and `worn_probability`;
//! `vdamp_core::criterion::Corners`) and `warnings` (a list of strings). With `--same-car`, `same_car`:
//! `crossings`, `verdict`, `front` and `rear` (`score`, the mean of the logs' scores, `pass`, `damping_left`
//! from the sweep's same-car pairs, `left_worn_probability`, the mean of the logs') and `corners`
//! (`vdamp_core::judge::SameCar`).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use serde::Serialize;
use vdamp_core::criterion::{CornerResult, CornerState, Corners, CriterionConfig, Evaluation};
use vdamp_core::evaluator::{Evaluator, Method, MethodName};
use vdamp_core::log::{read, ReadOptions};
use vdamp_core::report;
pub use vdamp_core::sweep::limits::LimitsInput as LimitsFile;

use crate::error::{CliError, CliResult, EXIT_FAIL, EXIT_INPUT, EXIT_OK};
use crate::input::{self, ReaderArgs};

/// The limit values compiled in: `fixtures/limits/default.json`.
pub use vdamp_core::judge::DEFAULT_LIMITS_JSON as DEFAULT_LIMITS;
use vdamp_core::judge::{check_size, check_wheelbase_override, Judge, Rejection, SameCar, DEFAULT_LIMITS_SOURCE};

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A short table per log.
    Text,
    /// One JSON document (schema `vdamp-check-2`).
    Json,
}

/// Arguments of `vdamp check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Logs to judge (vdamp-log-1, or other CSV with --columns); `-` reads one from stdin (named `<stdin>` in
    /// the report), with the same size limit as a file.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
    /// Limit values (JSON with `front` and `rear`); default: the compiled-in fixtures/limits/default.json.
    /// `builtin:service` is the compiled-in service calibration, which also finds single worn absorbers
    /// and partial oil loss at a lower specificity (see the README's Accuracy).
    #[arg(long, value_name = "FILE.json")]
    pub limits: Option<PathBuf>,
    /// Wheelbase in m, for logs without `# wheelbase_m` (overrides the log's value).
    #[arg(long)]
    pub wheelbase: Option<f64>,
    /// Another logger's layout.
    #[command(flatten)]
    pub reader: ReaderArgs,
    /// Method: `combined` (K with the free motion of the body's two ends, the default limits' method) or `paper_esd`
    /// (the paper's K alone); default: the limits file's.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Side of the car the box sits on, behind the driver's seat: `left` (left-hand drive) or `right`
    /// (right-hand drive). The combined method takes the roll the box sees out of `az` with this sign.
    #[arg(long, value_enum, default_value = "left")]
    pub box_side: BoxSide,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Draw the (first judged) crossing: pitch rate with the four ranges, and their ESDs (SVG or PNG by the
    /// file's extension).
    #[arg(long, value_name = "OUT.svg|OUT.png")]
    pub plot: Option<PathBuf>,
    /// Write the inspection report, one self-contained HTML page per log that prints on one A4 sheet: to
    /// this file (`*.html`, one log) or into this directory as `LOGNAME.html` (several logs, or a directory
    /// that exists).
    #[arg(long, value_name = "OUT.html|DIR")]
    pub report: Option<PathBuf>,
    /// The logs are crossings of one car: after each log's result, judge the car by the mean of their
    /// combined-method scores, with the damping estimate of the sweep's pairs of crossings of one car (its
    /// range narrower than one crossing's). Needs two or more logs, all judged, and the combined method.
    /// The exit code is then the car's verdict's.
    #[arg(long)]
    pub same_car: bool,
}

/// The side of the car the box sits on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BoxSide {
    /// Left of the centre line (behind a left-hand-drive car's driver).
    Left,
    /// Right of it (right-hand drive).
    Right,
}

impl BoxSide {
    /// The criterion settings for a box on this side (the default distance from the centre line).
    pub fn config(self) -> CriterionConfig {
        CriterionConfig::default().with_box_on_the_right(self == BoxSide::Right)
    }
}

/// A method on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum MethodArg {
    /// The paper's criterion K against its limit per axle.
    PaperEsd,
    /// K and the free motion of the body's end above each axle, in a model of the four cases fitted on the sweep.
    Combined,
}

impl From<MethodArg> for MethodName {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::PaperEsd => MethodName::PaperEsd,
            MethodArg::Combined => MethodName::Combined,
        }
    }
}

/// The method to judge with: `choice` (from `--method`) or the limits file's own.
///
/// # Errors
/// Exit 2 when the combined method is asked for and the file has no model for it.
pub fn method(file: &LimitsFile, choice: Option<MethodArg>, source: &str) -> CliResult<Method> {
    file.method(choice.map(MethodName::from)).map_err(|e| CliError::input(format!("{source}: {e}")))
}

/// Parses a limits file's text and checks it ([`LimitsFile::checked`]), naming `source` in errors.
pub fn parse_limits(text: &str, source: &str) -> CliResult<LimitsFile> {
    vdamp_core::sweep::limits::parse_limits(text, source).map_err(|e| CliError::input(e.to_string()))
}

/// Loads the limits file at `path` (a built-in one for `builtin:NAME`), or the compiled-in default; returns it
/// with a description of its source.
pub fn load_limits(path: Option<&Path>) -> CliResult<(LimitsFile, String)> {
    let builtin = path.and_then(|p| p.to_str()).and_then(vdamp_core::judge::builtin_limits);
    let (text, source) = match (path, builtin) {
        (_, Some(Err(message))) => return Err(CliError::input(format!("--limits: {message}"))),
        (_, Some(Ok((text, source)))) => (text.to_string(), source.to_string()),
        (Some(path), None) => {
            let text = vdamp_core::log::read_text_file(path)
                .map_err(|e| CliError::input(format!("{}: cannot read: {e}", path.display())))?;
            (text, path.display().to_string())
        }
        (None, None) => (DEFAULT_LIMITS.to_string(), DEFAULT_LIMITS_SOURCE.to_string()),
    };
    Ok((parse_limits(&text, &source)?, source))
}

/// One log's outcome.
pub use vdamp_core::judge::Record as FileResult;

#[derive(Debug, Serialize)]
struct Report<'a> {
    schema: &'static str,
    method: &'static str,
    limits_source: &'a str,
    results: &'a [FileResult],
    #[serde(skip_serializing_if = "Option::is_none")]
    same_car: Option<SameCar>,
}

/// The outcome of the check path on one log.
#[derive(Debug)]
pub struct Checked {
    /// What `vdamp check` reports for it.
    pub result: FileResult,
    /// For a judged log: the evaluation and the samples it was made from.
    pub judged: Option<(Evaluation, Vec<vdamp_core::Sample>)>,
    /// For a refused log: [`Rejection::kind`], or `unreadable` when the
    /// file could not be read or parsed.
    pub refusal_kind: Option<&'static str>,
}

/// The check path, set up once (limits, reader options, evaluator) for any number of logs. `vdamp check` and
/// `vdamp validate` both judge every log through [`Checker::check`].
#[derive(Debug)]
pub struct Checker {
    opts: ReadOptions,
    judge: Judge,
}

impl Checker {
    /// Sets up the check path with `method` and the criterion settings `cfg`. `limits` must have passed
    /// [`parse_limits`]; `wheelbase` overrides the logs'.
    pub fn new(
        limits: &LimitsFile,
        method: &Method,
        wheelbase: Option<f64>,
        opts: ReadOptions,
        cfg: CriterionConfig,
    ) -> Self {
        Self { opts, judge: Judge::new(limits.limits(), method.clone(), cfg, wheelbase) }
    }

    /// The method the logs are judged with.
    pub fn method(&self) -> &Method {
        self.judge.method()
    }

    /// The evaluator (its last spectra, for plots).
    pub fn evaluator(&self) -> &Evaluator {
        self.judge.evaluator()
    }

    /// Reads and judges one log (`-`: from stdin). A log that cannot be read or judged is a refused result,
    /// not an error.
    pub fn check(&mut self, path: &Path) -> Checked {
        let file = Some(input::name(path));
        match self.judge(path) {
            Ok((judged, samples)) => Checked {
                result: FileResult::judged(file, &judged.evaluation, &judged.warnings),
                judged: Some((judged.evaluation, samples)),
                refusal_kind: None,
            },
            Err((kind, reason)) => {
                Checked { result: FileResult::refused(file, reason), judged: None, refusal_kind: Some(kind) }
            }
        }
    }

    /// Judges one log; `Err` holds the refusal's kind and message.
    fn judge(&mut self, path: &Path) -> Result<Judged, (&'static str, String)> {
        let opts = &self.opts;
        let rejected = |r: Rejection| (r.kind(), r.to_string());
        let bytes = if input::is_stdin(path) {
            vdamp_core::log::read_bounded(std::io::stdin().lock(), opts.max_bytes)
        } else {
            let meta = std::fs::metadata(path).map_err(|e| ("unreadable", format!("cannot read: {e}")))?;
            check_size(meta.len(), opts).map_err(|e| rejected(Rejection::Log(e)))?;
            std::fs::File::open(path).and_then(|f| vdamp_core::log::read_bounded(f, opts.max_bytes))
        };
        let bytes = bytes.map_err(|e| {
            match e.kind() {
                // Past the limit only in the reading (a pipe, a growing file): the size check's refusal.
                std::io::ErrorKind::FileTooLarge => match check_size(opts.max_bytes as u64 + 1, opts) {
                    Err(e) => rejected(Rejection::Log(e)),
                    Ok(()) => ("unreadable", format!("cannot read: {e}")),
                },
                _ => ("unreadable", format!("cannot read: {e}")),
            }
        })?;
        let log = read(&bytes, opts).map_err(|e| rejected(Rejection::Log(e)))?;
        let judged = self.judge.judge(&log).map_err(rejected)?;
        Ok((judged, log.samples))
    }
}

/// A judged log and the samples it was made from.
type Judged = (vdamp_core::judge::Judged, Vec<vdamp_core::Sample>);

/// Runs `vdamp check`; returns the exit code.
pub fn run(args: &CheckArgs, quiet: bool, stdout: &mut dyn std::io::Write) -> CliResult<u8> {
    let (limits_file, limits_source) = load_limits(args.limits.as_deref())?;
    if let Some(l) = args.wheelbase {
        check_wheelbase_override(l).map_err(|e| CliError::input(format!("--wheelbase {e}")))?;
    }
    let opts = args.reader.read_options()?;
    input::stdin_at_most_once(&args.logs)?;
    let method = method(&limits_file, args.method, &limits_source)?;
    let cfg = args.box_side.config();
    let mut checker = Checker::new(&limits_file, &method, args.wheelbase, opts, cfg);
    let reports = report_paths(args)?;
    check_same_car(args, &method)?;
    let mut results = Vec::new();
    let mut evaluations = Vec::new();
    let mut plotted = false;
    for (i, path) in args.logs.iter().enumerate() {
        let checked = checker.check(path);
        if let Some(out) = reports.get(i) {
            let kind = checker.method().kind();
            let ctx = report::Context {
                method: kind,
                fleet: limits_file.fleet_percentiles(kind),
                limits_source: &limits_source,
                derivation: &limits_file.derivation,
                cfg,
            };
            let series = checked.judged.as_ref().map(|(_, samples)| report::Series {
                samples,
                pitch_rate: checker.evaluator().last_pitch_rate(samples.len()),
            });
            let page = report::html(&checked.result, series.as_ref(), &ctx);
            std::fs::write(out, page)
                .map_err(|e| CliError::output(format!("{}: cannot write the report: {e}", out.display())))?;
        }
        match &checked.judged {
            Some((e, samples)) => {
                evaluations.push(*e);
                if let (Some(out), false) = (&args.plot, plotted) {
                    crate::plot::crossing(out, &input::name(path), samples, e, checker.evaluator())?;
                    plotted = true;
                }
            }
            None => {
                if !quiet {
                    let reason = checked.result.reason.as_deref().unwrap_or_default();
                    eprintln!("error: {}: {reason} (refused)", input::name(path));
                }
            }
        }
        results.push(checked.result);
    }
    let refused = results.iter().any(FileResult::is_refused);
    let same_car = if args.same_car { same_car_verdict(checker.method(), &evaluations, refused, quiet) } else { None };
    let write_err = |e: std::io::Error| CliError::output(format!("stdout: {e}"));
    match args.format {
        Format::Json => {
            let report = Report {
                schema: "vdamp-check-2",
                method: checker.method().name(),
                limits_source: &limits_source,
                results: &results,
                same_car,
            };
            let json = serde_json::to_string_pretty(&report).map_err(|e| CliError::output(e.to_string()))?;
            writeln!(stdout, "{json}").map_err(write_err)?;
        }
        Format::Text => {
            for r in &results {
                write_text(stdout, r.file.as_deref().unwrap_or_default(), r).map_err(write_err)?;
            }
            if let Some(car) = &same_car {
                write_same_car(stdout, car).map_err(write_err)?;
            }
        }
    }
    let failed = match (&same_car, args.same_car) {
        (Some(car), _) => car.verdict != "intact",
        (None, true) => false,
        (None, false) => results.iter().any(|r| !r.is_refused() && r.verdict != "intact"),
    };
    let same_car_missing = args.same_car && same_car.is_none();
    Ok(if refused || same_car_missing {
        EXIT_INPUT
    } else if failed {
        EXIT_FAIL
    } else {
        EXIT_OK
    })
}

/// Refuses `--same-car` with fewer than two logs or without the combined method.
fn check_same_car(args: &CheckArgs, method: &Method) -> CliResult<()> {
    if args.same_car && args.logs.len() < 2 {
        return Err(CliError::input("--same-car needs two or more logs of the car".to_string()));
    }
    if args.same_car && !matches!(method, Method::Combined(_)) {
        return Err(CliError::input("--same-car needs the combined method (its scores are averaged)".to_string()));
    }
    Ok(())
}

/// The same-car verdict on the judged logs, or `None` (said on stderr) when a log was refused or has no
/// combined-method score.
fn same_car_verdict(method: &Method, evaluations: &[Evaluation], refused: bool, quiet: bool) -> Option<SameCar> {
    let car = match (method, refused) {
        (Method::Combined(model), false) => vdamp_core::judge::same_car(evaluations, model),
        _ => None,
    };
    if car.is_none() && !quiet {
        let why = if refused { "a log was refused" } else { "a log has no combined-method score (no az)" };
        eprintln!("error: --same-car: {why}: no same-car verdict");
    }
    car
}

/// Where each log's report goes (empty without `--report`): the file itself for one log named `*.html` that
/// is not a directory, else `DIR/LOGNAME.html` in the directory, made if missing.
fn report_paths(args: &CheckArgs) -> CliResult<Vec<PathBuf>> {
    let Some(target) = &args.report else { return Ok(Vec::new()) };
    let is_html = target.extension().and_then(|x| x.to_str()).is_some_and(|x| x.eq_ignore_ascii_case("html"));
    if args.logs.len() == 1 && is_html && !target.is_dir() {
        return Ok(vec![target.clone()]);
    }
    if target.exists() && !target.is_dir() {
        return Err(CliError::input(format!(
            "--report {}: several logs need a directory, one report per log",
            target.display()
        )));
    }
    make_report_dir(target)?;
    let mut paths: Vec<PathBuf> = Vec::with_capacity(args.logs.len());
    for log in &args.logs {
        let stem = match log.file_stem() {
            Some(s) if log.as_os_str() != "-" => s.to_string_lossy().into_owned(),
            _ => "stdin".to_string(),
        };
        let path = target.join(format!("{stem}.html"));
        if paths.contains(&path) {
            return Err(CliError::input(format!(
                "--report {}: two logs are named {stem}; report them one at a time",
                target.display()
            )));
        }
        paths.push(path);
    }
    Ok(paths)
}

/// Makes the report directory `dir` (and its parents) where it is missing.
pub fn make_report_dir(dir: &Path) -> CliResult<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::output(format!("{}: cannot make the report directory: {e}", dir.display())))
}

/// Writes the four corners as the car is seen from above, front at the top: each corner's state, and a
/// failing axle's side evidence as the probability that the corner is the worn one.
fn write_corners(out: &mut dyn std::io::Write, corners: &Corners) -> std::io::Result<()> {
    let cell = |name: &str, c: &CornerResult| {
        let state = match c.state {
            CornerState::Pass => "pass".to_string(),
            CornerState::Fail => "FAIL".to_string(),
            CornerState::Partner => "partner".to_string(),
        };
        match (c.state, c.worn_probability) {
            (CornerState::Pass, _) | (_, None) => format!("{name} {state}"),
            (_, Some(p)) => format!("{name} {state} ({:.0} %)", 100.0 * p),
        }
    };
    writeln!(out, "  corners, seen from above (front at the top; % = the side evidence that it is the worn one):")?;
    writeln!(out, "    {:<18} {}", cell("FL", &corners.fl), cell("FR", &corners.fr))?;
    writeln!(out, "    {:<18} {}", cell("RL", &corners.rl), cell("RR", &corners.rr))?;
    if corners.as_array().iter().any(|c| c.state == CornerState::Partner) {
        writeln!(out, "  partner: its axle fails and the roll names the other corner; it may be worn too (absorbers are replaced in pairs)")?;
    }
    Ok(())
}

/// Writes the same-car verdict after the logs' reports.
fn write_same_car(out: &mut dyn std::io::Write, car: &SameCar) -> std::io::Result<()> {
    writeln!(out, "the same car, {} crossings: {}", car.crossings, car.verdict)?;
    writeln!(
        out,
        "  axle  mean score  threshold  result  damping left (estimate, 90 % range of the sweep's same-car pairs)"
    )?;
    for (name, a) in [("front", &car.front), ("rear", &car.rear)] {
        let result = if a.pass { "pass" } else { "FAIL" };
        let damping = a.damping_left.map_or_else(
            || "–".to_string(),
            |d| format!("{:.0} % ({:.0}–{:.0} %)", 100.0 * d[1], 100.0 * d[0], 100.0 * d[2]),
        );
        writeln!(out, "  {name:<5} {:>10.2} {:>10.2}  {result:<6}  {damping}", a.score, 0.0)?;
    }
    write_corners(out, &car.corners)
}

/// Writes the text report of one log, headed `LABEL: VERDICT`.
pub fn write_text(out: &mut dyn std::io::Write, label: &str, r: &FileResult) -> std::io::Result<()> {
    writeln!(out, "{label}: {}", r.verdict)?;
    if let Some(reason) = &r.reason {
        return writeln!(out, "  {reason}");
    }
    if let (Some(e), Some(speed)) = (&r.evaluation, r.speed_kmh) {
        writeln!(
            out,
            "  speed {speed:.1} km/h; front axle at {:.2} s, rear axle at {:.2} s",
            e.instants.front_axle_s, e.instants.rear_axle_s
        )?;
        // The value that decides first: the combined method's score against its threshold 0, or the paper's K
        // against its limit; the paper's K follows in columns of its own under the combined method.
        let combined = e.front.score.is_some() && e.rear.score.is_some();
        if combined {
            writeln!(out, "  axle     score  threshold  result  paper's K  its limit")?;
        } else {
            writeln!(out, "  axle   paper's K  its limit  result")?;
        }
        for (name, a) in [("front", &e.front), ("rear", &e.rear)] {
            let result = if a.pass { "pass" } else { "FAIL" };
            match a.score {
                Some(score) if combined => {
                    writeln!(
                        out,
                        "  {name:<5} {score:>8.2} {:>10.2}  {result:<6} {:>9.1} {:>10.1}",
                        0.0, a.k, a.limit
                    )?;
                }
                _ => writeln!(out, "  {name:<5} {:>10.1} {:>10.1}  {result}", a.k, a.limit)?,
            }
        }
        if let (Some(f), Some(r)) = (e.front.damping_left, e.rear.damping_left) {
            let pct = |d: [f64; 3]| format!("{:.0} % ({:.0}–{:.0} %)", 100.0 * d[1], 100.0 * d[0], 100.0 * d[2]);
            writeln!(
                out,
                "  damping left (estimate, 90 % range of the sweep's axles): front {}, rear {}",
                pct(f),
                pct(r)
            )?;
        }
        write_corners(out, &e.corners)?;
    }
    for w in &r.warnings {
        writeln!(out, "  warning: {w}")?;
    }
    Ok(())
}

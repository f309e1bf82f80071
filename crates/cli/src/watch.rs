//! `vdamp watch`: judge cars from a live stream, each the moment its crossing is complete.
//!
//! The input is read line by line as it arrives (stdin, a pipe, or a file that is appended to) through the
//! core's line reader ([`vdamp_core::log::stream::LineReader`]) into its streaming evaluator
//! ([`StreamingEvaluator`]). A stream holds one car after another, each as a log file holds it: optional
//! `# key: value` comment lines, a header, data rows at 100 Hz. **A new car starts** at a comment line that
//! follows data rows, or at a repeat of the header line; `cat a.csv b.csv | vdamp watch` judges two cars. A car's
//! verdict is printed as soon as its samples complete the crossing; the car's remaining rows (driving on) are
//! read for errors but not judged again. A car whose rows end (at the next car, or the end of the stream) before
//! the crossing is complete is judged on what it holds, as `vdamp check` judges a log that ends there.
//!
//! Unlike `vdamp check`, a stream is not resampled (it must be at 100 Hz) and its `speed` column is not used
//! (a warning says so). Without `--follow` the input is read to its end; with it a file is read on at its end,
//! polled every 50 ms, until interrupted.
//!
//! With `--report DIR` each car's inspection report (as `vdamp check --report` writes it) is written to
//! `DIR/STEM-car-NNNN.html` (`STEM` the input's file stem, `stdin` for stdin) as soon as its verdict is given.
//!
//! Text output is `check`'s per log, headed `FILE car N: VERDICT`. JSON lines (`--format jsonl`): one object per
//! car, `schema` (`vdamp-watch-1`), `car` (1-based), `row` (the car's first line), `decided_row` (the line at
//! which the verdict was reached: the sample that completed the crossing, or the car's last line), then the
//! fields of `vdamp check --format json`'s per-log object (`file`, `verdict`, `reason`, `speed_kmh`, `front`,
//! `rear`, `instants`, ..., `warnings`).

use std::io::Read as _;
use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, ValueEnum};
use serde::Serialize;
use vdamp_core::criterion::{CriterionConfig, Evaluation, Limits, Refusal};
use vdamp_core::evaluator::{Evaluator, Method, StreamingEvaluator};
use vdamp_core::judge::{check_wheelbase_override, warnings_of, Record, EVALUATOR_CAPACITY};
use vdamp_core::log::stream::{Line, LineReader, Step, MAX_LINE_BYTES};
use vdamp_core::log::LogError;
use vdamp_core::sample::Sample;

use crate::check::{load_limits, method, BoxSide, MethodArg};
use crate::error::{CliError, CliResult, EXIT_FAIL, EXIT_INPUT, EXIT_OK};
use crate::input::{self, ReaderArgs};

/// How often a followed file is polled at its end.
const POLL: Duration = Duration::from_millis(50);

/// The warning of a car whose log has a `speed` column.
const SPEED_UNUSED_WARNING: &str =
    "the speed column is not used when streaming: speed is the wheelbase over the time between the axles";

/// Output format of `vdamp watch`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// `vdamp check`'s text per car.
    Text,
    /// One JSON object per car and line (schema `vdamp-watch-1`).
    Jsonl,
}

/// Arguments of `vdamp watch`.
#[derive(Debug, Args)]
pub struct WatchArgs {
    /// The stream: `-` (stdin, the default) or a file, read to its end (with --follow: on, as it grows).
    #[arg(value_name = "FILE|-", default_value = "-")]
    pub input: PathBuf,
    /// Keep reading the file at its end, as `tail -f` (polled every 50 ms), until interrupted.
    #[arg(long, short)]
    pub follow: bool,
    /// Limit values (JSON with `front` and `rear`); default: the compiled-in fixtures/limits/default.json.
    /// `builtin:service` is the compiled-in service calibration, which also finds single worn absorbers
    /// and partial oil loss at a lower specificity (see the README's Accuracy).
    #[arg(long, value_name = "FILE.json")]
    pub limits: Option<PathBuf>,
    /// Wheelbase in m, for cars without `# wheelbase_m` (overrides the stream's values).
    #[arg(long)]
    pub wheelbase: Option<f64>,
    /// Another logger's layout.
    #[command(flatten)]
    pub reader: ReaderArgs,
    /// Method: `combined` or `paper_esd`; default: the limits file's.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Side of the car the box sits on: `left` (left-hand drive) or `right`.
    #[arg(long, value_enum, default_value = "left")]
    pub box_side: BoxSide,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Write each car's inspection report (one self-contained HTML page, as `vdamp check --report`) into
    /// this directory as `STEM-car-NNNN.html`, the moment its verdict is given.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
}

/// Where and how the cars' reports are written.
struct Reports<'a> {
    dir: PathBuf,
    stem: String,
    context: vdamp_core::report::Context<'a>,
    /// Judges a finished car's samples again for the report's pitch-rate chart (the stream keeps none).
    evaluator: Evaluator,
    /// The current car's samples.
    samples: Vec<Sample>,
    /// The current car's wheelbase.
    wheelbase: f64,
}

/// One line of `--format jsonl`.
#[derive(Debug, Serialize)]
struct CarLine<'a> {
    schema: &'static str,
    car: usize,
    row: usize,
    decided_row: usize,
    #[serde(flatten)]
    record: &'a Record,
}

/// Where a car is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum CarState {
    /// Before its header.
    Reading,
    /// Its samples go to the evaluator.
    Judging,
    /// Its verdict was given.
    Done,
    /// It was refused; its other lines are not read.
    Refused,
}

#[derive(Debug)]
struct Car {
    number: usize,
    row: usize,
    state: CarState,
    has_az: bool,
    has_speed: bool,
}

/// The stream's cars, judged one after another.
struct Watcher<'a> {
    reader: LineReader,
    name: String,
    limits: Limits,
    method: Method,
    cfg: CriterionConfig,
    wheelbase: Option<f64>,
    /// The evaluator and the wheelbase it was set up for (the next car with that wheelbase reuses it).
    evaluator: Option<(f64, StreamingEvaluator)>,
    car: Option<Car>,
    cars: usize,
    failed: bool,
    refused: bool,
    format: Format,
    quiet: bool,
    out: &'a mut dyn std::io::Write,
    reports: Option<Reports<'a>>,
}

impl Watcher<'_> {
    /// Reads one line.
    fn line(&mut self, bytes: &[u8]) -> CliResult<()> {
        let step = self.reader.push_line(bytes);
        self.step(step)
    }

    fn step(&mut self, step: Step) -> CliResult<()> {
        if let Some(end) = step.ended {
            let row = self.reader.row().saturating_sub(1);
            self.end_car(end, row)?;
        }
        if step.starts_log {
            self.cars += 1;
            let row = self.reader.log_row();
            self.car = Some(Car { number: self.cars, row, state: CarState::Reading, has_az: false, has_speed: false });
        }
        match step.line {
            Ok(Line::Header) => self.header(),
            Ok(Line::Sample { sample, .. }) => {
                let Some(car) = self.car.as_ref().filter(|c| c.state == CarState::Judging) else {
                    return Ok(());
                };
                // As many as the evaluator holds: a car driving on is not kept for ever.
                if let Some(r) = self.reports.as_mut().filter(|r| r.samples.len() < EVALUATOR_CAPACITY) {
                    r.samples.push(sample);
                }
                let has_az = car.has_az;
                let pushed = self.evaluator.as_mut().and_then(|(_, e)| e.push(sample));
                match pushed {
                    Some(result) => {
                        let row = self.reader.row();
                        self.judged(&result, has_az, row)
                    }
                    None => Ok(()),
                }
            }
            Ok(Line::Comment | Line::Skipped) => Ok(()),
            Err(e) => self.error(&e),
        }
    }

    /// The current car's header: set up its evaluator, or refuse it without a wheelbase.
    fn header(&mut self) -> CliResult<()> {
        let wheelbase = match self.reader.meta().wheelbase(self.wheelbase) {
            Ok(l) => l,
            Err(e) => return self.error(&e),
        };
        let (present, has_speed) = (self.reader.present(), self.reader.has_speed());
        match &mut self.evaluator {
            Some((l, evaluator)) if *l == wheelbase => evaluator.reset(),
            slot => {
                let mut evaluator = StreamingEvaluator::new(self.cfg, self.limits, wheelbase, EVALUATOR_CAPACITY);
                evaluator.set_method(self.method.clone());
                *slot = Some((wheelbase, evaluator));
            }
        }
        if let Some(car) = &mut self.car {
            car.state = CarState::Judging;
            car.has_az = present[2];
            car.has_speed = has_speed;
        }
        if let Some(r) = &mut self.reports {
            r.samples.clear();
            r.wheelbase = wheelbase;
        }
        Ok(())
    }

    /// A line's error: the current car is refused, or (after its verdict) warned of.
    fn error(&mut self, e: &LogError) -> CliResult<()> {
        let Some(car) = &self.car else { return Ok(()) };
        if car.state == CarState::Refused {
            return Ok(());
        }
        if car.state == CarState::Done {
            if !self.quiet {
                eprintln!(
                    "warning: {} car {}: {e} (after its verdict; the rest of its rows are not read)",
                    self.name, car.number
                );
            }
            return Ok(());
        }
        let row = self.reader.row();
        self.refuse(e.to_string(), row)
    }

    /// The current car ended at `row`, as `end` says (the reader's error for a log without rows).
    fn end_car(&mut self, end: Result<(), LogError>, row: usize) -> CliResult<()> {
        let Some(car) = &self.car else { return Ok(()) };
        match (car.state, end) {
            (CarState::Done | CarState::Refused, _) | (CarState::Reading, Ok(())) => Ok(()),
            (_, Err(e)) => self.refuse(e.to_string(), row),
            (CarState::Judging, Ok(())) => {
                let has_az = car.has_az;
                match self.evaluator.as_mut().and_then(|(_, e)| e.finish()) {
                    Some(result) => self.judged(&result, has_az, row),
                    None => Ok(()),
                }
            }
        }
    }

    /// The evaluator's verdict or refusal on the current car, reached at `row`.
    fn judged(&mut self, result: &Result<Evaluation, Refusal>, has_az: bool, row: usize) -> CliResult<()> {
        let file = Some(self.name.clone());
        let record = match result {
            Ok(evaluation) => {
                let mut record = Record::judged(file, evaluation, &warnings_of(evaluation, has_az));
                if self.car.as_ref().is_some_and(|c| c.has_speed) {
                    record.warnings.push(SPEED_UNUSED_WARNING.to_string());
                }
                record
            }
            Err(refusal) => return self.refuse(refusal.to_string(), row),
        };
        self.emit(&record, row)
    }

    /// Refuses the current car for `reason`, at `row`.
    fn refuse(&mut self, reason: String, row: usize) -> CliResult<()> {
        if let (false, Some(car)) = (self.quiet, &self.car) {
            eprintln!("error: {} car {}: {reason} (refused)", self.name, car.number);
        }
        self.emit(&Record::refused(Some(self.name.clone()), reason), row)
    }

    /// Prints the current car's record (and flushes), and marks the car done.
    fn emit(&mut self, record: &Record, decided_row: usize) -> CliResult<()> {
        let Some(car) = &mut self.car else { return Ok(()) };
        car.state = if record.is_refused() { CarState::Refused } else { CarState::Done };
        if record.is_refused() {
            self.refused = true;
        } else if record.verdict != "intact" {
            self.failed = true;
        }
        if let Some(r) = &mut self.reports {
            let path = r.dir.join(format!("{}-car-{:04}.html", r.stem, car.number));
            // The stream keeps no samples: a judged car's are judged again for the pitch-rate chart.
            let judged = !record.is_refused() && r.evaluator.evaluate(&r.samples, r.wheelbase).is_ok();
            let pitch_rate = r.evaluator.last_pitch_rate(r.samples.len());
            let series = judged.then_some(vdamp_core::report::Series { samples: &r.samples, pitch_rate });
            let page = vdamp_core::report::html(record, series.as_ref(), &r.context);
            std::fs::write(&path, page)
                .map_err(|e| CliError::output(format!("{}: cannot write the report: {e}", path.display())))?;
        }
        let write_err = |e: std::io::Error| CliError::output(format!("stdout: {e}"));
        match self.format {
            Format::Text => {
                let label = format!("{} car {}", self.name, car.number);
                crate::check::write_text(self.out, &label, record).map_err(write_err)?;
            }
            Format::Jsonl => {
                let line = CarLine { schema: "vdamp-watch-1", car: car.number, row: car.row, decided_row, record };
                let json = serde_json::to_string(&line).map_err(|e| CliError::output(e.to_string()))?;
                writeln!(self.out, "{json}").map_err(write_err)?;
            }
        }
        self.out.flush().map_err(write_err)
    }

    /// The stream has ended.
    fn finish(&mut self) -> CliResult<()> {
        if let Some(end) = self.reader.finish() {
            if self.car.is_none() {
                self.cars += 1;
                self.car = Some(Car { number: 1, row: 1, state: CarState::Reading, has_az: false, has_speed: false });
            }
            let row = self.reader.row();
            self.end_car(end, row)?;
        }
        Ok(())
    }
}

/// The input: stdin or a file.
enum Source {
    Stdin(std::io::StdinLock<'static>),
    File(std::fs::File),
}

impl Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Source::Stdin(s) => s.read(buf),
            Source::File(f) => f.read(buf),
        }
    }
}

/// Splits bytes into lines for `watcher`, holding at most [`MAX_LINE_BYTES`] of an unfinished line.
#[derive(Default)]
struct Lines {
    pending: Vec<u8>,
    /// Bytes of an overlong line so far, which are not kept.
    overlong: Option<usize>,
}

impl Lines {
    fn feed(&mut self, mut bytes: &[u8], watcher: &mut Watcher<'_>) -> CliResult<()> {
        while !bytes.is_empty() {
            let (part, rest, complete) = match bytes.iter().position(|&b| b == b'\n') {
                Some(i) => (&bytes[..i], &bytes[i + 1..], true),
                None => (bytes, &[][..], false),
            };
            bytes = rest;
            if let Some(len) = &mut self.overlong {
                *len += part.len();
            } else if self.pending.len() + part.len() > MAX_LINE_BYTES {
                self.overlong = Some(self.pending.len() + part.len());
                self.pending.clear();
            } else {
                self.pending.extend_from_slice(part);
            }
            if complete {
                self.end_line(watcher)?;
            }
        }
        Ok(())
    }

    /// The line so far is complete.
    fn end_line(&mut self, watcher: &mut Watcher<'_>) -> CliResult<()> {
        if let Some(len) = self.overlong.take() {
            let step = watcher.reader.push_overlong_line(len);
            return watcher.step(step);
        }
        let result = watcher.line(&self.pending);
        self.pending.clear();
        result
    }

    /// The input ended: a last line without `\n` is a line.
    fn finish(&mut self, watcher: &mut Watcher<'_>) -> CliResult<()> {
        if !self.pending.is_empty() || self.overlong.is_some() {
            self.end_line(watcher)?;
        }
        Ok(())
    }
}

/// The report sink of `--report DIR` (`None` without it): the directory made, the stem of the input's name.
fn reports<'a>(
    args: &WatchArgs,
    limits_file: &'a vdamp_core::sweep::limits::LimitsInput,
    limits_source: &'a str,
    method: &Method,
    cfg: CriterionConfig,
) -> CliResult<Option<Reports<'a>>> {
    Ok(match &args.report {
        None => None,
        Some(dir) => {
            if dir.exists() && !dir.is_dir() {
                return Err(CliError::input(format!(
                    "--report {}: a stream needs a directory, one report per car",
                    dir.display()
                )));
            }
            crate::check::make_report_dir(dir)?;
            let stem = match args.input.file_stem() {
                Some(s) if !input::is_stdin(&args.input) => s.to_string_lossy().into_owned(),
                _ => "stdin".to_string(),
            };
            let mut evaluator = Evaluator::new(cfg, limits_file.limits(), EVALUATOR_CAPACITY);
            evaluator.set_method(method.clone());
            let kind = method.kind();
            Some(Reports {
                dir: dir.clone(),
                stem,
                context: vdamp_core::report::Context {
                    method: kind,
                    fleet: limits_file.fleet_percentiles(kind),
                    limits_source,
                    derivation: &limits_file.derivation,
                    cfg,
                },
                evaluator,
                samples: Vec::new(),
                wheelbase: 0.0,
            })
        }
    })
}

/// Runs `vdamp watch`; returns the exit code.
pub fn run(args: &WatchArgs, quiet: bool, stdout: &mut dyn std::io::Write) -> CliResult<u8> {
    let (limits_file, limits_source) = load_limits(args.limits.as_deref())?;
    if let Some(l) = args.wheelbase {
        check_wheelbase_override(l).map_err(|e| CliError::input(format!("--wheelbase {e}")))?;
    }
    let opts = args.reader.read_options()?;
    let method = method(&limits_file, args.method, &limits_source)?;
    let name = input::name(&args.input);
    let mut source = if input::is_stdin(&args.input) {
        if args.follow {
            return Err(CliError::input("--follow needs a file: stdin is read until it ends"));
        }
        Source::Stdin(std::io::stdin().lock())
    } else {
        Source::File(
            std::fs::File::open(&args.input).map_err(|e| CliError::input(format!("{name}: cannot read: {e}")))?,
        )
    };
    let reader = LineReader::new(opts).map_err(|e| CliError::input(format!("--columns: {e}")))?;
    let cfg = args.box_side.config();
    let reports = reports(args, &limits_file, &limits_source, &method, cfg)?;
    let mut watcher = Watcher {
        reader,
        name: name.clone(),
        limits: limits_file.limits(),
        method,
        cfg,
        wheelbase: args.wheelbase,
        evaluator: None,
        car: None,
        cars: 0,
        failed: false,
        refused: false,
        format: args.format,
        quiet,
        out: stdout,
        reports,
    };
    let mut lines = Lines::default();
    let mut buf = vec![0_u8; 1 << 16];
    let mut position: u64 = 0;
    loop {
        match source.read(&mut buf) {
            Ok(0) => {
                let Source::File(file) = &source else { break };
                if !args.follow {
                    break;
                }
                if file.metadata().is_ok_and(|m| m.len() < position) {
                    return Err(CliError::input(format!(
                        "{name}: the file is shorter than the {position} bytes read: it was truncated or replaced; \
                         --follow reads a file that is only appended to"
                    )));
                }
                std::thread::sleep(POLL);
            }
            Ok(n) => {
                position += n as u64;
                lines.feed(&buf[..n], &mut watcher)?;
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(CliError::input(format!("{name}: cannot read: {e}"))),
        }
    }
    lines.finish(&mut watcher)?;
    watcher.finish()?;
    Ok(if watcher.refused {
        EXIT_INPUT
    } else if watcher.failed {
        EXIT_FAIL
    } else {
        EXIT_OK
    })
}

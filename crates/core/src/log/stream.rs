//! A stream of logs read line by line as the lines arrive (a pipe, a growing file), for the streaming
//! evaluator: the reader's rules applied to each line at once, with the row and column of a fault.
//!
//! A stream holds one log after another, each as a file holds it: optional comment lines, a header, data rows.
//! A log ends where the next one starts: at a comment line after its data rows, or at a repeat of its header
//! line. After an error the rest of that log is skipped up to the next one.
//!
//! The rules are the reader's ([`read`](super::read::read)) except where they need the whole log: a stream is
//! not resampled, so it must be at 100 Hz (a declared `# sample_rate_hz` within 1 %, every interval 0.01 s
//! ± 10 %, the first one included); the gyro is clipped at [`SATURATION_RUN`] equal samples at or above
//! [`SATURATION_MIN_RAD_S`] (the file reader asks for them to be the column's maximum, which a stream cannot
//! know). The core does no I/O: the caller splits the bytes into lines.

use alloc::borrow::ToOwned;
use alloc::string::String;

use super::read::{file_names, parse_meta, Layout, ReadOptions, RATE_TOLERANCE, SATURATION_MIN_RAD_S, SATURATION_RUN};
use super::rules::{interval_fault, SampleFault};
use super::{LogError, LogErrorKind, LogMeta};
use crate::sample::{Sample, SAMPLE_RATE_HZ};

/// Longest line a stream may have, bytes; a longer one is refused ([`LogErrorKind::LineTooLong`]) and the
/// caller need not hold more of it.
pub const MAX_LINE_BYTES: usize = 1 << 16;

/// The interval of a 100 Hz stream, s.
const INTERVAL_S: f64 = 1.0 / SAMPLE_RATE_HZ;

/// Where the reader is in the stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// Nothing but blank lines yet.
    Start,
    /// In a log's comment lines, before its header.
    Preamble,
    /// In a log's data rows.
    Data,
    /// A log that failed before its header: skipping to its header, then [`State::SkipData`].
    SkipPreamble,
    /// A log that failed: skipping its rows up to the next log.
    SkipData,
    /// The stream has ended ([`LineReader::finish`]).
    Done,
}

/// What a line was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Line {
    /// A blank line, or a line of a log that failed, skipped up to the next log.
    Skipped,
    /// A comment line (`# key: value`).
    Comment,
    /// The header: the log's metadata ([`LineReader::meta`]) and channels ([`LineReader::present`]) are
    /// complete.
    Header,
    /// A data row, as a sample in SI units (absent channels NaN), and the speed column's value, m/s.
    Sample {
        /// The sample.
        sample: Sample,
        /// The `speed` column's value, when the header has one.
        speed_mps: Option<f64>,
    },
}

/// The outcome of one line.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// A log ended before this line (which starts the next one), and had not failed: `Ok` when it held a
    /// header and at least two rows, otherwise the error the file reader would give such a log.
    pub ended: Option<Result<(), LogError>>,
    /// The line is the first of a log (a comment or header after another log's rows, or the stream's first).
    pub starts_log: bool,
    /// The line, or what is wrong with it (the log it belongs to fails; its other lines are skipped).
    pub line: Result<Line, LogError>,
}

impl Step {
    fn skipped() -> Self {
        Self { ended: None, starts_log: false, line: Ok(Line::Skipped) }
    }
}

/// Reads a stream of logs line by line; see the [module](self).
#[derive(Clone, Debug)]
pub struct LineReader {
    opts: ReadOptions,
    state: State,
    /// 1-based number of the last line, and the byte offset after it.
    row: usize,
    offset: usize,
    /// The current log: its first row, metadata, header and rows so far.
    log_row: usize,
    meta: LogMeta,
    seen: [bool; 4],
    rate_row: usize,
    layout: Option<Layout>,
    header_line: Option<String>,
    header_row: usize,
    rows: usize,
    first_data_row: usize,
    prev_t: f64,
    /// Per gyro column: the last |value|, how many samples in a row had it, and the row of the first.
    gyro_run: [(f64, usize, usize); 3],
}

impl LineReader {
    /// A reader of streams in the layout `opts` describes (`max_bytes` is not used: a stream has no end to
    /// bound, its lines have [`MAX_LINE_BYTES`]).
    ///
    /// # Errors
    /// An invalid column mapping ([`ReadOptions::parse_columns`]).
    pub fn new(opts: ReadOptions) -> Result<Self, LogError> {
        file_names(&opts.columns)?;
        Ok(Self {
            opts,
            state: State::Start,
            row: 0,
            offset: 0,
            log_row: 0,
            meta: LogMeta::default(),
            seen: [false; 4],
            rate_row: 0,
            layout: None,
            header_line: None,
            header_row: 0,
            rows: 0,
            first_data_row: 0,
            prev_t: f64::NAN,
            gyro_run: [(0.0, 0, 0); 3],
        })
    }

    /// The current log's metadata (complete once its header was read).
    pub fn meta(&self) -> &LogMeta {
        &self.meta
    }

    /// Which of the six channels the current log's header has (all false before it).
    pub fn present(&self) -> [bool; 6] {
        let mut p = [false; 6];
        if let Some(layout) = &self.layout {
            p.copy_from_slice(&layout.present[1..7]);
        }
        p
    }

    /// Whether the current log's header has a `speed` column.
    pub fn has_speed(&self) -> bool {
        self.layout.as_ref().is_some_and(|l| l.present[7])
    }

    /// 1-based number of the last line read.
    pub fn row(&self) -> usize {
        self.row
    }

    /// 1-based row of the current log's first line.
    pub fn log_row(&self) -> usize {
        self.log_row
    }

    /// Data rows of the current log so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Reads the next line, without its `\n` (a trailing `\r` is dropped).
    pub fn push_line(&mut self, line: &[u8]) -> Step {
        self.row += 1;
        let row = self.row;
        let start = self.offset;
        self.offset += line.len() + 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let (line, start) = match line.strip_prefix("\u{feff}".as_bytes()) {
            Some(rest) if start == 0 => (rest, 3),
            _ => (line, start),
        };
        let skipping = matches!(self.state, State::SkipPreamble | State::SkipData | State::Done);
        let text = match check_line(line, start) {
            Ok(text) => text,
            Err(_) if skipping => return Step::skipped(),
            Err(kind) => {
                let starts_log = self.state == State::Start;
                if starts_log {
                    self.begin(row);
                }
                return self.fail(None, starts_log, LogError::new(row, kind));
            }
        };
        let trimmed = text.trim();
        if trimmed.is_empty() || self.state == State::Done {
            return Step::skipped();
        }
        let comment = trimmed.strip_prefix('#');
        let repeats_header = comment.is_none() && self.header_line.as_deref() == Some(trimmed);
        let mut ended = None;
        let starts_log = match self.state {
            State::Start => true,
            State::Data | State::SkipData if comment.is_some() || repeats_header => {
                if self.state == State::Data {
                    ended = Some(self.end_check());
                }
                true
            }
            _ => false,
        };
        if starts_log {
            self.begin(row);
        }
        let line = match (self.state, comment) {
            (State::Preamble, Some(comment)) => {
                match parse_meta(&mut self.meta, &mut self.seen, &mut self.rate_row, row, comment) {
                    Ok(()) => Line::Comment,
                    Err(e) => return self.fail(ended, starts_log, e),
                }
            }
            (State::SkipPreamble, None) => {
                self.header_line = Some(trimmed.to_owned());
                self.state = State::SkipData;
                Line::Skipped
            }
            (State::Preamble, None) => {
                self.header_line = Some(trimmed.to_owned());
                match self.header(text, row) {
                    Ok(()) => Line::Header,
                    Err(e) => return self.fail(ended, starts_log, e),
                }
            }
            (State::Data, _) => match self.data_row(text, row) {
                Ok(line) => line,
                Err(e) => return self.fail(ended, starts_log, e),
            },
            _ => Line::Skipped,
        };
        Step { ended, starts_log, line: Ok(line) }
    }

    /// A line longer than [`MAX_LINE_BYTES`] (`len` bytes), which the caller did not keep: the current log
    /// fails with [`LogErrorKind::LineTooLong`] (a line of a failed log is skipped).
    pub fn push_overlong_line(&mut self, len: usize) -> Step {
        self.row += 1;
        self.offset += len + 1;
        match self.state {
            State::SkipPreamble | State::SkipData | State::Done => Step::skipped(),
            _ => {
                let starts_log = self.state == State::Start;
                if starts_log {
                    self.begin(self.row);
                }
                let e = LogError::new(self.row, LogErrorKind::LineTooLong { max: MAX_LINE_BYTES });
                self.fail(None, starts_log, e)
            }
        }
    }

    /// The stream has ended: the end of its last log, as [`Step::ended`] (`None` when that log failed already,
    /// or for a second call). A stream of blank lines only is an empty log.
    pub fn finish(&mut self) -> Option<Result<(), LogError>> {
        let end = match self.state {
            State::Start => Some(Err(LogError::new(1, LogErrorKind::Empty))),
            State::Preamble | State::Data => Some(self.end_check()),
            State::SkipPreamble | State::SkipData | State::Done => None,
        };
        self.state = State::Done;
        end
    }

    /// Starts a log at `row`.
    fn begin(&mut self, row: usize) {
        self.state = State::Preamble;
        self.log_row = row;
        self.meta = LogMeta::default();
        self.seen = [false; 4];
        self.rate_row = 0;
        self.layout = None;
        self.header_line = None;
        self.header_row = 0;
        self.rows = 0;
        self.first_data_row = 0;
        self.prev_t = f64::NAN;
        self.gyro_run = [(0.0, 0, 0); 3];
    }

    /// The current log fails with `e`: its other lines are skipped.
    fn fail(&mut self, ended: Option<Result<(), LogError>>, starts_log: bool, e: LogError) -> Step {
        // A log that failed at or after its header skips its rows; before it, the rest of its comments too.
        self.state = match self.state {
            State::Start | State::Preamble if self.header_line.is_none() => State::SkipPreamble,
            _ => State::SkipData,
        };
        Step { ended, starts_log, line: Err(e) }
    }

    /// How the current (not failed) log may end: with a header and two rows or more.
    fn end_check(&self) -> Result<(), LogError> {
        match (self.state, self.rows) {
            (State::Preamble, _) => Err(LogError::new(self.log_row, LogErrorKind::Empty)),
            (_, 0) => Err(LogError::new(self.header_row, LogErrorKind::HeaderOnly)),
            (_, 1) => Err(LogError::new(self.first_data_row, LogErrorKind::TooFewRows { rows: 1 })),
            _ => Ok(()),
        }
    }

    /// Reads the header line `text` at `row`.
    fn header(&mut self, text: &str, row: usize) -> Result<(), LogError> {
        let names = file_names(&self.opts.columns)?;
        let layout = Layout::new(&self.opts, &names, text, row)?;
        if let Some(declared) = self.meta.sample_rate_hz {
            if (declared - SAMPLE_RATE_HZ).abs() > RATE_TOLERANCE * SAMPLE_RATE_HZ {
                return Err(LogError::new(self.rate_row, LogErrorKind::StreamRate { declared_hz: declared }));
            }
        }
        self.layout = Some(layout);
        self.header_row = row;
        self.state = State::Data;
        Ok(())
    }

    /// Reads the data row `text` at `row`.
    fn data_row(&mut self, text: &str, row: usize) -> Result<Line, LogError> {
        let Some(layout) = &self.layout else {
            return Err(LogError::new(row, LogErrorKind::Empty));
        };
        let v = layout.parse_row(row, text)?;
        let t = v[0];
        if self.rows > 0 {
            let prev = self.prev_t;
            if !(t > prev) {
                return Err(layout.at_t(LogError::new(row, LogErrorKind::NonMonotonicTime { prev, t })));
            }
            let dt = t - prev;
            let kind = match interval_fault(dt, INTERVAL_S) {
                Some(_) if self.rows == 1 => {
                    let fits = |rate: f64| interval_fault(1.0 / rate, INTERVAL_S).is_none();
                    Some(LogErrorKind::StreamInterval {
                        interval_s: dt,
                        hint: self.opts.time_unit.suggest(1.0 / dt, fits),
                    })
                }
                Some(SampleFault::Gap { interval_s, expected_s }) => Some(LogErrorKind::Gap { interval_s, expected_s }),
                Some(SampleFault::Irregular { interval_s, expected_s }) => {
                    Some(LogErrorKind::IrregularTime { interval_s, expected_s })
                }
                _ => None,
            };
            if let Some(kind) = kind {
                return Err(layout.at_t(LogError::new(row, kind)));
            }
        }
        for (i, run) in self.gyro_run.iter_mut().enumerate() {
            let slot = 4 + i;
            if !layout.present[slot] {
                continue;
            }
            let value = v[slot].abs();
            if value >= SATURATION_MIN_RAD_S && value == run.0 {
                run.1 += 1;
            } else {
                *run = (value, 1, row);
            }
            if run.1 == SATURATION_RUN {
                let (col, name) = layout.column_of(slot);
                let kind = LogErrorKind::SaturatedGyro { value_rad_s: value, run: SATURATION_RUN };
                return Err(LogError::new(run.2, kind).at(col, name));
            }
        }
        if self.rows == 0 {
            self.first_data_row = row;
        }
        self.rows += 1;
        self.prev_t = t;
        let sample = Sample { t, ax: v[1], ay: v[2], az: v[3], wx: v[4], wy: v[5], wz: v[6] };
        Ok(Line::Sample { sample, speed_mps: layout.present[7].then_some(v[7]) })
    }
}

/// The line as text, or the reader's [`LogErrorKind::Binary`] at its first byte that is not UTF-8 or a control
/// character other than tab; `start` is the line's byte offset in the stream.
fn check_line(line: &[u8], start: usize) -> Result<&str, LogErrorKind> {
    let control = line.iter().position(|&b| (b < 0x20 && b != b'\t') || b == 0x7f);
    let bad = match core::str::from_utf8(line) {
        Ok(text) if control.is_none() => return Ok(text),
        Ok(_) => control,
        Err(e) => Some(control.map_or(e.valid_up_to(), |c| c.min(e.valid_up_to()))),
    };
    let at = bad.unwrap_or(0);
    Err(LogErrorKind::Binary { offset: start + at, byte: line.get(at).copied().unwrap_or(0) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::read::TimeUnit;
    use alloc::vec::Vec;

    fn lines(reader: &mut LineReader, text: &str) -> Vec<Step> {
        text.split('\n').map(|l| reader.push_line(l.as_bytes())).collect()
    }

    fn samples(steps: &[Step]) -> usize {
        steps.iter().filter(|s| matches!(s.line, Ok(Line::Sample { .. }))).count()
    }

    #[test]
    fn reads_two_logs_one_after_the_other() {
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let text =
            "# wheelbase_m: 2.7\nt,wy,az\n0,0.1,9.8\n0.01,0.2,9.8\n# wheelbase_m: 2.8\nt,wy,az\n5,0,9.8\n5.01,0,9.8";
        let steps = lines(&mut r, text);
        assert_eq!((steps[0].starts_log, &steps[0].line), (true, &Ok(Line::Comment)));
        assert_eq!((steps[1].starts_log, &steps[1].line), (false, &Ok(Line::Header)));
        assert!(
            matches!(steps[3].line, Ok(Line::Sample { sample, speed_mps: None }) if sample.wy == 0.2 && sample.ax.is_nan())
        );
        assert_eq!(steps[4].ended, Some(Ok(())));
        assert_eq!((steps[4].starts_log, &steps[4].line), (true, &Ok(Line::Comment)));
        assert_eq!(r.meta().wheelbase_m, Some(2.8));
        assert_eq!(r.present(), [false, false, true, false, true, false]);
        assert_eq!(samples(&steps), 4, "the second log's time may restart");
        assert_eq!(r.finish(), Some(Ok(())));
        assert_eq!(r.finish(), None);
    }

    #[test]
    fn a_repeated_header_starts_a_log_and_short_logs_end_as_the_file_reader_refuses_them() {
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let steps = lines(&mut r, "t,wy\n0,0\nt,wy\nt,wy\n0,0\n0.01,0");
        assert_eq!((steps[0].starts_log, &steps[0].line), (true, &Ok(Line::Header)));
        assert!(steps[2].starts_log && steps[3].starts_log);
        let one_row = steps[2].ended.clone().unwrap().unwrap_err();
        assert_eq!((one_row.row, one_row.kind), (2, LogErrorKind::TooFewRows { rows: 1 }));
        let header_only = steps[3].ended.clone().unwrap().unwrap_err();
        assert_eq!((header_only.row, header_only.kind), (3, LogErrorKind::HeaderOnly));
        assert_eq!(r.finish(), Some(Ok(())));
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        assert_eq!(r.finish().unwrap().unwrap_err().kind, LogErrorKind::Empty);
    }

    #[test]
    fn an_error_skips_the_rest_of_its_log_only() {
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let text = "t,ax,wy\n0,0,0\n0.01,abc,0\n0.02,0,0\n# next\nt,ax,wy\n0,0,0\n0.01,0,0";
        let steps = lines(&mut r, text);
        let e = steps[2].line.clone().unwrap_err();
        assert_eq!(e.to_string(), "row 3, column 2 (`ax`): not a number: `abc`");
        assert_eq!(steps[3].line, Ok(Line::Skipped));
        assert_eq!(steps[4].ended, None, "the failed log was reported already");
        assert_eq!((steps[4].starts_log, &steps[4].line), (true, &Ok(Line::Comment)));
        assert_eq!(samples(&steps), 3);
        // A bad comment fails its log up to the header and the header's rows.
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let steps = lines(&mut r, "# wheelbase_m: long\n# vehicle: x\nt,wy\n0,0\n0.01,0");
        assert!(matches!(steps[0].line, Err(LogError { row: 1, kind: LogErrorKind::BadMetaValue { .. }, .. })));
        assert!(steps[1..].iter().all(|s| s.line == Ok(Line::Skipped)));
        assert_eq!(r.finish(), None);
    }

    #[test]
    fn timing_is_100_hz_and_names_the_unit_that_would_make_it_so() {
        let first = |opts: ReadOptions, text: &str| {
            let mut r = LineReader::new(opts).unwrap();
            lines(&mut r, text).into_iter().find_map(|s| s.line.err())
        };
        let e = first(ReadOptions::default(), "t,wy\n0,0\n10,0\n20,0").unwrap();
        assert_eq!((e.row, e.column), (3, Some(1)));
        assert_eq!(e.kind, LogErrorKind::StreamInterval { interval_s: 10.0, hint: Some(TimeUnit::Milliseconds) });
        assert!(e.to_string().ends_with("`t` looks like milliseconds: pass --time-unit ms"), "{e}");
        let us = first(ReadOptions::default(), "t,wy\n0,0\n10000,0").unwrap();
        assert!(matches!(us.kind, LogErrorKind::StreamInterval { hint: Some(TimeUnit::Microseconds), .. }));
        let ms = ReadOptions { time_unit: TimeUnit::Milliseconds, ..ReadOptions::default() };
        assert_eq!(first(ms.clone(), "t,wy\n0,0\n10,0\n20,0"), None);
        let gap = first(ms, "t,wy\n0,0\n10,0\n50,0").unwrap();
        assert!(matches!(gap.kind, LogErrorKind::Gap { .. }) && gap.row == 4, "{gap}");
        let rate = first(ReadOptions::default(), "# sample_rate_hz: 200\nt,wy\n0,0").unwrap();
        assert_eq!((rate.row, rate.kind), (1, LogErrorKind::StreamRate { declared_hz: 200.0 }));
        let back = first(ReadOptions::default(), "t,wy\n0.01,0\n0.01,0").unwrap();
        assert!(matches!(back.kind, LogErrorKind::NonMonotonicTime { .. }));
    }

    #[test]
    fn a_clipped_gyro_and_binary_bytes_are_refused_at_their_rows() {
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let steps = lines(&mut r, "t,wx,wy\n0,0,0.1\n0.01,0,4.3\n0.02,0,-4.3\n0.03,0,4.3");
        let e = steps[4].line.clone().unwrap_err();
        assert_eq!((e.row, e.column), (3, Some(3)));
        assert_eq!(e.kind, LogErrorKind::SaturatedGyro { value_rad_s: 4.3, run: 3 });
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let steps = lines(&mut r, "t,wy\n0,\u{1}0");
        assert_eq!(steps[1].line.clone().unwrap_err().kind, LogErrorKind::Binary { offset: 7, byte: 1 });
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        assert_eq!(r.push_line(b"t,wy\xff").line.unwrap_err().kind, LogErrorKind::Binary { offset: 4, byte: 0xff });
        let mut r = LineReader::new(ReadOptions::default()).unwrap();
        let _ = r.push_line(b"t,wy");
        let e = r.push_overlong_line(MAX_LINE_BYTES + 1).line.unwrap_err();
        assert_eq!((e.row, e.kind), (2, LogErrorKind::LineTooLong { max: MAX_LINE_BYTES }));
    }

    #[test]
    fn reads_other_loggers_as_the_file_reader_does() {
        let opts = ReadOptions {
            columns: ReadOptions::parse_columns("t=time,wy=gyro_y").unwrap(),
            time_unit: TimeUnit::Milliseconds,
            delimiter: b';',
            ..ReadOptions::default()
        };
        let mut r = LineReader::new(opts).unwrap();
        let steps = lines(&mut r, "\u{feff}time;gyro_y\r\n0;0,5\r\n10;-0,25\r");
        assert_eq!(steps[0].line, Ok(Line::Header));
        assert!(matches!(steps[2].line, Ok(Line::Sample { sample, .. }) if sample.t == 0.01 && sample.wy == -0.25));
    }
}

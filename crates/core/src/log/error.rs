//! What the reader refuses a log for: the kind of problem and the 1-based row and column it is at.

use alloc::borrow::ToOwned;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use super::read::TimeUnit;

/// Cells and names quoted in error messages are cut to this many characters.
const QUOTE_MAX: usize = 40;

/// Why a log was refused, and where: the 1-based line number in the file and, for a cell, its 1-based column
/// and the header's name for it.
///
/// Displays as ``row 7, column 3 (`az`): not a number: `abc` ``; `row` 0 means the file or the options as a
/// whole (size limit, options, a missing wheelbase) and is not displayed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LogError {
    /// 1-based line number in the file (comment lines count); 0 for the file or the options as a whole.
    pub row: usize,
    /// 1-based column of the offending cell, when one cell is at fault.
    pub column: Option<usize>,
    /// The file's header name of that column.
    pub column_name: Option<String>,
    /// What is wrong.
    pub kind: LogErrorKind,
}

impl LogError {
    /// An error at a whole line (or, with `row` 0, the whole file).
    pub fn new(row: usize, kind: LogErrorKind) -> Self {
        Self { row, column: None, column_name: None, kind }
    }

    /// The same error at a cell: 1-based `column` with the header's `name`.
    #[must_use]
    pub fn at(mut self, column: usize, name: &str) -> Self {
        self.column = Some(column);
        self.column_name = Some(quote(name));
        self
    }

    pub(super) fn option(option: &'static str, value: &str, reason: &'static str) -> Self {
        Self::new(0, LogErrorKind::InvalidOption { option, value: quote(value), reason })
    }
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.row > 0 {
            write!(f, "row {}", self.row)?;
            if let Some(c) = self.column {
                write!(f, ", column {c}")?;
            }
            if let Some(name) = &self.column_name {
                write!(f, " (`{name}`)")?;
            }
            f.write_str(": ")?;
        }
        write!(f, "{}", self.kind)
    }
}

impl core::error::Error for LogError {}

/// Every reason the reader refuses a log (and [`Log::wheelbase`](crate::log::Log::wheelbase) refuses to guess one).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LogErrorKind {
    /// No header line: the file is empty or holds only comments and blank lines.
    #[error("empty file: no header line")]
    Empty,
    /// The input is larger than [`ReadOptions::max_bytes`](crate::log::ReadOptions::max_bytes).
    #[error("file is {len} bytes, over the limit of {max} bytes")]
    TooLarge {
        /// Size of the input, bytes.
        len: usize,
        /// The limit, bytes.
        max: usize,
    },
    /// Not UTF-8 text, or a control character other than tab, CR, LF.
    #[error("binary data, not UTF-8 text: byte 0x{byte:02x} at byte offset {offset}")]
    Binary {
        /// 0-based byte offset of the first offending byte.
        offset: usize,
        /// That byte.
        byte: u8,
    },
    /// A header but no data rows.
    #[error("header only: no data rows")]
    HeaderOnly,
    /// One data row: the sample rate cannot be checked.
    #[error("only {rows} data row; at least 2 are needed")]
    TooFewRows {
        /// Data rows found.
        rows: usize,
    },
    /// The header lacks a required column (`t` or `wy`).
    #[error("missing required column `{name}`; the header has {}: map the file's column with --columns {name}=<name>", NameList(.header))]
    MissingColumn {
        /// Our name of the missing column.
        name: &'static str,
        /// The header's names (at most 24).
        header: Vec<String>,
    },
    /// The column mapping names a file column the header does not have.
    #[error("column `{ours}` is mapped to `{theirs}`, which is not in the header; the header has {}", NameList(.header))]
    UnknownMappedColumn {
        /// Our name.
        ours: String,
        /// The mapped file name.
        theirs: String,
        /// The header's names (at most 24).
        header: Vec<String>,
    },
    /// The header is one cell that holds another delimiter than the one the reader splits at: the file is
    /// separated by `found`. (The reader does not switch by itself: a delimiter is given, never guessed.)
    #[error("the header `{header}` is one cell, but holds `{}`: the file's cells are separated by it; pass --delimiter {}", char::from(*.found).escape_default(), super::read::delimiter_name(*.found))]
    WrongDelimiter {
        /// The delimiter found in the header.
        found: u8,
        /// The header line (at most 40 characters).
        header: String,
    },
    /// A column the reader uses appears twice in the header (the column is the second occurrence).
    #[error("column `{name}` appears more than once in the header")]
    DuplicateColumn {
        /// The header name.
        name: String,
    },
    /// A data row has another number of cells than the header.
    #[error("{found} cells, but the header has {expected}")]
    WrongCellCount {
        /// Cells in the header.
        expected: usize,
        /// Cells in this row.
        found: usize,
    },
    /// A cell the reader uses is empty.
    #[error("empty cell")]
    EmptyCell,
    /// A cell is not a number.
    #[error("not a number: `{cell}`")]
    NotANumber {
        /// The cell (at most 40 characters).
        cell: String,
    },
    /// A cell is NaN or infinite.
    #[error("not a finite number: `{cell}`")]
    NonFinite {
        /// The cell.
        cell: String,
    },
    /// A channel or speed cell beyond ±[`MAX_ABS_VALUE`](crate::log::read::MAX_ABS_VALUE) (in SI units).
    #[error("implausible value `{cell}`: beyond ±1e6 in SI units")]
    ImplausibleValue {
        /// The cell.
        cell: String,
    },
    /// A time stamp is not later than the one before.
    #[error("time stamp {t} s is not after the previous one, {prev} s")]
    NonMonotonicTime {
        /// The previous time stamp, s.
        prev: f64,
        /// This one, s.
        t: f64,
    },
    /// An interval differs from the median interval by more than 10 %.
    #[error("irregular time stamps: interval {interval_s:.6} s, the log's interval is {expected_s:.6} s ± 10 %")]
    IrregularTime {
        /// This interval, s.
        interval_s: f64,
        /// The median interval, s.
        expected_s: f64,
    },
    /// An interval longer than 1.5 median intervals: samples are missing before this row.
    #[error("gap: {interval_s:.6} s since the previous sample, the log's interval is {expected_s:.6} s")]
    Gap {
        /// This interval, s.
        interval_s: f64,
        /// The median interval, s.
        expected_s: f64,
    },
    /// The declared `# sample_rate_hz` disagrees with the time stamps by more than 1 %.
    #[error("declared sample rate {declared_hz} Hz, but the time stamps give {} Hz{}", Rate(*.measured_hz), TimeHint(*.hint))]
    WrongRate {
        /// Declared, Hz.
        declared_hz: f64,
        /// From the time stamps, Hz.
        measured_hz: f64,
        /// The unit of `t` under which the time stamps give the declared rate, if another than the one read.
        hint: Option<TimeUnit>,
    },
    /// The sample rate is outside [`MIN_RATE_HZ`](crate::log::read::MIN_RATE_HZ)..=[`MAX_RATE_HZ`](crate::log::read::MAX_RATE_HZ).
    #[error("sample rate {} Hz is outside the supported 40–10000 Hz{}", Rate(*.rate_hz), TimeHint(*.hint))]
    RateOutOfRange {
        /// From the time stamps, Hz.
        rate_hz: f64,
        /// The unit of `t` under which the rate is inside the range, if another than the one read.
        hint: Option<TimeUnit>,
    },
    /// A stream's `# sample_rate_hz` is not 100 Hz (± 1 %): a stream is judged as it arrives, at 100 Hz,
    /// without resampling.
    #[error("declared sample rate {declared_hz} Hz: a stream is judged at 100 Hz as it arrives, without resampling; judge a file at another rate with `vdamp check`, which resamples it")]
    StreamRate {
        /// Declared, Hz.
        declared_hz: f64,
    },
    /// A stream's first interval is not 0.01 s (± 10 %): the stream is not at 100 Hz.
    #[error("the first interval is {interval_s} s, where a stream at 100 Hz has 0.01 s ± 10 %{}", TimeHint(*.hint))]
    StreamInterval {
        /// The interval, s.
        interval_s: f64,
        /// The unit of `t` under which the interval is 0.01 s, if another than the one read.
        hint: Option<TimeUnit>,
    },
    /// A line of a stream is longer than [`MAX_LINE_BYTES`](crate::log::stream::MAX_LINE_BYTES).
    #[error("a line longer than {max} bytes")]
    LineTooLong {
        /// The limit, bytes.
        max: usize,
    },
    /// A gyro column is clipped: [`SATURATION_RUN`](crate::log::read::SATURATION_RUN) or more consecutive samples at its maximum |value|, which
    /// is at least [`SATURATION_MIN_RAD_S`](crate::log::read::SATURATION_MIN_RAD_S). The row is the first of the run.
    #[error("saturated gyro: {run} consecutive samples at its full scale {value_rad_s} rad/s")]
    SaturatedGyro {
        /// The clipped |value|, rad/s.
        value_rad_s: f64,
        /// Length of the run, samples.
        run: usize,
    },
    /// A known `# key: value` has an unusable value.
    #[error("`# {key}: {value}`: {reason}")]
    BadMetaValue {
        /// The key.
        key: &'static str,
        /// The value (at most 40 characters).
        value: String,
        /// What the value must be.
        reason: &'static str,
    },
    /// A known `# key` appears twice.
    #[error("`# {key}` appears more than once")]
    DuplicateMetaKey {
        /// The key.
        key: &'static str,
    },
    /// `# format:` names another format.
    #[error("unsupported format `{found}`; this reader reads `vdamp-log-1`")]
    UnsupportedFormat {
        /// The declared format (at most 40 characters).
        found: String,
    },
    /// Neither the log nor the caller gives a wheelbase ([`Log::wheelbase`](crate::log::Log::wheelbase)).
    #[error("no wheelbase: add `# wheelbase_m: 2.791` to the log or pass --wheelbase")]
    NoWheelbase,
    /// An option (column mapping, unit, wheelbase override) is invalid.
    #[error("invalid {option} `{value}`: {reason}")]
    InvalidOption {
        /// Which option.
        option: &'static str,
        /// The value given (at most 40 characters).
        value: String,
        /// What it must be.
        reason: &'static str,
    },
}

/// Formats a rate with three decimals, or three significant digits below 0.01 Hz (time stamps in µs read as s).
struct Rate(f64);

impl fmt::Display for Rate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.abs() >= 0.01 || self.0 == 0.0 {
            write!(f, "{:.3}", self.0)
        } else {
            write!(f, "{:.2e}", self.0)
        }
    }
}

/// Formats the hint of a time unit that would fix the rate: `; the time stamps look like milliseconds: pass
/// --time-unit ms` (nothing without one).
struct TimeHint(Option<TimeUnit>);

impl fmt::Display for TimeHint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(unit) => write!(f, "; `t` looks like {}: pass --time-unit {unit}", unit.name()),
            None => Ok(()),
        }
    }
}

/// Formats a list of header names as `` `a`, `b` `` (or `nothing`).
struct NameList<'a>(&'a [String]);

impl fmt::Display for NameList<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("no columns");
        }
        for (i, name) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "`{name}`")?;
        }
        Ok(())
    }
}

/// `s`, cut to [`QUOTE_MAX`] characters, so that a huge cell cannot blow up a message.
pub(super) fn quote(s: &str) -> String {
    match s.char_indices().nth(QUOTE_MAX) {
        Some((end, _)) => {
            let mut q = s[..end].to_owned();
            q.push('…');
            q
        }
        None => s.to_owned(),
    }
}

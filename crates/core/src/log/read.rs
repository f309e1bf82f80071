//! The log reader: `vdamp-log-1` CSV, and logs of other loggers through a column mapping, units and
//! resampling, from bytes to a checked 100 Hz [`Log`], or a [`LogError`] naming row, column and reason.
//!
//! The reader is the station's first line of defence: a log it accepts is uniform, finite, at (or
//! resampled to) 100 Hz, with an unclipped gyro. Everything else is refused with the line number in the
//! file, so the operator can find it. Whether the log holds a complete crossing is the criterion's
//! business, not the reader's.

use alloc::borrow::ToOwned;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::fmt;
use core::str::FromStr;

use super::error::quote;
pub use super::error::{LogError, LogErrorKind};
use super::rules::SampleFault;
use super::{resample, Log, LogMeta, FORMAT};
use crate::sample::{Sample, SAMPLE_RATE_HZ};

/// Default [`ReadOptions::max_bytes`]: 64 MiB, an hour at 100 Hz with room to spare.
pub const DEFAULT_MAX_BYTES: usize = 64 << 20;
/// Lowest accepted sample rate, Hz. At 40 Hz the Nyquist frequency (20 Hz) is four times the top of the
/// criterion's 0–5 Hz band, enough for the anti-aliasing filter's transition band; below it a logger's own
/// filtering (unknown to us) would shape the band the criterion judges.
pub const MIN_RATE_HZ: f64 = 40.0;
/// Highest accepted sample rate, Hz: bounds the resampler's work per output sample.
pub const MAX_RATE_HZ: f64 = 10_000.0;
/// Relative tolerance of a rate: a declared `# sample_rate_hz` may differ from the time stamps by this much,
/// and a log within this much of 100 Hz is taken as it is, without resampling.
pub const RATE_TOLERANCE: f64 = 0.01;
/// An interval may differ from the log's median interval by this fraction before it counts as jitter.
pub const JITTER_TOLERANCE: f64 = 0.10;
/// An interval longer than this many median intervals is a gap (at least one sample missing).
pub const GAP_FACTOR: f64 = 1.5;
/// A gyro reading at or above this |value|, rad/s (≈ 28.6 °/s), is a plausible full scale. Simulated
/// crossings at the operating envelope's corners (5–12 km/h, 40–80 mm bumps, an oil-empty damper) peak at
/// 0.38 rad/s on any axis, and every common MEMS gyro range (±30 °/s and up) lies at or above it; so a run of
/// identical samples at a column's maximum at or above it is a clipped gyro, while a quiet gyro (constant
/// zeros, or a small constant bias) is never taken for one. A gyro that clips below 0.5 rad/s is not
/// detected by this rule.
pub const SATURATION_MIN_RAD_S: f64 = 0.5;
/// This many consecutive samples at a gyro column's maximum |value| (≥ [`SATURATION_MIN_RAD_S`]) is
/// saturation. A real peak at 100 Hz with 16-bit resolution does not repeat its value three times.
pub const SATURATION_RUN: usize = 3;
/// Largest accepted |value| of a channel or the speed in SI units: no box measures 10⁶ m/s² or rad/s, and
/// the bound keeps the resampler's sums finite.
pub const MAX_ABS_VALUE: f64 = 1e6;
/// Largest accepted `# wheelbase_m`, m: catches a wheelbase given in millimetres.
pub const MAX_WHEELBASE_M: f64 = 10.0;

/// Our column names: time, the six channels of [`CHANNELS`](super::CHANNELS), and the optional speed.
pub const COLUMNS: [&str; 8] = ["t", "ax", "ay", "az", "wx", "wy", "wz", "speed"];
const SLOT_T: usize = 0;
const SLOT_WY: usize = 5;
const SLOT_SPEED: usize = 7;
/// Marks a header cell that none of our columns uses.
const UNUSED: u8 = u8::MAX;
/// Header names listed in error messages are cut to this many.
const LIST_MAX: usize = 24;

/// Unit of the angular-rate columns (`wx`, `wy`, `wz`) in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GyroUnit {
    /// rad/s, as in `vdamp-log-1`.
    #[default]
    RadPerS,
    /// deg/s.
    DegPerS,
}

impl GyroUnit {
    /// The factor that turns a value in this unit into rad/s.
    pub fn to_si(self) -> f64 {
        match self {
            Self::RadPerS => 1.0,
            Self::DegPerS => core::f64::consts::PI / 180.0,
        }
    }
}

impl FromStr for GyroUnit {
    type Err = LogError;

    /// `rad/s` or `deg/s` (ASCII case ignored).
    fn from_str(s: &str) -> Result<Self, LogError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rad/s" => Ok(Self::RadPerS),
            "deg/s" => Ok(Self::DegPerS),
            _ => Err(LogError::option("gyro unit", s, "use `rad/s` or `deg/s`")),
        }
    }
}

impl fmt::Display for GyroUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::RadPerS => "rad/s",
            Self::DegPerS => "deg/s",
        })
    }
}

/// Unit of the specific-force columns (`ax`, `ay`, `az`) in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AccelUnit {
    /// m/s², as in `vdamp-log-1`.
    #[default]
    MPerS2,
    /// Standard gravity, g = 9.806 65 m/s².
    G,
}

impl AccelUnit {
    /// The factor that turns a value in this unit into m/s².
    pub fn to_si(self) -> f64 {
        match self {
            Self::MPerS2 => 1.0,
            Self::G => crate::math::G,
        }
    }
}

impl FromStr for AccelUnit {
    type Err = LogError;

    /// `m/s2`, `m/s^2`, `m/s²` or `g` (ASCII case ignored).
    fn from_str(s: &str) -> Result<Self, LogError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m/s2" | "m/s^2" | "m/s²" => Ok(Self::MPerS2),
            "g" => Ok(Self::G),
            _ => Err(LogError::option("accel unit", s, "use `m/s2`, `m/s^2` or `g`")),
        }
    }
}

impl fmt::Display for AccelUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::MPerS2 => "m/s2",
            Self::G => "g",
        })
    }
}

/// Unit of the time column `t` in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds, as in `vdamp-log-1`.
    #[default]
    Seconds,
    /// Milliseconds.
    Milliseconds,
    /// Microseconds.
    Microseconds,
}

impl TimeUnit {
    /// Every unit, seconds first.
    pub const ALL: [TimeUnit; 3] = [TimeUnit::Seconds, TimeUnit::Milliseconds, TimeUnit::Microseconds];

    /// How many of this unit make a second: a value in this unit divided by it is in seconds.
    pub fn per_second(self) -> f64 {
        match self {
            Self::Seconds => 1.0,
            Self::Milliseconds => 1e3,
            Self::Microseconds => 1e6,
        }
    }

    /// The unit's name in words (`milliseconds`), for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Seconds => "seconds",
            Self::Milliseconds => "milliseconds",
            Self::Microseconds => "microseconds",
        }
    }

    /// The other unit under which time stamps read in `self` give a rate that `fits` (the rate `rate_hz`
    /// measured in `self`, converted): the unit to suggest when a log's rate is wrong. The candidate rates
    /// of the three units differ by factors of 1000, so for any range narrower than that at most one fits.
    pub fn suggest(self, rate_hz: f64, fits: impl Fn(f64) -> bool) -> Option<TimeUnit> {
        Self::ALL.into_iter().filter(|&u| u != self).find(|u| fits(rate_hz * u.per_second() / self.per_second()))
    }
}

impl FromStr for TimeUnit {
    type Err = LogError;

    /// `s`, `ms`, `us` or `µs` (ASCII case ignored).
    fn from_str(s: &str) -> Result<Self, LogError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "s" => Ok(Self::Seconds),
            "ms" => Ok(Self::Milliseconds),
            "us" | "µs" | "μs" => Ok(Self::Microseconds),
            _ => Err(LogError::option("time unit", s, "use `s`, `ms` or `us`")),
        }
    }
}

impl fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Seconds => "s",
            Self::Milliseconds => "ms",
            Self::Microseconds => "us",
        })
    }
}

/// The cell separators a one-cell header is searched for, to name the file's own ([`LogErrorKind::WrongDelimiter`]).
const DELIMITERS: [u8; 4] = [b',', b';', b'\t', b'|'];

/// A delimiter as a shell command line spells it (`tab`, `';'`), for messages that name the option.
pub fn delimiter_name(delimiter: u8) -> &'static str {
    match delimiter {
        b'\t' => "tab",
        b',' => ",",
        b';' => "';'",
        b'|' => "'|'",
        _ => "<character>",
    }
}

/// How to read a log that is not plain `vdamp-log-1`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadOptions {
    /// Column mapping: (our name — one of [`COLUMNS`] —, the file's header name). Our columns not listed
    /// are looked up under their own name.
    pub columns: Vec<(String, String)>,
    /// Unit of `wx`, `wy`, `wz` in the file.
    pub gyro_unit: GyroUnit,
    /// Unit of `ax`, `ay`, `az` in the file.
    pub accel_unit: AccelUnit,
    /// Unit of `t` in the file; time stamps are converted to seconds as they are read.
    pub time_unit: TimeUnit,
    /// The byte between cells: `,` in `vdamp-log-1`; another (`;`, tab, ...) for other loggers, whose cells may
    /// then have a decimal comma (`9,81`). With `,` a decimal comma cannot be told from a delimiter and is not
    /// read. See [`ReadOptions::parse_delimiter`].
    pub delimiter: u8,
    /// Larger inputs are refused before parsing ([`LogErrorKind::TooLarge`]).
    pub max_bytes: usize,
}

impl Default for ReadOptions {
    /// Plain `vdamp-log-1`: no mapping, SI units, comma-separated, [`DEFAULT_MAX_BYTES`].
    fn default() -> Self {
        Self {
            columns: Vec::new(),
            gyro_unit: GyroUnit::RadPerS,
            accel_unit: AccelUnit::MPerS2,
            time_unit: TimeUnit::Seconds,
            delimiter: b',',
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}

impl ReadOptions {
    /// Parses the CLI's column mapping `t=time,wy=gyro_y,...` (our name `=` the file's header name,
    /// comma-separated, spaces around names ignored; an empty string is no mapping).
    ///
    /// # Errors
    /// [`LogErrorKind::InvalidOption`] for an item without `=`, an unknown or repeated name of ours, an empty
    /// file name, a file column mapped to two of ours, or a mapped name that another of our columns reads under
    /// its own name.
    pub fn parse_columns(spec: &str) -> Result<Vec<(String, String)>, LogError> {
        let mut columns = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((ours, theirs)) = item.split_once('=') else {
                return Err(LogError::option("column mapping", item, "expected `ours=theirs`, e.g. `wy=gyro_y`"));
            };
            columns.push((ours.trim().to_owned(), theirs.trim().to_owned()));
        }
        file_names(&columns)?;
        Ok(columns)
    }

    /// Parses the CLI's delimiter: one ASCII punctuation character (`;`, `|`, ...), or a tab as `tab`, `\\t` or
    /// the character itself.
    ///
    /// # Errors
    /// [`LogErrorKind::InvalidOption`] for anything else, and for the characters a number or a line can hold
    /// (`.`, `-`, `+`, `#`, `"`).
    pub fn parse_delimiter(spec: &str) -> Result<u8, LogError> {
        match spec {
            "tab" | "\\t" | "\t" => return Ok(b'\t'),
            _ => {}
        }
        match spec.as_bytes() {
            [b] if b.is_ascii_punctuation() && !b".-+#\"".contains(b) => Ok(*b),
            _ => Err(LogError::option(
                "delimiter",
                spec,
                "use one ASCII punctuation character other than . - + # \" (e.g. `;`), or `tab`",
            )),
        }
    }

    /// Whether a cell's comma is a decimal comma: only when cells are not separated by commas.
    pub fn decimal_comma(&self) -> bool {
        self.delimiter != b','
    }
}

impl Log {
    /// The wheelbase to judge this log with: `override_m` (the CLI's `--wheelbase`) if given, else the log's
    /// `# wheelbase_m`.
    ///
    /// # Errors
    /// [`LogErrorKind::NoWheelbase`] naming both ways when there is neither, and
    /// [`LogErrorKind::InvalidOption`] for an override that is not in (0, 10] m.
    pub fn wheelbase(&self, override_m: Option<f64>) -> Result<f64, LogError> {
        self.meta.wheelbase(override_m)
    }
}

impl LogMeta {
    /// As [`Log::wheelbase`], from this metadata (a stream's, before its samples).
    ///
    /// # Errors
    /// As [`Log::wheelbase`].
    pub fn wheelbase(&self, override_m: Option<f64>) -> Result<f64, LogError> {
        match (override_m, self.wheelbase_m) {
            (Some(l), _) if valid_wheelbase(l) => Ok(l),
            (Some(l), _) => Err(LogError::option("wheelbase", &l.to_string(), "must be in metres, > 0 and ≤ 10")),
            (None, Some(l)) => Ok(l),
            (None, None) => Err(LogError::new(0, LogErrorKind::NoWheelbase)),
        }
    }
}

fn valid_wheelbase(l: f64) -> bool {
    l.is_finite() && l > 0.0 && l <= MAX_WHEELBASE_M
}

/// The file's header name for each of our [`COLUMNS`], and whether it was mapped explicitly.
pub(super) fn file_names(columns: &[(String, String)]) -> Result<[(&str, bool); 8], LogError> {
    let mut names = COLUMNS.map(|c| (c, false));
    for (ours, theirs) in columns {
        let Some(slot) = COLUMNS.iter().position(|c| c == ours) else {
            return Err(LogError::option(
                "column mapping",
                ours,
                "unknown column of ours; use t, ax, ay, az, wx, wy, wz or speed",
            ));
        };
        if names[slot].1 {
            return Err(LogError::option("column mapping", ours, "mapped twice"));
        }
        if theirs.is_empty() {
            return Err(LogError::option("column mapping", ours, "mapped to an empty name"));
        }
        if columns.iter().filter(|(_, t)| t == theirs).count() > 1 {
            return Err(LogError::option("column mapping", theirs, "one file column mapped to two of ours"));
        }
        names[slot] = (theirs.as_str(), true);
    }
    // A mapped name may not be another of our columns' own name, which that column still reads: `az=wy` would
    // feed the file's `wy` to both, and drop the file's `az` without a word.
    for (slot, &(name, mapped)) in names.iter().enumerate() {
        let collides = names.iter().enumerate().any(|(other, &(n, _))| other != slot && n == name);
        if mapped && collides {
            return Err(LogError::option(
                "column mapping",
                &alloc::format!("{}={name}", COLUMNS[slot]),
                "that file column is also read by the column of ours of that name; map that one too",
            ));
        }
    }
    Ok(names)
}

/// Checks size and text; returns the text without a byte-order mark.
fn check_text<'a>(bytes: &'a [u8], opts: &ReadOptions) -> Result<&'a str, LogError> {
    if bytes.len() > opts.max_bytes {
        return Err(LogError::new(0, LogErrorKind::TooLarge { len: bytes.len(), max: opts.max_bytes }));
    }
    let control = bytes.iter().position(|&b| (b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r')) || b == 0x7f);
    let (text, bad_utf8) = match core::str::from_utf8(bytes) {
        Ok(text) => (Some(text), None),
        Err(e) => (None, Some(e.valid_up_to())),
    };
    let first_bad = match (control, bad_utf8) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    if let Some(offset) = first_bad {
        let row = bytes[..offset].split(|&b| b == b'\n').count();
        return Err(LogError::new(row, LogErrorKind::Binary { offset, byte: bytes[offset] }));
    }
    // Both checks passed, so `text` is set; an empty fallback keeps this free of panics regardless.
    let text = text.unwrap_or("");
    Ok(text.strip_prefix('\u{feff}').unwrap_or(text))
}

/// Applies one comment line (the text after `#`) to `meta`.
pub(super) fn parse_meta(
    meta: &mut LogMeta,
    seen: &mut [bool; 4],
    rate_row: &mut usize,
    row: usize,
    comment: &str,
) -> Result<(), LogError> {
    let (key, value) = match comment.split_once(':') {
        Some((k, v)) => (k.trim(), v.trim()),
        None => (comment.trim(), ""),
    };
    if key.is_empty() {
        return Ok(());
    }
    let known = ["format", "sample_rate_hz", "wheelbase_m", "vehicle"];
    let Some(index) = known.iter().position(|k| *k == key) else {
        meta.extra.push((key.to_owned(), value.to_owned()));
        return Ok(());
    };
    let key = known[index];
    if seen[index] {
        return Err(LogError::new(row, LogErrorKind::DuplicateMetaKey { key }));
    }
    seen[index] = true;
    let bad = |reason| LogError::new(row, LogErrorKind::BadMetaValue { key, value: quote(value), reason });
    match index {
        0 if value == FORMAT => meta.format = Some(value.to_owned()),
        0 => return Err(LogError::new(row, LogErrorKind::UnsupportedFormat { found: quote(value) })),
        1 => match value.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => {
                meta.sample_rate_hz = Some(v);
                *rate_row = row;
            }
            _ => return Err(bad("must be a number > 0 (Hz)")),
        },
        2 => match value.parse::<f64>() {
            Ok(v) if valid_wheelbase(v) => meta.wheelbase_m = Some(v),
            _ => return Err(bad("must be a number in metres, > 0 and ≤ 10 (e.g. 2.791)")),
        },
        _ => meta.vehicle = Some(value.to_owned()),
    }
    Ok(())
}

/// A header cell without surrounding spaces and one pair of double quotes.
fn header_name(cell: &str) -> &str {
    let cell = cell.trim();
    cell.strip_prefix('"').and_then(|c| c.strip_suffix('"')).unwrap_or(cell)
}

/// How a log's cells are read, from its header and the options: which of our slots each header cell feeds,
/// the unit factors, the delimiter. Shared by [`read`] and the line-by-line [`super::stream::LineReader`].
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layout {
    /// The header's names, one per cell.
    pub(super) names: Vec<String>,
    /// Which of our slots each header cell feeds (`UNUSED` for none).
    slot_of: Vec<u8>,
    /// Which of our slots the header has.
    pub(super) present: [bool; 8],
    /// Factors into SI units per slot (`t` is divided by `time_per_second` instead, which is exact for integers).
    scale: [f64; 8],
    time_per_second: f64,
    delimiter: u8,
    decimal_comma: bool,
}

impl Layout {
    /// The layout of the header line `line` at 1-based `row`.
    ///
    /// # Errors
    /// A header of one cell that holds another delimiter, a duplicate column, a mapped column the header lacks,
    /// or a missing `t` or `wy`.
    pub(super) fn new(opts: &ReadOptions, names: &[(&str, bool); 8], line: &str, row: usize) -> Result<Self, LogError> {
        let delimiter = opts.delimiter;
        if !delimiter.is_ascii() || matches!(delimiter, b'\n' | b'\r') {
            let value = alloc::format!("0x{delimiter:02x}");
            return Err(LogError::option("delimiter", &value, "must be an ASCII character other than CR and LF"));
        }
        let cells: Vec<&str> = line.split(char::from(delimiter)).map(header_name).collect();
        if let [only] = cells.as_slice() {
            if let Some(&found) = DELIMITERS.iter().find(|&&d| d != delimiter && only.as_bytes().contains(&d)) {
                return Err(LogError::new(row, LogErrorKind::WrongDelimiter { found, header: quote(only) }));
            }
        }
        let (slot_of, present) = map_header(names, &cells, row)?;
        let mut scale = [1.0; 8];
        scale[1..4].fill(opts.accel_unit.to_si());
        scale[4..7].fill(opts.gyro_unit.to_si());
        Ok(Self {
            names: cells.iter().map(|c| (*c).to_owned()).collect(),
            slot_of,
            present,
            scale,
            time_per_second: opts.time_unit.per_second(),
            delimiter,
            decimal_comma: opts.decimal_comma(),
        })
    }

    /// The 1-based column and the header's name of our `slot` (the first cell for a slot the header lacks).
    pub(super) fn column_of(&self, slot: usize) -> (usize, &str) {
        let col = self.slot_of.iter().position(|&s| usize::from(s) == slot).unwrap_or(0);
        (col + 1, self.names.get(col).map_or("", String::as_str))
    }

    /// `e` at the time column.
    pub(super) fn at_t(&self, e: LogError) -> LogError {
        let (col, name) = self.column_of(SLOT_T);
        e.at(col, name)
    }

    /// The values of the data row `line` at 1-based `row`, in SI units (s for `t`), NaN for our slots the header
    /// lacks.
    ///
    /// # Errors
    /// Another number of cells than the header's; an empty, non-numeric, non-finite or implausible cell.
    pub(super) fn parse_row(&self, row: usize, line: &str) -> Result<[f64; 8], LogError> {
        let found = line.bytes().filter(|&b| b == self.delimiter).count() + 1;
        if found != self.names.len() {
            return Err(LogError::new(row, LogErrorKind::WrongCellCount { expected: self.names.len(), found }));
        }
        let mut v = [f64::NAN; 8];
        for (j, cell) in line.split(char::from(self.delimiter)).enumerate() {
            let slot = usize::from(self.slot_of[j]);
            if let Some(dst) = v.get_mut(slot) {
                let at = |kind| LogError::new(row, kind).at(j + 1, &self.names[j]);
                let value = parse_cell(cell, self.decimal_comma).map_err(at)?;
                if slot == SLOT_T {
                    *dst = value / self.time_per_second;
                } else {
                    *dst = value * self.scale[slot];
                    if dst.abs() > MAX_ABS_VALUE {
                        return Err(at(LogErrorKind::ImplausibleValue { cell: quote(cell.trim()) }));
                    }
                }
            }
        }
        Ok(v)
    }
}

/// Which of our slots each header cell feeds (`UNUSED` for none), and which slots the header has.
///
/// # Errors
/// A duplicate column, a mapped column the header lacks, or a missing `t` or `wy`.
fn map_header(names: &[(&str, bool); 8], cells: &[&str], header_row: usize) -> Result<(Vec<u8>, [bool; 8]), LogError> {
    let header_list = || cells.iter().take(LIST_MAX).map(|c| quote(c)).collect::<Vec<_>>();
    let mut slot_of = alloc::vec![UNUSED; cells.len()];
    let mut present = [false; 8];
    for (slot, &(name, mapped)) in names.iter().enumerate() {
        let mut found = cells.iter().enumerate().filter(|(_, c)| **c == name).map(|(j, _)| j);
        match (found.next(), found.next()) {
            (Some(_), Some(second)) => {
                return Err(
                    LogError::new(header_row, LogErrorKind::DuplicateColumn { name: quote(name) }).at(second + 1, name)
                )
            }
            (Some(j), None) => {
                slot_of[j] = slot as u8;
                present[slot] = true;
            }
            (None, _) if mapped => {
                return Err(LogError::new(
                    header_row,
                    LogErrorKind::UnknownMappedColumn {
                        ours: COLUMNS[slot].to_owned(),
                        theirs: quote(name),
                        header: header_list(),
                    },
                ))
            }
            (None, _) if slot == SLOT_T || slot == SLOT_WY => {
                return Err(LogError::new(
                    header_row,
                    LogErrorKind::MissingColumn { name: COLUMNS[slot], header: header_list() },
                ))
            }
            (None, _) => {}
        }
    }
    Ok((slot_of, present))
}

/// Reads a log from the bytes of a file.
///
/// Accepts `vdamp-log-1` and, through `opts`, other loggers' CSV: mapped column names, gyro in deg/s,
/// specific force in g, time in ms or µs (converted to rad/s, m/s² and s), cells separated by another
/// delimiter (then with decimal commas, `9,81`). Columns of the file that none of ours maps to are
/// ignored; of ours, `t` and `wy` are required, the others become NaN with `present[i] = false`, `speed`
/// (m/s) goes to [`Log::speed_mps`].
///
/// The time stamps must increase, with every interval within ±10 % of the median interval (longer than
/// 1.5 intervals is a gap), at 40–10000 Hz, and within 1 % of a declared `# sample_rate_hz`. A log within 1 %
/// of 100 Hz is returned with its own time stamps. Any other rate is resampled onto the 100 Hz grid
/// starting at the first time stamp (t = t₀ + k · 0.01 s) by a Kaiser-windowed sinc kernel (80 dB, pass band
/// to min(30 Hz, 0.3 f), stop band from min(50 Hz, f / 2), zero phase, DC gain 1); `meta.sample_rate_hz`
/// is then 100 and `meta.extra` gets `resampled_from_hz`. Gyro saturation is checked before resampling.
/// At the ends the input is continued by odd reflection, so in-band signals (a 2 Hz sine: < 0.3 % error)
/// come through up to the first and last sample, but out-of-band content (vibration above 50 Hz) is only
/// removed from 0.25 s after the start to 0.25 s before the end: the filter's edge transient.
///
/// # Errors
/// A [`LogError`] with the 1-based line number (and column, for a cell) of the first problem; see
/// [`LogErrorKind`] for the cases.
pub fn read(bytes: &[u8], opts: &ReadOptions) -> Result<Log, LogError> {
    let names = file_names(&opts.columns)?;
    let text = check_text(bytes, opts)?;
    let mut lines = text.split('\n').enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));

    let mut meta = LogMeta::default();
    let mut seen = [false; 4];
    let mut rate_row = 0;
    let mut header = None;
    for (row, line) in lines.by_ref() {
        let trimmed = line.trim();
        if trimmed.is_empty() {
            continue;
        }
        if let Some(comment) = trimmed.strip_prefix('#') {
            parse_meta(&mut meta, &mut seen, &mut rate_row, row, comment)?;
            continue;
        }
        header = Some((row, line));
        break;
    }
    let Some((header_row, header_line)) = header else {
        return Err(LogError::new(1, LogErrorKind::Empty));
    };
    let layout = Layout::new(opts, &names, header_line, header_row)?;
    let present = layout.present;

    // Data rows. Capacity from a typical row length, so a normal log grows its vectors once or not at all.
    let estimate = text.len() / (header_line.len().max(8) + 8);
    let mut samples: Vec<Sample> = Vec::with_capacity(estimate);
    let mut rows: Vec<usize> = Vec::with_capacity(estimate);
    let mut speed: Vec<f64> = Vec::new();
    for (row, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let v = layout.parse_row(row, line)?;
        if let Some(prev) = samples.last() {
            if v[SLOT_T] <= prev.t {
                return Err(
                    layout.at_t(LogError::new(row, LogErrorKind::NonMonotonicTime { prev: prev.t, t: v[SLOT_T] }))
                );
            }
        }
        samples.push(Sample { t: v[0], ax: v[1], ay: v[2], az: v[3], wx: v[4], wy: v[5], wz: v[6] });
        rows.push(row);
        if present[SLOT_SPEED] {
            speed.push(v[SLOT_SPEED]);
        }
    }
    match samples.len() {
        0 => return Err(LogError::new(header_row, LogErrorKind::HeaderOnly)),
        1 => return Err(LogError::new(rows[0], LogErrorKind::TooFewRows { rows: 1 })),
        _ => {}
    }
    let rate = check_timing(&samples, &rows, &meta, rate_row, &layout, opts.time_unit)?;
    check_saturation(&samples, &rows, &layout)?;

    let mut channels = [false; 6];
    channels.copy_from_slice(&present[1..7]);
    let mut log = Log { meta, samples, present: channels, speed_mps: present[SLOT_SPEED].then_some(speed) };
    if (rate - SAMPLE_RATE_HZ).abs() > RATE_TOLERANCE * SAMPLE_RATE_HZ {
        resample_log(&mut log, rate);
    }
    Ok(log)
}

/// Parses one cell the reader uses; with `decimal_comma`, one comma in a cell without a point is its decimal
/// separator (`9,81` is 9.81).
fn parse_cell(cell: &str, decimal_comma: bool) -> Result<f64, LogErrorKind> {
    let cell = cell.trim();
    if cell.is_empty() {
        return Err(LogErrorKind::EmptyCell);
    }
    let not_a_number = || LogErrorKind::NotANumber { cell: quote(cell) };
    let parsed = match cell.find(',') {
        Some(comma) if decimal_comma => {
            if cell.contains('.') || cell[comma + 1..].contains(',') {
                return Err(not_a_number());
            }
            let mut buf = [0_u8; 64];
            let Some(dst) = buf.get_mut(..cell.len()) else {
                return Err(not_a_number());
            };
            dst.copy_from_slice(cell.as_bytes());
            dst[comma] = b'.';
            core::str::from_utf8(dst).map_err(|_| not_a_number())?.parse::<f64>()
        }
        _ => cell.parse::<f64>(),
    };
    match parsed {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(LogErrorKind::NonFinite { cell: quote(cell) }),
        Err(_) => Err(not_a_number()),
    }
}

/// Checks the intervals and the rate; returns the rate, Hz. A rate that is wrong but would be right with `t`
/// in another unit than `time_unit` names that unit.
fn check_timing(
    samples: &[Sample],
    rows: &[usize],
    meta: &LogMeta,
    rate_row: usize,
    layout: &Layout,
    time_unit: TimeUnit,
) -> Result<f64, LogError> {
    let mut dts: Vec<f64> = samples.windows(2).map(|w| w[1].t - w[0].t).collect();
    let mid = dts.len() / 2;
    let median = *dts.select_nth_unstable_by(mid, f64::total_cmp).1;
    for (i, w) in samples.windows(2).enumerate() {
        let kind = match super::rules::interval_fault(w[1].t - w[0].t, median) {
            Some(SampleFault::Gap { interval_s, expected_s }) => LogErrorKind::Gap { interval_s, expected_s },
            Some(SampleFault::Irregular { interval_s, expected_s }) => {
                LogErrorKind::IrregularTime { interval_s, expected_s }
            }
            _ => continue,
        };
        return Err(layout.at_t(LogError::new(rows[i + 1], kind)));
    }
    let n = samples.len();
    let rate = (n - 1) as f64 / (samples[n - 1].t - samples[0].t);
    if let Some(declared) = meta.sample_rate_hz {
        let fits = |r: f64| (r - declared).abs() <= RATE_TOLERANCE * declared;
        if !fits(rate) {
            let hint = time_unit.suggest(rate, fits);
            let kind = LogErrorKind::WrongRate { declared_hz: declared, measured_hz: rate, hint };
            return Err(LogError::new(rate_row, kind));
        }
    }
    let fits = |r: f64| (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&r);
    if !fits(rate) {
        let hint = time_unit.suggest(rate, fits);
        return Err(layout.at_t(LogError::new(rows[1], LogErrorKind::RateOutOfRange { rate_hz: rate, hint })));
    }
    Ok(rate)
}

/// Refuses a clipped gyro: a run of [`SATURATION_RUN`] samples at the column's maximum |value|, when that
/// maximum is a plausible full scale (≥ [`SATURATION_MIN_RAD_S`]).
fn check_saturation(samples: &[Sample], rows: &[usize], layout: &Layout) -> Result<(), LogError> {
    for (slot, _) in layout.present.iter().enumerate().skip(4).take(3).filter(|(_, p)| **p) {
        let value = |s: &Sample| s.channels()[slot - 1].abs();
        let max = samples.iter().map(value).fold(0.0, f64::max);
        if max < SATURATION_MIN_RAD_S {
            continue;
        }
        let mut run = 0;
        for (i, s) in samples.iter().enumerate() {
            run = if value(s) == max { run + 1 } else { 0 };
            if run == SATURATION_RUN {
                // Report the whole run, from its first row.
                let start = i + 1 - run;
                let len = samples[start..].iter().take_while(|s| value(s) == max).count();
                let (col, name) = layout.column_of(slot);
                return Err(LogError::new(rows[start], LogErrorKind::SaturatedGyro { value_rad_s: max, run: len })
                    .at(col, name));
            }
        }
    }
    Ok(())
}

/// Replaces the samples of `log` (uniform at `rate` Hz) by their resampling onto the 100 Hz grid.
fn resample_log(log: &mut Log, rate: f64) {
    let t0 = log.samples[0].t;
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for (i, &p) in log.present.iter().enumerate() {
        if p {
            columns.push(log.samples.iter().map(|s| s.channels()[i]).collect());
        }
    }
    let speed = log.speed_mps.take();
    let had_speed = speed.is_some();
    columns.extend(speed);
    resample::resample_columns(&mut columns, rate);
    let n_out = resample::output_len(log.samples.len(), rate);
    let mut out = Vec::with_capacity(n_out);
    for k in 0..n_out {
        let mut c = [f64::NAN; 6];
        let mut next = columns.iter();
        for (i, &p) in log.present.iter().enumerate() {
            if p {
                c[i] = next.next().map_or(f64::NAN, |col| col[k]);
            }
        }
        // Multiplying (not accumulating) keeps the grid exactly uniform.
        let t = t0 + k as f64 / SAMPLE_RATE_HZ;
        out.push(Sample { t, ax: c[0], ay: c[1], az: c[2], wx: c[3], wy: c[4], wz: c[5] });
    }
    log.samples = out;
    if had_speed {
        log.speed_mps = columns.pop();
    }
    log.meta.extra.push(("resampled_from_hz".to_owned(), alloc::format!("{rate:.3}")));
    log.meta.sample_rate_hz = Some(SAMPLE_RATE_HZ);
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::format;
    use core::fmt::Write as _;

    fn opts() -> ReadOptions {
        ReadOptions::default()
    }

    #[test]
    fn reads_minimal_log_with_meta() {
        let csv = "# format: vdamp-log-1\n# sample_rate_hz: 100\n# wheelbase_m: 2.791\n# vehicle: car\n# site: A: 3\n\
                   t,wy\n0.00,0.1\n0.01,0.2\n0.02,-0.3\n";
        let log = read(csv.as_bytes(), &opts()).unwrap();
        assert_eq!(log.meta.wheelbase_m, Some(2.791));
        assert_eq!(log.meta.vehicle.as_deref(), Some("car"));
        assert_eq!(log.meta.extra, [("site".to_owned(), "A: 3".to_owned())]);
        assert_eq!(log.present, [false, false, false, false, true, false]);
        assert_eq!(log.samples.len(), 3);
        assert_eq!(log.samples[2].wy, -0.3);
        assert!(log.samples[2].ax.is_nan());
        assert!(log.speed_mps.is_none());
    }

    #[test]
    fn maps_columns_and_converts_units() {
        let mut o = opts();
        o.columns = ReadOptions::parse_columns(" t = time, wy=gyro_y ,az=acc_z,speed=v").unwrap();
        o.gyro_unit = "deg/s".parse().unwrap();
        o.accel_unit = "g".parse().unwrap();
        let csv = "time,temp,gyro_y,acc_z,v\r\n0,x,180,1,2.0\r\n0.01,y,-90,0.5,2.1\r\n";
        let log = read(csv.as_bytes(), &o).unwrap();
        assert!((log.samples[0].wy - core::f64::consts::PI).abs() < 1e-12);
        assert!((log.samples[1].az - 0.5 * crate::math::G).abs() < 1e-12);
        assert_eq!(log.speed_mps, Some(alloc::vec![2.0, 2.1]));
        assert_eq!(log.present, [false, false, true, false, true, false]);
    }

    #[test]
    fn parse_columns_refuses_bad_specs() {
        for spec in ["wy", "foo=bar", "wy=a,wy=b", "wy=", "wy=a,wx=a", "az=wy", "t=wz"] {
            let e = ReadOptions::parse_columns(spec).unwrap_err();
            assert!(matches!(e.kind, LogErrorKind::InvalidOption { .. }), "{spec}: {e}");
        }
        let e = ReadOptions::parse_columns("az=wy").unwrap_err();
        assert!(e.to_string().contains("`az=wy`"), "{e}");
        // Swapped columns are fine: each file column feeds one of ours.
        assert!(ReadOptions::parse_columns("az=wy,wy=az").is_ok());
        assert_eq!(ReadOptions::parse_columns("").unwrap(), []);
    }

    #[test]
    fn units_parse() {
        assert_eq!("rad/s".parse::<GyroUnit>().unwrap(), GyroUnit::RadPerS);
        assert_eq!("DEG/S".parse::<GyroUnit>().unwrap(), GyroUnit::DegPerS);
        assert_eq!("m/s^2".parse::<AccelUnit>().unwrap(), AccelUnit::MPerS2);
        assert_eq!("m/s2".parse::<AccelUnit>().unwrap(), AccelUnit::MPerS2);
        assert!("rpm".parse::<GyroUnit>().is_err());
        assert!("ft/s2".parse::<AccelUnit>().is_err());
    }

    #[test]
    fn display_names_row_column_and_header_name() {
        let csv = "t,ax,az,wy\n0,0,9.8,0\n0.01,0,abc,0\n";
        let e = read(csv.as_bytes(), &opts()).unwrap_err();
        assert_eq!(format!("{e}"), "row 3, column 3 (`az`): not a number: `abc`");
        let e = read(b"", &opts()).unwrap_err();
        assert_eq!(format!("{e}"), "row 1: empty file: no header line");
    }

    #[test]
    fn wheelbase_from_log_override_or_refusal() {
        let csv = "t,wy\n0,0\n0.01,0\n";
        let mut log = read(csv.as_bytes(), &opts()).unwrap();
        let e = log.wheelbase(None).unwrap_err();
        assert_eq!(e.kind, LogErrorKind::NoWheelbase);
        let msg = format!("{e}");
        assert!(msg.contains("# wheelbase_m") && msg.contains("--wheelbase"), "{msg}");
        assert_eq!(log.wheelbase(Some(2.5)).unwrap(), 2.5);
        assert!(log.wheelbase(Some(-1.0)).is_err());
        assert!(log.wheelbase(Some(f64::NAN)).is_err());
        log.meta.wheelbase_m = Some(2.7);
        assert_eq!(log.wheelbase(None).unwrap(), 2.7);
        assert_eq!(log.wheelbase(Some(2.5)).unwrap(), 2.5);
    }

    #[test]
    fn quiet_gyro_at_zero_is_not_saturated_but_clipped_one_is() {
        let mut csv = String::from("t,wx,wy,wz\n");
        for i in 0..50 {
            let wy = if (20..24).contains(&i) { 4.363_323 } else { 0.1 * f64::from(i % 7) };
            let _ = writeln!(csv, "{},0,{wy},0", f64::from(i) * 0.01);
        }
        let e = read(csv.as_bytes(), &opts()).unwrap_err();
        assert_eq!((e.row, e.column), (22, Some(3)));
        assert_eq!(e.kind, LogErrorKind::SaturatedGyro { value_rad_s: 4.363_323, run: 4 });
        // The same peak for only two samples is a peak, not clipping.
        let two = csv.replace("0.22,0,4.363323", "0.22,0,4.3").replace("0.23,0,4.363323", "0.23,0,4.2");
        assert_eq!(two.matches("4.363323").count(), 2);
        assert!(read(two.as_bytes(), &opts()).is_ok());
    }

    /// `rows` samples of a 100 Hz log with `t` in `per_second` units per second.
    fn timed(per_second: f64, rows: usize, meta: &str) -> String {
        let mut csv = String::from(meta);
        csv.push_str("t,wy\n");
        for i in 0..rows {
            let _ = writeln!(csv, "{},0", i as f64 * per_second / 100.0);
        }
        csv
    }

    #[test]
    fn time_in_ms_or_us_is_read_in_seconds() {
        for (unit, per_second) in [(TimeUnit::Milliseconds, 1e3), (TimeUnit::Microseconds, 1e6)] {
            let o = ReadOptions { time_unit: unit, ..opts() };
            let log = read(timed(per_second, 5, "").as_bytes(), &o).unwrap();
            assert_eq!(log.samples[3].t, 0.03, "{unit}");
            assert!(log.meta.extra.is_empty(), "100 Hz: not resampled");
        }
        assert_eq!("µs".parse::<TimeUnit>().unwrap(), TimeUnit::Microseconds);
        assert_eq!("MS".parse::<TimeUnit>().unwrap(), TimeUnit::Milliseconds);
        assert!("min".parse::<TimeUnit>().is_err());
    }

    #[test]
    fn a_rate_that_fits_another_time_unit_names_it() {
        let e = read(timed(1e3, 5, "").as_bytes(), &opts()).unwrap_err();
        assert_eq!((e.row, e.column), (3, Some(1)));
        assert_eq!(e.kind, LogErrorKind::RateOutOfRange { rate_hz: 0.1, hint: Some(TimeUnit::Milliseconds) });
        assert_eq!(
            e.to_string(),
            "row 3, column 1 (`t`): sample rate 0.100 Hz is outside the supported 40–10000 Hz; `t` looks like \
             milliseconds: pass --time-unit ms"
        );
        let e = read(timed(1e6, 5, "").as_bytes(), &opts()).unwrap_err();
        assert!(matches!(e.kind, LogErrorKind::RateOutOfRange { hint: Some(TimeUnit::Microseconds), .. }), "{e}");
        let e = read(timed(1e3, 5, "# sample_rate_hz: 100\n").as_bytes(), &opts()).unwrap_err();
        assert!(matches!(e.kind, LogErrorKind::WrongRate { hint: Some(TimeUnit::Milliseconds), .. }), "{e}");
        assert_eq!(e.row, 1);
        // Seconds read as milliseconds: back to seconds.
        let o = ReadOptions { time_unit: TimeUnit::Milliseconds, ..opts() };
        let e = read(timed(1.0, 5, "").as_bytes(), &o).unwrap_err();
        assert!(e.to_string().ends_with("`t` looks like seconds: pass --time-unit s"), "{e}");
        // A rate that no unit makes right has no hint.
        let e = read(timed(5.0, 5, "").as_bytes(), &opts()).unwrap_err();
        assert!(matches!(e.kind, LogErrorKind::RateOutOfRange { hint: None, .. }), "{e}");
    }

    #[test]
    fn another_delimiter_reads_decimal_commas() {
        let o = ReadOptions { delimiter: b';', ..opts() };
        let csv = "t;ax;wy\n0,00;9,81;-0,5\n0,01;1e-3;2\n";
        let log = read(csv.as_bytes(), &o).unwrap();
        assert_eq!((log.samples[0].ax, log.samples[0].wy, log.samples[1].t), (9.81, -0.5, 0.01));
        assert_eq!(log.samples[1].ax, 1e-3);
        let tab = ReadOptions { delimiter: ReadOptions::parse_delimiter("tab").unwrap(), ..opts() };
        assert_eq!(read(b"t\twy\n0\t1,5\n0.01\t2\n", &tab).unwrap().samples[0].wy, 1.5);
        // A comma that cannot be a decimal comma is not a number, never half of one.
        for cell in ["1,2,3", "1.2,3", ","] {
            let e = read(format!("t;wy\n0;0\n0.01;{cell}\n").as_bytes(), &o).unwrap_err();
            assert_eq!(e.kind, LogErrorKind::NotANumber { cell: cell.into() }, "{cell}");
            assert_eq!((e.row, e.column), (3, Some(2)));
        }
        let long = format!("0,{}", "1".repeat(80));
        let e = read(format!("t;wy\n0;0\n0.01;{long}\n").as_bytes(), &o).unwrap_err();
        assert!(matches!(e.kind, LogErrorKind::NotANumber { .. }));
        // With the comma as delimiter, `9,81` is two cells.
        let e = read(b"t,wy\n0,9,81\n", &opts()).unwrap_err();
        assert_eq!(e.kind, LogErrorKind::WrongCellCount { expected: 2, found: 3 });
    }

    #[test]
    fn a_delimiter_set_directly_must_be_ascii() {
        let o = ReadOptions { delimiter: 0xc3, ..opts() };
        let e = read("t\u{c3}wy\n0\u{c3}0\n".as_bytes(), &o).unwrap_err();
        assert!(matches!(e.kind, LogErrorKind::InvalidOption { option: "delimiter", .. }), "{e}");
    }

    #[test]
    fn delimiters_parse() {
        assert_eq!(ReadOptions::parse_delimiter(";").unwrap(), b';');
        assert_eq!(ReadOptions::parse_delimiter("\\t").unwrap(), b'\t');
        assert_eq!(ReadOptions::parse_delimiter("\t").unwrap(), b'\t');
        assert_eq!(ReadOptions::parse_delimiter("|").unwrap(), b'|');
        for bad in ["", ";;", ".", "-", "+", "#", "\"", "a", "1", " ", "é"] {
            let e = ReadOptions::parse_delimiter(bad).unwrap_err();
            assert!(matches!(e.kind, LogErrorKind::InvalidOption { option: "delimiter", .. }), "{bad:?}");
        }
    }

    #[test]
    fn a_one_cell_header_with_another_delimiter_names_it() {
        let e = read(b"t;wy\n0;0\n0.01;0\n", &opts()).unwrap_err();
        assert_eq!(e.kind, LogErrorKind::WrongDelimiter { found: b';', header: "t;wy".into() });
        assert_eq!(
            e.to_string(),
            "row 1: the header `t;wy` is one cell, but holds `;`: the file's cells are separated by it; pass \
             --delimiter ';'"
        );
        let e = read(b"t\twy\n", &opts()).unwrap_err();
        assert!(e.to_string().ends_with("holds `\\t`: the file's cells are separated by it; pass --delimiter tab"));
        let o = ReadOptions { delimiter: b';', ..opts() };
        let e = read(b"t,wy\n0,0\n", &o).unwrap_err();
        assert!(e.to_string().ends_with("pass --delimiter ,"), "{e}");
    }

    #[test]
    fn a_missing_column_says_how_to_map_it() {
        let e = read(b"time,wy\n0,0\n0.01,0\n", &opts()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "row 1: missing required column `t`; the header has `time`, `wy`: map the file's column with --columns \
             t=<name>"
        );
    }

    #[test]
    fn error_stays_small() {
        // Results of the reader are passed around per file; keep the error cheap to move.
        assert!(core::mem::size_of::<LogError>() <= 128, "{}", core::mem::size_of::<LogError>());
    }
}

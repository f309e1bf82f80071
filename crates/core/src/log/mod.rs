//! The `vdamp-log-1` log format: types, writer and (in [`mod@read`]) the reader.
//!
//! CSV, UTF-8. Optional leading comment lines `# key: value` (known keys: `format`, `sample_rate_hz`,
//! `wheelbase_m`, `vehicle`; unknown keys are kept). Then a header naming at least `t` and `wy`; the full set
//! is `t,ax,ay,az,wx,wy,wz` (s, m/s², rad/s, ISO 8855 body frame), optionally `speed` (m/s).

use alloc::string::String;
use alloc::vec::Vec;

use crate::sample::Sample;

mod error;
pub mod read;
mod resample;
pub mod rules;
pub mod stream;

pub use read::{read, AccelUnit, GyroUnit, LogError, LogErrorKind, ReadOptions, TimeUnit};

/// The format name written into `# format:`.
pub const FORMAT: &str = "vdamp-log-1";

/// The six measurement channels in log order.
pub const CHANNELS: [&str; 6] = ["ax", "ay", "az", "wx", "wy", "wz"];

/// Header metadata of a log.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LogMeta {
    /// `# format:` (normally [`FORMAT`]).
    pub format: Option<String>,
    /// `# sample_rate_hz:` as declared.
    pub sample_rate_hz: Option<f64>,
    /// `# wheelbase_m:`.
    pub wheelbase_m: Option<f64>,
    /// `# vehicle:`.
    pub vehicle: Option<String>,
    /// Every other `# key: value`, in file order.
    pub extra: Vec<(String, String)>,
}

/// A log in memory: metadata and uniformly sampled measurements at 100 Hz.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Log {
    /// Header metadata.
    pub meta: LogMeta,
    /// Samples; channels the file does not have are NaN and flagged in `present`.
    pub samples: Vec<Sample>,
    /// Which of [`CHANNELS`] the file has.
    pub present: [bool; 6],
    /// Vehicle speed per sample, m/s, when the file has a `speed` column.
    pub speed_mps: Option<Vec<f64>>,
}

impl Log {
    /// A complete log of simulated samples.
    pub fn from_samples(samples: Vec<Sample>, wheelbase_m: Option<f64>, vehicle: Option<String>) -> Self {
        Self {
            meta: LogMeta {
                format: Some(FORMAT.into()),
                sample_rate_hz: Some(crate::SAMPLE_RATE_HZ),
                wheelbase_m,
                vehicle,
                extra: Vec::new(),
            },
            samples,
            present: [true; 6],
            speed_mps: None,
        }
    }

    /// Writes the log as `vdamp-log-1` CSV. Numbers are written with enough digits to read back exactly
    /// at the 16-bit resolution of a real box (7 significant digits for channels, µs for time).
    pub fn to_csv(&self) -> String {
        use core::fmt::Write as _;
        let mut s = String::with_capacity(64 * (self.samples.len() + 8));
        let _ = writeln!(s, "# format: {}", self.meta.format.as_deref().unwrap_or(FORMAT));
        let _ = writeln!(s, "# sample_rate_hz: {}", self.meta.sample_rate_hz.unwrap_or(crate::SAMPLE_RATE_HZ));
        if let Some(l) = self.meta.wheelbase_m {
            let _ = writeln!(s, "# wheelbase_m: {l}");
        }
        if let Some(v) = &self.meta.vehicle {
            let _ = writeln!(s, "# vehicle: {}", v.replace(['\n', '\r'], " "));
        }
        for (k, v) in &self.meta.extra {
            let _ = writeln!(s, "# {k}: {}", v.replace(['\n', '\r'], " "));
        }
        s.push('t');
        for (name, present) in CHANNELS.iter().zip(self.present) {
            if present {
                s.push(',');
                s.push_str(name);
            }
        }
        if self.speed_mps.is_some() {
            s.push_str(",speed");
        }
        s.push('\n');
        for (i, sample) in self.samples.iter().enumerate() {
            let _ = write!(s, "{:.6}", sample.t);
            for (value, present) in sample.channels().iter().zip(self.present) {
                if present {
                    let _ = write!(s, ",{}", Sig7(*value));
                }
            }
            if let Some(speed) = &self.speed_mps {
                let _ = write!(s, ",{}", Sig7(speed[i]));
            }
            s.push('\n');
        }
        s
    }
}

/// Formats a float with 7 significant digits, without exponent for the magnitudes a box produces.
struct Sig7(f64);

impl core::fmt::Display for Sig7 {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{}", if v.is_finite() { 0.0 } else { v });
        }
        let mag = crate::math::floor(crate::math::ln(v.abs()) / core::f64::consts::LN_10) as i32;
        let decimals = (6 - mag).clamp(0, 12) as usize;
        write!(f, "{v:.decimals$}")
    }
}

/// Reads `reader` to its end, but never more than `max_bytes`: a pipe or a device (`/dev/zero`) is read no
/// further than a file would be. The front ends read every input file through it.
///
/// # Errors
/// The reader's I/O error; [`std::io::ErrorKind::FileTooLarge`] once there is more than `max_bytes`.
#[cfg(feature = "std")]
pub fn read_bounded(reader: impl std::io::Read, max_bytes: usize) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    let limit = u64::try_from(max_bytes).unwrap_or(u64::MAX).saturating_add(1);
    reader.take(limit).read_to_end(&mut bytes)?;
    if bytes.len() > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            alloc::format!("more than the {max_bytes} bytes an input may have"),
        ));
    }
    Ok(bytes)
}

/// [`read_bounded`] of the file at `path`, as UTF-8 text, with the reader's limit [`read::DEFAULT_MAX_BYTES`].
///
/// # Errors
/// As [`read_bounded`], and [`std::io::ErrorKind::InvalidData`] for text that is not UTF-8.
#[cfg(feature = "std")]
pub fn read_text_file(path: &std::path::Path) -> std::io::Result<alloc::string::String> {
    let bytes = read_bounded(std::fs::File::open(path)?, read::DEFAULT_MAX_BYTES)?;
    alloc::string::String::from_utf8(bytes).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "std")]
    #[test]
    fn a_bounded_read_stops_after_the_limit() {
        assert_eq!(read_bounded(&b"abc"[..], 3).unwrap(), b"abc");
        let endless = std::io::repeat(0);
        let e = read_bounded(endless, 1000).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
    }

    #[test]
    fn writes_header_and_rows() {
        let samples = alloc::vec![
            Sample { t: 0.0, ax: 0.1, ay: 0.0, az: 9.80665, wx: 0.0, wy: -0.012_345_678, wz: 0.0 },
            Sample { t: 0.01, ax: 0.1, ay: 0.0, az: 9.8, wx: 0.0, wy: 1.5e-5, wz: 0.0 },
        ];
        let log = Log::from_samples(samples, Some(2.791), Some("test car".into()));
        let csv = log.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "# format: vdamp-log-1");
        assert_eq!(lines[1], "# sample_rate_hz: 100");
        assert_eq!(lines[2], "# wheelbase_m: 2.791");
        assert_eq!(lines[3], "# vehicle: test car");
        assert_eq!(lines[4], "t,ax,ay,az,wx,wy,wz");
        assert_eq!(lines[5], "0.000000,0.1000000,0,9.806650,0,-0.01234568,0");
        assert_eq!(lines[6], "0.010000,0.1000000,0,9.800000,0,0.00001500000,0");
    }
}

//! What `vdamp check` and `vdamp watch` share about their input: the options that describe another logger's
//! layout, and `-` for stdin.

use std::path::Path;

use clap::Args;
use vdamp_core::log::{AccelUnit, GyroUnit, LogError, ReadOptions, TimeUnit};

use crate::error::{CliError, CliResult};

/// How reports name a log read from stdin (`-`).
pub const STDIN_NAME: &str = "<stdin>";

/// The layout of another logger's CSV.
#[derive(Debug, Args)]
pub struct ReaderArgs {
    /// Column mapping for other loggers: `t=time,wy=gyro_y,az=acc_z,...` (our name = file's header name).
    #[arg(long, value_name = "MAP")]
    pub columns: Option<String>,
    /// Unit of the gyro columns: rad/s or deg/s.
    #[arg(long, default_value = "rad/s")]
    pub gyro_unit: String,
    /// Unit of the accelerometer columns: m/s2 or g.
    #[arg(long, default_value = "m/s2")]
    pub accel_unit: String,
    /// Unit of the time column: s, ms or us.
    #[arg(long, default_value = "s")]
    pub time_unit: String,
    /// The character between cells: `,` (vdamp-log-1), another ASCII punctuation character such as `;`, or
    /// `tab`. With any delimiter but the comma, a cell's decimal comma is read (`9,81` is 9.81).
    #[arg(long, default_value = ",", value_name = "CHAR")]
    pub delimiter: String,
}

impl ReaderArgs {
    /// The reader's options.
    ///
    /// # Errors
    /// Exit 2 naming the option that is invalid.
    pub fn read_options(&self) -> CliResult<ReadOptions> {
        fn invalid(option: &'static str) -> impl Fn(LogError) -> CliError {
            move |e| CliError::input(format!("--{option}: {e}"))
        }
        let mut opts = ReadOptions::default();
        if let Some(spec) = &self.columns {
            opts.columns = ReadOptions::parse_columns(spec).map_err(|e| CliError::input(format!("--columns: {e}")))?;
        }
        opts.gyro_unit = self.gyro_unit.parse::<GyroUnit>().map_err(invalid("gyro-unit"))?;
        opts.accel_unit = self.accel_unit.parse::<AccelUnit>().map_err(invalid("accel-unit"))?;
        opts.time_unit = self.time_unit.parse::<TimeUnit>().map_err(invalid("time-unit"))?;
        opts.delimiter = ReadOptions::parse_delimiter(&self.delimiter).map_err(invalid("delimiter"))?;
        Ok(opts)
    }
}

/// Whether `path` is `-`, stdin.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How reports and messages name the input at `path`: [`STDIN_NAME`] for `-`.
pub fn name(path: &Path) -> String {
    if is_stdin(path) {
        STDIN_NAME.to_string()
    } else {
        path.display().to_string()
    }
}

/// Stdin can be read once: at most one `-` among `paths`.
///
/// # Errors
/// Exit 2 for a second `-`.
pub fn stdin_at_most_once(paths: &[std::path::PathBuf]) -> CliResult<()> {
    if paths.iter().filter(|p| is_stdin(p)).count() > 1 {
        return Err(CliError::input("`-` (stdin) is given more than once; stdin can be read once"));
    }
    Ok(())
}

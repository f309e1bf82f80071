//! Fuzz target: the log reader must never panic, and whatever it accepts must be a sound 100 Hz log.
//!
//! The first byte picks the options (units, a column mapping, a small size limit, time in ms, `;` with decimal
//! commas), so the fuzzer explores those paths too; the rest is the file. The same bytes also go line by line
//! through the stream reader (`log::stream::LineReader`), which must never panic either and give sound samples.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vdamp_core::log::stream::{Line, LineReader};
use vdamp_core::log::{read, AccelUnit, GyroUnit, ReadOptions, TimeUnit};

fn options(flags: u8) -> ReadOptions {
    let mut o = ReadOptions::default();
    if flags & 1 != 0 {
        o.gyro_unit = GyroUnit::DegPerS;
    }
    if flags & 2 != 0 {
        o.accel_unit = AccelUnit::G;
    }
    if flags & 4 != 0 {
        o.columns = ReadOptions::parse_columns("t=time,wy=gyro_y,az=acc_z,speed=v").expect("valid mapping");
    }
    if flags & 8 != 0 {
        o.max_bytes = 256;
    }
    if flags & 16 != 0 {
        o.time_unit = TimeUnit::Milliseconds;
    }
    if flags & 32 != 0 {
        o.delimiter = b';';
    }
    o
}

/// The stream reader on `bytes`: every sample it gives has a finite, increasing time and finite present channels.
fn stream(bytes: &[u8], opts: &ReadOptions) {
    let mut reader = LineReader::new(opts.clone()).expect("valid options");
    let mut last_t = f64::NEG_INFINITY;
    for line in bytes.split(|&b| b == b'\n') {
        let step = reader.push_line(line);
        if step.starts_log {
            last_t = f64::NEG_INFINITY;
        }
        if let Ok(Line::Sample { sample, .. }) = step.line {
            assert!(sample.t.is_finite() && sample.t > last_t, "time increases within a log: {sample:?}");
            last_t = sample.t;
            assert!(sample.wy.is_finite());
            for (v, p) in sample.channels().iter().zip(reader.present()) {
                assert_eq!(v.is_finite(), p, "present channels are finite, absent ones NaN: {sample:?}");
            }
        }
    }
    let _ = reader.finish();
}

fuzz_target!(|data: &[u8]| {
    let Some((&flags, bytes)) = data.split_first() else { return };
    let opts = options(flags);
    stream(bytes, &opts);
    let Ok(log) = read(bytes, &opts) else { return };
    assert!(log.samples.len() >= 2 || log.meta.extra.iter().any(|(k, _)| k == "resampled_from_hz"));
    assert!(log.present[4], "wy is required");
    for s in &log.samples {
        assert!(s.t.is_finite());
        for (v, p) in s.channels().iter().zip(log.present) {
            assert_eq!(v.is_finite(), p, "present channels are finite, absent ones NaN: {s:?}");
        }
    }
    assert!(log.samples.windows(2).all(|w| w[1].t > w[0].t), "time increases");
    if let Some(speed) = &log.speed_mps {
        assert_eq!(speed.len(), log.samples.len());
        assert!(speed.iter().all(|v| v.is_finite()));
    }
    // The writer must cope with anything the reader accepts.
    let _ = log.to_csv();
});

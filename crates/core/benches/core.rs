//! Benchmarks of vdamp-core (divan): `cargo bench -p vdamp-core`.

use vdamp_core::log::{read, ReadOptions};
use vdamp_core::{Log, Sample};

fn main() {
    divan::main();
}

/// A full-channel log of `seconds` at `rate_hz`, as the writer formats it.
fn log_csv(seconds: f64, rate_hz: f64) -> String {
    let n = (seconds * rate_hz) as usize + 1;
    let samples = (0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let s = (7.0 * t).sin();
            Sample { t, ax: 0.1 * s, ay: 0.02 * s, az: 9.81 + s, wx: 0.01 * s, wy: 0.2 * s, wz: 0.003 * s }
        })
        .collect();
    let mut log = Log::from_samples(samples, Some(2.791), Some("bench".into()));
    log.meta.sample_rate_hz = Some(rate_hz);
    log.to_csv()
}

/// Reading a 10 s, 100 Hz log (1001 rows, all six channels): parsing and checks, no resampling.
#[divan::bench]
fn read_10s_100hz(bencher: divan::Bencher) {
    let csv = log_csv(10.0, 100.0);
    let opts = ReadOptions::default();
    bencher.bench(|| read(divan::black_box(csv.as_bytes()), &opts));
}

/// Reading a 10 s, 400 Hz log (4001 rows) and resampling it to 100 Hz.
#[divan::bench]
fn read_10s_400hz_resampled(bencher: divan::Bencher) {
    let csv = log_csv(10.0, 400.0);
    let opts = ReadOptions::default();
    bencher.bench(|| read(divan::black_box(csv.as_bytes()), &opts));
}

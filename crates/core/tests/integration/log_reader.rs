//! The log reader against the bad fixtures (`fixtures/bad/`), the writer (round trip), and the resampler's
//! accuracy.

use std::path::PathBuf;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use vdamp_core::log::{read, LogError, LogErrorKind, ReadOptions, CHANNELS};
use vdamp_core::{Log, Sample};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad").join(name)
}

fn read_fixture(name: &str, opts: &ReadOptions) -> Result<Log, LogError> {
    let bytes = std::fs::read(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    read(&bytes, opts)
}

/// One bad fixture: the options to read it with, the expected row and column, and a check of the kind.
struct Case {
    file: &'static str,
    opts: fn() -> ReadOptions,
    row: usize,
    column: Option<(usize, &'static str)>,
    kind: fn(&LogErrorKind) -> bool,
}

fn plain() -> ReadOptions {
    ReadOptions::default()
}

fn mapped() -> ReadOptions {
    ReadOptions {
        columns: ReadOptions::parse_columns("t=time,wy=gyro_y,az=acc_z").expect("valid mapping"),
        ..ReadOptions::default()
    }
}

fn small() -> ReadOptions {
    ReadOptions { max_bytes: 100, ..ReadOptions::default() }
}

fn names(list: &[String]) -> Vec<&str> {
    list.iter().map(String::as_str).collect()
}

const CASES: &[Case] = &[
    Case { file: "empty.csv", opts: plain, row: 1, column: None, kind: |k| *k == LogErrorKind::Empty },
    Case { file: "comments_only.csv", opts: plain, row: 1, column: None, kind: |k| *k == LogErrorKind::Empty },
    Case { file: "header_only.csv", opts: plain, row: 4, column: None, kind: |k| *k == LogErrorKind::HeaderOnly },
    Case {
        file: "too_few_rows.csv",
        opts: plain,
        row: 5,
        column: None,
        kind: |k| *k == LogErrorKind::TooFewRows { rows: 1 },
    },
    Case {
        file: "missing_wy.csv",
        opts: plain,
        row: 4,
        column: None,
        kind: |k| {
            matches!(k, LogErrorKind::MissingColumn { name: "wy", header }
                if names(header) == ["t", "ax", "ay", "az", "wx", "wz"])
        },
    },
    Case {
        file: "missing_t.csv",
        opts: plain,
        row: 4,
        column: None,
        kind: |k| matches!(k, LogErrorKind::MissingColumn { name: "t", header } if names(header) == ["time", "wy"]),
    },
    Case {
        file: "unknown_mapped_column.csv",
        opts: mapped,
        row: 1,
        column: None,
        kind: |k| {
            matches!(k, LogErrorKind::UnknownMappedColumn { ours, theirs, header }
                if ours == "wy" && theirs == "gyro_y" && names(header) == ["time", "gyro", "acc_z"])
        },
    },
    Case {
        file: "duplicate_column.csv",
        opts: plain,
        row: 4,
        column: Some((7, "wy")),
        kind: |k| matches!(k, LogErrorKind::DuplicateColumn { name } if name == "wy"),
    },
    Case {
        file: "wrong_cell_count.csv",
        opts: plain,
        row: 8,
        column: None,
        kind: |k| *k == LogErrorKind::WrongCellCount { expected: 7, found: 8 },
    },
    Case {
        file: "non_numeric.csv",
        opts: plain,
        row: 8,
        column: Some((4, "az")),
        kind: |k| matches!(k, LogErrorKind::NotANumber { cell } if cell == "abc"),
    },
    Case {
        file: "empty_cell.csv",
        opts: plain,
        row: 7,
        column: Some((6, "wy")),
        kind: |k| *k == LogErrorKind::EmptyCell,
    },
    Case {
        file: "nan.csv",
        opts: plain,
        row: 9,
        column: Some((6, "wy")),
        kind: |k| matches!(k, LogErrorKind::NonFinite { cell } if cell == "NaN"),
    },
    Case {
        file: "inf.csv",
        opts: plain,
        row: 10,
        column: Some((4, "az")),
        kind: |k| matches!(k, LogErrorKind::NonFinite { cell } if cell == "inf"),
    },
    Case {
        file: "implausible_value.csv",
        opts: plain,
        row: 10,
        column: Some((2, "ax")),
        kind: |k| matches!(k, LogErrorKind::ImplausibleValue { cell } if cell == "1e9"),
    },
    Case {
        file: "non_monotonic.csv",
        opts: plain,
        row: 11,
        column: Some((1, "t")),
        kind: |k| *k == LogErrorKind::NonMonotonicTime { prev: 0.05, t: 0.045 },
    },
    Case {
        file: "irregular.csv",
        opts: plain,
        row: 10,
        column: Some((1, "t")),
        kind: |k| {
            matches!(k, LogErrorKind::IrregularTime { interval_s, expected_s }
                if (interval_s - 0.0115).abs() < 1e-9 && (expected_s - 0.01).abs() < 1e-9)
        },
    },
    Case {
        file: "gap.csv",
        opts: plain,
        row: 11,
        column: Some((1, "t")),
        kind: |k| matches!(k, LogErrorKind::Gap { interval_s, .. } if (interval_s - 0.05).abs() < 1e-9),
    },
    Case {
        file: "wrong_rate.csv",
        opts: plain,
        row: 2,
        column: None,
        kind: |k| {
            matches!(k, LogErrorKind::WrongRate { declared_hz, measured_hz, hint: None }
                if *declared_hz == 200.0 && (measured_hz - 100.0).abs() < 1e-6)
        },
    },
    Case {
        file: "rate_too_low.csv",
        opts: plain,
        row: 6,
        column: Some((1, "t")),
        kind: |k| matches!(k, LogErrorKind::RateOutOfRange { rate_hz, hint: None } if (rate_hz - 20.0).abs() < 1e-6),
    },
    Case {
        file: "saturated_gyro.csv",
        opts: plain,
        row: 10,
        column: Some((6, "wy")),
        kind: |k| *k == LogErrorKind::SaturatedGyro { value_rad_s: 4.363_32, run: 4 },
    },
    Case {
        file: "too_large.csv",
        opts: small,
        row: 0,
        column: None,
        kind: |k| matches!(k, LogErrorKind::TooLarge { len, max: 100 } if *len > 100),
    },
    Case {
        file: "binary.csv",
        opts: plain,
        row: 3,
        column: None,
        kind: |k| *k == LogErrorKind::Binary { offset: 14, byte: 0 },
    },
    Case {
        file: "not_utf8.csv",
        opts: plain,
        row: 4,
        column: None,
        kind: |k| matches!(k, LogErrorKind::Binary { byte: 0xeb, .. }),
    },
    Case {
        file: "bad_wheelbase.csv",
        opts: plain,
        row: 2,
        column: None,
        kind: |k| matches!(k, LogErrorKind::BadMetaValue { key: "wheelbase_m", value, .. } if value == "long"),
    },
    Case {
        file: "non_positive_wheelbase.csv",
        opts: plain,
        row: 2,
        column: None,
        kind: |k| matches!(k, LogErrorKind::BadMetaValue { key: "wheelbase_m", value, .. } if value == "-2.791"),
    },
    Case {
        file: "wheelbase_in_mm.csv",
        opts: plain,
        row: 2,
        column: None,
        kind: |k| matches!(k, LogErrorKind::BadMetaValue { key: "wheelbase_m", value, .. } if value == "2791"),
    },
    Case {
        file: "bad_sample_rate.csv",
        opts: plain,
        row: 2,
        column: None,
        kind: |k| matches!(k, LogErrorKind::BadMetaValue { key: "sample_rate_hz", value, .. } if value == "fast"),
    },
    Case {
        file: "duplicate_meta_key.csv",
        opts: plain,
        row: 4,
        column: None,
        kind: |k| *k == LogErrorKind::DuplicateMetaKey { key: "wheelbase_m" },
    },
    Case {
        file: "unsupported_format.csv",
        opts: plain,
        row: 1,
        column: None,
        kind: |k| matches!(k, LogErrorKind::UnsupportedFormat { found } if found == "vdamp-log-2"),
    },
];

#[test]
fn every_bad_fixture_is_refused_with_its_kind_row_and_column() {
    let mut failures = Vec::new();
    for case in CASES {
        match read_fixture(case.file, &(case.opts)()) {
            Ok(_) => failures.push(format!("{}: accepted", case.file)),
            Err(e) => {
                let column = e.column.zip(e.column_name.clone());
                let want = case.column.map(|(c, n)| (c, n.to_owned()));
                if e.row != case.row || column != want || !(case.kind)(&e.kind) {
                    failures.push(format!("{}: got {e:?} ({e})", case.file));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn no_wheelbase_fixture_reads_but_names_both_ways_to_give_one() {
    let log = read_fixture("no_wheelbase.csv", &plain()).expect("a valid log");
    let e = log.wheelbase(None).unwrap_err();
    assert_eq!(e.kind, LogErrorKind::NoWheelbase);
    assert_eq!(e.to_string(), "no wheelbase: add `# wheelbase_m: 2.791` to the log or pass --wheelbase");
    assert_eq!(log.wheelbase(Some(2.6)), Ok(2.6));
}

#[test]
fn every_fixture_and_readme_row_has_a_test() {
    // A fixture added without a case (or a README line) fails here rather than going untested.
    let readme = std::fs::read_to_string(fixture("README.md")).expect("fixtures/bad/README.md");
    for entry in std::fs::read_dir(fixture("")).expect("fixtures/bad") {
        let name = entry.expect("dir entry").file_name().into_string().expect("UTF-8 name");
        if name == "README.md" {
            continue;
        }
        // The criterion's fixtures are read and refused in `criterion::bad_crossing_fixtures_are_refused`.
        let criterion = [
            "truncated.csv",
            "no_crossing.csv",
            "only_one_axle.csv",
            "too_fast.csv",
            "too_slow.csv",
            "clipped_az.csv",
            "flat_top_wy.csv",
            "turned_about_z.csv",
            "az_in_g.csv",
            "z_down.csv",
            "upside_down.csv",
            "spike.csv",
            "gyro_in_deg_s.csv",
        ];
        let tested =
            name == "no_wheelbase.csv" || criterion.contains(&name.as_str()) || CASES.iter().any(|c| c.file == name);
        assert!(tested, "{name} has no test case");
        assert!(readme.contains(&format!("`{name}`")), "{name} is not in README.md");
    }
}

#[test]
fn the_same_bytes_with_a_larger_limit_are_fine() {
    // Positive control for `too_large.csv`: the refusal is the limit's, not the content's.
    assert!(read_fixture("too_large.csv", &plain()).is_ok());
}

#[test]
fn error_display_names_row_column_and_name() {
    let e = read_fixture("non_numeric.csv", &plain()).unwrap_err();
    assert_eq!(e.to_string(), "row 8, column 4 (`az`): not a number: `abc`");
    let e = read_fixture("missing_wy.csv", &plain()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "row 4: missing required column `wy`; the header has `t`, `ax`, `ay`, `az`, `wx`, `wz`: map the file's \
         column with --columns wy=<name>"
    );
}

// ---------------------------------------------------------------------------------------------------------
// Round trip through the writer.

/// Relative and absolute tolerance of the writer's 7 significant digits.
fn close7(a: f64, b: f64) -> bool {
    (a - b).abs() <= 5.1e-7 * a.abs() + 1e-12
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![-2e3..2e3_f64, -1e-3..1e-3_f64, Just(0.0)]
}

fn sample_log() -> impl Strategy<Value = Log> {
    (2usize..300, 0u32..1_000_000, any::<[bool; 6]>(), any::<bool>(), any::<Option<f64>>()).prop_flat_map(
        |(n, t0_ms, mut present, has_speed, wheelbase)| {
            present[4] = true; // wy is required
            let rows = proptest::collection::vec(
                ([value(), value(), value()], [-5.0..5.0_f64, -5.0..5.0_f64, -5.0..5.0_f64], 0.0..40.0_f64),
                n,
            );
            rows.prop_map(move |rows| {
                let t0 = f64::from(t0_ms) * 1e-3;
                let samples: Vec<Sample> = rows
                    .iter()
                    .enumerate()
                    .map(|(i, (a, w, _))| Sample {
                        t: t0 + i as f64 * 0.01,
                        ax: if present[0] { a[0] } else { f64::NAN },
                        ay: if present[1] { a[1] } else { f64::NAN },
                        az: if present[2] { a[2] } else { f64::NAN },
                        wx: if present[3] { w[0] } else { f64::NAN },
                        wy: w[1],
                        wz: if present[5] { w[2] } else { f64::NAN },
                    })
                    .collect();
                let wheelbase = wheelbase.map(|w| 2.3 + (w.abs() % 0.8));
                let mut log = Log::from_samples(samples, wheelbase, Some("a car".into()));
                log.present = present;
                log.speed_mps = has_speed.then(|| rows.iter().map(|r| r.2).collect());
                log
            })
        },
    )
}

#[test]
fn round_trip_through_the_writer_keeps_the_samples() {
    let config = Config { cases: 256, failure_persistence: None, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    runner
        .run(&sample_log(), |log| {
            let back = read(log.to_csv().as_bytes(), &ReadOptions::default())
                .map_err(|e| TestCaseError::fail(format!("refused: {e}")))?;
            prop_assert_eq!(back.samples.len(), log.samples.len());
            prop_assert_eq!(back.present, log.present);
            prop_assert_eq!(&back.meta, &log.meta);
            for (a, b) in log.samples.iter().zip(&back.samples) {
                prop_assert!((a.t - b.t).abs() <= 5e-7 + 1e-12 * a.t.abs(), "t {} vs {}", a.t, b.t);
                for (i, (x, y)) in a.channels().iter().zip(b.channels()).enumerate() {
                    if log.present[i] {
                        prop_assert!(close7(*x, y), "{}: {} vs {}", CHANNELS[i], x, y);
                    } else {
                        prop_assert!(y.is_nan());
                    }
                }
            }
            match (&log.speed_mps, &back.speed_mps) {
                (Some(a), Some(b)) => prop_assert!(a.iter().zip(b).all(|(x, y)| close7(*x, *y))),
                (None, None) => {}
                _ => prop_assert!(false, "speed column lost or invented"),
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn round_trip_detects_a_changed_sample() {
    // Negative control for the round-trip comparison: a value changed in the 6th digit is noticed.
    assert!(!close7(1.234_567, 1.234_577));
    assert!(close7(1.234_567_4, 1.234_567));
}

// ---------------------------------------------------------------------------------------------------------
// Resampling.

/// Writes a log of `f(t)` in `wy` (and `az`) at `rate_hz`, starting at `t0`, and reads it back.
fn resampled(rate_hz: f64, t0: f64, seconds: f64, f: impl Fn(f64) -> f64) -> Log {
    let n = (seconds * rate_hz) as usize + 1;
    let samples = (0..n)
        .map(|i| {
            let t = t0 + i as f64 / rate_hz;
            Sample { t, ax: 0.1, ay: 0.0, az: 9.81 + f(t), wx: 0.0, wy: f(t), wz: 0.0 }
        })
        .collect();
    let mut log = Log::from_samples(samples, Some(2.7), None);
    log.meta.sample_rate_hz = Some(rate_hz);
    read(log.to_csv().as_bytes(), &ReadOptions::default()).expect("a valid log")
}

/// Least-squares amplitude and phase of a `freq` Hz sine in `(t, y)`.
fn fit_sine(t: &[f64], y: &[f64], freq: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * freq;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, y) in t.iter().zip(y) {
        let (s, c) = (w * t).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y * s;
        yc += y * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det; // coefficient of sin
    let b = (yc * ss - ys * sc) / det; // coefficient of cos
    (a.hypot(b), b.atan2(a))
}

/// Samples at least `edge` seconds from both ends (outside the filter's edge transient).
fn interior(log: &Log, edge: f64) -> (Vec<f64>, Vec<f64>) {
    let (first, last) = (log.samples[0].t, log.samples[log.samples.len() - 1].t);
    log.samples.iter().filter(|s| s.t >= first + edge && s.t <= last - edge).map(|s| (s.t, s.wy)).unzip()
}

#[test]
fn sine_at_other_rates_comes_back_at_100_hz_with_amplitude_and_phase() {
    let (amp, phase, freq) = (0.2, 0.7, 2.0);
    let sine = |t: f64| amp * (2.0 * std::f64::consts::PI * freq * t + phase).sin();
    for rate in [200.0, 400.0, 50.0, 120.0] {
        let t0 = 0.37;
        let log = resampled(rate, t0, 6.0, sine);
        // Grid: starts at the first input time stamp, uniform at 0.01 s, 100 Hz declared.
        assert_eq!(log.samples[0].t, t0, "{rate} Hz");
        assert_eq!(log.samples.len(), 601, "{rate} Hz");
        for (k, s) in log.samples.iter().enumerate() {
            assert!((s.t - (t0 + k as f64 * 0.01)).abs() < 1e-12, "{rate} Hz: t[{k}] = {}", s.t);
        }
        assert_eq!(log.meta.sample_rate_hz, Some(100.0));
        // Amplitude and phase over the whole log, edges included.
        let (t, y): (Vec<f64>, Vec<f64>) = log.samples.iter().map(|s| (s.t, s.wy)).unzip();
        let (a, p) = fit_sine(&t, &y, freq);
        let dt = (p - phase) / (2.0 * std::f64::consts::PI * freq);
        assert!((a / amp - 1.0).abs() < 0.01, "{rate} Hz: amplitude {a}");
        assert!(dt.abs() < 1e-3, "{rate} Hz: time shift {dt} s");
        // And sample by sample, edges included: within 1 % of the amplitude.
        let worst = log.samples.iter().map(|s| (s.wy - sine(s.t)).abs()).fold(0.0, f64::max);
        assert!(worst < 0.01 * amp, "{rate} Hz: worst sample error {worst}");
        // az carries the same sine on 9.81: the DC passes exactly.
        let dc = log.samples.iter().map(|s| s.az - s.wy).sum::<f64>() / log.samples.len() as f64;
        assert!((dc - 9.81).abs() < 1e-6, "{rate} Hz: DC {dc}");
    }
}

#[test]
fn a_70_hz_tone_at_400_hz_does_not_alias_into_the_band() {
    let tone = |t: f64| (2.0 * std::f64::consts::PI * 70.0 * t + 0.3).sin();
    let log = resampled(400.0, 0.0, 6.0, tone);
    // Away from the ends (the first and last 0.25 s carry the filter's edge transient, see `read`).
    let (_, y) = interior(&log, 0.25);
    let rms_out = (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
    let attenuation_db = 20.0 * (rms_out / std::f64::consts::FRAC_1_SQRT_2).log10();
    assert!(attenuation_db < -40.0, "70 Hz attenuated by only {attenuation_db:.1} dB");
}

#[test]
fn a_70_hz_tone_is_positive_control_for_naive_decimation() {
    // Taking every 4th sample of the same tone aliases it to 30 Hz at full amplitude: the test above could fail.
    let rms = ((0..600)
        .map(|k| (2.0 * std::f64::consts::PI * 70.0 * (f64::from(k) * 0.01) + 0.3).sin().powi(2))
        .sum::<f64>()
        / 600.0)
        .sqrt();
    assert!(rms > 0.5);
}

#[test]
fn a_log_at_100_hz_within_tolerance_keeps_its_own_time_stamps() {
    let log = resampled(100.5, 1.0, 3.0, |t| 0.1 * t);
    assert!(log.meta.extra.is_empty());
    assert_eq!(log.meta.sample_rate_hz, Some(100.5));
    assert!((log.samples[1].t - (1.0 + 1.0 / 100.5)).abs() < 1e-6);
}

#[test]
fn resampling_keeps_speed_and_absent_channels() {
    let samples: Vec<Sample> =
        (0..400).map(|i| Sample { t: f64::from(i) / 200.0, wy: 0.01, ..Sample::default() }).collect();
    let mut log = Log::from_samples(samples, None, None);
    log.meta.sample_rate_hz = Some(200.0);
    log.present = [false, false, true, false, true, false];
    log.speed_mps = Some((0..400).map(|i| 2.0 + f64::from(i) * 1e-3).collect());
    let back = read(log.to_csv().as_bytes(), &ReadOptions::default()).expect("valid");
    assert_eq!(back.samples.len(), 200);
    assert_eq!(back.present, log.present);
    assert!(back.samples.iter().all(|s| s.ax.is_nan() && s.az == 0.0 && (s.wy - 0.01).abs() < 1e-12));
    let speed = back.speed_mps.expect("speed kept");
    assert_eq!(speed.len(), 200);
    // A ramp survives the resampler exactly, edges included.
    for (k, v) in speed.iter().enumerate() {
        assert!((v - (2.0 + k as f64 * 2e-3)).abs() < 1e-6, "speed[{k}] = {v}");
    }
    assert_eq!(back.meta.extra, [("resampled_from_hz".to_owned(), "200.000".to_owned())]);
}

// ---------------------------------------------------------------------------------------------------------
// Simulated crossings: what the box writes, the reader takes back, and the saturation rule leaves alone.

#[test]
fn simulated_crossings_read_back_and_stay_below_the_saturation_threshold() {
    use vdamp_core::log::read::SATURATION_MIN_RAD_S;
    use vdamp_core::{Bump, BumpShape, Scenario, SensorModel, Simulation};
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut peak: f64 = 0.0;
    // The envelope's corners: slowest and fastest, lowest and highest bump, a sharp trapezoid, ideal and
    // 16-bit boxes, an oil-empty front damper.
    for (speed_kmh, height_m, shape, sensor_seed, front_damper) in [
        (5.0, 0.04, BumpShape::CircularSegment, None, 1.0),
        (8.7, 0.05, BumpShape::CircularSegment, Some(1), 1.0),
        (12.0, 0.08, BumpShape::Trapezoid { ramp_m: 0.05 }, Some(2), 0.0),
        (12.0, 0.08, BumpShape::CircularSegment, None, 0.0),
    ] {
        let scenario = Scenario {
            speed_kmh,
            bump: Bump { shape, height_m, length_m: 0.3 },
            damper_state: [front_damper, front_damper, 1.0, 1.0],
            ..Scenario::default()
        };
        let sensor = sensor_seed.map_or_else(SensorModel::ideal, SensorModel::envelope);
        let sim = Simulation::new(&vehicle, &scenario, &sensor).expect("valid scenario");
        let samples = sim.run_to_vec().expect("simulation runs");
        let log = Log::from_samples(samples, Some(2.791), Some("Passat B8".into()));
        let back = read(log.to_csv().as_bytes(), &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{speed_kmh} km/h, {height_m} m: refused: {e}"));
        assert_eq!(back.samples.len(), log.samples.len());
        for (a, b) in log.samples.iter().zip(&back.samples) {
            assert!(a.channels().iter().zip(b.channels()).all(|(x, y)| close7(*x, y)));
        }
        for s in &log.samples {
            peak = peak.max(s.wx.abs()).max(s.wy.abs()).max(s.wz.abs());
        }
    }
    // Margin of the saturation rule: the envelope's corners peak at 0.46 rad/s (12 km/h, 80 mm trapezoid,
    // oil-empty front), below the lowest full scale the rule accepts as clipping, and a real peak is never
    // flat for three samples, so no real peak can be taken for clipping.
    assert!(peak < SATURATION_MIN_RAD_S, "peak angular rate {peak} rad/s");
}

// ---------------------------------------------------------------------------------------------------------
// No panics: a deterministic miniature of the cargo-fuzz target that runs on stable in every `cargo test`.

#[test]
fn truncated_and_corrupted_logs_never_panic() {
    let sine = |t: f64| 0.2 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
    let mut good = Vec::new();
    for rate in [100.0, 200.0, 50.0] {
        let samples: Vec<Sample> = (0..40)
            .map(|i| {
                let t = f64::from(i) / rate;
                Sample { t, ax: 0.1, ay: 0.0, az: 9.81, wx: 0.0, wy: sine(t), wz: 0.0 }
            })
            .collect();
        let mut log = Log::from_samples(samples, Some(2.791), Some("x".into()));
        log.meta.sample_rate_hz = Some(rate);
        good.push(log.to_csv().into_bytes());
    }
    let opts = ReadOptions::default();
    let mut accepted = 0;
    for bytes in &good {
        for end in 0..=bytes.len() {
            accepted += usize::from(read(&bytes[..end], &opts).is_ok());
        }
        // Seeded corruptions: set one byte to a value from a small alphabet of troublemakers.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..2000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mut b = bytes.clone();
            let at = (state % b.len() as u64) as usize;
            b[at] = b",\n.-e0#:\x00\xffn9"[(state >> 32) as usize % 12];
            accepted += usize::from(read(&b, &opts).is_ok());
        }
    }
    // Positive control: the loop did exercise the accepting path too.
    assert!(accepted > 100, "only {accepted} inputs accepted");
}

// ---------------------------------------------------------------------------------------------------------
// The line reader of streams.

use vdamp_core::log::stream::{Line, LineReader, Step};
use vdamp_core::log::TimeUnit;

/// Feeds `bytes` line by line; returns the samples of each log that ended well, and the errors.
fn stream(bytes: &[u8], opts: &ReadOptions) -> (Vec<Vec<Sample>>, Vec<LogError>) {
    let mut reader = LineReader::new(opts.clone()).expect("valid options");
    let (mut logs, mut errors, mut current) = (Vec::new(), Vec::new(), Vec::new());
    let take = |step: Step, current: &mut Vec<Sample>, logs: &mut Vec<Vec<Sample>>, errors: &mut Vec<LogError>| {
        match step.ended {
            Some(Ok(())) => logs.push(std::mem::take(current)),
            Some(Err(e)) => errors.push(e),
            None => {}
        }
        if step.starts_log {
            current.clear();
        }
        match step.line {
            Ok(Line::Sample { sample, .. }) => current.push(sample),
            Ok(_) => {}
            Err(e) => {
                errors.push(e);
                current.clear();
            }
        }
    };
    let mut lines = bytes.split(|&b| b == b'\n').peekable();
    while let Some(line) = lines.next() {
        if lines.peek().is_none() && line.is_empty() {
            break;
        }
        let step = reader.push_line(line);
        take(step, &mut current, &mut logs, &mut errors);
    }
    match reader.finish() {
        Some(Ok(())) => logs.push(current),
        Some(Err(e)) => errors.push(e),
        None => {}
    }
    (logs, errors)
}

fn repo(path: &str) -> Vec<u8> {
    std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(path)).expect(path)
}

#[test]
fn the_line_reader_gives_the_file_readers_samples_and_refusals() {
    let ms = ReadOptions { time_unit: TimeUnit::Milliseconds, ..ReadOptions::default() };
    let semicolon = ReadOptions { delimiter: b';', ..ReadOptions::default() };
    let cases = [
        ("fixtures/logs/intact.csv", ReadOptions::default()),
        ("fixtures/logs/rear_degraded.csv", ReadOptions::default()),
        ("fixtures/foreign/time_ms.csv", ms),
        ("fixtures/foreign/semicolon.csv", semicolon),
    ];
    let mut twice = Vec::new();
    for (path, opts) in &cases {
        let bytes = repo(path);
        let log = read(&bytes, opts).expect(path);
        let (logs, errors) = stream(&bytes, opts);
        assert!(errors.is_empty(), "{path}: {errors:?}");
        assert_eq!(logs, std::slice::from_ref(&log.samples), "{path}");
        if opts.delimiter == b',' && opts.time_unit == TimeUnit::Seconds {
            twice.extend_from_slice(&bytes);
            twice.push(b'\n');
        }
    }
    let (logs, errors) = stream(&twice, &ReadOptions::default());
    assert_eq!((logs.len(), errors.len()), (2, 0), "two logs one after the other");
    // The bad fixtures whose fault a line shows are refused at the file reader's row and column, with its kind.
    for name in
        ["non_numeric.csv", "empty_cell.csv", "nan.csv", "inf.csv", "implausible_value.csv", "non_monotonic.csv"]
            .into_iter()
            .chain(["gap.csv", "irregular.csv", "wrong_cell_count.csv", "missing_t.csv", "duplicate_column.csv"])
            .chain(["header_only.csv", "too_few_rows.csv", "binary.csv", "not_utf8.csv", "bad_wheelbase.csv"])
    {
        let bytes = std::fs::read(fixture(name)).expect(name);
        let file = read(&bytes, &plain()).expect_err(name);
        let (logs, errors) = stream(&bytes, &plain());
        assert!(logs.is_empty(), "{name}");
        assert_eq!(errors.first(), Some(&file), "{name}");
    }
}

#[test]
fn the_line_reader_never_panics_on_truncated_or_corrupted_streams() {
    let bytes = repo("fixtures/logs/intact.csv");
    let bytes = &bytes[..4000];
    for opts in [ReadOptions::default(), ReadOptions { delimiter: b';', ..ReadOptions::default() }] {
        let mut accepted = 0;
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..3000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mut b = bytes.to_vec();
            let at = (state % b.len() as u64) as usize;
            b[at] = b",;\n.-e0#:\x00\xffn9\r\t"[(state >> 32) as usize % 15];
            b.truncate(at + (state >> 40) as usize % 300);
            accepted += stream(&b, &opts).0.len();
        }
        assert!(opts.delimiter != b',' || accepted > 50, "only {accepted} streams accepted");
    }
}

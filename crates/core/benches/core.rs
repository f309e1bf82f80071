//! Benchmarks of vdamp-core (divan): `cargo bench -p vdamp-core`.

use divan::{black_box, Bencher};
use vdamp_core::log::{read, ReadOptions};
use vdamp_core::{Log, Sample, Scenario, SensorModel, Simulation};

fn main() {
    divan::main();
}

/// One 8 s standard crossing of the example car (default step), samples into a reused buffer.
#[divan::bench(args = [10.0e-3, 5.0e-3, 2.5e-3])]
fn crossing_8s(bencher: Bencher, step_s: f64) {
    let scenario = Scenario { step_s, ..Scenario::default() };
    let sim = Simulation::new(&vdamp_core::estimate::passat_b8(), &scenario, &SensorModel::ideal()).expect("valid");
    let mut out = vec![Sample::default(); sim.len()];
    bencher.bench_local(|| sim.run(black_box(&mut out)).expect("runs"));
}

/// [`crossing_8s`] at the default step with a real box's effects, on each path ([`PATHS`]).
#[divan::bench(args = PATHS)]
fn crossing_8s_real_box(bencher: Bencher, path: &str) {
    let sim = Simulation::new(&vdamp_core::estimate::passat_b8(), &Scenario::default(), &SensorModel::envelope(1))
        .expect("valid");
    let mut out = vec![Sample::default(); sim.len()];
    vdamp_core::vector::set_baseline_only(path == "baseline");
    bencher.bench_local(|| sim.run(black_box(&mut out)).expect("runs"));
    vdamp_core::vector::set_baseline_only(false);
}

/// Set-up of a crossing: validation, road envelope tabulation, static equilibrium.
#[divan::bench]
fn crossing_setup() -> Simulation {
    Simulation::new(black_box(&vdamp_core::estimate::passat_b8()), &Scenario::default(), &SensorModel::ideal())
        .expect("valid")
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

fn standard_crossing() -> (Vec<Sample>, f64) {
    let vehicle = vdamp_core::estimate::passat_b8();
    let sim = Simulation::new(&vehicle, &Scenario::default(), &SensorModel::envelope(1)).expect("valid");
    (sim.run_to_vec().expect("runs"), vehicle.wheelbase_m)
}

/// The hot loops' instructions: `"baseline"` (SSE2) or `"wide"` (AVX2 where the processor has it), with the
/// same bits either way ([`vdamp_core::vector`]).
const PATHS: [&str; 2] = ["baseline", "wide"];

/// `Evaluator::evaluate` of a whole 8 s crossing (detection, four ESDs, verdict), on each path ([`PATHS`]).
#[divan::bench(args = PATHS)]
fn evaluate_crossing(bencher: Bencher, path: &str) {
    use vdamp_core::criterion::{CriterionConfig, Limits};
    use vdamp_core::evaluator::Evaluator;
    let (samples, l) = standard_crossing();
    let mut ev = Evaluator::new(CriterionConfig::default(), Limits { front: 263.0, rear: 594.0 }, 2000);
    vdamp_core::vector::set_baseline_only(path == "baseline");
    bencher.bench_local(|| ev.evaluate(black_box(&samples), l).expect("judged"));
    vdamp_core::vector::set_baseline_only(false);
}

/// The combined method's model in the shipped file's shape (ten networks), with arbitrary values: the
/// forward pass costs the same whatever they are.
fn combined_model() -> vdamp_core::combined::CombinedModel {
    use vdamp_core::combined::network::{Network, CASES, HIDDEN};
    use vdamp_core::combined::{CombinedModel, FEATURES};
    let mut rng = vdamp_core::rng::Rng::new(5);
    let mut values = |n: usize| (0..n).map(|_| rng.range(-0.3, 0.3)).collect::<Vec<f64>>();
    let networks = (0..vdamp_core::sweep::FOLDS * vdamp_core::sweep::NETWORKS_PER_FOLD)
        .map(|_| {
            Network::new(values(HIDDEN * FEATURES), values(HIDDEN), values(CASES * HIDDEN), [0.0; CASES])
                .expect("the layout's lengths")
        })
        .collect();
    CombinedModel {
        mean: [0.0; FEATURES],
        scale: [1.0; FEATURES],
        networks,
        thresholds: [0.0; 2],
        damping: None,
        sides: None,
        same_car_damping: None,
    }
}

/// `evaluate_crossing` judged by the combined method (the default), its ten networks included, on each path.
#[divan::bench(args = PATHS)]
fn evaluate_crossing_combined(bencher: Bencher, path: &str) {
    use vdamp_core::criterion::{CriterionConfig, Limits};
    use vdamp_core::evaluator::{Evaluator, Method};
    let (samples, l) = standard_crossing();
    let mut ev = Evaluator::new(CriterionConfig::default(), Limits { front: 263.0, rear: 594.0 }, 2000);
    ev.set_method(Method::Combined(combined_model()));
    vdamp_core::vector::set_baseline_only(path == "baseline");
    bencher.bench_local(|| ev.evaluate(black_box(&samples), l).expect("judged"));
    vdamp_core::vector::set_baseline_only(false);
}

/// Training one of the combined method's networks as the sweep does (its batch, step and decay), for 3
/// epochs over 2000 random crossings, on each path.
#[divan::bench(args = PATHS, sample_count = 10)]
fn train_network_2000_crossings_3_epochs(bencher: Bencher, path: &str) {
    use vdamp_core::combined::fit::TRAINING;
    use vdamp_core::combined::network::{train, Training, CASES};
    use vdamp_core::combined::FEATURES;
    let mut rng = vdamp_core::rng::Rng::new(7);
    let data: Vec<([f64; FEATURES], usize)> =
        (0..2000).map(|i| (core::array::from_fn(|_| rng.range(-2.0, 2.0)), i % CASES)).collect();
    let training = Training { epochs: 3, ..TRAINING };
    vdamp_core::vector::set_baseline_only(path == "baseline");
    bencher.bench_local(|| train(data.len(), |i| data[i], black_box(&training)));
    vdamp_core::vector::set_baseline_only(false);
}

/// Streaming: pushing a whole 8 s crossing one sample at a time (divide by 801 for the mean per push), on each
/// path.
#[divan::bench(args = PATHS)]
fn stream_crossing_801_pushes(bencher: Bencher, path: &str) {
    use vdamp_core::criterion::{CriterionConfig, Limits};
    use vdamp_core::evaluator::StreamingEvaluator;
    let (samples, l) = standard_crossing();
    let mut stream = StreamingEvaluator::new(CriterionConfig::default(), Limits { front: 263.0, rear: 594.0 }, l, 1500);
    vdamp_core::vector::set_baseline_only(path == "baseline");
    bencher.bench_local(|| {
        stream.reset();
        let mut verdict = None;
        for s in &samples {
            if let Some(v) = stream.push(*s) {
                verdict = Some(v);
            }
        }
        verdict
    });
    vdamp_core::vector::set_baseline_only(false);
}

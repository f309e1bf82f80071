//! Benchmarks of the engine's hot paths. Run: `cargo bench -p vdamp-core`.
use divan::{black_box, Bencher};
use vdamp_core::{Sample, Scenario, SensorModel, Simulation, Vehicle};

fn main() {
    divan::main();
}

/// One 8 s standard crossing of the example car (default step), samples into a reused buffer.
#[divan::bench(args = [10.0e-3, 5.0e-3, 2.5e-3])]
fn crossing_8s(bencher: Bencher, step_s: f64) {
    let scenario = Scenario { step_s, ..Scenario::default() };
    let sim = Simulation::new(&Vehicle::passat_b8(), &scenario, &SensorModel::ideal()).expect("valid");
    let mut out = vec![Sample::default(); sim.len()];
    bencher.bench_local(|| sim.run(black_box(&mut out)).expect("runs"));
}

/// Set-up of a crossing: validation, road envelope tabulation, static equilibrium.
#[divan::bench]
fn crossing_setup() -> Simulation {
    Simulation::new(black_box(&Vehicle::passat_b8()), &Scenario::default(), &SensorModel::ideal()).expect("valid")
}

//! Repeats one piece of work on the benchmarks' standard crossing, for counting its instructions, which are the
//! same from run to run where times on a shared machine are not:
//!
//! ```sh
//! cargo build --release -p vdamp-core --features serde --example instruction_counts
//! valgrind --tool=callgrind target/release/examples/instruction_counts WHAT 1
//! valgrind --tool=callgrind target/release/examples/instruction_counts WHAT 21
//! ```
//!
//! The difference of the two totals over 20 is one repetition's count. `WHAT` is `combined` (`Evaluator::evaluate`
//! by the built-in service calibration's combined method, its side model included), `paper` (the paper's
//! criterion), `stream` (the crossing pushed sample by sample into a `StreamingEvaluator`) or `simulate`
//! (`Simulation::run` of the set-up crossing, box effects included).
use vdamp_core::criterion::CriterionConfig;
use vdamp_core::evaluator::{Evaluator, StreamingEvaluator};
use vdamp_core::{Sample, Scenario, SensorModel, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(what), Some(Ok(repeats))) = (args.get(1), args.get(2).map(|n| n.parse::<usize>())) else {
        eprintln!("usage: instruction_counts combined|paper|stream|simulate REPEATS");
        std::process::exit(2);
    };
    let vehicle = vdamp_core::estimate::passat_b8();
    let sim = Simulation::new(&vehicle, &Scenario::default(), &SensorModel::envelope(1)).expect("a valid crossing");
    let samples = sim.run_to_vec().expect("the crossing runs");
    let wheelbase_m = vehicle.wheelbase_m;
    let file = vdamp_core::sweep::limits::parse_limits(vdamp_core::judge::SERVICE_LIMITS_JSON, "service")
        .expect("the compiled-in limits");
    let method = file.method(None).expect("the file's method");
    let mut done = 0;
    match what.as_str() {
        "simulate" => {
            let mut out = vec![Sample::default(); sim.len()];
            for _ in 0..repeats {
                done += sim.run(std::hint::black_box(&mut out)).expect("the crossing runs");
            }
        }
        "stream" => {
            let mut stream = StreamingEvaluator::new(CriterionConfig::default(), file.limits(), wheelbase_m, 1500);
            stream.set_method(method);
            for _ in 0..repeats {
                stream.reset();
                done += samples.iter().filter_map(|s| stream.push(*s)).count();
            }
        }
        "combined" | "paper" => {
            let mut evaluator = Evaluator::new(CriterionConfig::default(), file.limits(), 2000);
            if what == "combined" {
                evaluator.set_method(method);
            }
            for _ in 0..repeats {
                done += usize::from(evaluator.evaluate(std::hint::black_box(&samples), wheelbase_m).is_ok());
            }
        }
        other => {
            eprintln!("{other}: not one of combined, paper, stream, simulate");
            std::process::exit(2);
        }
    }
    eprintln!("{done} done");
}

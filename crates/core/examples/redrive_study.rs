//! Is a refusal the crossing's or the car's? Each random validation case refused at its drawn speed is driven
//! again as the refusal asks, at 7, 8 and 9 km/h, each with a fresh box: at its drawn angle, and square on as the
//! station asks. The re-drives are judged by the built-in limits: a car whose re-drives are refused too would
//! never get a verdict.
//! Run: `cargo run --release -p vdamp-core --features serde --example redrive_study -- MIX SEED N`, e.g.
//! `-- axle_pairs 7002 2000` for `vdamp simulate --random 2000 --seed 7002 --mix axle_pairs`.
use std::collections::BTreeMap;

use vdamp_core::criterion::{CriterionConfig, Evaluation, Refusal};
use vdamp_core::evaluator::Evaluator;
use vdamp_core::validation::{random_case_in, Case, Mix};
use vdamp_core::{SensorModel, Simulation};

/// The three re-drives of the refused cars of one condition, at one angle.
#[derive(Default)]
struct Redrives {
    judged: usize,
    cars_never_judged: usize,
    judged_right: usize,
}

/// One condition's cases.
#[derive(Default)]
struct Tally {
    cases: usize,
    refused: usize,
    /// At the drawn angle, and square on.
    redrives: [Redrives; 2],
}

fn judge(evaluator: &mut Evaluator, case: &Case) -> Result<Evaluation, Refusal> {
    let samples = Simulation::new(&case.vehicle, &case.scenario, &case.sensor)
        .and_then(|sim| sim.run_to_vec())
        .expect("a validation case simulates");
    evaluator.evaluate(&samples, case.vehicle.wheelbase_m)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, mix, seed, n] = args.as_slice() else {
        eprintln!("usage: redrive_study MIX SEED N");
        std::process::exit(2);
    };
    let mix = Mix::ALL.into_iter().find(|m| m.name() == mix).expect("MIX is service or axle_pairs");
    let (seed, n): (u64, u64) = (seed.parse().expect("SEED is a number"), n.parse().expect("N is a number"));
    let file = vdamp_core::sweep::limits::parse_limits(vdamp_core::judge::DEFAULT_LIMITS_JSON, "default")
        .expect("the compiled-in limits");
    let mut evaluator = Evaluator::new(CriterionConfig::default(), file.limits(), 6000);
    evaluator.set_method(file.method(None).expect("the file's method"));
    let mut tally: BTreeMap<&str, Tally> = BTreeMap::new();
    for index in 0..n {
        let case = random_case_in(mix, seed, index);
        let row = tally.entry(case.name).or_default();
        row.cases += 1;
        if judge(&mut evaluator, &case).is_ok() {
            continue;
        }
        row.refused += 1;
        for (redrives, angle_deg) in row.redrives.iter_mut().zip([case.scenario.angle_deg, 90.0]) {
            let mut judged = 0;
            for (k, speed_kmh) in [7.0, 8.0, 9.0].into_iter().enumerate() {
                let mut again = case.clone();
                again.scenario.speed_kmh = speed_kmh;
                again.scenario.angle_deg = angle_deg;
                again.scenario.duration_s = 0.0;
                again.sensor = SensorModel::envelope(seed ^ (index << 8) ^ k as u64);
                if let Ok(e) = judge(&mut evaluator, &again) {
                    judged += 1;
                    redrives.judged_right += usize::from(e.condition == case.condition);
                }
            }
            redrives.judged += judged;
            redrives.cars_never_judged += usize::from(judged == 0);
        }
    }
    println!("set {seed} ({}), {n} cases, judged by the built-in default limits", mix.name());
    println!("re-driven at 7, 8 and 9 km/h: judged (of 3 per car) / cars with none judged / judged right, at the drawn angle | square on");
    println!("{:<16} {:>6} {:>8} {:>26} | {:<26}", "condition", "cases", "refused", "drawn angle", "square on");
    for (name, t) in &tally {
        let group = |r: &Redrives| {
            format!("{}/{} {} {}/{}", r.judged, 3 * t.refused, r.cars_never_judged, r.judged_right, r.judged)
        };
        println!(
            "{name:<16} {:>6} {:>8} {:>26} | {:<26}",
            t.cases,
            t.refused,
            group(&t.redrives[0]),
            group(&t.redrives[1])
        );
    }
}

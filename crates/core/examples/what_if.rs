//! What-if study of one case of a random validation set: the case simulated again with one condition
//! changed at a time (box, bump-stop gaps, rebound slope, bump height, absorbers, friction, speed and angle),
//! each judged by the combined method of a limits file, to find which condition decides its verdict. Run:
//! `cargo run --release -p vdamp-core --features serde --example what_if -- SEED INDEX LIMITS.json`, e.g.
//! `-- 2026 58 fixtures/limits/default.json` for log-0058 of `vdamp simulate --random 400 --seed 2026 --mix axle_pairs`.
use vdamp_core::criterion::CriterionConfig;
use vdamp_core::evaluator::Evaluator;
use vdamp_core::sweep::limits::LimitsInput;
use vdamp_core::validation::{random_case, Case};
use vdamp_core::{SensorModel, Simulation};

type Change = Box<dyn Fn(&mut Case)>;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, seed, index, limits] = args.as_slice() else {
        eprintln!("usage: what_if SEED INDEX LIMITS.json");
        std::process::exit(2);
    };
    let (seed, index): (u64, u64) =
        (seed.parse().expect("SEED is a number"), index.parse().expect("INDEX is a number"));
    let text = std::fs::read_to_string(limits).expect("the limits file reads");
    let limits: LimitsInput = serde_json::from_str(&text).expect("the limits file parses");
    let limits = limits.checked().expect("the limits file is valid");
    let mut evaluator = Evaluator::new(CriterionConfig::default(), limits.limits(), 4000);
    evaluator.set_method(
        limits.method(Some(vdamp_core::evaluator::MethodName::Combined)).expect("the file has the combined model"),
    );

    let mut changes: Vec<(String, Change)> = vec![
        ("as drawn".into(), Box::new(|_| {})),
        ("ideal box".into(), Box::new(|c| c.sensor = SensorModel::ideal())),
        ("no misalignment".into(), Box::new(|c| c.sensor.misalignment_rad = [0.0; 3])),
        ("no vibration".into(), Box::new(|c| c.sensor.vibration_m_s2 = 0.0)),
        ("front bump stop 67 mm".into(), Box::new(|c| c.vehicle.front.spring.bump_stop_clearance_m = 0.0675)),
        ("front bump stop 90 mm".into(), Box::new(|c| c.vehicle.front.spring.bump_stop_clearance_m = 0.09)),
        ("rear bump stop 90 mm".into(), Box::new(|c| c.vehicle.rear.spring.bump_stop_clearance_m = 0.09)),
        ("front rebound slope 1.4".into(), Box::new(|c| c.vehicle.front.damper.rebound_gain = 1.4)),
        ("front rebound slope 2.0".into(), Box::new(|c| c.vehicle.front.damper.rebound_gain = 2.0)),
        ("bump 60 mm".into(), Box::new(|c| c.scenario.bump.height_m = 0.060)),
        ("bump 40 mm".into(), Box::new(|c| c.scenario.bump.height_m = 0.040)),
        (
            "intact absorbers full".into(),
            Box::new(|c| c.scenario.damper_state.iter_mut().filter(|d| **d > 0.0).for_each(|d| *d = 1.0)),
        ),
        (
            "friction 80 N".into(),
            Box::new(|c| {
                c.vehicle.front.friction_n = 80.0;
                c.vehicle.rear.friction_n = 80.0;
            }),
        ),
        (
            "friction 145 N".into(),
            Box::new(|c| {
                c.vehicle.front.friction_n = 145.0;
                c.vehicle.rear.friction_n = 145.0;
            }),
        ),
    ];
    for angle in [80.0, 81.0, 82.5, 84.0, 85.0, 87.5, 90.0] {
        for speed in [6.0, 7.0, 7.6, 8.0, 8.73] {
            changes.push((
                format!("{speed} km/h, {angle} deg"),
                Box::new(move |c| {
                    c.scenario.speed_kmh = speed;
                    c.scenario.angle_deg = angle;
                }),
            ));
        }
    }

    let base = random_case(seed, index);
    println!(
        "case {index} of seed {seed}: {} at {:.2} km/h, {:.2} deg (scores above 0 fail the axle)",
        base.condition.name(),
        base.scenario.speed_kmh,
        base.scenario.angle_deg
    );
    println!("{:<26} {:<15} {:>12} {:>12}", "change", "verdict", "front score", "rear score");
    for (name, change) in &changes {
        let mut case = base.clone();
        change(&mut case);
        let samples = Simulation::new(&case.vehicle, &case.scenario, &case.sensor)
            .and_then(|sim| sim.run_to_vec())
            .expect("a validation case simulates");
        match evaluator.evaluate(&samples, case.vehicle.wheelbase_m) {
            Ok(e) => println!(
                "{name:<26} {:<15} {:>+12.2} {:>+12.2}",
                e.condition.name(),
                e.front.score.unwrap_or(f64::NAN),
                e.rear.score.unwrap_or(f64::NAN)
            ),
            Err(refusal) => println!("{name:<26} refused: {refusal}"),
        }
    }
}

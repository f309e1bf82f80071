//! Crossings outside the judged speeds must be refused as too slow or too fast at their own speed, never judged
//! at a speed inside the range: random validation cases (set 91) driven at 2.5–4.5 km/h and at 15.5–19 km/h.
//! Run: `cargo run --release -p vdamp-core --example speed_envelope_study`.
use vdamp_core::criterion::{CriterionConfig, Limits, Refusal};
use vdamp_core::evaluator::Evaluator;
use vdamp_core::rng::Rng;
use vdamp_core::validation::random_case;
use vdamp_core::Simulation;

fn main() {
    let mut ev = Evaluator::new(CriterionConfig::default(), Limits { front: 1.0, rear: 1.0 }, 6000);
    let mut r = Rng::new(91);
    for (name, speeds) in [("too slow", (2.5, 4.5)), ("too fast", (15.5, 19.0))] {
        let (mut refused_right, mut judged, mut other) = (0, 0, 0);
        let mut reasons = std::collections::BTreeMap::<&str, usize>::new();
        for i in 0..400 {
            let mut case = random_case(91, i);
            let kmh = r.range(speeds.0, speeds.1);
            case.scenario.speed_kmh = kmh;
            // Room for the rear axle and its oscillation range at this speed.
            case.scenario.duration_s = case.scenario.approach_s + (case.vehicle.wheelbase_m + 1.0) / (kmh / 3.6) + 3.5;
            let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).expect("a valid case");
            let s = sim.run_to_vec().expect("a crossing");
            match ev.evaluate(&s, case.vehicle.wheelbase_m) {
                Err(Refusal::SpeedOutOfRange { speed_kmh, min_kmh, .. })
                    if (speed_kmh < min_kmh) == (name == "too slow") =>
                {
                    refused_right += 1;
                }
                Ok(e) => {
                    judged += 1;
                    println!("{name} case {i}: {kmh:.1} km/h judged at {:.1} km/h", e.speed_mps * 3.6);
                }
                Err(e) => {
                    other += 1;
                    *reasons.entry(vdamp_core::validation::report::refusal_kind(&e)).or_default() += 1;
                    println!("{name} case {i}: {kmh:.1} km/h refused: {e}");
                }
            }
        }
        println!("{name}: refused as {name} {refused_right}, judged {judged}, refused otherwise {other} {reasons:?} (of 400)");
    }
}

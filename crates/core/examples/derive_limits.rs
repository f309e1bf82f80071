//! Provisional limit values until `vdamp sweep` lands: simulates a small grid of estimated vehicles (eight
//! masses at the average estimation level) at 6–11 km/h in three conditions and puts each axle's limit
//! where the sensitivity is largest among the limits that keep at least 95 % specificity on these crossings
//! (the paper's criterion overlaps on varied vehicles, so no limit separates them all; specificity comes
//! first because a station that fails intact cars is not trusted, and the paper reached 99.7 %).
//! Run: `cargo run --release -p vdamp-core --example derive_limits`.
use vdamp_core::criterion::{CriterionConfig, Evaluator, Limits};
use vdamp_core::estimate::{self, Concept, Level};
use vdamp_core::{AxleConcept, Scenario, SensorModel, Simulation};

fn main() {
    let mut ev = Evaluator::new(CriterionConfig::default(), Limits { front: 1.0, rear: 1.0 }, 4000);
    let mut intact: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut degraded: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut refused = 0;
    let mut runs = 0;
    for (mass, wheelbase, width, rim) in [
        (950.0, 2.4, 0.165, 14.0),
        (1100.0, 2.5, 0.185, 15.0),
        (1250.0, 2.55, 0.195, 15.0),
        (1400.0, 2.65, 0.205, 16.0),
        (1550.0, 2.7, 0.215, 16.0),
        (1700.0, 2.8, 0.225, 17.0),
        (1900.0, 2.95, 0.235, 18.0),
        (2150.0, 3.0, 0.245, 18.0),
    ] {
        for level in [Level::AVERAGE] {
            let concept = Concept {
                mass_kg: mass,
                wheelbase_m: wheelbase,
                front_axle_load_share: 0.56,
                track_front_m: 1.5,
                track_rear_m: 1.5,
                tire_width_m: width,
                tire_aspect_ratio: 0.55,
                rim_diameter_m: rim * 0.0254,
                front_concept: AxleConcept::MacPherson,
                rear_concept: AxleConcept::TwistBeam,
            };
            let vehicle = estimate::vehicle(&concept, &level);
            for speed in [6.0, 7.0, 8.0, 8.7, 9.5, 10.0, 11.0] {
                for (cond, dampers) in [(0, [1.0; 4]), (1, [0.0, 0.0, 1.0, 1.0]), (2, [1.0, 1.0, 0.0, 0.0])] {
                    let sc = Scenario { speed_kmh: speed, damper_state: dampers, ..Scenario::default() };
                    let sim = Simulation::new(&vehicle, &sc, &SensorModel::ideal()).expect("valid");
                    let samples = sim.run_to_vec().expect("runs");
                    runs += 1;
                    let Ok(e) = ev.evaluate(&samples, vehicle.wheelbase_m) else {
                        refused += 1;
                        continue;
                    };
                    let k = [e.front.k, e.rear.k];
                    for axle in 0..2 {
                        if cond == axle + 1 {
                            degraded[axle].push(k[axle]);
                        } else {
                            intact[axle].push(k[axle]);
                        }
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for axle in 0..2 {
        let mut candidates: Vec<f64> = intact[axle].iter().chain(&degraded[axle]).copied().collect();
        candidates.sort_by(f64::total_cmp);
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
        for w in candidates.windows(2) {
            let limit = (w[0] * w[1]).sqrt();
            let spec = intact[axle].iter().filter(|k| **k <= limit).count() as f64 / intact[axle].len() as f64;
            let sens = degraded[axle].iter().filter(|k| **k > limit).count() as f64 / degraded[axle].len() as f64;
            if spec >= 0.95 && sens > best.0 {
                best = (sens, limit, spec, sens);
            }
        }
        out.push(best);
    }
    println!(
        "{{\n  \"method\": \"paper_esd\",\n  \"front\": {:.1},\n  \"rear\": {:.1},\n  \"derivation\": \"provisional \
         until vdamp sweep: crates/core/examples/derive_limits.rs, {runs} simulated crossings ({refused} refused) of 8 estimated \
         vehicles (950-2150 kg, average level) at 6, 7, 8, 8.7, 9.5, 10, 11 km/h, intact / front oil-empty / rear \
         oil-empty; each limit maximises the sensitivity at >= 95 % specificity on them: front {:.1} % / {:.1} %, rear {:.1} % / \
         {:.1} % (specificity / sensitivity)\"\n}}",
        out[0].1,
        out[1].1,
        out[0].2 * 100.0,
        out[0].3 * 100.0,
        out[1].2 * 100.0,
        out[1].3 * 100.0
    );
}

//! A box turned about z by less than 90°: what the verdicts become, and whether the roll-to-pitch regression
//! at the front climb tells the turn from an oblique crossing. Random validation cases (set 93, the paper's
//! mix), the compiled-in limits. Run: `cargo run --release -p vdamp-core --features serde --example box_yaw_study`.
use vdamp_core::criterion::CriterionConfig;
use vdamp_core::evaluator::Evaluator;
use vdamp_core::judge::DEFAULT_LIMITS_JSON;
use vdamp_core::sweep::limits::parse_limits;
use vdamp_core::validation::random_case;
use vdamp_core::Simulation;

fn main() {
    let limits = parse_limits(DEFAULT_LIMITS_JSON, "built-in").expect("the compiled-in limits");
    let mut ev = Evaluator::new(CriterionConfig::default(), limits.limits(), 6000);
    ev.set_method(limits.method(None).expect("its method"));
    let cases = 300;
    for yaw_deg in [0.0_f64, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0] {
        let (mut same, mut changed, mut refused) = (0, 0, 0);
        let mut betas = Vec::new();
        for i in 0..cases {
            let case = random_case(93, i);
            let clean = {
                let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).expect("a valid case");
                ev.evaluate(&sim.run_to_vec().expect("a crossing"), case.vehicle.wheelbase_m).map(|e| e.condition)
            };
            // The box's output turned about z (the sensor model holds misalignments of up to 0.2 rad only).
            let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).expect("a valid case");
            let (sin, cos) = yaw_deg.to_radians().sin_cos();
            let s: Vec<_> = sim
                .run_to_vec()
                .expect("a crossing")
                .into_iter()
                .map(|x| vdamp_core::Sample {
                    ax: cos * x.ax + sin * x.ay,
                    ay: -sin * x.ax + cos * x.ay,
                    wx: cos * x.wx + sin * x.wy,
                    wy: -sin * x.wx + cos * x.wy,
                    ..x
                })
                .collect();
            match ev.evaluate(&s, case.vehicle.wheelbase_m) {
                Ok(e) => {
                    if Ok(e.condition) == clean {
                        same += 1;
                    } else {
                        changed += 1;
                    }
                    // The roll rate's regression on the pitch rate over the front climb.
                    let (lo, hi) = (
                        ((e.instants.front_excitation.start_s - s[0].t) * 100.0) as usize,
                        ((e.instants.front_excitation.end_s - s[0].t) * 100.0) as usize,
                    );
                    let q = 50;
                    let (mx, my) = (
                        s[..q].iter().map(|x| x.wx).sum::<f64>() / q as f64,
                        s[..q].iter().map(|x| x.wy).sum::<f64>() / q as f64,
                    );
                    let (mut xy, mut yy) = (0.0, 0.0);
                    for x in &s[lo..hi.min(s.len())] {
                        xy += (x.wx - mx) * (x.wy - my);
                        yy += (x.wy - my) * (x.wy - my);
                    }
                    betas.push(xy / yy);
                }
                Err(_) => refused += 1,
            }
        }
        betas.sort_by(f64::total_cmp);
        let q = |p: f64| betas.get(((betas.len() - 1) as f64 * p) as usize).copied().unwrap_or(f64::NAN);
        println!(
            "yaw {yaw_deg:>4}°: verdict as the square box {same}, changed {changed}, refused {refused}; \
             climb roll/pitch regression 1/50/99 %: {:+.3} {:+.3} {:+.3}",
            q(0.01),
            q(0.5),
            q(0.99)
        );
    }
}

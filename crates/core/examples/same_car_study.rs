//! Two crossings of one car against one: how much the damping estimate's 90 % range narrows, whether the
//! truth stays in it, and what the verdicts become. Random cars of the service mix (set 6061, a seed no
//! choice saw); the second crossing is the same car, dampers and bump at another speed (7–9 km/h or
//! 5.5–14.5 km/h, as the set draws) with another box noise. Judged with the compiled-in service calibration.
//! Run: `cargo run --release -p vdamp-core --features serde --example same_car_study`.
use vdamp_core::criterion::{CriterionConfig, Evaluation};
use vdamp_core::evaluator::{Evaluator, Method};
use vdamp_core::judge::{builtin_limits, same_car};
use vdamp_core::rng::Rng;
use vdamp_core::sweep::limits::parse_limits;
use vdamp_core::validation::{axle_truths, random_case_in, AxleTruth, Mix};
use vdamp_core::{SensorModel, Simulation};

#[derive(Default)]
struct Tally {
    axles: usize,
    width: f64,
    covered: usize,
    failed: usize,
}

impl Tally {
    fn add(&mut self, range: [f64; 3], share: f64, pass: bool) {
        self.axles += 1;
        self.width += range[2] - range[0];
        self.covered += usize::from((range[0]..=range[2]).contains(&share));
        self.failed += usize::from(!pass);
    }

    fn line(&self, what: &str) -> String {
        let n = self.axles.max(1) as f64;
        format!(
            "{what}: {} axles, mean range {:.1} points, truth in range {:.1} %, failed {:.1} % ({}/{})",
            self.axles,
            100.0 * self.width / n,
            100.0 * self.covered as f64 / n,
            100.0 * self.failed as f64 / n,
            self.failed,
            self.axles
        )
    }
}

fn main() {
    let (text, source) = builtin_limits("builtin:service").expect("a built-in").expect("known");
    let limits = parse_limits(text, source).expect("the compiled-in limits");
    let method = limits.method(None).expect("its method");
    let Method::Combined(model) = &method else { panic!("the service calibration is combined") };
    let model = model.clone();
    let mut ev = Evaluator::new(CriterionConfig::default(), limits.limits(), 6000);
    ev.set_method(method);
    let (seed, cars) = (6061, 2000);
    let mut r = Rng::new(seed);
    let mut tallies: [[Tally; 2]; 3] = Default::default();
    let mut refused = 0;
    for i in 0..cars {
        let case = random_case_in(Mix::Service, seed, i);
        let mut second = case.scenario.clone();
        second.speed_kmh = if r.uniform() < 0.5 { r.range(7.0, 9.0) } else { r.range(5.5, 14.5) };
        second.duration_s = second.approach_s + (case.vehicle.wheelbase_m + 1.0) / (second.speed_kmh / 3.6) + 3.5;
        let box2 = SensorModel { seed: case.sensor.seed ^ 0x5A3E_CA12, ..case.sensor };
        let mut judge = |scenario, sensor: &SensorModel| -> Option<Evaluation> {
            let sim = Simulation::new(&case.vehicle, scenario, sensor).expect("a valid case");
            ev.evaluate(&sim.run_to_vec().expect("a crossing"), case.vehicle.wheelbase_m).ok()
        };
        let (Some(a), Some(b)) = (judge(&case.scenario, &case.sensor), judge(&second, &box2)) else {
            refused += 1;
            continue;
        };
        let shares = case.scenario.damper_state;
        let truth = axle_truths(shares);
        let car = same_car(&[a, b], &model).expect("both judged by the combined method");
        for axle in 0..2 {
            let row = match truth[axle] {
                AxleTruth::Intact => 0,
                AxleTruth::Worn => 1,
                AxleTruth::Marginal => 2,
            };
            let share = f64::midpoint(shares[2 * axle], shares[2 * axle + 1]);
            let one = if axle == 0 { &a.front } else { &a.rear };
            let two = if axle == 0 { &car.front } else { &car.rear };
            tallies[row][0].add(one.damping_left.expect("tables"), share, one.pass);
            tallies[row][1].add(two.damping_left.expect("tables"), share, two.pass);
        }
    }
    println!("set {seed}: {cars} cars, {refused} with a crossing refused");
    for (row, name) in ["intact axles", "worn axles", "marginal axles"].iter().enumerate() {
        println!("{}", tallies[row][0].line(&format!("{name}, one crossing")));
        println!("{}", tallies[row][1].line(&format!("{name}, two crossings")));
    }
}

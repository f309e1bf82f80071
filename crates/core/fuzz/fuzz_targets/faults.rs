//! Fuzz target, structure-aware: faults applied to simulated crossings, as a faulty box or a careless export
//! applies them. Whatever the fault, the evaluator must not panic; a fault the gate claims to catch must be
//! refused, and a fault the method is built to ignore must leave the verdict of the clean crossing.
//!
//! The bytes pick one of four clean crossings (intact, front, rear or both axles oil-empty, judged by the
//! compiled-in combined method), then one fault with its parameters, then any number of neutral changes:
//!
//! | fault | must |
//! |---|---|
//! | a spike beyond the gate's limit in any channel | be refused |
//! | a channel clipped so that 4 or more samples hold a level clear of its approach | be refused |
//! | the accelerometer in g, multiplied by g, or `az` negated; the gyro in deg/s; `wy` negated | be refused |
//! | none, a gyro bias up to ±0.02 rad/s, time jitter up to ±0.4 ms, a copy of the log appended | keep the verdict |
//! | a spike under the limit, a clip that leaves fewer samples, the box turned about z, truncation | not panic |
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use vdamp_core::criterion::{CriterionConfig, SPIKE_M_S2, SPIKE_RAD_S};
use vdamp_core::evaluator::{Evaluator, Method};
use vdamp_core::judge::DEFAULT_LIMITS_JSON;
use vdamp_core::sweep::limits::parse_limits;
use vdamp_core::{Sample, Scenario, SensorModel, Simulation};

const G: f64 = 9.80665;

struct Clean {
    samples: Vec<Sample>,
    verdict: &'static str,
}

struct World {
    clean: Vec<Clean>,
    wheelbase_m: f64,
    evaluator: std::sync::Mutex<Evaluator>,
}

fn world() -> &'static World {
    static WORLD: OnceLock<World> = OnceLock::new();
    WORLD.get_or_init(|| {
        let limits = parse_limits(DEFAULT_LIMITS_JSON, "built-in").expect("the compiled-in limits");
        let method = limits.method(None).expect("the compiled-in method");
        let mut evaluator = Evaluator::new(CriterionConfig::default(), limits.limits(), 4000);
        evaluator.set_method(method);
        assert!(matches!(evaluator.method(), Method::Combined(_)));
        let vehicle = vdamp_core::estimate::passat_b8();
        let clean = [[1.0; 4], [0.0, 0.0, 1.0, 1.0], [1.0, 1.0, 0.0, 0.0], [0.0; 4]]
            .into_iter()
            .enumerate()
            .map(|(i, damper_state)| {
                let scenario = Scenario { damper_state, ..Scenario::default() };
                let sim = Simulation::new(&vehicle, &scenario, &SensorModel::envelope(11 + i as u64)).expect("valid");
                let samples = sim.run_to_vec().expect("a crossing");
                let verdict = evaluator.evaluate(&samples, vehicle.wheelbase_m).expect("a clean crossing is judged");
                Clean { samples, verdict: verdict.condition.name() }
            })
            .collect();
        World { clean, wheelbase_m: vehicle.wheelbase_m, evaluator: std::sync::Mutex::new(evaluator) }
    })
}

/// Reads the fuzzer's bytes as numbers.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        let Some((&b, rest)) = self.0.split_first() else { return 0 };
        self.0 = rest;
        b
    }
    fn unit(&mut self) -> f64 {
        f64::from(u16::from_le_bytes([self.byte(), self.byte()])) / f64::from(u16::MAX)
    }
    fn index(&mut self, n: usize) -> usize {
        (self.unit() * (n - 1) as f64) as usize
    }
}

fn channel(s: &mut Sample, c: usize) -> &mut f64 {
    match c % 6 {
        0 => &mut s.ax,
        1 => &mut s.ay,
        2 => &mut s.az,
        3 => &mut s.wx,
        4 => &mut s.wy,
        _ => &mut s.wz,
    }
}

#[derive(PartialEq)]
enum Must {
    Refuse,
    Keep,
    NotPanic,
}

/// Applies the fault the bytes pick and says what the evaluator must then do.
fn fault(b: &mut Bytes, s: &mut Vec<Sample>) -> Must {
    let n = s.len();
    match b.byte() % 10 {
        0 => Must::Keep,
        1 | 2 => {
            // A spike, beyond or under the limit by a factor of 0.1–10.
            let (c, i) = (usize::from(b.byte()), 1 + b.index(n - 2));
            let limit = if c % 6 < 3 { SPIKE_M_S2 } else { SPIKE_RAD_S };
            let factor = 0.1 + 9.9 * b.unit();
            let sign = if b.byte() & 1 == 0 { 1.0 } else { -1.0 };
            let neighbours = 0.5 * (*channel(&mut s[i - 1], c) + *channel(&mut s[i + 1], c));
            *channel(&mut s[i], c) = neighbours + sign * factor * limit;
            if factor > 1.001 { Must::Refuse } else { Must::NotPanic }
        }
        3 | 4 => {
            // A clip at a level between the approach mean and the channel's extreme on one side.
            let c = usize::from(b.byte());
            let upper = b.byte() & 1 == 0;
            let share = 0.3 + 0.69 * b.unit();
            let values: Vec<f64> = s.iter_mut().map(|x| *channel(x, c)).collect();
            let approach_mean = values[..50].iter().sum::<f64>() / 50.0;
            let extreme = if upper {
                values.iter().copied().fold(f64::MIN, f64::max)
            } else {
                values.iter().copied().fold(f64::MAX, f64::min)
            };
            let level = approach_mean + share * (extreme - approach_mean);
            let mut held = 0;
            let (mut run, mut longest) = (0, 0);
            for x in s.iter_mut() {
                let v = channel(x, c);
                let beyond = if upper { *v >= level } else { *v <= level };
                if beyond {
                    *v = level;
                    held += 1;
                    run += 1;
                    longest = longest.max(run);
                } else {
                    run = 0;
                }
            }
            // The gate's rule on the clipped approach (a clip can reach into it).
            let clipped: Vec<f64> = s[..50].iter_mut().map(|x| *channel(x, c)).collect();
            let mean = clipped.iter().sum::<f64>() / 50.0;
            let spread = (clipped.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 50.0).sqrt();
            let floor: f64 = if c % 6 < 3 { 0.5 } else { 0.02 };
            let clear = (level - mean).abs() >= floor.max(4.0 * spread) * 1.001;
            if held > 0 && longest >= 4 && clear { Must::Refuse } else { Must::NotPanic }
        }
        5 => {
            // Units and signs the gate names.
            match b.byte() % 5 {
                0 => s.iter_mut().for_each(|x| (x.ax, x.ay, x.az) = (x.ax / G, x.ay / G, x.az / G)),
                1 => s.iter_mut().for_each(|x| (x.ax, x.ay, x.az) = (x.ax * G, x.ay * G, x.az * G)),
                2 => s.iter_mut().for_each(|x| x.az = -x.az),
                3 => s.iter_mut().for_each(|x| {
                    let k = 180.0 / std::f64::consts::PI;
                    (x.wx, x.wy, x.wz) = (x.wx * k, x.wy * k, x.wz * k);
                }),
                _ => s.iter_mut().for_each(|x| x.wy = -x.wy),
            }
            Must::Refuse
        }
        6 => {
            // The box turned 90° about z.
            s.iter_mut().for_each(|x| (x.ax, x.ay, x.wx, x.wy) = (x.ay, -x.ax, x.wy, -x.wx));
            Must::NotPanic
        }
        7 => {
            s.truncate(1 + b.index(n));
            Must::NotPanic
        }
        _ => {
            // Arbitrary values in a stretch of one channel.
            let (c, i) = (usize::from(b.byte()), b.index(n));
            for x in s[i..].iter_mut().take(usize::from(b.byte() % 16)) {
                *channel(x, c) = (b.unit() - 0.5) * 100.0;
            }
            Must::NotPanic
        }
    }
}

/// Changes the method is built to ignore.
fn neutral(b: &mut Bytes, s: &mut Vec<Sample>) {
    while !b.0.is_empty() {
        match b.byte() % 3 {
            0 => {
                let bias = (b.unit() - 0.5) * 0.04;
                s.iter_mut().for_each(|x| x.wy += bias);
            }
            1 => {
                // Each time stamp moved by up to ±0.4 ms, from a seed.
                let mut state = u32::from(b.byte()) | 1;
                for x in s.iter_mut() {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    x.t += (f64::from(state) / f64::from(u32::MAX) - 0.5) * 0.0008;
                }
            }
            _ => {
                if s.len() < 2000 {
                    let shift = s[s.len() - 1].t + 0.01 - s[0].t;
                    let copy: Vec<Sample> = s.iter().map(|x| Sample { t: x.t + shift, ..*x }).collect();
                    s.extend(copy);
                }
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let w = world();
    let mut b = Bytes(data);
    let clean = &w.clean[usize::from(b.byte()) % w.clean.len()];
    let mut samples = clean.samples.clone();
    let must = fault(&mut b, &mut samples);
    neutral(&mut b, &mut samples);
    let mut evaluator = w.evaluator.lock().expect("one fuzzing thread");
    let result = evaluator.evaluate(&samples, w.wheelbase_m);
    match (&must, &result) {
        (Must::Refuse, Ok(e)) => panic!("a fault the gate names was judged {}", e.condition.name()),
        (Must::Keep, Ok(e)) if !e.warnings.rear_oscillation_shortened => {
            assert_eq!(e.condition.name(), clean.verdict, "a neutral change moved the verdict");
        }
        (Must::Keep, Err(r)) => panic!("a neutral change was refused: {r}"),
        (_, Ok(e)) => assert!(e.front.k.is_finite() && e.rear.k.is_finite() && e.speed_mps > 0.0),
        _ => {}
    }
});

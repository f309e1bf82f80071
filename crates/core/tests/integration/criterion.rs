//! The criterion on simulated crossings: detection, K, refusals, streaming = batch, no allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use vdamp_core::combined::network::{Network, CASES, HIDDEN};
use vdamp_core::combined::{CombinedModel, FEATURES};
use vdamp_core::criterion::{AxleResult, CriterionConfig, Evaluation, Limits, Refusal};
use vdamp_core::evaluator::{Evaluator, Method, StreamingEvaluator};
use vdamp_core::{Bump, Sample, Scenario, SensorModel, Simulation, Vehicle};

/// Counts allocations made by the current thread (tests run on several threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Bytes allocated and not yet freed.
    static LIVE_BYTES: Cell<isize> = const { Cell::new(0) };
}

/// A size as a signed count (a `Layout`'s size never exceeds `isize::MAX`).
fn signed(bytes: usize) -> isize {
    isize::try_from(bytes).unwrap_or(isize::MAX)
}

fn add_live(bytes: isize) {
    let _ = LIVE_BYTES.try_with(|c| c.set(c.get() + bytes));
}

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        add_live(signed(layout.size()));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        add_live(-signed(layout.size()));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        add_live(signed(new_size) - signed(layout.size()));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

const LIMITS: Limits = Limits { front: 250.0, rear: 489.0 };

/// A combined model with arbitrary weights (for what does not depend on them).
fn some_model() -> CombinedModel {
    CombinedModel {
        mean: [0.0; FEATURES],
        scale: [1.0; FEATURES],
        networks: vec![Network::new(
            vec![0.01; HIDDEN * FEATURES],
            vec![-0.1; HIDDEN],
            vec![0.1; CASES * HIDDEN],
            [0.0, -1.0, -1.0, -1.0],
        )
        .expect("the layout's lengths")],
        thresholds: [0.0; 2],
        damping: None,
        sides: None,
        same_car_damping: None,
    }
}

fn crossing(vehicle: &Vehicle, scenario: &Scenario, sensor: &SensorModel) -> (Vec<Sample>, vdamp_core::Truth) {
    let sim = Simulation::new(vehicle, scenario, sensor).unwrap();
    (sim.run_to_vec().unwrap(), sim.truth())
}

fn evaluator() -> Evaluator {
    Evaluator::new(CriterionConfig::default(), LIMITS, 3000)
}

#[test]
fn detection_within_two_samples_across_speeds_with_noise_and_misalignment() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut ev = evaluator();
    let mut worst: f64 = 0.0;
    for (i, speed) in [5.5, 6.5, 7.5, 8.7, 9.5, 10.5, 11.5].into_iter().enumerate() {
        // A badly damped front keeps the body moving when the rear wheels climb: detected all the same.
        for (dampers, seed) in [([1.0; 4], 11), ([1.0, 1.0, 0.0, 0.0], 12), ([0.0, 0.0, 1.0, 1.0], 13)] {
            let sensor = SensorModel::envelope(seed + i as u64 * 100);
            let scenario = Scenario { speed_kmh: speed, damper_state: dampers, ..Scenario::default() };
            let (samples, truth) = crossing(&vehicle, &scenario, &sensor);
            let e = ev.evaluate(&samples, vehicle.wheelbase_m).unwrap_or_else(|r| panic!("{speed} km/h: {r}"));
            let df = (e.instants.front_axle_s - truth.front_axle_at_bump_s) * 100.0;
            let dr = (e.instants.rear_axle_s - truth.rear_axle_at_bump_s) * 100.0;
            assert!(
                df.abs() <= 2.0 && dr.abs() <= 2.0,
                "{speed} km/h {dampers:?}: front {df:+.2}, rear {dr:+.2} samples"
            );
            assert!((e.speed_mps / truth.speed_mps - 1.0).abs() < 0.03);
            worst = worst.max(df.abs()).max(dr.abs());
        }
    }
    assert!(worst > 0.0);
}

#[test]
fn criterion_grows_for_the_degraded_axle() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut ev = evaluator();
    let k = |dampers: [f64; 4], ev: &mut Evaluator| {
        let (s, _) =
            crossing(&vehicle, &Scenario { damper_state: dampers, ..Scenario::default() }, &SensorModel::ideal());
        let e = ev.evaluate(&s, vehicle.wheelbase_m).unwrap();
        (e.front.k, e.rear.k, e.condition)
    };
    let (f0, r0, c0) = k([1.0; 4], &mut ev);
    let (f1, _, c1) = k([0.0, 0.0, 1.0, 1.0], &mut ev);
    let (_, r2, c2) = k([1.0, 1.0, 0.0, 0.0], &mut ev);
    assert!(f1 > 1.5 * f0, "front K intact {f0}, front oil-empty {f1}");
    assert!(r2 > 3.0 * r0, "rear K intact {r0}, rear oil-empty {r2}");
    assert_eq!(c0.name(), "intact");
    assert_eq!(c1.name(), "front_degraded");
    assert_eq!(c2.name(), "rear_degraded");
}

#[test]
fn refusals() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut ev = evaluator();
    let (samples, _) = crossing(&vehicle, &Scenario::default(), &SensorModel::ideal());
    let l = vehicle.wheelbase_m;
    assert!(matches!(ev.evaluate(&samples[..200], l), Err(Refusal::TooShort { .. })));
    assert!(matches!(ev.evaluate(&samples, 0.0), Err(Refusal::BadWheelbase { .. })));
    // Cut after the rear axle's excitation: its oscillation range is missing.
    assert!(
        matches!(ev.evaluate(&samples[..420], l), Err(Refusal::Truncated { .. })),
        "{:?}",
        ev.evaluate(&samples[..420], l)
    );
    let inverted: Vec<Sample> = samples.iter().map(|s| Sample { wy: -s.wy, ..*s }).collect();
    assert_eq!(ev.evaluate(&inverted, l).unwrap_err(), Refusal::WrongDirection);
    let flat = Scenario { bump: Bump { height_m: 0.0, ..Bump::default() }, ..Scenario::default() };
    let (quiet, _) = crossing(&vehicle, &flat, &SensorModel::envelope(3));
    assert_eq!(ev.evaluate(&quiet, l).unwrap_err(), Refusal::NoCrossing);
    let (fast, _) = crossing(&vehicle, &Scenario { speed_kmh: 17.0, ..Scenario::default() }, &SensorModel::ideal());
    assert!(matches!(ev.evaluate(&fast, l), Err(Refusal::SpeedOutOfRange { .. })), "{:?}", ev.evaluate(&fast, l));
    // A wrong wheelbase puts the computed speed out of range.
    let (brisk, _) = crossing(&vehicle, &Scenario { speed_kmh: 11.0, ..Scenario::default() }, &SensorModel::ideal());
    assert!(matches!(ev.evaluate(&brisk, 4.4), Err(Refusal::SpeedOutOfRange { .. })));
}

#[test]
fn streaming_gives_the_batch_numbers() {
    let vehicle = vdamp_core::estimate::passat_b8();
    for (dampers, seed) in [([1.0; 4], 1), ([0.0, 0.0, 1.0, 1.0], 2), ([1.0, 1.0, 0.0, 0.0], 3)] {
        let (samples, _) = crossing(
            &vehicle,
            &Scenario { damper_state: dampers, ..Scenario::default() },
            &SensorModel::envelope(seed),
        );
        let batch = evaluator().evaluate(&samples, vehicle.wheelbase_m).unwrap();
        let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, vehicle.wheelbase_m, 1500);
        let mut emitted = None;
        let mut at = 0;
        for (i, s) in samples.iter().enumerate() {
            if let Some(r) = stream.push(*s) {
                assert!(emitted.is_none(), "emitted twice");
                emitted = Some(r);
                at = i;
            }
        }
        let streamed = emitted.expect("a verdict").unwrap();
        assert_eq!(streamed, batch);
        // It answers once the rear oscillation range is complete and the rear axle's search window has passed,
        // not at the end of the log.
        let wait = vdamp_core::evaluator::first_attempt_s(&CriterionConfig::default(), vehicle.wheelbase_m);
        let due = batch.instants.rear_oscillation.end_s.max(batch.instants.front_axle_s + wait);
        assert!((at as f64) * 0.01 < due + 0.1, "at {at}, due {due}");
        assert!((at as f64) * 0.01 < samples[samples.len() - 1].t - 0.5, "at {at}: the end of the log");
    }
}

#[test]
fn a_spike_is_refused_wherever_it_falls_and_clean_crossings_have_none() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let scenario = Scenario { damper_state: [1.0, 1.0, 0.0, 0.0], ..Scenario::default() };
    let (samples, _) = crossing(&vehicle, &scenario, &SensorModel::envelope(6));
    let mut ev = evaluator();
    assert!(ev.evaluate(&samples, vehicle.wheelbase_m).is_ok());
    for (channel, at, value) in [("wy", 400, 1000.0), ("wy", 300, -2.0), ("az", 250, 150.0), ("wx", 100, 3.0)] {
        let mut spiked = samples.clone();
        let s = &mut spiked[at];
        match channel {
            "wy" => s.wy = value,
            "az" => s.az = value,
            _ => s.wx = value,
        }
        let refusal = ev.evaluate(&spiked, vehicle.wheelbase_m).unwrap_err();
        assert!(
            matches!(refusal, Refusal::Spike { channel: c, t_s, .. } if c == channel && (t_s - samples[at].t).abs() < 1e-9),
            "{channel} at {at}: {refusal:?}"
        );
    }
}

#[test]
fn a_stream_is_checked_sample_by_sample_by_the_readers_rules() {
    use vdamp_core::log::rules::SampleFault;
    let vehicle = vdamp_core::estimate::passat_b8();
    let (samples, truth) = crossing(&vehicle, &Scenario::default(), &SensorModel::envelope(4));
    let after_rear = ((truth.rear_axle_at_bump_s + 0.5) * 100.0) as usize;
    let first_refusal = |samples: &[vdamp_core::Sample]| {
        let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, vehicle.wheelbase_m, 1500);
        samples.iter().find_map(|s| stream.push(*s))
    };
    // One NaN pitch rate after the rear arrival: refused there, not judged with an infinite K.
    let mut nan = samples.clone();
    nan[after_rear].wy = f64::NAN;
    assert_eq!(
        first_refusal(&nan),
        Some(Err(Refusal::BadSample { index: after_rear, fault: SampleFault::NotFinite { channel: "wy" } }))
    );
    // Time in milliseconds, time going backwards, a 0.5 s gap.
    let ms: Vec<_> = samples.iter().map(|s| vdamp_core::Sample { t: s.t * 1e3, ..*s }).collect();
    assert!(matches!(first_refusal(&ms), Some(Err(Refusal::BadSample { index: 1, fault: SampleFault::Gap { .. } }))));
    let mut backwards = samples.clone();
    backwards[300].t = backwards[298].t;
    assert!(matches!(
        first_refusal(&backwards),
        Some(Err(Refusal::BadSample { index: 300, fault: SampleFault::TimeNotAfter { .. } }))
    ));
    let mut gap = samples.clone();
    gap.drain(200..250);
    assert!(matches!(
        first_refusal(&gap),
        Some(Err(Refusal::BadSample { index: 200, fault: SampleFault::Gap { .. } }))
    ));
    // az lost half-way: the channel comes and goes.
    let mut lost = samples.clone();
    lost[400].az = f64::NAN;
    assert!(matches!(
        first_refusal(&lost),
        Some(Err(Refusal::BadSample { index: 400, fault: SampleFault::ChannelChanges { channel: "az" } }))
    ));
    // The clean stream is judged.
    assert!(matches!(first_refusal(&samples), Some(Ok(_))));
}

#[test]
fn evaluation_allocates_nothing_after_set_up() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let (samples, _) = crossing(&vehicle, &Scenario::default(), &SensorModel::envelope(5));
    let mut ev = evaluator();
    let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, vehicle.wheelbase_m, 1500);
    let mut verdicts = 0;
    let batch = allocations_during(|| {
        for _ in 0..3 {
            assert!(ev.evaluate(&samples, vehicle.wheelbase_m).is_ok());
        }
    });
    // The combined method (the default limits' one) neither.
    ev.set_method(Method::Combined(some_model()));
    let combined = allocations_during(|| {
        let e = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged");
        assert!(e.front.score.is_some() && e.rear.score.is_some());
    });
    assert_eq!(combined, 0, "combined evaluation allocated");
    // The service calibration's, with its damping tables and side models, neither.
    let (text, source) = vdamp_core::judge::builtin_limits("builtin:service").expect("a built-in").expect("known");
    let limits = vdamp_core::sweep::limits::parse_limits(text, source).expect("the compiled-in limits parse");
    ev.set_method(limits.method(None).expect("the compiled-in method"));
    let service = allocations_during(|| {
        let e = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged");
        assert!(e.front.left_worn_probability.is_some() && e.rear.damping_left.is_some());
    });
    assert_eq!(service, 0, "the service calibration's evaluation allocated");
    let streaming = allocations_during(|| {
        for s in &samples {
            verdicts += usize::from(stream.push(*s).is_some());
        }
        stream.reset();
    });
    // Positive control: the counter does see an allocation.
    let control = allocations_during(|| {
        let v: Vec<f64> = std::hint::black_box(vec![1.0; 16]);
        std::hint::black_box(&v);
    });
    assert_eq!(verdicts, 1);
    assert_eq!(control, 1, "the counting allocator must count");
    assert_eq!(batch, 0, "batch evaluation allocated");
    assert_eq!(streaming, 0, "streaming evaluation allocated");
}

#[test]
fn heap_bytes_are_what_set_up_holds() {
    // The footprint `docs/benchmarks.md` quotes: every buffer an evaluator holds is counted, none twice.
    let live = |f: &mut dyn FnMut()| {
        let before = LIVE_BYTES.with(Cell::get);
        f();
        LIVE_BYTES.with(Cell::get) - before
    };
    let mut batch = None;
    let held = live(&mut || batch = Some(Evaluator::new(CriterionConfig::default(), LIMITS, 2000)));
    assert_eq!(held, signed(batch.as_ref().map_or(0, Evaluator::heap_bytes)));
    let mut stream = None;
    let held = live(&mut || stream = Some(StreamingEvaluator::new(CriterionConfig::default(), LIMITS, 2.8, 1500)));
    assert_eq!(held, signed(stream.as_ref().map_or(0, StreamingEvaluator::heap_bytes)));
    // The combined method's networks are the model's heap.
    let mut combined = None;
    let held = live(&mut || {
        let mut ev = Evaluator::new(CriterionConfig::default(), LIMITS, 2000);
        ev.set_method(Method::Combined(some_model()));
        combined = Some(ev);
    });
    let with_model = combined.as_ref().map_or(0, Evaluator::heap_bytes);
    assert_eq!(held, signed(with_model));
    assert!(with_model > batch.as_ref().map_or(0, Evaluator::heap_bytes) + HIDDEN * FEATURES * 8);
}

#[test]
fn bad_crossing_fixtures_are_refused() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let mut ev = evaluator();
    for (file, expected) in [
        ("truncated.csv", "Truncated"),
        ("no_crossing.csv", "NoCrossing"),
        ("only_one_axle.csv", "OnlyOneAxle"),
        ("too_fast.csv", "SpeedOutOfRange"),
        ("too_slow.csv", "SpeedOutOfRange"),
        ("clipped_az.csv", "Clipped"),
        ("flat_top_wy.csv", "Clipped"),
        ("turned_about_z.csv", "CrossingInRollAxis"),
        ("az_in_g.csv", "AccelerometerAtRest"),
        ("z_down.csv", "AccelerometerAtRest"),
        ("upside_down.csv", "AccelerometerAtRest"),
        ("spike.csv", "Spike"),
        ("gyro_in_deg_s.csv", "NoisyApproach"),
    ] {
        let bytes = std::fs::read(dir.join(file)).unwrap();
        let log =
            vdamp_core::log::read(&bytes, &vdamp_core::log::ReadOptions::default()).expect("the log itself reads");
        let refusal = ev.evaluate(&log.samples, log.wheelbase(None).unwrap()).unwrap_err();
        assert!(format!("{refusal:?}").starts_with(expected), "{file}: {refusal:?}");
    }
}

#[test]
fn a_speed_column_gives_the_speed_and_a_disagreement_is_flagged() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let (samples, truth) = crossing(&vehicle, &Scenario::default(), &SensorModel::envelope(9));
    let mut ev = evaluator();
    let timed = ev.evaluate(&samples, vehicle.wheelbase_m).unwrap();
    let right = vec![truth.speed_mps; samples.len()];
    let e = ev.evaluate_with_speed(&samples, vehicle.wheelbase_m, Some(&right)).unwrap();
    assert!((e.speed_mps - truth.speed_mps).abs() < 1e-12, "the column's speed is used");
    assert!(!e.warnings.speed_column_disagrees);
    assert!((e.speed_mps - timed.speed_mps).abs() / timed.speed_mps < 0.03);
    // A column 30 % off (or a wrong wheelbase): the column counts, and the disagreement is flagged.
    let wrong = vec![truth.speed_mps * 1.3; samples.len()];
    let e = ev.evaluate_with_speed(&samples, vehicle.wheelbase_m, Some(&wrong)).unwrap();
    assert!((e.speed_mps - 1.3 * truth.speed_mps).abs() < 1e-12);
    assert!(e.warnings.speed_column_disagrees);
    assert!(e.warnings.messages().any(|m| m.contains("speed column")));
    // The ranges follow the speed: the excitation range is D / v long.
    let r = e.instants.front_excitation;
    assert!((r.end_s - r.start_s - 0.75 / e.speed_mps).abs() < 1e-12);
}

#[test]
fn a_log_ending_inside_the_last_fifth_of_the_rear_range_is_judged_with_a_warning_and_a_stream_finished_there() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let (samples, _) = crossing(&vehicle, &Scenario::default(), &SensorModel::envelope(4));
    let mut ev = evaluator();
    let full = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged");
    assert!(!full.warnings.rear_oscillation_shortened);
    let range = full.instants.rear_oscillation;
    let length = range.end_s - range.start_s;
    let cut = |end_s: f64| samples.iter().copied().filter(|s| s.t <= end_s).collect::<Vec<Sample>>();
    // 90 % of the range: judged, shortened, warned.
    let short = ev.evaluate(&cut(range.start_s + 0.9 * length), vehicle.wheelbase_m).expect("judged");
    assert!(short.warnings.rear_oscillation_shortened);
    assert!(short.instants.rear_oscillation.end_s < range.end_s);
    assert_eq!(short.condition, full.condition);
    // 70 %: refused as truncated, naming the 80 % it needs.
    match ev.evaluate(&cut(range.start_s + 0.7 * length), vehicle.wheelbase_m) {
        Err(Refusal::Truncated { needed_s, .. }) => {
            assert!((needed_s - (range.start_s + 0.8 * length)).abs() < 0.02, "{needed_s}");
        }
        other => panic!("expected a truncation refusal, got {other:?}"),
    }
    // A stream that ends there waits for the rest of the range; finishing it gives the batch answers.
    for (share, want) in [(0.9, Ok(short)), (0.7, ev.evaluate(&cut(range.start_s + 0.7 * length), vehicle.wheelbase_m))]
    {
        let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, vehicle.wheelbase_m, 1500);
        assert!(cut(range.start_s + share * length).iter().all(|s| stream.push(*s).is_none()), "{share}");
        assert_eq!(stream.finish(), Some(want), "{share}");
        assert_eq!(stream.finish(), None);
    }
    // After an emitted evaluation there is nothing left to finish.
    let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, vehicle.wheelbase_m, 1500);
    assert!(samples.iter().filter_map(|s| stream.push(*s)).count() == 1);
    assert_eq!(stream.finish(), None);
}

#[test]
fn end_evidence_shows_which_end_is_badly_damped() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut ev = evaluator();
    let mut run = |dampers: [f64; 4]| {
        let (s, _) =
            crossing(&vehicle, &Scenario { damper_state: dampers, ..Scenario::default() }, &SensorModel::ideal());
        ev.evaluate(&s, vehicle.wheelbase_m).unwrap()
    };
    let intact = run([1.0; 4]);
    let front_worn = run([0.0, 0.0, 1.0, 1.0]);
    let rear_worn = run([1.0, 1.0, 0.0, 0.0]);
    // The worn end keeps more of the motion its axle started and oscillates with less damping; the other
    // end's evidence moves much less.
    assert!(front_worn.front.end_free_ratio > intact.front.end_free_ratio + 0.3, "{front_worn:?}");
    assert!(front_worn.front.end_damping < 0.6 * intact.front.end_damping, "{front_worn:?}");
    assert!(rear_worn.rear.end_late_ratio > intact.rear.end_late_ratio + 0.5, "{rear_worn:?}");
    assert!(rear_worn.rear.end_damping < 0.6 * intact.rear.end_damping, "{rear_worn:?}");
    assert!((rear_worn.front.end_free_ratio - intact.front.end_free_ratio).abs() < 0.3);
    // The body modes sit in 0.8–2 Hz for this car.
    for e in [&intact, &front_worn, &rear_worn] {
        for a in [&e.front, &e.rear] {
            assert!((0.8..2.0).contains(&a.end_frequency_hz), "{a:?}");
        }
    }
}

#[test]
fn a_small_climb_at_a_noisy_box_is_found_and_not_taken_for_a_reversed_crossing() {
    // Case 44 of the development set: a 1.3 t car at 81°, a 45 mm bump, gyro noise 0.009 rad/s. Its nose-up
    // climb peaks at 0.045 rad/s, just under 5 raw standard deviations of the approach; the nose-down swing
    // back passes them. Measured against the smoothed signal's own noise, the climb counts.
    let case = vdamp_core::validation::random_case(77, 44);
    assert_eq!(case.condition, vdamp_core::criterion::Condition::Intact);
    let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).unwrap();
    let (samples, truth) = (sim.run_to_vec().unwrap(), sim.truth());
    let e = evaluator().evaluate(&samples, case.vehicle.wheelbase_m).expect("judged, not refused");
    assert!((e.instants.front_axle_s - truth.front_axle_at_bump_s).abs() < 0.1, "{:?} vs {truth:?}", e.instants);
    // The streaming trigger fires on the same excursion, and the stream gives the batch numbers.
    let mut stream = StreamingEvaluator::new(CriterionConfig::default(), LIMITS, case.vehicle.wheelbase_m, 1500);
    // The log ends before the stream's wait for the slowest rear arrival is over: `finish` judges what it has.
    assert!(samples.iter().all(|s| stream.push(*s).is_none()));
    let streamed = stream.finish().expect("a verdict").unwrap();
    assert_eq!(streamed, e);
}

/// Development case `index` (`vdamp simulate --random 800 --seed 77 --mix axle_pairs`) is judged with the time between its
/// axles within 50 ms of the truth.
fn assert_rear_arrival_within_50_ms(index: u64) {
    let case = vdamp_core::validation::random_case(77, index);
    let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).unwrap();
    let (samples, truth) = (sim.run_to_vec().unwrap(), sim.truth());
    let e = evaluator().evaluate(&samples, case.vehicle.wheelbase_m).expect("judged");
    let lag = e.instants.rear_axle_s - e.instants.front_axle_s;
    let true_lag = truth.rear_axle_at_bump_s - truth.front_axle_at_bump_s;
    assert!((lag - true_lag).abs() < 0.05, "case {index}: {lag} s between the axles, truly {true_lag} s");
}

#[test]
fn the_rear_climb_is_found_under_the_bodys_own_swing() {
    // Heavy cars of the development set over high bumps, whose body swings so hard that the raw floor jerk
    // fell at the rear wheels' climb: intact (case 180, 2.0 t: the raw jerk took the body's pitching 0.36 s
    // early), front-worn (97, 2.4 t: its end's swing 0.38 s late) and rear-worn (758, 2.3 t: the worn
    // end's bounce 0.57 s late). Above the body modes the climb's kick stands out.
    for index in [180, 97, 758] {
        assert_rear_arrival_within_50_ms(index);
    }
}

#[test]
fn the_rear_arrival_is_where_the_front_passages_kicks_recur() {
    // Development cases whose rear arrival the kick and the rear end's rise alone misplaced: rear-worn 154
    // (2.5 t, 0.42 s late: the worn end's bounce), front-worn 349 (2.0 t, 0.26 s early: the front's ringing)
    // and 277 (1.1 t, 0.41 s late), and rear-worn 510, refused as too slow. The rear wheels meet the bump the
    // front ones met, so the floor's climb-and-landing kicks of the front passage recur where they arrive.
    for index in [154, 349, 277, 510] {
        assert_rear_arrival_within_50_ms(index);
    }
}

/// Case `index` of set 91 (`vdamp simulate --random 400 --seed 91 --mix axle_pairs`) driven at `kmh` (the speeds
/// `speed_envelope_study` drew for it), with room
/// for the rear axle and its oscillation range, and how it is judged.
fn driven_at(index: u64, kmh: f64) -> Result<Evaluation, Refusal> {
    let mut case = vdamp_core::validation::random_case(91, index);
    case.scenario.speed_kmh = kmh;
    case.scenario.duration_s = case.scenario.approach_s + (case.vehicle.wheelbase_m + 1.0) / (kmh / 3.6) + 3.5;
    let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).unwrap();
    evaluator().evaluate(&sim.run_to_vec().unwrap(), case.vehicle.wheelbase_m)
}

#[test]
fn crossings_outside_the_range_are_refused_at_their_own_speed() {
    // Too fast: the rear wheels climbed before the pitch rate's swing back, where the rear search once started,
    // and the crossings were judged at 7.8–8.7 km/h from a later kick. Too slow: oil-empty bodies swinging after
    // the front passage, once paired with a swing 1.5–3 s before the rear wheels' climb and judged at 9–15 km/h.
    let too_fast = [
        (58, 18.806_751_718_766_904),
        (95, 17.900_654_945_573_46),
        (167, 18.388_197_677_594_118),
        (311, 18.526_587_759_600_602),
    ];
    let too_slow = [
        (59, 3.472_638_514_266_131),
        (163, 2.862_952_718_922_980_6),
        (185, 3.520_429_001_610_366),
        (292, 2.950_253_309_573_868),
    ];
    for (fast, cases) in [(true, too_fast), (false, too_slow)] {
        for (index, kmh) in cases {
            match driven_at(index, kmh) {
                Err(Refusal::SpeedOutOfRange { speed_kmh, min_kmh, max_kmh })
                    if (fast && speed_kmh > max_kmh) || (!fast && speed_kmh < min_kmh) => {}
                other => panic!("case {index} at {kmh} km/h: {:?}", other.map(|e| e.speed_mps * 3.6)),
            }
        }
    }
}

/// Suspension friction per corner, N, and bump height, m: a light friction, and the envelope's strongest on
/// a low bump, where it holds the suspension for most of the crossing.
const FRICTION_AND_BUMP: [(f64, f64); 2] = [(80.0, 0.05), (250.0, 0.04)];

/// The example car with this friction at every corner over the standard bump of this height, judged.
fn judged_with_friction(ev: &mut Evaluator, friction_n: f64, height_m: f64, dampers: [f64; 4]) -> Evaluation {
    let mut vehicle = vdamp_core::estimate::passat_b8();
    vehicle.front.friction_n = friction_n;
    vehicle.rear.friction_n = friction_n;
    let scenario =
        Scenario { damper_state: dampers, bump: Bump { height_m, ..Bump::default() }, ..Scenario::default() };
    let (s, _) = crossing(&vehicle, &scenario, &SensorModel::ideal());
    ev.evaluate(&s, vehicle.wheelbase_m).unwrap()
}

/// Hands `check` the friction, the worn axle, its crossing and the intact one, for each of
/// [`FRICTION_AND_BUMP`] and each axle oil-empty in turn.
fn each_worn_axle_against_intact(mut check: impl FnMut(f64, usize, &Evaluation, &Evaluation)) {
    let mut ev = evaluator();
    for (friction_n, height_m) in FRICTION_AND_BUMP {
        let intact = judged_with_friction(&mut ev, friction_n, height_m, [1.0; 4]);
        for (worn, dampers) in [(0, [0.0, 0.0, 1.0, 1.0]), (1, [1.0, 1.0, 0.0, 0.0])] {
            check(friction_n, worn, &judged_with_friction(&mut ev, friction_n, height_m, dampers), &intact);
        }
    }
}

#[test]
fn the_worn_ends_swings_outlast_the_intact_ones_even_under_strong_friction() {
    // At 250 N per corner the friction holds an intact and an oil-empty suspension alike once the motion is
    // small (both ends then ring on their tires at 3–5 Hz), so the ratios over whole ranges move little;
    // the first swings after the climb still tell: a damper takes most of each out, the friction a fixed
    // amount.
    each_worn_axle_against_intact(|friction_n, worn, e, intact| {
        let axles = |e: &Evaluation| [e.front, e.rear];
        let (got, base) = (axles(e), axles(intact));
        let (w, o) = (got[worn].end_swing_ratios, base[worn].end_swing_ratios);
        assert!(w[0] > o[0] + 0.15 && w[1] > o[1] + 0.5, "{friction_n} N, axle {worn}: {w:?} vs {o:?}");
        let (w, o) = (got[1 - worn].end_swing_ratios, base[1 - worn].end_swing_ratios);
        assert!((w[0] - o[0]).abs() < 0.1 && (w[1] - o[1]).abs() < 0.25, "other axle: {w:?} vs {o:?}");
    });
}

#[test]
fn the_worn_end_rebounds_higher_and_later_after_its_climb_even_under_strong_friction() {
    // While the wheel drops off the bump an intact damper pulls the body's end down in rebound, its stiff
    // direction, and its force leads the spring's; a friction pulls as hard both ways. So behind an oil-empty
    // damper the end springs back higher after the drop, and later.
    each_worn_axle_against_intact(|friction_n, worn, e, intact| {
        let climb = |a: &AxleResult| (a.end_rebound_ratio, a.end_rebound_s, a.end_drop_ratio);
        let axles = |e: &Evaluation| [climb(&e.front), climb(&e.rear)];
        let (got, base) = (axles(e), axles(intact));
        let (w, o) = (got[worn], base[worn]);
        assert!(w.0 > o.0 + 0.3 && w.1 > o.1 + 0.03, "{friction_n} N, axle {worn}: {w:?} vs {o:?}");
        let (w, o) = (got[1 - worn], base[1 - worn]);
        assert!((w.0 - o.0).abs() < 0.2 && (w.1 - o.1).abs() < 0.05, "other axle: {w:?} vs {o:?}");
    });
}

#[test]
fn without_az_the_combined_method_gives_way_to_the_papers_with_a_warning() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let (mut samples, _) = crossing(
        &vehicle,
        &Scenario { damper_state: [0.0, 0.0, 1.0, 1.0], ..Scenario::default() },
        &SensorModel::ideal(),
    );
    for s in &mut samples {
        s.az = f64::NAN;
    }
    let mut ev = evaluator();
    ev.set_method(Method::Combined(some_model()));
    let e = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged from the pitch rate");
    assert!(e.warnings.paper_method_without_az);
    assert!(e.front.score.is_none() && e.rear.score.is_none() && e.front.end_damping.is_nan());
    assert_eq!(e.front.pass, e.front.k <= LIMITS.front);
    assert_eq!(e.rear.pass, e.rear.k <= LIMITS.rear);
    ev.set_method(Method::PaperEsd);
    assert!(!ev.evaluate(&samples, vehicle.wheelbase_m).unwrap().warnings.paper_method_without_az);
}

#[test]
fn without_wx_the_combined_method_gives_way_to_the_papers_with_a_warning() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let (mut samples, _) = crossing(
        &vehicle,
        &Scenario { damper_state: [0.0, 0.0, 1.0, 1.0], ..Scenario::default() },
        &SensorModel::ideal(),
    );
    let mut ev = evaluator();
    ev.set_method(Method::Combined(some_model()));
    let with_wx = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged");
    assert!(with_wx.front.score.is_some() && !with_wx.warnings.paper_method_without_wx);
    for s in &mut samples {
        s.wx = f64::NAN;
    }
    let e = ev.evaluate(&samples, vehicle.wheelbase_m).expect("judged without the roll rate");
    // The roll evidence is among the networks' inputs: without it no score, and K decides.
    assert!(e.warnings.paper_method_without_wx && !e.warnings.paper_method_without_az);
    assert!(e.front.score.is_none() && e.rear.score.is_none() && e.front.roll_ratio.is_nan());
    assert_eq!(e.front.pass, e.front.k <= LIMITS.front);
    assert_eq!(e.rear.pass, e.rear.k <= LIMITS.rear);
    assert!(e.warnings.messages().any(|m| m.contains("no wx")));
}

#[test]
fn an_oil_empty_end_passes_less_of_its_climb_and_rings_on_in_the_floor_spectrum() {
    // Windows: 0 front excitation, 1 front free, 2 rear excitation, 3 rear free; bands 1–2 Hz (1), 4–8 Hz
    // (3), 8–16 Hz (4). Whatever the friction, an intact damper passes more of its wheel's climb above
    // 4 Hz, and an oil-empty one leaves its end swinging in the body band and its wheel's hop ringing.
    each_worn_axle_against_intact(|friction_n, worn, e, intact| {
        let (e, intact) = (e.floor_band_energies, intact.floor_band_energies);
        let (climb, free) = (2 * worn, 2 * worn + 1);
        let rise = |w: usize, b: usize| e[w][b] - intact[w][b];
        assert!(rise(climb, 3) < -0.6, "{friction_n} N, axle {worn}: {e:?} vs {intact:?}");
        assert!(rise(free, 1) > 1.5 && rise(free, 4) > 3.0, "{friction_n} N, axle {worn}: {e:?} vs {intact:?}");
        if worn == 1 {
            // The front's windows end before the rear wheels climb: an oil-empty rear barely moves them.
            for w in 0..2 {
                assert!(e[w].iter().zip(intact[w]).all(|(a, b)| (a - b).abs() < 0.75), "{e:?} vs {intact:?}");
            }
        }
    });
}

#[test]
fn the_other_ends_windows_show_an_empty_end_swinging_while_the_other_axle_is_read() {
    // Window 7 is the body's rear end in the front's free window, 8 its front end in the rear's free window:
    // an oil-empty end swings on there, while the box's own windows mix it with the other end's motion.
    each_worn_axle_against_intact(|friction_n, worn, e, intact| {
        let (e, intact) = (e.floor_band_energies, intact.floor_band_energies);
        let rise = |w: usize, b: usize| e[w][b] - intact[w][b];
        if worn == 1 {
            // The oil-empty rear's slow swing after the front wheels' climb, at the rear end more than at the
            // box (at 80 N +0.97 against +0.25 in ln energy, at 250 N +0.98 against +0.06).
            assert!(rise(7, 0) > rise(1, 0) + 0.6, "{friction_n} N: {e:?} vs {intact:?}");
        } else {
            // The oil-empty front's swing and hop after the rear wheels' climb, at the front end more than at
            // the box, 1–16 Hz (at 250 N by 0.49–0.73).
            for b in 1..5 {
                assert!(rise(8, b) > rise(3, b) + 0.4, "{friction_n} N, band {b}: {e:?} vs {intact:?}");
            }
        }
    });
}

#[test]
fn the_front_end_windows_show_the_front_the_box_barely_sees() {
    // Windows 0 and 1 are the floor at the box in the front excitation and the front's free motion, 5 and 6
    // the same of the body's front end. The box behind the driver sits near the point the front wheels'
    // climb moves least: the front end moves more in the body bands (0–4 Hz), and an oil-empty front's free
    // ringing in 4–8 Hz shows at the front end even where friction hides it from the box.
    each_worn_axle_against_intact(|friction_n, worn, e, intact| {
        let (e, intact) = (e.floor_band_energies, intact.floor_band_energies);
        for b in 0..3 {
            assert!(intact[5][b] > intact[0][b] + 1.5, "{friction_n} N, band {b}: {intact:?}");
        }
        let rise = |w: usize, b: usize| e[w][b] - intact[w][b];
        if worn == 0 {
            assert!(rise(6, 3) > 0.8 && rise(6, 3) > rise(1, 3) + 0.8, "{friction_n} N: {e:?} vs {intact:?}");
        } else {
            for w in 5..7 {
                assert!((0..6).all(|b| rise(w, b).abs() < 0.3), "{friction_n} N: {e:?} vs {intact:?}");
            }
        }
    });
}

#[test]
fn a_second_crossing_is_warned_of_and_the_first_judged() {
    let vehicle = vdamp_core::estimate::passat_b8();
    let mut ev = evaluator();
    for (dampers, seed) in [([1.0; 4], 4), ([1.0, 1.0, 0.0, 0.0], 5), ([0.0; 4], 6)] {
        let (first, _) = crossing(
            &vehicle,
            &Scenario { damper_state: dampers, ..Scenario::default() },
            &SensorModel::envelope(seed),
        );
        let alone = ev.evaluate(&first, vehicle.wheelbase_m).unwrap();
        assert!(!alone.warnings.second_crossing, "{dampers:?}: one crossing");
        // A second car, slower, behind the first.
        let scenario = Scenario { speed_kmh: 6.5, ..Scenario::default() };
        let (second, _) = crossing(&vdamp_core::estimate::passat_b8(), &scenario, &SensorModel::envelope(seed + 10));
        let shift = first[first.len() - 1].t + 0.01;
        let both: Vec<Sample> =
            first.iter().copied().chain(second.iter().map(|s| Sample { t: s.t + shift, ..*s })).collect();
        let judged = ev.evaluate(&both, vehicle.wheelbase_m).unwrap();
        assert!(judged.warnings.second_crossing, "{dampers:?}: two crossings");
        assert_eq!(judged.condition, alone.condition);
        assert!(judged.warnings.messages().any(|m| m.contains("second crossing")));
    }
}

/// The roll evidence on the model (`criterion::roll`): at a square-on crossing one oil-empty absorber makes
/// its axle's body roll several times as much against its pitch as an intact axle's, the other axle's roll
/// stays near the intact one's, the roll's largest excursion is negative for a left corner and positive for a
/// right one, and the roll's coupling to the pitch moves by at least 0.15 away from the intact axle's, its
/// sign naming the side (opposite at the two axles: the pitch lifts the front and lowers the rear) while the
/// other axle's moves by less; at low and at high suspension friction, through a real box's noise.
#[test]
fn one_worn_corner_rolls_the_body_after_its_axle() {
    for friction_n in [40.0, 250.0] {
        let mut vehicle = vdamp_core::estimate::passat_b8();
        vehicle.front.friction_n = friction_n;
        vehicle.rear.friction_n = friction_n;
        let mut ev = evaluator();
        let mut roll = |dampers: [f64; 4], seed: u64| {
            let scenario = Scenario { damper_state: dampers, angle_deg: 90.0, ..Scenario::default() };
            let (samples, _) = crossing(&vehicle, &scenario, &SensorModel::envelope(seed));
            let e = ev.evaluate(&samples, vehicle.wheelbase_m).unwrap();
            [&e.front, &e.rear].map(|a| (a.roll_ratio, a.roll_peak_rad_s, a.roll_coupling))
        };
        let intact = roll([1.0; 4], 41);
        for (corner, dampers) in [
            ("FL", [0.0, 1.0, 1.0, 1.0]),
            ("FR", [1.0, 0.0, 1.0, 1.0]),
            ("RL", [1.0, 1.0, 0.0, 1.0]),
            ("RR", [1.0, 1.0, 1.0, 0.0]),
        ] {
            let worn = roll(dampers, 42);
            let (axle, other) = if corner.starts_with('F') { (0, 1) } else { (1, 0) };
            let left = corner.ends_with('L');
            let context = format!(
                "friction {friction_n} N, {corner}: roll ratio {:.3} (intact {:.3}), other axle {:.3} (intact {:.3}), \
                 peak {:+.3} rad/s, coupling {:+.3} (intact {:+.3}), other axle's {:+.3} (intact {:+.3})",
                worn[axle].0,
                intact[axle].0,
                worn[other].0,
                intact[other].0,
                worn[axle].1,
                worn[axle].2,
                intact[axle].2,
                worn[other].2,
                intact[other].2
            );
            // Measured: 2.2-3.8 times the intact axle's; the other axle 0.85-1.2 times its intact value.
            assert!(worn[axle].0 > 2.0 * intact[axle].0, "{context}");
            assert!((0.7..1.4).contains(&(worn[other].0 / intact[other].0)), "{context}");
            assert_eq!(worn[axle].1 < 0.0, left, "{context}");
            // Measured: the worn axle's coupling moves by 0.16-0.42, the other axle's by 0.02-0.08.
            let shift = worn[axle].2 - intact[axle].2;
            let towards_left = if axle == 0 { shift < 0.0 } else { shift > 0.0 };
            assert!(shift.abs() > 0.15 && towards_left == left, "{context}");
            assert!((worn[other].2 - intact[other].2).abs() < 0.12, "{context}");
        }
    }
}

/// The service calibration's side model names each single oil-empty corner of the example car that it fails,
/// square on and oblique, at low and high friction: the worn corner `fail`, its partner `partner`, the other
/// axle passing. (Measured: 14 of the 16 axles fail; at 250 N and 90° neither front corner does.)
#[test]
fn the_service_calibration_names_a_single_worn_corner() {
    use vdamp_core::criterion::CornerState;
    let (text, source) = vdamp_core::judge::builtin_limits("builtin:service").expect("a built-in").expect("known");
    let limits = vdamp_core::sweep::limits::parse_limits(text, source).expect("the compiled-in limits parse");
    let method = limits.method(None).expect("the compiled-in method");
    assert!(matches!(&method, Method::Combined(m) if m.sides.is_some()), "the service limits have a side model");
    let mut ev = Evaluator::new(CriterionConfig::default(), limits.limits(), 3000);
    ev.set_method(method);
    let (mut failures, mut failed) = (Vec::new(), 0);
    for friction_n in [40.0, 250.0] {
        let mut vehicle = vdamp_core::estimate::passat_b8();
        vehicle.front.friction_n = friction_n;
        vehicle.rear.friction_n = friction_n;
        for angle_deg in [90.0, 84.0] {
            for corner in 0..4 {
                let mut dampers = [1.0; 4];
                dampers[corner] = 0.0;
                let scenario = Scenario { damper_state: dampers, angle_deg, ..Scenario::default() };
                let (samples, _) = crossing(&vehicle, &scenario, &SensorModel::envelope(50 + corner as u64));
                let e = ev.evaluate(&samples, vehicle.wheelbase_m).unwrap();
                let states = e.corners().as_array().map(|c| c.state);
                if states[corner] == CornerState::Pass {
                    continue;
                }
                failed += 1;
                let mut expected = [CornerState::Pass; 4];
                expected[corner] = CornerState::Fail;
                expected[corner ^ 1] = CornerState::Partner;
                if states != expected {
                    failures.push(format!("{friction_n} N, {angle_deg}°, corner {corner}: {states:?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(failed >= 12, "{failed} of 16 worn axles fail");
}

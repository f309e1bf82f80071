//! The random validation set: every drawn case stays inside the documented envelope, varies what the
//! estimation keeps fixed, and simulates.

use std::collections::HashSet;

use vdamp_core::criterion::Condition;
use vdamp_core::estimate::Level;
use vdamp_core::validation::{
    axle_truths, random_case, random_case_in, AxleTruth, Mix, CONDITIONS, CORNER_CONDITIONS, INTACT_SHARE, WORN_SHARE,
};
use vdamp_core::{AxleConcept, BumpShape, Simulation};

const DRAWS: u64 = 200;
const SEED: u64 = 2026;

fn within(name: &str, v: f64, lo: f64, hi: f64) {
    assert!(v.is_finite() && v >= lo && v <= hi, "{name} = {v} outside {lo}..{hi}");
}

#[test]
fn two_hundred_draws_respect_the_envelope() {
    let mut conditions = [0usize; 4];
    let mut front_concepts = HashSet::new();
    let mut rear_concepts = HashSet::new();
    let mut shapes = HashSet::new();
    let (mut nominal_speed, mut fast) = (0, 0);
    let (mut min_mass, mut max_mass) = (f64::INFINITY, 0.0_f64);
    for i in 0..DRAWS {
        let c = random_case(SEED, i);
        let v = &c.vehicle;
        v.validate().unwrap_or_else(|e| panic!("case {i}: {e}"));
        within("mass_kg", v.mass_kg, 900.0, 2600.0);
        min_mass = min_mass.min(v.mass_kg);
        max_mass = max_mass.max(v.mass_kg);
        within("wheelbase_m", v.wheelbase_m, 2.3, 3.1);
        within("front_axle_load_share", v.front_axle_load_share, 0.50, 0.62);
        for (axle, f) in [(&v.front, c.labels.body_frequency_hz[0]), (&v.rear, c.labels.body_frequency_hz[1])] {
            within("tire.width_m", axle.tire.width_m, 0.165, 0.255);
            within("tire.radius_m", axle.tire.radius_m, 0.27, 0.40);
            within("track_m", axle.track_m, 1.3, 1.75);
            within("friction_n", axle.friction_n, 40.0, 250.0);
            within("body frequency", f, Level::MINIMUM.body_frequency_hz, Level::MAXIMUM.body_frequency_hz);
            within("spring.progression", axle.spring.progression, 0.0, 0.8);
            within("damper.rebound_gain", axle.damper.rebound_gain, 0.8, 2.0);
            within("unsprung_mass_kg", axle.unsprung_mass_kg, 10.0, 80.0);
        }
        for z in c.labels.damping_ratio {
            within("damping ratio", z, Level::MINIMUM.damping_ratio, Level::MAXIMUM.damping_ratio);
        }
        front_concepts.insert(v.front.concept);
        rear_concepts.insert(v.rear.concept);

        let s = &c.scenario;
        within("speed_kmh", s.speed_kmh, 5.5, 14.5);
        if (7.0..=9.0).contains(&s.speed_kmh) {
            nominal_speed += 1;
        }
        if s.speed_kmh > 11.5 {
            fast += 1;
        }
        within("angle_deg", s.angle_deg, 80.0, 90.0);
        within("bump.height_m", s.bump.height_m, 0.040, 0.080);
        within("bump.length_m", s.bump.length_m, 0.300, 0.600);
        within("approach_s", s.approach_s, 1.0, 3.0);
        within("run_out_s", c.labels.run_out_s, 2.5, 5.0);
        shapes.insert(std::mem::discriminant(&s.bump.shape));
        if let BumpShape::Trapezoid { ramp_m } = s.bump.shape {
            assert!(2.0 * ramp_m <= s.bump.length_m);
        }

        let m = &c.sensor;
        within("gyro noise", m.gyro_noise_rad_s, 0.005, 0.01);
        within("accel noise", m.accel_noise_m_s2, 0.02, 0.05);
        for b in m.gyro_bias_rad_s {
            within("gyro bias", b, -0.01, 0.01);
        }
        for a in m.misalignment_rad {
            within("misalignment", a.to_degrees(), -2.0, 2.0);
        }
        assert_eq!(m.bits, 16);

        conditions[CONDITIONS.iter().position(|x| *x == c.condition).unwrap()] += 1;
        let degraded = match c.condition {
            Condition::Intact => [false, false],
            Condition::FrontDegraded => [true, false],
            Condition::RearDegraded => [false, true],
            Condition::BothDegraded => [true, true],
        };
        for (corner, d) in s.damper_state.iter().enumerate() {
            if degraded[corner / 2] {
                assert_eq!(*d, 0.0, "case {i}");
            } else {
                within("intact damper state", *d, 0.85, 1.0);
            }
        }
    }
    assert_eq!(conditions, [50; 4], "equal shares");
    assert!(min_mass < 1000.0 && max_mass > 2500.0, "masses span the envelope: {min_mass}..{max_mass}");
    assert_eq!(shapes.len(), 3);
    assert_eq!(rear_concepts.len(), AxleConcept::ALL.len(), "{rear_concepts:?}");
    assert!(front_concepts.len() >= 4, "{front_concepts:?}");
    // Half the crossings at the nominal speed, plus a ninth of the others' 5.5–14.5 km/h (61 %); a sixth of them
    // above 11.5 km/h, where the judged range used to end.
    assert!(nominal_speed > 100 && nominal_speed < 145, "{nominal_speed} of {DRAWS} at 7-9 km/h");
    assert!(fast > 18 && fast < 50, "{fast} of {DRAWS} above 11.5 km/h");
}

#[test]
fn the_service_mix_draws_its_shares_of_worn_corners_on_the_same_cars() {
    let mut names = std::collections::BTreeMap::new();
    let (mut partial_shares, mut worn_axles, mut intact_axles, mut marginal_axles) = (Vec::new(), 0, 0, 0);
    for i in 0..DRAWS {
        let c = random_case_in(Mix::Service, SEED, i);
        let pair = random_case(SEED, i);
        // Only the dampers differ from the paper's mix.
        assert_eq!(c.vehicle, pair.vehicle, "case {i}");
        assert_eq!(c.sensor, pair.sensor, "case {i}");
        let mut scenario = c.scenario.clone();
        scenario.damper_state = pair.scenario.damper_state;
        assert_eq!(scenario, pair.scenario, "case {i}");
        *names.entry(c.name).or_insert(0) += 1;
        let d = c.scenario.damper_state;
        let expected_worn: Vec<usize> = match c.name {
            "intact" => vec![],
            "front_degraded" | "front_partial" => vec![0, 1],
            "rear_degraded" | "rear_partial" => vec![2, 3],
            "both_degraded" | "all_partial" => vec![0, 1, 2, 3],
            single => vec![CORNER_CONDITIONS.iter().position(|n| *n == single).expect(single)],
        };
        for (corner, &share) in d.iter().enumerate() {
            if !expected_worn.contains(&corner) {
                within("intact damper state", share, INTACT_SHARE, 1.0);
            } else if c.name.ends_with("_partial") {
                within("partial damper state", share, 0.30, 0.60);
                partial_shares.push(share);
            } else {
                assert_eq!(share, 0.0, "case {i} {}", c.name);
            }
        }
        for t in axle_truths(d) {
            match t {
                AxleTruth::Worn => worn_axles += 1,
                AxleTruth::Intact => intact_axles += 1,
                AxleTruth::Marginal => marginal_axles += 1,
            }
        }
        // The case's condition is which axles have a worn corner.
        let worn = axle_truths(d).map(|t| t == AxleTruth::Worn);
        assert_eq!(worn, vdamp_core::validation::degraded_axles(c.condition), "case {i}");
    }
    // Per block of eight: two intact, two single corners, one each front / rear pair, one partial axle, one of
    // all four worn; over the 25 blocks every corner is the worn one alike (12 or 13 times).
    let count = |n: &str| names.get(n).copied().unwrap_or(0);
    assert_eq!(count("intact"), 50);
    assert_eq!((count("front_degraded"), count("rear_degraded")), (25, 25));
    assert_eq!(count("front_partial") + count("rear_partial"), 25);
    assert_eq!(count("both_degraded") + count("all_partial"), 25);
    for corner in CORNER_CONDITIONS {
        assert!((12..=13).contains(&count(corner)), "{corner}: {names:?}");
    }
    // Partial shares on both sides of the worn line; marginal axles only where both corners are above it.
    assert!(partial_shares.iter().any(|&s| s <= WORN_SHARE) && partial_shares.iter().any(|&s| s > WORN_SHARE));
    assert!(marginal_axles > 0 && marginal_axles < 20, "{marginal_axles} marginal axles");
    assert!(worn_axles > 150 && intact_axles > 150, "{worn_axles} worn, {intact_axles} intact axles");
}

#[test]
fn every_drawn_case_simulates_with_its_run_out() {
    for i in 0..DRAWS {
        let c = random_case(SEED, i);
        let sim = Simulation::new(&c.vehicle, &c.scenario, &c.sensor).unwrap_or_else(|e| panic!("case {i}: {e}"));
        let samples = sim.run_to_vec().unwrap_or_else(|e| panic!("case {i}: {e}"));
        let truth = sim.truth();
        let end = samples.last().unwrap().t;
        assert!(end - truth.rear_axle_off_bump_s >= 2.5, "case {i}: run-out {}", end - truth.rear_axle_off_bump_s);
        assert!((truth.front_axle_at_bump_s - c.scenario.approach_s).abs() < 1e-12);
        assert!(samples.iter().all(|s| s.channels().iter().all(|v| v.is_finite())), "case {i}");
    }
}

#[test]
fn a_case_is_rebuilt_alone_and_sets_are_prefixes() {
    // Case 37 drawn alone equals case 37 drawn after 0..37: nothing carries over between cases.
    let alone = random_case(SEED, 37);
    let in_order: Vec<_> = (0..38).map(|i| random_case(SEED, i)).collect();
    assert_eq!(in_order[37], alone);
    assert_eq!(alone.labels.index, 37);
    assert_eq!(alone.labels.set_seed, SEED);
}

mod intervals {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};
    use vdamp_core::validation::Rate;

    fn config() -> Config {
        Config { cases: 256, rng_seed: RngSeed::Fixed(0xC1_0BE5), ..Config::default() }
    }

    proptest! {
        #![proptest_config(config())]

        /// The interval holds the observed share, stays in [0, 1], and widens with the confidence; more
        /// counts at the same share narrow it.
        #[test]
        fn an_interval_holds_its_share_and_widens_with_confidence(total in 1_usize..20_000, pick in 0.0_f64..=1.0) {
            let hits = ((total as f64) * pick).round() as usize;
            let rate = Rate { hits, total };
            let share = rate.fraction().unwrap();
            let mut previous = (share, share);
            for confidence in [0.5, 0.9, 0.95, 0.99] {
                let (lo, hi) = rate.interval(confidence).unwrap();
                prop_assert!((0.0..=share).contains(&lo) && (share..=1.0).contains(&hi), "{hits}/{total}: {lo}..{hi}");
                prop_assert!(lo <= previous.0 && hi >= previous.1, "{hits}/{total} at {confidence}");
                previous = (lo, hi);
            }
            let (lo, hi) = rate.interval(0.95).unwrap();
            let (lo4, hi4) = Rate { hits: 4 * hits, total: 4 * total }.interval(0.95).unwrap();
            prop_assert!(hi4 - lo4 < hi - lo, "{hits}/{total}: {lo4}..{hi4} against {lo}..{hi}");
        }
    }
}

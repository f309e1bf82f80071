//! The sweep's crossings: what each one simulates.

use vdamp_core::estimate::Level;
use vdamp_core::fleet::{ParameterSpace, Registry};
use vdamp_core::sensor::SensorModel;
use vdamp_core::sweep::{Boxes, SweepOptions, SweepSpec, DEFAULT_NOISE_SEED, MAX_BLOCK};
use vdamp_core::{Bump, Error};

const REGISTRY: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/fleet/registry.csv"));

#[test]
fn each_crossing_of_the_default_sweep_has_a_box_of_its_own() {
    let sets = ParameterSpace::new(&Registry::parse(REGISTRY).unwrap()).top(2).to_vec();
    let spec = SweepOptions::default().spec(sets).unwrap();
    assert_eq!(spec.boxes, Boxes::Envelope { seed: DEFAULT_NOISE_SEED });
    let boxes: Vec<SensorModel> = (0..50).map(|i| spec.boxes.of(i)).collect();
    assert_eq!(boxes[7], SensorModel::envelope(DEFAULT_NOISE_SEED + 7));
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            assert_ne!(a.misalignment_rad, b.misalignment_rad);
            assert_ne!(a.accel_noise_m_s2, b.accel_noise_m_s2);
            assert_ne!(a.vibration_m_s2, b.vibration_m_s2);
        }
    }
    // Within the envelope's ranges, and spread across them (not one corner of it).
    let vibration: Vec<f64> = boxes.iter().map(|b| b.vibration_m_s2).collect();
    assert!(vibration.iter().all(|v| (0.0..=0.1).contains(v)));
    assert!(vibration.iter().any(|&v| v < 0.03) && vibration.iter().any(|&v| v > 0.07));
    // One box: the same box for every crossing, only its noise stream moves on.
    let one = SensorModel::envelope(5);
    assert_eq!(Boxes::One(one).of(3), SensorModel { seed: one.seed + 3, ..one });
    assert!(SweepSpec::paper(Vec::new()).boxes.is_ideal());
    assert!(!Boxes::One(one).is_ideal());
}

#[test]
fn stations_conditions_vary_per_group_and_are_shared_within_it() {
    let sets = ParameterSpace::new(&Registry::parse(REGISTRY).unwrap()).top(2).to_vec();
    let mut options = SweepOptions::default();
    let spec = options.spec(sets.clone()).unwrap();
    let per_group = spec.speeds_kmh.len() * spec.friction_factors.len() * spec.cases.len();
    let conditions = |i: usize| spec.vehicle_and_bump(&spec.job(i));
    // One group (set, angle, level): every case and speed sees the same car and bump ...
    let (first, bump) = conditions(0);
    for i in 1..per_group {
        assert_eq!(spec.group(&spec.job(i)), 0);
        assert_eq!(conditions(i), (first.clone(), bump.clone()), "crossing {i}");
    }
    // ... the next group another, inside the envelope, and the same on every call.
    let (other, other_bump) = conditions(per_group);
    assert_ne!(first.front.friction_n, other.front.friction_n);
    assert_ne!(bump, other_bump);
    for v in [&first, &other] {
        for axle in [&v.front, &v.rear] {
            assert!((40.0..=250.0).contains(&axle.friction_n), "{}", axle.friction_n);
        }
    }
    assert!((0.04..=0.08).contains(&bump.height_m));
    assert_eq!(conditions(per_group), (other, other_bump));
    // Each draw of a set, angle and level is a group of its own: another car and bump at the same level.
    let per_draw = per_group * spec.levels.len();
    assert_eq!((spec.job(per_draw).level, spec.job(per_draw).draw, spec.job(per_draw).angle), (0, 1, 0));
    let (drawn, drawn_bump) = conditions(per_draw);
    assert_ne!(drawn.front.friction_n, first.front.friction_n);
    assert_ne!(drawn_bump, bump);
    assert_eq!(spec.len(), 2 * spec.angles_deg.len() * spec.draws * per_draw);
    // The estimate ties each level's damping to its stiffness, the same on both axles; the envelope draws
    // them apart (a soft car may be well damped, its rear stiffer than its front), inside the levels' span.
    let (soft, stiff) = (sets[0].vehicle(&Level::MINIMUM), sets[0].vehicle(&Level::MAXIMUM));
    let groups = spec.angles_deg.len() * spec.levels.len();
    let mut ratios = Vec::new();
    for g in 0..groups {
        let (v, _) = conditions(g * per_group);
        let estimate = sets[0].vehicle(&spec.levels[spec.job(g * per_group).level].level());
        assert_ne!(v.front.damping_ns_per_m, estimate.front.damping_ns_per_m, "group {g}");
        for (a, lo, hi) in [(&v.front, &soft.front, &stiff.front), (&v.rear, &soft.rear, &stiff.rear)] {
            assert!((lo.spring_rate_n_per_m..=hi.spring_rate_n_per_m).contains(&a.spring_rate_n_per_m), "group {g}");
            assert!(
                (lo.damping_ns_per_m * 0.99..=hi.damping_ns_per_m * 1.01).contains(&a.damping_ns_per_m),
                "group {g}"
            );
        }
        ratios.push(v.rear.spring_rate_n_per_m / v.front.spring_rate_n_per_m);
    }
    let estimated = soft.rear.spring_rate_n_per_m / soft.front.spring_rate_n_per_m;
    assert!(ratios.iter().any(|r| (r - estimated).abs() > 0.05 * estimated), "{ratios:?} vs {estimated}");
    // Intact absorbers scatter per crossing, oil-empty ones stay empty.
    let states = |i: usize| spec.scenario(&spec.job(i)).damper_state;
    let (a, b) = (states(0), states(1));
    assert_ne!(a, b);
    assert!(a.iter().all(|s| (0.85..=1.0).contains(s)), "{a:?}");
    let rear_empty = (0..per_group).find(|&i| spec.cases[spec.job(i).case].name == "rear_oil_empty").unwrap();
    assert_eq!(&states(rear_empty)[2..], &[0.0, 0.0]);
    // Nominal conditions: the estimate itself on the sweep's bump, intact at 1.
    options.envelope_seed = None;
    let nominal = options.spec(sets.clone()).unwrap();
    let (v, b) = nominal.vehicle_and_bump(&nominal.job(per_group));
    assert_eq!(v, sets[0].vehicle(&nominal.levels[1].level()));
    assert_eq!(b, Bump::default());
    assert_eq!(nominal.scenario(&nominal.job(0)).damper_state, [1.0; 4]);
    // At least one draw.
    options.draws = Some(0);
    assert!(matches!(options.spec(sets.clone()), Err(Error::InvalidParameter { name, .. }) if name == "draws"));
    options.draws = None;
    // A bump of one's own needs nominal conditions.
    options.envelope_seed = Some(1);
    options.bump.height_m = 0.07;
    assert!(matches!(options.spec(sets), Err(Error::InvalidParameter { name, .. }) if name == "bump"));
}

#[test]
fn blocks_are_bounded_whatever_the_sweep_size() {
    // A parallel sweep holds a bounded group of blocks in flight: the block must not grow with the draws.
    let sets = ParameterSpace::new(&Registry::parse(REGISTRY).unwrap()).top(2).to_vec();
    let options = SweepOptions { draws: Some(100), ..SweepOptions::default() };
    let spec = options.spec(sets).unwrap();
    let per_set_and_angle = spec.len() / spec.sets.len() / spec.angles_deg.len();
    assert!(per_set_and_angle > 10 * MAX_BLOCK, "{per_set_and_angle}");
    let range = 7..spec.len() - 3;
    let blocks: Vec<_> = spec.blocks(range.clone()).collect();
    assert_eq!(blocks.first().map(|b| b.start), Some(range.start));
    assert_eq!(blocks.last().map(|b| b.end), Some(range.end));
    assert!(blocks.windows(2).all(|w| w[0].end == w[1].start));
    assert!(blocks.iter().all(|b| !b.is_empty() && b.len() <= MAX_BLOCK));
    assert!(blocks.len() <= range.len() / MAX_BLOCK + 2);
}

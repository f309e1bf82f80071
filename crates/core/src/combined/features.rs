//! The combined method's features of a crossing: each axle's evidence, four products of the two axles',
//! the floor's band energies and both axles' roll evidence, bounded and in a fixed order ([`FEATURE_NAMES`]).

use crate::criterion::{AxleResult, FloorEnergies, FLOOR_FEATURES, FLOOR_FEATURE_NAMES};

use super::side::{side_features, SIDE_FEATURES};

/// Number of features of the combined method.
pub const FEATURES: usize = 2 * AXLE_FEATURES + 4 + FLOOR_FEATURES + SIDE_FEATURES;

/// Number of features of one axle.
pub const AXLE_FEATURES: usize = 12;

/// Names of the combined method's features of a crossing, in order: twelve of the front axle, the same twelve
/// of the rear axle, the four products of the front's and the rear's ln K and end free ratio, the
/// floor's band energies ([`crate::criterion::Evaluation::floor_band_energies`], window by window), then the
/// roll evidence of the front axle and of the rear axle ([`ROLL_FEATURE_NAMES`]). The products let the
/// model read one axle's evidence in the light of the other's: behind a worn front axle the body still
/// swings when the rear wheels climb, which makes the rear's ratios look damped. The roll evidence shows one worn
/// absorber, which halves its axle's damping on one side only: the heave and pitch the axle rings with then
/// roll the body (`docs/method.md`, "The side evidence").
pub const FEATURE_NAMES: [&str; FEATURES] = concat_names(
    concat_names::<{ FEATURES - FLOOR_FEATURES - SIDE_FEATURES }, FLOOR_FEATURES, { FEATURES - SIDE_FEATURES }>(
        BASE_FEATURE_NAMES,
        FLOOR_FEATURE_NAMES,
    ),
    ROLL_FEATURE_NAMES,
);

/// The roll evidence's names among [`FEATURE_NAMES`]: the [`AxleResult`] fields of the front axle, then of the rear.
pub const ROLL_FEATURE_NAMES: [&str; SIDE_FEATURES] = [
    "front_roll_ratio",
    "front_roll_peak_rad_s",
    "front_roll_coupling",
    "front_roll_heave_coupling",
    "front_roll_climb_rad",
    "front_roll_climb_peak_rad_s",
    "rear_roll_ratio",
    "rear_roll_peak_rad_s",
    "rear_roll_coupling",
    "rear_roll_heave_coupling",
    "rear_roll_climb_rad",
    "rear_roll_climb_peak_rad_s",
];

/// The first [`FEATURE_NAMES`]: the axles' evidence and the products.
const BASE_FEATURE_NAMES: [&str; FEATURES - FLOOR_FEATURES - SIDE_FEATURES] = [
    "front_ln_k",
    "front_heave_decay",
    "front_end_free_ratio",
    "front_end_late_ratio",
    "front_end_damping",
    "front_ln_end_frequency_hz",
    "front_end_swing_1",
    "front_end_swing_2",
    "front_end_swing_3",
    "front_end_drop_ratio",
    "front_end_rebound_ratio",
    "front_end_rebound_s",
    "rear_ln_k",
    "rear_heave_decay",
    "rear_end_free_ratio",
    "rear_end_late_ratio",
    "rear_end_damping",
    "rear_ln_end_frequency_hz",
    "rear_end_swing_1",
    "rear_end_swing_2",
    "rear_end_swing_3",
    "rear_end_drop_ratio",
    "rear_end_rebound_ratio",
    "rear_end_rebound_s",
    "front_ln_k*rear_ln_k",
    "front_ln_k*rear_end_free_ratio",
    "front_end_free_ratio*rear_ln_k",
    "front_end_free_ratio*rear_end_free_ratio",
];

/// `a` followed by `b` (for constant tables of names).
pub(crate) const fn concat_names<const A: usize, const B: usize, const N: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; N] {
    assert!(A + B == N, "the lengths must add up");
    let mut out = [""; N];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// The combined method's features of a crossing from its two axles' results and the floor's band energies,
/// in [`FEATURE_NAMES`] order. Values are bounded (decays to 0–2, log ratios to ±10, damping ratios to
/// −1…1, frequencies floored at 0.1 Hz, energies at [`crate::criterion::FLOOR_ENERGY_FLOOR`]) so that no single odd crossing dominates the model's scores. Needs the
/// evidence of `az` and `wx`: without them the values are NaN and the method is not used (see
/// [`crate::criterion::Warnings`]).
pub fn features(front: &AxleResult, rear: &AxleResult, floor: &FloorEnergies) -> [f64; FEATURES] {
    let of = |a: &AxleResult| {
        [
            crate::math::ln(a.k.clamp(1e-6, 1e12)),
            bounded(a.heave_decay, 0.0, 2.0),
            bounded(a.end_free_ratio, -10.0, 10.0),
            bounded(a.end_late_ratio, -10.0, 10.0),
            bounded(a.end_damping, -1.0, 1.0),
            crate::math::ln(a.end_frequency_hz.max(0.1)),
            bounded(a.end_swing_ratios[0], -10.0, 10.0),
            bounded(a.end_swing_ratios[1], -10.0, 10.0),
            bounded(a.end_swing_ratios[2], -10.0, 10.0),
            bounded(a.end_drop_ratio, -10.0, 10.0),
            bounded(a.end_rebound_ratio, -10.0, 10.0),
            bounded(a.end_rebound_s, 0.0, 2.0),
        ]
    };
    let (a, b) = (of(front), of(rear));
    let products = [a[0] * b[0], a[0] * b[2], a[2] * b[0], a[2] * b[2]];
    let roll = oriented_roll(side_features(front, rear));
    core::array::from_fn(|i| match i {
        _ if i < AXLE_FEATURES => a[i],
        _ if i < 2 * AXLE_FEATURES => b[i - AXLE_FEATURES],
        _ if i < 2 * AXLE_FEATURES + 4 => products[i - 2 * AXLE_FEATURES],
        _ if i < FEATURES - SIDE_FEATURES => floor.as_flattened()[i - 2 * AXLE_FEATURES - 4],
        _ => roll[i - (FEATURES - SIDE_FEATURES)],
    })
}

/// The roll evidence of both axles ([`side_features`] of the front axle: the front's six, then the rear's) with
/// each axle's signed values turned so that its own climb rolls the body positive. A crossing at 80° and its mirror
/// image at 100° (the other side climbing first, or a car mirrored left for right) then give the same values:
/// whether an axle is worn does not depend on the side, and the sweep crosses at angles up to 90° only. What stays
/// is each value's sign relative to its axle's climb, which the oblique crossing and the side of a worn absorber
/// set. Each axle has its own reference: square on, a worn rear corner rolls the rear's climb while the front's is
/// noise. A NaN climb (no `wx`) leaves the values NaN.
fn oriented_roll(mut roll: [f64; SIDE_FEATURES]) -> [f64; SIDE_FEATURES] {
    const RATIO: usize = 0;
    const CLIMB: usize = 4;
    for axle in roll.chunks_exact_mut(SIDE_FEATURES / 2) {
        let sign = if axle[CLIMB] < 0.0 { -1.0 } else { 1.0 };
        for (i, value) in axle.iter_mut().enumerate() {
            if i != RATIO {
                *value *= sign;
            }
        }
    }
    roll
}

/// `x` clamped to `[lo, hi]`, NaN kept (a missing value must not pass for a bound).
pub(crate) fn bounded(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        x
    } else {
        x.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criterion::{FLOOR_BANDS_HZ, FLOOR_WINDOWS, FLOOR_WINDOW_NAMES};

    #[test]
    fn features_put_the_floor_energies_where_their_names_say() {
        let axle = AxleResult::default();
        let floor: [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS] =
            core::array::from_fn(|w| core::array::from_fn(|b| (10 * w + b) as f64));
        let f = features(&axle, &axle, &floor);
        for (w, window) in FLOOR_WINDOW_NAMES.iter().enumerate() {
            for (b, (lo, hi)) in FLOOR_BANDS_HZ.iter().enumerate() {
                let name = alloc::format!("ln_floor_{window}_{lo}_{hi}_hz");
                let i = FEATURE_NAMES.iter().position(|n| *n == name).unwrap_or_else(|| panic!("{name}"));
                assert_eq!(f[i], (10 * w + b) as f64, "{name}");
            }
        }
    }

    #[test]
    fn a_mirrored_crossing_has_the_same_roll_features() {
        let mut front = AxleResult::default();
        (front.roll_ratio, front.roll_peak_rad_s, front.roll_coupling) = (1.4, 0.05, 0.3);
        (front.roll_heave_coupling, front.roll_climb_rad, front.roll_climb_peak_rad_s) = (0.02, 0.01, 0.04);
        let mut rear = front;
        (rear.roll_coupling, rear.roll_climb_rad) = (-0.2, 0.008);
        let mirror = |a: &AxleResult| AxleResult {
            roll_peak_rad_s: -a.roll_peak_rad_s,
            roll_coupling: -a.roll_coupling,
            roll_heave_coupling: -a.roll_heave_coupling,
            roll_climb_rad: -a.roll_climb_rad,
            roll_climb_peak_rad_s: -a.roll_climb_peak_rad_s,
            ..*a
        };
        let floor = [[0.0; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];
        let (f, m) = (features(&front, &rear, &floor), features(&mirror(&front), &mirror(&rear), &floor));
        assert_eq!(f.map(f64::to_bits), m.map(f64::to_bits));
        // Each axle's coupling keeps its sign against its own climb.
        let at = |name: &str| FEATURE_NAMES.iter().position(|n| *n == name).unwrap_or_else(|| panic!("{name}"));
        assert_eq!((f[at("front_roll_coupling")], f[at("rear_roll_coupling")]), (0.3, -0.2));
        let mut rear_first = rear;
        (rear_first.roll_climb_rad, rear_first.roll_coupling) = (-0.008, 0.2);
        assert_eq!(features(&front, &rear_first, &floor)[at("rear_roll_coupling")], -0.2);
    }

    #[test]
    fn bounded_clamps_and_keeps_nan() {
        assert_eq!(bounded(5.0, 0.0, 2.0), 2.0);
        assert!(bounded(f64::NAN, 0.0, 2.0).is_nan());
    }
}

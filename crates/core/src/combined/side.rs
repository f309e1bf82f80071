//! The side evidence: which of a worn axle's two corners is the worn one, from the roll the box measures.
//!
//! A worn axle's verdict comes from the combined method; its roll says which side. One worn absorber leaves
//! its corner less damped than its partner, so the heave and pitch the axle rings with couple into roll
//! (`roll_coupling`, `roll_heave_coupling`), and the roll's largest swing (`roll_peak_rad_s`) lifts the
//! sound side. An oblique crossing rolls the body too; the roll over the climb (`roll_climb_rad`,
//! `roll_climb_peak_rad_s`) says by how much and which side climbed first, so the model can take that
//! share out; the other axle's climb, on the same bump at the same angle, says it again without this axle's
//! worn corner in it. A logistic regression per axle on the six values of each axle and their pairwise
//! products (the climb's share and the coupling's sign act together), fitted on the sweep's crossings with one
//! worn corner, gives the probability that the left corner is the worn one. It cannot tell one worn absorber
//! from two (both worn roll the body as little as both intact), so it names a side only as the likelier of
//! the two.

use alloc::vec::Vec;

use super::features::bounded;
use crate::criterion::AxleResult;

/// Number of side features of an axle: six of its own roll evidence, then the same six of the other axle.
pub const SIDE_FEATURES: usize = 2 * ROLL_VALUES;

/// Roll values of one axle that the side model reads.
const ROLL_VALUES: usize = 6;

/// The side features' names, in order: the [`AxleResult`] fields, of the judged axle, then of the other.
pub const SIDE_FEATURE_NAMES: [&str; SIDE_FEATURES] = [
    "roll_ratio",
    "roll_peak_rad_s",
    "roll_coupling",
    "roll_heave_coupling",
    "roll_climb_rad",
    "roll_climb_peak_rad_s",
    "other_roll_ratio",
    "other_roll_peak_rad_s",
    "other_roll_coupling",
    "other_roll_heave_coupling",
    "other_roll_climb_rad",
    "other_roll_climb_peak_rad_s",
];

/// Crossings with the left and with the right corner worn that a fit needs, each, per axle.
pub const MIN_SIDE_EXAMPLES: usize = 20;

/// The ridge penalty on the standardised weights (`RIDGE / (2n) · ‖w‖²` on the mean log-likelihood), which
/// keeps the fit finite when the sides separate and the many product terms from fitting noise.
const RIDGE: f64 = 10.0;

/// Newton steps of the fit at most (the penalised log-likelihood is strictly concave: it converges in about ten).
const NEWTON_STEPS: usize = 50;

/// The side features of axle `axle` (the other one being `other`) in [`SIDE_FEATURE_NAMES`] order, bounded so
/// that no odd crossing dominates (NaN kept: without `wx` there is no side evidence).
pub fn side_features(axle: &AxleResult, other: &AxleResult) -> [f64; SIDE_FEATURES] {
    let of = |a: &AxleResult| {
        [
            bounded(a.roll_ratio, 0.0, 10.0),
            bounded(a.roll_peak_rad_s, -2.0, 2.0),
            bounded(a.roll_coupling, -10.0, 10.0),
            bounded(a.roll_heave_coupling, -1.0, 1.0),
            bounded(a.roll_climb_rad, -0.5, 0.5),
            bounded(a.roll_climb_peak_rad_s, -2.0, 2.0),
        ]
    };
    let (own, theirs) = (of(axle), of(other));
    core::array::from_fn(|i| if i < ROLL_VALUES { own[i] } else { theirs[i - ROLL_VALUES] })
}

/// Terms of the side model: the [`SIDE_FEATURES`] standardised features and their pairwise products
/// (squares included), which let the climb's share and the coupling's sign act together.
pub const SIDE_TERMS: usize = SIDE_FEATURES + SIDE_FEATURES * (SIDE_FEATURES + 1) / 2;

/// A logistic regression of "the left corner is the worn one" on an axle's standardised side features and
/// their pairwise products ([`SIDE_TERMS`]), each term standardised again over the fitting set.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct SideModel {
    /// Feature means of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "fixed_values"))]
    pub mean: [f64; SIDE_FEATURES],
    /// Feature standard deviations of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "fixed_values"))]
    pub scale: [f64; SIDE_FEATURES],
    /// Term means of the fitting set (terms of the standardised features: [`side_terms`]).
    #[cfg_attr(feature = "serde", serde(with = "fixed_values"))]
    pub term_mean: [f64; SIDE_TERMS],
    /// Term standard deviations of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "fixed_values"))]
    pub term_scale: [f64; SIDE_TERMS],
    /// Weights on the standardised terms.
    #[cfg_attr(feature = "serde", serde(with = "fixed_values"))]
    pub weights: [f64; SIDE_TERMS],
    /// The log-odds at the mean terms.
    pub bias: f64,
}

/// The terms of standardised features `x`: `x` itself, then `x[i]·x[j]` for `i ≤ j` in row order.
pub fn side_terms(x: &[f64; SIDE_FEATURES]) -> [f64; SIDE_TERMS] {
    let mut out = [0.0; SIDE_TERMS];
    out[..SIDE_FEATURES].copy_from_slice(x);
    let mut k = SIDE_FEATURES;
    for i in 0..SIDE_FEATURES {
        for j in i..SIDE_FEATURES {
            out[k] = x[i] * x[j];
            k += 1;
        }
    }
    out
}

impl SideModel {
    /// The probability that the left corner of axle `axle` is the worn one, given that one of its two is
    /// (`other` the other axle). `None` when a side feature is missing (no `wx` or no `az`).
    pub fn left_worn_probability(&self, axle: &AxleResult, other: &AxleResult) -> Option<f64> {
        let x = side_features(axle, other);
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(logistic(self.log_odds(&x)))
    }

    fn log_odds(&self, x: &[f64; SIDE_FEATURES]) -> f64 {
        let standardised: [f64; SIDE_FEATURES] = core::array::from_fn(|i| (x[i] - self.mean[i]) / self.scale[i]);
        let terms = side_terms(&standardised);
        let mut z = self.bias;
        for k in 0..SIDE_TERMS {
            z += self.weights[k] * (terms[k] - self.term_mean[k]) / self.term_scale[k];
        }
        z
    }

    /// Fits the model on `(features, left_is_worn)` examples (those with a missing feature left out) by
    /// Newton's method on the ridge-penalised log-likelihood. `None` with fewer than
    /// [`MIN_SIDE_EXAMPLES`] of either side.
    pub fn fit(examples: &[([f64; SIDE_FEATURES], bool)]) -> Option<Self> {
        let kept: Vec<&([f64; SIDE_FEATURES], bool)> =
            examples.iter().filter(|(x, _)| x.iter().all(|v| v.is_finite())).collect();
        let lefts = kept.iter().filter(|(_, left)| *left).count();
        if lefts < MIN_SIDE_EXAMPLES || kept.len() - lefts < MIN_SIDE_EXAMPLES {
            return None;
        }
        let (mean, scale) = mean_and_scale(kept.iter().map(|(x, _)| x));
        let terms: Vec<[f64; SIDE_TERMS]> =
            kept.iter().map(|(x, _)| side_terms(&core::array::from_fn(|i| (x[i] - mean[i]) / scale[i]))).collect();
        let (term_mean, term_scale) = mean_and_scale(terms.iter());
        let rows: Vec<(Vec<f64>, f64)> = terms
            .iter()
            .zip(&kept)
            .map(|(t, (_, left))| {
                let row = core::iter::once(1.0)
                    .chain((0..SIDE_TERMS).map(|k| (t[k] - term_mean[k]) / term_scale[k]))
                    .collect();
                (row, f64::from(u8::from(*left)))
            })
            .collect();
        let w = newton(&rows)?;
        let mut weights = [0.0; SIDE_TERMS];
        weights.copy_from_slice(&w[1..]);
        let model = Self { mean, scale, term_mean, term_scale, weights, bias: w[0] };
        model.is_finite().then_some(model)
    }

    /// The model with every value mapped by `f` (for rounding to a file's precision).
    #[must_use]
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            mean: self.mean.map(&f),
            scale: self.scale.map(&f),
            term_mean: self.term_mean.map(&f),
            term_scale: self.term_scale.map(&f),
            weights: self.weights.map(&f),
            bias: f(self.bias),
        }
    }

    fn is_finite(&self) -> bool {
        let values = self.mean.iter().chain(&self.scale).chain(&self.term_mean).chain(&self.term_scale);
        values.chain(&self.weights).all(|v| v.is_finite())
            && self.bias.is_finite()
            && self.scale.iter().chain(&self.term_scale).all(|&s| s > 0.0)
    }
}

/// Per column the mean and the standard deviation (1 where a column is constant) of `rows`.
fn mean_and_scale<'a, const N: usize>(rows: impl Iterator<Item = &'a [f64; N]> + Clone) -> ([f64; N], [f64; N]) {
    let n = rows.clone().count().max(1) as f64;
    let mut mean = [0.0; N];
    for x in rows.clone() {
        for i in 0..N {
            mean[i] += x[i] / n;
        }
    }
    let mut var = [0.0; N];
    for x in rows {
        for i in 0..N {
            let d = x[i] - mean[i];
            var[i] += d * d / n;
        }
    }
    (mean, var.map(|v| if v > 1e-24 { crate::math::sqrt(v) } else { 1.0 }))
}

/// The weights (the first one the bias) that minimise the mean negative log-likelihood of the `(row, y)`
/// examples plus the ridge `RIDGE / (2n) · ‖w‖²` on all but the bias, by Newton's method from zero. `None`
/// when a step's system is singular.
fn newton(rows: &[(Vec<f64>, f64)]) -> Option<Vec<f64>> {
    let m = rows.first()?.0.len();
    let n = rows.len() as f64;
    let mut w = alloc::vec![0.0; m];
    let mut grad = alloc::vec![0.0; m];
    let mut hess = alloc::vec![0.0; m * m];
    for _ in 0..NEWTON_STEPS {
        grad.fill(0.0);
        hess.fill(0.0);
        for (row, y) in rows {
            let p = logistic(row.iter().zip(&w).map(|(a, b)| a * b).sum());
            let v = p * (1.0 - p) / n;
            for i in 0..m {
                grad[i] += (p - y) * row[i] / n;
                let vi = v * row[i];
                // The Hessian is symmetric: fill the upper triangle, mirror below.
                for j in i..m {
                    hess[i * m + j] += vi * row[j];
                }
            }
        }
        for i in 0..m {
            for j in 0..i {
                hess[i * m + j] = hess[j * m + i];
            }
        }
        for i in 1..m {
            grad[i] += RIDGE / n * w[i];
            hess[i * m + i] += RIDGE / n;
        }
        let step = solve(&mut hess, &mut grad)?;
        let size = step.iter().map(|s| s * s).sum::<f64>();
        for i in 0..m {
            w[i] -= step[i];
        }
        if size < 1e-24 {
            break;
        }
    }
    Some(w)
}

/// `1 / (1 + e^−z)`.
fn logistic(z: f64) -> f64 {
    1.0 / (1.0 + crate::math::exp(-z))
}

/// `a x = b` by Gaussian elimination with partial pivoting (`a` row-major `m × m`, both overwritten); `None`
/// when `a` is singular.
fn solve(a: &mut [f64], b: &mut [f64]) -> Option<Vec<f64>> {
    let m = b.len();
    for col in 0..m {
        let pivot = (col..m).max_by(|&i, &j| a[i * m + col].abs().total_cmp(&a[j * m + col].abs()))?;
        if a[pivot * m + col].abs() < 1e-300 {
            return None;
        }
        if pivot != col {
            for k in 0..m {
                a.swap(col * m + k, pivot * m + k);
            }
            b.swap(col, pivot);
        }
        for row in col + 1..m {
            let f = a[row * m + col] / a[col * m + col];
            if f != 0.0 {
                for k in col..m {
                    a[row * m + k] -= f * a[col * m + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = alloc::vec![0.0; m];
    for row in (0..m).rev() {
        let s: f64 = (row + 1..m).map(|k| a[row * m + k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row * m + row];
    }
    Some(x)
}

/// (De)serialises a fixed-length list of values (serde's own arrays stop at 32 elements).
#[cfg(feature = "serde")]
mod fixed_values {
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer, const N: usize>(values: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values)
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        let values = alloc::vec::Vec::<f64>::deserialize(d)?;
        let len = values.len();
        values.try_into().map_err(|_| D::Error::invalid_length(len, &"one value per side feature or term"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axle(coupling: f64, climb: f64) -> AxleResult {
        AxleResult {
            roll_ratio: 0.5,
            roll_peak_rad_s: 0.1,
            roll_coupling: coupling,
            roll_heave_coupling: 0.0,
            roll_climb_rad: climb,
            roll_climb_peak_rad_s: 0.0,
            ..AxleResult::default()
        }
    }

    #[test]
    fn solve_matches_a_known_system() {
        let x = solve(&mut [2.0, 1.0, 1.0, 3.0], &mut [3.0, 5.0]).expect("regular");
        assert!((x[0] - 0.8).abs() < 1e-12 && (x[1] - 1.4).abs() < 1e-12, "{x:?}");
        assert_eq!(solve(&mut [1.0, 2.0, 2.0, 4.0], &mut [1.0, 2.0]), None);
    }

    #[test]
    fn the_terms_are_the_features_then_their_products() {
        let x: [f64; SIDE_FEATURES] = core::array::from_fn(|i| (i + 1) as f64);
        let t = side_terms(&x);
        assert_eq!(t[..SIDE_FEATURES], x);
        assert_eq!((t[SIDE_FEATURES], t[SIDE_FEATURES + 1]), (1.0, 2.0), "x0·x0, x0·x1");
        assert_eq!(t[SIDE_TERMS - 1], 144.0, "x11·x11");
    }

    #[test]
    fn the_fit_learns_a_side_that_the_coupling_names_after_the_climbs_share() {
        // Left worn: coupling below the climb's share (20 × climb); right worn: above. Noise on both.
        let mut rng = crate::rng::Rng::new(7);
        let examples: Vec<([f64; SIDE_FEATURES], bool)> = (0..4000)
            .map(|i| {
                let left = i % 2 == 0;
                let climb = rng.range(-0.05, 0.05);
                let coupling = 20.0 * climb + if left { -0.4 } else { 0.4 } + rng.range(-0.3, 0.3);
                (
                    side_features(
                        &axle(coupling, climb),
                        &AxleResult { roll_coupling: rng.range(-1.0, 1.0), ..axle(0.0, 0.0) },
                    ),
                    left,
                )
            })
            .collect();
        let model = SideModel::fit(&examples).expect("enough of each side");
        // A coupling that looks "left" only once the climb's share is taken out.
        assert!(model.left_worn_probability(&axle(0.2, 0.03), &axle(0.0, 0.0)).expect("finite") > 0.9);
        assert!(model.left_worn_probability(&axle(0.6, 0.0), &axle(0.0, 0.0)).expect("finite") < 0.1);
        let correct = examples
            .iter()
            .filter(|(x, left)| {
                let a = AxleResult { roll_coupling: x[2], roll_climb_rad: x[4], ..axle(0.0, 0.0) };
                (model.left_worn_probability(&a, &axle(0.0, 0.0)).expect("finite") > 0.5) == *left
            })
            .count();
        assert!(correct >= 3900, "{correct} of 4000");
        assert_eq!(model.left_worn_probability(&axle(f64::NAN, 0.0), &axle(0.0, 0.0)), None);
    }

    #[test]
    fn the_fit_needs_both_sides() {
        let examples: Vec<_> =
            (0..100).map(|i| (side_features(&axle(f64::from(i), 0.0), &axle(0.0, 0.0)), i < 10)).collect();
        assert_eq!(SideModel::fit(&examples), None);
    }
}

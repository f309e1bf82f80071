//! Where a limit goes between two groups of values: the intact axles' and the worn ones' criterion values
//! or scores, at the fewest misjudged (a false fail weighing as many false passes as asked), in the middle
//! of the gap; and how well it separates them.

use alloc::vec::Vec;

/// How one axle's limit was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxleLimit {
    /// The limit of the criterion value.
    pub limit: f64,
    /// Judged crossings with this axle intact.
    pub intact: usize,
    /// Judged crossings with this axle oil-empty.
    pub degraded: usize,
    /// Intact axles above the limit (would fail).
    pub false_fails: usize,
    /// Oil-empty axles at or below the limit (would pass).
    pub false_passes: usize,
    /// Largest criterion value of an intact axle.
    pub intact_max: f64,
    /// Smallest criterion value of an oil-empty axle.
    pub degraded_min: f64,
    /// `degraded_min / intact_max`: above 1 the two groups are fully separated, by this factor.
    pub separation: f64,
    /// Smallest ratio between the limit and a correctly judged value on either side (≥ 1): how far the
    /// limit is from the nearest crossing it judges right.
    pub margin: f64,
    /// The intact axles' values at the [`PERCENTILES`] (where the fleet's intact cars fall, for reports).
    #[cfg_attr(feature = "serde", serde(default))]
    pub intact_percentiles: [f64; 5],
    /// The oil-empty axles' values at the [`PERCENTILES`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub degraded_percentiles: [f64; 5],
}

/// The shares, %, at which [`AxleLimit`] gives the two groups' values: the middle 50 % and 90 % of each
/// and its median.
pub const PERCENTILES: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

/// `values` at the [`PERCENTILES`] (the nearest rank of the sorted values); NaN for no values.
#[must_use]
pub fn percentiles(values: &[f64]) -> [f64; 5] {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    PERCENTILES.map(|p| {
        if sorted.is_empty() {
            return f64::NAN;
        }
        let rank = p / 100.0 * (sorted.len() - 1) as f64;
        sorted[(rank + 0.5) as usize]
    })
}

impl AxleLimit {
    /// Specificity on the sweep: intact axles judged intact.
    pub fn specificity(&self) -> f64 {
        1.0 - self.false_fails as f64 / self.intact.max(1) as f64
    }

    /// Sensitivity on the sweep: oil-empty axles judged degraded.
    pub fn sensitivity(&self) -> f64 {
        1.0 - self.false_passes as f64 / self.degraded.max(1) as f64
    }
}

/// The limit between `intact` and `degraded` values (an axle fails above it) with the fewest misjudged,
/// ties towards fewer false fails, at the geometric midpoint of its gap.
pub fn choose_limit(intact: &[f64], degraded: &[f64]) -> Option<AxleLimit> {
    choose_threshold(intact, degraded, true, 1)
}

/// As [`choose_limit`] with one false fail counted as `false_fail_weight` false passes; `geometric` puts the
/// threshold at the geometric midpoint of its gap (for ratios), otherwise at the arithmetic one (for scores),
/// and then the margin is a difference, not a ratio.
pub fn choose_threshold(
    intact: &[f64],
    degraded: &[f64],
    geometric: bool,
    false_fail_weight: usize,
) -> Option<AxleLimit> {
    if intact.is_empty() || degraded.is_empty() {
        return None;
    }
    // Candidates: every value; the limit goes between a value and the next larger one.
    let mut all: Vec<(f64, bool)> =
        intact.iter().map(|&k| (k, false)).chain(degraded.iter().map(|&k| (k, true))).collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Start with the limit below everything: every intact axle fails, no degraded one passes.
    let (mut false_fails, mut false_passes) = (intact.len(), 0usize);
    let mut best = (false_fail_weight * false_fails + false_passes, false_fails, 0usize);
    for (i, &(_, is_degraded)) in all.iter().enumerate() {
        if is_degraded {
            false_passes += 1;
        } else {
            false_fails -= 1;
        }
        // A limit between all[i] and all[i + 1]; identical values cannot be split.
        if i + 1 < all.len() && all[i + 1].0 == all[i].0 {
            continue;
        }
        let candidate = (false_fail_weight * false_fails + false_passes, false_fails, i + 1);
        if (candidate.0, candidate.1) < (best.0, best.1) {
            best = candidate;
        }
    }
    let (_, ff, split) = best;
    let (first, last) = (all[0].0, all[all.len() - 1].0);
    let below = match (split > 0, geometric) {
        (true, _) => all[split - 1].0,
        (false, true) => first / 2.0,
        (false, false) => first - 1.0,
    };
    let above = match (split < all.len(), geometric) {
        (true, _) => all[split].0,
        (false, true) => last * 2.0,
        (false, false) => last + 1.0,
    };
    let limit = if geometric && below > 0.0 && above.is_finite() {
        crate::math::sqrt(below * above)
    } else {
        f64::midpoint(below, above)
    };
    let intact_max = intact.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let degraded_min = degraded.iter().copied().fold(f64::INFINITY, f64::min);
    let fp = degraded.iter().filter(|&&k| k <= limit).count();
    let ff_check = intact.iter().filter(|&&k| k > limit).count();
    debug_assert_eq!(ff, ff_check);
    // The nearest correctly judged value on each side of the limit.
    let pass_below = intact.iter().copied().filter(|&k| k <= limit).fold(f64::NEG_INFINITY, f64::max);
    let fail_above = degraded.iter().copied().filter(|&k| k > limit).fold(f64::INFINITY, f64::min);
    let margin = if geometric {
        (limit / pass_below).min(fail_above / limit)
    } else {
        (limit - pass_below).min(fail_above - limit)
    };
    Some(AxleLimit {
        limit,
        intact: intact.len(),
        degraded: degraded.len(),
        false_fails: ff_check,
        false_passes: fp,
        intact_max,
        degraded_min,
        separation: if geometric { degraded_min / intact_max } else { degraded_min - intact_max },
        margin,
        intact_percentiles: percentiles(intact),
        degraded_percentiles: percentiles(degraded),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_the_nearest_ranks() {
        let values: Vec<f64> = (0..=100).rev().map(f64::from).collect();
        assert_eq!(percentiles(&values), [5.0, 25.0, 50.0, 75.0, 95.0]);
        assert_eq!(percentiles(&[3.0]), [3.0; 5]);
        assert_eq!(percentiles(&[1.0, 2.0, 3.0, 4.0, 5.0]), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!(percentiles(&[]).iter().all(|p| p.is_nan()));
        let l = choose_limit(&[1.0, 2.0, 4.0], &[16.0, 20.0]).expect("both groups");
        assert_eq!(l.intact_percentiles, [1.0, 2.0, 2.0, 4.0, 4.0]);
        assert_eq!(l.degraded_percentiles, [16.0, 16.0, 20.0, 20.0, 20.0]);
    }

    #[test]
    fn separable_groups_get_the_geometric_midpoint() {
        let l = choose_limit(&[1.0, 2.0, 4.0], &[16.0, 20.0]).expect("both groups");
        assert!((l.limit - 8.0).abs() < 1e-12);
        assert_eq!((l.false_fails, l.false_passes), (0, 0));
        assert!((l.separation - 4.0).abs() < 1e-12);
        assert!((l.margin - 2.0).abs() < 1e-12);
    }

    #[test]
    fn overlap_minimises_errors_and_prefers_passing_intact_axles() {
        // One degraded value among the intact ones: splitting below it fails one intact axle (4.0) and misses
        // none, splitting above passes the degraded 3.0: both cost one error, fewer false fails wins.
        let l = choose_limit(&[1.0, 2.0, 4.0], &[3.0, 16.0]).expect("both groups");
        assert_eq!((l.false_fails, l.false_passes), (0, 1));
        assert!((l.limit - 8.0).abs() < 1e-12);
        assert!(l.separation < 1.0);
    }

    #[test]
    fn a_heavier_false_fail_moves_the_threshold_above_intact_outliers() {
        // Two intact axles score above three degraded ones: counted alike, failing the two costs less than
        // passing the three; a false fail worth 10 false passes keeps both intact ones passing.
        let intact = [0.0, 0.5, 1.0, 1.5, 5.0, 5.5];
        let degraded = [3.0, 3.5, 4.0, 6.0, 7.0];
        let even = choose_threshold(&intact, &degraded, false, 1).expect("both");
        assert_eq!((even.false_fails, even.false_passes), (2, 0));
        assert!((even.limit - 2.25).abs() < 1e-12, "{even:?}");
        let weighted = choose_threshold(&intact, &degraded, false, 10).expect("both");
        assert_eq!((weighted.false_fails, weighted.false_passes), (0, 3));
        assert!((weighted.limit - 5.75).abs() < 1e-12, "{weighted:?}");
    }
}

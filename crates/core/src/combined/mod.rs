//! The combined method: the paper's K together with the motion of the body's two ends and the floor's
//! spectrum, read by small networks of the four cases (intact, front, rear, both axles oil-empty) fitted on
//! a fleet sweep. [`features`](mod@features) lays out a crossing's evidence, [`network`] is the classifier, [`fit`]
//! fits the model and its thresholds on a sweep's crossings; [`CombinedModel`] is what a limit file holds
//! and the evaluator applies.

pub mod features;
pub mod fit;
pub mod network;
pub mod side;

use alloc::vec::Vec;

pub use features::{features, AXLE_FEATURES, FEATURES, FEATURE_NAMES, ROLL_FEATURE_NAMES};
pub use network::Network;
pub use side::{side_features, SideModel, SIDE_FEATURES, SIDE_FEATURE_NAMES};

/// The worn cases the combined method tells from an intact car, in order: front axle, rear axle, both.
pub const WORN_CASES: [&str; 3] = ["front_oil_empty", "rear_oil_empty", "both_oil_empty"];

/// The combined method's model: [`Network`]s of the four cases (intact, and the
/// [`WORN_CASES`]) on a crossing's standardised features `(feature − mean) / scale`, each fitted by
/// [`fit`] on the sweep's crossings without one fifth of its parameter sets. An axle's score is its
/// log-odds of being worn (the cases that include it against the others), averaged over the networks, minus
/// its threshold; it fails when its score is above 0.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct CombinedModel {
    /// Feature means of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "feature_values"))]
    pub mean: [f64; FEATURES],
    /// Feature standard deviations of the fitting set.
    #[cfg_attr(feature = "serde", serde(with = "feature_values"))]
    pub scale: [f64; FEATURES],
    /// The networks whose log-odds are averaged (at least one).
    pub networks: Vec<network::Network>,
    /// `[front, rear]` log-odds above which the axle fails.
    pub thresholds: [f64; 2],
    /// Per axle `[front, rear]`: the damping left on the sweep's axles by their held-out score, for the
    /// damping estimate ([`CombinedModel::damping_left`]); absent from older files.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub damping: Option<[ShareTable; 2]>,
    /// Per axle `[front, rear]`: the side model that names the worn corner of a worn axle
    /// ([`SideModel`]); absent from files whose sweep had no crossings with one worn corner.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub sides: Option<[SideModel; 2]>,
    /// Per axle `[front, rear]`: the damping left on the sweep's cars by the mean held-out score of two of
    /// their crossings, for the same-car estimate ([`CombinedModel::same_car_damping_left`]); absent from
    /// older files.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub same_car_damping: Option<[ShareTable; 2]>,
}

/// The share of an intact absorber's damping that the sweep's axles kept, by their held-out score: the
/// sweep's crossings sorted by score into bins of equal counts, and per bin the 5th, 50th and 95th percentile
/// of the axle's mean damper share (1 the estimate's intact damper, 0 oil-empty; both corners averaged).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct ShareTable {
    /// The highest score of each bin but the last, rising.
    pub edges: Vec<f64>,
    /// Per bin `[5 %, 50 %, 95 %]` of the share, one more than `edges`.
    pub shares: Vec<[f64; 3]>,
}

impl ShareTable {
    /// Bins of a table.
    pub const BINS: usize = 20;

    /// The table of `(score, share)` pairs (at least one; NaN scores left out): [`ShareTable::BINS`] bins of
    /// equal counts (fewer for fewer pairs).
    pub fn new(mut pairs: Vec<(f64, f64)>) -> Option<Self> {
        pairs.retain(|(score, share)| score.is_finite() && share.is_finite());
        if pairs.is_empty() {
            return None;
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let bins = Self::BINS.min(pairs.len());
        let (mut edges, mut shares) = (Vec::with_capacity(bins - 1), Vec::with_capacity(bins));
        for b in 0..bins {
            let part = &pairs[b * pairs.len() / bins..(b + 1) * pairs.len() / bins];
            let mut values: Vec<f64> = part.iter().map(|p| p.1).collect();
            values.sort_by(f64::total_cmp);
            let at = |q: f64| values[crate::math::round(q * (values.len() - 1) as f64) as usize];
            shares.push([at(0.05), at(0.5), at(0.95)]);
            if b + 1 < bins {
                edges.push(part[part.len() - 1].0);
            }
        }
        Some(Self { edges, shares })
    }

    /// `[5 %, 50 %, 95 %]` of the damping left at `score`: its bin's (the first whose edge is at least the
    /// score, else the last). NaN for a NaN score.
    pub fn at(&self, score: f64) -> [f64; 3] {
        if score.is_nan() || self.shares.is_empty() {
            return [f64::NAN; 3];
        }
        let bin = self.edges.partition_point(|&edge| edge < score);
        self.shares[bin.min(self.shares.len() - 1)]
    }

    /// Heap bytes the table holds.
    pub fn heap_bytes(&self) -> usize {
        self.edges.capacity() * core::mem::size_of::<f64>() + self.shares.capacity() * core::mem::size_of::<[f64; 3]>()
    }
}

/// (De)serialises a model's per-feature values as a list (serde's own arrays stop at 32 elements).
#[cfg(feature = "serde")]
mod feature_values {
    use super::FEATURES;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(values: &[f64; FEATURES], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; FEATURES], D::Error> {
        let values = alloc::vec::Vec::<f64>::deserialize(d)?;
        let len = values.len();
        values.try_into().map_err(|_| D::Error::invalid_length(len, &"one value per feature (FEATURE_NAMES)"))
    }
}

impl CombinedModel {
    /// The features standardised as the networks read them.
    pub fn standardised(&self, features: &[f64; FEATURES]) -> [f64; FEATURES] {
        core::array::from_fn(|i| (features[i] - self.mean[i]) / self.scale[i])
    }

    /// The log-odds `[front, rear]` of each axle being worn, before the thresholds (NaN without networks).
    pub fn log_odds(&self, features: &[f64; FEATURES]) -> [f64; 2] {
        network::mean_axle_log_odds(self.networks.iter(), &self.standardised(features))
    }

    /// The scores `[front, rear]`: log-odds minus thresholds (an axle fails above 0).
    pub fn scores(&self, features: &[f64; FEATURES]) -> [f64; 2] {
        let [f, r] = self.log_odds(features);
        [f - self.thresholds[0], r - self.thresholds[1]]
    }

    /// The damping left on each axle `[front, rear]` at the scores `[front, rear]`, `[5 %, 50 %, 95 %]` as
    /// the sweep's axles of such scores kept it (`None` without the tables).
    pub fn damping_left(&self, scores: [f64; 2]) -> Option<[[f64; 3]; 2]> {
        let tables = self.damping.as_ref()?;
        Some([tables[0].at(scores[0]), tables[1].at(scores[1])])
    }

    /// The damping left on each axle `[front, rear]` of a car at the mean scores `[front, rear]` of two or
    /// more of its crossings, as the sweep's cars of such mean scores over two crossings kept it (`None`
    /// without the tables). With more than two crossings the range is that of two: on the safe side.
    pub fn same_car_damping_left(&self, mean_scores: [f64; 2]) -> Option<[[f64; 3]; 2]> {
        let tables = self.same_car_damping.as_ref()?;
        Some([tables[0].at(mean_scores[0]), tables[1].at(mean_scores[1])])
    }

    /// Heap bytes the model holds.
    pub fn heap_bytes(&self) -> usize {
        self.networks.capacity() * core::mem::size_of::<network::Network>()
            + self.networks.iter().map(network::Network::heap_bytes).sum::<usize>()
            + self.damping.as_ref().map_or(0, |t| t.iter().map(ShareTable::heap_bytes).sum())
            + self.same_car_damping.as_ref().map_or(0, |t| t.iter().map(ShareTable::heap_bytes).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_share_table_bins_by_score_and_reads_the_percentiles() {
        // 100 axles: scores 0..99, the first 40 keep 1.0, the next 30 half, the last 30 nothing.
        let pairs: Vec<(f64, f64)> = (0..100)
            .map(|i| {
                (
                    f64::from(i),
                    if i < 40 {
                        1.0
                    } else if i < 70 {
                        0.5
                    } else {
                        0.0
                    },
                )
            })
            .collect();
        let t = ShareTable::new(pairs).expect("pairs");
        assert_eq!((t.edges.len(), t.shares.len()), (19, 20));
        assert!(t.edges.windows(2).all(|w| w[0] < w[1]), "{:?}", t.edges);
        assert_eq!(t.at(-5.0), [1.0; 3], "below every score: the first bin");
        assert_eq!(t.at(50.0), [0.5; 3]);
        assert_eq!(t.at(1e9), [0.0; 3], "above every score: the last bin");
        // The bin of scores 35..39 holds only intact axles, 40..44 only half ones.
        assert_eq!(t.at(39.0), [1.0; 3]);
        assert_eq!(t.at(39.5), [0.5; 3]);
        assert!(t.at(f64::NAN)[0].is_nan());
        // A bin that mixes: its 5 % and 95 % span the mix.
        let mixed = ShareTable::new((0..80).map(|i| (f64::from(i), f64::from(i % 2))).collect()).expect("pairs");
        assert_eq!(mixed.at(10.0), [0.0, 1.0, 1.0]);
        assert_eq!(ShareTable::new(vec![(f64::NAN, 1.0)]), None);
    }
}

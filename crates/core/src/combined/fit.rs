//! Fits the combined method on a sweep's crossings with both axles labelled: the features standardised,
//! networks of the four cases trained without each fold of the parameter sets, and per axle the threshold
//! on the held-out log-odds of being worn.

use alloc::vec::Vec;

use super::network::{self, Network, Training};
use super::{CombinedModel, FEATURES};
use crate::error::{Error, Result};
use crate::threshold::{choose_threshold, AxleLimit};

/// One crossing with both axles labelled: its combined-method features and its case (0 intact, 1 front
/// oil-empty, 2 rear oil-empty, 3 both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelledCrossing {
    /// The crossing's features.
    pub features: [f64; FEATURES],
    /// Its case.
    pub case: u8,
    /// The crossing's parameter set ([`crate::sweep::Job::set`]): the fit holds sets out, not crossings.
    pub set: usize,
    /// The car it crossed with ([`crate::sweep::SweepSpec::car_of`]): crossings of one car pair up for the
    /// same-car damping estimate.
    pub car: usize,
    /// Per axle `[front, rear]` the mean share of an intact absorber's damping its two corners kept, for
    /// the damping estimate ([`super::ShareTable`]).
    pub shares: [f64; 2],
}

/// How many false passes one false fail of the combined method's threshold weighs on the sweep. The goal
/// allows 0.3 % false fails (specificity 99.7 %) against 3 % false passes (sensitivity 97 %), a weight of
/// 10 on the cars judged; an intact car the sweep has not seen still scores high more often than the
/// sweep's own intact crossings, even held out by set, so the sweep's false fails weigh more.
/// Chosen on the goal's cost (10 × false fails + false passes) on the development set (`--random 800
/// --seed 77`) and the 3000 (`--random 3000 --seed 555 --mix axle_pairs`) together, with real default sweeps of seeds 1, 2
/// and 3 (each weight's thresholds placed on the same held-out scores): weight 20 cost 54 / 112 / 71, 30
/// 57 / 99 / 84, 40 64 / 99 / 99, 70 80 / 106 / 106, 100 96 / 125 / 149, 150 96 / 143 / 165. At 30 each
/// seed meets the goal there on both axles (specificity 99.89–99.95 %, sensitivity 97.2–99.4 %); at 20
/// seed 2 fails 7 intact rears (99.63 %), from 100 up the rear's sensitivity falls below 97 %. With one
/// box for the whole sweep (before [`crate::sweep::Boxes::Envelope`]) the best weight was 150, at a cost of 100 / 121 /
/// 202. These were measured before the other end's two windows of the floor's spectrum
/// ([`crate::criterion::FLOOR_WINDOW_NAMES`]); with them: 20 52 / 94 / 75, 30 56 / 93 / 73, 40 56 / 93 /
/// 78, 70 56 / 93 / 93, 100 95 / 137 / 101.
pub const FALSE_FAIL_WEIGHT: usize = 30;

/// The combined method's networks: the sweep's parameter sets are dealt into this many folds (set `i` into
/// fold `i mod FOLDS`), and [`NETWORKS_PER_FOLD`] networks are trained without each fold. The thresholds
/// are placed on each crossing's score by the networks that did not see its set, so they allow for cars the
/// fit has not seen; the check averages all of them.
pub const FOLDS: usize = 5;

/// Networks trained without each fold (each with its own seed): their mean is a held-out score with less of
/// one training run's chance in it. Two instead of one, with default sweeps of seeds 1, 2 and 3 and a false
/// fail weighing 150, cost 100 / 121 / 202 against 126 / 123 / 216 on the development set and the 3000.
pub const NETWORKS_PER_FOLD: usize = 2;

/// How each of the combined method's networks is trained. Chosen with a numpy prototype trained on the
/// default sweep (five folds of sets, thresholds on the held-out scores at the false-fail weight 40), scored
/// by the goal's cost on the development set and the 3000 together: 60 epochs cost 79 against 120 for 30;
/// a weight decay of 10 cost 79 against 80, 86 and 133 for 3, 0.1 and 100.
pub const TRAINING: Training = Training { epochs: 60, batch: 200, learning_rate: 1e-3, weight_decay: 10.0, seed: 1 };

/// Runs the combined method's independent network fits, one per fold: in turn ([`InTurn`]), or on all
/// cores (the CLI's). The networks come back in fold order whatever the runner, so the fit is the same.
pub trait FitRunner {
    /// `fit(i)` for each `i < fits`, in order of `i`.
    fn run(&self, fits: usize, fit: &(dyn Fn(usize) -> Network + Sync)) -> Vec<Network>;
}

/// Runs the fits one after another.
#[derive(Clone, Copy, Debug, Default)]
pub struct InTurn;

impl FitRunner for InTurn {
    fn run(&self, fits: usize, fit: &(dyn Fn(usize) -> Network + Sync)) -> Vec<Network> {
        (0..fits).map(fit).collect()
    }
}

/// The mean and standard deviation (1 where it is 0) of each feature over `data`, into `model`.
fn standardise(data: &[LabelledCrossing], model: &mut CombinedModel) {
    let n = data.len() as f64;
    for d in data {
        for (m, f) in model.mean.iter_mut().zip(&d.features) {
            *m += f / n;
        }
    }
    for d in data {
        for ((s, m), f) in model.scale.iter_mut().zip(&model.mean).zip(&d.features) {
            *s += (f - m) * (f - m) / n;
        }
    }
    for s in &mut model.scale {
        *s = if *s > 0.0 { crate::math::sqrt(*s) } else { 1.0 };
    }
}

/// Each crossing's fold: its parameter set's rank among the sets present, modulo the folds there can be
/// (at most [`FOLDS`]); with a single set, its own position instead.
pub(crate) fn fold_of(data: &[LabelledCrossing]) -> Vec<usize> {
    let mut sets: Vec<usize> = data.iter().map(|d| d.set).collect();
    sets.sort_unstable();
    sets.dedup();
    if sets.len() < 2 {
        let folds = FOLDS.min(data.len());
        return (0..data.len()).map(|i| i % folds).collect();
    }
    let folds = FOLDS.min(sets.len());
    data.iter().map(|d| sets.binary_search(&d.set).map_or(0, |rank| rank % folds)).collect()
}

/// Fits the combined method on the crossings with both axles labelled: their features standardised,
/// [`NETWORKS_PER_FOLD`] [`Network`]s of the four cases per fold of the parameter sets ([`FOLDS`]), each
/// trained as `training` (fit `i`, without fold `i mod` the folds, with the seed `training.seed + i`); then
/// per axle the threshold on the log-odds of being worn, placed on each crossing's held-out log-odds (the
/// mean of the networks that did not see its set) where the fewest labelled axles are misjudged, a false
/// fail counting `false_fail_weight` times ([`FALSE_FAIL_WEIGHT`] by default), at the midpoint of the gap. A sweep of one parameter set is
/// dealt into folds crossing by crossing instead. Returns the model and the held-out scores' figures
/// (scores in place of criterion values).
///
/// # Errors
/// [`Error::InvalidParameter`] unless intact crossings and a worn case of each axle are in `data` (or an
/// axle has no threshold to place).
pub fn fit(
    data: &[LabelledCrossing],
    runner: &dyn FitRunner,
    training: &Training,
    false_fail_weight: usize,
) -> Result<(CombinedModel, [AxleLimit; 2])> {
    let missing = |name: &str| Error::InvalidParameter {
        name: name.into(),
        value: 0.0,
        reason:
            "the combined method needs judged crossings of all four cases: intact, front, rear and both axles oil-empty",
    };
    let has = |cases: &[u8]| data.iter().any(|d| cases.contains(&d.case));
    if !has(&[0]) || !has(&[1, 3]) || !has(&[2, 3]) {
        return Err(missing("cases"));
    }
    let mut model = CombinedModel {
        mean: [0.0; FEATURES],
        scale: [0.0; FEATURES],
        networks: Vec::new(),
        thresholds: [0.0; 2],
        damping: None,
        sides: None,
        same_car_damping: None,
    };
    standardise(data, &mut model);
    let folds = fold_of(data);
    let fold_count = folds.iter().copied().max().map_or(0, |f| f + 1);
    let standardised = |d: &LabelledCrossing| (model.standardised(&d.features), usize::from(d.case));
    // Fit i leaves out fold i mod fold_count.
    let networks = runner.run(fold_count * NETWORKS_PER_FOLD, &|i| {
        let fold = i % fold_count;
        let rows: Vec<&LabelledCrossing> =
            data.iter().zip(&folds).filter(|&(_, &f)| f != fold).map(|(d, _)| d).collect();
        let training = Training { seed: training.seed + i as u64, ..*training };
        network::train(rows.len(), |j| standardised(rows[j]), &training)
    });
    let held_out: Vec<[f64; 2]> = data
        .iter()
        .zip(&folds)
        .map(|(d, &fold)| {
            let fits = networks.iter().skip(fold).step_by(fold_count);
            network::mean_axle_log_odds(fits, &standardised(d).0)
        })
        .collect();
    model.networks = networks;
    let mut limits = [None, None];
    for axle in 0..2 {
        let (mut intact, mut degraded) = (Vec::new(), Vec::new());
        for (d, s) in data.iter().zip(&held_out) {
            if (d.case >> axle) & 1 == 1 {
                degraded.push(s[axle]);
            } else {
                intact.push(s[axle]);
            }
        }
        let name = if axle == 0 { "front" } else { "rear" };
        let chosen = choose_threshold(&intact, &degraded, false, false_fail_weight).ok_or_else(|| missing(name))?;
        model.thresholds[axle] = chosen.limit;
        limits[axle] = Some(AxleLimit {
            limit: 0.0,
            intact_max: chosen.intact_max - chosen.limit,
            degraded_min: chosen.degraded_min - chosen.limit,
            intact_percentiles: chosen.intact_percentiles.map(|s| s - chosen.limit),
            degraded_percentiles: chosen.degraded_percentiles.map(|s| s - chosen.limit),
            ..chosen
        });
    }
    let [Some(lf), Some(lr)] = limits else { unreachable!("both filled above") };
    // The damping estimate: the shares the sweep's axles kept, by their held-out scores.
    let table = |axle: usize| {
        let pairs = data.iter().zip(&held_out).map(|(d, s)| (s[axle] - model.thresholds[axle], d.shares[axle]));
        super::ShareTable::new(pairs.collect())
    };
    model.damping = table(0).zip(table(1)).map(|(f, r)| [f, r]);
    // The same-car estimate: every pair of two crossings of one car, by the mean of their held-out scores,
    // against each of the two crossings' shares (the sweep draws an intact absorber's scatter per crossing,
    // so the car's share is either one's, and the table keeps one crossing's spread of shares).
    let mut order: Vec<usize> = (0..data.len()).collect();
    order.sort_by_key(|&i| (data[i].car, i));
    let mut pairs: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
    for group in order.chunk_by(|&a, &b| data[a].car == data[b].car) {
        for (k, &i) in group.iter().enumerate() {
            for &j in &group[k + 1..] {
                for (axle, axle_pairs) in pairs.iter_mut().enumerate() {
                    let score = f64::midpoint(held_out[i][axle], held_out[j][axle]) - model.thresholds[axle];
                    axle_pairs.push((score, data[i].shares[axle]));
                    axle_pairs.push((score, data[j].shares[axle]));
                }
            }
        }
    }
    let [front_pairs, rear_pairs] = pairs;
    model.same_car_damping =
        super::ShareTable::new(front_pairs).zip(super::ShareTable::new(rear_pairs)).map(|(f, r)| [f, r]);
    Ok((model, [lf, lr]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Crossings of 20 sets whose front is oil-empty exactly when feature 2 exceeds 0.6 and whose rear is
    /// when feature 9 does; the other features are noise from a fixed sequence.
    fn synthetic_crossings(n: usize, seed: u64) -> Vec<LabelledCrossing> {
        let mut rng = crate::rng::Rng::new(seed);
        (0..n)
            .map(|i| {
                let features: [f64; FEATURES] = core::array::from_fn(|_| rng.uniform());
                let case = u8::from(features[2] > 0.6) + 2 * u8::from(features[9] > 0.6);
                let shares = [f64::from(case & 1 == 0), f64::from(case & 2 == 0)];
                LabelledCrossing { features, case, set: i % 20, car: i / 4, shares }
            })
            .collect()
    }

    /// Axles of `d` whose log-odds of being worn are on the wrong side of 0 (the thresholds left out: at
    /// the heavy false-fail weight they trade many false passes for one false fail).
    fn misjudged(m: &CombinedModel, d: &[LabelledCrossing]) -> usize {
        d.iter()
            .map(|c| {
                let scores = m.log_odds(&c.features);
                (0..2).filter(|&axle| (scores[axle] > 0.0) != ((c.case >> axle) & 1 == 1)).count()
            })
            .sum()
    }

    /// Runs the fits last first, as threads finishing in any order might.
    struct Backwards;

    impl FitRunner for Backwards {
        fn run(&self, fits: usize, fit: &(dyn Fn(usize) -> Network + Sync)) -> Vec<Network> {
            let mut out: Vec<Network> = (0..fits).rev().map(fit).collect();
            out.reverse();
            out
        }
    }

    #[test]
    fn the_combined_fit_finds_each_axles_evidence_whatever_order_its_fits_run_in() {
        // Fewer crossings than a sweep's, so smaller steps, more of them.
        let training = Training { epochs: 25, batch: 50, learning_rate: 2e-3, ..TRAINING };
        let crossings = synthetic_crossings(2000, 7);
        let (model, figures) = fit(&crossings, &InTurn, &training, FALSE_FAIL_WEIGHT).expect("all four cases");
        assert_eq!(model.networks.len(), FOLDS * NETWORKS_PER_FOLD);
        let fresh = synthetic_crossings(1000, 8);
        // Fresh crossings of the same rule: of their 2000 axles, always judging intact misjudges 800.
        assert!(misjudged(&model, &fresh) <= 100, "{}", misjudged(&model, &fresh));
        // The held-out figures count every labelled crossing.
        assert_eq!(figures[0].intact + figures[0].degraded, 2000);
        // The same-car tables pair the crossings of each car (four a car here): an intact axle's mean score
        // lies low, a worn one's high.
        let same = model.same_car_damping.as_ref().expect("cars of several crossings");
        for table in same {
            assert_eq!(table.shares.len(), super::super::ShareTable::BINS);
            assert_eq!((table.at(-1e9), table.at(1e9)), ([1.0; 3], [0.0; 3]));
        }
        let (again, _) = fit(&crossings, &Backwards, &training, FALSE_FAIL_WEIGHT).expect("all four cases");
        assert_eq!(again, model);
        // Without the both case the fit still tells the axles apart.
        let three: Vec<LabelledCrossing> = crossings.iter().copied().filter(|c| c.case != 3).collect();
        let (model, _) = fit(&three, &InTurn, &training, FALSE_FAIL_WEIGHT).expect("intact, front and rear");
        let fresh: Vec<LabelledCrossing> = fresh.into_iter().filter(|c| c.case != 3).collect();
        assert!(misjudged(&model, &fresh) <= 100, "{}", misjudged(&model, &fresh));
        // Without intact crossings, or without a worn rear, there is nothing to fit.
        for keep in [|c: u8| c != 0, |c: u8| c <= 1] {
            let some: Vec<LabelledCrossing> = crossings.iter().copied().filter(|c| keep(c.case)).collect();
            let err = fit(&some, &InTurn, &TRAINING, FALSE_FAIL_WEIGHT);
            assert!(matches!(err, Err(Error::InvalidParameter { .. })), "{err:?}");
        }
    }

    #[test]
    fn folds_hold_whole_parameter_sets_out() {
        let mut data = synthetic_crossings(60, 1);
        for (i, d) in data.iter_mut().enumerate() {
            d.set = [4, 9, 30][i % 3];
        }
        // Three sets make three folds, each one set.
        let folds = fold_of(&data);
        for (d, f) in data.iter().zip(&folds) {
            assert_eq!(
                *f,
                match d.set {
                    4 => 0,
                    9 => 1,
                    _ => 2,
                }
            );
        }
        // Of 20 sets, each fold holds four; one set alone is dealt crossing by crossing.
        let folds = fold_of(&synthetic_crossings(60, 1));
        assert!((0..FOLDS).all(|f| folds.iter().filter(|&&x| x == f).count() == 12));
        for d in &mut data {
            d.set = 2;
        }
        assert_eq!(fold_of(&data)[..7], [0, 1, 2, 3, 4, 0, 1]);
    }
}

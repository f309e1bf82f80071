//! Collects the judged crossings of a sweep (a bounded reservoir of each) and derives the paper's limits
//! and the combined method's model from them.

use alloc::vec::Vec;

use super::{AxleTruth, Outcome, Row, SweepSpec};
use crate::combined::fit::{self, FitRunner, InTurn, LabelledCrossing, TRAINING};
use crate::combined::network::Training;
use crate::combined::{features, side_features, CombinedModel, SideModel, SIDE_FEATURES};
use crate::criterion::{AxleResult, FloorEnergies};
use crate::error::{Error, Result};
use crate::threshold::{choose_limit, AxleLimit};

/// Labelled axles kept per axle for the derivation. Beyond, a reservoir sample of this size is kept
/// (deterministic: a fixed seed, rows in index order), so memory stays flat for sweeps of any size.
pub const MAX_LABELLED: usize = 60_000;

/// One labelled axle: its criterion value and whether it is oil-empty.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Labelled {
    k: f64,
    degraded: bool,
}

/// Adds the `seen`-th item of a stream to `items`, a uniform sample of at most [`MAX_LABELLED`] of them
/// (reservoir sampling with `rng`).
fn reservoir_push<T>(items: &mut Vec<T>, seen: &mut usize, item: T, rng: &mut crate::rng::Rng) {
    *seen += 1;
    if items.capacity() == 0 {
        // Room for the whole sample at once: a growing vector would copy itself, holding its old and new
        // buffers together (the peak of a large sweep), while pages not yet written take no memory.
        items.reserve_exact(MAX_LABELLED);
    }
    if items.len() < MAX_LABELLED {
        items.push(item);
    } else {
        let j = (rng.next_u64() % *seen as u64) as usize;
        if j < MAX_LABELLED {
            items[j] = item;
        }
    }
}

/// Collects the criterion values of labelled axles and the features of crossings with both axles labelled
/// (rows themselves are not kept; at most [`MAX_LABELLED`] of each, 16 and 576 bytes apiece) and derives the
/// limits.
#[derive(Clone, Debug)]
pub struct LimitDerivation {
    /// `[front, rear]` labelled axles (all of them, or a reservoir sample).
    labelled: [Vec<Labelled>; 2],
    /// Labelled axles seen, per axle.
    seen: [usize; 2],
    reservoir: crate::rng::Rng,
    /// Crossings with both axles labelled (all of them, or a reservoir sample), and how many were seen.
    crossings: Vec<LabelledCrossing>,
    crossings_seen: usize,
    crossing_reservoir: crate::rng::Rng,
    /// Per axle, the side features of crossings with one worn corner and whether it is the left one (all of
    /// them, or a reservoir sample), and how many were seen.
    sides: [Vec<([f64; SIDE_FEATURES], bool)>; 2],
    sides_seen: [usize; 2],
    side_reservoir: crate::rng::Rng,
    refused: usize,
    judged: usize,
}

impl Default for LimitDerivation {
    fn default() -> Self {
        Self {
            labelled: [Vec::new(), Vec::new()],
            seen: [0, 0],
            reservoir: crate::rng::Rng::new(0x005E_ED11_4175),
            crossings: Vec::new(),
            crossings_seen: 0,
            crossing_reservoir: crate::rng::Rng::new(0x00C0_55ED),
            sides: [Vec::new(), Vec::new()],
            sides_seen: [0, 0],
            side_reservoir: crate::rng::Rng::new(0x005E_1DE5),
            refused: 0,
            judged: 0,
        }
    }
}

impl LimitDerivation {
    /// Adds one crossing.
    pub fn add(&mut self, spec: &SweepSpec, row: &Row) {
        match &row.outcome {
            Outcome::Judged(e) => {
                let case = &spec.cases[row.job.case];
                let state = spec.scenario(&row.job).damper_state;
                let (set, car) = (row.job.set, spec.car_of(&row.job));
                self.add_judged(case, state, [set, car], &e.front, &e.rear, &e.floor_band_energies);
            }
            Outcome::Refused(_) => self.add_refused(),
        }
    }

    /// Adds a judged crossing from its damper case and the damper states it was simulated with (the case's,
    /// with the intact absorbers' scatter: [`SweepSpec::scenario`]), its parameter set and car
    /// ([`Job::set`](crate::sweep::Job::set), [`SweepSpec::car_of`]),
    /// its axles' results and its floor's band energies (of the results only what
    /// [`super::csv::axle_results`] recovers from a row of `crossings.csv` is used). The paper's K is labelled
    /// by the case's [`truth`](super::DamperCase::truth) where both axles have one (both absorbers of each
    /// axle intact or oil-empty: the paper's cases and all four oil-empty), the
    /// combined method by its [`wear`](super::DamperCase::wear) (an axle with a corner at half its damping or
    /// less is worn, so one oil-empty absorber and partial loss are learnt as worn axles).
    pub fn add_judged(
        &mut self,
        case: &super::DamperCase,
        damper_state: [f64; 4],
        [set, car]: [usize; 2],
        front: &AxleResult,
        rear: &AxleResult,
        floor_band_energies: &FloorEnergies,
    ) {
        self.judged += 1;
        // The paper's K from the paper's cases alone: a case with a partly worn axle labels neither axle, so
        // that an intact axle beside a single worn absorber does not move the paper's limits.
        let truth = case.truth();
        if !truth.contains(&AxleTruth::Unlabelled) {
            for (axle, k) in [front.k, rear.k].into_iter().enumerate() {
                self.keep(axle, Labelled { k, degraded: truth[axle] == AxleTruth::Degraded });
            }
        }
        if let [Some(f), Some(r)] = case.wear() {
            let item = LabelledCrossing {
                features: features(front, rear, floor_band_energies),
                case: u8::from(f) + 2 * u8::from(r),
                set,
                car,
                shares: [
                    f64::midpoint(damper_state[0], damper_state[1]),
                    f64::midpoint(damper_state[2], damper_state[3]),
                ],
            };
            reservoir_push(&mut self.crossings, &mut self.crossings_seen, item, &mut self.crossing_reservoir);
        }
        for (axle, (left, [own, other])) in case.worn_side().into_iter().zip([[front, rear], [rear, front]]).enumerate()
        {
            if let Some(left) = left {
                let item = (side_features(own, other), left);
                reservoir_push(&mut self.sides[axle], &mut self.sides_seen[axle], item, &mut self.side_reservoir);
            }
        }
    }

    /// Adds a refused crossing (counted only).
    pub fn add_refused(&mut self) {
        self.refused += 1;
    }

    /// Keeps `item` (reservoir sampling once [`MAX_LABELLED`] are held).
    fn keep(&mut self, axle: usize, item: Labelled) {
        reservoir_push(&mut self.labelled[axle], &mut self.seen[axle], item, &mut self.reservoir);
    }

    /// Labelled axles kept, per axle (at most [`MAX_LABELLED`]).
    pub fn kept(&self) -> [usize; 2] {
        [self.labelled[0].len(), self.labelled[1].len()]
    }

    /// Labelled axles seen, per axle.
    pub fn seen(&self) -> [usize; 2] {
        self.seen
    }

    /// The criterion values of axle `axle`'s kept intact and oil-empty crossings.
    fn values(&self, axle: usize) -> (Vec<f64>, Vec<f64>) {
        let pick = |degraded: bool| {
            self.labelled[axle].iter().filter(|l| l.degraded == degraded).map(|l| l.k).collect::<Vec<f64>>()
        };
        (pick(false), pick(true))
    }

    /// Refused crossings seen.
    pub fn refused(&self) -> usize {
        self.refused
    }

    /// Judged crossings seen.
    pub fn judged(&self) -> usize {
        self.judged
    }

    /// The limits, per axle.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when an axle has no intact or no oil-empty judged crossing.
    pub fn derive(&self) -> Result<[AxleLimit; 2]> {
        let mut out = [None, None];
        for axle in 0..2 {
            let (intact, degraded) = self.values(axle);
            out[axle] = Some(choose_limit(&intact, &degraded).ok_or_else(|| Error::InvalidParameter {
                name: if axle == 0 { "front".into() } else { "rear".into() },
                value: 0.0,
                reason: "the sweep has no judged crossing with this axle intact, or none with it oil-empty",
            })?);
        }
        let [Some(front), Some(rear)] = out else { unreachable!("both filled above") };
        Ok([front, rear])
    }
}

impl LimitDerivation {
    /// [`LimitDerivation::fit_combined_with`] the fits in turn.
    ///
    /// # Errors
    /// As [`LimitDerivation::fit_combined_with`].
    pub fn fit_combined(&self, false_fail_weight: usize) -> Result<(CombinedModel, [AxleLimit; 2])> {
        self.fit_combined_with(&InTurn, false_fail_weight)
    }

    /// Fits the combined method on the crossings with both axles labelled: their features standardised,
    /// [`NETWORKS_PER_FOLD`](crate::combined::fit::NETWORKS_PER_FOLD) [`Network`](crate::combined::Network)s of the four cases per fold of the parameter sets ([`FOLDS`](crate::combined::fit::FOLDS),
    /// [`TRAINING`](crate::combined::fit::TRAINING)), trained without that fold; then per axle the threshold on the log-odds of being worn,
    /// placed on each crossing's held-out log-odds (the mean of the networks that did not see its set) like
    /// [`LimitDerivation::derive`]'s limits: where the fewest labelled axles are misjudged, a false fail
    /// counting `false_fail_weight` times ([`SweepSpec::false_fail_weight`](super::SweepSpec::false_fail_weight)), at the midpoint of the gap. A sweep of one parameter set is
    /// dealt into folds crossing by crossing instead. With crossings of one worn corner on both axles, the
    /// model also gets its [`SideModel`]s. Returns the model and the held-out scores' figures (scores in
    /// place of criterion values).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless intact crossings and a worn case of each axle were judged (or an
    /// axle has no threshold to place).
    pub fn fit_combined_with(
        &self,
        runner: &dyn FitRunner,
        false_fail_weight: usize,
    ) -> Result<(CombinedModel, [AxleLimit; 2])> {
        self.fit(runner, &TRAINING, false_fail_weight)
    }

    /// [`LimitDerivation::fit_combined_with`] with each network trained as `training`.
    fn fit(
        &self,
        runner: &dyn FitRunner,
        training: &Training,
        false_fail_weight: usize,
    ) -> Result<(CombinedModel, [AxleLimit; 2])> {
        let (mut model, limits) = fit::fit(&self.crossings, runner, training, false_fail_weight)?;
        model.sides = SideModel::fit(&self.sides[0]).zip(SideModel::fit(&self.sides[1])).map(|(f, r)| [f, r]);
        Ok((model, limits))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivation_memory_is_bounded_and_deterministic() {
        let mut a = LimitDerivation::default();
        let mut b = LimitDerivation::default();
        let n = MAX_LABELLED + 20_000;
        for i in 0..n {
            let item = Labelled { k: i as f64, degraded: i % 3 == 0 };
            a.keep(0, item);
            b.keep(0, item);
        }
        assert_eq!(a.kept()[0], MAX_LABELLED);
        assert_eq!(a.seen()[0], n);
        assert_eq!(a.labelled[0], b.labelled[0]);
        // Late items do get in: the sample is of the whole stream, not its beginning.
        assert!(a.labelled[0].iter().any(|l| l.k >= MAX_LABELLED as f64));
    }

    #[test]
    fn single_and_partial_cases_teach_the_combined_method_not_the_papers_limits() {
        let mut d = LimitDerivation::default();
        let axle = AxleResult { k: 100.0, ..AxleResult::default() };
        let floor = FloorEnergies::default();
        let single = super::super::DamperCase::single(0);
        d.add_judged(&single, single.states, [0, 0], &axle, &axle, &floor);
        let partial = super::super::DamperCase::partial(true, 0.4);
        d.add_judged(&partial, partial.states, [0, 1], &axle, &axle, &floor);
        assert_eq!(d.kept(), [0, 0], "no K labels from a case with a partly worn axle");
        assert_eq!(d.crossings.iter().map(|c| c.case).collect::<Vec<_>>(), [1, 1], "both taught as a worn front");
        let marginal = super::super::DamperCase::partial(false, 0.7);
        d.add_judged(&marginal, marginal.states, [0, 2], &axle, &axle, &floor);
        assert_eq!(d.crossings.len(), 2, "a rear at 70 % is neither worn nor intact");
        let rear = super::super::DamperCase::new("rear_oil_empty", [1.0, 1.0, 0.0, 0.0]);
        d.add_judged(&rear, rear.states, [0, 3], &axle, &axle, &floor);
        assert_eq!(d.kept(), [1, 1]);
        assert_eq!(d.crossings.last().map(|c| c.case), Some(2));
    }
}

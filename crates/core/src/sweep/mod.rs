//! The fleet sweep: the paper's second half. The most common parameter sets of a fleet, each at three
//! estimation levels, are simulated crossing the bump intact and with worn dampers; every crossing is judged
//! by the criterion, and the limit values are derived from the distributions of the criterion values.
//!
//! The sweep is a pure enumeration: [`SweepSpec`] defines the crossings, numbered `0..len()` in a fixed
//! order (set, angle, level, damper case, speed — so that consecutive crossings share the tabulated road),
//! and [`Worker::run`] simulates and judges crossing `i` alone. A crossing's result depends only on the
//! spec and its index, so any split of the indices over threads or machines (shards) gives the same rows;
//! the caller owns the parallelism and the output. Progress goes through the small [`Progress`] trait.
//!
//! Limit values: [`LimitDerivation`] collects the criterion values of the crossings whose damper case is
//! labelled (intact or oil-empty axles) and [`LimitDerivation::derive`] puts each axle's limit where the
//! fewest of them are misjudged — ties broken towards fewer intact axles failed — at the geometric midpoint
//! of the gap between the neighbouring values, and reports the separation margins.
//!
//! Shared by every front end: [`SweepOptions`] builds the spec from the command line's options,
//! [`shard_range`] and [`SweepSpec::blocks`] split it, [`csv`] formats the rows of `crossings.csv` and
//! [`limits`] the limit file.

pub mod csv;
mod derivation;
pub mod limits;
mod worker;

pub use crate::combined::fit::{FitRunner, InTurn, FALSE_FAIL_WEIGHT, FOLDS, NETWORKS_PER_FOLD, TRAINING};
pub use crate::threshold::AxleLimit;
pub use derivation::{LimitDerivation, MAX_LABELLED};
pub use worker::{NoProgress, Outcome, Progress, Row, Worker};

use alloc::string::String;
use alloc::vec::Vec;

use crate::criterion::CriterionConfig;
use crate::error::{Error, Result};
use crate::estimate::Level;
use crate::fleet::ParameterSet;
use crate::road::{Bump, BumpShape};
use crate::sensor::SensorModel;
use crate::sim::Scenario;

/// The most worker threads a front end starts for a sweep (far above any machine's cores that makes sense for
/// it, far below what would exhaust the system).
pub const MAX_THREADS: usize = 1024;

/// The paper's nominal crossing speed, km/h.
pub const NOMINAL_SPEED_KMH: f64 = 8.73;

/// The crossing angles of `vdamp sweep` by default, degrees: the stations' 80–90°.
pub const DEFAULT_ANGLES_DEG: [f64; 3] = [80.0, 85.0, 90.0];

/// The crossing speeds of the default sweep, km/h: the nominal one and three spread over the rest of the
/// judged 5–15 km/h.
pub const DEFAULT_SPEEDS_KMH: [f64; 4] = [6.0, NOMINAL_SPEED_KMH, 11.0, 14.0];

/// The seed of the default sweep's boxes (crossing `i` is recorded by
/// [`SensorModel::envelope`]`(DEFAULT_NOISE_SEED + i)`, see [`Boxes::Envelope`]).
pub const DEFAULT_NOISE_SEED: u64 = 1;

/// The measuring boxes a sweep's crossings are recorded with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Boxes {
    /// One box for every crossing (the paper's sweep: the ideal one); if it has noise, crossing `i` draws it
    /// from the seed `seed + i`.
    One(SensorModel),
    /// Each crossing its own box from the operating envelope, [`SensorModel::envelope`]`(seed + i)`: its own
    /// misalignment, gyro bias, noise levels and engine vibration, as every station's box and mounting
    /// differ. With one box drawn for the whole sweep (seed 1's), the default sweep's intact crossings
    /// spanned only −9.35 to −7.88 in ln energy of the floor's 16–30 Hz band late after the rear crossing
    /// (1st to 99th percentile), where the development set's intact cars (`vdamp simulate --random 800 --seed
    /// 77`) span −10.35 to −6.2; the combined method, never shown another box, took the unseen ones for wear:
    /// seed 3's sweep failed 13 intact axles of the development set and the 3000 (`--random 3000 --seed
    /// 555`). With a box per crossing, the sweeps of seeds 1–3 fail none there at the false-fail weight then
    /// shipped, 150 (see [`FALSE_FAIL_WEIGHT`]: it is now lower).
    Envelope {
        /// The seed of crossing 0's box.
        seed: u64,
    },
}

impl Boxes {
    /// The box that records crossing `index`.
    pub fn of(&self, index: usize) -> SensorModel {
        match *self {
            Self::One(box_) => SensorModel { seed: box_.seed.wrapping_add(index as u64), ..box_ },
            Self::Envelope { seed } => SensorModel::envelope(seed.wrapping_add(index as u64)),
        }
    }

    /// Whether every crossing is recorded by the ideal box.
    pub fn is_ideal(&self) -> bool {
        *self == Self::One(SensorModel::ideal())
    }
}

/// Draws of the stations' conditions per set, angle and level in the default sweep. The combined method's
/// thresholds sit in the tails of its scores, which one draw places by chance. On the goal's cost (10 ×
/// false fails + false passes) over 3000 crossings of `vdamp simulate --random 3000 --seed 555 --mix axle_pairs`, single-draw
/// sweeps of seeds 1–3 cost 355–869 in a scikit-learn prototype of the fit, three-draw ones 288–549 (this
/// fit, seeds 1–3; 309–567 in the prototype over seeds 1–4); on the development set (`--random 800 --seed
/// 77`) 51–161 and 39–94 (all before the climb values). With them (band up to 8 Hz), five draws instead of
/// three cost 48 and 83 against 45 and 53 on the development set, 224 and 366 against 235 and 325 on the
/// 3000 (seeds 1, 2).
pub const DEFAULT_DRAWS: usize = 3;

/// Default number of parameter sets.
pub const DEFAULT_SETS: usize = 200;

/// Longest crossing a sweep simulates, samples (20 s at 100 Hz: 5 km/h over a 3.1 m wheelbase with approach
/// and run-out fits).
pub const MAX_SAMPLES: usize = 2000;

/// One of the three estimation levels of a parameter set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum LevelKind {
    /// Lowest stiffness, damping and mass properties.
    Minimum,
    /// The central estimate.
    Average,
    /// Highest stiffness, damping and mass properties.
    Maximum,
}

impl LevelKind {
    /// All three, in order.
    pub const ALL: [LevelKind; 3] = [LevelKind::Minimum, LevelKind::Average, LevelKind::Maximum];

    /// The name used in CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            LevelKind::Minimum => "minimum",
            LevelKind::Average => "average",
            LevelKind::Maximum => "maximum",
        }
    }

    /// The estimation level.
    pub fn level(self) -> Level {
        match self {
            LevelKind::Minimum => Level::MINIMUM,
            LevelKind::Average => Level::AVERAGE,
            LevelKind::Maximum => Level::MAXIMUM,
        }
    }
}

/// What an axle's dampers are, for the limit derivation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum AxleTruth {
    /// Both dampers intact: the axle must pass.
    Intact,
    /// Both dampers oil-empty: the axle must fail.
    Degraded,
    /// Anything else (partial oil loss, one damper worn): reported, not used to derive limits.
    Unlabelled,
}

/// The damper states of one case of the sweep.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DamperCase {
    /// Name in CSV and JSON.
    pub name: String,
    /// Damper state per corner `[FL, FR, RL, RR]` (1 intact, 0 oil-empty).
    pub states: [f64; 4],
}

impl DamperCase {
    /// A case; its name says what it is.
    pub fn new(name: &str, states: [f64; 4]) -> Self {
        Self { name: name.into(), states }
    }

    /// The paper's three cases: intact, both front absorbers oil-empty, both rear absorbers oil-empty.
    pub fn paper() -> Vec<DamperCase> {
        alloc::vec![
            DamperCase::new("intact", [1.0; 4]),
            DamperCase::new("front_oil_empty", [0.0, 0.0, 1.0, 1.0]),
            DamperCase::new("rear_oil_empty", [1.0, 1.0, 0.0, 0.0]),
        ]
    }

    /// Partial oil loss on one axle: `remaining` of the damping left on both of its corners.
    pub fn partial(front: bool, remaining: f64) -> DamperCase {
        let pct = crate::math::round(remaining * 100.0) as i64;
        if front {
            DamperCase { name: alloc::format!("front_{pct}pct"), states: [remaining, remaining, 1.0, 1.0] }
        } else {
            DamperCase { name: alloc::format!("rear_{pct}pct"), states: [1.0, 1.0, remaining, remaining] }
        }
    }

    /// Partial oil loss on all four corners: `remaining` of the damping left.
    pub fn partial_all(remaining: f64) -> DamperCase {
        let pct = crate::math::round(remaining * 100.0) as i64;
        DamperCase { name: alloc::format!("all_{pct}pct"), states: [remaining; 4] }
    }

    /// One oil-empty absorber at `corner` (0 FL, 1 FR, 2 RL, 3 RR).
    pub fn single(corner: usize) -> DamperCase {
        let mut states = [1.0; 4];
        states[corner.min(3)] = 0.0;
        let name = ["fl_oil_empty", "fr_oil_empty", "rl_oil_empty", "rr_oil_empty"][corner.min(3)];
        DamperCase::new(name, states)
    }

    /// Whether the front and the rear axle are worn for the combined method: a corner at most
    /// [`crate::validation::WORN_SHARE`] of its damping (one oil-empty absorber, partial loss to half or
    /// less), intact when both corners are intact; `None` for an axle between.
    pub fn wear(&self) -> [Option<bool>; 2] {
        crate::validation::axle_truths(self.states).map(|t| match t {
            crate::validation::AxleTruth::Intact => Some(false),
            crate::validation::AxleTruth::Worn => Some(true),
            crate::validation::AxleTruth::Marginal => None,
        })
    }

    /// Per axle `[front, rear]`, which corner alone is worn: `Some(true)` for the left one (at most
    /// [`crate::validation::WORN_SHARE`] of its damping, its partner at least
    /// [`crate::validation::INTACT_SHARE`]), `Some(false)` for the right one, `None` otherwise.
    pub fn worn_side(&self) -> [Option<bool>; 2] {
        use crate::validation::{INTACT_SHARE, WORN_SHARE};
        let side = |left: f64, right: f64| {
            if left <= WORN_SHARE && right >= INTACT_SHARE {
                Some(true)
            } else if right <= WORN_SHARE && left >= INTACT_SHARE {
                Some(false)
            } else {
                None
            }
        };
        [side(self.states[0], self.states[1]), side(self.states[2], self.states[3])]
    }

    /// The truth of the front and the rear axle.
    pub fn truth(&self) -> [AxleTruth; 2] {
        let axle = |a: f64, b: f64| {
            if a == 1.0 && b == 1.0 {
                AxleTruth::Intact
            } else if a == 0.0 && b == 0.0 {
                AxleTruth::Degraded
            } else {
                AxleTruth::Unlabelled
            }
        };
        [axle(self.states[0], self.states[1]), axle(self.states[2], self.states[3])]
    }
}

/// The crossings of a sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// Parameter sets, most common first.
    pub sets: Vec<ParameterSet>,
    /// Estimation levels.
    pub levels: Vec<LevelKind>,
    /// Damper cases.
    pub cases: Vec<DamperCase>,
    /// Crossing speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Crossing angles, degrees.
    pub angles_deg: Vec<f64>,
    /// Factors on the suspension friction of all four corners (1 = the estimate, or the friction drawn under
    /// [`SweepSpec::envelope_seed`]).
    pub friction_factors: Vec<f64>,
    /// The bump.
    pub bump: Bump,
    /// The boxes the crossings are recorded with; by default the ideal one for all.
    pub boxes: Boxes,
    /// Stations' conditions from the operating envelope: with a seed, each group of crossings of one set,
    /// angle and level (its cases, friction factors and speeds) gets its own variation of the vehicle
    /// ([`crate::envelope::vary_within_envelope`]: friction, spring and damper shapes, the box's
    /// position, ...; and its level untied as [`crate::validation::random_case`] draws its vehicles: the
    /// body frequency within the level's third of the estimation's range, the damping ratio anywhere in
    /// its range, the rear axle at 0.95–1.2 times the front's frequency and 0.85–1.15 times its damping
    /// ratio, tire stiffness and mass properties anywhere in theirs) and its own bump
    /// ([`crate::envelope::envelope_bump`], instead of
    /// [`SweepSpec::bump`]), and each crossing's intact absorbers 85–100 % of the estimate; the draws come
    /// from the seed and the group (or crossing) index alone. `None`: the estimate as it is, on `bump`.
    pub envelope_seed: Option<u64>,
    /// Draws of the stations' conditions per set, angle and level: each draw is a group of its own (its own
    /// variation of the vehicle and bump under [`SweepSpec::envelope_seed`], its own sensor seeds and
    /// absorber scatter). At least 1.
    pub draws: usize,
    /// How many false passes one false fail weighs when the combined method's thresholds are placed
    /// ([`FALSE_FAIL_WEIGHT`] by default; at least 1).
    pub false_fail_weight: usize,
    /// The criterion's settings.
    pub criterion: CriterionConfig,
}

/// One crossing of a sweep, decoded from its index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Job {
    /// Index in the sweep.
    pub index: usize,
    /// Index of the parameter set (its rank − 1).
    pub set: usize,
    /// Index into [`SweepSpec::angles_deg`].
    pub angle: usize,
    /// Index into [`SweepSpec::levels`].
    pub level: usize,
    /// Which of the [`SweepSpec::draws`] of its set, angle and level.
    pub draw: usize,
    /// Index into [`SweepSpec::cases`].
    pub case: usize,
    /// Index into [`SweepSpec::speeds_kmh`].
    pub speed: usize,
    /// Index into [`SweepSpec::friction_factors`].
    pub friction: usize,
}

impl SweepSpec {
    /// The paper's sweep of `sets` (normally the top [`DEFAULT_SETS`]): three levels × the three
    /// [`DamperCase::paper`] cases at [`NOMINAL_SPEED_KMH`], square on, standard bump, ideal box.
    pub fn paper(sets: Vec<ParameterSet>) -> Self {
        Self {
            sets,
            levels: LevelKind::ALL.to_vec(),
            cases: DamperCase::paper(),
            speeds_kmh: alloc::vec![NOMINAL_SPEED_KMH],
            angles_deg: alloc::vec![90.0],
            friction_factors: alloc::vec![1.0],
            bump: Bump::default(),
            boxes: Boxes::One(SensorModel::ideal()),
            envelope_seed: None,
            draws: 1,
            false_fail_weight: FALSE_FAIL_WEIGHT,
            criterion: CriterionConfig::default(),
        }
    }

    /// The group of crossing `job` that shares one variation of the vehicle and one bump under
    /// [`SweepSpec::envelope_seed`]: its set, angle, draw and level (with one draw, the set, angle and level).
    pub fn group(&self, job: &Job) -> usize {
        ((job.set * self.angles_deg.len() + job.angle) * self.draws + job.draw) * self.levels.len() + job.level
    }

    /// Checks that the spec describes at least one valid crossing.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming an empty dimension or a bad speed, angle, bump or sensor.
    pub fn validate(&self) -> Result<()> {
        let dims = [
            ("sets", self.sets.len()),
            ("levels", self.levels.len()),
            ("cases", self.cases.len()),
            ("speeds_kmh", self.speeds_kmh.len()),
            ("angles_deg", self.angles_deg.len()),
            ("friction_factors", self.friction_factors.len()),
            ("draws", self.draws),
            ("false_fail_weight", self.false_fail_weight),
        ];
        for (name, n) in dims {
            if n == 0 {
                return Err(Error::InvalidParameter { name: name.into(), value: 0.0, reason: "must not be empty" });
            }
        }
        for case in &self.cases {
            for s in case.states {
                crate::error::in_range("damper_state", s, 0.0, 1.0, "must be between 0 (oil-empty) and 1")?;
            }
        }
        for &f in &self.friction_factors {
            crate::error::in_range("friction_factor", f, 0.0, 10.0, "must be between 0 and 10")?;
        }
        for &speed in &self.speeds_kmh {
            for &angle in &self.angles_deg {
                Scenario { speed_kmh: speed, angle_deg: angle, bump: self.bump.clone(), ..Scenario::default() }
                    .validate()?;
            }
        }
        // Crossings differ only in their boxes' seeds under one box; envelope boxes are valid by construction.
        self.boxes.of(0).validate()
    }

    /// Number of crossings.
    pub fn len(&self) -> usize {
        self.sets.len()
            * self.angles_deg.len()
            * self.levels.len()
            * self.cases.len()
            * self.friction_factors.len()
            * self.speeds_kmh.len()
            * self.draws
    }

    /// Whether the sweep has no crossing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Decodes crossing `index` (`< len()`): the speed varies fastest, then the friction factor, the case,
    /// the level, the draw and the angle; the parameter set slowest.
    pub fn job(&self, index: usize) -> Job {
        let mut rest = index;
        let mut take = |n: usize| {
            let i = rest % n;
            rest /= n;
            i
        };
        let speed = take(self.speeds_kmh.len());
        let friction = take(self.friction_factors.len());
        let case = take(self.cases.len());
        let level = take(self.levels.len());
        let draw = take(self.draws);
        let angle = take(self.angles_deg.len());
        let set = rest;
        Job { index, set, angle, level, draw, case, speed, friction }
    }

    /// The car a job crosses with: its set, angle, level, draw, case and friction, all but its speed (an
    /// index; the jobs of one car differ in [`Job::speed`] alone). Crossings of one car pair up for the
    /// same-car damping estimate ([`crate::combined::CombinedModel::same_car_damping`]).
    pub fn car_of(&self, job: &Job) -> usize {
        job.index / self.speeds_kmh.len().max(1)
    }

    /// The scenario of a job, on [`SweepSpec::bump`] (under [`SweepSpec::envelope_seed`] the bump of
    /// [`SweepSpec::vehicle_and_bump`] replaces it), with the intact absorbers' scatter of the envelope.
    pub fn scenario(&self, job: &Job) -> Scenario {
        let mut damper_state = self.cases[job.case].states;
        if let Some(seed) = self.envelope_seed {
            // The crossing's own draw; the groups draw from case_seed(seed, group), this from the complement
            // of the seed, so that the two never share a stream.
            let mut r = crate::rng::Rng::new(crate::envelope::case_seed(!seed, job.index as u64));
            for state in &mut damper_state {
                *state *= r.range(0.85, 1.0);
            }
        }
        Scenario {
            speed_kmh: self.speeds_kmh[job.speed],
            angle_deg: self.angles_deg[job.angle],
            bump: self.bump.clone(),
            damper_state,
            ..Scenario::default()
        }
    }

    /// The vehicle and bump of a job: its set's estimate at its level with its friction factor, on
    /// [`SweepSpec::bump`]; under [`SweepSpec::envelope_seed`] varied and on a bump drawn for its
    /// [`SweepSpec::group`].
    pub fn vehicle_and_bump(&self, job: &Job) -> (crate::vehicle::Vehicle, Bump) {
        let set = &self.sets[job.set];
        let level = self.levels[job.level].level();
        let (mut vehicle, bump) = if let Some(seed) = self.envelope_seed {
            let group_seed = crate::envelope::case_seed(seed, self.group(job) as u64);
            // The estimate ties a level's damping, tires and mass properties to its stiffness and gives
            // both axles one frequency and damping ratio; cars do not (drawn from a stream of its own, so
            // that the other draws stay those of the envelope).
            let mut a = crate::rng::Rng::fork(group_seed, 0xDA4D);
            let (lo, hi) = (Level::MINIMUM, Level::MAXIMUM);
            let z_front = a.range(lo.damping_ratio, hi.damping_ratio);
            let third = (hi.body_frequency_hz - lo.body_frequency_hz) / 3.0;
            let k = match self.levels[job.level] {
                LevelKind::Minimum => 0.0,
                LevelKind::Average => 1.0,
                LevelKind::Maximum => 2.0,
            };
            let f_front = lo.body_frequency_hz + third * (k + a.uniform());
            let f_rear = (f_front * a.range(0.95, 1.20)).clamp(lo.body_frequency_hz, hi.body_frequency_hz);
            let z_rear = (z_front * a.range(0.85, 1.15)).clamp(lo.damping_ratio, hi.damping_ratio);
            let level = Level {
                tire_stiffness_factor: a.range(lo.tire_stiffness_factor, hi.tire_stiffness_factor),
                mass_property_scatter: a.range(lo.mass_property_scatter, hi.mass_property_scatter),
                ..level
            };
            let mut vehicle = set.vehicle(&Level { body_frequency_hz: f_front, damping_ratio: z_front, ..level });
            vehicle.rear = set.vehicle(&Level { body_frequency_hz: f_rear, damping_ratio: z_rear, ..level }).rear;
            let mut r = crate::rng::Rng::new(group_seed);
            crate::envelope::vary_within_envelope(&mut vehicle, &mut r);
            (vehicle, crate::envelope::envelope_bump(&mut r).0)
        } else {
            (set.vehicle(&level), self.bump.clone())
        };
        let factor = self.friction_factors[job.friction];
        vehicle.front.friction_n *= factor;
        vehicle.rear.friction_n *= factor;
        (vehicle, bump)
    }
}

/// The options of `vdamp sweep` that define its crossings, besides the parameter sets.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    /// Estimation levels.
    pub levels: Vec<LevelKind>,
    /// Crossing speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Crossing angles, degrees.
    pub angles_deg: Vec<f64>,
    /// Factors on the suspension friction (see [`SweepSpec::friction_factors`]).
    pub friction_factors: Vec<f64>,
    /// Partial oil loss cases: the damping left, each on the front and on the rear axle.
    pub partial: Vec<f64>,
    /// Add the four cases of one oil-empty absorber.
    pub single: bool,
    /// Add the case of all four absorbers oil-empty.
    pub both: bool,
    /// The bump.
    pub bump: Bump,
    /// Each crossing recorded by its own real box from the envelope, drawn from this seed ([`Boxes::Envelope`]);
    /// `None`: the ideal box.
    pub noise_seed: Option<u64>,
    /// Stations' conditions drawn from the envelope with this seed ([`SweepSpec::envelope_seed`]); `None`:
    /// the estimate on [`SweepOptions::bump`].
    pub envelope_seed: Option<u64>,
    /// Draws of the stations' conditions per set, angle and level ([`SweepSpec::draws`]); `None`:
    /// [`DEFAULT_DRAWS`] under the stations' conditions, 1 under nominal ones (each draw would be the same
    /// crossings but for the box's noise).
    pub draws: Option<usize>,
    /// How many false passes one false fail weighs when the combined method's thresholds are placed.
    pub false_fail_weight: usize,
}

impl Default for SweepOptions {
    /// The default of `vdamp sweep`: the paper's sweep extended to what stations see and the combined method
    /// needs to learn: [`DEFAULT_ANGLES_DEG`], [`DEFAULT_SPEEDS_KMH`], the case of both axles oil-empty and
    /// real boxes (each crossing's own, seeded from [`DEFAULT_NOISE_SEED`]).
    fn default() -> Self {
        Self {
            levels: LevelKind::ALL.to_vec(),
            speeds_kmh: DEFAULT_SPEEDS_KMH.to_vec(),
            angles_deg: DEFAULT_ANGLES_DEG.to_vec(),
            friction_factors: alloc::vec![1.0],
            partial: Vec::new(),
            single: false,
            both: true,
            bump: Bump::default(),
            noise_seed: Some(DEFAULT_NOISE_SEED),
            envelope_seed: Some(DEFAULT_NOISE_SEED),
            draws: None,
            false_fail_weight: FALSE_FAIL_WEIGHT,
        }
    }
}

impl SweepOptions {
    /// A bump from the command line's description: `shape` `circular`, `trapezoid` or `cosine`, sizes in mm.
    pub fn bump_from(shape: &str, height_mm: f64, length_mm: f64, ramp_mm: f64) -> Option<Bump> {
        let shape = match shape {
            "circular" => BumpShape::CircularSegment,
            "trapezoid" => BumpShape::Trapezoid { ramp_m: ramp_mm / 1e3 },
            "cosine" => BumpShape::Cosine,
            _ => return None,
        };
        Some(Bump { shape, height_m: height_mm / 1e3, length_m: length_mm / 1e3 })
    }

    /// The damper cases: [`DamperCase::paper`], then per `partial` fraction front and rear, then per
    /// fraction all four corners, then `both_oil_empty`, then the four single ones.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] named `partial` for a fraction outside `[0, 1]`.
    pub fn cases(&self) -> Result<Vec<DamperCase>> {
        let mut cases = DamperCase::paper();
        for &f in &self.partial {
            if !(0.0..=1.0).contains(&f) {
                return Err(Error::InvalidParameter {
                    name: "partial".into(),
                    value: f,
                    reason: "the damping left must be between 0 and 1",
                });
            }
            cases.push(DamperCase::partial(true, f));
            cases.push(DamperCase::partial(false, f));
        }
        for &f in &self.partial {
            cases.push(DamperCase::partial_all(f));
        }
        if self.both {
            cases.push(DamperCase::new("both_oil_empty", [0.0; 4]));
        }
        if self.single {
            cases.extend((0..4).map(DamperCase::single));
        }
        Ok(cases)
    }

    /// The sweep of `sets` (most common first) with these options, validated.
    ///
    /// # Errors
    /// As [`SweepOptions::cases`] and [`SweepSpec::validate`].
    pub fn spec(&self, sets: Vec<ParameterSet>) -> Result<SweepSpec> {
        let mut spec = SweepSpec::paper(sets);
        spec.levels.clone_from(&self.levels);
        spec.cases = self.cases()?;
        spec.speeds_kmh.clone_from(&self.speeds_kmh);
        spec.angles_deg.clone_from(&self.angles_deg);
        spec.friction_factors.clone_from(&self.friction_factors);
        spec.bump = self.bump.clone();
        if let Some(seed) = self.noise_seed {
            spec.boxes = Boxes::Envelope { seed };
        }
        spec.envelope_seed = self.envelope_seed;
        spec.draws = self.draws.unwrap_or(if self.envelope_seed.is_some() { DEFAULT_DRAWS } else { 1 });
        spec.false_fail_weight = self.false_fail_weight;
        if spec.envelope_seed.is_some() && self.bump != Bump::default() {
            return Err(Error::InvalidParameter {
                name: "bump".into(),
                value: self.bump.height_m * 1e3,
                reason: "a bump of one's own needs nominal conditions: the stations' conditions draw the bumps",
            });
        }
        spec.validate()?;
        Ok(spec)
    }
}

/// The crossings of shard `i` of `n` (0-based) of a sweep of `len` crossings: a contiguous part; the shards
/// in order cover `0..len`.
///
/// # Errors
/// [`Error::InvalidParameter`] named `shard` unless `0 <= i < n`.
pub fn shard_range(len: usize, (i, n): (usize, usize)) -> Result<core::ops::Range<usize>> {
    if n == 0 || i >= n {
        return Err(Error::InvalidParameter { name: "shard".into(), value: i as f64, reason: "needs 0 <= I < N" });
    }
    Ok((len * i / n)..(len * (i + 1) / n))
}

impl SweepSpec {
    /// `range` split into blocks of consecutive crossings: the units of work a parallel sweep hands to its
    /// threads, generated as they are taken. A block holds at most [`MAX_BLOCK`] crossings, whatever the
    /// number of levels, cases, draws and speeds, so that a bounded group of blocks is a bounded number of
    /// rows in flight (the memory of a sweep of any size stays flat). A worker keeps its vehicle while
    /// consecutive crossings share it, so cutting there costs nothing.
    pub fn blocks(&self, range: core::ops::Range<usize>) -> impl Iterator<Item = core::ops::Range<usize>> {
        let per_set_and_angle = (self.len() / self.sets.len().max(1) / self.angles_deg.len().max(1)).max(1);
        split_blocks(per_set_and_angle.min(MAX_BLOCK), range)
    }
}

/// Largest block of [`SweepSpec::blocks`].
pub const MAX_BLOCK: usize = 64;

/// `range` cut at the multiples of `block`.
fn split_blocks(block: usize, range: core::ops::Range<usize>) -> impl Iterator<Item = core::ops::Range<usize>> {
    let mut start = range.start;
    core::iter::from_fn(move || {
        if start >= range.end {
            return None;
        }
        let end = ((start / block + 1) * block).min(range.end);
        let blocks = start..end;
        start = end;
        Some(blocks)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_enumerate_every_combination_once() {
        let mut spec = SweepSpec::paper(Vec::new());
        spec.speeds_kmh = alloc::vec![7.0, 8.0];
        spec.angles_deg = alloc::vec![85.0, 90.0];
        spec.draws = 2;
        let per_set = spec.angles_deg.len() * spec.draws * spec.levels.len() * spec.cases.len() * spec.speeds_kmh.len();
        let mut seen = alloc::collections::BTreeSet::new();
        let mut groups = alloc::collections::BTreeSet::new();
        for i in 0..3 * per_set {
            let j = spec.job(i);
            assert!(j.set < 3 && j.angle < 2 && j.draw < 2 && j.level < 3 && j.case < 3 && j.speed < 2);
            assert!(seen.insert((j.set, j.angle, j.draw, j.level, j.case, j.speed)));
            groups.insert((spec.group(&j), (j.set, j.angle, j.draw, j.level)));
        }
        assert_eq!(spec.job(per_set).set, 1);
        // One group per set, angle, draw and level, numbered 0, 1, 2, ... in index order.
        assert_eq!(groups.len(), 3 * 2 * 2 * 3);
        assert!(groups.iter().enumerate().all(|(g, (group, _))| g == *group));
    }

    #[test]
    fn case_truths() {
        let t: Vec<_> = DamperCase::paper().iter().map(DamperCase::truth).collect();
        assert_eq!(
            t,
            [
                [AxleTruth::Intact, AxleTruth::Intact],
                [AxleTruth::Degraded, AxleTruth::Intact],
                [AxleTruth::Intact, AxleTruth::Degraded]
            ]
        );
        assert_eq!(DamperCase::partial(true, 0.5).truth(), [AxleTruth::Unlabelled, AxleTruth::Intact]);
        assert_eq!(DamperCase::single(3).truth(), [AxleTruth::Intact, AxleTruth::Unlabelled]);
    }

    #[test]
    fn shards_and_blocks_cover_the_sweep_in_order() {
        let len = 7 * 9 * 2;
        let mut next = 0;
        for i in 0..3 {
            let r = shard_range(len, (i, 3)).expect("valid shard");
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, len);
        assert!(shard_range(len, (3, 3)).is_err() && shard_range(len, (0, 0)).is_err());
        let blocks: Vec<_> = split_blocks(13, 5..40).collect();
        assert_eq!(blocks.first(), Some(&(5..13)));
        assert_eq!(blocks[1], 13..26);
        assert_eq!(blocks.last(), Some(&(39..40)));
        assert!(blocks.windows(2).all(|w| w[0].end == w[1].start));
    }

    #[test]
    fn options_build_the_cases_in_order() {
        let options = SweepOptions { partial: alloc::vec![0.5], single: true, both: true, ..SweepOptions::default() };
        let names: Vec<String> = options.cases().expect("valid").into_iter().map(|c| c.name).collect();
        assert_eq!(names[3..7], ["front_50pct", "rear_50pct", "all_50pct", "both_oil_empty"]);
        assert_eq!(names.len(), 11);
        // The combined method's truth: a corner at half its damping or less makes its axle worn.
        let wear: Vec<[Option<bool>; 2]> = options.cases().expect("valid").iter().map(DamperCase::wear).collect();
        assert_eq!(wear[0], [Some(false), Some(false)]);
        assert_eq!(wear[3], [Some(true), Some(false)], "front at 50 %");
        assert_eq!(wear[5], [Some(true), Some(true)], "all four at 50 %");
        assert_eq!(wear[7], [Some(true), Some(false)], "FL oil-empty");
        assert_eq!(wear[10], [Some(false), Some(true)], "RR oil-empty");
        assert_eq!(DamperCase::partial(false, 0.7).wear(), [Some(false), None], "70 % is neither");
        let bad = SweepOptions { partial: alloc::vec![1.5], ..SweepOptions::default() };
        assert!(matches!(bad.cases(), Err(Error::InvalidParameter { name, .. }) if name == "partial"));
        assert!(SweepOptions::bump_from("cosine", 50.0, 500.0, 150.0).is_some());
        assert!(SweepOptions::bump_from("square", 50.0, 500.0, 150.0).is_none());
    }
}

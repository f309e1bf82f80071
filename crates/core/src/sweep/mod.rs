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
pub mod limits;

use alloc::string::String;
use alloc::vec::Vec;

use crate::criterion::{
    features, AxleResult, CombinedModel, CriterionConfig, Evaluation, Evaluator, Limits, Refusal, FEATURES,
    FLOOR_BANDS_HZ, FLOOR_WINDOWS,
};
use crate::error::{Error, Result};
use crate::estimate::Level;
use crate::fleet::ParameterSet;
use crate::network::{Network, Training};
use crate::road::{Bump, BumpShape};
use crate::sample::Sample;
use crate::sensor::SensorModel;
use crate::sim::{RoadCache, Scenario, Simulation};

/// The paper's nominal crossing speed, km/h.
pub const NOMINAL_SPEED_KMH: f64 = 8.73;

/// The crossing angles of `vdamp sweep` by default, degrees: the stations' 80–90°.
pub const DEFAULT_ANGLES_DEG: [f64; 3] = [80.0, 85.0, 90.0];

/// The crossing speeds of the default sweep, km/h: the nominal one and two towards the ends of the
/// stations' 5–12 km/h.
pub const DEFAULT_SPEEDS_KMH: [f64; 3] = [6.0, NOMINAL_SPEED_KMH, 11.0];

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
/// false fails + false passes) over 3000 crossings of `vdamp simulate --random 3000 --seed 555`, single-draw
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

    /// One oil-empty absorber at `corner` (0 FL, 1 FR, 2 RL, 3 RR).
    pub fn single(corner: usize) -> DamperCase {
        let mut states = [1.0; 4];
        states[corner.min(3)] = 0.0;
        let name = ["fl_oil_empty", "fr_oil_empty", "rl_oil_empty", "rr_oil_empty"][corner.min(3)];
        DamperCase::new(name, states)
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
    /// ([`crate::validation::vary_within_envelope`]: friction, spring and damper shapes, the box's
    /// position, ...; and its level untied as [`crate::validation::random_case`] draws its vehicles: the
    /// body frequency within the level's third of the estimation's range, the damping ratio anywhere in
    /// its range, the rear axle at 0.95–1.2 times the front's frequency and 0.85–1.15 times its damping
    /// ratio, tire stiffness and mass properties anywhere in theirs) and its own bump
    /// ([`crate::validation::envelope_bump`], instead of
    /// [`SweepSpec::bump`]), and each crossing's intact absorbers 85–100 % of the estimate; the draws come
    /// from the seed and the group (or crossing) index alone. `None`: the estimate as it is, on `bump`.
    pub envelope_seed: Option<u64>,
    /// Draws of the stations' conditions per set, angle and level: each draw is a group of its own (its own
    /// variation of the vehicle and bump under [`SweepSpec::envelope_seed`], its own sensor seeds and
    /// absorber scatter). At least 1.
    pub draws: usize,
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

    /// The scenario of a job, on [`SweepSpec::bump`] (under [`SweepSpec::envelope_seed`] the bump of
    /// [`SweepSpec::vehicle_and_bump`] replaces it), with the intact absorbers' scatter of the envelope.
    pub fn scenario(&self, job: &Job) -> Scenario {
        let mut damper_state = self.cases[job.case].states;
        if let Some(seed) = self.envelope_seed {
            // The crossing's own draw; the groups draw from case_seed(seed, group), this from the complement
            // of the seed, so that the two never share a stream.
            let mut r = crate::rng::Rng::new(crate::validation::case_seed(!seed, job.index as u64));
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
            let group_seed = crate::validation::case_seed(seed, self.group(job) as u64);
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
            crate::validation::vary_within_envelope(&mut vehicle, &mut r);
            (vehicle, crate::validation::envelope_bump(&mut r).0)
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

    /// The damper cases: [`DamperCase::paper`], then per `partial` fraction front and rear, then
    /// `both_oil_empty`, then the four single ones.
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

/// The outcome of one crossing.
// Rows are short-lived values handed straight to a sink; boxing the evaluation would allocate per crossing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Judged.
    Judged(Evaluation),
    /// Refused by the criterion.
    Refused(Refusal),
}

/// One crossing's row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The crossing.
    pub job: Job,
    /// Vehicle mass, kg.
    pub mass_kg: f64,
    /// Wheelbase, m.
    pub wheelbase_m: f64,
    /// The criterion's outcome.
    pub outcome: Outcome,
}

/// Where a sweep reports its progress (e.g. a progress bar); shared by all threads of a sweep.
pub trait Progress: Sync {
    /// `crossings` more crossings are done.
    fn advance(&self, crossings: usize);
}

/// No progress reporting.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn advance(&self, _: usize) {}
}

/// Simulates and judges crossings of a sweep; one per thread. Set-up allocates, a crossing does not
/// (beyond the vehicle's name and the model's set-up).
#[derive(Clone, Debug)]
pub struct Worker {
    evaluator: Evaluator,
    samples: Vec<Sample>,
    roads: RoadCache,
    /// The vehicle and bump of the last job with its group and friction factor, reused while they stay the
    /// same.
    vehicle: Option<((usize, usize), crate::vehicle::Vehicle, Bump)>,
}

impl Worker {
    /// A worker for `spec`'s criterion settings.
    pub fn new(spec: &SweepSpec) -> Self {
        Self {
            // The limits do not matter here: a sweep reports criterion values, its limits come after.
            evaluator: Evaluator::new(
                spec.criterion,
                Limits { front: f64::INFINITY, rear: f64::INFINITY },
                MAX_SAMPLES,
            ),
            samples: alloc::vec![Sample::default(); MAX_SAMPLES],
            roads: RoadCache::default(),
            vehicle: None,
        }
    }

    /// Simulates and judges crossing `index` of `spec`.
    ///
    /// # Errors
    /// [`Error`] when the crossing cannot be simulated (a parameter set whose vehicle cannot stand, a
    /// crossing longer than [`MAX_SAMPLES`]).
    pub fn run(&mut self, spec: &SweepSpec, index: usize) -> Result<Row> {
        let job = spec.job(index);
        let key = (spec.group(&job), job.friction);
        if self.vehicle.as_ref().is_none_or(|(k, _, _)| *k != key) {
            let (vehicle, bump) = spec.vehicle_and_bump(&job);
            self.vehicle = Some((key, vehicle, bump));
        }
        let Some((_, vehicle, bump)) = &self.vehicle else { unreachable!("set just above") };
        let mut scenario = spec.scenario(&job);
        scenario.bump.clone_from(bump);
        // Simulate only as long as the criterion looks: to the end of the rear oscillation range at the
        // nominal speed, plus a second for a slower detected speed (8 s logs would cost a third more).
        let cfg = &spec.criterion;
        scenario.duration_s = scenario.approach_s
            + (vehicle.wheelbase_m + cfg.excitation_distance_m) / scenario.speed_mps()
            + cfg.rear_oscillation_s
            + 1.0;
        let sensor = spec.boxes.of(index);
        let sim = Simulation::with_road_cache(vehicle, &scenario, &sensor, &mut self.roads)?;
        let n = sim.len();
        if n > self.samples.len() {
            return Err(Error::BufferTooSmall { needed: n, got: self.samples.len() });
        }
        sim.run(&mut self.samples[..n])?;
        let outcome = match self.evaluator.evaluate(&self.samples[..n], vehicle.wheelbase_m) {
            Ok(e) => Outcome::Judged(e),
            Err(r) => Outcome::Refused(r),
        };
        Ok(Row { job, mass_kg: vehicle.mass_kg, wheelbase_m: vehicle.wheelbase_m, outcome })
    }

    /// Runs crossings `range` in order and returns their rows (or the errors that kept them from being
    /// simulated) with their indices: one block of a parallel sweep.
    pub fn rows(
        &mut self,
        spec: &SweepSpec,
        range: core::ops::Range<usize>,
        progress: &dyn Progress,
    ) -> Vec<(usize, Result<Row>)> {
        let mut rows = Vec::with_capacity(range.len());
        self.run_range(spec, range, progress, |i, row| rows.push((i, row)));
        rows
    }

    /// Runs crossings `range` in order, handing each one's row (or the error that kept it from being
    /// simulated) to `sink` and reporting progress per crossing.
    pub fn run_range(
        &mut self,
        spec: &SweepSpec,
        range: core::ops::Range<usize>,
        progress: &dyn Progress,
        mut sink: impl FnMut(usize, Result<Row>),
    ) {
        for i in range {
            sink(i, self.run(spec, i));
            progress.advance(1);
        }
    }
}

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

/// Labelled axles kept per axle for the derivation. Beyond, a reservoir sample of this size is kept
/// (deterministic: a fixed seed, rows in index order), so memory stays flat for sweeps of any size.
pub const MAX_LABELLED: usize = 60_000;

/// One labelled axle: its criterion value and whether it is oil-empty.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Labelled {
    k: f64,
    degraded: bool,
}

/// One crossing with both axles labelled: its combined-method features and its case (0 intact, 1 front
/// oil-empty, 2 rear oil-empty, 3 both).
#[derive(Clone, Copy, Debug, PartialEq)]
struct LabelledCrossing {
    features: [f64; FEATURES],
    case: u8,
    /// The crossing's parameter set ([`Job::set`]): the fit holds sets out, not crossings.
    set: usize,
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
                self.add_judged(
                    spec.cases[row.job.case].truth(),
                    row.job.set,
                    &e.front,
                    &e.rear,
                    &e.floor_band_energies,
                );
            }
            Outcome::Refused(_) => self.add_refused(),
        }
    }

    /// Adds a judged crossing from its axles' truth, its parameter set ([`Job::set`]), its axles' results
    /// and its floor's band energies (of the results only what [`csv::axle_results`] recovers from a row of
    /// `crossings.csv` is used).
    pub fn add_judged(
        &mut self,
        truth: [AxleTruth; 2],
        set: usize,
        front: &AxleResult,
        rear: &AxleResult,
        floor_band_energies: &[[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS],
    ) {
        self.judged += 1;
        let mut labels = [None, None];
        for (axle, k) in [front.k, rear.k].into_iter().enumerate() {
            let degraded = match truth[axle] {
                AxleTruth::Intact => false,
                AxleTruth::Degraded => true,
                AxleTruth::Unlabelled => continue,
            };
            labels[axle] = Some(degraded);
            self.keep(axle, Labelled { k, degraded });
        }
        if let [Some(f), Some(r)] = labels {
            let item = LabelledCrossing {
                features: features(front, rear, floor_band_energies),
                case: u8::from(f) + 2 * u8::from(r),
                set,
            };
            reservoir_push(&mut self.crossings, &mut self.crossings_seen, item, &mut self.crossing_reservoir);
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

/// How many false passes one false fail of the combined method's threshold weighs on the sweep. The goal
/// allows 0.3 % false fails (specificity 99.7 %) against 3 % false passes (sensitivity 97 %), a weight of
/// 10 on the cars judged; an intact car the sweep has not seen still scores high more often than the
/// sweep's own intact crossings, even held out by set, so the sweep's false fails weigh more.
/// Chosen on the goal's cost (10 × false fails + false passes) on the development set (`--random 800
/// --seed 77`) and the 3000 (`--random 3000 --seed 555`) together, with real default sweeps of seeds 1, 2
/// and 3 (each weight's thresholds placed on the same held-out scores): weight 20 cost 54 / 112 / 71, 30
/// 57 / 99 / 84, 40 64 / 99 / 99, 70 80 / 106 / 106, 100 96 / 125 / 149, 150 96 / 143 / 165. At 30 each
/// seed meets the goal there on both axles (specificity 99.89–99.95 %, sensitivity 97.2–99.4 %); at 20
/// seed 2 fails 7 intact rears (99.63 %), from 100 up the rear's sensitivity falls below 97 %. With one
/// box for the whole sweep (before [`Boxes::Envelope`]) the best weight was 150, at a cost of 100 / 121 /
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

impl LimitDerivation {
    /// [`LimitDerivation::fit_combined_with`] the fits in turn.
    ///
    /// # Errors
    /// As [`LimitDerivation::fit_combined_with`].
    pub fn fit_combined(&self) -> Result<(CombinedModel, [AxleLimit; 2])> {
        self.fit_combined_with(&InTurn)
    }

    /// Fits the combined method on the crossings with both axles labelled: their features standardised,
    /// [`NETWORKS_PER_FOLD`] [`Network`]s of the four cases per fold of the parameter sets ([`FOLDS`],
    /// [`TRAINING`]), trained without that fold; then per axle the threshold on the log-odds of being worn,
    /// placed on each crossing's held-out log-odds (the mean of the networks that did not see its set) like
    /// [`LimitDerivation::derive`]'s limits: where the fewest labelled axles are misjudged, a false fail
    /// counting [`FALSE_FAIL_WEIGHT`] times, at the midpoint of the gap. A sweep of one parameter set is
    /// dealt into folds crossing by crossing instead. Returns the model and the held-out scores' figures
    /// (scores in place of criterion values).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless intact crossings and a worn case of each axle were judged (or an
    /// axle has no threshold to place).
    pub fn fit_combined_with(&self, runner: &dyn FitRunner) -> Result<(CombinedModel, [AxleLimit; 2])> {
        self.fit(runner, &TRAINING)
    }

    /// [`LimitDerivation::fit_combined_with`] with each network trained as `training`, fit `i` (without
    /// fold `i mod` the folds) with the seed `training.seed + i`.
    fn fit(&self, runner: &dyn FitRunner, training: &Training) -> Result<(CombinedModel, [AxleLimit; 2])> {
        let missing = |name: &str| {
            Error::InvalidParameter {
            name: name.into(),
            value: 0.0,
            reason: "the combined method needs judged crossings of all four cases: intact, front, rear and both axles oil-empty",
        }
        };
        let data = &self.crossings;
        let has = |cases: &[u8]| data.iter().any(|d| cases.contains(&d.case));
        if !has(&[0]) || !has(&[1, 3]) || !has(&[2, 3]) {
            return Err(missing("cases"));
        }
        let mut model =
            CombinedModel { mean: [0.0; FEATURES], scale: [0.0; FEATURES], networks: Vec::new(), thresholds: [0.0; 2] };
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
            crate::network::train(rows.len(), |j| standardised(rows[j]), &training)
        });
        let held_out: Vec<[f64; 2]> = data
            .iter()
            .zip(&folds)
            .map(|(d, &fold)| {
                let fits = networks.iter().skip(fold).step_by(fold_count);
                crate::network::mean_axle_log_odds(fits, &standardised(d).0)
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
            let chosen = choose_threshold(&intact, &degraded, false, FALSE_FAIL_WEIGHT).ok_or_else(|| missing(name))?;
            model.thresholds[axle] = chosen.limit;
            limits[axle] = Some(AxleLimit {
                limit: 0.0,
                intact_max: chosen.intact_max - chosen.limit,
                degraded_min: chosen.degraded_min - chosen.limit,
                ..chosen
            });
        }
        let [Some(lf), Some(lr)] = limits else { unreachable!("both filled above") };
        Ok((model, [lf, lr]))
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
fn fold_of(data: &[LabelledCrossing]) -> Vec<usize> {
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

/// The limit between `intact` and `degraded` values (an axle fails above it) with the fewest misjudged,
/// ties towards fewer false fails, at the geometric midpoint of its gap.
fn choose_limit(intact: &[f64], degraded: &[f64]) -> Option<AxleLimit> {
    choose_threshold(intact, degraded, true, 1)
}

/// As [`choose_limit`] with one false fail counted as `false_fail_weight` false passes; `geometric` puts the
/// threshold at the geometric midpoint of its gap (for ratios), otherwise at the arithmetic one (for scores),
/// and then the margin is a difference, not a ratio.
fn choose_threshold(intact: &[f64], degraded: &[f64], geometric: bool, false_fail_weight: usize) -> Option<AxleLimit> {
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
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// Crossings of 20 sets whose front is oil-empty exactly when feature 2 exceeds 0.6 and whose rear is
    /// when feature 9 does; the other features are noise from a fixed sequence.
    fn synthetic_crossings(n: usize, seed: u64) -> Vec<LabelledCrossing> {
        let mut rng = crate::rng::Rng::new(seed);
        (0..n)
            .map(|i| {
                let features: [f64; FEATURES] = core::array::from_fn(|_| rng.uniform());
                let case = u8::from(features[2] > 0.6) + 2 * u8::from(features[9] > 0.6);
                LabelledCrossing { features, case, set: i % 20 }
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
        let derivation = LimitDerivation { crossings: synthetic_crossings(2000, 7), ..LimitDerivation::default() };
        let (model, fit) = derivation.fit(&InTurn, &training).expect("all four cases");
        assert_eq!(model.networks.len(), FOLDS * NETWORKS_PER_FOLD);
        let fresh = synthetic_crossings(1000, 8);
        // Fresh crossings of the same rule: of their 2000 axles, always judging intact misjudges 800.
        assert!(misjudged(&model, &fresh) <= 100, "{}", misjudged(&model, &fresh));
        // The held-out figures count every labelled crossing.
        assert_eq!(fit[0].intact + fit[0].degraded, 2000);
        let (again, _) = derivation.fit(&Backwards, &training).expect("all four cases");
        assert_eq!(again, model);
        // Without the both case the fit still tells the axles apart.
        let three: Vec<LabelledCrossing> = derivation.crossings.iter().copied().filter(|c| c.case != 3).collect();
        let three = LimitDerivation { crossings: three, ..LimitDerivation::default() };
        let (model, _) = three.fit(&InTurn, &training).expect("intact, front and rear");
        let fresh: Vec<LabelledCrossing> = fresh.into_iter().filter(|c| c.case != 3).collect();
        assert!(misjudged(&model, &fresh) <= 100, "{}", misjudged(&model, &fresh));
        // Without intact crossings, or without a worn rear, there is nothing to fit.
        for keep in [|c: u8| c != 0, |c: u8| c <= 1] {
            let some: Vec<LabelledCrossing> = derivation.crossings.iter().copied().filter(|c| keep(c.case)).collect();
            let err = LimitDerivation { crossings: some, ..LimitDerivation::default() }.fit_combined();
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
        assert_eq!(names[3..6], ["front_50pct", "rear_50pct", "both_oil_empty"]);
        assert_eq!(names.len(), 10);
        let bad = SweepOptions { partial: alloc::vec![1.5], ..SweepOptions::default() };
        assert!(matches!(bad.cases(), Err(Error::InvalidParameter { name, .. }) if name == "partial"));
        assert!(SweepOptions::bump_from("cosine", 50.0, 500.0, 150.0).is_some());
        assert!(SweepOptions::bump_from("square", 50.0, 500.0, 150.0).is_none());
    }
}

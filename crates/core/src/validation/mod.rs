//! Independent validation data: random bump crossings drawn across the operating envelope, with
//! the truth as labels, and the counting of verdicts against that truth ([`Confusion`]).
//!
//! [`random_case_in`]`(mix, seed, index)` is a pure function: case `index` of set `seed` depends on nothing
//! else, so a set of 10 is a prefix of a set of 20 and every case can be rebuilt alone. The [`Mix`] says which
//! damper states the cases take, cycling with the index so that every block has the same shares:
//! - [`Mix::AxlePairs`], the paper's case ([`random_case`]): intact, front oil-empty, rear oil-empty, both
//!   oil-empty, in blocks of four;
//! - [`Mix::Service`], what a station meets: in every block of eight, two intact cars, two with one oil-empty
//!   absorber (the corner cycling FL, FR, RL, RR over the blocks), one each with the front and the rear pair
//!   oil-empty, one with one axle's absorbers at 30–60 % of their damping (front and rear in turn), and one
//!   with all four worn (oil-empty and at 30–60 % in turn).
//!
//! Everything else is drawn from a generator seeded by `(seed, index)` ([`case_seed`]), the vehicles'
//! variations and the bump by [`crate::envelope`], as a sweep under stations' conditions draws its own. The two
//! mixes draw the same vehicle, crossing and box for the same seed and index: only the dampers differ (the
//! worn shares come from a generator of their own), so a case's evidence can be compared across mixes.
//!
//! The truth is per corner: a corner is worn at or below [`WORN_SHARE`] of its damping, intact at or above
//! [`INTACT_SHARE`]; an axle is worn when one of its corners is, intact when both are, marginal otherwise
//! (no rate counts a marginal axle; [`report`] lists them).
//!
//! [`report`] parses a set's labels file and builds the report of `vdamp validate` (for the CLI and the
//! Python module alike).
//!
//! The point of this set is that the criterion's limit values never saw it, and that it does *not* come from
//! the model's own estimation: the fleet's top-N sets at three levels are what the limits are derived from,
//! so the vehicles here are drawn across the whole envelope and then varied in ways [`estimate::vehicle`]
//! never produces. Ranges (uniform unless said otherwise) and why:
//!
//! | what | range | why |
//! |---|---|---|
//! | mass | 900–2600 kg | the envelope's passenger cars |
//! | wheelbase | 2.35 m + 0.38 mm/kg·(m − 900 kg) ± 0.15 m, clipped to 2.3–3.1 m, mm | envelope; heavier cars are longer (Up! 2.42 m at 950 kg, large SUVs ≈ 3.0 m at 2.5 t), with the scatter of short heavy SUVs and long light sedans |
//! | front track | 1.40 m + 0.15 mm/kg·(m − 900 kg) ± 0.05 m; rear = front ± 0.04 m | small cars ≈ 1.40 m, large SUVs ≈ 1.65 m |
//! | tire width | 165 mm + 90 mm·(m − 900 kg)/1700 kg ± 20 mm, in 10 mm steps ending in 5, clipped to 165–255 mm | envelope; tire sizes come in these steps |
//! | aspect ratio | 0.70 − 0.25·(w − 165 mm)/90 mm ± 0.05, in steps of 0.05 | wide tires are low |
//! | rim | the rim (14–20 in) giving an outer diameter of 0.58 m + 0.14 m·(m − 900 kg)/1700 kg ± 0.02 m | keeps tire radii at a realistic ≈ 0.28–0.37 m |
//! | axle concepts | front MacPherson 55 %, double wishbone 20 %, multilink 15 %, rigid 5 %, other 5 %; rear multilink 35 %, twist beam 30 %, double wishbone 10 %, MacPherson 10 %, rigid 10 %, other 5 % | every concept of the envelope, roughly as common as on the road |
//! | front axle load share | 0.50–0.62 | front-engined cars; the estimation's default is 0.56 |
//! | body frequency | front [`Level::MINIMUM`]–[`Level::MAXIMUM`] (0.8–1.8 Hz), rear = front × 0.95–1.20 clipped to the same band | the whole estimated band; rear axles are usually tuned stiffer ("flat ride"), which the estimation (one frequency for both) never does |
//! | damping ratio | front 0.2–0.42 (the levels' band, before the estimation's light-car correction), rear = front × 0.85–1.15 clipped to the band | the whole band, axles not equally damped |
//! | tire stiffness factor, mass-property scatter | the levels' bands, 0.86–1.16 and −1…+1 | measured scatter of tires and of COG height / inertias (NHTSA) |
//! | unsprung mass | 200 kg × (0.75 + 0.45·(m − 900 kg)/1700 kg) × 0.9–1.1 (≈ 135–260 kg), 55 % front | the estimation always takes 200 kg; small cars have lighter wheels, SUVs heavier. Spring rates stay those of the drawn frequency, so the real body frequency differs from the label by ≈ 1–3 % |
//! | friction | 40–250 N per corner, drawn per axle; MacPherson struts + 2–6 % of the horizontal wheel force; pre-sliding 0.3–1.0 mm | envelope; the estimation takes 120 / 80 N and 0.5 mm |
//! | anti-roll bars | front 20–60 %, rear 0–30 % of the spring rate | the estimation takes 40 % / 20 % |
//! | tire damping | 100–300 N·s/m | the estimation takes 150 |
//! | spring shape | progression 0–0.8 at 40–70 mm, bump-stop gap 45–90 mm, rebound-stop gap 60–110 mm, stop stiffness 2–8·10⁸ N/m³, per axle | linear to strongly progressive springs and short or long stop gaps; the estimation always takes 0.3 at 50 mm, 65 / 80 mm, 5·10⁸ |
//! | damper shape | compression knee 0.05–0.15 m/s with high-speed ratio 0.04–0.30, rebound knee 0.20–0.50 m/s with ratio 0.35–0.80, low-speed rebound/compression slope 0.8–2.0, per axle | more or less degressive and asymmetric dampers around the measured XC90 curve the estimation always takes; the damping figure stays normalised at 0.26 m/s, so the low-speed damping varies with the shape |
//! | sensor position | 55–75 % of the wheelbase behind the front axle, 0.20–0.45 m left, 0.20–0.35 m above ground | "floor behind the driver's seat" on different cars |
//! | driver | 60–110 kg | the estimation takes 75 kg |
//! | speed | 50 %: 7–9 km/h, 50 %: 5.5–14.5 km/h | most drivers manage the nominal speed, many are faster; inside the criterion's 5–15 km/h, clear of its ends by the detected speed's few per cent |
//! | crossing angle | 80–90° | envelope |
//! | bump | circular / trapezoid (ramps 25–45 % of the length) / cosine in equal shares, 40–80 mm high, 300–600 mm long | the stations' configurable bumps; the method should not depend on knowing it |
//! | approach | 1–3 s | envelope |
//! | run-out | 2.5–5 s after the last rear wheel has left the bump | envelope (≥ 2.5 s); the short end tests whether the criterion copes with what the envelope promises |
//! | sensor | [`SensorModel::envelope`] from a drawn seed: misalignment ±2° per axis, gyro bias ±0.01 rad/s, gyro noise 0.005–0.01 rad/s, accelerometer noise 0.02–0.05 m/s², engine vibration, 16 bits | envelope |
//! | damper states | intact corners 0.85–1.0 each, oil-empty corners 0, partly worn corners 0.30–0.60 each | a new-ish damper is not exactly the model's 1.0; partial oil loss on both sides of the line |
//!
//! Every case passes [`Vehicle::validate`] and [`Simulation::new`](crate::Simulation::new) (a test simulates
//! 200, and the 400 and 2000 of `docs/validation.md` all ran); a draw that could not would be a bug of this
//! generator, not a case to skip.
//!
//! [`Confusion`] counts truth × verdict (with a column for refused logs) and gives the per-axle
//! specificity and sensitivity and the overall accuracy, each as a [`Rate`] that keeps its counts.

pub mod report;

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use crate::criterion::Condition;
pub use crate::envelope::case_seed;
use crate::envelope::{envelope_bump, pick, vary_within_envelope};
use crate::estimate::{self, Concept, Level};
use crate::math::{cos, round, sin};
use crate::rng::Rng;
use crate::road::BumpShape;
use crate::sensor::SensorModel;
use crate::sim::Scenario;
use crate::vehicle::{AxleConcept, Vehicle};

/// A corner at or below this share of an intact absorber's damping is worn: the line of a plate tester's
/// "half the damping gone", which one oil-empty absorber of an axle and an axle at half damping both reach.
pub const WORN_SHARE: f64 = 0.5;

/// A corner at or above this share is intact: the generator's intact absorbers are 0.85–1.0, a new-ish damper
/// not exactly the model's 1.0.
pub const INTACT_SHARE: f64 = 0.85;

/// The damper states a random set draws (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mix {
    /// What a station meets: single worn absorbers, partial oil loss, worn axles and intact cars.
    #[default]
    Service,
    /// The paper's case: intact, or both absorbers of the front, the rear or both axles oil-empty.
    AxlePairs,
}

impl Mix {
    /// Every mix, the default first.
    pub const ALL: [Mix; 2] = [Mix::Service, Mix::AxlePairs];

    /// The name on the command line and in Python.
    pub fn name(self) -> &'static str {
        match self {
            Mix::Service => "service",
            Mix::AxlePairs => "axle_pairs",
        }
    }

    /// The mix named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The truth about one axle, from its two corners' damper shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxleTruth {
    /// Both corners at or above [`INTACT_SHARE`].
    Intact,
    /// A corner at or below [`WORN_SHARE`].
    Worn,
    /// Neither: a corner between the two lines and none worn. No rate counts it.
    Marginal,
}

/// The truth of an axle whose corners keep `shares` of their damping.
pub fn axle_truth(shares: [f64; 2]) -> AxleTruth {
    if shares.iter().any(|&s| s <= WORN_SHARE) {
        AxleTruth::Worn
    } else if shares.iter().all(|&s| s >= INTACT_SHARE) {
        AxleTruth::Intact
    } else {
        AxleTruth::Marginal
    }
}

/// The axles' truth `[front, rear]` of a condition of [`CONDITIONS`]: its degraded axles worn, the others intact.
pub fn condition_truths(c: Condition) -> [AxleTruth; 2] {
    degraded_axles(c).map(|w| if w { AxleTruth::Worn } else { AxleTruth::Intact })
}

/// The axles' truth `[front, rear]` of damper shares `[FL, FR, RL, RR]`.
pub fn axle_truths(shares: [f64; 4]) -> [AxleTruth; 2] {
    [axle_truth([shares[0], shares[1]]), axle_truth([shares[2], shares[3]])]
}

/// The condition whose failing axles are the worn ones of `truths` (a marginal axle counts as not worn).
pub fn condition_of(truths: [AxleTruth; 2]) -> Condition {
    match truths.map(|t| t == AxleTruth::Worn) {
        [false, false] => Condition::Intact,
        [true, false] => Condition::FrontDegraded,
        [false, true] => Condition::RearDegraded,
        [true, true] => Condition::BothDegraded,
    }
}

/// The names of the single-corner conditions, per corner `[FL, FR, RL, RR]`.
pub const CORNER_CONDITIONS: [&str; 4] = ["fl_degraded", "fr_degraded", "rl_degraded", "rr_degraded"];

/// The four true conditions, in the order used everywhere (index = [`condition_index`]).
pub const CONDITIONS: [Condition; 4] =
    [Condition::Intact, Condition::FrontDegraded, Condition::RearDegraded, Condition::BothDegraded];

/// Position of `c` in [`CONDITIONS`].
pub fn condition_index(c: Condition) -> usize {
    match c {
        Condition::Intact => 0,
        Condition::FrontDegraded => 1,
        Condition::RearDegraded => 2,
        Condition::BothDegraded => 3,
    }
}

/// Parses a [`Condition::name`].
pub fn condition_from_name(name: &str) -> Option<Condition> {
    CONDITIONS.into_iter().find(|c| c.name() == name)
}

/// Whether the front and the rear axle are degraded in condition `c`.
pub fn degraded_axles(c: Condition) -> [bool; 2] {
    match c {
        Condition::Intact => [false, false],
        Condition::FrontDegraded => [true, false],
        Condition::RearDegraded => [false, true],
        Condition::BothDegraded => [true, true],
    }
}

/// One random crossing: what to simulate and the truth about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The vehicle (passes [`Vehicle::validate`]).
    pub vehicle: Vehicle,
    /// The manoeuvre, with the damper states.
    pub scenario: Scenario,
    /// The box.
    pub sensor: SensorModel,
    /// The axles' true condition: which axles have a worn corner ([`condition_of`]).
    pub condition: Condition,
    /// The damper condition by name, the labels' `condition`: one of [`Condition::name`], of
    /// [`CORNER_CONDITIONS`] or `front_partial`, `rear_partial`, `all_partial`.
    pub name: &'static str,
    /// Everything drawn, for the labels file.
    pub labels: Labels,
}

/// The drawn figures of a [`Case`] that are not plain to see in its vehicle and scenario, and the ones a
/// labels file should carry.
#[derive(Clone, Debug, PartialEq)]
pub struct Labels {
    /// Seed of the set.
    pub set_seed: u64,
    /// Index of the case in the set.
    pub index: u64,
    /// Seed of this case's generator ([`case_seed`]).
    pub case_seed: u64,
    /// Tire section width, mm.
    pub tire_width_mm: f64,
    /// Tire aspect ratio.
    pub tire_aspect_ratio: f64,
    /// Rim diameter, inches.
    pub rim_in: f64,
    /// Body frequency per axle `[front, rear]`, Hz (of the estimation rule; see the module doc).
    pub body_frequency_hz: [f64; 2],
    /// Damping ratio per axle `[front, rear]`, before the estimation's light-vehicle correction.
    pub damping_ratio: [f64; 2],
    /// Factor on the width-scaled tire stiffness.
    pub tire_stiffness_factor: f64,
    /// Position in the NHTSA scatter of COG height and inertias (−1…+1).
    pub mass_property_scatter: f64,
    /// Ramp of a trapezoid bump, mm (0 for the other shapes).
    pub bump_ramp_mm: f64,
    /// Log length after the last rear wheel has left the bump, s.
    pub run_out_s: f64,
}

/// Case `index` of the validation set `seed` of the paper's case, [`Mix::AxlePairs`] (see the module doc for
/// every range).
pub fn random_case(seed: u64, index: u64) -> Case {
    random_case_in(Mix::AxlePairs, seed, index)
}

/// The worn corners of case `index` of a [`Mix::Service`] set: its name and, per corner, the share it keeps
/// (`None` for an intact corner), drawn from `r` (the case's own generator of worn shares).
fn service_wear(index: u64, r: &mut Rng) -> (&'static str, [Option<f64>; 4]) {
    let block = index / 8;
    let single = |corner: usize| {
        let mut wear = [None; 4];
        wear[corner] = Some(0.0);
        (CORNER_CONDITIONS[corner], wear)
    };
    let mut partial = || Some(r.range(0.30, 0.60));
    match index % 8 {
        1 => single((block % 4) as usize),
        2 => ("front_degraded", [Some(0.0), Some(0.0), None, None]),
        3 => single(((block + 2) % 4) as usize),
        5 if block % 2 == 0 => ("front_partial", [partial(), partial(), None, None]),
        5 => ("rear_partial", [None, None, partial(), partial()]),
        6 => ("rear_degraded", [None, None, Some(0.0), Some(0.0)]),
        7 if block % 2 == 0 => ("both_degraded", [Some(0.0); 4]),
        7 => ("all_partial", [partial(), partial(), partial(), partial()]),
        _ => ("intact", [None; 4]),
    }
}

/// Case `index` of the validation set `seed` of damper mix `mix` (see the module doc for every range).
pub fn random_case_in(mix: Mix, seed: u64, index: u64) -> Case {
    let pair_condition = CONDITIONS[(index % 4) as usize];
    let cs = case_seed(seed, index);
    let mut r = Rng::new(cs);
    // Relative position of the mass in the envelope, for the sensible correlations.
    let mass = round(r.range(900.0, 2600.0));
    let size = (mass - 900.0) / 1700.0;

    let wheelbase = round((2.35 + 0.38e-3 * (mass - 900.0) + r.range(-0.15, 0.15)).clamp(2.3, 3.1) * 1e3) / 1e3;
    let track_front = round((1.40 + 0.15e-3 * (mass - 900.0) + r.range(-0.05, 0.05)) * 1e3) / 1e3;
    let track_rear = round((track_front + r.range(-0.04, 0.04)) * 1e3) / 1e3;
    // Tire widths of 165, 175, ..., 255 mm.
    let width_steps = round(((165.0 + 90.0 * size + r.range(-20.0, 20.0)).clamp(165.0, 255.0) - 165.0) / 10.0);
    let tire_width_mm = 165.0 + 10.0 * width_steps;
    let aspect = round((0.70 - 0.25 * (tire_width_mm - 165.0) / 90.0 + r.range(-0.05, 0.05)) * 20.0) / 20.0;
    let diameter = 0.58 + 0.14 * size + r.range(-0.02, 0.02);
    let rim_in = round((diameter - 2.0 * aspect * tire_width_mm / 1e3) / 0.0254).clamp(14.0, 20.0);
    let front_concept = pick(
        &mut r,
        &[
            (0.55, AxleConcept::MacPherson),
            (0.20, AxleConcept::DoubleWishbone),
            (0.15, AxleConcept::Multilink),
            (0.05, AxleConcept::Rigid),
            (0.05, AxleConcept::Other),
        ],
    );
    let rear_concept = pick(
        &mut r,
        &[
            (0.35, AxleConcept::Multilink),
            (0.30, AxleConcept::TwistBeam),
            (0.10, AxleConcept::DoubleWishbone),
            (0.10, AxleConcept::MacPherson),
            (0.10, AxleConcept::Rigid),
            (0.05, AxleConcept::Other),
        ],
    );
    let concept = Concept {
        mass_kg: mass,
        wheelbase_m: wheelbase,
        front_axle_load_share: r.range(0.50, 0.62),
        track_front_m: track_front,
        track_rear_m: track_rear,
        tire_width_m: tire_width_mm / 1e3,
        tire_aspect_ratio: aspect,
        rim_diameter_m: rim_in * 0.0254,
        front_concept,
        rear_concept,
    };

    let (lo, hi) = (Level::MINIMUM, Level::MAXIMUM);
    let f_front = r.range(lo.body_frequency_hz, hi.body_frequency_hz);
    let f_rear = (f_front * r.range(0.95, 1.20)).clamp(lo.body_frequency_hz, hi.body_frequency_hz);
    let z_front = r.range(lo.damping_ratio, hi.damping_ratio);
    let z_rear = (z_front * r.range(0.85, 1.15)).clamp(lo.damping_ratio, hi.damping_ratio);
    let tire_factor = r.range(lo.tire_stiffness_factor, hi.tire_stiffness_factor);
    let scatter = r.range(lo.mass_property_scatter, hi.mass_property_scatter);
    let level = |f, z| Level {
        body_frequency_hz: f,
        damping_ratio: z,
        tire_stiffness_factor: tire_factor,
        mass_property_scatter: scatter,
    };
    // Each axle from its own level: the estimation gives both axles one frequency and one damping ratio.
    let mut vehicle = estimate::vehicle(&concept, &level(f_front, z_front));
    vehicle.rear = estimate::vehicle(&concept, &level(f_rear, z_rear)).rear;
    vehicle.name = format!(
        "validation case {index} of set {seed} ({mass:.0} kg, {} / {})",
        front_concept.name(),
        rear_concept.name()
    );

    vary_within_envelope(&mut vehicle, &mut r);

    let speed_kmh = if r.uniform() < 0.5 { r.range(7.0, 9.0) } else { r.range(5.5, 14.5) };
    let angle_deg = r.range(80.0, 90.0);
    let (bump, bump_ramp_mm) = envelope_bump(&mut r);
    let approach_s = r.range(1.0, 3.0);
    let run_out_s = r.range(2.5, 5.0);
    // The last rear wheel leaves the bump: the bump's span along the path plus the rear track's offset at the
    // angle (the scenario's own truth times the mean of the two wheels).
    let rad = angle_deg.to_radians();
    let path = wheelbase + bump.length_m / sin(rad) + track_rear / 2.0 * cos(rad) / sin(rad);
    let duration_s = approach_s + path / (speed_kmh / 3.6) + run_out_s;
    let degraded = degraded_axles(pair_condition);
    // Every corner draws its intact share, worn or not, so that both mixes draw the rest alike.
    let intact: [f64; 4] = core::array::from_fn(|_| r.range(INTACT_SHARE, 1.0));
    let (name, wear) = match mix {
        Mix::AxlePairs => (pair_condition.name(), core::array::from_fn(|i| degraded[i / 2].then_some(0.0))),
        // The worn shares from a generator of their own, for the same reason.
        Mix::Service => service_wear(index, &mut Rng::new(cs ^ 0x5eed_0f3a_7e00_0000)),
    };
    let damper_state: [f64; 4] = core::array::from_fn(|i| wear[i].unwrap_or(intact[i]));
    let condition = condition_of(axle_truths(damper_state));
    let scenario = Scenario { speed_kmh, angle_deg, bump, damper_state, approach_s, duration_s, ..Scenario::default() };
    let sensor = SensorModel::envelope(r.next_u64());

    let labels = Labels {
        set_seed: seed,
        index,
        case_seed: cs,
        tire_width_mm,
        tire_aspect_ratio: aspect,
        rim_in,
        body_frequency_hz: [f_front, f_rear],
        damping_ratio: [z_front, z_rear],
        tire_stiffness_factor: tire_factor,
        mass_property_scatter: scatter,
        bump_ramp_mm,
        run_out_s,
    };
    Case { vehicle, scenario, sensor, condition, name, labels }
}

impl Case {
    /// The labels-file columns of this case after `file`: name and value, always in the same order
    /// ([`label_columns`]). Lengths in the units of their names; angles in degrees.
    pub fn label_values(&self) -> Vec<(&'static str, String)> {
        let v = &self.vehicle;
        let s = &self.scenario;
        let l = &self.labels;
        let m = &self.sensor;
        let shape = match s.bump.shape {
            BumpShape::CircularSegment => "circular",
            BumpShape::Trapezoid { .. } => "trapezoid",
            BumpShape::Cosine => "cosine",
            BumpShape::Table { .. } => "table",
        };
        let d = s.damper_state;
        let deg = |rad: f64| rad.to_degrees();
        alloc::vec![
            ("condition", self.name.into()),
            ("damper_fl", format!("{:.4}", d[0])),
            ("damper_fr", format!("{:.4}", d[1])),
            ("damper_rl", format!("{:.4}", d[2])),
            ("damper_rr", format!("{:.4}", d[3])),
            ("mass_kg", format!("{:.0}", v.mass_kg)),
            ("wheelbase_m", format!("{:.3}", v.wheelbase_m)),
            ("front_axle_load_share", format!("{:.4}", v.front_axle_load_share)),
            ("track_front_m", format!("{:.3}", v.front.track_m)),
            ("track_rear_m", format!("{:.3}", v.rear.track_m)),
            ("tire", format!("{:.0}/{:.0} R{:.0}", l.tire_width_mm, l.tire_aspect_ratio * 100.0, l.rim_in)),
            ("front_concept", v.front.concept.name().into()),
            ("rear_concept", v.rear.concept.name().into()),
            ("body_frequency_front_hz", format!("{:.4}", l.body_frequency_hz[0])),
            ("body_frequency_rear_hz", format!("{:.4}", l.body_frequency_hz[1])),
            ("damping_ratio_front", format!("{:.4}", l.damping_ratio[0])),
            ("damping_ratio_rear", format!("{:.4}", l.damping_ratio[1])),
            ("tire_stiffness_factor", format!("{:.4}", l.tire_stiffness_factor)),
            ("mass_property_scatter", format!("{:.4}", l.mass_property_scatter)),
            ("unsprung_mass_kg", format!("{:.1}", v.unsprung_mass_kg())),
            ("driver_mass_kg", format!("{:.1}", v.driver_mass_kg)),
            ("friction_front_n", format!("{:.1}", v.front.friction_n)),
            ("friction_rear_n", format!("{:.1}", v.rear.friction_n)),
            ("spring_progression_front", format!("{:.3}", v.front.spring.progression)),
            ("spring_progression_rear", format!("{:.3}", v.rear.spring.progression)),
            ("bump_stop_gap_front_mm", format!("{:.1}", v.front.spring.bump_stop_clearance_m * 1e3)),
            ("bump_stop_gap_rear_mm", format!("{:.1}", v.rear.spring.bump_stop_clearance_m * 1e3)),
            ("damper_rebound_gain_front", format!("{:.3}", v.front.damper.rebound_gain)),
            ("damper_rebound_gain_rear", format!("{:.3}", v.rear.damper.rebound_gain)),
            ("speed_kmh", format!("{:.3}", s.speed_kmh)),
            ("angle_deg", format!("{:.2}", s.angle_deg)),
            ("bump_shape", shape.into()),
            ("bump_height_mm", format!("{:.1}", s.bump.height_m * 1e3)),
            ("bump_length_mm", format!("{:.1}", s.bump.length_m * 1e3)),
            ("bump_ramp_mm", format!("{:.1}", l.bump_ramp_mm)),
            ("approach_s", format!("{:.3}", s.approach_s)),
            ("run_out_s", format!("{:.3}", l.run_out_s)),
            ("duration_s", format!("{:.3}", s.duration_s)),
            ("gyro_noise_rad_s", format!("{:.5}", m.gyro_noise_rad_s)),
            ("accel_noise_m_s2", format!("{:.4}", m.accel_noise_m_s2)),
            ("gyro_bias_wy_rad_s", format!("{:.5}", m.gyro_bias_rad_s[1])),
            ("misalignment_roll_deg", format!("{:.3}", deg(m.misalignment_rad[0]))),
            ("misalignment_pitch_deg", format!("{:.3}", deg(m.misalignment_rad[1]))),
            ("misalignment_yaw_deg", format!("{:.3}", deg(m.misalignment_rad[2]))),
            ("sensor_seed", format!("{}", m.seed)),
            ("set_seed", format!("{}", l.set_seed)),
            ("index", format!("{}", l.index)),
            ("case_seed", format!("{}", l.case_seed)),
        ]
    }
}

/// The names of [`Case::label_values`], in order.
pub fn label_columns() -> Vec<&'static str> {
    random_case(0, 0).label_values().into_iter().map(|(name, _)| name).collect()
}

/// A share with the counts behind it: `hits` of `total`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Rate {
    /// Cases counted as hits.
    pub hits: usize,
    /// Cases counted.
    pub total: usize,
}

impl Rate {
    /// `hits / total`, or `None` when nothing was counted.
    pub fn fraction(self) -> Option<f64> {
        (self.total > 0).then(|| self.hits as f64 / self.total as f64)
    }

    /// The exact (Clopper–Pearson) two-sided interval of the true share at `confidence` (e.g. 0.95), `None`
    /// when nothing was counted: the shares whose binomial chance of at least `hits` (for the lower end)
    /// or at most `hits` (for the upper) of `total` is `(1 − confidence) / 2`; 0 and 1 where there were no
    /// hits or no misses. Conservative: it holds the true share at least `confidence` of the time, where
    /// normal approximations fail for shares near 1, as a specificity of 99.7 % is. With 987 of 987 it is
    /// 99.63–100 %: the one-sided 97.5 % bound. For a goal like "≥ 99.7 %" it says how far a set of that
    /// size can show it.
    pub fn interval(self, confidence: f64) -> Option<(f64, f64)> {
        if self.total == 0 || !(0.0..1.0).contains(&confidence) {
            return None;
        }
        let (hits, n) = (self.hits, self.total);
        let tail = (1.0 - confidence) / 2.0;
        // P(X ≥ hits) grows with p, P(X ≤ hits) falls: each end is the root of a monotone function.
        let lo = if hits == 0 { 0.0 } else { bisect(|p| binomial_tail_at_least(n, hits, p) < tail) };
        let hi = if hits == n { 1.0 } else { bisect(|p| binomial_tail_at_least(n, hits + 1, p) < 1.0 - tail) };
        Some((lo, hi))
    }
}

/// The `p` in (0, 1) where `below(p)` turns false (`below` true for small `p`, false for large), by
/// bisection to the last bit.
fn bisect(below: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(X ≥ k)` for `X` binomial with `n` trials of chance `p` (`k ≤ n`, `0 < p < 1`). The tail away from
/// the distribution's mode is summed (`P(X ≥ k)` itself above the mode, else `1 − P(X < k)`), from its
/// largest term (by the log-gamma function) outwards, each next term by the ratio of neighbouring ones,
/// until they no longer count: no term underflows that matters, none is summed in vain.
fn binomial_tail_at_least(n: usize, k: usize, p: f64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    let nf = n as f64;
    let ln_term = |i: usize| {
        let i = i as f64;
        libm::lgamma(nf + 1.0) - libm::lgamma(i + 1.0) - libm::lgamma(nf - i + 1.0)
            + i * crate::math::ln(p)
            + (nf - i) * libm::log1p(-p)
    };
    let odds = p / (1.0 - p);
    let above_mode = k as f64 > (nf + 1.0) * p;
    let mut i = if above_mode { k } else { k - 1 };
    let (mut term, mut sum) = (crate::math::exp(ln_term(i)), 0.0);
    loop {
        sum += term;
        let next = if above_mode {
            if i == n {
                break;
            }
            term * (nf - i as f64) / (i as f64 + 1.0) * odds
        } else {
            if i == 0 {
                break;
            }
            term * i as f64 / (nf - i as f64 + 1.0) / odds
        };
        if next < sum * 1e-17 {
            break;
        }
        term = next;
        i = if above_mode { i + 1 } else { i - 1 };
    }
    if above_mode {
        sum.min(1.0)
    } else {
        (1.0 - sum).max(0.0)
    }
}

/// Per-axle rates of a [`Confusion`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxleRates {
    /// Truly intact axles judged pass, of the truly intact axles of judged logs.
    pub specificity: Rate,
    /// Truly degraded axles judged fail, of the truly degraded axles of judged logs.
    pub sensitivity: Rate,
}

/// What vdamp said of each corner, by the corner's truth: `counts[corner][truth][outcome]`, corners
/// `[fl, fr, rl, rr]`, truths [`CornerTruth`], outcomes [`CornerOutcome`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CornerConfusion {
    /// `counts[corner][truth][outcome]`.
    pub counts: [[[usize; CornerOutcome::ALL.len()]; CornerTruth::ALL.len()]; 4],
}

/// A corner's truth beside its axle partner's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornerTruth {
    /// Worn (at most [`WORN_SHARE`]) and its partner intact (at least [`INTACT_SHARE`]): one worn absorber.
    AloneWorn,
    /// Worn, and its partner too.
    PairWorn,
    /// Intact, and its partner too.
    PairIntact,
    /// Intact beside a partner worn alone.
    BesideWorn,
    /// Anything else (a marginal corner on the axle).
    Other,
}

impl CornerTruth {
    /// All, in the index order of [`CornerConfusion::counts`].
    pub const ALL: [CornerTruth; 5] =
        [Self::AloneWorn, Self::PairWorn, Self::PairIntact, Self::BesideWorn, Self::Other];

    /// The truth of a corner at `share` of its damping beside a partner at `partner`.
    pub fn of(share: f64, partner: f64) -> Self {
        let (worn, intact) = (|x: f64| x <= WORN_SHARE, |x: f64| x >= INTACT_SHARE);
        match () {
            () if worn(share) && intact(partner) => Self::AloneWorn,
            () if worn(share) && worn(partner) => Self::PairWorn,
            () if intact(share) && intact(partner) => Self::PairIntact,
            () if intact(share) && worn(partner) => Self::BesideWorn,
            () => Self::Other,
        }
    }
}

/// What vdamp said of a corner, with its partner's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornerOutcome {
    /// The corner passes (its axle passes).
    Pass,
    /// It fails and its partner is the [`CornerState::Partner`](crate::criterion::CornerState::Partner):
    /// this corner is named.
    Named,
    /// It and its partner fail: the axle fails, no side named.
    BothFail,
    /// It is the partner: the other corner is named.
    OtherNamed,
    /// The log was refused.
    Refused,
}

impl CornerOutcome {
    /// All, in the index order of [`CornerConfusion::counts`].
    pub const ALL: [CornerOutcome; 5] = [Self::Pass, Self::Named, Self::BothFail, Self::OtherNamed, Self::Refused];

    /// The outcome of a corner in `state` beside a partner in `partner`.
    pub fn of(state: crate::criterion::CornerState, partner: crate::criterion::CornerState) -> Self {
        use crate::criterion::CornerState::{Fail, Partner, Pass};
        match (state, partner) {
            (Pass, _) => Self::Pass,
            (Fail, Partner) => Self::Named,
            (Fail, _) => Self::BothFail,
            (Partner, _) => Self::OtherNamed,
        }
    }
}

impl CornerConfusion {
    /// Counts one log: its corners' damper shares `[fl, fr, rl, rr]` and the corners' states (`None` =
    /// refused).
    pub fn add(&mut self, shares: [f64; 4], states: Option<[crate::criterion::CornerState; 4]>) {
        for corner in 0..4 {
            let partner = corner ^ 1;
            let truth = CornerTruth::of(shares[corner], shares[partner]);
            let outcome = states.map_or(CornerOutcome::Refused, |s| CornerOutcome::of(s[corner], s[partner]));
            let t = CornerTruth::ALL.iter().position(|x| *x == truth).unwrap_or(0);
            let o = CornerOutcome::ALL.iter().position(|x| *x == outcome).unwrap_or(0);
            self.counts[corner][t][o] += 1;
        }
    }

    /// Counts of corner `corner` with truth `truth`, by outcome.
    pub fn row(&self, corner: usize, truth: CornerTruth) -> [usize; CornerOutcome::ALL.len()] {
        self.counts[corner][CornerTruth::ALL.iter().position(|x| *x == truth).unwrap_or(0)]
    }

    /// Of the judged logs where corner `corner` alone is worn: its axle fails, the corner is named, and the
    /// corner is named of those whose axle fails.
    pub fn alone_worn(&self, corner: usize) -> [Rate; 3] {
        let [pass, named, both, other, _] = self.row(corner, CornerTruth::AloneWorn);
        let (judged, failed) = (pass + named + both + other, named + both + other);
        [Rate { hits: failed, total: judged }, Rate { hits: named, total: judged }, Rate { hits: named, total: failed }]
    }

    /// Whether any judged log has a corner worn alone.
    pub fn has_alone_worn(&self) -> bool {
        (0..4).any(|c| self.alone_worn(c)[0].total > 0)
    }
}

/// Truth × verdict counts of a set's logs.
///
/// `counts` holds the logs whose axles are each intact or worn ([`AxleTruth`]): rows are the axles' true
/// condition ([`condition_of`], [`CONDITIONS`] order), columns the four verdicts and then "refused". A log
/// with a marginal axle has no row there; `axles` counts every axle, marginal ones too.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Confusion {
    /// `counts[truth][verdict]`, verdict 4 = refused.
    pub counts: [[usize; 5]; 4],
    /// Per axle `[front, rear]`: `[truth][outcome]`, truth intact / worn / marginal, outcome pass / fail /
    /// refused.
    pub axles: [[[usize; 3]; 3]; 2],
    /// Logs with a marginal axle.
    pub marginal: usize,
}

impl Confusion {
    /// Column index of refused logs.
    pub const REFUSED: usize = 4;

    /// Counts one log: its axles' truth and its verdict (`None` = refused).
    pub fn add(&mut self, truth: [AxleTruth; 2], verdict: Option<Condition>) {
        let column = verdict.map_or(Self::REFUSED, condition_index);
        if truth.contains(&AxleTruth::Marginal) {
            self.marginal += 1;
        } else {
            self.counts[condition_index(condition_of(truth))][column] += 1;
        }
        for (axle, t) in truth.into_iter().enumerate() {
            let outcome = verdict.map_or(2, |v| usize::from(degraded_axles(v)[axle]));
            let row = match t {
                AxleTruth::Intact => 0,
                AxleTruth::Worn => 1,
                AxleTruth::Marginal => 2,
            };
            self.axles[axle][row][outcome] += 1;
        }
    }

    /// Counts one log whose truth is a condition of [`CONDITIONS`].
    pub fn add_condition(&mut self, truth: Condition, verdict: Option<Condition>) {
        self.add(condition_truths(truth), verdict);
    }

    /// Every log counted.
    pub fn total(&self) -> usize {
        self.axles[0].iter().flatten().sum()
    }

    /// Logs refused.
    pub fn refused(&self) -> usize {
        self.axles[0].iter().map(|row| row[2]).sum()
    }

    /// Logs judged (not refused).
    pub fn judged(&self) -> usize {
        self.total() - self.refused()
    }

    /// Specificity and sensitivity of axle `axle` (0 front, 1 rear) over the judged logs.
    pub fn axle(&self, axle: usize) -> AxleRates {
        let [intact, worn, _] = self.axles[axle];
        AxleRates {
            specificity: Rate { hits: intact[0], total: intact[0] + intact[1] },
            sensitivity: Rate { hits: worn[1], total: worn[0] + worn[1] },
        }
    }

    /// Marginal axles of judged logs that fail, of the marginal axles of judged logs.
    pub fn marginal_failed(&self, axle: usize) -> Rate {
        let marginal = self.axles[axle][2];
        Rate { hits: marginal[1], total: marginal[0] + marginal[1] }
    }

    /// Judged logs without a marginal axle whose verdict is exactly the axles' true condition.
    pub fn accuracy(&self) -> Rate {
        let judged = self.counts.iter().map(|row| row[..Self::REFUSED].iter().sum::<usize>()).sum();
        Rate { hits: (0..4).map(|i| self.counts[i][i]).sum(), total: judged }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P(X ≥ k)` summed naively, term by term as products (an independent reference for small `n`).
    fn naive_tail_at_least(n: usize, k: usize, p: f64) -> f64 {
        (k..=n)
            .map(|i| {
                let choose = (0..i).fold(1.0, |c, j| c * (n - j) as f64 / (j + 1) as f64);
                choose * p.powi(i as i32) * (1.0 - p).powi((n - i) as i32)
            })
            .sum()
    }

    #[test]
    fn binomial_tails_match_the_naive_sum() {
        for n in [1, 2, 7, 30, 100] {
            for k in 0..=n {
                for p in [1e-3, 0.05, 0.3, 0.5, 0.9, 0.997] {
                    let (got, want) = (binomial_tail_at_least(n, k, p), naive_tail_at_least(n, k, p));
                    assert!((got - want).abs() < 1e-12, "n {n} k {k} p {p}: {got} against {want}");
                }
            }
        }
    }

    #[test]
    fn exact_intervals_match_closed_forms_and_the_tables() {
        let interval = |hits, total| Rate { hits, total }.interval(0.95).unwrap();
        // No misses (or no hits): the ends are closed forms.
        let (lo, hi) = interval(987, 987);
        assert!((lo - 0.025_f64.powf(1.0 / 987.0)).abs() < 1e-12 && hi == 1.0, "{lo} {hi}");
        assert!((lo - 0.996_270).abs() < 1e-6, "{lo}");
        let (lo, hi) = interval(0, 20);
        assert!(lo == 0.0 && (hi - (1.0 - 0.025_f64.powf(1.0 / 20.0))).abs() < 1e-12, "{hi}");
        // The tables' 5 of 10 (0.187–0.813) and 1 of 20 (0.0013–0.2487).
        let (lo, hi) = interval(5, 10);
        assert!((lo - 0.187_086).abs() < 1e-6 && (hi - 0.812_914).abs() < 1e-6, "{lo} {hi}");
        let (lo, hi) = interval(1, 20);
        assert!((lo - 0.001_265).abs() < 1e-6 && (hi - 0.248_733).abs() < 1e-6, "{lo} {hi}");
        // Each end is where its tail is 2.5 %, also for large counts, and the share lies between them.
        for (hits, total) in [(995, 996), (944, 968), (28_219, 28_234), (3, 60_000)] {
            let (lo, hi) = interval(hits, total);
            let share = hits as f64 / total as f64;
            assert!(lo < share && share < hi, "{hits}/{total}: {lo}..{hi}");
            assert!((binomial_tail_at_least(total, hits, lo) - 0.025).abs() < 1e-9, "{hits}/{total}");
            assert!((1.0 - binomial_tail_at_least(total, hits + 1, hi) - 0.025).abs() < 1e-9, "{hits}/{total}");
        }
        assert_eq!(Rate { hits: 0, total: 0 }.interval(0.95), None);
        assert_eq!(Rate { hits: 1, total: 2 }.interval(1.0), None);
    }

    #[test]
    fn confusion_rates_from_hand_made_counts() {
        let mut c = Confusion::default();
        // Truth intact: 8 intact, 1 front, 1 refused.
        for _ in 0..8 {
            c.add_condition(Condition::Intact, Some(Condition::Intact));
        }
        c.add_condition(Condition::Intact, Some(Condition::FrontDegraded));
        c.add_condition(Condition::Intact, None);
        // Truth front degraded: 3 right, 2 called intact, 1 called both.
        for _ in 0..3 {
            c.add_condition(Condition::FrontDegraded, Some(Condition::FrontDegraded));
        }
        c.add_condition(Condition::FrontDegraded, Some(Condition::Intact));
        c.add_condition(Condition::FrontDegraded, Some(Condition::Intact));
        c.add_condition(Condition::FrontDegraded, Some(Condition::BothDegraded));
        // Truth rear degraded: 4 right, 1 called front.
        for _ in 0..4 {
            c.add_condition(Condition::RearDegraded, Some(Condition::RearDegraded));
        }
        c.add_condition(Condition::RearDegraded, Some(Condition::FrontDegraded));
        // Truth both degraded: 2 right, 1 refused.
        c.add_condition(Condition::BothDegraded, Some(Condition::BothDegraded));
        c.add_condition(Condition::BothDegraded, Some(Condition::BothDegraded));
        c.add_condition(Condition::BothDegraded, None);

        assert_eq!(c.counts[0], [8, 1, 0, 0, 1]);
        assert_eq!(c.counts[1], [2, 3, 0, 1, 0]);
        assert_eq!(c.counts[2], [0, 1, 4, 0, 0]);
        assert_eq!(c.counts[3], [0, 0, 0, 2, 1]);
        assert_eq!((c.total(), c.refused(), c.judged()), (24, 2, 22));
        // Front axle intact in truth intact (9 judged) and rear degraded (5): passes 8 + 4.
        assert_eq!(c.axle(0).specificity, Rate { hits: 12, total: 14 });
        // Front degraded in front (6) and both (2): fails 3 + 1 + 2.
        assert_eq!(c.axle(0).sensitivity, Rate { hits: 6, total: 8 });
        // Rear intact in intact (9) and front (6): passes 9 + 5 (the "both" verdict fails the rear).
        assert_eq!(c.axle(1).specificity, Rate { hits: 14, total: 15 });
        // Rear degraded in rear (5) and both (2): fails 4 + 2.
        assert_eq!(c.axle(1).sensitivity, Rate { hits: 6, total: 7 });
        assert_eq!(c.accuracy(), Rate { hits: 17, total: 22 });
        assert!((c.accuracy().fraction().unwrap() - 17.0 / 22.0).abs() < 1e-15);
        assert_eq!(Confusion::default().accuracy().fraction(), None);
    }

    #[test]
    fn condition_names_round_trip() {
        for c in CONDITIONS {
            assert_eq!(condition_from_name(c.name()), Some(c));
            assert_eq!(CONDITIONS[condition_index(c)], c);
        }
        assert_eq!(condition_from_name("refused"), None);
    }

    #[test]
    fn cases_depend_on_seed_and_index_only() {
        assert_eq!(random_case(7, 3), random_case(7, 3));
        assert_ne!(random_case(7, 3).vehicle, random_case(7, 4).vehicle);
        assert_ne!(random_case(7, 3).vehicle, random_case(8, 3).vehicle);
        let names = label_columns();
        assert_eq!(names.len(), random_case(5, 9).label_values().len());
        assert_eq!(names[0], "condition");
    }
}

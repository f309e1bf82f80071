//! Estimation rules: from a few concept parameters (mass, wheelbase, tracks, tire size, axle concepts) to a
//! complete [`Vehicle`].
//!
//! Each rule is one function with its source. Figures marked *ours* are engineering estimates of this
//! project, chosen inside the ranges that `reference/facts.md` documents.

use alloc::string::String;

use crate::math::{sqrt, G};
use crate::vehicle::{Axle, AxleConcept, DamperCurve, SpringCurve, Tire, Vehicle};

/// The concept parameters a registry gives per vehicle model (or per parameter class).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Concept {
    /// Unladen mass, kg.
    pub mass_kg: f64,
    /// Wheelbase, m.
    pub wheelbase_m: f64,
    /// Static front axle load share (0..1); 0.56 where unknown (the paper's fleet average).
    pub front_axle_load_share: f64,
    /// Front track, m.
    pub track_front_m: f64,
    /// Rear track, m.
    pub track_rear_m: f64,
    /// Tire section width, m.
    pub tire_width_m: f64,
    /// Tire aspect ratio (section height / width).
    pub tire_aspect_ratio: f64,
    /// Rim diameter, m.
    pub rim_diameter_m: f64,
    /// Front axle concept.
    pub front_concept: AxleConcept,
    /// Rear axle concept.
    pub rear_concept: AxleConcept,
}

/// One estimation level: where in the documented scatter the uncertain figures are taken.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Level {
    /// Vertical body eigenfrequency, Hz (passenger cars: 0.8–1.8 Hz).
    pub body_frequency_hz: f64,
    /// Body damping ratio before the light-vehicle correction (literature: 0.2–0.25).
    pub damping_ratio: f64,
    /// Factor on the width-scaled tire stiffness (measured scatter 216–293 N/mm around 252: 0.86–1.16).
    pub tire_stiffness_factor: f64,
}

impl Level {
    /// Lower end of every range.
    pub const MINIMUM: Level = Level { body_frequency_hz: 0.8, damping_ratio: 0.2, tire_stiffness_factor: 0.86 };
    /// Middle of every range.
    pub const AVERAGE: Level = Level { body_frequency_hz: 1.3, damping_ratio: 0.225, tire_stiffness_factor: 1.0 };
    /// Upper end of every range.
    pub const MAXIMUM: Level = Level { body_frequency_hz: 1.8, damping_ratio: 0.25, tire_stiffness_factor: 1.16 };
}

/// Unladen mass of everything that is not body: the paper's rule "body mass = vehicle mass − 200 kg".
pub const UNSPRUNG_MASS_TOTAL_KG: f64 = 200.0;

/// Share of the unsprung mass on the front axle (*ours*: front corners carry brakes, hubs and drive shafts).
pub const UNSPRUNG_FRONT_SHARE: f64 = 0.55;

/// Body mass from the vehicle mass (paper: mass − 200 kg).
pub fn body_mass_kg(mass_kg: f64) -> f64 {
    mass_kg - UNSPRUNG_MASS_TOTAL_KG
}

/// Centre-of-gravity height from mass: NHTSA straight-line fit for cars (73 vehicles),
/// `h = 5.26e-5·m + 0.470` m (`reference/facts.md`).
pub fn cog_height_m(mass_kg: f64) -> f64 {
    5.26e-5 * mass_kg + 0.470
}

/// Whole-vehicle roll inertia from mass: NHTSA car fit `Ixx = 0.497·m − 181.4` kg·m².
pub fn roll_inertia_kgm2(mass_kg: f64) -> f64 {
    0.497 * mass_kg - 181.4
}

/// Whole-vehicle pitch inertia from mass: NHTSA car fit `Iyy = 3.079·m − 1728.8` kg·m² (R² 0.913).
pub fn pitch_inertia_kgm2(mass_kg: f64) -> f64 {
    3.079 * mass_kg - 1728.8
}

/// Whole-vehicle yaw inertia from mass: NHTSA car fit `Izz = 3.176·m − 1754.2` kg·m² (R² 0.920).
pub fn yaw_inertia_kgm2(mass_kg: f64) -> f64 {
    3.176 * mass_kg - 1754.2
}

/// Tire vertical stiffness scaled with section width from a measured reference: 252 N/mm on a 255 mm tire
/// (`reference/facts.md`), times the level's factor.
pub fn tire_stiffness_n_per_m(width_m: f64, factor: f64) -> f64 {
    252.0e3 * (width_m / 0.255) * factor
}

/// Damping ratio with the light-vehicle correction the paper found necessary: below 1300 kg the ratio rises
/// linearly, by 0.1 at 900 kg (*ours*: the paper does not publish its eq. (25); the measured light cars of
/// `reference/facts.md` have 0.27–0.40).
pub fn damping_ratio(level_ratio: f64, mass_kg: f64) -> f64 {
    let light = ((1300.0 - mass_kg) / 400.0).clamp(0.0, 1.5);
    level_ratio + 0.1 * light
}

/// Spring (wheel) rate per corner from the body frequency, the corner's sprung mass and the tire stiffness:
/// the ride rate `(2πf)²·m_c` is the spring and the tire in series (the paper's eq. (19), with the tire).
pub fn spring_rate_n_per_m(frequency_hz: f64, corner_body_mass_kg: f64, tire_stiffness: f64) -> f64 {
    let omega = 2.0 * core::f64::consts::PI * frequency_hz;
    let ride = omega * omega * corner_body_mass_kg;
    // A ride rate at or above the tire rate has no spring that delivers it: cap at 90 % of the tire rate.
    let ride = ride.min(0.9 * tire_stiffness);
    ride * tire_stiffness / (tire_stiffness - ride)
}

/// Damping figure per corner from the damping ratio: `d = 2·ζ·√(k_ride·m_c)` (the paper's eq. (20)).
pub fn damping_ns_per_m(ratio: f64, frequency_hz: f64, corner_body_mass_kg: f64) -> f64 {
    let omega = 2.0 * core::f64::consts::PI * frequency_hz;
    2.0 * ratio * omega * corner_body_mass_kg
}

/// Converts a whole-vehicle inertia about the vehicle's centre of gravity into the sprung body's, removing
/// the unsprung point masses at distance `lever_m` (parallel-axis theorem); never below 30 % of the input.
pub fn body_inertia_kgm2(total: f64, unsprung_levers: &[(f64, f64)]) -> f64 {
    let removed: f64 = unsprung_levers.iter().map(|(m, r)| m * r * r).sum();
    (total - removed).max(0.3 * total)
}

/// Builds the model's vehicle from concept parameters at one estimation level.
pub fn vehicle(c: &Concept, level: &Level) -> Vehicle {
    let m = c.mass_kg;
    let l = c.wheelbase_m;
    let m_uf = UNSPRUNG_MASS_TOTAL_KG * UNSPRUNG_FRONT_SHARE / 2.0;
    let m_ur = UNSPRUNG_MASS_TOTAL_KG * (1.0 - UNSPRUNG_FRONT_SHARE) / 2.0;
    let m_body = body_mass_kg(m);
    let a = l * (1.0 - c.front_axle_load_share);
    let a_body = (m * a - 2.0 * m_ur * l) / m_body;
    let body_front_share = 1.0 - a_body / l;
    let h = cog_height_m(m);
    let tire_radius = c.rim_diameter_m / 2.0 + c.tire_aspect_ratio * c.tire_width_m;
    let k_tire = tire_stiffness_n_per_m(c.tire_width_m, level.tire_stiffness_factor);
    let zeta = damping_ratio(level.damping_ratio, m);

    let dz = h - tire_radius;
    let pitch = body_inertia_kgm2(
        pitch_inertia_kgm2(m),
        &[(2.0 * m_uf, sqrt(a * a + dz * dz)), (2.0 * m_ur, sqrt((l - a) * (l - a) + dz * dz))],
    );
    let roll = body_inertia_kgm2(
        roll_inertia_kgm2(m),
        &[
            (2.0 * m_uf, sqrt(c.track_front_m * c.track_front_m / 4.0 + dz * dz)),
            (2.0 * m_ur, sqrt(c.track_rear_m * c.track_rear_m / 4.0 + dz * dz)),
        ],
    );

    let axle = |concept: AxleConcept, track: f64, m_u: f64, corner_body: f64| -> Axle {
        let k_spring = spring_rate_n_per_m(level.body_frequency_hz, corner_body, k_tire);
        let static_load = (corner_body + m_u) * G;
        let deflection = static_load / k_tire;
        let front = concept == AxleConcept::MacPherson;
        Axle {
            concept,
            track_m: track,
            unsprung_mass_kg: m_u,
            spring_rate_n_per_m: k_spring,
            spring: SpringCurve::default(),
            damping_ns_per_m: damping_ns_per_m(zeta, level.body_frequency_hz, corner_body),
            damper: DamperCurve::default(),
            // Ours: inside the envelope's 40–250 N per corner; struts carry more friction.
            friction_n: if front { 120.0 } else { 80.0 },
            friction_presliding_m: 0.5e-3,
            // Ours, after Deubel & Prokop: +4 % of the horizontal wheel force.
            friction_horizontal_gain: if front { 0.04 } else { 0.0 },
            anti_roll_bar_n_per_m: 0.0,
            tire: Tire {
                width_m: c.tire_width_m,
                radius_m: tire_radius,
                vertical_stiffness_n_per_m: k_tire,
                vertical_damping_ns_per_m: 150.0,
                // 60 % of the chord of the ring deflected by the static load.
                contact_length_m: 0.6 * 2.0 * sqrt(2.0 * tire_radius * deflection),
            },
        }
    };
    let mut front = axle(c.front_concept, c.track_front_m, m_uf, m_body * body_front_share / 2.0);
    let mut rear = axle(c.rear_concept, c.track_rear_m, m_ur, m_body * (1.0 - body_front_share) / 2.0);
    // Ours: anti-roll bars at 40 % (front) and 20 % (rear) of the spring rate.
    front.anti_roll_bar_n_per_m = 0.4 * front.spring_rate_n_per_m;
    rear.anti_roll_bar_n_per_m = 0.2 * rear.spring_rate_n_per_m;

    Vehicle {
        name: String::new(),
        mass_kg: m,
        wheelbase_m: l,
        front_axle_load_share: c.front_axle_load_share,
        cog_height_m: h,
        body_pitch_inertia_kgm2: pitch,
        body_roll_inertia_kgm2: roll,
        yaw_inertia_kgm2: yaw_inertia_kgm2(m).max(100.0),
        front,
        rear,
        driver_mass_kg: 75.0,
        // Driver's hip point about 1.25 m behind the front axle, on the left (left-hand drive).
        driver_position_m: [a_body - 1.25, 0.37],
        // Floor behind the driver's seat: 66 % of the wheelbase behind the front axle, 0.25 m above ground.
        sensor_position_m: [a_body - 0.66 * l, 0.37, 0.25 - h],
    }
}

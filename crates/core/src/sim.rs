//! Simulating one slow bump crossing and recording what the box measures.
//!
//! Fixed-step classical RK4 on the model's fixed-size state, with no allocation inside a step. The step is
//! `Scenario::step_s` (default [`DEFAULT_STEP_S`], chosen by the step accuracy study in `docs/method.md`). Reversals of a
//! corner's suspension velocity, where the Dahl friction changes branch, are located inside the step from a
//! cubic Hermite interpolant of the deflection rate, and the step is split there, so the friction does not
//! cost RK4 its order.

use alloc::vec::Vec;

use crate::error::{in_range, positive, Error, Result};
use crate::math::{cos, sin, G};
use crate::model::{CornerForces, FrictionBranch, Model, RoadInput, DOF, STATE};
use crate::road::{Bump, EffectiveRoad, RingEnvelope};
use crate::sample::{Sample, SAMPLE_RATE_HZ};
use crate::sensor::{SensorModel, SensorState};
use crate::vehicle::Vehicle;

/// Default integration step, s (see the step accuracy study in `docs/method.md`).
pub const DEFAULT_STEP_S: f64 = 5.0e-3;

/// A deflection rate below which a sign change is not treated as a reversal, m/s. Below it the suspension
/// moves by micrometres per step, three orders below the pre-sliding displacement, so staying on the branch
/// is indistinguishable; it spares the integrator hundreds of step splits in the decaying tail.
const REVERSAL_DEADBAND_MPS: f64 = 1e-6;

/// The manoeuvre: how the vehicle meets the bump.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields, default))]
pub struct Scenario {
    /// Constant driving speed, km/h.
    pub speed_kmh: f64,
    /// Angle between the vehicle's axis and the bump's crest, degrees (90 = square on). Below 90 the left
    /// wheels reach the bump first.
    pub angle_deg: f64,
    /// The bump.
    pub bump: Bump,
    /// Damper state per corner `[FL, FR, RL, RR]`: 1 intact, 0 oil-empty (friction stays), between: partial.
    pub damper_state: [f64; 4],
    /// Time from the start of the log to the front axle reaching the bump, s.
    pub approach_s: f64,
    /// Log length, s; 0 = automatic (at least 8 s, and 3 s after the rear axle has left the bump).
    pub duration_s: f64,
    /// Integration step, s; must divide the 10 ms sample interval.
    pub step_s: f64,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            speed_kmh: 8.7,
            angle_deg: 90.0,
            bump: Bump::default(),
            damper_state: [1.0; 4],
            approach_s: 1.5,
            duration_s: 0.0,
            step_s: DEFAULT_STEP_S,
        }
    }
}

impl Scenario {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending field.
    pub fn validate(&self) -> Result<()> {
        in_range("speed_kmh", self.speed_kmh, 0.5, 60.0, "must be between 0.5 and 60 km/h")?;
        in_range("angle_deg", self.angle_deg, 30.0, 150.0, "must be between 30 and 150 degrees")?;
        self.bump.validate()?;
        in_range("approach_s", self.approach_s, 0.2, 30.0, "must be between 0.2 and 30 s")?;
        in_range("duration_s", self.duration_s, 0.0, 600.0, "must be between 0 (automatic) and 600 s")?;
        positive("step_s", self.step_s)?;
        let per_sample = 1.0 / (SAMPLE_RATE_HZ * self.step_s);
        if (per_sample - crate::math::round(per_sample)).abs() > 1e-9 || per_sample < 1.0 {
            return Err(Error::InvalidParameter {
                name: "step_s".into(),
                value: self.step_s,
                reason: "must divide the 10 ms sample interval (e.g. 0.005, 0.0025, 0.001)",
            });
        }
        Ok(())
    }

    /// Speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed_kmh / 3.6
    }
}

/// What really happened, for tests and validation labels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Truth {
    /// Time the front wheel centres (mean of left and right) are above the bump's leading edge, s.
    pub front_axle_at_bump_s: f64,
    /// The same for the rear axle, s.
    pub rear_axle_at_bump_s: f64,
    /// Time the rear wheel centres leave the bump's trailing edge, s.
    pub rear_axle_off_bump_s: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
}

/// The rigid-ring envelopes of the last set-ups, reused while the bump, the crossing angle and the tire
/// radius stay the same: a sweep sets up many crossings of one tire size (the levels change the load and so
/// the contact patch, not the radius), and the envelope is most of a set-up.
#[derive(Clone, Debug, Default)]
pub struct RoadCache {
    rings: Vec<(RoadKey, RingEnvelope)>,
    /// The last pair of roads with their contact lengths (the damper cases of one level share them).
    last: Option<([RoadKey; 2], [f64; 2], [EffectiveRoad; 2])>,
}

#[derive(Clone, Debug, PartialEq)]
struct RoadKey {
    bump: Bump,
    angle_deg: f64,
    radius_m: f64,
    half_patch_m: f64,
}

/// Envelopes kept (front and rear tire sizes of one vehicle, with room to spare).
const CACHED_RINGS: usize = 4;

impl RoadCache {
    fn ring(&mut self, bump: &Bump, angle_deg: f64, radius_m: f64, contact_length_m: f64) -> &RingEnvelope {
        // Rings are laid out for a patch up to the default allowance; a longer one is a key of its own.
        let half_patch_m = if contact_length_m / 2.0 > 0.15 { contact_length_m / 2.0 } else { 0.0 };
        let key = RoadKey { bump: bump.clone(), angle_deg, radius_m, half_patch_m };
        if let Some(at) = self.rings.iter().position(|(k, _)| *k == key) {
            return &self.rings[at].1;
        }
        if self.rings.len() == CACHED_RINGS {
            self.rings.remove(0);
        }
        let ring = RingEnvelope::new(bump, radius_m, angle_deg, contact_length_m / 2.0);
        self.rings.push((key, ring));
        &self.rings[self.rings.len() - 1].1
    }

    /// The roads of the front and rear tires of `vehicle` for `scenario`, from cached envelopes.
    fn roads(&mut self, vehicle: &Vehicle, scenario: &Scenario) -> [EffectiveRoad; 2] {
        let (front, rear) = (&vehicle.front.tire, &vehicle.rear.tire);
        let (bump, angle) = (&scenario.bump, scenario.angle_deg);
        let key = |radius_m: f64, contact: f64| RoadKey {
            bump: bump.clone(),
            angle_deg: angle,
            radius_m,
            half_patch_m: if contact / 2.0 > 0.15 { contact / 2.0 } else { 0.0 },
        };
        let keys = [key(front.radius_m, front.contact_length_m), key(rear.radius_m, rear.contact_length_m)];
        let contacts = [front.contact_length_m, rear.contact_length_m];
        if let Some((k, c, roads)) = &self.last {
            if *k == keys && *c == contacts {
                return roads.clone();
            }
        }
        let f = EffectiveRoad::from_ring(
            self.ring(bump, angle, front.radius_m, front.contact_length_m),
            front.contact_length_m,
        );
        let r = EffectiveRoad::from_ring(
            self.ring(bump, angle, rear.radius_m, rear.contact_length_m),
            rear.contact_length_m,
        );
        self.last = Some((keys, contacts, [f.clone(), r.clone()]));
        [f, r]
    }
}

/// A set-up crossing, ready to run any number of times (each run gives the same result).
#[derive(Clone, Debug)]
pub struct Simulation {
    model: Model,
    roads: [EffectiveRoad; 2],
    /// Distance of each wheel centre to the bump's leading edge at t = 0, along the path, m.
    start_distance: [f64; 4],
    speed: f64,
    step: f64,
    substeps: usize,
    samples: usize,
    equilibrium: [f64; STATE],
    truth: Truth,
    sensor: SensorModel,
}

/// The state of the simulation at one output instant, for observers.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// The recorded (possibly distorted) sample.
    pub sample: Sample,
    /// The model state.
    pub state: &'a [f64; STATE],
    /// Corner forces at this instant.
    pub forces: &'a CornerForces,
    /// The friction branches.
    pub branches: &'a [FrictionBranch; 4],
}

impl Simulation {
    /// Sets up a crossing: checks the inputs, tabulates the effective road, solves the static equilibrium.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad inputs, [`Error::NoEquilibrium`] if the vehicle cannot stand.
    pub fn new(vehicle: &Vehicle, scenario: &Scenario, sensor: &SensorModel) -> Result<Self> {
        Self::with_road_cache(vehicle, scenario, sensor, &mut RoadCache::default())
    }

    /// As [`Simulation::new`], but takes the effective roads from `cache` when its last set-up had the same
    /// bump, angle and tires (and fills it otherwise). The result is identical to [`Simulation::new`]'s.
    ///
    /// # Errors
    /// As [`Simulation::new`].
    pub fn with_road_cache(
        vehicle: &Vehicle,
        scenario: &Scenario,
        sensor: &SensorModel,
        cache: &mut RoadCache,
    ) -> Result<Self> {
        scenario.validate()?;
        sensor.validate()?;
        let model = Model::new(vehicle, scenario.damper_state)?;
        let equilibrium = model.equilibrium()?;
        let angle = scenario.angle_deg;
        let roads = cache.roads(vehicle, scenario);
        let v = scenario.speed_mps();
        let cot = cos(angle.to_radians()) / sin(angle.to_radians());
        let d_front = v * scenario.approach_s;
        let l = vehicle.wheelbase_m;
        let start_distance = [
            d_front - vehicle.front.track_m / 2.0 * cot,
            d_front + vehicle.front.track_m / 2.0 * cot,
            d_front + l - vehicle.rear.track_m / 2.0 * cot,
            d_front + l + vehicle.rear.track_m / 2.0 * cot,
        ];
        let span = scenario.bump.span_m() / sin(angle.to_radians());
        let truth = Truth {
            front_axle_at_bump_s: scenario.approach_s,
            rear_axle_at_bump_s: scenario.approach_s + l / v,
            rear_axle_off_bump_s: scenario.approach_s + (l + span) / v,
            speed_mps: v,
        };
        let duration =
            if scenario.duration_s > 0.0 { scenario.duration_s } else { (truth.rear_axle_off_bump_s + 3.0).max(8.0) };
        let samples = crate::math::floor(duration * SAMPLE_RATE_HZ) as usize + 1;
        let substeps = crate::math::round(1.0 / (SAMPLE_RATE_HZ * scenario.step_s)) as usize;
        Ok(Self {
            model,
            roads,
            start_distance,
            speed: v,
            step: scenario.step_s,
            substeps,
            samples,
            equilibrium,
            truth,
            sensor: *sensor,
        })
    }

    /// Number of samples a run produces.
    pub fn len(&self) -> usize {
        self.samples
    }

    /// Whether a run produces no samples (never: a run has at least the initial sample).
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// When the axles reach and leave the bump.
    pub fn truth(&self) -> Truth {
        self.truth
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The static equilibrium state the crossing starts from.
    pub fn equilibrium(&self) -> &[f64; STATE] {
        &self.equilibrium
    }

    /// Runs the crossing into `out` (which must hold [`Simulation::len`] samples); returns the count.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`], or [`Error::Diverged`] if the state becomes non-finite.
    pub fn run(&self, out: &mut [Sample]) -> Result<usize> {
        if out.len() < self.samples {
            return Err(Error::BufferTooSmall { needed: self.samples, got: out.len() });
        }
        let mut k = 0;
        self.run_observed(self.equilibrium, |o| {
            out[k] = o.sample;
            k += 1;
        })?;
        Ok(k)
    }

    /// Runs the crossing and returns the samples in a new vector.
    ///
    /// # Errors
    /// As [`Simulation::run`].
    pub fn run_to_vec(&self) -> Result<Vec<Sample>> {
        let mut v = alloc::vec![Sample::default(); self.samples];
        self.run(&mut v)?;
        Ok(v)
    }

    /// The effective roads of the front and the rear tires.
    pub fn roads(&self) -> &[EffectiveRoad; 2] {
        &self.roads
    }

    /// Distance of each wheel centre (FL, FR, RL, RR) to the bump's leading edge at t = 0, along the path, m:
    /// corner `i` reads `roads()[i / 2]` at `speed · t − start_distances()[i]`.
    pub fn start_distances(&self) -> [f64; 4] {
        self.start_distance
    }

    /// Road input at time `t` for every corner, as the integrator sees it.
    pub fn road_input(&self, t: f64) -> [RoadInput; 4] {
        self.road(t)
    }

    /// Road input at time `t` for every corner.
    #[inline(always)]
    fn road(&self, t: f64) -> [RoadInput; 4] {
        let mut input = [RoadInput::default(); 4];
        for (i, r) in input.iter_mut().enumerate() {
            let (z, slope) = self.roads[i / 2].sample(self.speed * t - self.start_distance[i]);
            *r = RoadInput { z, dz: slope * self.speed, slope };
        }
        input
    }

    /// Runs from `initial` (normally the equilibrium) and calls `observe` at every output instant.
    ///
    /// # Errors
    /// [`Error::Diverged`] if the state becomes non-finite.
    pub fn run_observed(&self, initial: [f64; STATE], mut observe: impl FnMut(&Observation<'_>)) -> Result<()> {
        let model = &self.model;
        let mut sensor: SensorState = self.sensor.start();
        let mut y = initial;
        let (d0, _) = model.deflections(&y);
        let mut branches: [FrictionBranch; 4] =
            core::array::from_fn(|i| FrictionBranch { direction: 1.0, d_r: d0[i], zeta_r: 0.0 });
        let mut t = 0.0;
        let mut k1 = [0.0; STATE];
        let mut forces = model.derivative(&y, &self.road(t), &branches, &mut k1);
        let dt_sample = 1.0 / SAMPLE_RATE_HZ;
        for n in 0..self.samples {
            let sample = crate::sensor::apply_in_vectors(&mut sensor, &self.measure(n as f64 * dt_sample, &y, &k1));
            observe(&Observation { sample, state: &y, forces: &forces, branches: &branches });
            if n + 1 == self.samples {
                break;
            }
            for s in 0..self.substeps {
                let t_end = n as f64 * dt_sample + (s + 1) as f64 * self.step;
                forces = advance_in_vectors(self, &mut t, t_end, &mut y, &mut k1, &mut branches);
                if !y.iter().all(|v| v.is_finite()) {
                    return Err(Error::Diverged { t });
                }
            }
        }
        Ok(())
    }

    /// One RK4 step of length `h` from `(t, y)` with `k1 = f(t, y)` and the road at `t + h` given.
    #[inline(always)]
    fn rk4(
        &self,
        t: f64,
        y: &[f64; STATE],
        h: f64,
        k1: &[f64; STATE],
        br: &[FrictionBranch; 4],
        road_at_end: &[RoadInput; 4],
    ) -> [f64; STATE] {
        let model = &self.model;
        let mut tmp = [0.0; STATE];
        let mut k2 = [0.0; STATE];
        let mut k3 = [0.0; STATE];
        let mut k4 = [0.0; STATE];
        let mid = self.road(t + 0.5 * h);
        for i in 0..STATE {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        model.derivative_only(&tmp, &mid, br, &mut k2);
        for i in 0..STATE {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        model.derivative_only(&tmp, &mid, br, &mut k3);
        for i in 0..STATE {
            tmp[i] = y[i] + h * k3[i];
        }
        model.derivative_only(&tmp, road_at_end, br, &mut k4);
        let mut out = [0.0; STATE];
        for i in 0..STATE {
            out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        out
    }

    /// Advances `(t, y)` to `t_end`, splitting at friction reversals; keeps `k1 = f(t, y)` current.
    #[inline(always)]
    fn advance(
        &self,
        t: &mut f64,
        t_end: f64,
        y: &mut [f64; STATE],
        k1: &mut [f64; STATE],
        br: &mut [FrictionBranch; 4],
    ) -> CornerForces {
        let model = &self.model;
        for _attempt in 0..16 {
            let h = t_end - *t;
            // The step's end as RK4 reaches it, t + h, is t_end itself but for rounding (almost always): then
            // the road there is read once.
            let at_end = self.road(t_end);
            let y1 = if *t + h == t_end {
                self.rk4(*t, y, h, k1, br, &at_end)
            } else {
                self.rk4(*t, y, h, k1, br, &self.road(*t + h))
            };
            let mut k_end = [0.0; STATE];
            let forces = model.derivative(&y1, &at_end, br, &mut k_end);
            // Earliest corner whose deflection rate changed sign against its friction branch.
            let (_, v0) = model.deflections(y);
            let a0 = model.deflection_acceleration(k1);
            let v1 = forces.deflection_rate;
            let a1 = model.deflection_acceleration(&k_end);
            let mut first: Option<(usize, f64)> = None;
            for i in 0..4 {
                let s = br[i].direction;
                if v1[i] * s < -REVERSAL_DEADBAND_MPS {
                    let tau = reversal_fraction(v0[i], a0[i] * h, v1[i], a1[i] * h, s);
                    if first.is_none_or(|(_, f)| tau < f) {
                        first = Some((i, tau));
                    }
                }
            }
            let Some((corner, tau)) = first else {
                *t = t_end;
                *y = y1;
                *k1 = k_end;
                return forces;
            };
            let road_now = if tau * h > 1e-9 {
                // Re-integrate up to the reversal on the old branch: interpolating the rejected step instead
                // would carry the wrong branch's force beyond the reversal and cost a whole order.
                let at_reversal = self.road(*t + tau * h);
                *y = self.rk4(*t, y, tau * h, k1, br, &at_reversal);
                *t += tau * h;
                at_reversal
            } else {
                self.road(*t)
            };
            let (d, _) = model.deflections(y);
            let c = &model.corners[corner];
            br[corner] = FrictionBranch {
                direction: -br[corner].direction,
                d_r: d[corner],
                zeta_r: br[corner].zeta(d[corner], c.presliding),
            };
            model.derivative_only(y, &road_now, br, k1);
        }
        // Pathological chatter: accept the step as it is.
        let h = t_end - *t;
        *y = self.rk4(*t, y, h, k1, br, &self.road(*t + h));
        *t = t_end;
        model.derivative(y, &self.road(*t), br, k1)
    }

    /// What a perfect box at the sensor position measures, from the state and its derivative.
    fn measure(&self, t: f64, y: &[f64; STATE], dy: &[f64; STATE]) -> Sample {
        let [rx, ry, rz] = self.model.sensor;
        let (th, ph) = (y[1], y[2]);
        let (wth, wph) = (y[DOF + 1], y[DOF + 2]);
        let (ath, aph) = (dy[DOF + 1], dy[DOF + 2]);
        let w2 = wth * wth + wph * wph;
        let wr = wph * rx + wth * ry;
        // Point acceleration (world axes, small angles): heave + α×r + ω×(ω×r).
        let ax = ath * rz + wph * wr - rx * w2;
        let ay = -aph * rz + wth * wr - ry * w2;
        let az = dy[DOF] + aph * ry - ath * rx - rz * w2;
        // Specific force in body axes: acceleration minus gravity, gravity rotated exactly.
        Sample {
            t,
            ax: ax - G * sin(th),
            ay: ay + G * cos(th) * sin(ph),
            az: az + G * cos(th) * cos(ph),
            wx: wph,
            wy: wth,
            wz: 0.0,
        }
    }
}

crate::vector::dispatch! {
    /// [`Simulation::advance`], compiled for the processor's vector width (the same bits on either path).
    fn advance_in_vectors(
        simulation: &Simulation,
        t: &mut f64,
        t_end: f64,
        y: &mut [f64; STATE],
        k1: &mut [f64; STATE],
        branches: &mut [FrictionBranch; 4],
    ) -> CornerForces {
        simulation.advance(t, t_end, y, k1, branches)
    }
}

/// Cubic Hermite basis at fraction `u`: weights of `v0`, `h·a0`, `v1`, `h·a1`.
#[inline]
fn hermite_weights(u: f64) -> (f64, f64, f64, f64) {
    let u2 = u * u;
    let u3 = u2 * u;
    (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2)
}

/// Fraction of the step at which a cubic Hermite interpolant of the deflection rate (values `v0`, `v1`,
/// scaled slopes `m0`, `m1`) first crosses zero against direction `s`.
fn reversal_fraction(v0: f64, m0: f64, v1: f64, m1: f64, s: f64) -> f64 {
    if v0 * s <= 0.0 {
        return 0.0;
    }
    let p = |u: f64| {
        let (w0, w1, w2, w3) = hermite_weights(u);
        w0 * v0 + w1 * m0 + w2 * v1 + w3 * m1
    };
    // The interpolant may cross more than once; find the first crossing on a coarse grid, then bisect.
    let mut lo = 0.0;
    let mut hi = 1.0;
    for k in 1..=8 {
        let u = f64::from(k) / 8.0;
        if p(u) * s <= 0.0 {
            hi = u;
            break;
        }
        lo = u;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if p(mid) * s > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
/// The damper condition presets by name, per corner `[FL, FR, RL, RR]` (1 intact, 0 oil-empty): what
/// `vdamp simulate --condition`, Python's `simulate(condition=...)` and the sensitivity study take.
pub const DAMPER_PRESETS: [(&str, [f64; 4]); 8] = [
    ("intact", [1.0; 4]),
    ("front_degraded", [0.0, 0.0, 1.0, 1.0]),
    ("rear_degraded", [1.0, 1.0, 0.0, 0.0]),
    ("both_degraded", [0.0; 4]),
    ("fl_degraded", [0.0, 1.0, 1.0, 1.0]),
    ("fr_degraded", [1.0, 0.0, 1.0, 1.0]),
    ("rl_degraded", [1.0, 1.0, 0.0, 1.0]),
    ("rr_degraded", [1.0, 1.0, 1.0, 0.0]),
];

/// The damper state of the preset `name`, if there is one.
pub fn damper_preset(name: &str) -> Option<[f64; 4]> {
    DAMPER_PRESETS.iter().find(|(preset, _)| *preset == name).map(|(_, state)| *state)
}

/// The log of a simulated crossing, with the header keys every simulated log carries: the condition, the
/// speed and angle, the box (`sensor`) and the true instants the axles reach the bump.
pub fn simulated_log(
    vehicle: &Vehicle,
    samples: Vec<Sample>,
    truth: &Truth,
    condition: alloc::string::String,
    scenario: &Scenario,
    sensor: alloc::string::String,
) -> crate::log::Log {
    let name = if vehicle.name.is_empty() { None } else { Some(vehicle.name.clone()) };
    let mut log = crate::log::Log::from_samples(samples, Some(vehicle.wheelbase_m), name);
    log.meta.extra = alloc::vec![
        ("condition".into(), condition),
        ("speed_kmh".into(), alloc::format!("{}", scenario.speed_kmh)),
        ("angle_deg".into(), alloc::format!("{}", scenario.angle_deg)),
        ("sensor".into(), sensor),
        ("truth_front_axle_at_bump_s".into(), alloc::format!("{:.4}", truth.front_axle_at_bump_s)),
        ("truth_rear_axle_at_bump_s".into(), alloc::format!("{:.4}", truth.rear_axle_at_bump_s)),
    ];
    log
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_vector_widths_simulate_with_the_same_bits() {
        let vehicle = crate::estimate::passat_b8();
        let cases = [
            Scenario::default(),
            Scenario { damper_state: [0.0, 0.0, 1.0, 1.0], speed_kmh: 14.0, ..Scenario::default() },
            Scenario { damper_state: [1.0, 0.4, 0.0, 1.0], angle_deg: 80.0, speed_kmh: 5.0, ..Scenario::default() },
            Scenario {
                bump: Bump { height_m: 0.12, ..Bump::default() },
                damper_state: [0.0; 4],
                ..Scenario::default()
            },
        ];
        for (i, scenario) in cases.iter().enumerate() {
            let sim = Simulation::new(&vehicle, scenario, &SensorModel::envelope(i as u64)).unwrap();
            let run = |baseline_only: bool| {
                crate::vector::set_baseline_only(baseline_only);
                let samples = sim.run_to_vec().unwrap();
                crate::vector::set_baseline_only(false);
                samples.iter().flat_map(Sample::channels).map(f64::to_bits).collect::<Vec<u64>>()
            };
            // (On a processor without AVX2 both runs take the baseline path.)
            assert_eq!(run(true), run(false), "case {i}");
        }
    }
}

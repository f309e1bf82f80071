//! The five-mass full-vehicle model: body heave, pitch and roll, four wheels vertical.
//!
//! Generalised coordinates `q = [z, θ, φ, z_FL, z_FR, z_RL, z_RR]` measured from the design position:
//! `z` up at the body's centre of gravity (with the driver), `θ` pitch (positive nose down, ISO 8855 about
//! +y), `φ` roll (positive left side up), `z_i` the wheel centres. Small body angles: the attachment point of
//! corner `i` moves by `z − x_i·θ + y_i·φ`. Suspension deflection `d_i = z_i − (z − x_i·θ + y_i·φ)` is
//! positive in compression; every suspension force is positive when it pushes body and wheel apart.
//!
//! Per corner: progressive spring with bump and rebound stops, asymmetric degressive damper scaled by the
//! corner's damper state, Dahl friction, anti-roll bar, and a tire that cannot pull (lift-off).
//!
//! The Dahl friction is written in the suspension deflection, not in time: between two reversals of the
//! suspension velocity the normalised friction state is the closed-form solution
//! `ζ(d) = s + (ζ_r − s)·exp(−s·(d − d_r)/x₀)` of `dζ/dd = (1 − ζ·s)/x₀` (`s` the direction of motion,
//! `(d_r, ζ_r)` the state at the last reversal). That is Dahl's model exactly, but without its stiff
//! time-domain eigenvalue `−|v|/x₀`, so explicit RK4 runs at a step set by the mechanics, not by the friction.
//! The simulator locates reversals inside a step and restarts the branch there.

use crate::error::{Error, Result};
use crate::math::{exp, sqrt, G};
use crate::vehicle::{Axle, Vehicle};

/// Number of generalised coordinates.
pub const DOF: usize = 7;
/// State length: coordinates then velocities.
pub const STATE: usize = 2 * DOF;

/// Corner order everywhere in the crate: front left, front right, rear left, rear right.
pub const CORNERS: [&str; 4] = ["FL", "FR", "RL", "RR"];

/// Per-corner constants, precomputed at set-up.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corner {
    /// Position of the attachment relative to the laden body's centre of gravity.
    pub x: f64,
    pub y: f64,
    pub m_u: f64,
    pub inv_m_u: f64,
    pub preload: f64,
    pub k: f64,
    /// `p / (3·d_p²)`.
    pub prog: f64,
    pub bump_clear: f64,
    pub rebound_clear: f64,
    pub stop_c3: f64,
    /// Damper: slope at zero (already normalised and scaled by the damping figure).
    pub c0: f64,
    pub comp_knee: f64,
    pub comp_beta: f64,
    pub reb_knee: f64,
    pub reb_beta: f64,
    pub reb_gain: f64,
    pub inv_comp_knee: f64,
    pub inv_reb_knee: f64,
    pub friction: f64,
    pub presliding: f64,
    pub inv_presliding: f64,
    pub friction_gain: f64,
    pub k_arb: f64,
    pub k_t: f64,
    pub c_t: f64,
    /// Tire deflection at the design position.
    pub tire_preload_deflection: f64,
}

/// The Dahl friction branch of one corner: direction, and deflection/state at the last reversal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionBranch {
    /// Direction of the suspension motion on this branch: +1 compression, −1 extension.
    pub direction: f64,
    /// Deflection at the last reversal, m.
    pub d_r: f64,
    /// Normalised friction state at the last reversal (−1..1).
    pub zeta_r: f64,
}

impl FrictionBranch {
    /// Normalised friction state at deflection `d`.
    #[inline]
    pub fn zeta(&self, d: f64, presliding: f64) -> f64 {
        self.zeta_scaled(d, 1.0 / presliding)
    }

    #[inline(always)]
    fn zeta_scaled(&self, d: f64, inv_presliding: f64) -> f64 {
        let s = self.direction;
        let arg = -s * (d - self.d_r) * inv_presliding;
        // Far along the branch the state has saturated; exp would return 0 at 1e-16 relative anyway.
        if arg < -37.0 {
            return s;
        }
        let z = s + (self.zeta_r - s) * exp(arg);
        z.clamp(-1.0, 1.0)
    }
}

/// Road input at one corner: effective height, its time derivative, and the road slope.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RoadInput {
    /// Effective road height under the wheel, m.
    pub z: f64,
    /// Its time derivative, m/s.
    pub dz: f64,
    /// Slope of the effective road along the path (for the horizontal wheel force).
    pub slope: f64,
}

/// Forces at the four corners, for output and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerForces {
    /// Tire vertical force (≥ 0), N.
    pub tire: [f64; 4],
    /// Total suspension force between body and wheel (compression positive), N.
    pub suspension: [f64; 4],
    /// Friction part of it, N.
    pub friction: [f64; 4],
    /// Suspension deflection from design (compression positive), m.
    pub deflection: [f64; 4],
    /// Suspension deflection velocity, m/s.
    pub deflection_rate: [f64; 4],
}

/// Energy split of a state (flat road), J. Gravity is measured from the design position.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy of body and wheels.
    pub kinetic: f64,
    /// Gravity, springs, stops, anti-roll bars, tires.
    pub potential: f64,
    /// Energy stored in the Dahl friction's pre-sliding deflection.
    pub friction: f64,
}

impl Energy {
    /// Sum of all parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.friction
    }
}

/// The model, set up for one vehicle and one damper state.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) corners: [Corner; 4],
    pub(crate) mass: f64,
    pub(crate) i_pitch: f64,
    pub(crate) i_roll: f64,
    inv_mass: f64,
    inv_i_pitch: f64,
    inv_i_roll: f64,
    /// Box position relative to the laden body's centre of gravity.
    pub(crate) sensor: [f64; 3],
    damper_state: [f64; 4],
    /// The corners' constants laid out corner by corner in lanes, for the derivative.
    lanes: Lanes,
}

/// The corners' constants as one array per quantity, so that the derivative computes the four corners side by
/// side in vector registers; each lane is the scalar computation of its corner, operation for operation.
#[derive(Clone, Copy, Debug)]
struct Lanes {
    x: [f64; 4],
    y: [f64; 4],
    inv_m_u: [f64; 4],
    preload: [f64; 4],
    k: [f64; 4],
    prog: [f64; 4],
    bump_clear: [f64; 4],
    rebound_clear: [f64; 4],
    stop_c3: [f64; 4],
    /// The damper's slope at zero times the damper state, and for rebound times the rebound gain too
    /// (products in the order the force takes them).
    compression_c0: [f64; 4],
    rebound_c0: [f64; 4],
    comp_knee: [f64; 4],
    comp_beta: [f64; 4],
    inv_comp_knee: [f64; 4],
    reb_knee: [f64; 4],
    reb_beta: [f64; 4],
    inv_reb_knee: [f64; 4],
    friction: [f64; 4],
    inv_presliding: [f64; 4],
    friction_gain: [f64; 4],
    k_arb: [f64; 4],
    k_t: [f64; 4],
    c_t: [f64; 4],
    tire_preload_deflection: [f64; 4],
}

impl Lanes {
    fn of(corners: &[Corner; 4], damper_state: [f64; 4]) -> Self {
        let lane = |f: &dyn Fn(&Corner) -> f64| -> [f64; 4] { core::array::from_fn(|i| f(&corners[i])) };
        Self {
            x: lane(&|c| c.x),
            y: lane(&|c| c.y),
            inv_m_u: lane(&|c| c.inv_m_u),
            preload: lane(&|c| c.preload),
            k: lane(&|c| c.k),
            prog: lane(&|c| c.prog),
            bump_clear: lane(&|c| c.bump_clear),
            rebound_clear: lane(&|c| c.rebound_clear),
            stop_c3: lane(&|c| c.stop_c3),
            compression_c0: core::array::from_fn(|i| damper_state[i] * corners[i].c0),
            rebound_c0: core::array::from_fn(|i| damper_state[i] * corners[i].c0 * corners[i].reb_gain),
            comp_knee: lane(&|c| c.comp_knee),
            comp_beta: lane(&|c| c.comp_beta),
            inv_comp_knee: lane(&|c| c.inv_comp_knee),
            reb_knee: lane(&|c| c.reb_knee),
            reb_beta: lane(&|c| c.reb_beta),
            inv_reb_knee: lane(&|c| c.inv_reb_knee),
            friction: lane(&|c| c.friction),
            inv_presliding: lane(&|c| c.inv_presliding),
            friction_gain: lane(&|c| c.friction_gain),
            k_arb: lane(&|c| c.k_arb),
            k_t: lane(&|c| c.k_t),
            c_t: lane(&|c| c.c_t),
            tire_preload_deflection: lane(&|c| c.tire_preload_deflection),
        }
    }
}

/// `f` of every lane: the compiler turns these fixed four-lane loops into vector instructions.
#[inline(always)]
fn each(f: impl Fn(usize) -> f64) -> [f64; 4] {
    [f(0), f(1), f(2), f(3)]
}

impl Model {
    /// Sets up the model for `vehicle` with per-corner damper states (1 intact, 0 oil-empty).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a vehicle outside its ranges or a damper state outside `[0, 1]`.
    pub fn new(vehicle: &Vehicle, damper_state: [f64; 4]) -> Result<Self> {
        vehicle.validate()?;
        for (i, f) in damper_state.iter().enumerate() {
            if !(f.is_finite() && (0.0..=1.5).contains(f)) {
                return Err(Error::InvalidParameter {
                    name: alloc::format!("damper_state[{}]", CORNERS[i]),
                    value: *f,
                    reason: "must be between 0 (oil-empty) and 1.5 (1 = intact)",
                });
            }
        }
        let l = vehicle.wheelbase_m;
        let m_body = vehicle.body_mass_kg();
        let a_body = vehicle.body_cog_behind_front_axle_m();
        // Laden body: add the driver as a point mass.
        let md = vehicle.driver_mass_kg;
        let [dx, dy] = vehicle.driver_position_m;
        let mass = m_body + md;
        let shift_x = md * dx / mass;
        let shift_y = md * dy / mass;
        let i_pitch =
            vehicle.body_pitch_inertia_kgm2 + m_body * shift_x * shift_x + md * (dx - shift_x) * (dx - shift_x);
        let i_roll = vehicle.body_roll_inertia_kgm2 + m_body * shift_y * shift_y + md * (dy - shift_y) * (dy - shift_y);

        // Spring preloads carry the *unladen* body at design height; the driver makes the car sag, which the
        // equilibrium solver finds.
        let front_body_share = 1.0 - a_body / l;
        let nominal = [front_body_share, front_body_share, 1.0 - front_body_share, 1.0 - front_body_share];
        let mut corners = [Corner::default_zero(); 4];
        for (i, c) in corners.iter_mut().enumerate() {
            let axle: &Axle = if i < 2 { &vehicle.front } else { &vehicle.rear };
            let x_unladen = if i < 2 { a_body } else { a_body - l };
            let y_unladen = if i % 2 == 0 { axle.track_m / 2.0 } else { -axle.track_m / 2.0 };
            let preload = m_body * nominal[i] / 2.0 * G;
            let d = &axle.damper;
            let v_ref = d.reference_speed_mps;
            let norm = (degressive(v_ref, d.compression_knee_mps, d.compression_high_speed_ratio)
                + d.rebound_gain * degressive(v_ref, d.rebound_knee_mps, d.rebound_high_speed_ratio))
                / (2.0 * v_ref);
            *c = Corner {
                x: x_unladen - shift_x,
                y: y_unladen - shift_y,
                m_u: axle.unsprung_mass_kg,
                inv_m_u: 1.0 / axle.unsprung_mass_kg,
                preload,
                k: axle.spring_rate_n_per_m,
                prog: axle.spring.progression
                    / (3.0 * axle.spring.progression_travel_m * axle.spring.progression_travel_m),
                bump_clear: axle.spring.bump_stop_clearance_m,
                rebound_clear: axle.spring.rebound_stop_clearance_m,
                stop_c3: axle.spring.stop_cubic_n_per_m3,
                c0: axle.damping_ns_per_m / norm,
                comp_knee: d.compression_knee_mps,
                comp_beta: d.compression_high_speed_ratio,
                reb_knee: d.rebound_knee_mps,
                reb_beta: d.rebound_high_speed_ratio,
                reb_gain: d.rebound_gain,
                inv_comp_knee: 1.0 / d.compression_knee_mps,
                inv_reb_knee: 1.0 / d.rebound_knee_mps,
                friction: axle.friction_n,
                presliding: axle.friction_presliding_m,
                inv_presliding: 1.0 / axle.friction_presliding_m,
                friction_gain: axle.friction_horizontal_gain,
                k_arb: axle.anti_roll_bar_n_per_m,
                k_t: axle.tire.vertical_stiffness_n_per_m,
                c_t: axle.tire.vertical_damping_ns_per_m,
                tire_preload_deflection: (preload + axle.unsprung_mass_kg * G) / axle.tire.vertical_stiffness_n_per_m,
            };
        }
        let [sx, sy, sz] = vehicle.sensor_position_m;
        Ok(Self {
            corners,
            mass,
            i_pitch,
            i_roll,
            inv_mass: 1.0 / mass,
            inv_i_pitch: 1.0 / i_pitch,
            inv_i_roll: 1.0 / i_roll,
            sensor: [sx - shift_x, sy - shift_y, sz],
            damper_state,
            lanes: Lanes::of(&corners, damper_state),
        })
    }

    /// Laden body mass (body + driver), kg.
    pub fn body_mass(&self) -> f64 {
        self.mass
    }

    /// Laden body pitch and roll inertia about the laden centre of gravity, kg·m².
    pub fn body_inertia(&self) -> (f64, f64) {
        (self.i_pitch, self.i_roll)
    }

    /// Wheel masses, kg.
    pub fn wheel_mass(&self) -> [f64; 4] {
        [self.corners[0].m_u, self.corners[1].m_u, self.corners[2].m_u, self.corners[3].m_u]
    }

    /// Corner attachment positions `[x, y]` relative to the laden body's centre of gravity, m.
    pub fn corner_positions(&self) -> [[f64; 2]; 4] {
        core::array::from_fn(|i| [self.corners[i].x, self.corners[i].y])
    }

    /// Box position relative to the laden body's centre of gravity, m.
    pub fn sensor_position(&self) -> [f64; 3] {
        self.sensor
    }

    /// The damper states this model was built with.
    pub fn damper_state(&self) -> [f64; 4] {
        self.damper_state
    }

    /// Potential energy of the spring of corner `i` at deflection `d` (zero at design).
    fn spring_energy(c: &Corner, d: f64) -> f64 {
        let mut u = c.preload * d + c.k * (d * d / 2.0 + c.prog * d * d * d * d / 4.0);
        let e = d - c.bump_clear;
        if e > 0.0 {
            u += c.stop_c3 * e * e * e * e / 4.0;
        }
        let e = -d - c.rebound_clear;
        if e > 0.0 {
            u += c.stop_c3 * e * e * e * e / 4.0;
        }
        u
    }

    /// Evaluates the forces and the state derivative.
    ///
    /// `y` is the state, `road` the road input per corner, `branch` the friction branches. Writes `dy` and
    /// returns the corner forces.
    #[inline(always)]
    pub fn derivative(
        &self,
        y: &[f64; STATE],
        road: &[RoadInput; 4],
        branch: &[FrictionBranch; 4],
        dy: &mut [f64; STATE],
    ) -> CornerForces {
        let mut out = CornerForces::default();
        self.eval::<true>(y, road, branch, dy, &mut out);
        out
    }

    /// [`Model::derivative`] without the force record: the integrator's inner loop.
    #[inline(always)]
    pub(crate) fn derivative_only(
        &self,
        y: &[f64; STATE],
        road: &[RoadInput; 4],
        branch: &[FrictionBranch; 4],
        dy: &mut [f64; STATE],
    ) {
        let mut unused = CornerForces::default();
        self.eval::<false>(y, road, branch, dy, &mut unused);
    }

    #[inline(always)]
    fn eval<const RECORD: bool>(
        &self,
        y: &[f64; STATE],
        road: &[RoadInput; 4],
        branch: &[FrictionBranch; 4],
        dy: &mut [f64; STATE],
        out: &mut CornerForces,
    ) {
        // Corner by corner in lanes, branch-free: each lane takes the operations of the scalar force laws (the
        // tests' `scalar_derivative`, and `FrictionBranch::zeta`) in their order, a select standing for each
        // branch, so the bits are the scalar ones.
        let c = &self.lanes;
        let (z, th, ph) = (y[0], y[1], y[2]);
        let (vz, vth, vph) = (y[DOF], y[DOF + 1], y[DOF + 2]);
        let defl = each(|i| y[3 + i] - (z - c.x[i] * th + c.y[i] * ph));
        let rate = each(|i| y[DOF + 3 + i] - (vz - c.x[i] * vth + c.y[i] * vph));
        let pen = each(|i| c.tire_preload_deflection[i] + road[i].z - y[3 + i]);
        let tire = each(|i| {
            let pushing = (c.k_t[i] * pen[i] + c.c_t[i] * (road[i].dz - y[DOF + 3 + i])).max(0.0);
            if pen[i] > 0.0 {
                pushing
            } else {
                0.0
            }
        });
        // Horizontal wheel force of a tire on a slope, smoothed at the crest (|s| → √(s²+ε²) − ε).
        let level = each(|i| {
            let slope = road[i].slope;
            let raised = c.friction[i] + c.friction_gain[i] * tire[i] * (sqrt(slope * slope + 1e-6) - 1e-3);
            if c.friction_gain[i] == 0.0 {
                c.friction[i]
            } else {
                raised
            }
        });
        let direction = each(|i| branch[i].direction);
        let arg = each(|i| -direction[i] * (defl[i] - branch[i].d_r) * c.inv_presliding[i]);
        // Far along the branch the state has saturated (exp would return 0 at 1e-16 relative anyway).
        let saturated = |i: usize| arg[i] < -37.0;
        let mut decay = [0.0; 4];
        for i in 0..4 {
            if !saturated(i) {
                decay[i] = exp(arg[i]);
            }
        }
        let zeta = each(|i| {
            let s = direction[i];
            let z = (s + (branch[i].zeta_r - s) * decay[i]).clamp(-1.0, 1.0);
            if saturated(i) {
                s
            } else {
                z
            }
        });
        let friction = each(|i| level[i] * zeta[i]);
        let spring = each(|i| {
            let d = defl[i];
            let f = c.preload[i] + c.k[i] * d * (1.0 + c.prog[i] * d * d);
            let e = d - c.bump_clear[i];
            let f = if e > 0.0 { f + c.stop_c3[i] * e * e * e } else { f };
            let e = -d - c.rebound_clear[i];
            if e > 0.0 {
                f - c.stop_c3[i] * e * e * e
            } else {
                f
            }
        });
        let damper = each(|i| {
            let v = rate[i];
            let compression = v >= 0.0;
            let (c0, knee, inv_knee, beta) = if compression {
                (c.compression_c0[i], c.comp_knee[i], c.inv_comp_knee[i], c.comp_beta[i])
            } else {
                (c.rebound_c0[i], c.reb_knee[i], c.inv_reb_knee[i], c.reb_beta[i])
            };
            c0 * degressive_fast(v, knee, inv_knee, beta)
        });
        let force = each(|i| spring[i] + damper[i] + friction[i] + c.k_arb[i] * (defl[i] - defl[i ^ 1]));
        let mut heave = 0.0;
        let mut pitch = 0.0;
        let mut roll = 0.0;
        for i in 0..4 {
            heave += force[i];
            pitch -= c.x[i] * force[i];
            roll += c.y[i] * force[i];
            dy[3 + i] = y[DOF + 3 + i];
            dy[DOF + 3 + i] = (tire[i] - force[i]) * c.inv_m_u[i] - G;
        }
        dy[0] = vz;
        dy[1] = vth;
        dy[2] = vph;
        dy[DOF] = heave * self.inv_mass - G;
        dy[DOF + 1] = pitch * self.inv_i_pitch;
        dy[DOF + 2] = roll * self.inv_i_roll;
        if RECORD {
            out.tire = tire;
            out.suspension = force;
            out.friction = friction;
            out.deflection = defl;
            out.deflection_rate = rate;
        }
    }

    /// Suspension deflection acceleration of every corner from a state derivative.
    #[inline(always)]
    pub fn deflection_acceleration(&self, dy: &[f64; STATE]) -> [f64; 4] {
        core::array::from_fn(|i| {
            let c = &self.corners[i];
            dy[DOF + 3 + i] - (dy[DOF] - c.x * dy[DOF + 1] + c.y * dy[DOF + 2])
        })
    }

    /// Suspension deflections and deflection rates of a state.
    #[inline(always)]
    pub fn deflections(&self, y: &[f64; STATE]) -> ([f64; 4], [f64; 4]) {
        let d = core::array::from_fn(|i| {
            let c = &self.corners[i];
            y[3 + i] - (y[0] - c.x * y[1] + c.y * y[2])
        });
        let r = core::array::from_fn(|i| {
            let c = &self.corners[i];
            y[DOF + 3 + i] - (y[DOF] - c.x * y[DOF + 1] + c.y * y[DOF + 2])
        });
        (d, r)
    }

    /// Energy of a state on a flat road (for conservation checks).
    pub fn energy(&self, y: &[f64; STATE], branch: &[FrictionBranch; 4]) -> Energy {
        let mut kinetic = 0.5 * self.mass * y[DOF] * y[DOF]
            + 0.5 * self.i_pitch * y[DOF + 1] * y[DOF + 1]
            + 0.5 * self.i_roll * y[DOF + 2] * y[DOF + 2];
        let mut potential = self.mass * G * y[0];
        let mut friction = 0.0;
        let (defl, _) = self.deflections(y);
        for i in 0..4 {
            let c = &self.corners[i];
            kinetic += 0.5 * c.m_u * y[DOF + 3 + i] * y[DOF + 3 + i];
            potential += c.m_u * G * y[3 + i];
            potential += Self::spring_energy(c, defl[i]);
            if i % 2 == 0 {
                let diff = defl[i] - defl[i + 1];
                potential += 0.5 * c.k_arb * diff * diff;
            }
            let pen = c.tire_preload_deflection - y[3 + i];
            if pen > 0.0 {
                potential += 0.5 * c.k_t * pen * pen;
            }
            let zeta = branch[i].zeta(defl[i], c.presliding);
            friction += 0.5 * c.friction * c.presliding * zeta * zeta;
        }
        Energy { kinetic, potential, friction }
    }

    /// Solves the static equilibrium on a flat road (friction relaxed) by Newton's method.
    ///
    /// # Errors
    /// [`Error::NoEquilibrium`] if Newton's method does not converge (e.g. a wheel lifts off).
    pub fn equilibrium(&self) -> Result<[f64; STATE]> {
        let road = [RoadInput::default(); 4];
        let relaxed = [FrictionBranch { direction: 1.0, d_r: 0.0, zeta_r: 0.0 }; 4];
        let corners = self.corners.map(|mut c| {
            c.friction = 0.0;
            c
        });
        let no_friction = Self { corners, lanes: Lanes::of(&corners, self.damper_state), ..self.clone() };
        let residual = |q: &[f64; DOF]| -> [f64; DOF] {
            let mut y = [0.0; STATE];
            y[..DOF].copy_from_slice(q);
            let mut dy = [0.0; STATE];
            no_friction.derivative(&y, &road, &relaxed, &mut dy);
            // Scale accelerations to forces so that all rows weigh alike.
            let mut r = [0.0; DOF];
            r[0] = dy[DOF] * no_friction.mass;
            r[1] = dy[DOF + 1] * no_friction.i_pitch;
            r[2] = dy[DOF + 2] * no_friction.i_roll;
            for i in 0..4 {
                r[3 + i] = dy[DOF + 3 + i] * no_friction.corners[i].m_u;
            }
            r
        };
        let mut q = [0.0; DOF];
        for _ in 0..50 {
            let r = residual(&q);
            let norm = sqrt(r.iter().map(|v| v * v).sum::<f64>());
            if norm < 1e-7 {
                let mut y = [0.0; STATE];
                y[..DOF].copy_from_slice(&q);
                return Ok(y);
            }
            let mut jac = [[0.0; DOF]; DOF];
            for j in 0..DOF {
                let h = 1e-7;
                let mut qp = q;
                qp[j] += h;
                let rp = residual(&qp);
                for i in 0..DOF {
                    jac[i][j] = (rp[i] - r[i]) / h;
                }
            }
            let neg: [f64; DOF] = core::array::from_fn(|i| -r[i]);
            let step = solve_dense(jac, neg).ok_or(Error::NoEquilibrium("singular stiffness matrix"))?;
            for i in 0..DOF {
                q[i] += step[i];
            }
            if q.iter().any(|v| !v.is_finite() || v.abs() > 1.0) {
                return Err(Error::NoEquilibrium("the vehicle does not settle within 1 m of its design height"));
            }
        }
        Err(Error::NoEquilibrium("Newton's method did not converge"))
    }
}

impl Corner {
    const fn default_zero() -> Self {
        Corner {
            x: 0.0,
            y: 0.0,
            m_u: 0.0,
            inv_m_u: 0.0,
            preload: 0.0,
            k: 0.0,
            prog: 0.0,
            bump_clear: 0.0,
            rebound_clear: 0.0,
            stop_c3: 0.0,
            c0: 0.0,
            comp_knee: 1.0,
            comp_beta: 0.0,
            reb_knee: 1.0,
            reb_beta: 0.0,
            reb_gain: 1.0,
            inv_comp_knee: 1.0,
            inv_reb_knee: 1.0,
            friction: 0.0,
            presliding: 1.0,
            inv_presliding: 1.0,
            friction_gain: 0.0,
            k_arb: 0.0,
            k_t: 0.0,
            c_t: 0.0,
            tire_preload_deflection: 0.0,
        }
    }
}

/// The degressive reference shape of one damper direction: unit slope at zero, slope `beta` far above the
/// knee `knee`, with the algebraic sigmoid `u/√(1+u²)` (smooth like `tanh`, a third of its cost).
#[inline]
pub(crate) fn degressive(v: f64, knee: f64, beta: f64) -> f64 {
    degressive_fast(v, knee, 1.0 / knee, beta)
}

#[inline(always)]
fn degressive_fast(v: f64, knee: f64, inv_knee: f64, beta: f64) -> f64 {
    let u = v * inv_knee;
    knee * u / sqrt(1.0 + u * u) * (1.0 - beta) + beta * v
}

/// Gaussian elimination with partial pivoting on a small dense system.
pub(crate) fn solve_dense<const N: usize>(mut a: [[f64; N]; N], b: [f64; N]) -> Option<[f64; N]> {
    solve_rows(&mut a, b)
}

/// [`solve_dense`] on `N` rows held anywhere (a system too large for the stack lives on the heap);
/// overwrites `a`.
pub(crate) fn solve_rows<const N: usize>(a: &mut [[f64; N]], mut b: [f64; N]) -> Option<[f64; N]> {
    if a.len() != N {
        return None;
    }
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..N {
            let f = a[row][col] / a[col][col];
            for k in col..N {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let mut s = b[row];
        for k in row + 1..N {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The derivative corner by corner, each force law a scalar function with its branches: the reference
    /// the lanes must reproduce bit for bit.
    fn scalar_derivative(
        model: &Model,
        y: &[f64; STATE],
        road: &[RoadInput; 4],
        branch: &[FrictionBranch; 4],
    ) -> [f64; STATE] {
        let spring = |c: &Corner, d: f64| {
            let mut f = c.preload + c.k * d * (1.0 + c.prog * d * d);
            let e = d - c.bump_clear;
            if e > 0.0 {
                f += c.stop_c3 * e * e * e;
            }
            let e = -d - c.rebound_clear;
            if e > 0.0 {
                f -= c.stop_c3 * e * e * e;
            }
            f
        };
        let damper = |c: &Corner, state: f64, v: f64| {
            if v >= 0.0 {
                state * c.c0 * degressive_fast(v, c.comp_knee, c.inv_comp_knee, c.comp_beta)
            } else {
                state * c.c0 * c.reb_gain * degressive_fast(v, c.reb_knee, c.inv_reb_knee, c.reb_beta)
            }
        };
        let (defl, rate) = model.deflections(y);
        let mut dy = [0.0; STATE];
        let (mut heave, mut pitch, mut roll) = (0.0, 0.0, 0.0);
        for i in 0..4 {
            let c = &model.corners[i];
            let pen = c.tire_preload_deflection + road[i].z - y[3 + i];
            let tire = if pen > 0.0 { (c.k_t * pen + c.c_t * (road[i].dz - y[DOF + 3 + i])).max(0.0) } else { 0.0 };
            let mut level = c.friction;
            if c.friction_gain != 0.0 {
                let slope = road[i].slope;
                level += c.friction_gain * tire * (sqrt(slope * slope + 1e-6) - 1e-3);
            }
            let friction = level * branch[i].zeta_scaled(defl[i], c.inv_presliding);
            let arb = c.k_arb * (defl[i] - defl[i ^ 1]);
            let f = spring(c, defl[i]) + damper(c, model.damper_state[i], rate[i]) + friction + arb;
            heave += f;
            pitch -= c.x * f;
            roll += c.y * f;
            dy[3 + i] = y[DOF + 3 + i];
            dy[DOF + 3 + i] = (tire - f) * c.inv_m_u - G;
        }
        dy[..3].copy_from_slice(&y[DOF..DOF + 3]);
        dy[DOF] = heave * model.inv_mass - G;
        dy[DOF + 1] = pitch * model.inv_i_pitch;
        dy[DOF + 2] = roll * model.inv_i_roll;
        dy
    }

    proptest::proptest! {
        /// Every branch of the force laws (stops, lift-off, compression and rebound, a saturated or a fresh
        /// friction branch, partial and oil-empty dampers, with and without the slope's friction) in lanes
        /// gives the scalar bits.
        #[test]
        fn the_lanes_give_the_scalar_derivative_bit_for_bit(
            states in proptest::array::uniform4(0.0..1.2f64),
            coordinates in proptest::array::uniform7(-0.12..0.12f64),
            velocities in proptest::array::uniform7(-1.5..1.5f64),
            heights in proptest::array::uniform4(-0.02..0.08f64),
            slopes in proptest::array::uniform4(-0.6..0.6f64),
            reversal in proptest::array::uniform4(-0.025..0.025f64),
            memory in proptest::array::uniform4(-1.0..1.0f64),
            directions in proptest::array::uniform4(proptest::bool::ANY),
            slope_friction in proptest::bool::ANY,
        ) {
            let mut vehicle = crate::estimate::passat_b8();
            if slope_friction {
                vehicle.front.friction_horizontal_gain = 0.05;
            }
            let model = Model::new(&vehicle, states).unwrap();
            let mut y = [0.0; STATE];
            y[..DOF].copy_from_slice(&coordinates);
            y[DOF..].copy_from_slice(&velocities);
            let road: [RoadInput; 4] =
                core::array::from_fn(|i| RoadInput { z: heights[i], dz: slopes[i] * 2.4, slope: slopes[i] });
            let (defl, _) = model.deflections(&y);
            let branch: [FrictionBranch; 4] = core::array::from_fn(|i| FrictionBranch {
                direction: if directions[i] { 1.0 } else { -1.0 },
                // Half the corners within a few pre-sliding lengths of their reversal, where the state still
                // moves, the others far along their branch, where it has saturated.
                d_r: defl[i] + if i % 2 == 0 { reversal[i] * 0.1 } else { reversal[i] },
                zeta_r: memory[i],
            });
            let want = scalar_derivative(&model, &y, &road, &branch);
            let mut got = [0.0; STATE];
            model.derivative_only(&y, &road, &branch, &mut got);
            proptest::prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        }
    }
}

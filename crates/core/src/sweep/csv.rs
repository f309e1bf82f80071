//! The rows of a sweep as the table `vdamp sweep` writes to `crossings.csv`: one [`Record`] per crossing,
//! its cells in [`HEADER`] order, formatted by [`Record::write`] (floats in Rust's shortest round-trip
//! form, so a parsed cell is the bit-exact value). Pure formatting into a `String`; the caller writes it.

use alloc::string::{String, ToString};
use core::fmt::Write as _;

use super::{AxleTruth, LevelKind, Outcome, Row, SweepSpec};
use crate::combined::features::concat_names;
use crate::criterion::{AxleResult, FLOOR_BANDS_HZ, FLOOR_FEATURES, FLOOR_FEATURE_NAMES, FLOOR_WINDOWS};
use crate::error::Error;
use crate::fleet::Parameter;

/// The header line of `crossings.csv` (without its newline).
pub const HEADER: &str = "index,set_rank,set_share,mass_kg,wheelbase_m,front_axle,rear_axle,level,draw,case,\
damper_fl,damper_fr,damper_rl,damper_rr,speed_kmh,angle_deg,friction_factor,status,reason,detected_speed_kmh,front_axle_s,\
rear_axle_s,front_k,rear_k,front_excitation_esd_max,front_excitation_peak_hz,front_oscillation_esd_max,\
front_oscillation_peak_hz,rear_excitation_esd_max,rear_excitation_peak_hz,rear_oscillation_esd_max,\
rear_oscillation_peak_hz,front_pitch_decay,front_heave_decay,rear_pitch_decay,rear_heave_decay,\
front_end_free_ratio,front_end_late_ratio,front_end_damping,front_end_frequency_hz,rear_end_free_ratio,\
rear_end_late_ratio,rear_end_damping,rear_end_frequency_hz,front_end_swing_1,front_end_swing_2,front_end_swing_3,\
rear_end_swing_1,rear_end_swing_2,rear_end_swing_3,front_end_drop_ratio,front_end_rebound_ratio,front_end_rebound_s,\
rear_end_drop_ratio,rear_end_rebound_ratio,rear_end_rebound_s,ln_floor_front_excitation_0.3_1_hz,ln_floor_front_excitation_1_2_hz\
,ln_floor_front_excitation_2_4_hz,ln_floor_front_excitation_4_8_hz,ln_floor_front_excitation_8_16_hz\
,ln_floor_front_excitation_16_30_hz,ln_floor_front_free_0.3_1_hz,ln_floor_front_free_1_2_hz\
,ln_floor_front_free_2_4_hz,ln_floor_front_free_4_8_hz,ln_floor_front_free_8_16_hz\
,ln_floor_front_free_16_30_hz,ln_floor_rear_excitation_0.3_1_hz,ln_floor_rear_excitation_1_2_hz\
,ln_floor_rear_excitation_2_4_hz,ln_floor_rear_excitation_4_8_hz,ln_floor_rear_excitation_8_16_hz\
,ln_floor_rear_excitation_16_30_hz,ln_floor_rear_free_0.3_1_hz,ln_floor_rear_free_1_2_hz\
,ln_floor_rear_free_2_4_hz,ln_floor_rear_free_4_8_hz,ln_floor_rear_free_8_16_hz\
,ln_floor_rear_free_16_30_hz,ln_floor_rear_late_0.3_1_hz,ln_floor_rear_late_1_2_hz\
,ln_floor_rear_late_2_4_hz,ln_floor_rear_late_4_8_hz,ln_floor_rear_late_8_16_hz\
,ln_floor_rear_late_16_30_hz,ln_floor_front_end_excitation_0.3_1_hz,ln_floor_front_end_excitation_1_2_hz\
,ln_floor_front_end_excitation_2_4_hz,ln_floor_front_end_excitation_4_8_hz,ln_floor_front_end_excitation_8_16_hz\
,ln_floor_front_end_excitation_16_30_hz,ln_floor_front_end_free_0.3_1_hz,ln_floor_front_end_free_1_2_hz\
,ln_floor_front_end_free_2_4_hz,ln_floor_front_end_free_4_8_hz,ln_floor_front_end_free_8_16_hz\
,ln_floor_front_end_free_16_30_hz\
,ln_floor_rear_end_front_free_0.3_1_hz,ln_floor_rear_end_front_free_1_2_hz,ln_floor_rear_end_front_free_2_4_hz\
,ln_floor_rear_end_front_free_4_8_hz,ln_floor_rear_end_front_free_8_16_hz,ln_floor_rear_end_front_free_16_30_hz\
,ln_floor_front_end_rear_free_0.3_1_hz,ln_floor_front_end_rear_free_1_2_hz,ln_floor_front_end_rear_free_2_4_hz\
,ln_floor_front_end_rear_free_4_8_hz,ln_floor_front_end_rear_free_8_16_hz,ln_floor_front_end_rear_free_16_30_hz\
,front_roll_ratio,front_roll_peak_rad_s,front_roll_coupling,front_roll_heave_coupling,front_roll_climb_rad\
,front_roll_climb_peak_rad_s,rear_roll_ratio,rear_roll_peak_rad_s,rear_roll_coupling,rear_roll_heave_coupling\
,rear_roll_climb_rad,rear_roll_climb_peak_rad_s";

/// Number of measured columns (empty unless the crossing was judged).
pub const MEASURED: usize = AXLE_MEASURED + FLOOR_FEATURES + ROLL_MEASURED;

/// Number of measured columns of the roll evidence (six per axle), after the floor's band energies.
const ROLL_MEASURED: usize = crate::combined::SIDE_FEATURES;

/// Number of measured columns before the floor's band energies.
const AXLE_MEASURED: usize = 37;

/// The measured columns, in order: the last [`MEASURED`] of [`HEADER`].
pub const MEASURED_COLUMNS: [&str; MEASURED] = concat_names::<
    { AXLE_MEASURED + FLOOR_FEATURES },
    ROLL_MEASURED,
    MEASURED,
>(concat_names(AXLE_COLUMNS, FLOOR_FEATURE_NAMES), ROLL_COLUMNS);

/// The roll evidence's columns of both axles (the values as measured; the combined method's features turn them).
const ROLL_COLUMNS: [&str; ROLL_MEASURED] = crate::combined::ROLL_FEATURE_NAMES;

/// The measured columns before the floor's band energies.
const AXLE_COLUMNS: [&str; AXLE_MEASURED] = [
    "detected_speed_kmh",
    "front_axle_s",
    "rear_axle_s",
    "front_k",
    "rear_k",
    "front_excitation_esd_max",
    "front_excitation_peak_hz",
    "front_oscillation_esd_max",
    "front_oscillation_peak_hz",
    "rear_excitation_esd_max",
    "rear_excitation_peak_hz",
    "rear_oscillation_esd_max",
    "rear_oscillation_peak_hz",
    "front_pitch_decay",
    "front_heave_decay",
    "rear_pitch_decay",
    "rear_heave_decay",
    "front_end_free_ratio",
    "front_end_late_ratio",
    "front_end_damping",
    "front_end_frequency_hz",
    "rear_end_free_ratio",
    "rear_end_late_ratio",
    "rear_end_damping",
    "rear_end_frequency_hz",
    "front_end_swing_1",
    "front_end_swing_2",
    "front_end_swing_3",
    "rear_end_swing_1",
    "rear_end_swing_2",
    "rear_end_swing_3",
    "front_end_drop_ratio",
    "front_end_rebound_ratio",
    "front_end_rebound_s",
    "rear_end_drop_ratio",
    "rear_end_rebound_ratio",
    "rear_end_rebound_s",
];

/// What happened to a crossing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// Judged by the criterion.
    Judged,
    /// Refused by the criterion.
    Refused,
    /// Could not be simulated.
    NotSimulated,
}

impl Status {
    /// The `status` cell.
    pub fn name(self) -> &'static str {
        match self {
            Status::Judged => "judged",
            Status::Refused => "refused",
            Status::NotSimulated => "not_simulated",
        }
    }

    /// The status of a `status` cell.
    pub fn from_name(name: &str) -> Option<Status> {
        [Status::Judged, Status::Refused, Status::NotSimulated].into_iter().find(|s| s.name() == name)
    }
}

/// One row of `crossings.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Record<'a> {
    /// Index of the crossing in the sweep.
    pub index: usize,
    /// Rank of its parameter set (1 = most common).
    pub set_rank: usize,
    /// The set's share of the fleet.
    pub set_share: f64,
    /// The set's vehicle mass, kg.
    pub mass_kg: f64,
    /// The set's wheelbase, m.
    pub wheelbase_m: f64,
    /// Front axle concept.
    pub front_axle: &'static str,
    /// Rear axle concept.
    pub rear_axle: &'static str,
    /// Estimation level.
    pub level: LevelKind,
    /// Which draw of the stations' conditions of its set, angle and level ([`SweepSpec::draws`]).
    pub draw: usize,
    /// Damper case name.
    pub case: &'a str,
    /// Damper states `[FL, FR, RL, RR]`.
    pub dampers: [f64; 4],
    /// Crossing speed, km/h.
    pub speed_kmh: f64,
    /// Crossing angle, degrees.
    pub angle_deg: f64,
    /// Factor on the estimated suspension friction.
    pub friction_factor: f64,
    /// What happened.
    pub status: Status,
    /// Why it was refused or not simulated (empty when judged).
    pub reason: String,
    /// The [`MEASURED_COLUMNS`] of a judged crossing.
    pub measured: Option<[f64; MEASURED]>,
}

impl<'a> Record<'a> {
    /// The record of crossing `index` of `spec`: its row, or the error that kept it from being simulated.
    pub fn new(spec: &'a SweepSpec, index: usize, row: core::result::Result<&Row, &Error>) -> Self {
        let job = spec.job(index);
        let set = &spec.sets[job.set];
        let case = &spec.cases[job.case];
        let (status, reason, measured) = match row {
            Ok(row) => match &row.outcome {
                Outcome::Judged(e) => {
                    let (f, r) = (&e.front, &e.rear);
                    let named = [
                        e.speed_mps * 3.6,
                        e.instants.front_axle_s,
                        e.instants.rear_axle_s,
                        f.k,
                        r.k,
                        f.excitation_esd_max,
                        f.excitation_peak_hz,
                        f.oscillation_esd_max,
                        f.oscillation_peak_hz,
                        r.excitation_esd_max,
                        r.excitation_peak_hz,
                        r.oscillation_esd_max,
                        r.oscillation_peak_hz,
                        f.pitch_decay,
                        f.heave_decay,
                        r.pitch_decay,
                        r.heave_decay,
                        f.end_free_ratio,
                        f.end_late_ratio,
                        f.end_damping,
                        f.end_frequency_hz,
                        r.end_free_ratio,
                        r.end_late_ratio,
                        r.end_damping,
                        r.end_frequency_hz,
                        f.end_swing_ratios[0],
                        f.end_swing_ratios[1],
                        f.end_swing_ratios[2],
                        r.end_swing_ratios[0],
                        r.end_swing_ratios[1],
                        r.end_swing_ratios[2],
                        f.end_drop_ratio,
                        f.end_rebound_ratio,
                        f.end_rebound_s,
                        r.end_drop_ratio,
                        r.end_rebound_ratio,
                        r.end_rebound_s,
                    ];
                    let floor = e.floor_band_energies.as_flattened();
                    let roll = [f, r].map(|a| {
                        [
                            a.roll_ratio,
                            a.roll_peak_rad_s,
                            a.roll_coupling,
                            a.roll_heave_coupling,
                            a.roll_climb_rad,
                            a.roll_climb_peak_rad_s,
                        ]
                    });
                    let roll = roll.as_flattened();
                    let values = core::array::from_fn(|i| match i {
                        _ if i < named.len() => named[i],
                        _ if i < named.len() + floor.len() => floor[i - named.len()],
                        _ => roll[i - named.len() - floor.len()],
                    });
                    (Status::Judged, String::new(), Some(values))
                }
                Outcome::Refused(r) => (Status::Refused, r.to_string(), None),
            },
            Err(e) => (Status::NotSimulated, e.to_string(), None),
        };
        Record {
            index,
            set_rank: job.set + 1,
            set_share: set.share,
            mass_kg: set.value(Parameter::Mass),
            wheelbase_m: set.value(Parameter::Wheelbase),
            front_axle: set.front_axle.name(),
            rear_axle: set.rear_axle.name(),
            level: spec.levels[job.level],
            draw: job.draw,
            case: &case.name,
            dampers: case.states,
            speed_kmh: spec.speeds_kmh[job.speed],
            angle_deg: spec.angles_deg[job.angle],
            friction_factor: spec.friction_factors[job.friction],
            status,
            reason,
            measured,
        }
    }

    /// Appends the CSV line (with its newline) to `out`.
    pub fn write(&self, out: &mut String) {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},",
            self.index,
            self.set_rank,
            self.set_share,
            self.mass_kg,
            self.wheelbase_m,
            self.front_axle,
            self.rear_axle,
            self.level.name(),
            self.draw
        );
        field(out, self.case);
        let d = self.dampers;
        let _ = write!(
            out,
            ",{},{},{},{},{},{},{}",
            d[0], d[1], d[2], d[3], self.speed_kmh, self.angle_deg, self.friction_factor
        );
        let _ = write!(out, ",{},", self.status.name());
        field(out, &self.reason);
        match &self.measured {
            Some(values) => {
                for v in values {
                    let _ = write!(out, ",{v}");
                }
            }
            None => {
                for _ in 0..MEASURED {
                    out.push(',');
                }
            }
        }
        out.push('\n');
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a newline.
fn field(out: &mut String, text: &str) {
    if text.contains([',', '"', '\n']) {
        out.push('"');
        out.push_str(&text.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// The `[front, rear]` axle results as far as the measured columns hold them (K, ESD maxima and their
/// frequencies, decays, end and roll evidence; the rest default): enough for [`super::LimitDerivation::add_judged`], which sees
/// exactly the values of the judged crossing.
pub fn axle_results(measured: &[f64; MEASURED]) -> [AxleResult; 2] {
    let m = measured;
    let axle =
        |k: f64, esd: &[f64], decay: &[f64], end: &[f64], swing: &[f64], climb: &[f64], roll: &[f64]| AxleResult {
            k,
            excitation_esd_max: esd[0],
            excitation_peak_hz: esd[1],
            oscillation_esd_max: esd[2],
            oscillation_peak_hz: esd[3],
            pitch_decay: decay[0],
            heave_decay: decay[1],
            end_free_ratio: end[0],
            end_late_ratio: end[1],
            end_damping: end[2],
            end_frequency_hz: end[3],
            end_swing_ratios: [swing[0], swing[1], swing[2]],
            end_drop_ratio: climb[0],
            end_rebound_ratio: climb[1],
            end_rebound_s: climb[2],
            roll_ratio: roll[0],
            roll_peak_rad_s: roll[1],
            roll_coupling: roll[2],
            roll_heave_coupling: roll[3],
            roll_climb_rad: roll[4],
            roll_climb_peak_rad_s: roll[5],
            ..AxleResult::default()
        };
    let roll = &m[AXLE_MEASURED + FLOOR_FEATURES..];
    [
        axle(m[3], &m[5..9], &m[13..15], &m[17..21], &m[25..28], &m[31..34], &roll[..6]),
        axle(m[4], &m[9..13], &m[15..17], &m[21..25], &m[28..31], &m[34..37], &roll[6..]),
    ]
}

/// The floor's band energies of a row's measured columns (as [`crate::criterion::Evaluation::floor_band_energies`]).
pub fn floor_band_energies(measured: &[f64; MEASURED]) -> [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS] {
    core::array::from_fn(|w| core::array::from_fn(|b| measured[AXLE_MEASURED + w * FLOOR_BANDS_HZ.len() + b]))
}

/// The truth of the front and rear axle of a row with these damper states (as [`super::DamperCase::truth`]).
pub fn truth(dampers: [f64; 4]) -> [AxleTruth; 2] {
    super::DamperCase { name: String::new(), states: dampers }.truth()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_ends_with_the_measured_columns_and_fields_are_quoted() {
        let columns: alloc::vec::Vec<&str> = HEADER.split(',').collect();
        assert_eq!(columns.len(), 19 + MEASURED);
        assert_eq!(&columns[19..], &MEASURED_COLUMNS[..]);
        let mut out = String::new();
        field(&mut out, "a, \"b\"");
        assert_eq!(out, "\"a, \"\"b\"\"\"");
        assert_eq!(Status::from_name("not_simulated"), Some(Status::NotSimulated));
    }
}

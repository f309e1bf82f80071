//! The roll evidence of each axle: how the body rolls during the axle's climb and while its pitch rings after it.
//!
//! A square-on crossing lifts both wheels of an axle alike, so with two equal dampers the body pitches and
//! heaves but hardly rolls. One worn absorber leaves its corner less damped than the other: the climb's
//! heave and pitch then couple into roll, which rings on in the axle's oscillation range, with a sign that
//! names the side (in the model: an oil-empty left corner gives a negative roll peak, a right one a positive;
//! the roll's coupling to the pitch moves the opposite way at the two axles). At an oblique crossing the bump
//! itself rolls the body, by more than a worn corner does; the roll over the climb measures that share. The
//! side model ([`crate::combined::SideModel`]) reads these values to name the worn corner (`docs/method.md`).

use crate::sample::Sample;

use super::verdict::{AxleResult, Instants, Range};
use super::{sample_index, Stages};

impl Stages {
    /// Fills the roll values of both axles ([`AxleResult::roll_ratio`] to
    /// [`AxleResult::roll_climb_peak_rad_s`]) from the roll rate `wx` and `az` (their means over the quiet
    /// approach removed) and the bias-free pitch rate of the detection (`self.pitch`), over each axle's
    /// oscillation and excitation ranges. Leaves them NaN without `wx` (`has_wx` false: a sample of it not finite).
    pub(super) fn roll_evidence(
        &self,
        samples: &[Sample],
        instants: &Instants,
        has_wx: bool,
        front: &mut AxleResult,
        rear: &mut AxleResult,
    ) {
        let n = samples.len();
        let quiet = self.cfg.quiet_samples().min(n);
        if quiet == 0 || !has_wx {
            return;
        }
        let rest = samples[..quiet].iter().map(|s| s.wx).sum::<f64>() / quiet as f64;
        let az_rest = samples[..quiet].iter().map(|s| s.az).sum::<f64>() / quiet as f64;
        let t0 = samples[0].t;
        let pitch = &self.pitch[..n];
        let measure = |excitation: &Range, oscillation: &Range, axle: &mut AxleResult| {
            let index = |t: f64| sample_index(t, t0, n);
            let (lo, hi) = (index(oscillation.start_s), index(oscillation.end_s));
            if hi > lo {
                let (mut roll_sq, mut pitch_sq, mut peak) = (0.0, 0.0, 0.0_f64);
                let (mut roll_pitch, mut roll_heave, mut heave_sq) = (0.0, 0.0, 0.0);
                for (s, p) in samples[lo..hi].iter().zip(&pitch[lo..hi]) {
                    let roll = s.wx - rest;
                    let heave = s.az - az_rest;
                    roll_sq += roll * roll;
                    pitch_sq += p * p;
                    roll_pitch += roll * p;
                    roll_heave += roll * heave;
                    heave_sq += heave * heave;
                    if roll.abs() > peak.abs() {
                        peak = roll;
                    }
                }
                axle.roll_ratio = if pitch_sq > 0.0 { crate::math::sqrt(roll_sq / pitch_sq) } else { f64::NAN };
                axle.roll_peak_rad_s = peak;
                axle.roll_coupling = if pitch_sq > 0.0 { roll_pitch / pitch_sq } else { f64::NAN };
                // NaN without `az`, as its sums are.
                axle.roll_heave_coupling = if heave_sq > 0.0 { roll_heave / heave_sq } else { f64::NAN };
            }
            let (lo, hi) = (index(excitation.start_s), index(excitation.end_s));
            if hi > lo {
                let (mut angle, mut peak) = (0.0, 0.0_f64);
                for s in &samples[lo..hi] {
                    let roll = s.wx - rest;
                    angle += roll * super::DT;
                    if roll.abs() > peak.abs() {
                        peak = roll;
                    }
                }
                axle.roll_climb_rad = angle;
                axle.roll_climb_peak_rad_s = peak;
            }
        };
        measure(&instants.front_excitation, &instants.front_oscillation, front);
        measure(&instants.rear_excitation, &instants.rear_oscillation, rear);
    }
}

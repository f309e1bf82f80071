//! The roll evidence of each axle: how much the body rolls while its pitch rings after the axle's climb.
//!
//! A square-on crossing lifts both wheels of an axle alike, so with two equal dampers the body pitches and
//! heaves but hardly rolls. One worn absorber leaves its corner less damped than the other: the climb's
//! heave and pitch then couple into roll, which rings on in the axle's oscillation range, and the roll's
//! first large excursion lifts the side of the worn corner's partner (in the model: an oil-empty left
//! corner gives a negative roll rate, a right one a positive). The values are reported, not judged: at an
//! oblique crossing the bump itself rolls the body, by more than a worn corner does (`docs/method.md`).

use crate::sample::Sample;

use super::verdict::{AxleResult, Instants, Range};
use super::{sample_index, Stages};

impl Stages {
    /// Fills [`AxleResult::roll_ratio`] and [`AxleResult::roll_peak_rad_s`] of both axles from the roll rate
    /// `wx` (its mean over the quiet approach removed) and the bias-free pitch rate of the detection
    /// (`self.pitch`), over each axle's oscillation range. Leaves them NaN without `wx`.
    pub(super) fn roll_evidence(
        &self,
        samples: &[Sample],
        instants: &Instants,
        front: &mut AxleResult,
        rear: &mut AxleResult,
    ) {
        let n = samples.len();
        let quiet = self.cfg.quiet_samples().min(n);
        if quiet == 0 || !samples.iter().all(|s| s.wx.is_finite()) {
            return;
        }
        let rest = samples[..quiet].iter().map(|s| s.wx).sum::<f64>() / quiet as f64;
        let t0 = samples[0].t;
        let pitch = &self.pitch[..n];
        let measure = |range: &Range| {
            let (lo, hi) = (sample_index(range.start_s, t0, n), sample_index(range.end_s, t0, n));
            if hi <= lo {
                return (f64::NAN, f64::NAN);
            }
            let (mut roll_sq, mut pitch_sq, mut peak) = (0.0, 0.0, 0.0_f64);
            for (s, p) in samples[lo..hi].iter().zip(&pitch[lo..hi]) {
                let roll = s.wx - rest;
                roll_sq += roll * roll;
                pitch_sq += p * p;
                if roll.abs() > peak.abs() {
                    peak = roll;
                }
            }
            let ratio = if pitch_sq > 0.0 { crate::math::sqrt(roll_sq / pitch_sq) } else { f64::NAN };
            (ratio, peak)
        };
        (front.roll_ratio, front.roll_peak_rad_s) = measure(&instants.front_oscillation);
        (rear.roll_ratio, rear.roll_peak_rad_s) = measure(&instants.rear_oscillation);
    }
}

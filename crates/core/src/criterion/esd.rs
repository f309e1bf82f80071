//! The paper's criterion: the energy spectral density `|Δt·X(f)|²` of each range of the pitch rate, its
//! maximum up to [`CriterionConfig::max_frequency_hz`](super::CriterionConfig::max_frequency_hz), and per
//! axle `K = max ESD(oscillation) / max ESD(excitation) · (l / 1 m)⁴`.

use crate::sample::Sample;

use super::{sample_index, AxleResult, Instants, Range, Stages};

impl Stages {
    /// Each axle's K and spectra (the other evidence NaN, no limit or verdict yet); the four spectra are kept
    /// for [`Stages::last_spectrum`].
    pub(super) fn paper_criterion(
        &mut self,
        samples: &[Sample],
        instants: &Instants,
        wheelbase_m: f64,
    ) -> (AxleResult, AxleResult) {
        let [fe, fo] = self.range_maxima(samples, instants.front_excitation, instants.front_oscillation, 0);
        let [re, ro] = self.range_maxima(samples, instants.rear_excitation, instants.rear_oscillation, 2);
        (axle_criterion(fe, fo, wheelbase_m), axle_criterion(re, ro, wheelbase_m))
    }

    /// The ESD maxima `(value, frequency)` of two ranges of the pitch rate (an axle's excitation and
    /// oscillation), transformed together into slots `slot` and `slot + 1` of the kept spectra.
    fn range_maxima(&mut self, samples: &[Sample], a: Range, b: Range, slot: usize) -> [(f64, f64); 2] {
        let (t0, n) = (samples[0].t, samples.len());
        let max_hz = self.cfg.max_frequency_hz;
        // The ranges of the pitch rate as they are: the plan zero-pads them.
        let cut = |r: Range| {
            let (i0, i1) = (sample_index(r.start_s, t0, n), sample_index(r.end_s, t0, n));
            i0..i1.max(i0)
        };
        let (a, b) = (cut(a), cut(b));
        let [first, second] = &mut self.last[slot..slot + 2] else { unreachable!("two slots") };
        self.plan.esd_pair(&self.pitch[a], &self.pitch[b], first, second);
        [self.plan.max_up_to(first, max_hz), self.plan.max_up_to(second, max_hz)]
    }
}

/// An axle's result from its excitation's and oscillation's ESD maxima: K with the wheelbase⁴ factor (∞
/// without excitation); the limit and the verdict are the method's, the other evidence comes later.
fn axle_criterion(exc: (f64, f64), osc: (f64, f64), wheelbase_m: f64) -> AxleResult {
    let scale = wheelbase_m * wheelbase_m * wheelbase_m * wheelbase_m;
    let k = if exc.0 > 0.0 { osc.0 / exc.0 * scale } else { f64::INFINITY };
    AxleResult {
        k,
        limit: f64::NAN,
        pass: false,
        excitation_esd_max: exc.0,
        excitation_peak_hz: exc.1,
        oscillation_esd_max: osc.0,
        oscillation_peak_hz: osc.1,
        pitch_decay: f64::NAN,
        heave_decay: f64::NAN,
        end_free_ratio: f64::NAN,
        end_late_ratio: f64::NAN,
        end_damping: f64::NAN,
        end_frequency_hz: f64::NAN,
        end_swing_ratios: [f64::NAN; 3],
        end_drop_ratio: f64::NAN,
        end_rebound_ratio: f64::NAN,
        end_rebound_s: f64::NAN,
        roll_ratio: f64::NAN,
        roll_peak_rad_s: f64::NAN,
        roll_coupling: f64::NAN,
        roll_heave_coupling: f64::NAN,
        roll_climb_rad: f64::NAN,
        roll_climb_peak_rad_s: f64::NAN,
        score: None,
        damping_left: None,
        left_worn_probability: None,
    }
}

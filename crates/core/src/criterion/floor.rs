//! The floor's spectrum: the energy of the vertical acceleration in octave bands, in windows around the
//! detected ranges, at the box and at the body's two ends.

use crate::sample::Sample;

use super::{sample_index, Instants, Range, Stages};

/// The windows of the floor's spectrum ([`Evaluation::floor_band_energies`](crate::criterion::Evaluation::floor_band_energies)), around the detected ranges:
/// the front excitation (from 0.1 s before it to 0.2 s after), the front's free motion until the rear
/// wheels arrive, the rear excitation (likewise widened), then 0.2–1.2 s and 1.2–2.2 s after it; then the
/// first two again, of the body's front end: the vertical acceleration `az + x·dwy/dt` at the front lever of
/// [`CriterionConfig::end_levers_m`](crate::criterion::CriterionConfig::end_levers_m). The box behind the driver sits near the point the front wheels' climb
/// moves least (the climb lifts the body and pitches it nose-up about a point behind its centre), so the
/// floor shows the front's motion faintly and the front end shows it whole. Prototype cross-validation on the
/// development set and seed 555's 3000 (logistic regression, 5 folds, three fold seeds): worn axles passed
/// at the intact ones' 99.5 % quantile fell from 14 to 8 (front) and from 51 to 40 (rear) with these two
/// windows; with all five windows at their own axle's end instead of the box, they rose to 36 and 84. Last,
/// the body's rear end in the front's free window and its front end in the rear's free window (0.2–1.2 s
/// after the rear excitation): an oil-empty end keeps swinging while the other axle's evidence is read, and
/// the box mixes that swing with the other end's own motion. The intact axles the combined method failed
/// were nearly all such: a stiff, weakly damped car's (1.6–1.8 Hz, ζ 0.20–0.25) with the other axle worn.
/// On the development set and the 3000, default sweeps of seeds 1 / 2 / 3 cost 56 / 93 / 73 with these two
/// windows against 57 / 99 / 84 without (10 × false fails + false passes).
pub const FLOOR_WINDOW_NAMES: [&str; FLOOR_WINDOWS] = [
    "front_excitation",
    "front_free",
    "rear_excitation",
    "rear_free",
    "rear_late",
    "front_end_excitation",
    "front_end_free",
    "rear_end_front_free",
    "front_end_rear_free",
];

/// How far an excitation window of the floor's spectrum reaches before its axle's excitation range and past
/// it, s: the tire touches the bump before its centre's arrival, and the body answers the climb after it.
pub const EXCITATION_WIDENING_S: (f64, f64) = (0.1, 0.2);

/// The rear's free window of the floor's spectrum, s after the rear oscillation range starts: about the
/// first cycle of a body mode.
pub const REAR_FREE_S: (f64, f64) = (0.2, 1.2);

/// The rear's late window, s after the rear oscillation range starts: the second cycle, where an oil-empty
/// end still swings and an intact one has settled.
pub const REAR_LATE_S: (f64, f64) = (1.2, 2.2);

/// The floor's band energies of a crossing: ln of the energy per band of [`FLOOR_BANDS_HZ`], per window of
/// [`FLOOR_WINDOW_NAMES`].
pub type FloorEnergies = [[f64; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];

/// Number of windows of the floor's spectrum.
pub const FLOOR_WINDOWS: usize = 9;

/// The octave bands of the floor's spectrum, Hz (`[lo, hi)`): the body modes in the first three, the
/// wheels' climb and hop above. While its wheels climb, an intact damper passes more of their fast motion
/// above 4 Hz to the body (its force grows with the speed of the stroke); afterwards an oil-empty one leaves
/// its end swinging in the body modes and its wheels' hop (8–16 Hz) ringing, which the spring passes on.
/// A suspension friction blurs each of these differently, which is why the model reads them all.
pub const FLOOR_BANDS_HZ: [(f64, f64); 6] = [(0.3, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 8.0), (8.0, 16.0), (16.0, 30.0)];

/// Transform length of the floor's spectrum, samples: 2.56 s at 100 Hz, longer than any window of a crossing
/// in the operating envelope (the longest, the front's free motion, takes 2 s at 5.5 km/h and 3.1 m).
pub const FLOOR_SAMPLES: usize = 256;

/// A band energy below this, (m/s²)²·s, counts as this (the logarithm of an empty band stays finite).
pub const FLOOR_ENERGY_FLOOR: f64 = 1e-12;

/// Number of the floor's band energies ([`Evaluation::floor_band_energies`](crate::criterion::Evaluation::floor_band_energies)).
pub const FLOOR_FEATURES: usize = FLOOR_WINDOWS * FLOOR_BANDS_HZ.len();

/// Names of the floor's band energies, window by window: `ln_floor_<window>_<lo>_<hi>_hz` (the last
/// [`FEATURE_NAMES`](crate::combined::FEATURE_NAMES), and the last columns of the sweep's `crossings.csv`).
pub const FLOOR_FEATURE_NAMES: [&str; FLOOR_FEATURES] = [
    "ln_floor_front_excitation_0.3_1_hz",
    "ln_floor_front_excitation_1_2_hz",
    "ln_floor_front_excitation_2_4_hz",
    "ln_floor_front_excitation_4_8_hz",
    "ln_floor_front_excitation_8_16_hz",
    "ln_floor_front_excitation_16_30_hz",
    "ln_floor_front_free_0.3_1_hz",
    "ln_floor_front_free_1_2_hz",
    "ln_floor_front_free_2_4_hz",
    "ln_floor_front_free_4_8_hz",
    "ln_floor_front_free_8_16_hz",
    "ln_floor_front_free_16_30_hz",
    "ln_floor_rear_excitation_0.3_1_hz",
    "ln_floor_rear_excitation_1_2_hz",
    "ln_floor_rear_excitation_2_4_hz",
    "ln_floor_rear_excitation_4_8_hz",
    "ln_floor_rear_excitation_8_16_hz",
    "ln_floor_rear_excitation_16_30_hz",
    "ln_floor_rear_free_0.3_1_hz",
    "ln_floor_rear_free_1_2_hz",
    "ln_floor_rear_free_2_4_hz",
    "ln_floor_rear_free_4_8_hz",
    "ln_floor_rear_free_8_16_hz",
    "ln_floor_rear_free_16_30_hz",
    "ln_floor_rear_late_0.3_1_hz",
    "ln_floor_rear_late_1_2_hz",
    "ln_floor_rear_late_2_4_hz",
    "ln_floor_rear_late_4_8_hz",
    "ln_floor_rear_late_8_16_hz",
    "ln_floor_rear_late_16_30_hz",
    "ln_floor_front_end_excitation_0.3_1_hz",
    "ln_floor_front_end_excitation_1_2_hz",
    "ln_floor_front_end_excitation_2_4_hz",
    "ln_floor_front_end_excitation_4_8_hz",
    "ln_floor_front_end_excitation_8_16_hz",
    "ln_floor_front_end_excitation_16_30_hz",
    "ln_floor_front_end_free_0.3_1_hz",
    "ln_floor_front_end_free_1_2_hz",
    "ln_floor_front_end_free_2_4_hz",
    "ln_floor_front_end_free_4_8_hz",
    "ln_floor_front_end_free_8_16_hz",
    "ln_floor_front_end_free_16_30_hz",
    "ln_floor_rear_end_front_free_0.3_1_hz",
    "ln_floor_rear_end_front_free_1_2_hz",
    "ln_floor_rear_end_front_free_2_4_hz",
    "ln_floor_rear_end_front_free_4_8_hz",
    "ln_floor_rear_end_front_free_8_16_hz",
    "ln_floor_rear_end_front_free_16_30_hz",
    "ln_floor_front_end_rear_free_0.3_1_hz",
    "ln_floor_front_end_rear_free_1_2_hz",
    "ln_floor_front_end_rear_free_2_4_hz",
    "ln_floor_front_end_rear_free_4_8_hz",
    "ln_floor_front_end_rear_free_8_16_hz",
    "ln_floor_front_end_rear_free_16_30_hz",
];

impl Stages {
    /// The floor's band energies ([`Evaluation::floor_band_energies`]), two windows per transform.
    pub(super) fn floor_band_energies(&mut self, samples: &[Sample], r: &Instants, wheelbase_m: f64) -> FloorEnergies {
        let after = r.rear_oscillation.start_s;
        let (lead, tail) = EXCITATION_WIDENING_S;
        let front_excitation =
            Range { start_s: r.front_excitation.start_s - lead, end_s: r.front_excitation.end_s + tail };
        let front_free = Range { start_s: r.front_excitation.end_s + tail, end_s: r.rear_excitation.start_s };
        let rear_free = Range { start_s: after + REAR_FREE_S.0, end_s: after + REAR_FREE_S.1 };
        let rear_excitation = Range { start_s: r.rear_excitation.start_s - lead, end_s: after + tail };
        let rear_late = Range { start_s: after + REAR_LATE_S.0, end_s: after + REAR_LATE_S.1 };
        let [front_lever, rear_lever] = self.cfg.end_levers_m(wheelbase_m);
        // Each window with the lever, behind the box, of the point whose vertical acceleration it reads.
        let windows = [
            (front_excitation, 0.0),
            (front_free, 0.0),
            (rear_excitation, 0.0),
            (rear_free, 0.0),
            (rear_late, 0.0),
            (front_excitation, front_lever),
            (front_free, front_lever),
            (front_free, rear_lever),
            (rear_free, front_lever),
        ];
        let pitch_accel = &self.pitch_accel[..samples.len()];
        let df = self.floor_plan.df();
        let bins = &self.floor_bins;
        let mut energies = [[0.0; FLOOR_BANDS_HZ.len()]; FLOOR_WINDOWS];
        for first in (0..FLOOR_WINDOWS).step_by(2) {
            let outs = [&mut self.range[..FLOOR_SAMPLES], &mut self.range_pair[..FLOOR_SAMPLES]];
            if let Some(&second) = windows.get(first + 1) {
                tapered_floor_pair(samples, pitch_accel, [windows[first], second], outs);
            } else {
                let (window, lever) = windows[first];
                tapered_floor(samples, (pitch_accel, lever), window, outs[0]);
                outs[1].fill(0.0);
            }
            let [a, b] = &mut self.floor_spectra;
            self.floor_plan.esd_pair(&self.range[..FLOOR_SAMPLES], &self.range_pair[..FLOOR_SAMPLES], a, b);
            for (w, spectrum) in [(first, &*a), (first + 1, &*b)] {
                if let Some(out) = energies.get_mut(w) {
                    *out = band_energies(spectrum, bins, df);
                }
            }
        }
        energies
    }
}

/// Writes the vertical acceleration `az + lever·pitch_accel` (the box's own at lever 0) over `window`
/// (clipped to the log and to `out`'s length), its mean removed and Hann-tapered, into `out`, zeros after it.
fn tapered_floor(samples: &[Sample], (pitch_accel, lever): (&[f64], f64), window: Range, out: &mut [f64]) {
    let (t0, n) = (samples[0].t, samples.len());
    let i0 = sample_index(window.start_s, t0, n);
    let len = sample_index(window.end_s, t0, n).saturating_sub(i0).min(out.len());
    let window = samples[i0..i0 + len].iter().zip(&pitch_accel[i0..i0 + len]);
    let value = |(s, p): (&Sample, &f64)| s.az + lever * p;
    let mean = window.clone().map(value).sum::<f64>() / len.max(1) as f64;
    let mut taper = Taper::of(len);
    for (v, x) in out[..len].iter_mut().zip(window) {
        *v = (value(x) - mean) * taper.next();
    }
    out[len..].fill(0.0);
}

/// [`tapered_floor`] of two windows, each with its lever, into the two outputs: each with the bits it has alone,
/// its sum and its taper's rotation (each step waits on the one before) advancing beside the other's.
fn tapered_floor_pair(samples: &[Sample], pitch_accel: &[f64], windows: [(Range, f64); 2], outs: [&mut [f64]; 2]) {
    let (t0, n) = (samples[0].t, samples.len());
    let [(a, lever_a), (b, lever_b)] = windows;
    let [out_a, out_b] = outs;
    let cut = |window: Range, out: &[f64]| {
        let i0 = sample_index(window.start_s, t0, n);
        (i0, sample_index(window.end_s, t0, n).saturating_sub(i0).min(out.len()))
    };
    let ((ia, len_a), (ib, len_b)) = (cut(a, out_a), cut(b, out_b));
    let value_a = |k: usize| samples[ia + k].az + lever_a * pitch_accel[ia + k];
    let value_b = |k: usize| samples[ib + k].az + lever_b * pitch_accel[ib + k];
    let common = len_a.min(len_b);
    let (mut sum_a, mut sum_b) = (-0.0_f64, -0.0_f64);
    for k in 0..common {
        (sum_a, sum_b) = (sum_a + value_a(k), sum_b + value_b(k));
    }
    for k in common..len_a {
        sum_a += value_a(k);
    }
    for k in common..len_b {
        sum_b += value_b(k);
    }
    let (mean_a, mean_b) = (sum_a / len_a.max(1) as f64, sum_b / len_b.max(1) as f64);
    let mut taper_a = Taper::of(len_a);
    let mut taper_b = Taper::of(len_b);
    for k in 0..common {
        out_a[k] = (value_a(k) - mean_a) * taper_a.next();
        out_b[k] = (value_b(k) - mean_b) * taper_b.next();
    }
    for k in common..len_a {
        out_a[k] = (value_a(k) - mean_a) * taper_a.next();
    }
    for k in common..len_b {
        out_b[k] = (value_b(k) - mean_b) * taper_b.next();
    }
    out_a[len_a..].fill(0.0);
    out_b[len_b..].fill(0.0);
}

/// The Hann taper of a window of `len` samples, sample after sample: `cos(step·k)` by rotation, one sine and
/// cosine per window instead of one per sample.
struct Taper {
    turn: (f64, f64),
    at: (f64, f64),
}

impl Taper {
    fn of(len: usize) -> Self {
        let step = if len > 1 { 2.0 * core::f64::consts::PI / (len - 1) as f64 } else { 0.0 };
        Self { turn: (crate::math::sin(step), crate::math::cos(step)), at: (0.0, 1.0) }
    }

    /// The taper's next factor.
    #[inline(always)]
    fn next(&mut self) -> f64 {
        let ((turn_sin, turn_cos), (sin_k, cos_k)) = (self.turn, self.at);
        self.at = (sin_k * turn_cos + cos_k * turn_sin, cos_k * turn_cos - sin_k * turn_sin);
        0.5 - 0.5 * cos_k
    }
}

/// The bins of each of the [`FLOOR_BANDS_HZ`] in a one-sided spectrum of `bins` bins `df` apart.
pub(super) fn band_bins(df: f64, bins: usize) -> [core::ops::Range<usize>; FLOOR_BANDS_HZ.len()] {
    // The first bin at or above a frequency.
    let bin = |f: f64| ((crate::math::ceil(f / df - 1e-9)).max(0.0) as usize).min(bins);
    FLOOR_BANDS_HZ.map(|(lo, hi)| bin(lo)..bin(hi))
}

/// ln of the energy in each band `bins` (of [`band_bins`]) of a one-sided ESD of bin spacing `df` (both
/// signs of frequency: twice the sum of its bins times `df`), floored at [`FLOOR_ENERGY_FLOOR`].
fn band_energies(
    esd: &[f64],
    bins: &[core::ops::Range<usize>; FLOOR_BANDS_HZ.len()],
    df: f64,
) -> [f64; FLOOR_BANDS_HZ.len()] {
    core::array::from_fn(|b| {
        let energy = 2.0 * df * esd[bins[b].clone()].iter().sum::<f64>();
        crate::math::ln(energy.max(FLOOR_ENERGY_FLOOR))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criterion::DT;
    use crate::signal::EsdPlan;
    use alloc::vec::Vec;

    fn floor_log(az: impl Fn(f64) -> f64, n: usize) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let t = 0.5 + i as f64 * DT;
                Sample { t, az: az(t), ..Sample::default() }
            })
            .collect()
    }

    #[test]
    fn floor_band_energies_match_a_naive_dft_and_a_sines_closed_form() {
        let two_pi = 2.0 * core::f64::consts::PI;
        // Three sines in different bands over a 1.3 s window (from 1.0 s) of a log starting at 0.5 s, plus
        // an offset the window's mean takes out.
        let az = |t: f64| {
            9.81 + 0.8 * crate::math::sin(two_pi * 1.5 * t)
                + 0.3 * crate::math::sin(two_pi * 5.9 * t + 0.4)
                + 0.05 * crate::math::cos(two_pi * 11.0 * t)
        };
        let samples = floor_log(az, 400);
        let window = Range { start_s: 1.0, end_s: 2.3 };
        let mut tapered = alloc::vec![0.0; FLOOR_SAMPLES];
        let level = alloc::vec![0.0; samples.len()];
        tapered_floor(&samples, (&level, 0.0), window, &mut tapered);
        let mut plan = EsdPlan::new(FLOOR_SAMPLES, DT);
        let mut esd = alloc::vec![0.0; FLOOR_SAMPLES / 2 + 1];
        plan.esd(&tapered, &mut esd);
        let got = band_energies(&esd, &band_bins(plan.df(), esd.len()), plan.df());
        // The naive DFT of the same segment, tapered by numpy's `hanning` (w_k = 0.5 − 0.5 cos(2πk/(L−1))).
        let (i0, len) = (50, 130);
        let segment: Vec<f64> = (0..len).map(|k| samples[i0 + k].az).collect();
        let mean = segment.iter().sum::<f64>() / len as f64;
        let x: Vec<f64> = segment
            .iter()
            .enumerate()
            .map(|(k, v)| (v - mean) * (0.5 - 0.5 * crate::math::cos(two_pi * k as f64 / (len - 1) as f64)))
            .collect();
        let df = 1.0 / (FLOOR_SAMPLES as f64 * DT);
        for (b, &(lo, hi)) in FLOOR_BANDS_HZ.iter().enumerate() {
            let mut energy = 0.0;
            for bin in 0..=FLOOR_SAMPLES / 2 {
                let f = bin as f64 * df;
                if !(lo..hi).contains(&f) {
                    continue;
                }
                let (mut re, mut im) = (0.0, 0.0);
                for (k, v) in x.iter().enumerate() {
                    let phase = two_pi * (bin * k) as f64 / FLOOR_SAMPLES as f64;
                    re += v * crate::math::cos(phase);
                    im -= v * crate::math::sin(phase);
                }
                energy += 2.0 * DT * DT * (re * re + im * im) * df;
            }
            let want = crate::math::ln(energy.max(FLOOR_ENERGY_FLOOR));
            assert!((got[b] - want).abs() < 1e-9, "band {b}: {} vs {want}", got[b]);
        }
        // Closed form: a sine of amplitude A carries A²/2 per second, the Hann taper keeps 3/8 of it. The
        // taper spreads a sine over ±2/(1.3 s): the 1.5 Hz one over the three body-mode bands together.
        let energy = |bands: core::ops::Range<usize>| got[bands].iter().map(|&e| crate::math::exp(e)).sum::<f64>();
        for (bands, amplitude) in [(0..3, 0.8), (3..4, 0.3), (4..5, 0.05)] {
            let want = amplitude * amplitude / 2.0 * 0.375 * (len - 1) as f64 * DT;
            let ratio = energy(bands.clone()) / want;
            assert!((0.95..1.05).contains(&ratio), "bands {bands:?}: {ratio}");
        }
        // The empty 16–30 Hz band sits far below the others (leakage only), the floor keeps it finite.
        assert!(got[5] < got[4] - 8.0 && got[5] >= crate::math::ln(FLOOR_ENERGY_FLOOR));
        // The front end's windows: az + lever·pitch_accel, the floor of a box sitting at the lever.
        let pitch_accel: Vec<f64> = samples.iter().map(|s| 0.4 * crate::math::sin(two_pi * 2.2 * s.t)).collect();
        let lever = -1.7;
        tapered_floor(&samples, (&pitch_accel, lever), window, &mut tapered);
        let moved: Vec<Sample> =
            samples.iter().zip(&pitch_accel).map(|(s, p)| Sample { az: s.az + lever * p, ..*s }).collect();
        let mut want = alloc::vec![0.0; FLOOR_SAMPLES];
        tapered_floor(&moved, (&level, 0.0), window, &mut want);
        assert!(tapered.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-12));
        assert!((tapered[60] - want[60]).abs() < 1e-12 && tapered[60] != 0.0);
    }

    #[test]
    fn a_floor_window_past_the_log_is_cut_and_an_empty_one_gives_the_floor() {
        let samples = floor_log(|t| 9.81 + crate::math::sin(7.0 * t), 300);
        let mut out = alloc::vec![1.0; FLOOR_SAMPLES];
        let level = alloc::vec![0.0; samples.len()];
        tapered_floor(&samples, (&level, 0.0), Range { start_s: 3.0, end_s: 9.0 }, &mut out);
        assert!(out[..50].iter().any(|&v| v != 0.0) && out[50..].iter().all(|&v| v == 0.0));
        tapered_floor(&samples, (&level, 0.0), Range { start_s: 9.0, end_s: 12.0 }, &mut out);
        assert!(out.iter().all(|&v| v == 0.0));
        let df = 100.0 / FLOOR_SAMPLES as f64;
        let floor = band_energies(&[0.0; FLOOR_SAMPLES / 2 + 1], &band_bins(df, FLOOR_SAMPLES / 2 + 1), df);
        assert!(floor.iter().all(|&v| v == crate::math::ln(FLOOR_ENERGY_FLOOR)));
    }
}

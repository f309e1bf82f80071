//! The evidence of the body's two ends above the axles: their vertical accelerations band-passed to the
//! body modes, how much of each axle's climb is left in its free oscillation, the swings' decay, the climb's
//! drop and rebound, and the damping of the free oscillation.

use crate::sample::{Sample, SAMPLE_RATE_HZ};
use crate::signal::NARROW_DECIMATION;

use super::detect::Detection;
use super::{sample_index, AxleResult, Instants, Range, Stages, DT};

/// The band of the body modes (heave and pitch of the body on its springs), Hz: below it the box's drift,
/// above it the wheels.
pub const BODY_BAND_HZ: (f64, f64) = (0.4, 4.0);

/// Where the late part of the rear oscillation range starts, s after its start.
pub const LATE_START_S: f64 = 0.8;

/// Upper edge of the narrower band the swings are measured in, Hz: it keeps the body modes (0.8–1.8 Hz)
/// and drops the 3–5 Hz motion of a body whose suspension friction holds it on its tires, which rings on
/// after a crossing whatever the dampers' state (a strong friction locks an intact suspension as well as an
/// oil-empty one) and would hide the swings' decay.
pub const SWING_BAND_HI_HZ: f64 = 2.5;

/// The windows of the swings after an axle's excitation range ends, s: about the first, second and third
/// half-cycle of a body mode.
pub const SWING_WINDOWS_S: [(f64, f64); 3] = [(0.0, 0.35), (0.35, 0.7), (0.7, 1.2)];

/// How far past its excitation range the excitation's swing is looked for, s (the body's answer to the
/// climb peaks a little after the wheels' climb ends).
pub const SWING_EXCITATION_TAIL_S: f64 = 0.15;

/// Upper edge of the band of an end's climb, drop and rebound ([`AxleResult::end_drop_ratio`]): the
/// wheel crosses the bump in about 0.2 s, which the body modes' band would smear, and an oil-empty damper's
/// wheel hop rings at 8–16 Hz, which would bury the rebound. Chosen by the goal's cost on the development
/// set and the 3000 together: at 4 / 5 / 6 / 8 / 12 Hz, 307 / 269 / 269 / 280 / 303 with the default sweep,
/// and 356 / 334 / 378 at 5 / 6 / 8 Hz with `--seed 2`.
pub const CLIMB_BAND_HI_HZ: f64 = 6.0;

/// How long after an axle's arrival its end's climb peaks (searched within the first), then how long after
/// that peak the drop is searched, then how long after the drop the rebound, s.
pub const CLIMB_SEARCH_S: [f64; 3] = [0.2, 0.4, 0.9];

/// Smallest excursion in the climb's ratios, m/s² (far below a bump's, keeps a flat end finite).
const CLIMB_FLOOR_M_S2: f64 = 1e-3;

/// The band-pass length: the stretch of a log the end evidence is filtered over (from 1 s before the front
/// axle's arrival to the end of the rear oscillation range, at most 7.3 s for a 4.5 m wheelbase at 5 km/h)
/// zero-padded to 10.24 s at 100 Hz, a power of two.
pub(super) const BAND_SAMPLES: usize = 1024;

impl Stages {
    /// The free decay of the pitch rate and of the floor's vertical acceleration after each axle's arrival
    /// ([`AxleResult::pitch_decay`], [`AxleResult::heave_decay`]): its climb is the first half-cycle, left
    /// out of the ratios (it is forced, not free); the oscillation follows until the next axle's arrival or
    /// the range's end.
    pub(super) fn decays(
        &self,
        samples: &[Sample],
        instants: &Instants,
        detection: &Detection,
        front: &mut AxleResult,
        rear: &mut AxleResult,
    ) {
        let (t0, n) = (samples[0].t, samples.len());
        let index = |t: f64| sample_index(t, t0, n);
        let front_span = Range { start_s: instants.front_axle_s, end_s: instants.rear_axle_s };
        let rear_span = Range { start_s: instants.rear_axle_s, end_s: instants.rear_oscillation.end_s };
        for (a, r) in [(front, front_span), (rear, rear_span)] {
            let (lo, hi) = (index(r.start_s), index(r.end_s));
            a.pitch_decay = half_cycle_decay(&self.smooth[..n], lo, hi, 0.0, 3.0 * detection.noise.max(1e-4));
            a.heave_decay = if detection.has_az {
                half_cycle_decay(&self.az_smooth[..n], lo, hi, detection.az_rest, 0.02)
            } else {
                f64::NAN
            };
        }
    }

    /// The evidence of the body's two ends: their vertical accelerations (band-passed together over one
    /// stretch of the log, so that a stream and a finished log give the same numbers), their RMS ratios
    /// between ranges and the damping of their free oscillation. Needs `self.az_smooth` and
    /// `self.pitch_accel` from the detection; takes the roll out of `az` where `has_wx` (every `wx` finite).
    pub(super) fn end_evidence(
        &mut self,
        samples: &[Sample],
        r: &Instants,
        wheelbase_m: f64,
        has_wx: bool,
        front: &mut AxleResult,
        rear: &mut AxleResult,
    ) {
        let (t0, n) = (samples[0].t, samples.len());
        let index = |t: f64| sample_index(t, t0, n);
        let hi = index(r.rear_oscillation.end_s);
        let lo = index(r.front_axle_s - 1.0).max(hi.saturating_sub(BAND_SAMPLES));
        let m = hi - lo;
        // The floor's vertical acceleration on the body's centre line: the box sits off it, so a roll
        // (strong at oblique crossings) moves it too. Roll acceleration from the 5-sample means of wx.
        let offset = self.cfg.box_left_of_centre_m;
        let centre = &mut self.floor_centre[..m];
        // A roll acceleration of 0 where it is not known (no wx, or within three samples of the log's ends).
        for (c, az) in centre.iter_mut().zip(&self.az_smooth[lo..hi]) {
            *c = az - offset * 0.0;
        }
        // The samples whose roll acceleration reaches three samples either side, through windows of the log
        // (no index checks).
        let (a, b) = (lo.max(3), hi.min(n.saturating_sub(3)));
        if has_wx && a < b {
            let windows = samples[a - 3..b + 3].windows(7).zip(&self.az_smooth[a..b]);
            for (c, (s, az)) in centre[a - lo..b - lo].iter_mut().zip(windows) {
                let roll_accel = (s[5].wx + s[6].wx - s[0].wx - s[1].wx) / (10.0 * DT);
                *c = az - offset * roll_accel;
            }
        }
        self.band.apply_with_narrow(
            &self.floor_centre[..m],
            &self.pitch_accel[lo..hi],
            SWING_BAND_HI_HZ,
            &mut self.front_end[..m],
            &mut self.rear_end[..m],
            &mut self.front_swing,
            &mut self.rear_swing,
        );
        self.band.band_again(CLIMB_BAND_HI_HZ, &mut self.front_climb[..m], &mut self.rear_climb[..m]);
        let decimated = m.div_ceil(NARROW_DECIMATION);
        // Now front_end holds the band-passed az and rear_end the band-passed pitch acceleration (and the
        // swing buffers the same in the narrow band).
        let levers = self.cfg.end_levers_m(wheelbase_m);
        into_ends(&mut self.front_end[..m], &mut self.rear_end[..m], levers);
        into_ends(&mut self.front_swing[..decimated], &mut self.rear_swing[..decimated], levers);
        into_ends(&mut self.front_climb[..m], &mut self.rear_climb[..m], levers);
        let window = |range: Range| {
            let (a, b) = (index(range.start_s).clamp(lo, hi) - lo, index(range.end_s).clamp(lo, hi) - lo);
            a..b.max(a)
        };
        let late =
            window(Range { start_s: r.rear_oscillation.start_s + LATE_START_S, end_s: r.rear_oscillation.end_s });
        let ln_ratio = |x: &[f64], num: core::ops::Range<usize>, den: core::ops::Range<usize>| {
            crate::math::ln((rms(&x[num]) + 1e-9) / (rms(&x[den]) + 1e-9))
        };
        let samples_of = |s: f64| (s * SAMPLE_RATE_HZ + 0.5) as usize;
        for (axle, end, swing, climb_band, excitation, oscillation) in [
            (
                front,
                &self.front_end[..m],
                &self.front_swing[..decimated],
                &self.front_climb[..m],
                window(r.front_excitation),
                window(r.front_oscillation),
            ),
            (
                rear,
                &self.rear_end[..m],
                &self.rear_swing[..decimated],
                &self.rear_climb[..m],
                window(r.rear_excitation),
                window(r.rear_oscillation),
            ),
        ] {
            [axle.end_drop_ratio, axle.end_rebound_ratio, axle.end_rebound_s] =
                climb_drop_rebound(climb_band, excitation.start);
            let climb =
                largest_decimated(swing, excitation.start, excitation.end + samples_of(SWING_EXCITATION_TAIL_S));
            for (ratio, (from_s, to_s)) in axle.end_swing_ratios.iter_mut().zip(SWING_WINDOWS_S) {
                let (a, b) = (excitation.end + samples_of(from_s), excitation.end + samples_of(to_s));
                *ratio = crate::math::ln((largest_decimated(swing, a, b) + 1e-9) / (climb + 1e-9));
            }
            axle.end_free_ratio = ln_ratio(end, oscillation.clone(), excitation.clone());
            axle.end_late_ratio = ln_ratio(end, late.clone(), excitation);
            let (damping, frequency_hz) = second_order_mode(&end[oscillation]);
            axle.end_damping = damping;
            axle.end_frequency_hz = frequency_hz;
        }
    }
}

/// Turns the band-passed floor acceleration in `front` and pitch acceleration in `rear` into the vertical
/// accelerations of the body's two ends, `az + x·dwy/dt` with the [`CriterionConfig::end_levers_m`].
fn into_ends(front: &mut [f64], rear: &mut [f64], [front_lever, rear_lever]: [f64; 2]) {
    for (f, r) in front.iter_mut().zip(rear.iter_mut()) {
        let (az, pitch_accel) = (*f, *r);
        *f = az + front_lever * pitch_accel;
        *r = az + rear_lever * pitch_accel;
    }
}

/// Mean ratio of successive half-cycle peaks of `x − base` in `x[lo..hi]` (up to four ratios from the
/// first peak on). Half-cycles are delimited by crossings of `±floor` (hysteresis, so noise near zero does
/// not split them); the half-cycle cut off by the range's end is left out. 0 when fewer than two complete
/// half-cycles rise above `floor`: the motion has died out.
fn half_cycle_decay(x: &[f64], lo: usize, hi: usize, base: f64, floor: f64) -> f64 {
    let hi = hi.min(x.len());
    let mut peaks = [0.0_f64; 6];
    let mut count = 0;
    let mut excursions = x[lo.min(hi)..hi].iter().map(|&v| v - base);
    // Nothing counts before the first excursion beyond ±floor; from there on one sign holds until the
    // opposite one's crossing, which alone the loop below tests for.
    let Some((mut sign, first)) = excursions.by_ref().find_map(|d| {
        if d > floor {
            Some((1.0_f64, d))
        } else if d < -floor {
            Some((-1.0, d))
        } else {
            None
        }
    }) else {
        return 0.0;
    };
    let mut peak = 0.0_f64;
    for d in core::iter::once(first).chain(excursions) {
        let crossed = if sign > 0.0 { !(d > floor) && d < -floor } else { d > floor };
        if crossed {
            peaks[count] = peak;
            count += 1;
            if count == peaks.len() {
                break;
            }
            sign = -sign;
            peak = 0.0;
        }
        if d * sign > peak {
            peak = d * sign;
        }
    }
    // The first half-cycle is the forced climb.
    if count < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 2..count {
        sum += peaks[k] / peaks[k - 1];
    }
    sum / (count - 2) as f64
}

/// `[ln(drop / climb), ln(rebound / drop), rebound time]` of an end's acceleration `x` from its axle's
/// arrival at sample `arrival`: the climb is the highest value within the first [`CLIMB_SEARCH_S`], the
/// drop the lowest after it, the rebound the highest after the drop, each in its window (cut at the end
/// of `x`; an arrival past it gives the last sample).
fn climb_drop_rebound(x: &[f64], arrival: usize) -> [f64; 3] {
    let Some(last) = x.len().checked_sub(1) else { return [0.0; 3] };
    let extreme = |from: usize, len_s: f64, highest: bool| {
        let from = from.min(last);
        let to = (from + (len_s * SAMPLE_RATE_HZ + 0.5) as usize).min(x.len());
        let better = |v: f64, best: f64| if highest { v > best } else { v < best };
        (from..to).fold(from, |best, i| if better(x[i], x[best]) { i } else { best })
    };
    let climb = extreme(arrival, CLIMB_SEARCH_S[0], true);
    let drop = extreme(climb, CLIMB_SEARCH_S[1], false);
    let rebound = extreme(drop, CLIMB_SEARCH_S[2], true);
    let depth = (-x[drop]).max(CLIMB_FLOOR_M_S2);
    [
        crate::math::ln(depth / x[climb].max(CLIMB_FLOOR_M_S2)),
        crate::math::ln(x[rebound].max(CLIMB_FLOOR_M_S2) / depth),
        rebound.saturating_sub(arrival) as f64 * DT,
    ]
}

/// Root mean square (0 for an empty slice).
pub(crate) fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    crate::math::sqrt(x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64)
}

/// Damping ratio and natural frequency (Hz) of the least-squares second-order autoregression
/// `x_k = a₁·x_{k−1} + a₂·x_{k−2}` of `x` (band-passed, so without an offset to remove): the oscillator whose free motion sampled at 100 Hz
/// follows it. `(1, 0)` when the fit does not oscillate (real roots) or `x` is shorter than 0.2 s.
fn second_order_mode(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n < 20 {
        return (1.0, 0.0);
    }
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 2..n {
        let (y, y1, y2) = (x[k], x[k - 1], x[k - 2]);
        s11 += y1 * y1;
        s12 += y1 * y2;
        s22 += y2 * y2;
        r1 += y * y1;
        r2 += y * y2;
    }
    let det = s11 * s22 - s12 * s12;
    if !(det > 0.0) {
        return (1.0, 0.0);
    }
    let a1 = (r1 * s22 - r2 * s12) / det;
    let a2 = (s11 * r2 - s12 * r1) / det;
    // Complex roots z = ρ·e^{±iθ} of z² − a₁z − a₂ need a₁² + 4a₂ < 0 (so a₂ < 0).
    if !(a1 * a1 + 4.0 * a2 < 0.0) {
        return (1.0, 0.0);
    }
    let radius = crate::math::sqrt(-a2);
    let theta = crate::math::acos((a1 / (2.0 * radius)).clamp(-1.0, 1.0));
    let (sigma, omega) = (crate::math::ln(radius) / DT, theta / DT);
    let natural = crate::math::sqrt(sigma * sigma + omega * omega);
    (-sigma / natural, natural / (2.0 * core::f64::consts::PI))
}

/// The largest |value| over the samples `a..b` of a signal held at every [`NARROW_DECIMATION`]-th sample
/// (`x[j]` at sample `NARROW_DECIMATION·j`): the largest of the held samples inside, refined by a parabola
/// through its neighbours, taken at its vertex or at the window's end the vertex lies beyond (the held rate is
/// ten samples per cycle of the narrow band's fastest content, so a peak falls between two of them), and of
/// the two ends, interpolated
/// linearly (a decaying swing is largest at its window's start, which a held sample may miss by three).
/// 0 for an empty range.
fn largest_decimated(x: &[f64], a: usize, b: usize) -> f64 {
    let at = |i: usize| {
        let (j, frac) = (i / NARROW_DECIMATION, (i % NARROW_DECIMATION) as f64 / NARROW_DECIMATION as f64);
        match (x.get(j), x.get(j + 1)) {
            (Some(&v), Some(&w)) => (v + frac * (w - v)).abs(),
            (Some(&v), None) => v.abs(),
            _ => 0.0,
        }
    };
    if a >= b {
        return 0.0;
    }
    let (lo, hi) = (a.div_ceil(NARROW_DECIMATION), b.div_ceil(NARROW_DECIMATION).min(x.len()));
    let (mut best, mut peak) = (0.0_f64, None);
    for (j, v) in x.iter().enumerate().take(hi).skip(lo) {
        if v.abs() > best {
            (best, peak) = (v.abs(), Some(j));
        }
    }
    if let Some(j) = peak.filter(|&j| j > 0 && j + 1 < x.len()) {
        let (p, c, q) = (x[j - 1].abs(), best, x[j + 1].abs());
        let curvature = p - 2.0 * c + q;
        if curvature < 0.0 {
            // The parabola at its vertex, or at the window's end the vertex lies beyond (in held samples
            // from j).
            let d = NARROW_DECIMATION as f64;
            let t = (0.5 * (p - q) / curvature).clamp(a as f64 / d - j as f64, (b - 1) as f64 / d - j as f64);
            best = best.max(c + 0.5 * (q - p) * t + 0.5 * curvature * t * t);
        }
    }
    best.max(at(a)).max(at(b - 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    #[test]
    fn climb_drop_and_rebound_are_the_extremes_in_their_windows() {
        // Climb peak 2 at 0.1 s, drop -3 at 0.3 s, rebound 1.5 at 0.8 s after an arrival at sample 5; a
        // higher value before the arrival, a deeper one after the drop's window and a higher one after the
        // rebound's are not theirs.
        let mut x = alloc::vec![0.0; 200];
        x[2] = 9.0;
        x[15] = 2.0;
        x[35] = -3.0;
        x[85] = 1.5;
        x[60] = -5.0;
        x[190] = 5.0;
        let [drop, rebound, rebound_s] = climb_drop_rebound(&x, 5);
        assert!((drop - 1.5f64.ln()).abs() < 1e-12, "{drop}");
        assert!((rebound - 0.5f64.ln()).abs() < 1e-12, "{rebound}");
        assert!((rebound_s - 0.8).abs() < 1e-12, "{rebound_s}");
        // A flat end and an arrival past the signal stay finite.
        assert_eq!(climb_drop_rebound(&[0.0; 50], 10), [0.0, 0.0, 0.0]);
        assert!(climb_drop_rebound(&x, 500).iter().all(|v| v.is_finite()));
        assert_eq!(climb_drop_rebound(&[], 0), [0.0; 3]);
    }

    #[test]
    fn largest_of_a_decimated_swing_matches_the_full_rate_one() {
        // A decaying 1.6 Hz swing at 100 Hz, and the same held at every 4th sample: over windows of the
        // swings' lengths at every offset, the held samples give the full-rate largest value within 3 %.
        let full: Vec<f64> = (0..400)
            .map(|i| {
                let t = i as f64 * DT;
                crate::math::exp(-1.2 * t) * crate::math::sin(2.0 * core::f64::consts::PI * 1.6 * t + 0.3)
            })
            .collect();
        let held: Vec<f64> = full.iter().step_by(NARROW_DECIMATION).copied().collect();
        for length in [15, 35, 50] {
            for a in 0..(400 - length) {
                let want = full[a..a + length].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let got = largest_decimated(&held, a, a + length);
                assert!((got - want).abs() <= 0.03 * want.max(0.05), "{a}..{}: {got} vs {want}", a + length);
            }
        }
        assert_eq!(largest_decimated(&held, 10, 10), 0.0);
    }

    #[test]
    fn second_order_mode_recovers_a_sampled_damped_oscillator() {
        // x_k = e^{−ζωt}·cos(ω_d·t) follows a second-order autoregression exactly (no noise), so the fit
        // gives back the oscillator's damping ratio and natural frequency (closed form).
        for (zeta, f) in [(0.05, 1.2), (0.25, 1.5), (0.4, 1.0)] {
            let omega = 2.0 * core::f64::consts::PI * f;
            let damped = omega * crate::math::sqrt(1.0 - zeta * zeta);
            let x: Vec<f64> = (0..300)
                .map(|k| {
                    let t = k as f64 * DT;
                    crate::math::exp(-zeta * omega * t) * crate::math::cos(damped * t)
                })
                .collect();
            let (z, hz) = second_order_mode(&x);
            assert!((z - zeta).abs() < 1e-9 && (hz - f).abs() < 1e-9, "ζ {zeta} → {z}, f {f} → {hz}");
        }
        // A pure decay has real roots; too short a range gives no fit.
        let decay: Vec<f64> = (0..100).map(|k| crate::math::exp(-0.05 * f64::from(k))).collect();
        assert_eq!(second_order_mode(&decay), (1.0, 0.0));
        assert_eq!(second_order_mode(&decay[..10]), (1.0, 0.0));
    }

    #[test]
    fn half_cycle_decay_follows_its_sample_by_sample_definition() {
        // The definition: each sample classified against ±floor, a half-cycle ended by the opposite sign.
        let reference = |x: &[f64], base: f64, floor: f64| {
            let (mut peaks, mut count, mut sign, mut peak) = ([0.0_f64; 6], 0, 0.0_f64, 0.0_f64);
            for &v in x {
                let d = v - base;
                let s = if d > floor {
                    1.0
                } else if d < -floor {
                    -1.0
                } else {
                    0.0
                };
                if s != 0.0 && s != sign {
                    if sign != 0.0 {
                        peaks[count] = peak;
                        count += 1;
                        if count == peaks.len() {
                            break;
                        }
                    }
                    (sign, peak) = (s, 0.0);
                }
                if sign != 0.0 && d * sign > peak {
                    peak = d * sign;
                }
            }
            if count < 3 {
                return 0.0;
            }
            (2..count).map(|k| peaks[k] / peaks[k - 1]).sum::<f64>() / (count - 2) as f64
        };
        let mut rng = crate::rng::Rng::new(11);
        for (decay, noise) in [(0.3, 0.0), (0.8, 0.05), (1.5, 0.2), (0.0, 0.3)] {
            let x: Vec<f64> = (0..300)
                .map(|k| {
                    let t = k as f64 * DT;
                    crate::math::exp(-decay * t) * crate::math::sin(9.0 * t) + noise * rng.normal() + 0.1
                })
                .collect();
            for (lo, hi, floor) in [(0, 300, 0.05), (40, 200, 0.2), (10, 12, 0.01), (0, 300, 2.0)] {
                let got = half_cycle_decay(&x, lo, hi, 0.1, floor);
                let want = reference(&x[lo..hi], 0.1, floor);
                assert_eq!(got.to_bits(), want.to_bits(), "decay {decay}, noise {noise}, {lo}..{hi}, floor {floor}");
            }
        }
    }

    #[test]
    fn rms_of_empty_and_of_a_pair() {
        assert_eq!(rms(&[]), 0.0);
        assert!((rms(&[3.0, -4.0]) - crate::math::sqrt(12.5)).abs() < 1e-15);
    }
}

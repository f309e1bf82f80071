//! Finds the instants when the front and the rear axle reach the bump, and the speed: the front axle at
//! the first sustained nose-up excursion of the smoothed pitch rate (its instant the floor's first kick
//! there), the rear axle at the first kick of the floor in the wheelbase's window that lifts the body's
//! rear; without `az`, tangent onsets of the pitch rate.

pub mod onset;
pub mod pattern;
pub mod smoothing;

use crate::sample::Sample;

use onset::{argmax, first_extremum, line_fit, tangent_onset};
use pattern::{front_pattern_rear, FrontPassage};
use smoothing::{excursion_threshold, jerk_of, moving_average, SUSTAINED_SAMPLES};

use super::{CriterionConfig, Refusal, Stages, BODY_BAND_HZ, DT};

/// Share of the window's strongest floor kick that the front wheels' first kick must reach.
const FIRST_KICK_SHARE: f64 = 0.3;

/// The rear wheels' kick is the floor's jerk above this frequency, Hz: the upper edge of the body modes
/// ([`BODY_BAND_HZ`]). Chosen on the development set (`vdamp simulate --random 800 --seed 77 --mix axle_pairs`): the raw
/// jerk misplaced 76 of its 800 rear arrivals by more than 0.1 s, a high-pass at 2.5 / 3 / 4 / 5 Hz
/// 56 / 53 / 51 / –; on 3000 more crossings (seed 555) the raw jerk misplaced 297, 3 / 3.5 / 4 / 5 Hz
/// 225 / 218 / 217 / 225.
pub(super) const KICK_HIGH_PASS_HZ: f64 = BODY_BAND_HZ.1;

/// Share of the window's strongest climb score that the rear wheels' climb must reach.
const REAR_KICK_SHARE: f64 = 0.15;

/// The rear wheels' climb lifts the body's rear: the climb score weighs the floor's kick by the rise, over
/// the next 0.1 s, of the vertical velocity of a point this share of the wheelbase behind the box. A point
/// behind the rear axle moves least with a ringing front end's pitch; chosen on the development set
/// (`vdamp simulate --random 800 --seed 77 --mix axle_pairs`): 0.35 (the rear axle itself) misplaced 122 of its 746 rear
/// arrivals by more than 0.1 s, 0.65 misplaced 71 and a score by the pitch rate's rise alone 154.
const REAR_RISE_LEVER_SHARE: f64 = 0.65;

/// A kick of the rear wheels jerks the body's rear end at least this share as hard as its front end, both
/// taken above the body modes ([`KICK_HIGH_PASS_HZ`]); the kicks of a badly damped front (its wheels
/// bouncing, its end ringing) jerk the front end harder. Above the body modes, because an oil-empty body's
/// free swing after the front passage jerks its front end as hard as the rear climb jerks the rear.
/// Chosen on the development set (`vdamp simulate --random 600 --seed 99 --mix axle_pairs`, with the front passage's repeat of
/// [`FrontPassage::recurs_at`]), refused / rear arrivals misplaced by more than 0.1 s among those found: at
/// 0.5 / 0.7 / 0.8 / 0.9 / 1.0 13 / 16, 14 / 14, 14 / 13, 13 / 14, 13 / 13; on 1000 more crossings (seed 555)
/// 13 / 14, 10 / 13, 10 / 12, 11 / 10, 11 / 11. With the body modes in and a share of 0.5, and without the
/// repeat, 18 / 18 and 17 / 22 (above the body modes at 0.5, without the repeat, 16 / 13 and 17 / 20): behind
/// two oil-empty axles the true climb failed the test.
const REAR_END_JERK_SHARE: f64 = 0.8;

/// The window's strongest climb score is the rear wheels' climb or its aftermath: their landing (the bump's
/// passage, at most 0.6 m at 5 km/h, 0.43 s) and the body's bounces on the rear (one period of the slowest
/// body mode, about 1 s). So the rear climb is looked for at most this long before the strongest, s; an earlier
/// kick belongs to the front passage (mostly the body's free swing after it, behind oil-empty dampers). Rear
/// arrivals misplaced by more than 0.1 s and refusals, on the development sets
/// (`--mix axle_pairs` seeds 77 / 99 / 555 / 7002 with 800 / 600 / 1000 / 1000 logs, `--mix service` seeds
/// 7001 / 93 with 2000 / 1000), summed: without this bound 84 and 67, at 1.2 / 1.5 s 81 and 70, 86 and 62;
/// crossings at 2.5–4.5 km/h judged at a speed inside the range (`speed_envelope_study`) 42 of 400, then 17
/// and 20.
const REAR_AFTERMATH_S: f64 = 1.5;

/// The rear search starts at the time the wheelbase takes at this multiple of the fastest accepted speed:
/// a crossing up to that fast is still found, and refused as too fast, while the front wheels' own kicks at
/// an oblique crossing (the second wheel's climb and landing) stay out of the window.
const FASTEST_FOUND_FACTOR: f64 = 1.25;

/// Without `az`, the rear wheels' climb is the first nose-down rise of the pitch rate of at least this
/// share of the window's steepest. On the development set (`vdamp simulate --random 800 --seed 77 --mix axle_pairs`, its
/// logs cut to `t,wy`): rear arrivals misplaced by more than 0.1 s 214, refused 171, where the steepest rise
/// (which also asks for twice the noise threshold) misplaced 356 and refused 258.
const PITCH_RISE_SHARE: f64 = 0.5;

/// The rear search ends at the time the wheelbase takes at this share of the slowest accepted speed: a
/// crossing at half of it (2.5 km/h) is still found at its own speed and refused as too slow, where a window
/// ending at the slowest accepted speed would pair its front with a kick inside the window and judge it at a
/// speed inside the range (`vdamp simulate --speed-kmh 3` was judged at 8.3 km/h with a window to 0.85 × 5 km/h).
pub const SLOWEST_FOUND_FACTOR: f64 = 0.5;

/// A second crossing ([`Stages::second_crossing`]) starts from a settled body: for this long before its
/// climb, s, the smoothed pitch rate stays within this many times the approach's noise (and at least the
/// last constant, rad/s). Behind oil-empty dampers on both axles the body still bounces on its springs' stops
/// after the rear oscillation range.
const SETTLED_S: f64 = 0.5;
/// See [`SETTLED_S`].
const SETTLED_NOISE_FACTOR: f64 = 6.0;
/// See [`SETTLED_S`].
const SETTLED_MIN_RAD_S: f64 = 0.015;
/// A second crossing's nose-up peak reaches this share of the first one's; a body settling after oil-empty
/// dampers pitches less.
const SECOND_PEAK_SHARE: f64 = 0.5;

/// A kick of the floor counts when its jerk is this many times the approach's jerk noise.
const KICK_NOISE_FACTOR: f64 = 6.0;

/// How far the front wheels' kick is looked for before and after the pitch rate's excursion, samples.
const FRONT_KICK_SEARCH: (usize, usize) = (30, 10);

/// How long the smoothed pitch rate is followed to its nose-up peak, then to its swing back, samples.
const FRONT_PEAK_SEARCH: (usize, usize) = (50, 80);

/// Where the rear axle may arrive after the front one, s: at the fastest speed the detection finds
/// (`FASTEST_FOUND_FACTOR` × the fastest accepted) and at the slowest ([`SLOWEST_FOUND_FACTOR`] × the
/// slowest accepted). The streaming trigger waits for the same window.
pub fn rear_lag_window_s(cfg: &CriterionConfig, wheelbase_m: f64) -> (f64, f64) {
    (
        wheelbase_m / (cfg.max_speed_kmh / 3.6 * FASTEST_FOUND_FACTOR),
        wheelbase_m / (cfg.min_speed_kmh / 3.6 * SLOWEST_FOUND_FACTOR),
    )
}

/// What the detection found: the two axles' instants, the speed, the approach's bias and noise.
pub(super) struct Detection {
    pub front_s: f64,
    pub rear_s: f64,
    pub speed_mps: f64,
    pub bias: f64,
    pub noise: f64,
    /// Mean of the smoothed floor acceleration in the quiet approach, m/s² (NaN without az).
    pub az_rest: f64,
    /// Whether the log has `az` (and the detection filled `az_smooth` and `pitch_accel`).
    pub has_az: bool,
    pub speed_column_disagrees: bool,
    /// The approach's noise of the high-passed jerk `kick` (NaN without az).
    pub kick_noise: f64,
    /// The smoothed pitch rate at the front axle's nose-up peak, rad/s (negative).
    pub front_peak_rad_s: f64,
    /// The excursion threshold of the smoothed pitch rate ([`excursion_threshold`]), rad/s.
    pub excursion_threshold: f64,
}

/// Where the front crossing was found and the window the rear axle's is looked for in.
struct Front {
    /// First sample of the sustained nose-up excursion.
    cross: usize,
    /// The excursion's nose-up peak and the swing back after it (where the rear search without `az` starts).
    peak: usize,
    swing: usize,
    /// [`rear_lag_window_s`].
    lag_s: (f64, f64),
}

impl Stages {
    /// Finds the two onsets and the speed, given the quiet approach's gyro bias and noise (checked quiet by
    /// [`Stages::measure`]). Fills `self.pitch` (bias-free) and `self.smooth`, and with `az` `self.az_smooth`
    /// and `self.pitch_accel`.
    pub(super) fn detect(
        &mut self,
        samples: &[Sample],
        wheelbase_m: f64,
        column: Option<&[f64]>,
        (bias, noise): (f64, f64),
    ) -> Result<Detection, Refusal> {
        let n = samples.len();
        let cfg = self.cfg;
        let quiet = cfg.quiet_samples();
        for (p, s) in self.pitch.iter_mut().zip(samples) {
            *p = s.wy - bias;
        }
        moving_average(&self.pitch[..n], &mut self.smooth[..n]);
        let smooth = &self.smooth[..n];
        let threshold = excursion_threshold(|i| smooth[i], quiet);
        let cross = first_excursion(smooth, quiet, threshold)?;
        let peak = first_extremum(smooth, cross, -1.0, FRONT_PEAK_SEARCH.0);
        // Without `az`, the rear search starts once the front wheels are off the bump (the pitch rate's swing
        // back after the nose-up peak). Both searches allow speeds well above the accepted range, so that a
        // too-fast crossing is found and refused as such instead of being mistaken for a slower one.
        let swing = first_extremum(smooth, peak, 1.0, FRONT_PEAK_SEARCH.1);
        let front = Front { cross, peak, swing, lag_s: rear_lag_window_s(&cfg, wheelbase_m) };
        let has_az = samples.iter().all(|s| s.az.is_finite());
        let (front_onset, rear_onset, az_rest, kick_noise) = if has_az {
            self.onsets_from_floor(samples, wheelbase_m, &front)?
        } else {
            let (front_onset, rear_onset, az_rest) = self.onsets_from_pitch(samples, &front, threshold)?;
            (front_onset, rear_onset, az_rest, f64::NAN)
        };
        let (speed, speed_column_disagrees) = speed(&cfg, wheelbase_m, (front_onset, rear_onset), column)?;
        let lead = cfg.onset_lead_m / speed - cfg.onset_delay_s;
        let t0 = samples[0].t;
        Ok(Detection {
            front_s: t0 + front_onset * DT + lead,
            rear_s: t0 + rear_onset * DT + lead,
            speed_mps: speed,
            bias,
            noise,
            az_rest,
            has_az,
            speed_column_disagrees,
            kick_noise,
            front_peak_rad_s: self.smooth[peak],
            excursion_threshold: threshold,
        })
    }

    /// Whether a second crossing follows in the log from sample `after` (the end of the first one's rear
    /// oscillation range): after [`SETTLED_S`] of a settled pitch rate, a sustained nose-up excursion as the
    /// front axle's ([`first_excursion`]'s threshold) that comes with a kick of the floor and reaches
    /// [`SECOND_PEAK_SHARE`] of the front axle's nose-up peak. Needs `az` and the buffers of the detection just
    /// run.
    pub(super) fn second_crossing(&self, n: usize, detection: &Detection, after: usize) -> bool {
        let (kick, smooth) = (&self.kick[..n], &self.smooth[..n]);
        let threshold = detection.excursion_threshold;
        let settled_samples = (SETTLED_S / DT) as usize;
        let settled = (SETTLED_NOISE_FACTOR * detection.noise).max(SETTLED_MIN_RAD_S);
        (after.max(settled_samples + 3)..n.saturating_sub(SUSTAINED_SAMPLES)).any(|i| {
            (0..SUSTAINED_SAMPLES).all(|k| smooth[i + k] < -threshold)
                && smooth[i - settled_samples..i - 3].iter().all(|p| p.abs() < settled)
                && kick[i.saturating_sub(FRONT_KICK_SEARCH.0)..(i + FRONT_KICK_SEARCH.1).min(n)]
                    .iter()
                    .any(|&k| k > KICK_NOISE_FACTOR * detection.kick_noise)
                && smooth[i..(i + FRONT_PEAK_SEARCH.0).min(n)]
                    .iter()
                    .any(|&p| p <= SECOND_PEAK_SHARE * detection.front_peak_rad_s)
        })
    }

    /// The two onsets (fractional samples) from the floor's kicks, the floor's mean at rest and the noise of the
    /// high-passed jerk.
    fn onsets_from_floor(
        &mut self,
        samples: &[Sample],
        wheelbase_m: f64,
        front: &Front,
    ) -> Result<(f64, f64, f64, f64), Refusal> {
        let n = samples.len();
        let quiet = self.cfg.quiet_samples();
        // The floor's vertical jerk: an axle hitting the bump kicks the body up within a few samples,
        // while the free pitch oscillation changes az smoothly. Smoothing removes engine vibration.
        for (j, s) in self.jerk[..n].iter_mut().zip(samples) {
            *j = s.az;
        }
        moving_average(&self.jerk[..n], &mut self.az_smooth[..n]);
        let jerk_noise = jerk_of(&self.az_smooth[..n], &mut self.jerk[..n], quiet);
        let front_kick = self.front_kick(n, quiet, front.cross, jerk_noise);
        // The window opens at the fastest speed found, not at the pitch rate's swing back: above 15 km/h the
        // rear wheels can climb before the swing, and a window that opened there paired the front with a later
        // kick and judged the crossing at a speed inside the range.
        let lo = (front_kick + front.lag_s.0 / DT) as usize;
        let hi = ((front_kick + front.lag_s.1 / DT) as usize).min(n.saturating_sub(3));
        let rest = self.az_smooth[..quiet].iter().sum::<f64>() / quiet as f64;
        // The rear wheels' kick is looked for in the jerk above the body modes: behind a badly damped
        // front, or on a heavy car over a high bump, the body's own swing can jerk the floor down harder
        // than the climb jerks it up, and the climb's kick is then a dent in a falling jerk.
        self.az_high[..n].copy_from_slice(&self.az_smooth[..n]);
        self.pitch_acceleration(n);
        self.pitch_accel_high[..n].copy_from_slice(&self.pitch_accel[..n]);
        self.kick_high_pass.apply_zero_phase_pair(&mut self.az_high[..n], &mut self.pitch_accel_high[..n]);
        let kick_noise = jerk_of(&self.az_high[..n], &mut self.kick[..n], quiet);
        self.climb_score(n, rest, wheelbase_m);
        if lo + 1 >= hi {
            return Err(Refusal::Truncated {
                needed_s: samples[0].t + front_kick * DT + front.lag_s.1,
                got_s: samples[n - 1].t,
            });
        }
        let rear = self.rear_kick(n, wheelbase_m, front_kick, (lo, hi), kick_noise)?;
        Ok((front_kick, rear, rest, kick_noise))
    }

    /// The front wheels' climb in `self.jerk`: the first jerk peak of at least [`FIRST_KICK_SHARE`] of the
    /// strongest near the excursion at `cross`. At an oblique crossing the two wheels climb one after the
    /// other and the strongest kick can be the first wheel's landing, which follows its climb before the
    /// pitch has built up.
    fn front_kick(&self, n: usize, quiet: usize, cross: usize, jerk_noise: f64) -> f64 {
        let jerk = &self.jerk[..n];
        let (f_lo, f_hi) =
            (cross.saturating_sub(FRONT_KICK_SEARCH.0).max(quiet / 2), (cross + FRONT_KICK_SEARCH.1).min(n));
        let strongest = argmax(jerk, f_lo, f_hi);
        // A kick is a maximum over ±3 samples (50 ms), so that noise on the rising flank is not one.
        let first_kick = (f_lo.max(3)..f_hi.min(n - 3))
            .find(|&i| {
                jerk[i] >= FIRST_KICK_SHARE * strongest.1
                    && jerk[i] > KICK_NOISE_FACTOR * jerk_noise
                    && jerk[i - 3..=i + 3].iter().all(|&j| j <= jerk[i])
            })
            .unwrap_or(strongest.0 as usize);
        argmax(jerk, first_kick.saturating_sub(1), (first_kick + 2).min(n)).0
    }

    /// The pitch acceleration, the derivative of the smoothed pitch rate, into `self.pitch_accel` (0 at the
    /// ends).
    fn pitch_acceleration(&mut self, n: usize) {
        let pitch_accel = &mut self.pitch_accel[..n];
        // The interior as one pass over two shifted slices, which vectorises.
        for ((p, ahead), behind) in
            pitch_accel.iter_mut().skip(1).zip(self.smooth[..n].iter().skip(2)).zip(&self.smooth)
        {
            *p = (ahead - behind) / (2.0 * DT);
        }
        (pitch_accel[0], pitch_accel[n - 1]) = (0.0, 0.0);
    }

    /// The rear climb's score per sample into `self.score`: the high-passed kick weighted by the rise, over
    /// the next 0.1 s, of the vertical velocity of the point [`REAR_RISE_LEVER_SHARE`] of the wheelbase
    /// behind the box.
    fn climb_score(&mut self, n: usize, rest: f64, wheelbase_m: f64) {
        let (az, pitch_accel, kick) = (&self.az_smooth[..n], &self.pitch_accel[..n], &self.kick[..n]);
        let rise_lever = REAR_RISE_LEVER_SHARE * wheelbase_m;
        let end_accel = |i: usize| az[i] - rest + rise_lever * pitch_accel[i];
        let rise = |(a, p): (&f64, &f64)| a - rest + rise_lever * p;
        let score = &mut self.score[..n];
        let mut window = 0.0;
        for i in 0..10.min(n) {
            window += end_accel(i);
        }
        // The samples entering and leaving the window as zipped slices (no index checks), then the
        // last ten, which only leave.
        let sliding = az[10.min(n)..].iter().zip(&pitch_accel[10.min(n)..]).zip(az.iter().zip(pitch_accel));
        for ((s, k), (entering, leaving)) in score.iter_mut().zip(kick).zip(sliding) {
            *s = k.max(0.0) * window.max(0.0);
            window += rise(entering) - rise(leaving);
        }
        for i in n.saturating_sub(10)..n {
            score[i] = kick[i].max(0.0) * window.max(0.0);
            window += -end_accel(i);
        }
    }

    /// The rear wheels' climb in `lo..hi`: a kick of the floor (of at least [`KICK_NOISE_FACTOR`] times the
    /// noise) while the body's rear rises, and which jerks the rear end at least [`REAR_END_JERK_SHARE`] as
    /// hard as the front end. The first such peak of at least [`REAR_KICK_SHARE`] of the window's strongest
    /// is taken, or an earlier one that repeats the front passage ([`FrontPassage::recurs_at`]): that skips
    /// the kick of the rear wheels landing behind the bump and the bounces after it (stronger with a worn
    /// rear) and the kicks of a badly damped front's wheels and free oscillation (they jerk the front end,
    /// and its pitching does not lift the rear). Peaks more than [`REAR_AFTERMATH_S`] before the strongest are
    /// not the rear's. Without such a peak, the strongest. Only one axle is found when the floor's jerk at the
    /// strongest does not count.
    fn rear_kick(
        &self,
        n: usize,
        wheelbase_m: f64,
        front_kick: f64,
        (lo, hi): (usize, usize),
        kick_noise: f64,
    ) -> Result<f64, Refusal> {
        let (az_high, pitch_accel_high) = (&self.az_high[..n], &self.pitch_accel_high[..n]);
        let (kick, score) = (&self.kick[..n], &self.score[..n]);
        // Vertical acceleration of the body above the body modes at `lever` behind the box (nose-down pitch
        // lowers the front).
        let end_accel = |i: usize, lever: f64| az_high[i] + lever * pitch_accel_high[i];
        // Jerk of an end (7-sample means 6 samples apart), at a lever behind the box.
        let end_jerk = |i: usize, lever: f64| {
            let mean = |c: usize| (c - 3..=c + 3).map(|k| end_accel(k, lever)).sum::<f64>() / 7.0;
            (mean(i + 3) - mean(i - 3)) / 6.0
        };
        let [front_lever, rear_lever] = self.cfg.end_levers_m(wheelbase_m);
        let rear_end_kick = |i: usize| {
            if i < 10 || i + 10 >= n {
                return true;
            }
            let (mut rear, mut front) = (f64::NEG_INFINITY, 0.0_f64);
            for k in i - 4..=i + 4 {
                rear = rear.max(end_jerk(k, rear_lever));
                front = front.max(end_jerk(k, front_lever).abs());
            }
            rear >= REAR_END_JERK_SHARE * front
        };
        // The kick of a score peak: the jerk maximum near it.
        let kick_near = |i: usize| argmax(kick, i.saturating_sub(3), (i + 4).min(n));
        let counts = |i: usize| kick_near(i).1 > KICK_NOISE_FACTOR * kick_noise;
        let strongest = argmax(score, lo, hi);
        let at = strongest.0 as usize;
        if !(kick[at] > KICK_NOISE_FACTOR * kick_noise) || !(strongest.1 > 0.0) {
            return Err(Refusal::OnlyOneAxle);
        }
        let passage = FrontPassage::of(kick, front_kick);
        let repeats_front = |i: usize| passage.is_some_and(|p| p.recurs_at(kick, kick_near(i).0));
        let from = lo.max(1).max(at.saturating_sub((REAR_AFTERMATH_S / DT) as usize));
        let first = (from..hi).find(|&i| {
            score[i] > 0.0
                && score[i] >= score[i - 1]
                && score[i] >= score[i + 1]
                && counts(i)
                && rear_end_kick(i)
                && (score[i] >= REAR_KICK_SHARE * strongest.1 || repeats_front(i))
        });
        let rear = kick_near(first.unwrap_or(at)).0;
        Ok(front_pattern_rear(kick, score, front_kick, rear, lo..hi).unwrap_or(rear))
    }

    /// Pitch rate only: tangent onsets; the rear is the first steep nose-down rise in its window.
    fn onsets_from_pitch(&self, samples: &[Sample], front: &Front, threshold: f64) -> Result<(f64, f64, f64), Refusal> {
        let n = samples.len();
        let quiet = self.cfg.quiet_samples();
        let smooth = &self.smooth[..n];
        let front_onset = tangent_onset(smooth, front.cross.saturating_sub(25).max(quiet / 2), front.peak, -1.0, None);
        let lo = ((front_onset + front.lag_s.0 / DT) as usize).max(front.swing);
        let hi = ((front_onset + front.lag_s.1 / DT) as usize).min(n.saturating_sub(10));
        if lo + 1 >= hi {
            return Err(Refusal::Truncated {
                needed_s: samples[0].t + front_onset * DT + front.lag_s.1,
                got_s: samples[n - 1].t,
            });
        }
        let rise = |i: usize| smooth[(i + 8).min(n - 1)] - smooth[i];
        let mut best = (f64::NEG_INFINITY, lo);
        for i in lo..hi {
            if rise(i) > best.0 {
                best = (rise(i), i);
            }
        }
        if !(best.0 > threshold) {
            return Err(Refusal::OnlyOneAxle);
        }
        // The first rise of at least PITCH_RISE_SHARE of the strongest: a worn axle's bounce after the
        // climb can rise more steeply than the climb itself.
        let rise_start = (lo.max(1)..hi)
            .find(|&i| rise(i) >= PITCH_RISE_SHARE * best.0 && rise(i) >= rise(i - 1) && rise(i) >= rise(i + 1))
            .unwrap_or(best.1);
        let rear_peak = first_extremum(smooth, rise_start, 1.0, 50);
        let base_lo = rise_start.saturating_sub(20);
        let base_hi = rise_start.saturating_sub(6).max(base_lo + 2);
        let baseline = line_fit(smooth, base_lo, base_hi);
        let rear_onset = tangent_onset(smooth, rise_start.saturating_sub(8), rear_peak, 1.0, Some(baseline));
        Ok((front_onset, rear_onset, f64::NAN))
    }
}

/// The first sample from which the smoothed pitch rate stays beyond `threshold` for [`SUSTAINED_SAMPLES`]:
/// the front axle's climb, which must pitch the nose up.
///
/// # Errors
/// [`Refusal::WrongDirection`] when the first such excursion is nose-down, [`Refusal::NoCrossing`] when
/// there is none.
pub fn first_excursion(smooth: &[f64], quiet: usize, threshold: f64) -> Result<usize, Refusal> {
    let n = smooth.len();
    let sustained = |i: usize, sign: f64| (0..SUSTAINED_SAMPLES).all(|k| i + k < n && smooth[i + k] * sign > threshold);
    for i in quiet..n {
        if sustained(i, -1.0) {
            return Ok(i);
        }
        if sustained(i, 1.0) {
            return Err(Refusal::WrongDirection);
        }
    }
    Err(Refusal::NoCrossing)
}

/// The crossing's speed from the onsets (fractional samples) and, where the log has one, its speed column
/// (the measured speed over the wheelbase's passage), and whether the two disagree by more than 10 %.
///
/// # Errors
/// [`Refusal::OnlyOneAxle`] when the rear onset is not after the front one, [`Refusal::SpeedOutOfRange`]
/// outside the accepted speeds.
fn speed(
    cfg: &CriterionConfig,
    wheelbase_m: f64,
    (front_onset, rear_onset): (f64, f64),
    column: Option<&[f64]>,
) -> Result<(f64, bool), Refusal> {
    let lag = (rear_onset - front_onset) * DT;
    if !(lag > 0.0) {
        return Err(Refusal::OnlyOneAxle);
    }
    let timed = wheelbase_m / lag;
    let measured = column.and_then(|v| {
        let lo = (front_onset.max(0.0) as usize).min(v.len());
        let hi = ((rear_onset.max(0.0) as usize) + 1).min(v.len());
        (hi > lo).then(|| v[lo..hi].iter().sum::<f64>() / (hi - lo) as f64)
    });
    let speed = measured.filter(|v| *v > 0.0).unwrap_or(timed);
    let speed_column_disagrees = measured.is_some_and(|v| !((v / timed - 1.0).abs() <= 0.1));
    let kmh = speed * 3.6;
    if !(cfg.min_speed_kmh..=cfg.max_speed_kmh).contains(&kmh) {
        return Err(Refusal::SpeedOutOfRange {
            speed_kmh: kmh,
            min_kmh: cfg.min_speed_kmh,
            max_kmh: cfg.max_speed_kmh,
        });
    }
    Ok((speed, speed_column_disagrees))
}

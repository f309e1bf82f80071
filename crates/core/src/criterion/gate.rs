//! The plausibility gate: what a log must show before any verdict, so that a faulty or misconfigured box is
//! refused with its cause instead of judged. Each rule is physics the body and a box obey on every clean
//! crossing of the operating envelope; [`super::Stages::measure`] runs them before the detection.

use super::detect::first_excursion;
use super::detect::smoothing::{approach_statistics, excursion_threshold, moving_average};
use super::Refusal;
use crate::sample::Sample;

/// The channels of a sample with their names, in the log's column order.
const CHANNEL_NAMES: [&str; 6] = ["ax", "ay", "az", "wx", "wy", "wz"];

/// A channel that holds its largest (or smallest) value for this many consecutive samples is clipped: a
/// sensor at the end of its range repeats one reading, where a real peak at 100 Hz with a box's noise and
/// 16-bit resolution rarely repeats its value. On 600 random crossings of the envelope (`vdamp simulate
/// --random 600 --seed 99 --mix axle_pairs`) the longest run at any channel's extreme is 2 samples; among the default sweep's
/// 76,896 crossings (each channel, both extremes) 3 samples occur 10 times, by the 16-bit steps alone, and 4
/// or more only where the simulated box's ±4 g accelerometer clips.
pub const PLATEAU_SAMPLES: usize = 4;

/// A plateau counts as clipping only this far (in the channel's unit) from the channel's mean over the quiet
/// approach, and at least [`PLATEAU_NOISE_FACTOR`] times its noise there: a channel that reads a constant (a
/// gyro axis that is all zeros, a constant bias) is quiet, not clipped.
const PLATEAU_MIN_OFFSET: [f64; 6] = [0.5, 0.5, 0.5, 0.02, 0.02, 0.02];
/// See [`PLATEAU_MIN_OFFSET`].
const PLATEAU_NOISE_FACTOR: f64 = 4.0;

/// Before any verdict: no channel may sit at its extreme for [`PLATEAU_SAMPLES`] samples or more (a sensor
/// at the end of its range). The log reader refuses a clipped gyro at 0.5 rad/s or more with its row; this
/// rule also finds a gyro clipped below that and a clipped accelerometer, in a log from any source.
///
/// # Errors
/// [`Refusal::Clipped`] for the first such channel.
pub fn check_plateaus(samples: &[Sample], quiet: usize) -> Result<(), Refusal> {
    let quiet = quiet.min(samples.len());
    if quiet == 0 {
        return Ok(());
    }
    for (c, channel) in CHANNEL_NAMES.into_iter().enumerate() {
        let value = |s: &Sample| s.channels()[c];
        if !samples.iter().all(|s| value(s).is_finite()) {
            continue;
        }
        let mean = samples[..quiet].iter().map(value).sum::<f64>() / quiet as f64;
        let spread = samples[..quiet].iter().map(|s| (value(s) - mean) * (value(s) - mean)).sum::<f64>() / quiet as f64;
        let offset = PLATEAU_MIN_OFFSET[c].max(PLATEAU_NOISE_FACTOR * crate::math::sqrt(spread));
        let max = samples.iter().map(value).fold(f64::NEG_INFINITY, f64::max);
        let min = samples.iter().map(value).fold(f64::INFINITY, f64::min);
        for extreme in [max, min] {
            if (extreme - mean).abs() < offset {
                continue;
            }
            let mut run = 0;
            for (i, s) in samples.iter().enumerate() {
                run = if value(s) == extreme { run + 1 } else { 0 };
                if run == PLATEAU_SAMPLES {
                    let start = i + 1 - run;
                    let samples_at = samples[start..].iter().take_while(|s| value(s) == extreme).count();
                    return Err(Refusal::Clipped {
                        channel,
                        value: extreme,
                        t_s: samples[start].t,
                        samples: samples_at,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Before any verdict: no single sample of a channel may stand further from its neighbours' mean than a car
/// body can move between two samples ([`super::refusal::SPIKE_RAD_S`], [`super::refusal::SPIKE_M_S2`]).
///
/// # Errors
/// [`Refusal::Spike`] for the first such sample.
pub fn check_spikes(samples: &[Sample]) -> Result<(), Refusal> {
    type Channel = (&'static str, fn(&Sample) -> f64, f64);
    const CHANNELS: [Channel; 6] = [
        ("wy", |s| s.wy, super::refusal::SPIKE_RAD_S),
        ("wx", |s| s.wx, super::refusal::SPIKE_RAD_S),
        ("wz", |s| s.wz, super::refusal::SPIKE_RAD_S),
        ("az", |s| s.az, super::refusal::SPIKE_M_S2),
        ("ax", |s| s.ax, super::refusal::SPIKE_M_S2),
        ("ay", |s| s.ay, super::refusal::SPIKE_M_S2),
    ];
    for (channel, value, limit) in CHANNELS {
        // How far sample `i` stands from its neighbours' mean (NaN for a channel the log lacks: it passes).
        let off = |i: usize| {
            let neighbours = 0.5 * (value(&samples[i - 1]) + value(&samples[i + 1]));
            (value(&samples[i]) - neighbours, neighbours)
        };
        let interior = 1..samples.len().saturating_sub(1);
        if let Some(i) = interior.clone().find(|&i| off(i).0.abs() > limit) {
            // A spike also lifts its neighbours' deviations by half its own: the spike is the larger one.
            let at = if interior.contains(&(i + 1)) && off(i + 1).0.abs() > off(i).0.abs() { i + 1 } else { i };
            let neighbours = off(at).1;
            return Err(Refusal::Spike { channel, t_s: samples[at].t, value: value(&samples[at]), neighbours });
        }
    }
    Ok(())
}

/// Before any verdict: a log with `az` must read gravity, +g along z, over its quiet approach.
///
/// # Errors
/// [`Refusal::AccelerometerAtRest`], whose message says what to fix.
pub fn check_accelerometer_at_rest(samples: &[Sample], quiet: usize) -> Result<(), Refusal> {
    if !samples.iter().all(|s| s.az.is_finite()) {
        return Ok(());
    }
    let at_rest = samples[..quiet].iter().map(|s| s.az).sum::<f64>() / quiet as f64;
    if super::refusal::az_at_rest_is_gravity(at_rest) {
        Ok(())
    } else {
        Err(Refusal::AccelerometerAtRest { az_m_s2: at_rest })
    }
}

/// Where `wy` shows no crossing: whether `wx` shows one, a sustained excursion of either sign as the detection
/// looks for it in `wy` (the box turned about z puts the pitch into `wx`). `raw` and `smooth` are scratch buffers of at
/// least the log's length.
pub fn crossing_in_wx(samples: &[Sample], quiet: usize, raw: &mut [f64], smooth: &mut [f64]) -> bool {
    let n = samples.len();
    if !samples.iter().all(|s| s.wx.is_finite()) || n <= quiet {
        return false;
    }
    let (bias, _) = approach_statistics(samples.iter().map(|s| s.wx), quiet);
    let (raw, smooth) = (&mut raw[..n], &mut smooth[..n]);
    for (r, s) in raw.iter_mut().zip(samples) {
        *r = s.wx - bias;
    }
    moving_average(raw, smooth);
    let threshold = excursion_threshold(|i| smooth[i], quiet);
    matches!(first_excursion(smooth, quiet, threshold), Ok(_) | Err(Refusal::WrongDirection))
}

/// The gate's three channel rules, [`check_spikes`], [`check_accelerometer_at_rest`] and [`check_plateaus`],
/// in that order and with their verdicts, at the cost of about one pass over the samples: one pass gives each
/// channel's extremes and whether it is finite, which clear most logs of a spike and of clipping at once.
/// Wherever those bounds leave a rule open, the rule itself decides, so that a refusal and its figures are the
/// rule's own.
///
/// # Errors
/// The first refusal of the three rules.
pub(crate) fn check_channels(samples: &[Sample], quiet: usize) -> Result<(), Refusal> {
    let bounds = ChannelBounds::of(samples);
    let spike_limit = |c: usize| if c < 3 { super::refusal::SPIKE_M_S2 } else { super::refusal::SPIKE_RAD_S };
    if (0..6).any(|c| !bounds.clear_of_spikes(c, spike_limit(c)) && has_spike(samples, c, spike_limit(c))) {
        check_spikes(samples)?;
    }
    if bounds.finite(samples, 2) {
        let at_rest = samples[..quiet].iter().map(|s| s.az).sum::<f64>() / quiet as f64;
        if !super::refusal::az_at_rest_is_gravity(at_rest) {
            return Err(Refusal::AccelerometerAtRest { az_m_s2: at_rest });
        }
    }
    if may_be_clipped(samples, quiet, &bounds) {
        check_plateaus(samples, quiet)?;
    }
    Ok(())
}

/// Channel `c` of a sample, in [`CHANNEL_NAMES`]' order.
#[inline(always)]
fn channel(s: &Sample, c: usize) -> f64 {
    match c {
        0 => s.ax,
        1 => s.ay,
        2 => s.az,
        3 => s.wx,
        4 => s.wy,
        _ => s.wz,
    }
}

/// `f` with the reader of channel `c`, one loop per channel so that no loop picks the channel per value.
#[inline(always)]
fn with_channel<R>(c: usize, f: impl ChannelFn<R>) -> R {
    match c {
        0 => f.call(|s| s.ax),
        1 => f.call(|s| s.ay),
        2 => f.call(|s| s.az),
        3 => f.call(|s| s.wx),
        4 => f.call(|s| s.wy),
        _ => f.call(|s| s.wz),
    }
}

/// A computation over one channel, given its reader.
trait ChannelFn<R> {
    fn call(self, value: impl Fn(&Sample) -> f64 + Copy) -> R;
}

/// Each channel's largest and smallest value (NaN left out; of two zeros either) and the sum of its values,
/// from one pass over the samples.
struct ChannelBounds {
    max: [f64; 6],
    min: [f64; 6],
    /// Finite exactly when every value is (a NaN or an infinity stays in a sum), or where the sum overflows.
    sum: [f64; 6],
}

impl ChannelBounds {
    fn of(samples: &[Sample]) -> Self {
        let mut bounds = Self { max: [f64::NEG_INFINITY; 6], min: [f64::INFINITY; 6], sum: [0.0; 6] };
        for s in samples {
            let v = [s.ax, s.ay, s.az, s.wx, s.wy, s.wz];
            for c in 0..6 {
                bounds.max[c] = if v[c] > bounds.max[c] { v[c] } else { bounds.max[c] };
                bounds.min[c] = if v[c] < bounds.min[c] { v[c] } else { bounds.min[c] };
                bounds.sum[c] += v[c];
            }
        }
        bounds
    }

    /// Whether every value of channel `c` is finite (the samples are read only where the sum is not).
    fn finite(&self, samples: &[Sample], c: usize) -> bool {
        self.sum[c].is_finite() || samples.iter().all(|s| channel(s, c).is_finite())
    }

    /// Whether no value of channel `c` can stand further than `limit` from its neighbours' mean: none is
    /// further than twice the largest magnitude `m` (`2m` and two roundings, which the margin covers).
    fn clear_of_spikes(&self, c: usize, limit: f64) -> bool {
        let largest = self.max[c].abs().max(self.min[c].abs());
        largest * 2.000_000_01 < limit
    }
}

/// Whether an interior value of channel `c` stands further than `limit` from its neighbours' mean, as
/// [`check_spikes`] measures it (NaN never does).
fn has_spike(samples: &[Sample], c: usize, limit: f64) -> bool {
    struct Spike<'a>(&'a [Sample], f64);
    impl ChannelFn<bool> for Spike<'_> {
        fn call(self, value: impl Fn(&Sample) -> f64 + Copy) -> bool {
            let Spike(samples, limit) = self;
            samples.windows(3).any(|w| {
                let neighbours = 0.5 * (value(&w[0]) + value(&w[2]));
                (value(&w[1]) - neighbours).abs() > limit
            })
        }
    }
    with_channel(c, Spike(samples, limit))
}

/// Whether [`check_plateaus`] could find a finite channel clipped at one of its extremes: where the extreme is
/// as far from the approach as the rule asks (the approach's mean and spread are the rule's, to the bit; an
/// extreme's sign of zero changes neither its distance nor which values equal it), [`PLATEAU_SAMPLES`] values
/// in a row hold it. Such a run holds one of every fourth sample, so only those are compared, the six channels
/// at once, and the run looked for around each that holds an extreme.
fn may_be_clipped(samples: &[Sample], quiet: usize, bounds: &ChannelBounds) -> bool {
    const _: () = assert!(PLATEAU_SAMPLES == 4);
    let quiet = quiet.min(samples.len());
    if quiet == 0 {
        return false;
    }
    let approach = &samples[..quiet];
    // Summed from −0.0 in the samples' order, as the rule's `Iterator::sum` does.
    let mut mean = [-0.0_f64; 6];
    for s in approach {
        let v = [s.ax, s.ay, s.az, s.wx, s.wy, s.wz];
        for c in 0..6 {
            mean[c] += v[c];
        }
    }
    let mean = mean.map(|sum| sum / quiet as f64);
    let mut spread = [-0.0_f64; 6];
    for s in approach {
        let v = [s.ax, s.ay, s.az, s.wx, s.wy, s.wz];
        for c in 0..6 {
            spread[c] += (v[c] - mean[c]) * (v[c] - mean[c]);
        }
    }
    // The extremes the rule looks for runs of; NaN, which no value equals, where it looks for none.
    let (mut max, mut min) = ([f64::NAN; 6], [f64::NAN; 6]);
    for c in 0..6 {
        if !bounds.finite(samples, c) {
            continue;
        }
        let offset = PLATEAU_MIN_OFFSET[c].max(PLATEAU_NOISE_FACTOR * crate::math::sqrt(spread[c] / quiet as f64));
        let candidate = |e: f64| if (e - mean[c]).abs() < offset { f64::NAN } else { e };
        (max[c], min[c]) = (candidate(bounds.max[c]), candidate(bounds.min[c]));
    }
    if max.iter().chain(&min).all(|e| e.is_nan()) {
        return false;
    }
    samples.iter().enumerate().step_by(PLATEAU_SAMPLES).any(|(i, s)| {
        let v = [s.ax, s.ay, s.az, s.wx, s.wy, s.wz];
        (0..6)
            .any(|c| (v[c] == max[c] && held(samples, c, i, max[c])) || (v[c] == min[c] && held(samples, c, i, min[c])))
    })
}

/// Whether [`PLATEAU_SAMPLES`] values of channel `c` in a row, sample `i` among them, hold `e`.
fn held(samples: &[Sample], c: usize, i: usize, e: f64) -> bool {
    let around = &samples[i.saturating_sub(PLATEAU_SAMPLES - 1)..(i + PLATEAU_SAMPLES).min(samples.len())];
    around.windows(PLATEAU_SAMPLES).any(|w| w.iter().all(|s| channel(s, c) == e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::G;
    use alloc::vec::Vec;

    /// A quiet approach, then a half sine on `wy` and `az`.
    fn crossing() -> Vec<Sample> {
        (0..400)
            .map(|i| {
                let t = f64::from(i) * 0.01;
                let bump = if (1.0..1.5).contains(&t) { (core::f64::consts::PI * (t - 1.0) / 0.5).sin() } else { 0.0 };
                let noise = 0.001 * (f64::from(i) * 1.7).sin();
                Sample {
                    t,
                    ax: noise,
                    ay: noise,
                    az: G + 4.0 * bump + noise,
                    wx: noise,
                    wy: -0.2 * bump + noise,
                    wz: 0.0,
                }
            })
            .collect()
    }

    /// A crossing with a box's noise drawn from `seed` (xorshift), `noise` its amplitude in each channel's unit.
    fn noisy_crossing(seed: u64, noise: [f64; 2]) -> Vec<Sample> {
        let mut state = seed | 1;
        let mut draw = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        crossing()
            .into_iter()
            .map(|s| Sample {
                ax: s.ax + noise[0] * draw(),
                ay: s.ay + noise[0] * draw(),
                az: s.az + noise[0] * draw(),
                wx: s.wx + noise[1] * draw(),
                wy: s.wy + noise[1] * draw(),
                wz: s.wz + noise[1] * draw(),
                ..s
            })
            .collect()
    }

    fn channel(s: &mut Sample, c: usize) -> &mut f64 {
        [&mut s.ax, &mut s.ay, &mut s.az, &mut s.wx, &mut s.wy, &mut s.wz].into_iter().nth(c).expect("six channels")
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(20),
            ..Default::default()
        })]

        /// A noisy crossing is never taken for clipped; clipped at a level clear of its approach so that 4 or more
        /// samples hold it, it always is, in that channel.
        #[test]
        fn clipping_is_found_exactly_when_a_clear_level_is_held(
            seed in 1u64..u64::MAX,
            noise in (0.02..0.1_f64, 0.002..0.02_f64),
            c in 0usize..6,
            upper in proptest::bool::ANY,
            share in 0.3..0.95_f64,
        ) {
            let clean = noisy_crossing(seed, [noise.0, noise.1]);
            proptest::prop_assert_eq!(check_plateaus(&clean, 50), Ok(()));
            let mut clipped = clean.clone();
            let values: Vec<f64> = clipped.iter_mut().map(|s| *channel(s, c)).collect();
            let mean = values[..50].iter().sum::<f64>() / 50.0;
            let extreme = if upper { values.iter().copied().fold(f64::MIN, f64::max) } else { values.iter().copied().fold(f64::MAX, f64::min) };
            let level = mean + share * (extreme - mean);
            let (mut run, mut longest) = (0, 0);
            for s in &mut clipped {
                let v = channel(s, c);
                if (upper && *v >= level) || (!upper && *v <= level) {
                    *v = level;
                    run += 1;
                    longest = longest.max(run);
                } else {
                    run = 0;
                }
            }
            let approach: Vec<f64> = clipped[..50].iter_mut().map(|s| *channel(s, c)).collect();
            let clipped_mean = approach.iter().sum::<f64>() / 50.0;
            let spread = crate::math::sqrt(approach.iter().map(|v| (v - clipped_mean) * (v - clipped_mean)).sum::<f64>() / 50.0);
            let clear = (level - clipped_mean).abs() > PLATEAU_MIN_OFFSET[c].max(PLATEAU_NOISE_FACTOR * spread) * 1.001;
            let result = check_plateaus(&clipped, 50);
            if longest >= PLATEAU_SAMPLES && clear {
                let refused = matches!(result, Err(Refusal::Clipped { channel, .. }) if channel == CHANNEL_NAMES[c]);
                proptest::prop_assert!(refused, "{result:?}");
            } else if longest < PLATEAU_SAMPLES {
                proptest::prop_assert_eq!(result, Ok(()));
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 512,
            rng_seed: proptest::test_runner::RngSeed::Fixed(21),
            ..Default::default()
        })]

        /// The one-pass gate gives each rule's verdict, in the rules' order, on crossings spiked, clipped, missing
        /// a channel, read in g or held constant.
        #[test]
        fn the_one_pass_gate_gives_the_rules_verdicts(
            seed in 1u64..u64::MAX,
            noise in (0.0..0.1_f64, 0.0..0.02_f64),
            spike in proptest::option::of((0usize..6, 1usize..399, -200.0..200.0_f64)),
            clip in proptest::option::of((0usize..6, proptest::bool::ANY, 0.3..1.0_f64)),
            missing in proptest::option::of(0usize..6),
            constant in proptest::option::of((0usize..6, -1.0..1.0_f64)),
            az_in_g in proptest::bool::ANY,
        ) {
            let mut log = noisy_crossing(seed, [noise.0, noise.1]);
            if let Some((c, at, size)) = spike {
                *channel(&mut log[at], c) += size;
            }
            if let Some((c, upper, share)) = clip {
                let values: Vec<f64> = log.iter_mut().map(|s| *channel(s, c)).collect();
                let extreme = if upper { values.iter().copied().fold(f64::MIN, f64::max) } else { values.iter().copied().fold(f64::MAX, f64::min) };
                let level = values[0] + share * (extreme - values[0]);
                for s in &mut log {
                    let v = channel(s, c);
                    *v = if upper { v.min(level) } else { v.max(level) };
                }
            }
            for s in &mut log {
                if let Some(c) = missing {
                    *channel(s, c) = f64::NAN;
                }
                if let Some((c, value)) = constant {
                    *channel(s, c) = value;
                }
                if az_in_g {
                    s.az /= G;
                }
            }
            let rules = check_spikes(&log)
                .and_then(|()| check_accelerometer_at_rest(&log, 50))
                .and_then(|()| check_plateaus(&log, 50));
            proptest::prop_assert_eq!(check_channels(&log, 50), rules);
        }
    }

    #[test]
    fn a_channel_held_at_its_extreme_is_clipped_and_a_constant_one_is_not() {
        let clean = crossing();
        // wz is a constant 0 throughout: quiet, not clipped.
        assert_eq!(check_plateaus(&clean, 50), Ok(()));
        let mut gyro = clean.clone();
        for s in &mut gyro {
            s.wy = s.wy.max(-0.1);
        }
        match check_plateaus(&gyro, 50) {
            Err(Refusal::Clipped { channel: "wy", value, t_s, samples }) => {
                assert!(
                    (value + 0.1).abs() < 1e-12 && (t_s - 1.09).abs() < 0.015 && samples > 20,
                    "{value} {t_s} {samples}"
                );
            }
            other => panic!("{other:?}"),
        }
        let mut accel = clean.clone();
        for s in &mut accel {
            s.az = s.az.min(G + 3.0);
        }
        assert!(matches!(check_plateaus(&accel, 50), Err(Refusal::Clipped { channel: "az", .. })));
        // Three samples at the extreme are a peak, not a plateau.
        let mut peak = clean;
        peak[125].wy = -0.3;
        peak[126].wy = -0.3;
        peak[127].wy = -0.3;
        assert_eq!(check_plateaus(&peak, 50), Ok(()));
        peak[128].wy = -0.3;
        assert!(matches!(check_plateaus(&peak, 50), Err(Refusal::Clipped { channel: "wy", samples: 4, .. })));
    }
}

//! Resampling of uniformly sampled channels onto the box's 100 Hz grid, with anti-aliasing.
//!
//! Loggers other than the box record at other uniform rates; the criterion works on 100 Hz samples. One
//! windowed-sinc kernel does both the anti-aliasing low-pass and the band-limited interpolation onto the
//! output instants (continuous-time evaluation of the filtered input, the general form of a polyphase FIR):
//!
//! y(t_k) = Σ_i x_i · h(t_k − t_i) / Σ_i h(t_k − t_i),  h(τ) = sinc(2 f_c τ) · w_Kaiser(τ / T)
//!
//! - pass band edge f_p = min(30 Hz, 0.3 f_in), stop band edge f_s = min(50 Hz, f_in / 2): nothing at or
//!   above the output Nyquist frequency (50 Hz) survives a down-sampling, and no image of the input
//!   spectrum survives an up-sampling. The cut-off f_c = (f_p + f_s) / 2 is 40 Hz for inputs ≥ 100 Hz.
//! - Kaiser window for 80 dB stop-band attenuation (β = 0.1102 · (80 − 8.7)), half-length
//!   T = (80 − 8) / (2 · 2.285 · 2π · (f_s − f_p)): 0.125 s for inputs ≥ 100 Hz, 0.25 s at 50 Hz.
//!   Pass-band ripple is ~1e-4, so 0–5 Hz (the criterion's band) passes unchanged; the kernel is
//!   symmetric, so there is no phase shift or delay.
//! - Dividing by the sum of the weights makes the DC gain exactly 1 at every output instant.
//! - Edges: the input is continued by odd reflection about its first and last sample (value and slope
//!   continue), so the first and last output samples need no samples that do not exist.
//!
//! The kernel is tabulated once (512 points per 1 / (2 f_c)) and linearly interpolated; the tabulation
//! error is ~5e-6 of the kernel's peak, far below the 80 dB design.

use alloc::vec;
use alloc::vec::Vec;

use crate::math::{ceil, floor, sin, sqrt};

/// The output rate, Hz.
const OUT_HZ: f64 = crate::sample::SAMPLE_RATE_HZ;
/// Stop-band attenuation the window is designed for, dB.
const ATTEN_DB: f64 = 80.0;
/// Table points per 1 / (2 f_c), the kernel's zero-crossing spacing.
const TABLE_PER_LOBE: f64 = 512.0;

/// A designed, tabulated interpolation kernel for one input rate.
#[derive(Debug)]
struct Kernel {
    /// Half-length T of the kernel, s.
    half_width_s: f64,
    /// Time step of `table`, s.
    step_s: f64,
    /// h(j · step) for j = 0..=len; h is even.
    table: Vec<f64>,
}

impl Kernel {
    fn design(fs_in: f64) -> Self {
        let stop_hz = (OUT_HZ / 2.0).min(fs_in / 2.0);
        let pass_hz = (0.3 * OUT_HZ).min(0.3 * fs_in);
        let cutoff_hz = 0.5 * (pass_hz + stop_hz);
        let transition_hz = stop_hz - pass_hz;
        let beta = 0.1102 * (ATTEN_DB - 8.7);
        let half_width_s = (ATTEN_DB - 8.0) / (2.0 * 2.285 * 2.0 * core::f64::consts::PI * transition_hz);
        let step_s = 1.0 / (2.0 * cutoff_hz * TABLE_PER_LOBE);
        let len = ceil(half_width_s / step_s) as usize;
        let i0_beta = bessel_i0(beta);
        let table = (0..=len)
            .map(|j| {
                let tau = j as f64 * step_s;
                let r = (tau / half_width_s).min(1.0);
                sinc(2.0 * cutoff_hz * tau) * bessel_i0(beta * sqrt(1.0 - r * r)) / i0_beta
            })
            .collect();
        Self { half_width_s, step_s, table }
    }

    /// h(τ), zero outside the window.
    fn at(&self, tau_s: f64) -> f64 {
        let x = tau_s.abs() / self.step_s;
        let j = floor(x) as usize;
        match (self.table.get(j), self.table.get(j + 1)) {
            (Some(a), Some(b)) => a + (b - a) * (x - j as f64),
            _ => 0.0,
        }
    }
}

/// sin(πx) / (πx).
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        let px = core::f64::consts::PI * x;
        sin(px) / px
    }
}

/// The modified Bessel function of the first kind, order 0 (power series; converges fast for the β used).
fn bessel_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 1.0;
    while term > 1e-17 * sum {
        term *= q / (k * k);
        sum += term;
        k += 1.0;
    }
    sum
}

/// Number of 100 Hz output samples from `n` input samples at `fs_in`: the output starts at the first input
/// instant and ends at or before the last.
pub(crate) fn output_len(n: usize, fs_in: f64) -> usize {
    if n == 0 {
        return 0;
    }
    // The small epsilon keeps an exact multiple (e.g. 200 Hz, odd n) from losing its last sample to rounding.
    floor((n - 1) as f64 * OUT_HZ / fs_in + 1e-9) as usize + 1
}

/// Resamples each of `columns` (all of the same length, uniformly sampled at `fs_in`, first sample at the
/// output's first instant) onto `output_len(len, fs_in)` samples at 100 Hz. Each column is replaced.
pub(crate) fn resample_columns(columns: &mut [Vec<f64>], fs_in: f64) {
    let Some(n) = columns.first().map(Vec::len) else { return };
    if n == 0 {
        return;
    }
    let kernel = Kernel::design(fs_in);
    let n_out = output_len(n, fs_in);
    let half = kernel.half_width_s * fs_in;
    let last = (n - 1) as isize;
    let mut weights: Vec<f64> = Vec::with_capacity(2 * (ceil(half) as usize) + 2);
    let mut out: Vec<Vec<f64>> = columns.iter().map(|_| vec![0.0; n_out]).collect();
    for k in 0..n_out {
        // Output instant in input-sample units.
        let u = k as f64 * fs_in / OUT_HZ;
        let first = ceil(u - half) as isize;
        let stop = floor(u + half) as isize;
        weights.clear();
        weights.extend((first..=stop).map(|i| kernel.at((u - i as f64) / fs_in)));
        let norm: f64 = weights.iter().sum();
        for (col, dst) in columns.iter().zip(out.iter_mut()) {
            let acc: f64 = if first >= 0 && stop <= last {
                // Away from the ends (nearly every sample): a plain dot product.
                col[first as usize..=stop as usize].iter().zip(&weights).map(|(x, w)| x * w).sum()
            } else {
                (first..=stop).zip(&weights).map(|(i, w)| w * reflected(col, i, last)).sum()
            };
            dst[k] = acc / norm;
        }
    }
    for (col, o) in columns.iter_mut().zip(out) {
        *col = o;
    }
}

/// x_i, continued beyond both ends by odd reflection about the end samples.
fn reflected(x: &[f64], i: isize, last: isize) -> f64 {
    let at = |j: isize| x[j.clamp(0, last) as usize];
    if i < 0 {
        2.0 * at(0) - at(-i)
    } else if i > last {
        2.0 * at(last) - at(2 * last - i)
    } else {
        at(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_is_one_at_zero_and_zero_outside() {
        let k = Kernel::design(400.0);
        assert!((k.at(0.0) - 1.0).abs() < 1e-12);
        assert_eq!(k.at(k.half_width_s + 0.01), 0.0);
        assert!((k.half_width_s - 0.1254).abs() < 1e-3, "{}", k.half_width_s);
        // Zero crossings of the sinc at multiples of 1 / (2 · 40 Hz).
        assert!(k.at(1.0 / 80.0).abs() < 1e-4);
    }

    #[test]
    fn bessel_i0_known_values() {
        assert!((bessel_i0(0.0) - 1.0).abs() < 1e-15);
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_4).abs() < 1e-13);
        assert!((bessel_i0(5.0) - 27.239_871_823_604_45).abs() < 1e-10);
    }

    #[test]
    fn output_starts_at_first_and_ends_before_last() {
        assert_eq!(output_len(201, 200.0), 101);
        assert_eq!(output_len(200, 200.0), 100);
        assert_eq!(output_len(51, 50.0), 101);
        assert_eq!(output_len(121, 120.0), 101);
        assert_eq!(output_len(1, 120.0), 1);
    }

    #[test]
    fn constant_and_ramp_survive_exactly() {
        // DC gain 1 everywhere and the odd reflection keeps a straight line straight up to the edges.
        let mut cols = vec![vec![9.81; 400], (0..400).map(|i| 0.5 * f64::from(i) / 400.0).collect()];
        resample_columns(&mut cols, 400.0);
        assert_eq!(cols[0].len(), 100);
        for (k, (c, r)) in cols[0].iter().zip(&cols[1]).enumerate() {
            assert!((c - 9.81).abs() < 1e-12);
            assert!((r - 0.5 * (k as f64 * 0.01)).abs() < 1e-9, "{k}: {r}");
        }
    }
}

//! Spectra: a planned radix-2 FFT, the energy spectral density of zero-padded ranges, and an ideal
//! (brick-wall) band-pass of a pair of signals.
//!
//! The FFT is planned once (twiddles and bit-reversal table at set-up) and runs in place on a caller's
//! buffer, so computing a spectrum allocates nothing. ESD convention (the paper's): `E(f_k) = |Δt·X_k|²`
//! with `X_k = Σ x_n·e^{−2πikn/N}` and `f_k = k / (N·Δt)`; Parseval: `Σ x_n²·Δt = Σ_k E(f_k)·Δf`.

use alloc::vec::Vec;

use crate::math::{cos, sin};

/// A complex number (re, im).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// An iterative decimation-in-time FFT of one power-of-two length: radix-4 passes (three twiddle
/// products per four outputs, half the passes over the buffer of radix 2), after one radix-2 stage when the
/// length is an odd power of two.
#[derive(Clone, Debug)]
pub struct Fft {
    n: usize,
    /// The twiddles of the radix-4 pass that joins quarters of length `h`: at `h..2h`, for `k < h`,
    /// `[w, w², w³]` with `w = e^{−2πik/(4h)}`.
    twiddles: Vec<[Complex; 3]>,
    bit_reverse: Vec<u32>,
}

impl Fft {
    /// Plans a forward FFT of length `n` (a power of two ≥ 2).
    ///
    /// # Panics
    /// If `n` is not a power of two of at least 2 (a programming error, not user input).
    pub fn new(n: usize) -> Self {
        assert!(n >= 2 && n.is_power_of_two(), "FFT length must be a power of two >= 2");
        let twiddle = |k: usize| {
            let a = -2.0 * core::f64::consts::PI * k as f64 / n as f64;
            Complex { re: cos(a), im: sin(a) }
        };
        // Quarters are at most n / 4, so the last pass's twiddles end before n / 2.
        let mut twiddles = alloc::vec![[Complex::default(); 3]; n / 2];
        let mut quarter = Self::first_quarter(n);
        while quarter < n {
            let stride = n / (4 * quarter);
            for k in 0..quarter {
                twiddles[quarter + k] = [twiddle(k * stride), twiddle(2 * k * stride), twiddle(3 * k * stride)];
            }
            quarter *= 4;
        }
        let bits = n.trailing_zeros();
        let bit_reverse = (0..n as u32).map(|i| i.reverse_bits() >> (32 - bits)).collect();
        Self { n, twiddles, bit_reverse }
    }

    /// The quarter length of the first radix-4 pass: 2 after a radix-2 stage (odd powers of two), else 1.
    fn first_quarter(n: usize) -> usize {
        if n.trailing_zeros() % 2 == 1 {
            2
        } else {
            1
        }
    }

    /// Length.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Heap bytes held (twiddles and bit-reversal table).
    pub fn heap_bytes(&self) -> usize {
        self.twiddles.capacity() * core::mem::size_of::<[Complex; 3]>()
            + self.bit_reverse.capacity() * core::mem::size_of::<u32>()
    }

    /// Whether the length is zero (never).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Forward transform of `buf` in place. `buf.len()` must equal [`Fft::len`].
    pub fn process(&self, buf: &mut [Complex]) {
        let n = self.n;
        debug_assert_eq!(buf.len(), n);
        for i in 0..n {
            let j = self.bit_reverse[i] as usize;
            if i < j {
                buf.swap(i, j);
            }
        }
        let mut quarter = Self::first_quarter(n);
        if quarter == 2 {
            // The radix-2 stage's twiddle is 1: sums and differences of neighbours.
            for pair in buf.chunks_exact_mut(2) {
                let (a, b) = (pair[0], pair[1]);
                pair[0] = Complex { re: a.re + b.re, im: a.im + b.im };
                pair[1] = Complex { re: a.re - b.re, im: a.im - b.im };
            }
        }
        let mul = |w: Complex, x: Complex| Complex { re: w.re * x.re - w.im * x.im, im: w.re * x.im + w.im * x.re };
        while quarter < n {
            let twiddles = &self.twiddles[quarter..2 * quarter];
            for block in buf.chunks_exact_mut(4 * quarter) {
                let (q01, q23) = block.split_at_mut(2 * quarter);
                let (q0, q1) = q01.split_at_mut(quarter);
                let (q2, q3) = q23.split_at_mut(quarter);
                for ((((x0, x1), x2), x3), w) in
                    q0.iter_mut().zip(q1.iter_mut()).zip(q2.iter_mut()).zip(q3.iter_mut()).zip(twiddles)
                {
                    // The quarters hold, in bit-reversed order, the transforms of the samples ≡ 0, 2, 1, 3
                    // (mod 4): X = (a0 + w²a1) + w(a2 + w²a3) and its three shifts by a quarter.
                    let (a0, b1, b2, b3) = (*x0, mul(w[1], *x1), mul(w[0], *x2), mul(w[2], *x3));
                    let (s, d) = (
                        Complex { re: a0.re + b1.re, im: a0.im + b1.im },
                        Complex { re: a0.re - b1.re, im: a0.im - b1.im },
                    );
                    let (t, u) = (
                        Complex { re: b2.re + b3.re, im: b2.im + b3.im },
                        Complex { re: b2.re - b3.re, im: b2.im - b3.im },
                    );
                    *x0 = Complex { re: s.re + t.re, im: s.im + t.im };
                    *x2 = Complex { re: s.re - t.re, im: s.im - t.im };
                    // d ∓ i·u
                    *x1 = Complex { re: d.re + u.im, im: d.im - u.re };
                    *x3 = Complex { re: d.re - u.im, im: d.im + u.re };
                }
            }
            quarter *= 4;
        }
    }
}

/// Energy spectral densities of zero-padded ranges of one sample interval.
#[derive(Clone, Debug)]
pub struct EsdPlan {
    fft: Fft,
    dt: f64,
    scratch: Vec<Complex>,
}

impl EsdPlan {
    /// Plans ESDs of length `n` (power of two) for sample interval `dt` (s).
    pub fn new(n: usize, dt: f64) -> Self {
        Self { fft: Fft::new(n), dt, scratch: alloc::vec![Complex::default(); n] }
    }

    /// Heap bytes held by the plan (twiddles, bit-reversal table, scratch).
    pub fn heap_bytes(&self) -> usize {
        self.fft.heap_bytes() + self.scratch.capacity() * core::mem::size_of::<Complex>()
    }

    /// Transform length (the padded range length in samples).
    pub fn len(&self) -> usize {
        self.fft.len()
    }

    /// Whether the length is zero (never).
    pub fn is_empty(&self) -> bool {
        self.fft.is_empty()
    }

    /// Frequency resolution, Hz.
    pub fn df(&self) -> f64 {
        1.0 / (self.fft.len() as f64 * self.dt)
    }

    /// Frequency of bin `k`, Hz.
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.df()
    }

    /// Writes the ESD of `x` zero-padded to the plan's length into `out[..n/2 + 1]` (bins 0..=Nyquist).
    /// `x` longer than the plan is truncated to it. Returns the number of bins written.
    pub fn esd(&mut self, x: &[f64], out: &mut [f64]) -> usize {
        let n = self.fft.len();
        for (i, c) in self.scratch.iter_mut().enumerate() {
            *c = Complex { re: x.get(i).copied().unwrap_or(0.0), im: 0.0 };
        }
        self.fft.process(&mut self.scratch);
        let bins = (n / 2 + 1).min(out.len());
        for (k, e) in out.iter_mut().take(bins).enumerate() {
            let c = self.scratch[k];
            *e = self.dt * self.dt * (c.re * c.re + c.im * c.im);
        }
        bins
    }

    /// The ESDs of two signals from one transform (as [`EsdPlan::esd`] of each): `x + i·y` is transformed
    /// once and split by the symmetry of real signals' spectra, `X_k = (Z_k + Z*_{N−k}) / 2`,
    /// `Y_k = (Z_k − Z*_{N−k}) / 2i`. Returns the number of bins written to each output.
    pub fn esd_pair(&mut self, x: &[f64], y: &[f64], out_x: &mut [f64], out_y: &mut [f64]) -> usize {
        let n = self.fft.len();
        for (i, c) in self.scratch.iter_mut().enumerate() {
            *c = Complex { re: x.get(i).copied().unwrap_or(0.0), im: y.get(i).copied().unwrap_or(0.0) };
        }
        self.fft.process(&mut self.scratch);
        let bins = (n / 2 + 1).min(out_x.len()).min(out_y.len());
        let dt2 = self.dt * self.dt;
        for k in 0..bins {
            let z = self.scratch[k];
            let w = self.scratch[(n - k) % n];
            // X_k = ((z.re + w.re) + i(z.im − w.im)) / 2, Y_k = ((z.im + w.im) − i(z.re − w.re)) / 2.
            let (xr, xi) = (0.5 * (z.re + w.re), 0.5 * (z.im - w.im));
            let (yr, yi) = (0.5 * (z.im + w.im), -0.5 * (z.re - w.re));
            out_x[k] = dt2 * (xr * xr + xi * xi);
            out_y[k] = dt2 * (yr * yr + yi * yi);
        }
        bins
    }

    /// Maximum of `esd` over bins with frequency ≤ `f_max` (bin 0 included): `(value, frequency)`.
    pub fn max_up_to(&self, esd: &[f64], f_max: f64) -> (f64, f64) {
        let mut best = (0.0, 0.0);
        for (k, &e) in esd.iter().enumerate() {
            let f = self.frequency(k);
            if f > f_max + 1e-9 {
                break;
            }
            if e > best.0 {
                best = (e, f);
            }
        }
        best
    }
}

/// A second-order Butterworth high-pass (bilinear transform, pre-warped to its cutoff) run forward and then
/// backward over a signal: zero phase, so it moves no kick in time, with the magnitude response squared,
/// `1 / (1 + (tan(π f_c Δt) / tan(π f Δt))⁴)`. Each pass starts in the steady state of its first sample, as
/// if the signal had held that value before it, so a log's level at either end starts no transient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HighPass {
    b: [f64; 3],
    a: [f64; 2],
}

impl HighPass {
    /// The filter with its −3 dB point (of one pass) at `cutoff_hz`, for samples `dt` apart.
    #[must_use]
    pub fn new(cutoff_hz: f64, dt: f64) -> Self {
        let angle = core::f64::consts::PI * cutoff_hz * dt;
        let k = crate::math::sin(angle) / crate::math::cos(angle);
        let root2 = core::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + root2 * k + k * k);
        Self { b: [norm, -2.0 * norm, norm], a: [2.0 * (k * k - 1.0) * norm, (1.0 - root2 * k + k * k) * norm] }
    }

    /// Filters `x` in place, forward and backward.
    pub fn apply_zero_phase(&self, x: &mut [f64]) {
        self.pass(x.iter_mut());
        self.pass(x.iter_mut().rev());
    }

    /// One pass (transposed direct form II). A high-pass's steady output for a constant input is zero, so the
    /// starting state is that of the first sample held.
    fn pass<'a>(&self, mut x: impl Iterator<Item = &'a mut f64>) {
        let Some(first) = x.next() else { return };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let x0 = *first;
        let (mut z1, mut z2) = (-b0 * x0, b2 * x0);
        let mut step = |v: &mut f64| {
            let input = *v;
            let out = b0 * input + z1;
            z1 = b1 * input - a1 * out + z2;
            z2 = b2 * input - a2 * out;
            *v = out;
        };
        step(first);
        for v in x {
            step(v);
        }
    }
}

/// An ideal band-pass of two real signals at once: each has its mean removed, is zero-padded to the plan's
/// length, and keeps only the DFT bins of `lo_hz ≤ |f| ≤ hi_hz` (the pair runs as one complex signal
/// `a + i·b`, which a real, even filter keeps apart). Zero-phase, so it moves no peak in time; the padding
/// keeps the circular wrap-around of the two ends apart. The forward transform is kept, so that further
/// bands of the same pair ([`BandPass::band_again`]) cost only their inverse transform.
#[derive(Clone, Debug)]
pub struct BandPass {
    fft: Fft,
    dt: f64,
    lo_hz: f64,
    hi_hz: f64,
    /// The forward transform of the last pair, and the length of that pair.
    spectrum: Vec<Complex>,
    used: usize,
    scratch: Vec<Complex>,
    /// The narrow band's plan and buffer, [`NARROW_DECIMATION`] times shorter.
    narrow_fft: Fft,
    narrow: Vec<Complex>,
}

/// The narrow band of [`BandPass::apply_with_narrow`] comes out at every this many samples: its content lies
/// far below the slower rate's Nyquist frequency, and the shorter inverse transform costs a fifth.
pub const NARROW_DECIMATION: usize = 4;

impl BandPass {
    /// Plans a band-pass of signals up to `n` samples (a power of two) at interval `dt` (s).
    pub fn new(n: usize, dt: f64, lo_hz: f64, hi_hz: f64) -> Self {
        Self {
            fft: Fft::new(n),
            dt,
            lo_hz,
            hi_hz,
            spectrum: alloc::vec![Complex::default(); n],
            used: 0,
            scratch: alloc::vec![Complex::default(); n],
            narrow_fft: Fft::new((n / NARROW_DECIMATION).max(2)),
            narrow: alloc::vec![Complex::default(); (n / NARROW_DECIMATION).max(2)],
        }
    }

    /// The longest signal it filters, samples.
    pub fn len(&self) -> usize {
        self.fft.len()
    }

    /// Whether the length is zero (never).
    pub fn is_empty(&self) -> bool {
        self.fft.is_empty()
    }

    /// Heap bytes held (twiddles, bit-reversal table, spectrum and scratch).
    pub fn heap_bytes(&self) -> usize {
        self.fft.heap_bytes()
            + self.narrow_fft.heap_bytes()
            + (self.spectrum.capacity() + self.scratch.capacity() + self.narrow.capacity())
                * core::mem::size_of::<Complex>()
    }

    /// Filters `a` into `out_a` and `b` into `out_b` (all of one length, at most [`BandPass::len`]; longer
    /// inputs are cut to it).
    pub fn apply(&mut self, a: &[f64], b: &[f64], out_a: &mut [f64], out_b: &mut [f64]) {
        self.forward(a, b, out_a.len().min(out_b.len()));
        self.band_again(self.hi_hz, out_a, out_b);
    }

    /// The band from the plan's lower edge up to `hi_hz` (which may lie above the plan's upper edge) of the
    /// pair last filtered, into `out_a` and `out_b` (the pair's length of them). The forward transform is
    /// the last call's; an inverse transform is all it costs.
    pub fn band_again(&mut self, hi_hz: f64, out_a: &mut [f64], out_b: &mut [f64]) {
        let m = self.used.min(out_a.len()).min(out_b.len());
        if m > 0 {
            self.inverse(hi_hz, &mut out_a[..m], &mut out_b[..m]);
        }
    }

    /// [`BandPass::apply`], and from the same forward transform also the narrower band up to
    /// `narrow_hi_hz` (below the plan's upper edge and below `1 / (2·NARROW_DECIMATION·dt)`) into `narrow_a`
    /// and `narrow_b` at every [`NARROW_DECIMATION`]-th sample: `narrow_a[j]` is the filtered `a` at sample
    /// `NARROW_DECIMATION·j`, for `j` up to the input's length / `NARROW_DECIMATION` (rounded up).
    #[allow(clippy::too_many_arguments)] // two pairs in, two pairs out: a struct would only rename them
    pub fn apply_with_narrow(
        &mut self,
        a: &[f64],
        b: &[f64],
        narrow_hi_hz: f64,
        out_a: &mut [f64],
        out_b: &mut [f64],
        narrow_a: &mut [f64],
        narrow_b: &mut [f64],
    ) {
        let m = self.forward(a, b, out_a.len().min(out_b.len()));
        if m == 0 {
            return;
        }
        // The narrow band's bins, the negative frequencies at the short buffer's end: an inverse transform of
        // the short length gives the signal at every NARROW_DECIMATION-th sample (the bins outside it are 0).
        let (n, short) = (self.fft.len(), self.narrow.len());
        let df = 1.0 / (n as f64 * self.dt);
        for (j, c) in self.narrow.iter_mut().enumerate() {
            let k = if j < short / 2 { j } else { n - (short - j) };
            let f = k.min(n - k) as f64 * df;
            *c = if f < self.lo_hz || f > narrow_hi_hz || j == short / 2 {
                Complex::default()
            } else {
                // Conjugated, so that the forward transform below runs as the inverse.
                Complex { re: self.spectrum[k].re, im: -self.spectrum[k].im }
            };
        }
        self.narrow_fft.process(&mut self.narrow);
        let scale = 1.0 / n as f64;
        let kept = m.div_ceil(NARROW_DECIMATION).min(short);
        for (j, (na, nb)) in narrow_a.iter_mut().zip(narrow_b.iter_mut()).take(kept).enumerate() {
            *na = self.narrow[j].re * scale;
            *nb = -self.narrow[j].im * scale;
        }
        self.band_again(self.hi_hz, out_a, out_b);
    }

    /// The pair `a + i·b` (means removed, zero-padded) transformed into `self.spectrum`; returns the length
    /// used (the shortest of the inputs, `out_len` and the plan), also kept for [`BandPass::band_again`].
    fn forward(&mut self, a: &[f64], b: &[f64], out_len: usize) -> usize {
        let n = self.fft.len();
        let m = a.len().min(b.len()).min(out_len).min(n);
        self.used = m;
        if m == 0 {
            return 0;
        }
        let mean = |x: &[f64]| x.iter().sum::<f64>() / m as f64;
        let (ma, mb) = (mean(&a[..m]), mean(&b[..m]));
        for (i, c) in self.spectrum.iter_mut().enumerate() {
            *c = if i < m { Complex { re: a[i] - ma, im: b[i] - mb } } else { Complex::default() };
        }
        self.fft.process(&mut self.spectrum);
        m
    }

    /// The bins of `lo_hz ≤ |f| ≤ hi_hz` of the kept spectrum, copied into the scratch buffer (the rest
    /// zeroed) and transformed back into the pair's two outputs.
    fn inverse(&mut self, hi_hz: f64, out_a: &mut [f64], out_b: &mut [f64]) {
        let n = self.fft.len();
        let df = 1.0 / (n as f64 * self.dt);
        for (k, (c, s)) in self.scratch.iter_mut().zip(&self.spectrum).enumerate() {
            let f = k.min(n - k) as f64 * df;
            // Conjugated, so that the forward transform below runs as the inverse.
            *c = if f < self.lo_hz || f > hi_hz { Complex::default() } else { Complex { re: s.re, im: -s.im } };
        }
        self.fft.process(&mut self.scratch);
        let scale = 1.0 / n as f64;
        for (i, (a, b)) in out_a.iter_mut().zip(out_b.iter_mut()).enumerate() {
            *a = self.scratch[i].re * scale;
            *b = -self.scratch[i].im * scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    /// `m` normal draws of `rng`, times `scale`, plus `offset`.
    fn noisy(rng: &mut Rng, m: usize, scale: f64, offset: f64) -> Vec<f64> {
        (0..m).map(|_| rng.normal() * scale + offset).collect()
    }

    /// Each pair of samples equal to 1e-12.
    fn assert_equal(got: &[f64], want: &[f64]) {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{g} vs {w}");
        }
    }

    fn naive_dft(x: &[f64], n: usize) -> Vec<Complex> {
        (0..n)
            .map(|k| {
                let mut s = Complex::default();
                for (i, v) in x.iter().enumerate().take(n) {
                    let a = -2.0 * core::f64::consts::PI * (k * i) as f64 / n as f64;
                    s.re += v * cos(a);
                    s.im += v * sin(a);
                }
                s
            })
            .collect()
    }

    #[test]
    fn fft_matches_naive_dft() {
        let mut rng = Rng::new(1);
        for n in [2, 4, 8, 16, 64, 256, 512, 1024] {
            let x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let mut buf: Vec<Complex> = x.iter().map(|&re| Complex { re, im: 0.0 }).collect();
            Fft::new(n).process(&mut buf);
            for (a, b) in buf.iter().zip(naive_dft(&x, n)) {
                assert!((a.re - b.re).abs() < 1e-9 && (a.im - b.im).abs() < 1e-9, "n={n}");
            }
        }
    }

    #[test]
    fn esd_of_zero_padded_range_matches_naive_dft_and_parseval() {
        let mut rng = Rng::new(2);
        let x = noisy(&mut rng, 137, 1.0, 0.0);
        let dt = 0.01;
        let mut plan = EsdPlan::new(512, dt);
        let mut esd = alloc::vec![0.0; 257];
        assert_eq!(plan.esd(&x, &mut esd), 257);
        let reference = naive_dft(&x, 512);
        for k in 0..257 {
            let e = dt * dt * (reference[k].re.powi(2) + reference[k].im.powi(2));
            assert!((esd[k] - e).abs() < 1e-12 * e.max(1.0), "bin {k}");
        }
        // Parseval over the full (two-sided) spectrum: bins 1..N/2-1 count twice.
        let energy: f64 = x.iter().map(|v| v * v * dt).sum();
        let two_sided: f64 = esd[0] + esd[256] + 2.0 * esd[1..256].iter().sum::<f64>();
        assert!((two_sided * plan.df() - energy).abs() < 1e-9 * energy);
    }

    #[test]
    fn bin_frequencies_and_peak_of_a_sine() {
        let dt = 0.01;
        let mut plan = EsdPlan::new(512, dt);
        assert!((plan.df() - 100.0 / 512.0).abs() < 1e-15);
        // A 1.5625 Hz sine (exactly bin 8) over 5.12 s peaks there.
        let x: Vec<f64> = (0..512).map(|i| sin(2.0 * core::f64::consts::PI * 1.5625 * i as f64 * dt)).collect();
        let mut esd = alloc::vec![0.0; 257];
        plan.esd(&x, &mut esd);
        let (peak, f) = plan.max_up_to(&esd, 5.0);
        assert!((f - 1.5625).abs() < 1e-12);
        // |X_8| = N/2 → E = (dt·N/2)² = 2.56² .
        assert!((peak - 2.56f64.powi(2)).abs() < 1e-9);
        // Above 5 Hz is not searched.
        let y: Vec<f64> = (0..512).map(|i| sin(2.0 * core::f64::consts::PI * 8.0 * i as f64 * dt)).collect();
        plan.esd(&y, &mut esd);
        assert!(plan.max_up_to(&esd, 5.0).0 < 1e-3);
    }

    #[test]
    fn band_pass_matches_a_naive_dft_filter_for_both_signals_of_the_pair() {
        let mut rng = Rng::new(3);
        let (n, m, dt) = (256, 200, 0.01);
        let (a, b) = (noisy(&mut rng, m, 1.0, 3.0), noisy(&mut rng, m, 1.0, -1.0));
        let mut band = BandPass::new(n, dt, 0.4, 4.0);
        let (mut fa, mut fb) = (alloc::vec![0.0; m], alloc::vec![0.0; m]);
        band.apply(&a, &b, &mut fa, &mut fb);
        // Reference: each signal alone, mean removed, zero-padded, bins outside the band zeroed, inverse DFT.
        let reference = |x: &[f64]| -> Vec<f64> {
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            let centred: Vec<f64> = x.iter().map(|v| v - mean).collect();
            let spectrum = naive_dft(&centred, n);
            (0..m)
                .map(|i| {
                    let mut s = 0.0;
                    for (k, c) in spectrum.iter().enumerate() {
                        let f = k.min(n - k) as f64 / (n as f64 * dt);
                        if (0.4..=4.0).contains(&f) {
                            let w = 2.0 * core::f64::consts::PI * (k * i) as f64 / n as f64;
                            s += c.re * cos(w) - c.im * sin(w);
                        }
                    }
                    s / n as f64
                })
                .collect()
        };
        for (got, want) in [(&fa, reference(&a)), (&fb, reference(&b))] {
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() < 1e-9, "{g} vs {w}");
            }
        }
        // A 2 Hz sine (bin 5.12: inside) passes mostly, a 10 Hz one is removed mostly.
        let sine =
            |f: f64| -> Vec<f64> { (0..m).map(|i| sin(2.0 * core::f64::consts::PI * f * i as f64 * dt)).collect() };
        band.apply(&sine(2.0), &sine(10.0), &mut fa, &mut fb);
        assert!(rms(&fa) > 0.6 && rms(&fb) < 0.1, "{} {}", rms(&fa), rms(&fb));
    }

    #[test]
    fn the_narrow_band_equals_its_own_band_pass_and_leaves_the_wide_one_unchanged() {
        let mut rng = Rng::new(5);
        let m = 700;
        let (a, b) = (noisy(&mut rng, m, 1.0, 1.0), noisy(&mut rng, m, 2.0, 0.0));
        let mut both = BandPass::new(1024, 0.01, 0.4, 4.0);
        let mut wide = BandPass::new(1024, 0.01, 0.4, 4.0);
        let mut narrow = BandPass::new(1024, 0.01, 0.4, 2.5);
        let mut out: [Vec<f64>; 8] = core::array::from_fn(|_| alloc::vec![0.0; m]);
        let [wa, wb, na, nb, ra, rb, sa, sb] = &mut out;
        both.apply_with_narrow(&a, &b, 2.5, wa, wb, na, nb);
        wide.apply(&a, &b, ra, rb);
        narrow.apply(&a, &b, sa, sb);
        assert_equal(wa, ra);
        assert_equal(wb, rb);
        // The narrow outputs are the full-rate narrow band at every NARROW_DECIMATION-th sample.
        for (got, want) in [(&*na, &*sa), (&*nb, &*sb)] {
            for j in 0..m.div_ceil(NARROW_DECIMATION) {
                let (g, w) = (got[j], want[j * NARROW_DECIMATION]);
                assert!((g - w).abs() < 1e-12, "sample {j}: {g} vs {w}");
            }
        }
        // The narrow band really is narrower: a 3 Hz sine passes the wide band only.
        let sine: Vec<f64> = (0..m).map(|i| sin(2.0 * core::f64::consts::PI * 3.0 * i as f64 * 0.01)).collect();
        both.apply_with_narrow(&sine, &sine, 2.5, wa, wb, na, nb);
        let kept = m.div_ceil(NARROW_DECIMATION);
        assert!(rms(wa) > 0.6 && rms(&na[..kept]) < 0.1, "{} {}", rms(wa), rms(&na[..kept]));
    }

    #[test]
    fn a_band_again_equals_its_own_band_pass_of_the_same_pair() {
        let mut rng = Rng::new(6);
        let m = 600;
        let (a, b) = (noisy(&mut rng, m, 1.0, 0.5), noisy(&mut rng, m, 3.0, 0.0));
        let mut shared = BandPass::new(1024, 0.01, 0.4, 4.0);
        let mut own = BandPass::new(1024, 0.01, 0.4, 8.0);
        let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| alloc::vec![0.0; m]);
        let [fa, fb, ga, gb, wa, wb] = &mut out;
        shared.apply(&a, &b, fa, fb);
        shared.band_again(8.0, ga, gb);
        own.apply(&a, &b, wa, wb);
        assert_equal(ga, wa);
        assert_equal(gb, wb);
        // The wider band keeps what the plan's own band took out: a 6 Hz sine.
        let sine: Vec<f64> = (0..m).map(|i| sin(2.0 * core::f64::consts::PI * 6.0 * i as f64 * 0.01)).collect();
        shared.apply(&sine, &sine, fa, fb);
        shared.band_again(8.0, ga, gb);
        assert!(rms(fa) < 0.05 && rms(ga) > 0.65, "{} {}", rms(fa), rms(ga));
    }

    #[test]
    fn esd_pair_equals_two_single_esds() {
        let mut rng = Rng::new(4);
        let (x, y) = (noisy(&mut rng, 300, 1.0, 0.0), noisy(&mut rng, 137, 3.0, 0.0));
        let mut plan = EsdPlan::new(512, 0.01);
        let (mut ex, mut ey, mut px, mut py) =
            (alloc::vec![0.0; 257], alloc::vec![0.0; 257], alloc::vec![0.0; 257], alloc::vec![0.0; 257]);
        plan.esd(&x, &mut ex);
        plan.esd(&y, &mut ey);
        assert_eq!(plan.esd_pair(&x, &y, &mut px, &mut py), 257);
        for k in 0..257 {
            assert!((px[k] - ex[k]).abs() < 1e-12 * ex[k].max(1e-3), "x bin {k}");
            assert!((py[k] - ey[k]).abs() < 1e-12 * ey[k].max(1e-3), "y bin {k}");
        }
    }

    #[test]
    fn high_pass_gain_follows_the_butterworth_closed_form() {
        let (dt, cutoff) = (0.01, 4.0);
        let filter = HighPass::new(cutoff, dt);
        for f in [0.8, 2.0, 4.0, 6.0, 12.0, 30.0] {
            let n = 2000;
            let mut x: Vec<f64> = (0..n).map(|i| sin(2.0 * core::f64::consts::PI * f * i as f64 * dt)).collect();
            filter.apply_zero_phase(&mut x);
            // Amplitude over whole periods in the middle, away from the ends' start-up.
            let mid = &x[600..1400];
            let amplitude = crate::math::sqrt(2.0 * mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64);
            let tan = |h: f64| sin(core::f64::consts::PI * h * dt) / cos(core::f64::consts::PI * h * dt);
            let expected = 1.0 / (1.0 + (tan(cutoff) / tan(f)).powi(4));
            assert!((amplitude - expected).abs() < 0.01 * expected.max(0.01), "{f} Hz: {amplitude} vs {expected}");
        }
    }

    #[test]
    fn high_pass_starts_in_steady_state_and_moves_no_kick() {
        let filter = HighPass::new(4.0, 0.01);
        let mut level = [9.81; 300];
        filter.apply_zero_phase(&mut level);
        assert!(level.iter().all(|v| v.abs() < 1e-9), "a constant log is removed whole, ends included");
        // A symmetric pulse on a ramp: the output stays symmetric about the pulse.
        let mut x: Vec<f64> = (0..400).map(|i| 0.01 * i as f64).collect();
        for k in 0..9 {
            x[196 + k] += [1.0, 2.0, 3.0, 4.0, 5.0, 4.0, 3.0, 2.0, 1.0][k];
        }
        filter.apply_zero_phase(&mut x);
        let peak = (0..400).max_by(|&i, &j| x[i].total_cmp(&x[j])).unwrap_or(0);
        assert_eq!(peak, 200);
        for k in 1..20 {
            assert!((x[200 - k] - x[200 + k]).abs() < 1e-3, "asymmetric at ±{k}");
        }
    }
}

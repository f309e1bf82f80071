//! Spectra: a planned radix-4 FFT, the energy spectral density of zero-padded ranges, and an ideal
//! (brick-wall) band-pass of a pair of signals.
//!
//! The FFT is planned once (twiddles and bit-reversal table at set-up) and runs on a caller's buffers, so
//! computing a spectrum allocates nothing. ESD convention (the paper's): `E(f_k) = |Δt·X_k|²`
//! with `X_k = Σ x_n·e^{−2πikn/N}` and `f_k = k / (N·Δt)`; Parseval: `Σ x_n²·Δt = Σ_k E(f_k)·Δf`.

use alloc::vec::Vec;

use crate::math::{cos, sin};

/// The baseline's radix-4 passes compute this many neighbouring butterflies at once, each lane with the
/// operations of one butterfly in their order: the compiler packs the lanes into vector instructions (two f64
/// fill SSE2's registers; four ran slower there), and every output keeps the bits it has when the butterflies
/// run one at a time. On the AVX2 path ([`crate::vector`]) the passes whose quarters hold at least
/// [`WIDE_LANES`] values run that many at once, from twiddles laid out for them: the same operations, the same
/// bits.
const LANES: usize = 2;

/// Butterflies at once on the AVX2 path (four f64 fill its registers).
const WIDE_LANES: usize = 4;

/// One value per lane.
type Lanes<const L: usize> = [f64; L];

#[inline(always)]
fn add<const L: usize>(a: Lanes<L>, b: Lanes<L>) -> Lanes<L> {
    core::array::from_fn(|l| a[l] + b[l])
}

#[inline(always)]
fn sub<const L: usize>(a: Lanes<L>, b: Lanes<L>) -> Lanes<L> {
    core::array::from_fn(|l| a[l] - b[l])
}

/// The complex product `w·x` of split parts, `(re, im)`.
#[inline(always)]
fn mul<const L: usize>(wr: Lanes<L>, wi: Lanes<L>, xr: Lanes<L>, xi: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    (core::array::from_fn(|l| wr[l] * xr[l] - wi[l] * xi[l]), core::array::from_fn(|l| wr[l] * xi[l] + wi[l] * xr[l]))
}

/// The first `L` values of `x`.
#[inline(always)]
fn load<const L: usize>(x: &[f64]) -> Lanes<L> {
    core::array::from_fn(|l| x[l])
}

/// An iterative decimation-in-time FFT of one power-of-two length on split real and imaginary parts:
/// radix-4 passes (three twiddle products per four outputs, half the passes over the buffer of radix 2),
/// after one radix-2 stage when the length is an odd power of two. The input is read once, in bit-reversed
/// order, by the first stage, whose twiddles are all 1.
#[derive(Clone, Debug)]
pub struct Fft {
    n: usize,
    /// The twiddles of the radix-4 pass that joins quarters of length `h ≥ 2`, at `6h..12h`, in groups of
    /// `LANES`: for the butterflies `k..k + LANES` the real parts of their `w`, then the imaginary parts,
    /// then those of `w²` and of `w³` (`w = e^{−2πik/(4h)}`).
    twiddles: Vec<f64>,
    /// The same twiddles in groups of [`WIDE_LANES`], for the passes of quarters of at least that many.
    wide_twiddles: Vec<f64>,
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
            (cos(a), sin(a))
        };
        // Quarters are at most n / 4, so the last pass's twiddles end before 3n.
        let layout = |lanes: usize| {
            let mut twiddles = alloc::vec![0.0; 3 * n];
            // The first stage's only twiddle is 1: it runs without them.
            let mut quarter = Self::first_stage(n);
            while quarter < n {
                let stride = n / (4 * quarter);
                if quarter >= lanes {
                    for k in 0..quarter {
                        let group = 6 * quarter + 6 * lanes * (k / lanes) + k % lanes;
                        for power in 0..3 {
                            let (re, im) = twiddle((power + 1) * k * stride);
                            twiddles[group + 2 * power * lanes] = re;
                            twiddles[group + (2 * power + 1) * lanes] = im;
                        }
                    }
                }
                quarter *= 4;
            }
            twiddles
        };
        let (twiddles, wide_twiddles) = (layout(LANES), layout(WIDE_LANES));
        let bits = n.trailing_zeros();
        let bit_reverse = (0..n as u32).map(|i| i.reverse_bits() >> (32 - bits)).collect();
        Self { n, twiddles, wide_twiddles, bit_reverse }
    }

    /// The block length of the first stage, whose twiddles are all 1: 2 (a radix-2 stage) for odd powers
    /// of two, else 4 (the first radix-4 pass). The radix-4 pass after it joins quarters of this length.
    fn first_stage(n: usize) -> usize {
        if n.trailing_zeros() % 2 == 1 {
            2
        } else {
            4
        }
    }

    /// Length.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Heap bytes held (twiddles and bit-reversal table).
    pub fn heap_bytes(&self) -> usize {
        (self.twiddles.capacity() + self.wide_twiddles.capacity()) * core::mem::size_of::<f64>()
            + self.bit_reverse.capacity() * core::mem::size_of::<u32>()
    }

    /// Whether the length is zero (never).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Forward transform of the sequence `input(i) = (re, im)`, `i < len()`, into `re` and `im` (each of
    /// [`Fft::len`] values). `input` is called once per index; the callers build their sequences in it
    /// (zero padding, means removed, a band's bins kept), so that the sequence is never stored apart.
    pub fn transform(&self, input: impl Fn(usize) -> (f64, f64), re: &mut [f64], im: &mut [f64]) {
        transform(self, input, re, im);
    }

    /// [`Fft::transform`], its passes `wide` or not ([`Fft::passes`]), inlined into both compilations of
    /// [`transform`].
    #[inline(always)]
    fn transform_inline(&self, input: impl Fn(usize) -> (f64, f64), re: &mut [f64], im: &mut [f64], wide: bool) {
        let n = self.n;
        let (re, im) = (&mut re[..n], &mut im[..n]);
        // The input at a block's positions, through the block's entries of the bit-reversal table.
        let at = |reversed: &[u32], t: usize| input(reversed[t] as usize);
        let blocks = Self::first_stage(n);
        let chunks =
            re.chunks_exact_mut(blocks).zip(im.chunks_exact_mut(blocks)).zip(self.bit_reverse.chunks_exact(blocks));
        if blocks == 2 {
            for ((r, i), reversed) in chunks {
                first_pair([at(reversed, 0), at(reversed, 1)], r, i);
            }
        } else {
            for ((r, i), reversed) in chunks {
                first_quad([at(reversed, 0), at(reversed, 1), at(reversed, 2), at(reversed, 3)], r, i);
            }
        }
        self.passes(re, im, wide);
    }

    /// [`Fft::transform`] of a sequence that is zero but at the indices `k` with `min(k, n − k)` in `band`
    /// (a band of frequencies of both signs), where it is `input(k)`: the first stage writes its blocks
    /// that hold none of them as zeros (the sums of zeros it would compute), without reading or adding.
    pub fn transform_band(
        &self,
        band: core::ops::Range<usize>,
        input: impl Fn(usize) -> (f64, f64),
        re: &mut [f64],
        im: &mut [f64],
    ) {
        transform_band(self, band, input, re, im);
    }

    /// [`Fft::transform_band`], its passes `wide` or not, inlined into both compilations of [`transform_band`].
    #[inline(always)]
    fn transform_band_inline(
        &self,
        band: core::ops::Range<usize>,
        input: impl Fn(usize) -> (f64, f64),
        re: &mut [f64],
        im: &mut [f64],
        wide: bool,
    ) {
        let n = self.n;
        let (re, im) = (&mut re[..n], &mut im[..n]);
        let in_band = |k: u32| band.contains(&(k as usize).min(n - k as usize));
        let at = |k: u32| if in_band(k) { input(k as usize) } else { (0.0, 0.0) };
        let blocks = Self::first_stage(n);
        for ((r, i), reversed) in
            re.chunks_exact_mut(blocks).zip(im.chunks_exact_mut(blocks)).zip(self.bit_reverse.chunks_exact(blocks))
        {
            if !reversed.iter().any(|&k| in_band(k)) {
                r.fill(0.0);
                i.fill(0.0);
            } else if blocks == 2 {
                first_pair([at(reversed[0]), at(reversed[1])], r, i);
            } else {
                first_quad([at(reversed[0]), at(reversed[1]), at(reversed[2]), at(reversed[3])], r, i);
            }
        }
        self.passes(re, im, wide);
    }

    /// The radix-4 passes after the first stage: [`LANES`] butterflies at once, or [`WIDE_LANES`] where `wide`
    /// and the quarters hold that many.
    #[inline(always)]
    fn passes(&self, re: &mut [f64], im: &mut [f64], wide: bool) {
        let n = self.n;
        let mut quarter = Self::first_stage(n);
        while quarter < n {
            let blocks = re.chunks_exact_mut(4 * quarter).zip(im.chunks_exact_mut(4 * quarter));
            if wide && quarter >= WIDE_LANES {
                let twiddles = &self.wide_twiddles[6 * quarter..12 * quarter];
                for (block_re, block_im) in blocks {
                    radix4::<WIDE_LANES>(block_re, block_im, twiddles);
                }
            } else {
                let twiddles = &self.twiddles[6 * quarter..12 * quarter];
                for (block_re, block_im) in blocks {
                    radix4::<LANES>(block_re, block_im, twiddles);
                }
            }
            quarter *= 4;
        }
    }
}

crate::vector::dispatch! {
    /// [`Fft::transform`] for the processor's vector width.
    fn transform(fft: &Fft, input: impl Fn(usize) -> (f64, f64), re: &mut [f64], im: &mut [f64]) {
        fft.transform_inline(input, re, im, WIDE);
    }
}

crate::vector::dispatch! {
    /// [`Fft::transform_band`] for the processor's vector width.
    fn transform_band(
        fft: &Fft,
        band: core::ops::Range<usize>,
        input: impl Fn(usize) -> (f64, f64),
        re: &mut [f64],
        im: &mut [f64],
    ) {
        fft.transform_band_inline(band, input, re, im, WIDE);
    }
}

/// The radix-2 stage of a pair of inputs into `re` and `im`: its twiddle is 1, so sums and differences.
#[inline(always)]
fn first_pair([a, b]: [(f64, f64); 2], r: &mut [f64], i: &mut [f64]) {
    (r[0], i[0]) = (a.0 + b.0, a.1 + b.1);
    (r[1], i[1]) = (a.0 - b.0, a.1 - b.1);
}

/// The first radix-4 pass of four inputs into `re` and `im`: its twiddle is 1 (`w¹ = w² = w³`), so
/// [`radix4`]'s butterfly without its products.
#[inline(always)]
fn first_quad([a0, b1, b2, b3]: [(f64, f64); 4], r: &mut [f64], i: &mut [f64]) {
    let (s, d) = ((a0.0 + b1.0, a0.1 + b1.1), (a0.0 - b1.0, a0.1 - b1.1));
    let (t, u) = ((b2.0 + b3.0, b2.1 + b3.1), (b2.0 - b3.0, b2.1 - b3.1));
    (r[0], i[0]) = (s.0 + t.0, s.1 + t.1);
    (r[2], i[2]) = (s.0 - t.0, s.1 - t.1);
    (r[1], i[1]) = (d.0 + u.1, d.1 - u.0);
    (r[3], i[3]) = (d.0 - u.1, d.1 + u.0);
}

/// A quarter's values, `L` butterflies' at a time.
#[inline(always)]
fn lanes<const L: usize>(x: &mut [f64]) -> core::slice::ChunksExactMut<'_, f64> {
    x.chunks_exact_mut(L)
}

/// One radix-4 butterfly block of `4h` values, `h = twiddles.len() / 6`, `L` butterflies at a time (the
/// twiddles laid out in groups of `L`): its quarters hold, in bit-reversed order, the transforms of the samples
/// ≡ 0, 2, 1, 3 (mod 4), which it joins in place. Inlined into the pass's loop: a call per block cost more than
/// the short quarters' butterflies.
#[inline(always)]
fn radix4<const L: usize>(re: &mut [f64], im: &mut [f64], twiddles: &[f64]) {
    let quarter = twiddles.len() / 6;
    let (r01, r23) = re.split_at_mut(2 * quarter);
    let ((r0, r1), (r2, r3)) = (r01.split_at_mut(quarter), r23.split_at_mut(quarter));
    let (i01, i23) = im.split_at_mut(2 * quarter);
    let ((i0, i1), (i2, i3)) = (i01.split_at_mut(quarter), i23.split_at_mut(quarter));
    for ((((((((r0, i0), r1), i1), r2), i2), r3), i3), w) in lanes::<L>(r0)
        .zip(lanes::<L>(i0))
        .zip(lanes::<L>(r1))
        .zip(lanes::<L>(i1))
        .zip(lanes::<L>(r2))
        .zip(lanes::<L>(i2))
        .zip(lanes::<L>(r3))
        .zip(lanes::<L>(i3))
        .zip(twiddles.chunks_exact(6 * L))
    {
        let w = |part: usize| load::<L>(&w[part * L..]);
        // All loads before the first store: the lanes' values are then free to move together.
        let (a0r, a0i) = (load::<L>(r0), load::<L>(i0));
        // X = (a0 + w²a1) + w(a2 + w²a3) and its three shifts by a quarter.
        let (b1r, b1i) = mul(w(2), w(3), load(r1), load(i1));
        let (b2r, b2i) = mul(w(0), w(1), load(r2), load(i2));
        let (b3r, b3i) = mul(w(4), w(5), load(r3), load(i3));
        let (sr, si, dr, di) = (add(a0r, b1r), add(a0i, b1i), sub(a0r, b1r), sub(a0i, b1i));
        let (tr, ti, ur, ui) = (add(b2r, b3r), add(b2i, b3i), sub(b2r, b3r), sub(b2i, b3i));
        r0.copy_from_slice(&add(sr, tr));
        i0.copy_from_slice(&add(si, ti));
        r2.copy_from_slice(&sub(sr, tr));
        i2.copy_from_slice(&sub(si, ti));
        // d ∓ i·u
        r1.copy_from_slice(&add(dr, ui));
        i1.copy_from_slice(&sub(di, ur));
        r3.copy_from_slice(&sub(dr, ui));
        i3.copy_from_slice(&add(di, ur));
    }
}

/// A transform's buffer: real and imaginary parts apart.
#[derive(Clone, Debug)]
struct Split {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Split {
    fn new(n: usize) -> Self {
        Self { re: alloc::vec![0.0; n], im: alloc::vec![0.0; n] }
    }

    fn heap_bytes(&self) -> usize {
        (self.re.capacity() + self.im.capacity()) * core::mem::size_of::<f64>()
    }
}

/// Energy spectral densities of zero-padded ranges of one sample interval.
#[derive(Clone, Debug)]
pub struct EsdPlan {
    fft: Fft,
    dt: f64,
    scratch: Split,
}

impl EsdPlan {
    /// Plans ESDs of length `n` (power of two) for sample interval `dt` (s).
    pub fn new(n: usize, dt: f64) -> Self {
        Self { fft: Fft::new(n), dt, scratch: Split::new(n) }
    }

    /// Heap bytes held by the plan (twiddles, bit-reversal table, scratch).
    pub fn heap_bytes(&self) -> usize {
        self.fft.heap_bytes() + self.scratch.heap_bytes()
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
        let Split { re, im } = &mut self.scratch;
        self.fft.transform(|i| (x.get(i).copied().unwrap_or(0.0), 0.0), re, im);
        let bins = (n / 2 + 1).min(out.len());
        for (k, e) in out.iter_mut().take(bins).enumerate() {
            *e = self.dt * self.dt * (re[k] * re[k] + im[k] * im[k]);
        }
        bins
    }

    /// The ESDs of two signals from one transform (as [`EsdPlan::esd`] of each): `x + i·y` is transformed
    /// once and split by the symmetry of real signals' spectra, `X_k = (Z_k + Z*_{N−k}) / 2`,
    /// `Y_k = (Z_k − Z*_{N−k}) / 2i`. Returns the number of bins written to each output.
    pub fn esd_pair(&mut self, x: &[f64], y: &[f64], out_x: &mut [f64], out_y: &mut [f64]) -> usize {
        let n = self.fft.len();
        let Split { re, im } = &mut self.scratch;
        self.fft.transform(|i| (x.get(i).copied().unwrap_or(0.0), y.get(i).copied().unwrap_or(0.0)), re, im);
        let bins = (n / 2 + 1).min(out_x.len()).min(out_y.len());
        let dt2 = self.dt * self.dt;
        let split = |(zr, zi): (f64, f64), (wr, wi): (f64, f64)| {
            // X_k = ((z.re + w.re) + i(z.im − w.im)) / 2, Y_k = ((z.im + w.im) − i(z.re − w.re)) / 2.
            let (xr, xi) = (0.5 * (zr + wr), 0.5 * (zi - wi));
            let (yr, yi) = (0.5 * (zi + wi), -0.5 * (zr - wr));
            (dt2 * (xr * xr + xi * xi), dt2 * (yr * yr + yi * yi))
        };
        if bins > 0 {
            // Bin 0 is its own mirror; the others' mirrors N − k run down from N − 1, in one pass that
            // vectorises.
            (out_x[0], out_y[0]) = split((re[0], im[0]), (re[0], im[0]));
            let mirrors = re[n + 1 - bins..].iter().zip(&im[n + 1 - bins..]).rev();
            let bins = re[1..bins].iter().zip(&im[1..bins]).zip(mirrors);
            for ((x, y), ((zr, zi), (wr, wi))) in out_x[1..].iter_mut().zip(&mut out_y[1..]).zip(bins) {
                (*x, *y) = split((*zr, *zi), (*wr, *wi));
            }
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

    /// [`HighPass::apply_zero_phase`] of two signals of one length, each with the bits it has alone. Each
    /// sample's output waits on the one before through four operations; the two signals' chains run side by
    /// side.
    ///
    /// # Panics
    /// If the two lengths differ (a programming error).
    pub fn apply_zero_phase_pair(&self, x: &mut [f64], y: &mut [f64]) {
        assert_eq!(x.len(), y.len(), "a pair of one length");
        let (Some(&x0), Some(&y0)) = (x.first(), y.first()) else { return };
        let (mut fx, mut fy) = (self.state(x0), self.state(y0));
        for (u, v) in x.iter_mut().zip(y.iter_mut()) {
            (*u, *v) = (fx.step(*u), fy.step(*v));
        }
        let (Some(&x0), Some(&y0)) = (x.last(), y.last()) else { return };
        let (mut fx, mut fy) = (self.state(x0), self.state(y0));
        for (u, v) in x.iter_mut().rev().zip(y.iter_mut().rev()) {
            (*u, *v) = (fx.step(*u), fy.step(*v));
        }
    }

    /// One pass (transposed direct form II). A high-pass's steady output for a constant input is zero, so the
    /// starting state is that of the first sample held.
    fn pass<'a>(&self, mut x: impl Iterator<Item = &'a mut f64>) {
        let Some(first) = x.next() else { return };
        let mut filter = self.state(*first);
        *first = filter.step(*first);
        for v in x {
            *v = filter.step(*v);
        }
    }

    /// The filter in the steady state of a constant input `x0`.
    fn state(&self, x0: f64) -> HighPassState {
        HighPassState { b: self.b, a: self.a, z: (-self.b[0] * x0, self.b[2] * x0) }
    }
}

/// A [`HighPass`] and its two state values during one pass.
struct HighPassState {
    b: [f64; 3],
    a: [f64; 2],
    z: (f64, f64),
}

impl HighPassState {
    /// The output of the next input.
    #[inline(always)]
    fn step(&mut self, input: f64) -> f64 {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let (z1, z2) = self.z;
        let out = b0 * input + z1;
        self.z = (b1 * input - a1 * out + z2, b2 * input - a2 * out);
        out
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
    spectrum: Split,
    used: usize,
    scratch: Split,
    /// The narrow band's plan and buffer, [`NARROW_DECIMATION`] times shorter.
    narrow_fft: Fft,
    narrow: Split,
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
            spectrum: Split::new(n),
            used: 0,
            scratch: Split::new(n),
            narrow_fft: Fft::new((n / NARROW_DECIMATION).max(2)),
            narrow: Split::new((n / NARROW_DECIMATION).max(2)),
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
            + self.spectrum.heap_bytes()
            + self.scratch.heap_bytes()
            + self.narrow.heap_bytes()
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
        let (n, short) = (self.fft.len(), self.narrow_fft.len());
        let band = self.band_bins(narrow_hi_hz);
        let Split { re, im } = &self.spectrum;
        // Bin j of the short transform is bin k of the long one, at the same min(k, n − k) = min(j, short − j).
        let bin = |j: usize| {
            let k = if j < short / 2 { j } else { n - (short - j) };
            if j == short / 2 {
                (0.0, 0.0)
            } else {
                // Conjugated, so that the forward transform runs as the inverse.
                (re[k], -im[k])
            }
        };
        self.narrow_fft.transform_band(band, bin, &mut self.narrow.re, &mut self.narrow.im);
        let scale = 1.0 / n as f64;
        let kept = m.div_ceil(NARROW_DECIMATION).min(short);
        let narrow = self.narrow.re.iter().zip(&self.narrow.im);
        for ((na, nb), (re, im)) in narrow_a.iter_mut().zip(narrow_b.iter_mut()).zip(narrow).take(kept) {
            *na = re * scale;
            *nb = -im * scale;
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
        let pair = |i: usize| if i < m { (a[i] - ma, b[i] - mb) } else { (0.0, 0.0) };
        self.fft.transform(pair, &mut self.spectrum.re, &mut self.spectrum.im);
        m
    }

    /// The bins `j ≤ n/2` of `lo_hz ≤ j·Δf ≤ hi_hz`: the band, kept at `±j`. The frequency grows with `j`,
    /// so they are a range, found once per transform instead of tested bin by bin.
    fn band_bins(&self, hi_hz: f64) -> core::ops::Range<usize> {
        let n = self.fft.len();
        let df = 1.0 / (n as f64 * self.dt);
        let f = |j: usize| j as f64 * df;
        let lo = (0..=n / 2).find(|&j| !(f(j) < self.lo_hz)).unwrap_or(n / 2 + 1);
        let hi = (lo..=n / 2).find(|&j| f(j) > hi_hz).unwrap_or(n / 2 + 1);
        lo..hi
    }

    /// The bins of `lo_hz ≤ |f| ≤ hi_hz` of the kept spectrum transformed back into the pair's two outputs.
    fn inverse(&mut self, hi_hz: f64, out_a: &mut [f64], out_b: &mut [f64]) {
        let n = self.fft.len();
        let band = self.band_bins(hi_hz);
        let Split { re, im } = &self.spectrum;
        // Conjugated, so that the forward transform runs as the inverse.
        self.fft.transform_band(band, |k| (re[k], -im[k]), &mut self.scratch.re, &mut self.scratch.im);
        let scale = 1.0 / n as f64;
        for ((a, b), (re, im)) in
            out_a.iter_mut().zip(out_b.iter_mut()).zip(self.scratch.re.iter().zip(&self.scratch.im))
        {
            *a = re * scale;
            *b = -im * scale;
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

    #[derive(Clone, Copy, Default)]
    struct Complex {
        re: f64,
        im: f64,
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
        for n in [2, 4, 8, 16, 32, 64, 256, 512, 1024] {
            let x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let (mut re, mut im) = (alloc::vec![0.0; n], alloc::vec![0.0; n]);
            Fft::new(n).transform(|i| (x[i], y[i]), &mut re, &mut im);
            // The transform of x + i·y is X + i·Y.
            for (k, (a, b)) in naive_dft(&x, n).into_iter().zip(naive_dft(&y, n)).enumerate() {
                let (want_re, want_im) = (a.re - b.im, a.im + b.re);
                assert!((re[k] - want_re).abs() < 1e-9 && (im[k] - want_im).abs() < 1e-9, "n={n}, bin {k}");
            }
        }
    }

    #[test]
    fn both_vector_widths_transform_with_the_same_bits() {
        let mut rng = Rng::new(4);
        // Odd and even powers of two: the wide path starts at quarters of four, after a radix-2 stage or not.
        for n in [2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096] {
            let x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let fft = Fft::new(n);
            let run = |baseline_only: bool| {
                crate::vector::set_baseline_only(baseline_only);
                let (mut re, mut im) = (alloc::vec![0.0; n], alloc::vec![0.0; n]);
                fft.transform(|i| (x[i], y[i]), &mut re, &mut im);
                let (mut band_re, mut band_im) = (alloc::vec![0.0; n], alloc::vec![0.0; n]);
                fft.transform_band(1..n / 8 + 1, |i| (x[i], y[i]), &mut band_re, &mut band_im);
                crate::vector::set_baseline_only(false);
                [re, im, band_re, band_im].concat().into_iter().map(f64::to_bits).collect::<Vec<u64>>()
            };
            // (On a processor without AVX2 both runs take the baseline path.)
            assert_eq!(run(true), run(false), "n={n}");
        }
    }

    #[test]
    fn a_band_transform_equals_the_transform_of_the_band() {
        let mut rng = Rng::new(7);
        for (n, band) in [(2, 0..1), (8, 1..3), (16, 2..5), (32, 0..17), (256, 5..26), (512, 3..40), (1024, 5..62)] {
            let x: Vec<(f64, f64)> = (0..n).map(|_| (rng.normal(), rng.normal())).collect();
            let fft = Fft::new(n);
            let mut out: [Vec<f64>; 4] = core::array::from_fn(|_| alloc::vec![0.0; n]);
            let [re, im, band_re, band_im] = &mut out;
            let kept = |k: usize| band.contains(&k.min(n - k));
            fft.transform(|k| if kept(k) { x[k] } else { (0.0, 0.0) }, re, im);
            fft.transform_band(band.clone(), |k| x[k], band_re, band_im);
            assert_eq!((&*re, &*im), (&*band_re, &*band_im), "n={n}");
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
    fn a_pair_high_passed_together_has_the_bits_of_each_alone() {
        let filter = HighPass::new(4.0, 0.01);
        let x: Vec<f64> = (0..801).map(|i| sin(0.37 * i as f64) + 0.01 * i as f64).collect();
        let y: Vec<f64> = (0..801).map(|i| 9.81 + cos(1.3 * i as f64) * sin(0.05 * i as f64)).collect();
        let (mut x_alone, mut y_alone) = (x.clone(), y.clone());
        filter.apply_zero_phase(&mut x_alone);
        filter.apply_zero_phase(&mut y_alone);
        let (mut x_pair, mut y_pair) = (x, y);
        filter.apply_zero_phase_pair(&mut x_pair, &mut y_pair);
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(&x_pair), bits(&x_alone));
        assert_eq!(bits(&y_pair), bits(&y_alone));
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

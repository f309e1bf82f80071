//! The combined method's classifier: a feed-forward network with one hidden layer of rectified units and
//! a softmax over the four cases (intact, front, rear, both axles oil-empty), its allocation-free forward
//! pass, and its training by Adam on shuffled minibatches (deterministic: a seed, no threads, `libm`'s
//! maths), as [`super::fit`] fits it on a sweep's crossings.
//!
//! Why a network: the evidence of one axle reads differently in the light of the other's (behind an
//! oil-empty front the body still swings when the rear wheels climb) and of the car's suspension friction,
//! which a linear model of the values can only approximate with products of them. Trained on the same
//! default sweep and scored on 3693 judged crossings of the development set and the 3000 (`vdamp simulate
//! --random 800 --seed 77 --mix axle_pairs` and `--random 3000 --seed 555 --mix axle_pairs`), a scikit-learn prototype of one such network
//! passed 23 worn front and 46 worn rear axles at the thresholds best for that data, where the logistic
//! regression it replaces passed 50 and 105; with the sweep's own thresholds (see
//! [`super::fit::FALSE_FAIL_WEIGHT`]) the goal's cost there fell from 229 to 126.

use alloc::vec::Vec;

use super::features::FEATURES;

/// Hidden units of a [`Network`].
pub const HIDDEN: usize = 64;

/// The network's cases: intact, front oil-empty, rear oil-empty, both.
pub const CASES: usize = 4;

// Training's output layer is summed four rows at a time ([`dot4`]).
const _: () = assert!(CASES == 4 && HIDDEN % 4 == 0);

/// One trained network: `z = W₂·max(0, W₁·x + b₁) + b₂` on a crossing's standardised features `x`, the
/// four cases' logits.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "NetworkFile", into = "NetworkFile")
)]
pub struct Network {
    /// `W₁` in blocks of [`INFERENCE_BLOCK`] units, each feature by feature ([`weight_at`]), so that the
    /// forward pass loads a block's weights of one feature at once and reads the whole matrix in its order.
    /// Files and [`Network::new`] hold it row by row.
    hidden_weights: Vec<f64>,
    /// `b₁`, one per hidden unit.
    hidden_biases: Vec<f64>,
    /// `W₂`, [`CASES`] rows of [`HIDDEN`] weights, row after row.
    output_weights: Vec<f64>,
    /// `b₂`, one per case.
    output_biases: [f64; CASES],
}

/// A [`Network`] as a file holds it (`W₁` row after row), before its shape is checked.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct NetworkFile {
    hidden_weights: Vec<f64>,
    hidden_biases: Vec<f64>,
    output_weights: Vec<f64>,
    output_biases: [f64; CASES],
}

#[cfg(feature = "serde")]
impl TryFrom<NetworkFile> for Network {
    type Error = alloc::string::String;

    fn try_from(f: NetworkFile) -> Result<Self, Self::Error> {
        Self::new(f.hidden_weights, f.hidden_biases, f.output_weights, f.output_biases)
    }
}

#[cfg(feature = "serde")]
impl From<Network> for NetworkFile {
    fn from(net: Network) -> Self {
        Self {
            hidden_weights: rows_of(&net.hidden_weights),
            hidden_biases: net.hidden_biases,
            output_weights: net.output_weights,
            output_biases: net.output_biases,
        }
    }
}

/// Where a [`Network`] holds unit `u`'s hidden weight of feature `i`: in the block of [`INFERENCE_BLOCK`] units
/// that holds `u`, after the block's weights of the features before `i`.
fn weight_at(u: usize, i: usize) -> usize {
    (u / INFERENCE_BLOCK) * FEATURES * INFERENCE_BLOCK + i * INFERENCE_BLOCK + u % INFERENCE_BLOCK
}

/// `W₁` row by row (`rows[u·FEATURES + i]`) into `blocks`, laid out as a [`Network`] holds it ([`weight_at`]).
#[inline(always)]
fn store_rows(rows: &[f64], blocks: &mut [f64]) {
    for (u, row) in rows.chunks_exact(FEATURES).enumerate() {
        for (i, &w) in row.iter().enumerate() {
            blocks[weight_at(u, i)] = w;
        }
    }
}

/// `W₁` row by row laid out in place as a [`Network`] holds it.
fn into_blocks(mut weights: Vec<f64>) -> Vec<f64> {
    let rows = weights.clone();
    store_rows(&rows, &mut weights);
    weights
}

/// The inverse of [`store_rows`].
#[cfg(feature = "serde")]
fn rows_of(columns: &[f64]) -> Vec<f64> {
    let mut rows = alloc::vec![0.0; HIDDEN * FEATURES];
    for (u, row) in rows.chunks_exact_mut(FEATURES).enumerate() {
        for (i, w) in row.iter_mut().enumerate() {
            *w = columns[weight_at(u, i)];
        }
    }
    rows
}

impl Network {
    /// A network of its weights and biases: `hidden_weights` [`HIDDEN`] rows of [`FEATURES`] weights, row after
    /// row, `output_weights` [`CASES`] rows of [`HIDDEN`] weights.
    ///
    /// # Errors
    /// A message naming the part whose length is not the layout's.
    pub fn new(
        hidden_weights: Vec<f64>,
        hidden_biases: Vec<f64>,
        output_weights: Vec<f64>,
        output_biases: [f64; CASES],
    ) -> Result<Self, alloc::string::String> {
        for (name, len, want) in [
            ("hidden_weights", hidden_weights.len(), HIDDEN * FEATURES),
            ("hidden_biases", hidden_biases.len(), HIDDEN),
            ("output_weights", output_weights.len(), CASES * HIDDEN),
        ] {
            if len != want {
                return Err(alloc::format!("{name} has {len} values, not {want}"));
            }
        }
        Ok(Self { hidden_weights: into_blocks(hidden_weights), hidden_biases, output_weights, output_biases })
    }

    /// The four cases' logits of standardised features `x`.
    pub fn logits(&self, x: &[f64; FEATURES]) -> [f64; CASES] {
        logits(self, x)
    }

    /// [`Network::logits`], inlined into each compilation of [`logits`].
    #[inline(always)]
    fn logits_inline(&self, x: &[f64; FEATURES]) -> [f64; CASES] {
        let mut a = [0.0; HIDDEN];
        self.hidden_sums(x, &mut a);
        let mut z = self.output_biases;
        for (u, &au) in a.iter().enumerate() {
            // A missing value (NaN) must not pass for a silent unit.
            let h = if au < 0.0 { 0.0 } else { au };
            for (c, zc) in z.iter_mut().enumerate() {
                *zc += self.output_weights[c * HIDDEN + u] * h;
            }
        }
        z
    }

    /// The hidden units' inputs `W₁·x + b₁`, into `a`. Each sum runs over the features in order from −0.0
    /// (as `Iterator::sum` would, so it has that sum's bits); the [`INFERENCE_BLOCK`] sums of a block of units
    /// advance side by side, in vector instructions.
    #[inline(always)]
    fn hidden_sums(&self, x: &[f64; FEATURES], a: &mut [f64; HIDDEN]) {
        for (block, weights) in self.hidden_weights.chunks_exact(FEATURES * INFERENCE_BLOCK).enumerate() {
            let mut sums = [-0.0_f64; INFERENCE_BLOCK];
            for (w, &xi) in weights.chunks_exact(INFERENCE_BLOCK).zip(x) {
                for (sum, w) in sums.iter_mut().zip(w) {
                    *sum += w * xi;
                }
            }
            for (j, sum) in sums.into_iter().enumerate() {
                let u = block * INFERENCE_BLOCK + j;
                a[u] = self.hidden_biases[u] + sum;
            }
        }
    }

    /// A network of zeros (the shape of a gradient and of Adam's moments).
    fn zeros() -> Self {
        Self {
            hidden_weights: alloc::vec![0.0; HIDDEN * FEATURES],
            hidden_biases: alloc::vec![0.0; HIDDEN],
            output_weights: alloc::vec![0.0; CASES * HIDDEN],
            output_biases: [0.0; CASES],
        }
    }

    /// The four parts, `W₁`, `b₁`, `W₂`, `b₂`.
    fn parts(&self) -> [&[f64]; 4] {
        [&self.hidden_weights, &self.hidden_biases, &self.output_weights, &self.output_biases]
    }

    /// [`Network::parts`], to change.
    fn parts_mut(&mut self) -> [&mut [f64]; 4] {
        [&mut self.hidden_weights, &mut self.hidden_biases, &mut self.output_weights, &mut self.output_biases]
    }

    /// Every weight and bias through `f` (the limit file's rounding).
    #[must_use]
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            hidden_weights: self.hidden_weights.iter().map(|&v| f(v)).collect(),
            hidden_biases: self.hidden_biases.iter().map(|&v| f(v)).collect(),
            output_weights: self.output_weights.iter().map(|&v| f(v)).collect(),
            output_biases: self.output_biases.map(f),
        }
    }

    /// Heap bytes the network holds.
    pub fn heap_bytes(&self) -> usize {
        (self.hidden_weights.capacity() + self.hidden_biases.capacity() + self.output_weights.capacity())
            * core::mem::size_of::<f64>()
    }
}

/// The mean `[front, rear]` log-odds of `networks` (NaN for none) on standardised features `x`.
pub fn mean_axle_log_odds<'a>(networks: impl Iterator<Item = &'a Network>, x: &[f64; FEATURES]) -> [f64; 2] {
    let (mut sum, mut n) = ([0.0; 2], 0_u32);
    for net in networks {
        let [f, r] = axle_log_odds(&net.logits(x));
        sum[0] += f;
        sum[1] += r;
        n += 1;
    }
    sum.map(|s| s / f64::from(n))
}

/// `[front, rear]` log-odds of each axle being worn from the four cases' logits: the cases that include the
/// axle against the others.
pub fn axle_log_odds(z: &[f64; CASES]) -> [f64; 2] {
    [ln_sum(z[1], z[3]) - ln_sum(z[0], z[2]), ln_sum(z[2], z[3]) - ln_sum(z[0], z[1])]
}

/// `ln(eᵃ + eᵇ)` without overflow. One of the two exponents is 0, whose power `exp` gives as exactly 1.
fn ln_sum(a: f64, b: f64) -> f64 {
    let m = a.max(b);
    let power = |d: f64| if d == 0.0 { 1.0 } else { libm::exp(d) };
    m + libm::log(power(a - m) + power(b - m))
}

crate::vector::dispatch! {
    /// [`Network::logits`] for the processor's vector width.
    fn logits(net: &Network, x: &[f64; FEATURES]) -> [f64; CASES] {
        net.logits_inline(x)
    }
}

/// The dot products of the four consecutive rows of `rows` (each as long as `x`) with `x`. Each is summed in
/// order from −0.0, as `Iterator::sum` does, so each has the bits of its own sum; the four advance side by
/// side, which keeps the processor busy where one sum waits on each addition.
#[inline(always)]
fn dot4(rows: &[f64], x: &[f64]) -> [f64; 4] {
    let n = x.len();
    let (r0, rest) = rows.split_at(n);
    let (r1, rest) = rest.split_at(n);
    let (r2, r3) = rest.split_at(n);
    let mut sums = [-0.0_f64; 4];
    for ((((a, b), c), d), xi) in r0.iter().zip(r1).zip(r2).zip(&r3[..n]).zip(x) {
        sums[0] += a * xi;
        sums[1] += b * xi;
        sums[2] += c * xi;
        sums[3] += d * xi;
    }
    sums
}

/// Hidden units summed side by side in training's forward pass ([`hidden_sums_pair`]), per crossing: with two
/// crossings, 16 sums in eight baseline (SSE2) registers, or 32 sums in eight AVX2 registers (16 units in
/// SSE2's would spill). A sum's additions wait on each other; eight registers of them keep the processor busy.
const fn unit_block(wide: bool) -> usize {
    if wide {
        16
    } else {
        8
    }
}

/// Hidden units summed side by side in inference's forward pass ([`Network::hidden_sums`]): eight vector
/// registers of sums, enough to hide an addition's latency behind the others.
const INFERENCE_BLOCK: usize = 16;

const _: () = assert!(HIDDEN % INFERENCE_BLOCK == 0 && INFERENCE_BLOCK % unit_block(false) == 0);
const _: () = assert!(INFERENCE_BLOCK % unit_block(true) == 0);

/// The hidden units' inputs `W₁·x + b₁` of two crossings, from the weights as a [`Network`] holds them. Each sum
/// runs over the features in order from −0.0, as [`Network::hidden_sums`] does, so each has its bits; the
/// `UNITS` sums of one block of units advance side by side for each crossing ([`unit_block`]).
#[inline(always)]
fn hidden_sums_pair<const UNITS: usize>(
    columns: &[f64],
    biases: &[f64],
    x: [&[f64; FEATURES]; 2],
    a: [&mut [f64; HIDDEN]; 2],
) {
    let [a0, a1] = a;
    for block in 0..HIDDEN / UNITS {
        let (mut s0, mut s1) = ([-0.0_f64; UNITS], [-0.0_f64; UNITS]);
        let (weights, half) = (block * UNITS / INFERENCE_BLOCK, block * UNITS % INFERENCE_BLOCK);
        let weights = &columns[weights * FEATURES * INFERENCE_BLOCK..(weights + 1) * FEATURES * INFERENCE_BLOCK];
        for (i, units) in weights.chunks_exact(INFERENCE_BLOCK).enumerate() {
            let w: &[f64; UNITS] = units[half..half + UNITS].try_into().expect("a block of units");
            let (x0, x1) = (x[0][i], x[1][i]);
            for j in 0..UNITS {
                s0[j] += w[j] * x0;
                s1[j] += w[j] * x1;
            }
        }
        for j in 0..UNITS {
            let u = block * UNITS + j;
            a0[u] = biases[u] + s0[j];
            a1[u] = biases[u] + s1[j];
        }
    }
}

/// How a [`Network`] is trained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Training {
    /// Passes over the training crossings.
    pub epochs: usize,
    /// Crossings per Adam step.
    pub batch: usize,
    /// Adam's step size.
    pub learning_rate: f64,
    /// L2 penalty on the weights (not the biases), `weight_decay / 2 · Σw²` over the whole training set.
    pub weight_decay: f64,
    /// Seed of the initial weights and of the shuffles.
    pub seed: u64,
}

/// Adam's moment decay rates and its guard against division by zero.
const ADAM_BETA1: f64 = 0.9;
const ADAM_BETA2: f64 = 0.999;
const ADAM_EPSILON: f64 = 1e-8;

crate::vector::dispatch! {
    /// Trains a network on `n` crossings: `example(i)` is crossing `i`'s standardised features and case
    /// (`< CASES`). The weights start uniform within `±√(6 / fan-in)` (He's scale for rectified units), the
    /// biases at 0; each epoch visits the crossings in a fresh shuffled order.
    ///
    /// # Panics
    /// If `n` is 0 or a case is not below [`CASES`] (the caller's invariants).
    pub fn train(n: usize, example: impl Fn(usize) -> ([f64; FEATURES], usize), training: &Training) -> Network {
        assert!(n > 0, "a network needs crossings to learn from");
        let mut rng = crate::rng::Rng::new(training.seed);
        let mut uniform = |limit: f64| limit * (2.0 * rng.uniform() - 1.0);
        let hidden_limit = libm::sqrt(6.0 / FEATURES as f64);
        let output_limit = libm::sqrt(6.0 / HIDDEN as f64);
        let mut net = Network {
            hidden_weights: into_blocks((0..HIDDEN * FEATURES).map(|_| uniform(hidden_limit)).collect()),
            hidden_biases: alloc::vec![0.0; HIDDEN],
            output_weights: (0..CASES * HIDDEN).map(|_| uniform(output_limit)).collect(),
            output_biases: [0.0; CASES],
        };
        let mut gradient = Network::zeros();
        let mut first_moment = Network::zeros();
        let mut second_moment = Network::zeros();
        let mut order: Vec<usize> = (0..n).collect();
        let decay = training.weight_decay / n as f64;
        let mut steps = 0_i32;
        // The hidden weights' gradient row by row, as a crossing's contributions run, stored for the step.
        let mut hidden_gradient = alloc::vec![0.0; HIDDEN * FEATURES];
        let mut pair = [[0.0; HIDDEN]; 2];
        let mut h = [0.0; HIDDEN];
        for _ in 0..training.epochs {
            for i in (1..n).rev() {
                let j = (rng.next_u64() % (i as u64 + 1)) as usize;
                order.swap(i, j);
            }
            for batch in order.chunks(training.batch) {
                for part in gradient.parts_mut().into_iter().chain([&mut hidden_gradient[..]]) {
                    part.fill(0.0);
                }
                let share = 1.0 / batch.len() as f64;
                let mut examples = batch.iter().map(|&i| example(i));
                while let Some(first) = examples.next() {
                    let second = examples.next();
                    let [p0, p1] = &mut pair;
                    hidden_sums_pair::<{ unit_block(WIDE) }>(
                        &net.hidden_weights,
                        &net.hidden_biases,
                        [&first.0, second.as_ref().map_or(&first.0, |s| &s.0)],
                        [p0, p1],
                    );
                    for (slot, (x, case)) in core::iter::once(first).chain(second).enumerate() {
                        let a = &pair[slot];
                        for (hu, au) in h.iter_mut().zip(a) {
                            *hu = au.max(0.0);
                        }
                        let mut z = net.output_biases;
                        for (zc, sum) in z.iter_mut().zip(dot4(&net.output_weights, &h)) {
                            *zc += sum;
                        }
                        let top = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        let e = z.map(|zc| libm::exp(zc - top));
                        let total: f64 = e.iter().sum();
                        // The cross-entropy's gradient by the logits, this crossing's share of the batch mean.
                        let dz: [f64; CASES] =
                            core::array::from_fn(|c| (e[c] / total - if c == case { 1.0 } else { 0.0 }) * share);
                        for c in 0..CASES {
                            gradient.output_biases[c] += dz[c];
                            let row = &mut gradient.output_weights[c * HIDDEN..(c + 1) * HIDDEN];
                            for (g, hu) in row.iter_mut().zip(&h) {
                                *g += dz[c] * hu;
                            }
                        }
                        for u in 0..HIDDEN {
                            if a[u] <= 0.0 {
                                continue;
                            }
                            let da: f64 = (0..CASES).map(|c| net.output_weights[c * HIDDEN + u] * dz[c]).sum();
                            gradient.hidden_biases[u] += da;
                            let row = &mut hidden_gradient[u * FEATURES..(u + 1) * FEATURES];
                            for (g, xi) in row.iter_mut().zip(&x) {
                                *g += da * xi;
                            }
                        }
                    }
                }
                store_rows(&hidden_gradient, &mut gradient.hidden_weights);
                for (g, w) in gradient.hidden_weights.iter_mut().zip(&net.hidden_weights) {
                    *g += decay * w;
                }
                for (g, w) in gradient.output_weights.iter_mut().zip(&net.output_weights) {
                    *g += decay * w;
                }
                steps += 1;
                let step = training.learning_rate * libm::sqrt(1.0 - libm::pow(ADAM_BETA2, f64::from(steps)))
                    / (1.0 - libm::pow(ADAM_BETA1, f64::from(steps)));
                for (((w, g), m), v) in net
                    .parts_mut()
                    .into_iter()
                    .zip(gradient.parts())
                    .zip(first_moment.parts_mut())
                    .zip(second_moment.parts_mut())
                {
                    for (((w, g), m), v) in w.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                        *m = ADAM_BETA1 * *m + (1.0 - ADAM_BETA1) * g;
                        *v = ADAM_BETA2 * *v + (1.0 - ADAM_BETA2) * g * g;
                        *w -= step * *m / (libm::sqrt(*v) + ADAM_EPSILON);
                    }
                }
            }
        }
        net
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example_data(n: usize) -> Vec<([f64; FEATURES], usize)> {
        let mut rng = crate::rng::Rng::new(11);
        (0..n)
            .map(|_| {
                let x: [f64; FEATURES] = core::array::from_fn(|_| 2.0 * rng.uniform() - 1.0);
                // The front is worn where features 0 and 1 share a sign (no linear boundary), the rear
                // where feature 5 exceeds 0.2.
                let case = usize::from(x[0] * x[1] > 0.0) + 2 * usize::from(x[5] > 0.2);
                (x, case)
            })
            .collect()
    }

    #[test]
    fn a_trained_network_learns_a_boundary_no_linear_model_has() {
        let data = example_data(4000);
        let training = Training { epochs: 40, batch: 50, learning_rate: 3e-3, weight_decay: 1.0, seed: 3 };
        let net = train(data.len(), |i| data[i], &training);
        let test = example_data(6000);
        let wrong = |axle: usize| {
            test[4000..]
                .iter()
                .filter(|(x, case)| (axle_log_odds(&net.logits(x))[axle] > 0.0) != ((case >> axle) & 1 == 1))
                .count()
        };
        // A linear model of x₀ and x₁ cannot beat chance (half wrong) on the front's sign rule.
        assert!(wrong(0) < 200, "front misjudged {} of 2000", wrong(0));
        assert!(wrong(1) < 100, "rear misjudged {} of 2000", wrong(1));
        // The same seed trains the same network, bit for bit.
        assert_eq!(train(data.len(), |i| data[i], &training), net);
    }

    #[test]
    fn both_vector_widths_train_and_infer_with_the_same_bits() {
        let data = example_data(900);
        let training = Training { epochs: 3, batch: 64, learning_rate: 3e-3, weight_decay: 1.0, seed: 5 };
        let run = |baseline_only: bool| {
            crate::vector::set_baseline_only(baseline_only);
            let net = train(data.len(), |i| data[i], &training);
            let logits: Vec<[f64; CASES]> = data.iter().map(|(x, _)| net.logits(x)).collect();
            crate::vector::set_baseline_only(false);
            (net, logits)
        };
        let (baseline, wide) = (run(true), run(false));
        // Bit for bit: `==` on f64 would let −0.0 pass for 0.0.
        let bits = |(net, logits): &(Network, Vec<[f64; CASES]>)| {
            let weights = net.parts().into_iter().flatten().map(|w| w.to_bits());
            weights.chain(logits.iter().flatten().map(|z| z.to_bits())).collect::<Vec<u64>>()
        };
        // (On a processor without AVX2 both runs take the baseline path.)
        assert_eq!(bits(&baseline), bits(&wide));
    }

    #[test]
    fn trainings_forward_pass_has_the_bits_of_inferences() {
        let data = example_data(3);
        let net = train(
            data.len(),
            |i| data[i],
            &Training { epochs: 2, batch: 2, learning_rate: 1e-2, weight_decay: 1.0, seed: 5 },
        );
        let pair = |wide: bool| {
            let (mut a0, mut a1) = ([0.0; HIDDEN], [0.0; HIDDEN]);
            let (weights, biases, x) = (&net.hidden_weights, &net.hidden_biases, [&data[1].0, &data[2].0]);
            if wide {
                hidden_sums_pair::<{ unit_block(true) }>(weights, biases, x, [&mut a0, &mut a1]);
            } else {
                hidden_sums_pair::<{ unit_block(false) }>(weights, biases, x, [&mut a0, &mut a1]);
            }
            [a0, a1]
        };
        for wide in [false, true] {
            for (x, a) in [&data[1].0, &data[2].0].into_iter().zip(pair(wide)) {
                let mut want = [0.0; HIDDEN];
                net.hidden_sums(x, &mut want);
                assert_eq!(a.map(f64::to_bits), want.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn the_forward_pass_has_the_bits_of_each_units_sum_in_feature_order() {
        let mut rng = crate::rng::Rng::new(9);
        let mut values = |n: usize| (0..n).map(|_| rng.range(-0.5, 0.5)).collect::<Vec<f64>>();
        let rows = values(HIDDEN * FEATURES);
        let net = Network::new(rows.clone(), values(HIDDEN), values(CASES * HIDDEN), [0.1, -0.2, 0.3, 0.0]).unwrap();
        let x: [f64; FEATURES] = core::array::from_fn(|i| (i as f64 * 0.37).sin() * 2.0);
        let mut a = [0.0; HIDDEN];
        net.hidden_sums(&x, &mut a);
        for u in 0..HIDDEN {
            let sum: f64 = rows[u * FEATURES..(u + 1) * FEATURES].iter().zip(&x).map(|(w, xi)| w * xi).sum();
            assert_eq!(a[u].to_bits(), (net.hidden_biases[u] + sum).to_bits(), "unit {u}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn a_file_holds_the_hidden_weights_row_by_row() {
        let rows: Vec<f64> = (0..HIDDEN * FEATURES).map(|k| k as f64).collect();
        let net = Network::new(rows.clone(), alloc::vec![0.0; HIDDEN], alloc::vec![0.0; CASES * HIDDEN], [0.0; CASES])
            .unwrap();
        let json = serde_json::to_value(&net).unwrap();
        let written: Vec<f64> = serde_json::from_value(json["hidden_weights"].clone()).unwrap();
        assert_eq!(written, rows);
        assert_eq!(serde_json::from_value::<Network>(json).unwrap(), net);
    }

    #[test]
    fn exp_of_zero_is_exactly_one() {
        assert_eq!(libm::exp(0.0).to_bits(), 1.0_f64.to_bits());
        assert_eq!(libm::exp(-0.0).to_bits(), 1.0_f64.to_bits());
        for (a, b) in [(0.3, -1.2), (-1.2, 0.3), (2.0, 2.0), (f64::NAN, 1.0), (1.0, f64::NAN), (f64::INFINITY, 1.0)] {
            let m = f64::max(a, b);
            let plain = m + libm::log(libm::exp(a - m) + libm::exp(b - m));
            assert_eq!(ln_sum(a, b).to_bits(), plain.to_bits(), "{a} {b}");
        }
    }

    #[test]
    fn the_axles_log_odds_weigh_the_cases_that_include_them() {
        let z = [0.0, 1.0_f64.ln(), 3.0_f64.ln(), 0.5_f64.ln()];
        let [f, r] = axle_log_odds(&z);
        assert!((f - (1.5_f64 / 4.0).ln()).abs() < 1e-12);
        assert!((r - (3.5_f64 / 2.0).ln()).abs() < 1e-12);
    }

    #[test]
    fn a_missing_value_gives_no_verdict() {
        let data = example_data(200);
        let net = train(
            data.len(),
            |i| data[i],
            &Training { epochs: 1, batch: 50, learning_rate: 1e-3, weight_decay: 1.0, seed: 1 },
        );
        let mut x = data[0].0;
        x[3] = f64::NAN;
        assert!(axle_log_odds(&net.logits(&x)).iter().all(|v| v.is_nan()));
    }
}

//! The road: a bump profile, and what a tire makes of it.
//!
//! A tire does not follow the road at a point. [`EffectiveRoad`] is the road as the wheel centre sees it:
//! first the envelope of a rigid ring of the tire's radius rolling over the profile (it bridges the concave
//! corners at the bump's foot and rounds its top), then an average over the contact patch with a raised-cosine
//! weight (the tire's flexible belt spreads a short obstacle over its patch, after the tandem-cam idea of
//! Schmeitz). The result is three times continuously differentiable, so RK4 keeps its order. It is tabulated
//! once at set-up on a 1 mm grid and read with cubic Hermite interpolation of value and slope.

use alloc::vec::Vec;

use crate::error::{in_range, positive, Error, Result};
use crate::math::{cos, sqrt};

/// Shape of a bump's cross-section.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum BumpShape {
    /// Circular segment (the "standard bump").
    CircularSegment,
    /// Flat top with linear ramps of the given length on both sides.
    Trapezoid {
        /// Length of each ramp, m.
        ramp_m: f64,
    },
    /// Half a cosine wave: `h/2·(1 − cos(2πx/L))`.
    Cosine,
    /// User table of `[x, height]` points (m), piecewise linear, starting and ending at height 0.
    Table {
        /// Points in increasing x.
        points: Vec<[f64; 2]>,
    },
}

/// A bump across the road.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct Bump {
    /// Cross-section shape.
    pub shape: BumpShape,
    /// Height, m (for a table: ignored, the table's own heights count).
    pub height_m: f64,
    /// Length across the bump (perpendicular to its crest), m (for a table: ignored).
    pub length_m: f64,
}

impl Default for Bump {
    /// The station's "standard bump": a circular segment 50 mm high and 500 mm long.
    fn default() -> Self {
        Self { shape: BumpShape::CircularSegment, height_m: 0.05, length_m: 0.5 }
    }
}

impl Bump {
    /// Checks the geometry.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-physical bump.
    pub fn validate(&self) -> Result<()> {
        if let BumpShape::Table { points } = &self.shape {
            if points.len() < 2 {
                return Err(Error::InvalidParameter {
                    name: "bump.points".into(),
                    value: points.len() as f64,
                    reason: "a table needs at least two points",
                });
            }
            for w in points.windows(2) {
                if !(w[1][0] > w[0][0]) || !w[1][1].is_finite() || !w[0][1].is_finite() {
                    return Err(Error::InvalidParameter {
                        name: "bump.points".into(),
                        value: w[1][0],
                        reason: "x must increase strictly and heights must be finite",
                    });
                }
            }
            for p in points {
                in_range("bump.points", p[1], -0.05, 0.3, "heights must be between -0.05 and 0.3 m")?;
            }
            return in_range(
                "bump.points",
                points[points.len() - 1][0] - points[0][0],
                0.01,
                5.0,
                "the table must span 0.01 to 5 m",
            );
        }
        in_range("bump.height_m", self.height_m, 0.0, 0.3, "must be between 0 and 0.3 m")?;
        in_range("bump.length_m", self.length_m, 0.01, 5.0, "must be between 0.01 and 5 m")?;
        if let BumpShape::Trapezoid { ramp_m } = self.shape {
            positive("bump.ramp_m", ramp_m)?;
            if 2.0 * ramp_m > self.length_m {
                return Err(Error::InvalidParameter {
                    name: "bump.ramp_m".into(),
                    value: ramp_m,
                    reason: "two ramps must fit into the bump's length",
                });
            }
        }
        if self.shape == BumpShape::CircularSegment && self.height_m > self.length_m / 2.0 {
            return Err(Error::InvalidParameter {
                name: "bump.height_m".into(),
                value: self.height_m,
                reason: "a circular segment is at most half as high as it is long",
            });
        }
        Ok(())
    }

    /// Length of the bump across its crest, m.
    pub fn span_m(&self) -> f64 {
        match &self.shape {
            BumpShape::Table { points } => points[points.len() - 1][0] - points[0][0],
            _ => self.length_m,
        }
    }

    /// Height of the profile at `x` metres after the bump's leading edge (0 outside).
    pub fn height_at(&self, x: f64) -> f64 {
        let l = self.length_m;
        let h = self.height_m;
        match &self.shape {
            BumpShape::CircularSegment => {
                if x <= 0.0 || x >= l || h <= 0.0 {
                    return 0.0;
                }
                let r = (l * l / 4.0 + h * h) / (2.0 * h);
                let u = x - l / 2.0;
                (sqrt(r * r - u * u) - (r - h)).max(0.0)
            }
            BumpShape::Trapezoid { ramp_m } => {
                if x <= 0.0 || x >= l {
                    0.0
                } else if x < *ramp_m {
                    h * x / ramp_m
                } else if x > l - ramp_m {
                    h * (l - x) / ramp_m
                } else {
                    h
                }
            }
            BumpShape::Cosine => {
                if x <= 0.0 || x >= l {
                    0.0
                } else {
                    h / 2.0 * (1.0 - cos(2.0 * core::f64::consts::PI * x / l))
                }
            }
            BumpShape::Table { points } => {
                let x = x + points[0][0];
                if x <= points[0][0] || x >= points[points.len() - 1][0] {
                    return 0.0;
                }
                let i = points.partition_point(|p| p[0] <= x).clamp(1, points.len() - 1);
                let (p0, p1) = (points[i - 1], points[i]);
                p0[1] + (p1[1] - p0[1]) * (x - p0[0]) / (p1[0] - p0[0])
            }
        }
    }
}

/// Grid spacing of the tabulated effective road, m.
const GRID_M: f64 = 1.0e-3;

/// The road as one wheel centre sees it, along the vehicle's direction of travel.
#[derive(Clone, Debug)]
pub struct EffectiveRoad {
    /// Road coordinate of the first grid node (relative to the bump's leading edge on the wheel's path), m.
    start_m: f64,
    /// Effective height at the nodes, m.
    height: Vec<f64>,
    /// Effective slope dz/ds at the nodes.
    slope: Vec<f64>,
}

/// The rigid-ring envelope of a bump for one tire radius and crossing angle: the expensive half of an
/// [`EffectiveRoad`], which depends on neither the contact patch nor the load, so a sweep computes it once per
/// tire size.
#[derive(Clone, Debug, PartialEq)]
pub struct RingEnvelope {
    /// Road coordinate of the first node, m.
    start_m: f64,
    /// Envelope height at the nodes, m.
    height: Vec<f64>,
    /// Largest contact half-length the margins allow, m.
    max_half_patch_m: f64,
}

/// Contact half-length the ring's margins are laid out for (passenger-car patches are 0.05–0.1 m long each
/// side); a longer patch gets a ring of its own.
const RING_HALF_PATCH_M: f64 = 0.15;

impl RingEnvelope {
    /// The envelope of a rigid ring of `radius_m` rolling over `bump` crossed at `angle_deg`, with margins
    /// for a contact patch of half-length up to `max_half_patch_m` (at least 0.15 m).
    pub fn new(bump: &Bump, radius_m: f64, angle_deg: f64, max_half_patch_m: f64) -> Self {
        let max_half_patch_m = max_half_patch_m.max(RING_HALF_PATCH_M);
        let RingGrid { profile, margin_steps, nodes, reach_steps } =
            RingGrid::new(bump, radius_m, angle_deg, max_half_patch_m);
        // The lift by signed offset −reach_steps..=reach_steps, so that both sides of a centre line read it
        // forwards.
        let lift: Vec<f64> = (0..=2 * reach_steps)
            .map(|k| {
                let u = (k.abs_diff(reach_steps) as f64 * FINE_M).min(radius_m);
                radius_m - sqrt(radius_m * radius_m - u * u)
            })
            .collect();
        let mut height = alloc::vec![0.0_f64; nodes];
        for (i, w) in height.iter_mut().enumerate() {
            let (lo, hi, centre) = RingGrid::scanned(i, margin_steps, reach_steps, profile.len());
            if lo > hi {
                continue;
            }
            let points = &profile[lo as usize..=hi as usize];
            let offset = (lo - centre + reach_steps as isize) as usize;
            *w = highest_contact(points, &lift[offset..offset + points.len()]);
        }
        Self { start_m: -(margin_steps as f64) * GRID_M, height, max_half_patch_m }
    }
}

/// The profile points a ring envelope is taken over, every half grid step.
const FINE_M: f64 = GRID_M / 2.0;

/// The geometry of a ring envelope's table: the bump's profile along the path and the grid's nodes.
struct RingGrid {
    /// The bump sampled along the path every [`FINE_M`], from the leading edge (s = 0).
    profile: Vec<f64>,
    /// Grid steps before the leading edge where the grid starts: a whole number, so that every offset between a
    /// grid node and a profile point is a whole number of half steps.
    margin_steps: usize,
    /// Grid nodes.
    nodes: usize,
    /// Profile points each side of a node's centre line that can touch the ring: one further than `reach` is
    /// lifted by more than the bump's height.
    reach_steps: usize,
}

impl RingGrid {
    fn new(bump: &Bump, radius_m: f64, angle_deg: f64, max_half_patch_m: f64) -> Self {
        let stretch = 1.0 / crate::math::sin(angle_deg.to_radians());
        let span = bump.span_m() * stretch;
        let n_fine = (span / FINE_M) as usize + 2;
        let profile: Vec<f64> = (0..n_fine).map(|j| bump.height_at(j as f64 * FINE_M / stretch)).collect();
        let margin_steps = crate::math::ceil((radius_m + max_half_patch_m) / GRID_M) as usize + 4;
        let nodes = ((span + 2.0 * margin_steps as f64 * GRID_M) / GRID_M) as usize + 2;
        let top = profile.iter().copied().fold(0.0_f64, f64::max);
        let reach = if top < radius_m { sqrt(top * (2.0 * radius_m - top)) } else { radius_m };
        let reach_steps = (reach / FINE_M) as usize + 1;
        Self { profile, margin_steps, nodes, reach_steps }
    }

    /// The profile indices `lo..=hi` scanned for node `i` and the index of its centre line,
    /// x = start + i·GRID = (2i − 2·margin_steps)·fine (`lo > hi` when none is).
    fn scanned(i: usize, margin_steps: usize, reach_steps: usize, profile_len: usize) -> (isize, isize, isize) {
        let centre = 2 * i as isize - 2 * margin_steps as isize;
        let lo = (centre - reach_steps as isize).max(0);
        let hi = (centre + reach_steps as isize).min(profile_len as isize - 1);
        (lo, hi, centre)
    }
}

/// The contact patch's raised-cosine weights for a half-length of `half_patch` m, one per grid node across it,
/// and their sum.
fn patch_weights(half_patch: f64) -> (Vec<f64>, f64) {
    let taps = crate::math::round(half_patch / GRID_M) as usize;
    let weights: Vec<f64> = (0..=2 * taps)
        .map(|k| {
            let u = (k as f64 - taps as f64) / (taps as f64 + 1.0);
            1.0 + cos(core::f64::consts::PI * u)
        })
        .collect();
    let norm = weights.iter().sum();
    (weights, norm)
}

/// The highest of `0` and every `points[j] − lift[j]` above it: the ring's height over the profile points
/// `points`, each lifted by its offset's `lift`. A maximum is exact whatever the order it is taken in, so four
/// running maxima side by side (vector instructions) give the bits of one running maximum; a candidate is taken
/// only where it is greater, so `−0.0` never replaces the start's `0.0`.
#[inline]
fn highest_contact(points: &[f64], lift: &[f64]) -> f64 {
    let mut best = [0.0_f64; 4];
    let mut pairs = points.chunks_exact(4).zip(lift.chunks_exact(4));
    for (z, l) in &mut pairs {
        for k in 0..4 {
            let candidate = z[k] - l[k];
            best[k] = if candidate > best[k] { candidate } else { best[k] };
        }
    }
    let rest = points.len() - points.len() % 4;
    for (z, l) in points[rest..].iter().zip(&lift[rest..]) {
        let candidate = z - l;
        best[0] = if candidate > best[0] { candidate } else { best[0] };
    }
    best.into_iter().fold(0.0, |a, b| if b > a { b } else { a })
}

impl EffectiveRoad {
    /// Tabulates the road seen by a tire of `radius_m` with a contact patch of `contact_length_m` that
    /// crosses `bump` at `angle_deg` between the vehicle's axis and the bump's crest (90° = square on).
    pub fn new(bump: &Bump, radius_m: f64, contact_length_m: f64, angle_deg: f64) -> Self {
        let ring = RingEnvelope::new(bump, radius_m, angle_deg, contact_length_m / 2.0);
        Self::from_ring(&ring, contact_length_m)
    }

    /// The road from a ring envelope (of this tire's radius, bump and angle) and the contact patch.
    pub fn from_ring(ring_envelope: &RingEnvelope, contact_length_m: f64) -> Self {
        let half_patch = (contact_length_m / 2.0).max(GRID_M).min(ring_envelope.max_half_patch_m);
        let ring = &ring_envelope.height;
        let n = ring.len();
        let start = ring_envelope.start_m;

        // Contact-patch average with a raised-cosine weight.
        let (weights, norm) = patch_weights(half_patch);
        let taps = weights.len() / 2;
        // Each node's weighted sum is taken tap by tap in order, but the nodes side by side: tap `k` is added to
        // every node before tap `k + 1`, which the compiler runs in vector instructions with each node's sum
        // keeping its order, so its bits. Beyond the ends the ring is zero-padded: adding `w·0 = +0` to a sum of
        // non-negative heights changes no bit, as leaving the tap out did.
        let mut padded = alloc::vec![0.0_f64; n + 2 * taps];
        padded[taps..taps + n].copy_from_slice(ring);
        let mut height = alloc::vec![0.0_f64; n];
        for (k, w) in weights.iter().enumerate() {
            for (h, r) in height.iter_mut().zip(&padded[k..k + n]) {
                *h += w * r;
            }
        }
        for h in &mut height {
            *h /= norm;
        }
        let mut slope = alloc::vec![0.0_f64; n];
        for i in 1..n - 1 {
            slope[i] = (height[i + 1] - height[i - 1]) / (2.0 * GRID_M);
        }
        Self { start_m: start, height, slope }
    }

    /// Effective height (m) and slope at road coordinate `s` (m after the bump's leading edge).
    #[inline(always)]
    pub fn sample(&self, s: f64) -> (f64, f64) {
        let u = (s - self.start_m) / GRID_M;
        if !(u >= 0.0) {
            return (0.0, 0.0);
        }
        // u >= 0 here, so truncation is floor (and avoids a libm call without SSE4.1). Through i64, the
        // conversion is one instruction, and a u beyond i64's range saturates to an index past the table's end
        // (a usize's saturation to usize::MAX would overflow the `+ 1` below).
        let idx = u as i64 as usize;
        let i = idx as f64;
        if idx + 1 >= self.height.len() {
            return (0.0, 0.0);
        }
        let t = u - i;
        let (h0, h1) = (self.height[idx], self.height[idx + 1]);
        let (m0, m1) = (self.slope[idx] * GRID_M, self.slope[idx + 1] * GRID_M);
        let t2 = t * t;
        let t3 = t2 * t;
        let z =
            (2.0 * t3 - 3.0 * t2 + 1.0) * h0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * h1 + (t3 - t2) * m1;
        let dz = ((6.0 * t2 - 6.0 * t) * h0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * h1
            + (3.0 * t2 - 2.0 * t) * m1)
            / GRID_M;
        (z, dz)
    }

    /// Road coordinate of the first node of the table, m (for exporting the table, e.g. to a reference
    /// implementation that must see the identical road).
    pub fn start_m(&self) -> f64 {
        self.start_m
    }

    /// Spacing of the table's nodes, m.
    pub fn grid_m(&self) -> f64 {
        GRID_M
    }

    /// Effective heights at the nodes, m; [`EffectiveRoad::sample`] interpolates them (cubic Hermite with
    /// [`EffectiveRoad::slopes`]) and returns 0 before the first node and from the last but one on.
    pub fn heights(&self) -> &[f64] {
        &self.height
    }

    /// Effective slopes dz/ds at the nodes.
    pub fn slopes(&self) -> &[f64] {
        &self.slope
    }

    /// Highest effective height, m.
    pub fn peak_m(&self) -> f64 {
        self.height.iter().copied().fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ring's envelope and the patch average node by node, tap by tap, as plain loops over the same grid and
    /// weights: the reference the tabulation must reproduce bit for bit.
    fn reference_road(bump: &Bump, radius_m: f64, angle_deg: f64, contact_length_m: f64) -> (Vec<f64>, Vec<f64>) {
        let max_half_patch_m = (contact_length_m / 2.0).max(RING_HALF_PATCH_M);
        let RingGrid { profile, margin_steps, nodes, reach_steps } =
            RingGrid::new(bump, radius_m, angle_deg, max_half_patch_m);
        let lift = |k: usize| {
            let u = (k as f64 * FINE_M).min(radius_m);
            radius_m - sqrt(radius_m * radius_m - u * u)
        };
        let ring: Vec<f64> = (0..nodes)
            .map(|i| {
                let (lo, hi, centre) = RingGrid::scanned(i, margin_steps, reach_steps, profile.len());
                let mut best = 0.0_f64;
                for j in lo..=hi {
                    let z = profile[j as usize];
                    if z > best {
                        best = best.max(z - lift((j - centre).unsigned_abs()));
                    }
                }
                best
            })
            .collect();
        let (weights, norm) = patch_weights((contact_length_m / 2.0).max(GRID_M).min(max_half_patch_m));
        let taps = weights.len() / 2;
        let height = (0..nodes)
            .map(|i| {
                let mut acc = 0.0;
                for (k, w) in weights.iter().enumerate() {
                    let j = i as isize + k as isize - taps as isize;
                    if j >= 0 && (j as usize) < nodes {
                        acc += w * ring[j as usize];
                    }
                }
                acc / norm
            })
            .collect();
        (ring, height)
    }

    #[test]
    fn the_road_is_flat_far_beyond_its_table_and_at_nan() {
        let road = EffectiveRoad::new(&Bump::default(), 0.3, 0.12, 90.0);
        for s in [-1e300, 50.0, 1e19, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            assert_eq!(road.sample(s), (0.0, 0.0), "at {s}");
        }
    }

    proptest::proptest! {
        #[test]
        fn the_tabulated_road_has_the_reference_bits(
            shape in 0..4u32,
            height_m in 0.0..0.12f64,
            length_m in 0.1..0.9f64,
            radius_m in 0.25..0.40f64,
            angle_deg in 60.0..=90.0f64,
            contact_length_m in 0.05..0.4f64,
            dip in -0.01..0.0f64,
        ) {
            let shape = match shape {
                0 => BumpShape::CircularSegment,
                1 => BumpShape::Trapezoid { ramp_m: length_m * 0.3 },
                2 => BumpShape::Cosine,
                // A table that dips below the road before it rises.
                _ => BumpShape::Table { points: alloc::vec![[0.0, 0.0], [0.05, dip], [0.1, 0.0], [0.1 + length_m / 2.0, height_m], [0.1 + length_m, 0.0]] },
            };
            let bump = Bump { shape, height_m, length_m };
            proptest::prop_assume!(bump.validate().is_ok());
            let ring = RingEnvelope::new(&bump, radius_m, angle_deg, contact_length_m / 2.0);
            let road = EffectiveRoad::from_ring(&ring, contact_length_m);
            let (want_ring, want_height) = reference_road(&bump, radius_m, angle_deg, contact_length_m);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
            proptest::prop_assert_eq!(bits(&ring.height), bits(&want_ring));
            proptest::prop_assert_eq!(bits(&road.height), bits(&want_height));
        }
    }

    #[test]
    fn standard_bump_profile() {
        let b = Bump::default();
        assert!((b.height_at(0.25) - 0.05).abs() < 1e-12);
        assert_eq!(b.height_at(-0.1), 0.0);
        assert_eq!(b.height_at(0.6), 0.0);
        assert!(b.height_at(0.01) > 0.0);
    }

    #[test]
    fn envelope_is_lower_than_peak_and_wider_than_bump() {
        let road = EffectiveRoad::new(&Bump::default(), 0.32, 0.14, 90.0);
        let peak = road.peak_m();
        assert!(peak < 0.05 && peak > 0.04, "peak {peak}");
        // The ring starts to climb before the leading edge.
        assert!(road.sample(-0.02).0 > 0.0);
        assert_eq!(road.sample(-0.5).0, 0.0);
        assert_eq!(road.sample(1.5).0, 0.0);
    }

    #[test]
    fn slope_is_the_derivative_of_height() {
        let road = EffectiveRoad::new(&Bump::default(), 0.32, 0.14, 80.0);
        for k in 0..200 {
            let s = -0.3 + k as f64 * 0.00537;
            let h = 1e-5;
            let numeric = (road.sample(s + h).0 - road.sample(s - h).0) / (2.0 * h);
            assert!((numeric - road.sample(s).1).abs() < 1e-3, "s={s}");
        }
    }

    #[test]
    fn oblique_crossing_stretches_the_bump() {
        let square = EffectiveRoad::new(&Bump::default(), 0.32, 0.14, 90.0);
        let oblique = EffectiveRoad::new(&Bump::default(), 0.32, 0.14, 60.0);
        let width = |r: &EffectiveRoad| (0..4000).filter(|k| r.sample(-1.0 + *k as f64 * 1e-3).0 > 0.025).count();
        assert!(width(&oblique) > width(&square));
    }

    #[test]
    fn table_matches_trapezoid() {
        let trap = Bump { shape: BumpShape::Trapezoid { ramp_m: 0.1 }, height_m: 0.05, length_m: 0.5 };
        let table = Bump {
            shape: BumpShape::Table { points: alloc::vec![[1.0, 0.0], [1.1, 0.05], [1.4, 0.05], [1.5, 0.0]] },
            height_m: 0.0,
            length_m: 0.0,
        };
        table.validate().unwrap();
        for k in 0..50 {
            let x = k as f64 * 0.0111;
            assert!((trap.height_at(x) - table.height_at(x)).abs() < 1e-12);
        }
    }
}

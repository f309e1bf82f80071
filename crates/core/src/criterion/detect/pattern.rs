//! The front passage's pattern of floor kicks, looked for again at the rear arrival.

use super::onset::argmax;

/// The rear wheels cross the same bump as the front ones, so the floor's kicks from the front passage (the
/// climb and, sharper on a high or long bump, the landing behind it) recur at the rear arrival. The front
/// passage's pattern is the high-passed jerk from this many samples before the front kick...
const PATTERN_LEAD: usize = 5;
/// ...to this many after the front wheels' landing kick,
const PATTERN_TAIL: usize = 10;
/// which is the strongest kick this many samples after the front kick (bumps of 300–600 mm at 5–12 km/h).
const LANDING_SEARCH: (usize, usize) = (8, 45);
/// The climb found by the kick and the rear end's rise stands unless the pattern's correlation there is below
/// this share of its best in the rear window. Then the pattern's best place is taken, where the rear end
/// rises as the floor kicks. Chosen with a Python port of the detection (equal to it on every development
/// log), counting the rear arrivals misplaced by more than 0.1 s among the crossings found: on the
/// development set (`vdamp simulate --random 800 --seed 77 --mix axle_pairs`) 50 of 797 without the pattern, 30 / 28 / 28 / 30
/// at shares 0.4 / 0.5 / 0.6 / 0.7; on 3000 more crossings (seed 555) 212 of 2992, then 127 / 111 / 111 /
/// 120. Among the logs `vdamp check` judges, the misplaced went from 32 of 779 to 18 of 787 and from 134 of
/// 2914 to 67 of 2948.
const PATTERN_AGREEMENT: f64 = 0.5;

/// A kick repeats the front passage ([`FrontPassage::recurs_at`]) when it is at least this share of the front
/// climb's kick... Chosen on the development set (`vdamp simulate --random 600 --seed 99 --mix axle_pairs`), refused / rear
/// arrivals misplaced by more than 0.1 s among those found: without the repeat 18 / 10, at 0.6 / 0.8 / 1.0
/// 14 / 14, 14 / 13, 15 / 11; on 1000 more crossings (seed 555) 15 / 18, then 8 / 15, 10 / 12, 12 / 15.
const REPEAT_CLIMB_SHARE: f64 = 0.8;
/// ...and is followed, the front climb's lag to its landing kick later (± 2 samples), by at least this share
/// of the front landing's kick. Measured as [`REPEAT_CLIMB_SHARE`]: at 0.3 / 0.5 / 0.7 14 / 13 each on the
/// development set, 10 / 13, 10 / 12, 12 / 14 on seed 555.
const REPEAT_LANDING_SHARE: f64 = 0.5;

/// The front passage's two kicks in the high-passed jerk: the front wheels' climb and their landing behind
/// the bump ([`LANDING_SEARCH`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FrontPassage {
    /// The climb's kick, the jerk's maximum beside the front kick.
    pub climb: f64,
    /// The landing's sample and kick.
    pub landing: usize,
    pub landing_kick: f64,
    /// Samples from the front kick to the landing.
    pub landing_lag: usize,
}

impl FrontPassage {
    /// The passage of the front kick at `front` (fractional sample) in `kick`; `None` when the log ends
    /// before its landing could be looked for.
    pub(super) fn of(kick: &[f64], front: f64) -> Option<Self> {
        let n = kick.len();
        let front = (front + 0.5) as usize;
        if front + LANDING_SEARCH.0 >= n {
            return None;
        }
        let search = front + LANDING_SEARCH.0..(front + LANDING_SEARCH.1).min(n);
        let mut landing = search.start;
        for i in search {
            if kick[i] > kick[landing] {
                landing = i;
            }
        }
        let climb = argmax(kick, front.saturating_sub(3), (front + 4).min(n)).1;
        Some(Self { climb, landing, landing_kick: kick[landing], landing_lag: landing - front })
    }

    /// Whether the kick at `at` (fractional sample) repeats this passage: the rear wheels cross the same bump
    /// at the same speed, so their climb kicks the floor about as hard as the front wheels' did, and their
    /// landing follows it as the front wheels' did (see [`REPEAT_CLIMB_SHARE`]). The body's bounces behind
    /// an oil-empty axle kick as hard, but are not followed by a landing at that lag.
    pub(super) fn recurs_at(&self, kick: &[f64], at: f64) -> bool {
        let at = (at + 0.5) as usize;
        let land = at + self.landing_lag;
        land + 3 <= kick.len()
            && kick[at] >= REPEAT_CLIMB_SHARE * self.climb
            && argmax(kick, land - 2, land + 3).1 >= REPEAT_LANDING_SHARE * self.landing_kick
    }
}

/// The rear arrival the front passage's pattern points to, where it disagrees with `picked` (see
/// [`PATTERN_AGREEMENT`]): the best match of the pattern in `window`, the high-passed jerk `kick`'s maximum
/// beside it, provided the rear end rises there as the floor kicks (`score` above zero). `None` keeps
/// `picked`, also when the log is too short for the pattern.
pub(super) fn front_pattern_rear(
    kick: &[f64],
    score: &[f64],
    front: f64,
    picked: f64,
    window: core::ops::Range<usize>,
) -> Option<f64> {
    let n = kick.len();
    let start = ((front + 0.5) as usize).checked_sub(PATTERN_LEAD)?;
    let end = FrontPassage::of(kick, front)?.landing + PATTERN_TAIL;
    if end > n {
        return None;
    }
    let pattern = &kick[start..end];
    let len = pattern.len();
    let lo = window.start.max(PATTERN_LEAD);
    let hi = window.end.min((n + PATTERN_LEAD).saturating_sub(len));
    let correlation = |i: usize| -> f64 {
        let mut sum = 0.0;
        for (p, k) in pattern.iter().zip(&kick[i - PATTERN_LEAD..]) {
            sum += p * k;
        }
        sum
    };
    // Places from `i` on whose lanes stay inside the signal (the last place of all, `hi − 1`, reads up to
    // its end).
    let fits = |i: usize, lanes: usize| i >= PATTERN_LEAD && i + lanes <= hi.max(PATTERN_LEAD);
    let mut best = (f64::NEG_INFINITY, lo);
    let mut keep = |c: f64, i: usize| {
        if c > best.0 {
            best = (c, i);
        }
    };
    let mut i = lo;
    while i < hi {
        if fits(i, CORRELATION_LANES) {
            for (lane, c) in correlations::<CORRELATION_LANES>(pattern, kick, i).into_iter().enumerate() {
                keep(c, i + lane);
            }
            i += CORRELATION_LANES;
        } else if hi >= CORRELATION_LANES && fits(hi - CORRELATION_LANES, CORRELATION_LANES) {
            // The last places as the block that ends at `hi`, those already kept left out.
            let from = hi - CORRELATION_LANES;
            for (lane, c) in correlations::<CORRELATION_LANES>(pattern, kick, from).into_iter().enumerate() {
                if from + lane >= i {
                    keep(c, from + lane);
                }
            }
            i = hi;
        } else {
            keep(correlation(i), i);
            i += 1;
        }
    }
    if !(best.0 > 0.0) {
        return None;
    }
    let near = |at: f64| ((at as usize).saturating_sub(3).max(lo), (at as usize + 4).min(hi));
    let (a, b) = near(picked);
    let at_picked = if a < b && fits(b - NEAR_LANES.min(b), NEAR_LANES) {
        let from = b - NEAR_LANES;
        let near = correlations::<NEAR_LANES>(pattern, kick, from);
        near[a - from..].iter().copied().fold(f64::NEG_INFINITY, f64::max)
    } else {
        (a..b).map(correlation).fold(f64::NEG_INFINITY, f64::max)
    };
    if at_picked >= PATTERN_AGREEMENT * best.0 {
        return None;
    }
    let matched = argmax(kick, best.1.saturating_sub(3), (best.1 + 4).min(n)).0;
    let rises = (matched as usize).saturating_sub(3)..(matched as usize + 4).min(n);
    score[rises].iter().any(|&s| s > 0.0).then_some(matched)
}

/// Places of the front passage's pattern correlated at once by [`front_pattern_rear`]: eight vector registers
/// of sums, enough for the additions of one place to wait on each other while the others' run.
const CORRELATION_LANES: usize = 16;

/// Places around the picked arrival correlated at once (at most seven are needed).
const NEAR_LANES: usize = 8;

/// The correlations of `pattern` with `kick` at `LANES` neighbouring places from `i` (the pattern's start at
/// `i − PATTERN_LEAD`), each summed in [`front_pattern_rear`]'s order (so with its bits): the lanes share
/// each pattern value and vectorise.
fn correlations<const LANES: usize>(pattern: &[f64], kick: &[f64], i: usize) -> [f64; LANES] {
    let mut sums = [0.0; LANES];
    let shifted = kick[i - PATTERN_LEAD..].windows(LANES);
    for (p, k) in pattern.iter().zip(shifted) {
        for (sum, k) in sums.iter_mut().zip(k) {
            *sum += p * k;
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_passages_pattern_overrules_a_kick_where_it_does_not_recur() {
        // Front climb 1 at sample 40, landing 3 at 60; their copy at 160 and 180; a lone kick at 230, stronger
        // than the climb.
        let mut kick = alloc::vec![0.0; 400];
        for (at, v) in [(40, 1.0), (60, 3.0), (160, 0.8), (180, 2.5), (230, 2.0)] {
            kick[at] = v;
        }
        let rising = alloc::vec![1.0; 400];
        let pick = |picked: f64, score: &[f64]| front_pattern_rear(&kick, score, 40.0, picked, 100..300);
        assert_eq!(pick(230.0, &rising), Some(160.0));
        // Where the pattern agrees, the kick found stands.
        assert_eq!(pick(161.0, &rising), None);
        // The pattern's place must be one where the rear end rises as the floor kicks.
        let mut score = rising.clone();
        score[155..170].fill(0.0);
        assert_eq!(pick(230.0, &score), None);
        // A log that ends inside the front passage's pattern keeps the kick found.
        assert_eq!(front_pattern_rear(&kick[..65], &rising[..65], 40.0, 50.0, 45..60), None);
    }

    #[test]
    fn a_kick_repeats_the_front_passage_when_its_landing_follows_at_the_front_lag() {
        // Front climb 1 at 40, landing 3 at 60; a climb 0.9 at 160 with its landing 2 at 181; a bounce 2 at 230
        // with nothing 20 samples later.
        let mut kick = alloc::vec![0.0; 400];
        for (at, v) in [(40, 1.0), (60, 3.0), (160, 0.9), (181, 2.0), (230, 2.0)] {
            kick[at] = v;
        }
        let passage = FrontPassage::of(&kick, 40.0).unwrap();
        assert_eq!((passage.climb, passage.landing, passage.landing_lag), (1.0, 60, 20));
        assert!(passage.recurs_at(&kick, 160.0));
        assert!(!passage.recurs_at(&kick, 230.0));
        // Too weak a climb, or too weak a landing, is no repeat.
        kick[160] = 0.7;
        assert!(!passage.recurs_at(&kick, 160.0));
        kick[160] = 0.9;
        kick[181] = 1.4;
        assert!(!passage.recurs_at(&kick, 160.0));
        // Nor is a kick whose landing would fall after the log's end.
        kick[181] = 2.0;
        assert!(passage.recurs_at(&kick[..183], 160.0));
        assert!(!passage.recurs_at(&kick[..182], 160.0));
    }
}

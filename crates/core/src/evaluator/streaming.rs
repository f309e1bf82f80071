//! The streaming evaluator: one sample at a time in fixed memory, the batch evaluation run on the window
//! once the crossing is complete.

use alloc::vec::Vec;

use crate::criterion::detect::smoothing::{excursion_threshold, trailing_mean, SMOOTHING_SAMPLES, SUSTAINED_SAMPLES};
use crate::criterion::detect::{rear_lag_window_s, SLOWEST_FOUND_FACTOR};
use crate::criterion::{CriterionConfig, Evaluation, Limits, Refusal, DT};
use crate::log::rules::{present_channels, sample_fault};
use crate::sample::{Sample, SAMPLE_RATE_HZ};

use super::{Evaluator, Method};

/// The trigger fires at this share of the batch detection's excursion threshold, so that it fires no later
/// than the batch detection finds the excursion.
const TRIGGER_SHARE: f64 = 0.9;

/// After the rear axle's latest arrival the evaluation waits for the distance of its climb and landing to
/// pass at the slowest speed, m, and then a little more, s.
const REAR_WINDOW_REACH_M: f64 = 0.55;
const TRIGGER_SLACK_S: f64 = 0.3;

/// How long after the front axle's trigger a stream first tries the evaluation, s: the rear axle's whole search
/// window (to the slowest speed the detection finds, [`SLOWEST_FOUND_FACTOR`] × the slowest accepted), then the
/// climb and landing at that speed. A stream's verdict comes no sooner, and no later than this or the end of the
/// rear oscillation range, whichever is later.
pub fn first_attempt_s(cfg: &CriterionConfig, wheelbase_m: f64) -> f64 {
    let (_, lag_max) = rear_lag_window_s(cfg, wheelbase_m);
    lag_max + REAR_WINDOW_REACH_M / (cfg.min_speed_kmh / 3.6 * SLOWEST_FOUND_FACTOR) + TRIGGER_SLACK_S
}

/// Streaming evaluator for the box: takes one sample at a time in fixed memory and emits the evaluation
/// once the crossing is complete. It gives exactly the numbers of [`Evaluator::evaluate`] on the same log.
#[derive(Clone, Debug)]
pub struct StreamingEvaluator {
    evaluator: Evaluator,
    wheelbase_m: f64,
    buffer: Vec<Sample>,
    len: usize,
    /// The approach's mean pitch rate and the excursion threshold, once the approach is in.
    bias: f64,
    threshold: f64,
    above: usize,
    front_at: Option<usize>,
    next_attempt: usize,
    finished: bool,
    /// Samples pushed since set-up or [`StreamingEvaluator::reset`], the last of them, and the channels the
    /// first had: each push is checked against them by the reader's rules.
    pushed: usize,
    last: Option<Sample>,
    present: Option<[bool; 6]>,
}

impl StreamingEvaluator {
    /// Sets up a streaming evaluator holding up to `capacity` samples (≥ 1500 for a 15 s window).
    pub fn new(cfg: CriterionConfig, limits: Limits, wheelbase_m: f64, capacity: usize) -> Self {
        Self {
            evaluator: Evaluator::new(cfg, limits, capacity),
            wheelbase_m,
            buffer: alloc::vec![Sample::default(); capacity],
            len: 0,
            bias: 0.0,
            threshold: f64::INFINITY,
            above: 0,
            front_at: None,
            next_attempt: usize::MAX,
            finished: false,
            pushed: 0,
            last: None,
            present: None,
        }
    }

    /// Chooses the method that reaches the verdict (no allocation).
    pub fn set_method(&mut self, method: Method) {
        self.evaluator.set_method(method);
    }

    /// Forgets everything pushed so far (no allocation).
    pub fn reset(&mut self) {
        self.len = 0;
        self.threshold = f64::INFINITY;
        self.above = 0;
        self.front_at = None;
        self.next_attempt = usize::MAX;
        self.finished = false;
        self.pushed = 0;
        self.last = None;
        self.present = None;
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The samples held: the window the evaluation (once emitted) judged.
    pub fn samples(&self) -> &[Sample] {
        &self.buffer[..self.len]
    }

    /// The batch evaluator inside: after an evaluation was emitted, its [`Evaluator::last_spectrum`] and
    /// [`Evaluator::last_pitch_rate`] belong to it.
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// Heap bytes held (buffers of the evaluator and the sample window).
    pub fn heap_bytes(&self) -> usize {
        self.evaluator.heap_bytes() + self.buffer.capacity() * core::mem::size_of::<Sample>()
    }

    /// The stream has ended: judges what it holds as the batch evaluator judges a log that ends there (a
    /// rear oscillation range cut short by at most a fifth is judged, with a warning; shorter is refused
    /// as truncated), unless the evaluation was emitted already (then `None`, as after it every push).
    pub fn finish(&mut self) -> Option<Result<Evaluation, Refusal>> {
        if self.finished {
            return None;
        }
        self.finished = true;
        Some(self.evaluator.evaluate(&self.buffer[..self.len], self.wheelbase_m))
    }

    /// The bias and excursion threshold of the approach `buffer[..quiet]`, as the batch detection takes them.
    fn approach(&mut self, quiet: usize) {
        let approach = &self.buffer[..quiet];
        self.bias = approach.iter().map(|s| s.wy).sum::<f64>() / quiet as f64;
        let bias = self.bias;
        let smooth = |i: usize| {
            let window = &approach[i.saturating_sub(2)..(i + 3).min(quiet)];
            window.iter().map(|s| s.wy).sum::<f64>() / window.len() as f64 - bias
        };
        self.threshold = excursion_threshold(smooth, quiet);
    }

    /// Takes the next sample. Returns the evaluation (or refusal) once, when the crossing is complete; a
    /// sample that breaks the reader's rules ([`crate::log::rules::sample_fault`]) is refused at once.
    pub fn push(&mut self, sample: Sample) -> Option<Result<Evaluation, Refusal>> {
        if self.finished {
            return None;
        }
        let present = *self.present.get_or_insert_with(|| present_channels(&sample));
        if let Some(fault) = sample_fault(self.last.as_ref(), &sample, present, DT) {
            self.finished = true;
            return Some(Err(Refusal::BadSample { index: self.pushed, fault }));
        }
        self.pushed += 1;
        self.last = Some(sample);
        let cfg = *self.evaluator.config();
        let quiet = cfg.quiet_samples();
        if self.len == self.buffer.len() {
            if self.front_at.is_some() {
                self.finished = true;
                return Some(Err(Refusal::TooLong { samples: self.len + 1, max: self.buffer.len() }));
            }
            // Still waiting for the bump: keep the newest half as the approach.
            let keep = self.buffer.len() / 2;
            self.buffer.copy_within(self.len - keep.., 0);
            self.len = keep;
            self.approach(quiet.min(keep));
            self.above = 0;
        }
        self.buffer[self.len] = sample;
        self.len += 1;
        if self.len <= quiet {
            if self.len == quiet {
                self.approach(quiet);
            }
            return None;
        }
        if self.front_at.is_none() {
            // A trigger only (the batch evaluation below re-detects everything on the buffer): the batch
            // detection's smoothed pitch rate, two samples late, against 0.9 of its threshold, so that it
            // fires no later than the batch detection finds the excursion.
            let recent = &self.buffer[self.len - SMOOTHING_SAMPLES..self.len];
            let smoothed = trailing_mean(recent.iter().map(|s| s.wy), self.bias);
            self.above = if smoothed.abs() > TRIGGER_SHARE * self.threshold { self.above + 1 } else { 0 };
            if self.above >= SUSTAINED_SAMPLES {
                let front = self.len - SUSTAINED_SAMPLES;
                self.front_at = Some(front);
                self.next_attempt = front + (first_attempt_s(&cfg, self.wheelbase_m) * SAMPLE_RATE_HZ) as usize;
            }
            return None;
        }
        if self.len < self.next_attempt {
            return None;
        }
        match self.evaluator.evaluate(&self.buffer[..self.len], self.wheelbase_m) {
            Err(Refusal::Truncated { needed_s, .. }) => {
                let t0 = self.buffer[0].t;
                let needed = ((needed_s - t0) * SAMPLE_RATE_HZ) as usize + 4;
                if needed <= self.len {
                    self.finished = true;
                    return Some(Err(Refusal::Truncated { needed_s, got_s: sample.t }));
                }
                self.next_attempt = needed;
                None
            }
            // A stream can wait for the whole rear range (the batch evaluator only shortens it for a log that
            // has ended), unless the window is full.
            Ok(e) if e.warnings.rear_oscillation_shortened && self.len < self.buffer.len() => {
                let t0 = self.buffer[0].t;
                let end = e.instants.rear_oscillation.start_s + cfg.rear_oscillation_s;
                self.next_attempt = (((end - t0) * SAMPLE_RATE_HZ) as usize + 4).max(self.len + 1);
                None
            }
            result => {
                self.finished = true;
                Some(result)
            }
        }
    }
}

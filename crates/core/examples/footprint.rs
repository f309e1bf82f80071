//! Memory footprint of the evaluators. Run: `cargo run --release -p vdamp-core --example footprint`.
use vdamp_core::criterion::{CriterionConfig, Evaluator, Limits, StreamingEvaluator};

fn main() {
    let limits = Limits { front: 263.0, rear: 594.0 };
    let batch = Evaluator::new(CriterionConfig::default(), limits, 2000);
    let stream = StreamingEvaluator::new(CriterionConfig::default(), limits, 2.791, 1500);
    println!(
        "Evaluator (2000 samples = 20 s): {} B inline + {} B heap",
        std::mem::size_of::<Evaluator>(),
        batch.heap_bytes()
    );
    println!(
        "StreamingEvaluator (1500 samples = 15 s): {} B inline + {} B heap",
        std::mem::size_of::<StreamingEvaluator>(),
        stream.heap_bytes()
    );
}

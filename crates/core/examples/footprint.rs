//! Memory footprint of the evaluators. Run: `cargo run --release -p vdamp-core --example footprint`.
use vdamp_core::combined::network::{Network, CASES, HIDDEN};
use vdamp_core::combined::{CombinedModel, FEATURES};
use vdamp_core::criterion::{CriterionConfig, Limits};
use vdamp_core::evaluator::{Evaluator, StreamingEvaluator};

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
    // The combined method's model in the shipped file's shape: ten networks, on the heap once per evaluator.
    let networks = (0..vdamp_core::sweep::FOLDS * vdamp_core::sweep::NETWORKS_PER_FOLD)
        .map(|_| {
            Network::new(vec![0.0; HIDDEN * FEATURES], vec![0.0; HIDDEN], vec![0.0; CASES * HIDDEN], [0.0; CASES])
                .expect("the layout's lengths")
        })
        .collect();
    let model = CombinedModel {
        mean: [0.0; FEATURES],
        scale: [1.0; FEATURES],
        networks,
        thresholds: [0.0; 2],
        damping: None,
        sides: None,
        same_car_damping: None,
    };
    println!(
        "CombinedModel (ten networks, held by either evaluator judging by the combined method): {} B inline + {} B heap",
        std::mem::size_of::<CombinedModel>(),
        model.heap_bytes()
    );
}

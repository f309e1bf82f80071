//! How well could any method that reads an axle's damping tell worn axles from intact ones on a random
//! validation set, if it measured that damping exactly? No crossing is simulated: the bound comes from the
//! drawn cars alone.
//!
//! The heave and pitch an axle's climb leaves ringing decay at the axle's damping ratio times the share of
//! damping its two absorbers keep (their mean). Intact cars of the envelope span damping ratios of 0.20–0.42,
//! a factor of 2.1, so a worn axle of a well-damped car can decay like an intact one of a softly damped car.
//! The example gives, per axle, the share of worn axles failed at a specificity of 99.7 % by two rules
//! that read that effective damping ratio without error:
//! - **own axle**: the axle fails below the 0.3 % quantile of the intact axles' effective damping;
//! - **own and other axle**: it fails below a line of its own effective damping, or below a line of its ratio
//!   to the other axle's (the two axles of a car are damped alike: rear = front × 0.85–1.15 in the set);
//!   the pair of lines with the most worn axles failed at ≥ 99.7 % of intact axles passed.
//!
//! Friction, the dampers' nonlinearity, the box's noise and the records' length only lower these figures.
//!
//! Run: `cargo run --release -p vdamp-core --example damping_bound -- [MIX] [SEED] [N]` (default
//! `service 7001 40000`).
use vdamp_core::validation::{axle_truth, random_case_in, AxleTruth, Mix};

/// Specificity the rules are held to.
const SPECIFICITY: f64 = 0.997;

/// One axle of a drawn case.
struct Axle {
    /// Damping ratio times the corners' mean share.
    effective: f64,
    /// The same of the car's other axle.
    other: f64,
    truth: AxleTruth,
    /// One corner oil-empty and the other intact.
    single: bool,
    /// Worn without an oil-empty corner.
    partial: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mix = args.get(1).map_or(Some(Mix::Service), |m| Mix::from_name(m));
    let seed = args.get(2).map_or(Ok(7001), |s| s.parse::<u64>());
    let n = args.get(3).map_or(Ok(40_000), |s| s.parse::<u64>());
    let (Some(mix), Ok(seed), Ok(n)) = (mix, seed, n) else {
        eprintln!("usage: damping_bound [service|axle_pairs] [SEED] [N]");
        std::process::exit(2);
    };
    let mut axles: [Vec<Axle>; 2] = [Vec::new(), Vec::new()];
    for i in 0..n {
        let case = random_case_in(mix, seed, i);
        let d = case.scenario.damper_state;
        let zeta = case.labels.damping_ratio;
        let shares = [[d[0], d[1]], [d[2], d[3]]];
        let effective = [0, 1].map(|a| zeta[a] * (shares[a][0] + shares[a][1]) / 2.0);
        for a in 0..2 {
            let (lo, hi) = (shares[a][0].min(shares[a][1]), shares[a][0].max(shares[a][1]));
            axles[a].push(Axle {
                effective: effective[a],
                other: effective[1 - a],
                truth: axle_truth(shares[a]),
                single: lo <= 0.0 && hi >= 0.85,
                partial: lo > 0.0 && axle_truth(shares[a]) == AxleTruth::Worn,
            });
        }
    }
    println!(
        "{n} cases of mix {} seed {seed}; worn axles failed at {:.1} % specificity",
        mix.name(),
        SPECIFICITY * 100.0
    );
    println!("axle  rule                 single oil-empty   partial loss      all worn");
    for (name, set) in ["front", "rear"].into_iter().zip(&axles) {
        let own = own_line(set);
        print_row(name, "own axle", set, |x| x.effective < own);
        let (line, ratio) = own_and_other_lines(set);
        print_row(name, "own and other axle", set, |x| x.effective < line || x.effective < ratio * x.other);
        println!("      (lines: own {own:.3}; own {line:.3} or ratio {ratio:.2})");
    }
}

/// The intact axles' quantile of effective damping below which a share `1 − SPECIFICITY` of them lies.
fn own_line(set: &[Axle]) -> f64 {
    let mut intact: Vec<f64> = set.iter().filter(|x| x.truth == AxleTruth::Intact).map(|x| x.effective).collect();
    intact.sort_by(f64::total_cmp);
    let allowed = ((1.0 - SPECIFICITY) * intact.len() as f64).floor() as usize;
    intact[allowed.min(intact.len() - 1)]
}

/// The pair (own line, ratio line) on a grid that fails the most worn axles while passing at least
/// `SPECIFICITY` of the intact ones.
fn own_and_other_lines(set: &[Axle]) -> (f64, f64) {
    let intact: Vec<&Axle> = set.iter().filter(|x| x.truth == AxleTruth::Intact).collect();
    let worn: Vec<&Axle> = set.iter().filter(|x| x.truth == AxleTruth::Worn).collect();
    let allowed = ((1.0 - SPECIFICITY) * intact.len() as f64).floor() as usize;
    let mut best = (0, (0.0, 0.0));
    for i in 0..=60 {
        let line = 0.10 + 0.0025 * f64::from(i);
        for j in 0..=60 {
            let ratio = 0.40 + 0.01 * f64::from(j);
            let fails = |x: &Axle| x.effective < line || x.effective < ratio * x.other;
            if intact.iter().filter(|x| fails(x)).count() <= allowed {
                let caught = worn.iter().filter(|x| fails(x)).count();
                if caught > best.0 {
                    best = (caught, (line, ratio));
                }
            }
        }
    }
    best.1
}

fn print_row(axle: &str, rule: &str, set: &[Axle], fails: impl Fn(&Axle) -> bool) {
    let rate = |keep: &dyn Fn(&Axle) -> bool| {
        let group: Vec<&Axle> = set.iter().filter(|x| keep(x)).collect();
        let failed = group.iter().filter(|x| fails(x)).count();
        format!("{:5.1} % ({failed}/{})", 100.0 * failed as f64 / group.len().max(1) as f64, group.len())
    };
    println!(
        "{axle:5} {rule:20} {:18} {:17} {}",
        rate(&|x| x.single),
        rate(&|x| x.partial),
        rate(&|x| x.truth == AxleTruth::Worn)
    );
}

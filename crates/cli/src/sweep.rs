//! `vdamp sweep`: simulate the fleet's most common parameter sets intact and with worn dampers, judge every
//! crossing, and derive the limit values `vdamp check` uses.
//!
//! Writes into `--out DIR`:
//! - `crossings.csv`: one row per crossing in index order (columns: [`CSV_HEADER`]), streamed as the
//!   crossings finish, so memory stays flat whatever the sweep's size;
//! - `limits.json`: the limit values (the format `vdamp check --limits` reads), with how they were chosen
//!   and the separation margins (not for a `--shard`: a shard's limits would be the shard's alone);
//! - `summary.txt`: what is also printed on stdout.
//!
//! Parallel on all cores (rayon) and deterministic: a crossing's row depends only on the sweep's options
//! and its index, and rows are written in index order, so the files are bit-identical whatever the thread
//! count. The default sweep's `limits.json` is `fixtures/limits/default.json`, compiled into `vdamp check`
//! (a test regenerates and compares it).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{BufWriter, IsTerminal as _, Write};
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;
use vdamp_core::criterion::CombinedModel;
use vdamp_core::sweep::{
    DamperCase, LevelKind, LimitDerivation, Outcome, Progress, Row, SweepSpec, Worker, DEFAULT_SETS,
};
use vdamp_core::{Bump, BumpShape, SensorModel};

use crate::error::{CliError, CliResult};
use crate::simulate::BumpKind;

/// Columns of `crossings.csv`.
pub const CSV_HEADER: &str = "index,set_rank,set_share,mass_kg,wheelbase_m,front_axle,rear_axle,level,case,\
damper_fl,damper_fr,damper_rl,damper_rr,speed_kmh,angle_deg,status,reason,detected_speed_kmh,front_axle_s,\
rear_axle_s,front_k,rear_k,front_excitation_esd_max,front_excitation_peak_hz,front_oscillation_esd_max,\
front_oscillation_peak_hz,rear_excitation_esd_max,rear_excitation_peak_hz,rear_oscillation_esd_max,\
rear_oscillation_peak_hz,front_pitch_decay,front_heave_decay,rear_pitch_decay,rear_heave_decay";

/// Estimation level on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LevelArg {
    /// Lowest stiffness, damping and mass properties.
    Minimum,
    /// The central estimate.
    Average,
    /// Highest stiffness, damping and mass properties.
    Maximum,
}

impl From<LevelArg> for LevelKind {
    fn from(l: LevelArg) -> Self {
        match l {
            LevelArg::Minimum => LevelKind::Minimum,
            LevelArg::Average => LevelKind::Average,
            LevelArg::Maximum => LevelKind::Maximum,
        }
    }
}

/// Arguments of `vdamp sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Output directory for crossings.csv, limits.json and summary.txt.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Vehicle registry CSV (format: `fixtures/fleet/README.md`); default: the shipped German-fleet approximation.
    #[arg(long, value_name = "FILE.csv")]
    pub registry: Option<PathBuf>,
    /// Number of parameter sets: the most common ones of the registry.
    #[arg(long, default_value_t = DEFAULT_SETS)]
    pub top: usize,
    /// Estimation levels of every set.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "minimum,average,maximum")]
    pub levels: Vec<LevelArg>,
    /// Crossing speeds, km/h (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "8.73", allow_negative_numbers = true)]
    pub speeds_kmh: Vec<f64>,
    /// Crossing angles, degrees (comma-separated; 90 = square on). The default spans the stations' 80–90°:
    /// trained square on only, the combined method takes an intact car crossing at 85° for a worn one.
    #[arg(long, value_delimiter = ',', default_value = "80,85,90", allow_negative_numbers = true)]
    pub angles_deg: Vec<f64>,
    /// Add partial oil loss on each axle: the damping left, e.g. `0.5,0.25` (reported; limits come from the
    /// intact and oil-empty cases only).
    #[arg(long, value_delimiter = ',', value_name = "FRACTION", allow_negative_numbers = true)]
    pub partial: Vec<f64>,
    /// Add the four cases of one oil-empty absorber (reported; not used for the limits).
    #[arg(long)]
    pub single: bool,
    /// Add the case of all four absorbers oil-empty (labelled degraded on both axles, so used for the limits).
    #[arg(long)]
    pub both: bool,
    /// Bump cross-section.
    #[arg(long, value_enum, default_value = "circular")]
    pub bump: BumpKind,
    /// Bump height, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 50.0)]
    pub bump_height_mm: f64,
    /// Bump length across its crest, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 500.0)]
    pub bump_length_mm: f64,
    /// Ramp length of a trapezoid bump, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 150.0)]
    pub bump_ramp_mm: f64,
    /// Simulate a real box (misalignment, bias, noise, vibration, 16 bits); crossing i uses seed --seed + i.
    #[arg(long)]
    pub noise: bool,
    /// Seed of the sensor effects.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores). The output does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only shard I of N (`I/N`, 0-based): a contiguous part of the crossings; the shards' crossings.csv
    /// rows, concatenated in shard order, are the whole sweep's.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
}

fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (i, n) = text.split_once('/').ok_or("expected I/N, e.g. 0/4")?;
    let i: usize = i.trim().parse().map_err(|_| format!("shard index {i:?} is not a number"))?;
    let n: usize = n.trim().parse().map_err(|_| format!("shard count {n:?} is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("shard {i}/{n}: needs 0 <= I < N"));
    }
    Ok((i, n))
}

/// The crossings of shard `i` of `n` of a sweep of `len` crossings.
pub fn shard_range(len: usize, (i, n): (usize, usize)) -> std::ops::Range<usize> {
    (len * i / n)..(len * (i + 1) / n)
}

/// Builds the sweep from the arguments; returns it with the registry's name.
fn spec(args: &SweepArgs) -> CliResult<(SweepSpec, String)> {
    if args.top == 0 {
        return Err(CliError::input("--top must be at least 1"));
    }
    let (file, registry) = crate::fleet::load_registry(args.registry.as_deref()).map_err(|e| CliError {
        message: e.to_string(),
        code: if e.exit_code() == 2 { crate::error::EXIT_INPUT } else { crate::error::EXIT_OUTPUT },
    })?;
    let space = vdamp_core::fleet::ParameterSpace::new(&registry);
    let mut cases = DamperCase::paper();
    for &f in &args.partial {
        if !(0.0..=1.0).contains(&f) {
            return Err(CliError::input(format!("--partial {f}: the damping left must be between 0 and 1")));
        }
        cases.push(DamperCase::partial(true, f));
        cases.push(DamperCase::partial(false, f));
    }
    if args.both {
        cases.push(DamperCase::new("both_oil_empty", [0.0; 4]));
    }
    if args.single {
        cases.extend((0..4).map(DamperCase::single));
    }
    let shape = match args.bump {
        BumpKind::Circular => BumpShape::CircularSegment,
        BumpKind::Trapezoid => BumpShape::Trapezoid { ramp_m: args.bump_ramp_mm / 1e3 },
        BumpKind::Cosine => BumpShape::Cosine,
    };
    let mut spec = SweepSpec::paper(space.top(args.top).to_vec());
    spec.levels = args.levels.iter().map(|&l| l.into()).collect();
    spec.cases = cases;
    spec.speeds_kmh.clone_from(&args.speeds_kmh);
    spec.angles_deg.clone_from(&args.angles_deg);
    spec.bump = Bump { shape, height_m: args.bump_height_mm / 1e3, length_m: args.bump_length_mm / 1e3 };
    if args.noise {
        spec.sensor = SensorModel::envelope(args.seed);
    }
    spec.validate().map_err(|e| CliError::input(e.to_string()))?;
    Ok((spec, file))
}

/// A progress bar on stderr, drawn only on a terminal and without `--quiet`.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn advance(&self, crossings: usize) {
        self.0.inc(crossings as u64);
    }
}

/// Blocks of crossings simulated in parallel before their rows are written (bounds the rows held).
const GROUP_BLOCKS: usize = 256;

/// Values kept per case and axle for the summary's median (beyond, the median is of a sample).
const SUMMARY_VALUES: usize = 50_000;

/// Failure messages kept for the summary (all are counted).
const FAILURES_SHOWN: usize = 20;

/// Minimum, maximum and a sample for the median of one case's criterion values.
#[derive(Debug)]
struct Spread {
    min: f64,
    max: f64,
    sample: Vec<f64>,
}

impl Default for Spread {
    fn default() -> Self {
        Self { min: f64::INFINITY, max: f64::NEG_INFINITY, sample: Vec::new() }
    }
}

impl Spread {
    fn add(&mut self, k: f64) {
        self.min = self.min.min(k);
        self.max = self.max.max(k);
        // The median is of the first SUMMARY_VALUES: a sweep's order mixes sets, levels and cases evenly.
        if self.sample.len() < SUMMARY_VALUES {
            self.sample.push(k);
        }
    }
}

/// Counts for the summary.
#[derive(Default)]
struct Tally {
    judged: usize,
    refused: BTreeMap<String, usize>,
    failed: Vec<String>,
    failures: usize,
    /// Criterion values per case name: `[front, rear]`.
    by_case: BTreeMap<String, [Spread; 2]>,
}

/// Runs `vdamp sweep`.
pub fn run(args: &SweepArgs, quiet: bool, stdout: &mut dyn Write) -> CliResult<()> {
    let (spec, registry_name) = spec(args)?;
    let range = args.shard.map_or(0..spec.len(), |s| shard_range(spec.len(), s));
    let threads = args.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::input(format!("--threads {threads}: {e}")))?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::output(format!("{}: cannot create directory: {e}", args.out.display())))?;
    let csv_path = args.out.join("crossings.csv");
    let csv_err = |e: std::io::Error| CliError::output(format!("{}: cannot write: {e}", csv_path.display()));
    let mut csv = BufWriter::new(std::fs::File::create(&csv_path).map_err(csv_err)?);
    writeln!(csv, "{CSV_HEADER}").map_err(csv_err)?;

    let visible = !quiet && std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(
        Some(range.len() as u64),
        if visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() },
    );
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} crossings ({per_sec}, {eta} left)")
            .map_err(|e| CliError::output(e.to_string()))?
            .progress_chars("=> "),
    );
    let bar = Bar(bar);
    // A hidden bar still takes its lock on every crossing; without one nothing is shared between threads.
    let progress: &dyn Progress = if visible { &bar } else { &vdamp_core::sweep::NoProgress };
    let started = std::time::Instant::now();

    // Blocks of crossings that share a vehicle and its road (consecutive indices), processed a bounded
    // number at a time so rows stream out in index order.
    let block = (spec.len() / spec.sets.len().max(1) / spec.angles_deg.len().max(1)).max(1);
    let mut derivation = LimitDerivation::default();
    let mut tally = Tally::default();
    let mut line = String::new();
    let mut group: Vec<std::ops::Range<usize>> = Vec::with_capacity(GROUP_BLOCKS);
    let mut start = range.start;
    while start < range.end {
        group.clear();
        while start < range.end && group.len() < GROUP_BLOCKS {
            let end = ((start / block + 1) * block).min(range.end);
            group.push(start..end);
            start = end;
        }
        let rows: Vec<Vec<(usize, vdamp_core::Result<Row>)>> = pool.install(|| {
            group
                .par_iter()
                .map_init(
                    || Worker::new(&spec),
                    |worker, r| {
                        let mut rows = Vec::with_capacity(r.len());
                        worker.run_range(&spec, r.clone(), progress, |i, row| rows.push((i, row)));
                        rows
                    },
                )
                .collect()
        });
        for (index, row) in rows.into_iter().flatten() {
            line.clear();
            match row {
                Ok(row) => {
                    derivation.add(&spec, &row);
                    record(&mut tally, &spec, &row);
                    csv_row(&mut line, &spec, &row);
                }
                Err(e) => {
                    tally.failures += 1;
                    if tally.failed.len() < FAILURES_SHOWN {
                        tally.failed.push(format!("crossing {index}: {e}"));
                    }
                    csv_failed_row(&mut line, &spec, index, &e.to_string());
                }
            }
            csv.write_all(line.as_bytes()).map_err(csv_err)?;
        }
    }
    csv.flush().map_err(csv_err)?;
    bar.0.finish_and_clear();
    let elapsed = started.elapsed();

    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "sweep: {} crossings{} of the top {} parameter sets of {registry_name}",
        range.len(),
        args.shard.map(|(i, n)| format!(" (shard {i}/{n} of {})", spec.len())).unwrap_or_default(),
        spec.sets.len()
    );
    let _ = writeln!(
        summary,
        "levels {}; cases {}; speeds {:?} km/h; angles {:?} deg; sensor {}",
        spec.levels.iter().map(|l| l.name()).collect::<Vec<_>>().join("/"),
        spec.cases.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("/"),
        spec.speeds_kmh,
        spec.angles_deg,
        if args.noise { format!("envelope, seeds from {}", args.seed) } else { "ideal".into() }
    );
    let _ = writeln!(summary, "judged {}, refused {}, not simulated {}", tally.judged, refused(&tally), tally.failures);
    for (reason, n) in &tally.refused {
        let _ = writeln!(summary, "  refused {n}: {reason}");
    }
    for f in &tally.failed {
        let _ = writeln!(summary, "  not simulated: {f}");
    }
    let _ =
        writeln!(summary, "criterion K by case (judged crossings): front min / median / max, rear min / median / max");
    for case in &spec.cases {
        if let Some([f, r]) = tally.by_case.get(&case.name) {
            let _ = writeln!(summary, "  {:<16} {}   {}", case.name, spread(f), spread(r));
        }
    }
    let limits = if args.shard.is_none() {
        let limits = derivation.derive().map_err(|e| CliError::input(format!("cannot derive limits: {e}")))?;
        let (model, fit) =
            derivation.fit_combined().map_err(|e| CliError::input(format!("cannot fit the combined method: {e}")))?;
        let model = round_model(&model);
        for (name, l) in ["front", "rear"].iter().zip(&limits) {
            let _ = writeln!(
                summary,
                "{name} limit {}: specificity {:.1} % ({}/{} intact pass), sensitivity {:.1} % ({}/{} oil-empty fail), \
                 separation {} (oil-empty min / intact max), margin {}",
                sig(l.limit),
                100.0 * l.specificity(),
                l.intact - l.false_fails,
                l.intact,
                100.0 * l.sensitivity(),
                l.degraded - l.false_passes,
                l.degraded,
                sig(l.separation),
                sig(l.margin),
            );
        }
        for (name, l) in ["front", "rear"].iter().zip(&fit) {
            let _ = writeln!(
                summary,
                "{name} combined: specificity {:.1} % ({}/{}), sensitivity {:.1} % ({}/{}), score gap {} (oil-empty min \
                 - intact max)",
                100.0 * l.specificity(),
                l.intact - l.false_fails,
                l.intact,
                100.0 * l.sensitivity(),
                l.degraded - l.false_passes,
                l.degraded,
                sig(l.separation),
            );
        }
        Some((limits, model, fit))
    } else {
        let _ = writeln!(summary, "shard: no limits (derive them from the whole sweep)");
        None
    };
    if let Some((limits, model, fit)) = limits {
        let text = limits_json(&spec, &registry_name, &derivation, &limits, &model, &fit);
        crate::error::write_file(&args.out.join("limits.json"), text.as_bytes(), stdout)?;
    }
    crate::error::write_file(&args.out.join("summary.txt"), summary.as_bytes(), stdout)?;
    stdout.write_all(summary.as_bytes()).map_err(|e| CliError::output(format!("stdout: {e}")))?;
    if !quiet {
        let secs = elapsed.as_secs_f64();
        eprintln!(
            "{} crossings in {secs:.2} s ({:.0} per second, {} threads); wrote {}",
            range.len(),
            range.len() as f64 / secs.max(1e-9),
            pool.current_num_threads(),
            args.out.display()
        );
    }
    Ok(())
}

fn refused(t: &Tally) -> usize {
    t.refused.values().sum()
}

/// `min / median / max` of a case's values, four significant digits.
fn spread(values: &Spread) -> String {
    if values.sample.is_empty() {
        return "-".into();
    }
    let mut v = values.sample.clone();
    v.sort_by(f64::total_cmp);
    format!("{:>9} {:>9} {:>9}", sig(values.min), sig(v[v.len() / 2]), sig(values.max))
}

/// The combined model with six significant digits (the file's precision).
fn round_model(m: &CombinedModel) -> CombinedModel {
    let r = |x: f64| if x.is_finite() && x != 0.0 { format!("{x:.5e}").parse().unwrap_or(x) } else { x };
    let axle = |a: &vdamp_core::criterion::AxleModel| vdamp_core::criterion::AxleModel {
        mean: a.mean.map(r),
        scale: a.scale.map(r),
        weights: a.weights.map(r),
        bias: r(a.bias),
    };
    CombinedModel { front: axle(&m.front), rear: axle(&m.rear) }
}

/// Four significant digits, as a number (the limit file's precision: robust to last-bit differences of the
/// platform's maths library).
fn sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.3e}").parse().unwrap_or(x)
}

fn record(tally: &mut Tally, spec: &SweepSpec, row: &Row) {
    match &row.outcome {
        Outcome::Judged(e) => {
            tally.judged += 1;
            let entry = tally.by_case.entry(spec.cases[row.job.case].name.clone()).or_default();
            entry[0].add(e.front.k);
            entry[1].add(e.rear.k);
        }
        Outcome::Refused(r) => {
            // Counted by kind (the variant's name): the messages differ in their numbers.
            let debug = format!("{r:?}");
            let kind = debug.split([' ', '{', '(']).next().unwrap_or_default().to_string();
            *tally.refused.entry(kind).or_default() += 1;
        }
    }
}

/// A CSV field, quoted when it holds a comma or a quote.
fn field(out: &mut String, text: &str) {
    if text.contains([',', '"', '\n']) {
        out.push('"');
        out.push_str(&text.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// The columns up to `angle_deg`, shared by every row.
fn csv_prefix(out: &mut String, spec: &SweepSpec, index: usize) {
    let job = spec.job(index);
    let set = &spec.sets[job.set];
    let case = &spec.cases[job.case];
    let level = spec.levels[job.level];
    let vehicle_mass = set.value(vdamp_core::fleet::Parameter::Mass);
    let wheelbase = set.value(vdamp_core::fleet::Parameter::Wheelbase);
    let _ = write!(
        out,
        "{index},{},{},{vehicle_mass},{wheelbase},{},{},{},",
        job.set + 1,
        set.share,
        set.front_axle.name(),
        set.rear_axle.name(),
        level.name()
    );
    field(out, &case.name);
    let d = case.states;
    let _ = write!(
        out,
        ",{},{},{},{},{},{}",
        d[0], d[1], d[2], d[3], spec.speeds_kmh[job.speed], spec.angles_deg[job.angle]
    );
}

fn csv_row(out: &mut String, spec: &SweepSpec, row: &Row) {
    csv_prefix(out, spec, row.job.index);
    match &row.outcome {
        Outcome::Judged(e) => {
            let _ =
                write!(out, ",judged,,{},{},{}", e.speed_mps * 3.6, e.instants.front_axle_s, e.instants.rear_axle_s);
            let _ = write!(out, ",{},{}", e.front.k, e.rear.k);
            for a in [&e.front, &e.rear] {
                let _ = write!(
                    out,
                    ",{},{},{},{}",
                    a.excitation_esd_max, a.excitation_peak_hz, a.oscillation_esd_max, a.oscillation_peak_hz
                );
            }
            for a in [&e.front, &e.rear] {
                let _ = write!(out, ",{},{}", a.pitch_decay, a.heave_decay);
            }
        }
        Outcome::Refused(r) => {
            out.push_str(",refused,");
            field(out, &r.to_string());
            out.push_str(&",".repeat(17));
        }
    }
    out.push('\n');
}

fn csv_failed_row(out: &mut String, spec: &SweepSpec, index: usize, message: &str) {
    csv_prefix(out, spec, index);
    out.push_str(",not_simulated,");
    field(out, message);
    out.push_str(&",".repeat(17));
    out.push('\n');
}

/// The limit file: what `vdamp check --limits` reads, with the derivation.
fn limits_json(
    spec: &SweepSpec,
    registry: &str,
    derivation: &LimitDerivation,
    limits: &[vdamp_core::sweep::AxleLimit; 2],
    model: &CombinedModel,
    fit: &[vdamp_core::sweep::AxleLimit; 2],
) -> String {
    let axle = |l: &vdamp_core::sweep::AxleLimit| {
        json!({
            "limit": sig(l.limit),
            "intact_crossings": l.intact,
            "oil_empty_crossings": l.degraded,
            "false_fails": l.false_fails,
            "false_passes": l.false_passes,
            "intact_max": sig(l.intact_max),
            "oil_empty_min": sig(l.degraded_min),
            "separation": sig(l.separation),
            "margin": sig(l.margin),
        })
    };
    let fitted = |l: &vdamp_core::sweep::AxleLimit| {
        json!({
            "intact_crossings": l.intact,
            "oil_empty_crossings": l.degraded,
            "false_fails": l.false_fails,
            "false_passes": l.false_passes,
            "score_gap": sig(l.separation),
        })
    };
    let doc = json!({
        "method": "combined",
        "front": sig(limits[0].limit),
        "rear": sig(limits[1].limit),
        "derivation": format!(
            "vdamp sweep: top {} parameter sets of {registry} x levels {} x cases {} at {:?} km/h, {:?} deg, {} box: \
             {} crossings judged, {} refused; each axle's limit misjudges the fewest labelled crossings (intact or \
             both absorbers oil-empty; ties: fewer intact axles failed) and sits at the geometric midpoint of its gap; \
             the combined method is a logistic regression per axle on the features {:?} (L2 1.0, standardised), \
             its threshold placed the same way",
            spec.sets.len(),
            spec.levels.iter().map(|l| l.name()).collect::<Vec<_>>().join("/"),
            spec.cases.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("/"),
            spec.speeds_kmh,
            spec.angles_deg,
            if spec.sensor == SensorModel::ideal() { "ideal" } else { "noisy" },
            derivation.judged(),
            derivation.refused(),
            vdamp_core::criterion::FEATURE_NAMES,
        ),
        "selection": {
            "front": axle(&limits[0]),
            "rear": axle(&limits[1]),
            "combined_front": fitted(&fit[0]),
            "combined_rear": fitted(&fit[1]),
        },
        "combined": model,
    });
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    text
}

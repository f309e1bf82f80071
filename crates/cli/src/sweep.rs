//! `vdamp sweep`: simulate the fleet's most common parameter sets intact and with worn dampers, judge every
//! crossing, and derive the limit values `vdamp check` uses.
//!
//! Writes into `--out DIR`:
//! - `crossings.csv`: one row per crossing in index order (columns: [`CSV_HEADER`]), streamed as the
//!   crossings finish, so memory stays flat whatever the sweep's size;
//! - `limits.json`: the limit values (the format `vdamp check --limits` reads), with how they were chosen
//!   and the separation margins, and the combined method's model unless `--method paper_esd` (not for a
//!   `--shard`: a shard's limits would be the shard's alone);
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
use vdamp_core::combined::network::Network;
use vdamp_core::sweep::csv::Record;
use vdamp_core::sweep::limits::{sig, LimitsFile};
use vdamp_core::sweep::{
    shard_range, FitRunner, LevelKind, LimitDerivation, Outcome, Progress, Row, SweepOptions, SweepSpec, Worker,
    DEFAULT_SETS,
};

use crate::check::MethodArg;
use crate::error::{CliError, CliResult};
use crate::simulate::BumpKind;

/// Columns of `crossings.csv`.
pub use vdamp_core::sweep::csv::HEADER as CSV_HEADER;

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
#[allow(clippy::struct_excessive_bools)] // command-line switches, each on its own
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
    /// Crossing speeds, km/h (comma-separated). The default spans the judged 5–15 km/h: trained at the
    /// nominal speed only, the combined method misjudges slow and fast crossings more often.
    #[arg(long, value_delimiter = ',', default_value = "6,8.73,11,14", allow_negative_numbers = true)]
    pub speeds_kmh: Vec<f64>,
    /// Crossing angles, degrees (comma-separated; 90 = square on). The default spans the stations' 80–90°:
    /// trained square on only, the combined method takes an intact car crossing at 85° for a worn one.
    #[arg(long, value_delimiter = ',', default_value = "80,85,90", allow_negative_numbers = true)]
    pub angles_deg: Vec<f64>,
    /// Factors on the suspension friction of every set (comma-separated; 1 = the estimate of 120 N per front
    /// and 80 N per rear corner, or under the stations' conditions the friction drawn for the group).
    #[arg(long, value_delimiter = ',', default_value = "1", allow_negative_numbers = true)]
    pub friction_factors: Vec<f64>,
    /// Add partial oil loss on each axle: the damping left, e.g. `0.5,0.25` (reported; limits come from the
    /// intact and oil-empty cases only).
    #[arg(long, value_delimiter = ',', value_name = "FRACTION", allow_negative_numbers = true)]
    pub partial: Vec<f64>,
    /// Add the four cases of one oil-empty absorber (reported; not used for the limits).
    #[arg(long)]
    pub single: bool,
    /// Leave out the case of all four absorbers oil-empty (labelled degraded on both axles, so used for the
    /// limits; without it the combined method learns that a worn front means an intact rear).
    #[arg(long)]
    pub no_both: bool,
    /// Keep every set's estimate as it is and cross the one bump of `--bump` (the paper's sweep). By
    /// default each set × angle × level draws the stations' conditions from the operating envelope (friction
    /// 40–250 N per corner, spring and damper shapes, the box's position, a bump of 40–80 mm of the three
    /// shapes; the level's stiffness within its third of 0.8–1.8 Hz, its damping ratio anywhere in 0.2–0.42,
    /// the rear axle's apart from the front's, tires and mass properties within their ranges; intact
    /// absorbers at 85–100 %), seeded by --seed: trained on the estimates alone, the combined method takes
    /// high-friction or low-bump crossings for damped ones.
    #[arg(long)]
    pub nominal_conditions: bool,
    /// Bump cross-section (with --nominal-conditions).
    #[arg(long, value_enum, default_value = "circular", requires = "nominal_conditions")]
    pub bump: BumpKind,
    /// Bump height, mm (with --nominal-conditions).
    #[arg(long, allow_negative_numbers = true, default_value_t = 50.0, requires = "nominal_conditions")]
    pub bump_height_mm: f64,
    /// Bump length across its crest, mm (with --nominal-conditions).
    #[arg(long, allow_negative_numbers = true, default_value_t = 500.0, requires = "nominal_conditions")]
    pub bump_length_mm: f64,
    /// Ramp length of a trapezoid bump, mm (with --nominal-conditions).
    #[arg(long, allow_negative_numbers = true, default_value_t = 150.0, requires = "nominal_conditions")]
    pub bump_ramp_mm: f64,
    /// Simulate an ideal box instead of real ones (by default crossing i is recorded by its own box drawn
    /// from the envelope with seed --seed + i: misalignment, bias, noise, vibration, 16 bits).
    #[arg(long)]
    pub ideal_box: bool,
    /// Draws of the stations' conditions per set, angle and level (default: 3, or 1 with
    /// --nominal-conditions). One draw places the combined method's thresholds by chance: on 3000 random
    /// crossings, single-draw sweeps of three seeds cost 355–869 (10 × false fails + false passes),
    /// three-draw ones 288–549 (measured before the climb values; five draws did not do better).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    pub draws: Option<usize>,
    /// How many false passes one false fail weighs when the combined method's thresholds are placed on the
    /// sweep's held-out scores. With `--single --partial 0.4 --draws 2`, which teach single oil-empty
    /// absorbers and partial oil loss as worn axles, 100 keeps the intact axles of unseen cars at 99.4-99.9 %
    /// (30 gives 99.0-99.4 %).
    #[arg(long, default_value_t = vdamp_core::sweep::FALSE_FAIL_WEIGHT,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000))]
    pub false_fail_weight: usize,
    /// The limits file's method: `combined` (default) fits the combined method's networks on the crossings
    /// as well as the paper's limits; `paper_esd` derives the paper's limits of K alone, without the fit
    /// (most of a small sweep's time), and writes a file of that method.
    #[arg(long, value_enum, default_value = "combined")]
    pub method: MethodArg,
    /// Seed of the sensor effects and of the stations' conditions.
    #[arg(long, default_value_t = vdamp_core::sweep::DEFAULT_NOISE_SEED)]
    pub seed: u64,
    /// Worker threads, at most 1024 (default: all cores). The output does not depend on it.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=vdamp_core::sweep::MAX_THREADS as u64))]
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
    let bump_name = match args.bump {
        BumpKind::Circular => "circular",
        BumpKind::Trapezoid => "trapezoid",
        BumpKind::Cosine => "cosine",
    };
    let options = SweepOptions {
        levels: args.levels.iter().map(|&l| l.into()).collect(),
        speeds_kmh: args.speeds_kmh.clone(),
        angles_deg: args.angles_deg.clone(),
        friction_factors: args.friction_factors.clone(),
        partial: args.partial.clone(),
        single: args.single,
        both: !args.no_both,
        bump: SweepOptions::bump_from(bump_name, args.bump_height_mm, args.bump_length_mm, args.bump_ramp_mm)
            .ok_or_else(|| CliError::input(format!("--bump {bump_name}: unknown")))?,
        noise_seed: (!args.ideal_box).then_some(args.seed),
        envelope_seed: (!args.nominal_conditions).then_some(args.seed),
        draws: args.draws,
        false_fail_weight: args.false_fail_weight,
    };
    let spec = options.spec(space.top(args.top).to_vec()).map_err(|e| match e {
        vdamp_core::Error::InvalidParameter { name, value, reason } if name == "partial" => {
            CliError::input(format!("--partial {value}: {reason}"))
        }
        e => CliError::input(e.to_string()),
    })?;
    Ok((spec, file))
}

/// A progress bar on stderr, drawn only on a terminal and without `--quiet`.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn advance(&self, crossings: usize) {
        self.0.inc(crossings as u64);
    }
}

/// Blocks of crossings simulated in parallel before their rows are written: with blocks of at most
/// [`vdamp_core::sweep::MAX_BLOCK`] crossings, at most 4096 rows are held, whatever the sweep's size.
const GROUP_BLOCKS: usize = 64;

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
    let range = match args.shard {
        Some(s) => shard_range(spec.len(), s).map_err(|e| CliError::input(e.to_string()))?,
        None => 0..spec.len(),
    };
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

    let (derivation, tally) =
        simulate(&spec, range.clone(), &pool, progress, &mut |line| csv.write_all(line.as_bytes()).map_err(csv_err))?;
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
        "levels {}; cases {}; speeds {:?} km/h; angles {:?} deg; friction x {:?}; sensor {}; conditions {}",
        spec.levels.iter().map(|l| l.name()).collect::<Vec<_>>().join("/"),
        spec.cases.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("/"),
        spec.speeds_kmh,
        spec.angles_deg,
        spec.friction_factors,
        if args.ideal_box { "ideal".into() } else { format!("envelope, seeds from {}", args.seed) },
        if args.nominal_conditions { "nominal".into() } else { format!("envelope, seed {}", args.seed) }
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
        Some(derive(args, &pool, &derivation, &mut summary)?)
    } else {
        let _ = writeln!(summary, "shard: no limits (derive them from the whole sweep)");
        None
    };
    if let Some((limits, combined)) = limits {
        let file = LimitsFile::new(&spec, &registry_name, &derivation, &limits, combined.as_ref());
        let text = file.to_json().map_err(|e| CliError::output(format!("limits.json: {e}")))?;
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

/// The combined method's fits on the rayon pool in use; they come back in fold order.
struct OnAllCores;

impl FitRunner for OnAllCores {
    fn run(&self, fits: usize, fit: &(dyn Fn(usize) -> Network + Sync)) -> Vec<Network> {
        (0..fits).into_par_iter().map(fit).collect()
    }
}

/// Simulates and judges the crossings of `range` on `pool`, a bounded number of blocks at a time so that rows
/// stream out in index order; hands each row's `crossings.csv` line to `write`.
fn simulate(
    spec: &SweepSpec,
    range: std::ops::Range<usize>,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
    write: &mut dyn FnMut(&str) -> CliResult<()>,
) -> CliResult<(LimitDerivation, Tally)> {
    // Blocks of crossings that share a vehicle and its road (consecutive indices), processed a bounded
    // number at a time so rows stream out in index order.
    let mut blocks = spec.blocks(range);
    let mut derivation = LimitDerivation::default();
    let mut tally = Tally::default();
    let mut line = String::new();
    let mut group: Vec<std::ops::Range<usize>> = Vec::with_capacity(GROUP_BLOCKS);
    loop {
        group.clear();
        group.extend(blocks.by_ref().take(GROUP_BLOCKS));
        if group.is_empty() {
            break;
        }
        let rows: Vec<Vec<(usize, vdamp_core::Result<Row>)>> = pool.install(|| {
            group
                .par_iter()
                .map_init(|| Worker::new(spec), |worker, r| worker.rows(spec, r.clone(), progress))
                .collect()
        });
        for (index, row) in rows.into_iter().flatten() {
            line.clear();
            match &row {
                Ok(row) => {
                    derivation.add(spec, row);
                    record(&mut tally, spec, row);
                }
                Err(e) => {
                    tally.failures += 1;
                    if tally.failed.len() < FAILURES_SHOWN {
                        tally.failed.push(format!("crossing {index}: {e}"));
                    }
                }
            }
            Record::new(spec, index, row.as_ref()).write(&mut line);
            write(&line)?;
        }
    }
    Ok((derivation, tally))
}

/// The paper's limits per axle, and the combined method's model with its held-out figures.
type Derived = (
    [vdamp_core::sweep::AxleLimit; 2],
    Option<(vdamp_core::combined::CombinedModel, [vdamp_core::sweep::AxleLimit; 2])>,
);

/// The paper's limits and (with `--method combined`) the combined method's fit from the whole sweep, their
/// figures appended to `summary`.
fn derive(
    args: &SweepArgs,
    pool: &rayon::ThreadPool,
    derivation: &LimitDerivation,
    summary: &mut String,
) -> CliResult<Derived> {
    let limits = derivation.derive().map_err(|e| CliError::input(format!("cannot derive limits: {e}")))?;
    let combined = match args.method {
        MethodArg::Combined => Some(
            pool.install(|| derivation.fit_combined_with(&OnAllCores, args.false_fail_weight))
                .map_err(|e| CliError::input(format!("cannot fit the combined method: {e}")))?,
        ),
        MethodArg::PaperEsd => None,
    };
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
    for (name, l) in ["front", "rear"].iter().zip(combined.iter().flat_map(|(_, fit)| fit)) {
        let _ = writeln!(
            summary,
            "{name} combined, held-out scores: specificity {:.1} % ({}/{}), sensitivity {:.1} % ({}/{}), score gap {} (oil-empty min \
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
    Ok((limits, combined))
}

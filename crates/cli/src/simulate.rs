//! `vdamp simulate`: one bump crossing of the five-mass model, written as a vdamp-log-1 file; or, with
//! `--random N`, a validation set of N random crossings across the operating envelope
//! ([`vdamp_core::validation`]) with their truth in `labels.csv`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use vdamp_core::{Bump, BumpShape, Scenario, SensorModel, Simulation, Vehicle};

use crate::error::{read_file, write_file, CliError, CliResult};

/// Damper condition presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum Condition {
    /// All four dampers intact.
    Intact,
    /// Both front dampers oil-empty.
    FrontDegraded,
    /// Both rear dampers oil-empty.
    RearDegraded,
    /// All four dampers oil-empty.
    BothDegraded,
    /// Front left damper oil-empty.
    FlDegraded,
    /// Front right damper oil-empty.
    FrDegraded,
    /// Rear left damper oil-empty.
    RlDegraded,
    /// Rear right damper oil-empty.
    RrDegraded,
}

impl Condition {
    /// Per-corner damper state `[FL, FR, RL, RR]` ([`vdamp_core::sim::DAMPER_PRESETS`]).
    pub fn damper_state(self) -> [f64; 4] {
        vdamp_core::sim::damper_preset(&self.name()).unwrap_or([1.0; 4])
    }

    /// The name as written on the command line (clap's value name).
    pub fn name(self) -> String {
        self.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default()
    }
}

/// Bump cross-section.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BumpKind {
    /// Circular segment (the standard bump).
    Circular,
    /// Linear ramps and a flat top.
    Trapezoid,
    /// Half a cosine wave.
    Cosine,
}

/// Arguments of `vdamp simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Vehicle parameter file (JSON, as printed by `--print-vehicle`); default: the example VW Passat B8.
    #[arg(long, value_name = "FILE.json")]
    pub vehicle: Option<PathBuf>,
    /// Print the vehicle's parameters as JSON and exit (a starting point for `--vehicle`).
    #[arg(long)]
    pub print_vehicle: bool,
    /// Damper condition.
    #[arg(long, value_enum, default_value = "intact", conflicts_with = "damper")]
    pub condition: Condition,
    /// Per-corner damper state FL,FR,RL,RR: 1 intact, 0 oil-empty, between for partial oil loss.
    #[arg(long, value_name = "FL,FR,RL,RR", value_delimiter = ',', allow_negative_numbers = true)]
    pub damper: Option<Vec<f64>>,
    /// Driving speed, km/h.
    #[arg(long, allow_negative_numbers = true, default_value_t = 8.7)]
    pub speed_kmh: f64,
    /// Bump cross-section.
    #[arg(long, value_enum, default_value = "circular", conflicts_with = "bump_table")]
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
    /// Bump profile as a CSV table of `x_m,height_m` rows (overrides --bump).
    #[arg(long, value_name = "FILE.csv")]
    pub bump_table: Option<PathBuf>,
    /// Angle between the vehicle's axis and the bump's crest, degrees (90 = square on; below 90 the left
    /// wheels reach the bump first).
    #[arg(long, allow_negative_numbers = true, default_value_t = 90.0)]
    pub angle_deg: f64,
    /// Time before the front axle reaches the bump, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.5)]
    pub approach_s: f64,
    /// Log length, s (default: at least 8 s and 3 s after the rear axle left the bump).
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Integration step, ms (must divide 10 ms).
    #[arg(long, allow_negative_numbers = true, default_value_t = vdamp_core::sim::DEFAULT_STEP_S * 1e3)]
    pub step_ms: f64,
    /// Add the sensor effects of a real box (misalignment, bias, noise, vibration, 16 bits), drawn from --seed.
    #[arg(long)]
    pub noise: bool,
    /// Seed of the sensor effects.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write N random crossings drawn across the operating envelope (set --seed) into the directory --out,
    /// as log-0000.csv, ... with their truth in labels.csv. Case i depends only on the seed and i.
    #[arg(
        long,
        value_name = "N",
        conflicts_with_all = [
            "vehicle", "print_vehicle", "condition", "damper", "speed_kmh", "bump", "bump_height_mm",
            "bump_length_mm", "bump_ramp_mm", "bump_table", "angle_deg", "approach_s", "duration_s", "step_ms",
            "noise",
        ]
    )]
    pub random: Option<u64>,
    /// Damper states of a --random set: `service` (single oil-empty absorbers, partial oil loss at 30-60 %,
    /// worn axles and intact cars) or `axle_pairs` (the paper's case: intact, or an axle's two absorbers
    /// oil-empty). The same seed draws the same cars, crossings and boxes in both.
    #[arg(long, value_enum, default_value_t = RandomMix::Service, requires = "random")]
    pub mix: RandomMix,
    /// Output file (`-` for stdout); with --random the output directory.
    #[arg(long, value_name = "FILE.csv", required_unless_present = "print_vehicle")]
    pub out: Option<PathBuf>,
}

/// The damper mixes of `--random` ([`vdamp_core::validation::Mix`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RandomMix {
    /// Two intact cars in eight, two with one oil-empty absorber, one each with the front and the rear pair
    /// oil-empty, one with an axle at 30-60 % damping, one with all four worn.
    Service,
    /// The paper's case: intact, front, rear or both axles' absorbers oil-empty, a quarter each.
    #[value(name = "axle_pairs")]
    AxlePairs,
}

impl From<RandomMix> for vdamp_core::validation::Mix {
    fn from(m: RandomMix) -> Self {
        match m {
            RandomMix::Service => Self::Service,
            RandomMix::AxlePairs => Self::AxlePairs,
        }
    }
}

/// Loads a vehicle file (or the example vehicle).
pub fn load_vehicle(path: Option<&Path>) -> CliResult<Vehicle> {
    let Some(path) = path else { return Ok(vdamp_core::estimate::passat_b8()) };
    let bytes = read_file(path)?;
    let vehicle: Vehicle = serde_json::from_slice(&bytes).map_err(|e| {
        CliError::input(format!("{}:{}:{}: invalid vehicle file: {e}", path.display(), e.line(), e.column()))
    })?;
    vehicle.validate().map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    Ok(vehicle)
}

fn load_table(path: &Path) -> CliResult<Vec<[f64; 2]>> {
    let bytes = read_file(path)?;
    let text =
        std::str::from_utf8(&bytes).map_err(|e| CliError::input(format!("{}: not UTF-8: {e}", path.display())))?;
    let mut points = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || (i == 0 && line.chars().any(char::is_alphabetic)) {
            continue;
        }
        let mut cells = line.split(',');
        let mut cell = |col: usize| -> CliResult<f64> {
            let raw = cells.next().ok_or_else(|| {
                CliError::input(format!("{}: row {}, column {col}: missing value", path.display(), i + 1))
            })?;
            raw.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                CliError::input(format!("{}: row {}, column {col}: not a number: {raw:?}", path.display(), i + 1))
            })
        };
        points.push([cell(1)?, cell(2)?]);
    }
    Ok(points)
}

/// Builds the scenario from the arguments.
pub fn scenario(args: &SimulateArgs) -> CliResult<Scenario> {
    let damper_state = match &args.damper {
        Some(v) => {
            <[f64; 4]>::try_from(v.as_slice()).map_err(|_| CliError::input("--damper needs four values FL,FR,RL,RR"))?
        }
        None => args.condition.damper_state(),
    };
    let shape = match (&args.bump_table, args.bump) {
        (Some(path), _) => BumpShape::Table { points: load_table(path)? },
        (None, BumpKind::Circular) => BumpShape::CircularSegment,
        (None, BumpKind::Trapezoid) => BumpShape::Trapezoid { ramp_m: args.bump_ramp_mm / 1e3 },
        (None, BumpKind::Cosine) => BumpShape::Cosine,
    };
    Ok(Scenario {
        speed_kmh: args.speed_kmh,
        angle_deg: args.angle_deg,
        bump: Bump { shape, height_m: args.bump_height_mm / 1e3, length_m: args.bump_length_mm / 1e3 },
        damper_state,
        approach_s: args.approach_s,
        duration_s: args.duration_s.unwrap_or(0.0),
        step_s: args.step_ms / 1e3,
    })
}

use vdamp_core::sim::simulated_log;

/// Runs `vdamp simulate`.
pub fn run(args: &SimulateArgs, quiet: bool, stdout: &mut dyn std::io::Write) -> CliResult<()> {
    if let Some(n) = args.random {
        let dir = args.out.as_deref().unwrap_or(Path::new("-"));
        return run_random(n, args.seed, args.mix.into(), dir, quiet);
    }
    let vehicle = load_vehicle(args.vehicle.as_deref())?;
    if args.print_vehicle {
        let json = serde_json::to_string_pretty(&vehicle).map_err(|e| CliError::output(e.to_string()))?;
        return writeln!(stdout, "{json}").map_err(|e| CliError::output(format!("stdout: {e}")));
    }
    let scenario = scenario(args)?;
    let sensor = if args.noise { SensorModel::envelope(args.seed) } else { SensorModel::ideal() };
    let sim = Simulation::new(&vehicle, &scenario, &sensor).map_err(|e| CliError::input(e.to_string()))?;
    let samples = sim.run_to_vec().map_err(|e| CliError::input(e.to_string()))?;
    let condition = match &args.damper {
        Some(d) => format!("damper {}", d.iter().map(f64::to_string).collect::<Vec<_>>().join(",")),
        None => args.condition.name(),
    };
    let sensor = if args.noise { format!("envelope seed {}", args.seed) } else { "ideal".into() };
    let log = simulated_log(&vehicle, samples, &sim.truth(), condition, &scenario, sensor);
    let out = args.out.as_deref().unwrap_or(Path::new("-"));
    write_file(out, log.to_csv().as_bytes(), stdout)
}

/// Name of log `index` of a random set: fixed width, so that a smaller set's names are a prefix of a larger's.
pub fn random_log_name(index: u64) -> String {
    format!("log-{index:04}.csv")
}

/// Writes `n` random crossings of set `seed` in damper mix `mix` and their `labels.csv` into `dir`.
fn run_random(n: u64, seed: u64, mix: vdamp_core::validation::Mix, dir: &Path, quiet: bool) -> CliResult<()> {
    if dir.as_os_str() == "-" {
        return Err(CliError::input("--random writes a directory: --out DIR, not -"));
    }
    if n == 0 {
        return Err(CliError::input("--random: N must be at least 1"));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::output(format!("{}: cannot create directory: {e}", dir.display())))?;
    let mut labels = String::from("file");
    for name in vdamp_core::validation::label_columns() {
        labels.push(',');
        labels.push_str(name);
    }
    labels.push('\n');
    let step = (n / 10).max(1);
    let mut sink = std::io::sink();
    for i in 0..n {
        let case = vdamp_core::validation::random_case_in(mix, seed, i);
        // The generator promises simulable cases; a failure here is its bug, reported with the case to rebuild.
        let fail = |e: vdamp_core::Error| {
            CliError::input(format!("random case {i} of seed {seed} cannot be simulated (generator bug): {e}"))
        };
        let sim = Simulation::new(&case.vehicle, &case.scenario, &case.sensor).map_err(fail)?;
        let samples = sim.run_to_vec().map_err(fail)?;
        let sensor = format!("envelope seed {}", case.sensor.seed);
        let log = simulated_log(&case.vehicle, samples, &sim.truth(), case.name.into(), &case.scenario, sensor);
        let name = random_log_name(i);
        write_file(&dir.join(&name), log.to_csv().as_bytes(), &mut sink)?;
        labels.push_str(&name);
        for (_, value) in case.label_values() {
            labels.push(',');
            labels.push_str(&value);
        }
        labels.push('\n');
        if !quiet && ((i + 1) % step == 0 || i + 1 == n) {
            eprintln!("simulate: {}/{n} crossings", i + 1);
        }
    }
    write_file(&dir.join("labels.csv"), labels.as_bytes(), &mut sink)
}

#[cfg(test)]
mod tests {
    use super::Condition;
    use clap::ValueEnum;

    #[test]
    fn every_condition_on_the_command_line_is_a_core_preset() {
        for c in Condition::value_variants() {
            assert!(vdamp_core::sim::damper_preset(&c.name()).is_some(), "{}", c.name());
        }
        assert_eq!(Condition::FlDegraded.damper_state(), [0.0, 1.0, 1.0, 1.0]);
    }
}

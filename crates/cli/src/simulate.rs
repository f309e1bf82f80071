//! `vdamp simulate`: one bump crossing of the five-mass model, written as a vdamp-log-1 file.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use vdamp_core::{Bump, BumpShape, Log, Scenario, SensorModel, Simulation, Vehicle};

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
    /// Per-corner damper state `[FL, FR, RL, RR]`.
    pub fn damper_state(self) -> [f64; 4] {
        match self {
            Condition::Intact => [1.0; 4],
            Condition::FrontDegraded => [0.0, 0.0, 1.0, 1.0],
            Condition::RearDegraded => [1.0, 1.0, 0.0, 0.0],
            Condition::BothDegraded => [0.0; 4],
            Condition::FlDegraded => [0.0, 1.0, 1.0, 1.0],
            Condition::FrDegraded => [1.0, 0.0, 1.0, 1.0],
            Condition::RlDegraded => [1.0, 1.0, 0.0, 1.0],
            Condition::RrDegraded => [1.0, 1.0, 1.0, 0.0],
        }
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
    /// Output file (`-` for stdout).
    #[arg(long, value_name = "FILE.csv", required_unless_present = "print_vehicle")]
    pub out: Option<PathBuf>,
}

/// Loads a vehicle file (or the example vehicle).
pub fn load_vehicle(path: Option<&Path>) -> CliResult<Vehicle> {
    let Some(path) = path else { return Ok(Vehicle::passat_b8()) };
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

/// Runs `vdamp simulate`.
pub fn run(args: &SimulateArgs, stdout: &mut dyn std::io::Write) -> CliResult<()> {
    let vehicle = load_vehicle(args.vehicle.as_deref())?;
    if args.print_vehicle {
        let json = serde_json::to_string_pretty(&vehicle).map_err(|e| CliError::output(e.to_string()))?;
        return writeln!(stdout, "{json}").map_err(|e| CliError::output(format!("stdout: {e}")));
    }
    let scenario = scenario(args)?;
    let sensor = if args.noise { SensorModel::envelope(args.seed) } else { SensorModel::ideal() };
    let sim = Simulation::new(&vehicle, &scenario, &sensor).map_err(|e| CliError::input(e.to_string()))?;
    let samples = sim.run_to_vec().map_err(|e| CliError::input(e.to_string()))?;
    let name = if vehicle.name.is_empty() { None } else { Some(vehicle.name.clone()) };
    let mut log = Log::from_samples(samples, Some(vehicle.wheelbase_m), name);
    let truth = sim.truth();
    let condition = match &args.damper {
        Some(d) => format!("damper {}", d.iter().map(f64::to_string).collect::<Vec<_>>().join(",")),
        None => args.condition.name(),
    };
    log.meta.extra = vec![
        ("condition".into(), condition),
        ("speed_kmh".into(), format!("{}", args.speed_kmh)),
        ("angle_deg".into(), format!("{}", args.angle_deg)),
        ("sensor".into(), if args.noise { format!("envelope seed {}", args.seed) } else { "ideal".into() }),
        ("truth_front_axle_at_bump_s".into(), format!("{:.4}", truth.front_axle_at_bump_s)),
        ("truth_rear_axle_at_bump_s".into(), format!("{:.4}", truth.rear_axle_at_bump_s)),
    ];
    let out = args.out.as_deref().unwrap_or(Path::new("-"));
    write_file(out, log.to_csv().as_bytes(), stdout)
}

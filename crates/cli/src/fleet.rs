//! `vdamp fleet`: the fleet parameter space of a vehicle registry as a table, CSV or JSON, and its
//! distributions as SVG plots.
//!
//! The work is the core's ([`vdamp_core::fleet`], [`vdamp_core::estimate`]); this module reads the file,
//! presents the result and draws the plots. Without `--registry` it uses the approximate German fleet shipped
//! in `fixtures/fleet/registry.csv`, compiled in.
//!
//! Exit codes ([`FleetError::exit_code`]): 2 for bad input (an unreadable or refused registry, `--top 0`),
//! 3 for failures writing the output or the plots.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde_json::{json, Value};
use vdamp_core::estimate::Level;
use vdamp_core::fleet::{
    Distribution, Estimated, Parameter, ParameterSet, ParameterSpace, Registry, RegistryError, CLASS_COUNT, DEFAULT_TOP,
};
use vdamp_core::AxleConcept;

/// The shipped registry, an approximation of the German fleet (see `fixtures/fleet/README.md`).
pub const SHIPPED_REGISTRY: &str = include_str!("../../../fixtures/fleet/registry.csv");

/// Name under which messages refer to the shipped registry.
const SHIPPED_NAME: &str = "fixtures/fleet/registry.csv (built in)";

/// Output format of `vdamp fleet`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    /// Aligned text table (the paper's Table 1 with the estimated columns).
    #[default]
    Table,
    /// One CSV row per parameter set, every estimated figure in its own column.
    Csv,
    /// The registry summary, the distributions and the top sets as one JSON document.
    Json,
}

/// Arguments of `vdamp fleet`.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct FleetArgs {
    /// Vehicle registry CSV (format: `fixtures/fleet/README.md`); default: the shipped German-fleet approximation.
    #[arg(long, value_name = "FILE")]
    pub registry: Option<PathBuf>,
    /// Number of parameter sets to list, most common first.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_TOP)]
    pub top: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Draw the distributions, the axle concepts and the mass × wheelbase map: on one page into `OUT.svg` or
    /// `OUT.png`, or as three SVG files into a directory (created if needed).
    #[arg(long, value_name = "OUT.svg|OUT.png|DIR")]
    pub plot: Option<PathBuf>,
}

/// Why `vdamp fleet` failed.
#[derive(Debug)]
pub enum FleetError {
    /// The registry file cannot be read.
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The registry was refused by the core.
    Registry {
        /// The file (or the shipped registry's name).
        file: String,
        /// The core's reason, with row and column.
        error: RegistryError,
    },
    /// An argument is out of range.
    Argument(&'static str),
    /// `--plot` names a file, not a directory.
    PlotNotADirectory(PathBuf),
    /// Writing the output failed.
    Output(std::io::Error),
    /// Drawing or writing a plot failed.
    Plot {
        /// The plot file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl FleetError {
    /// Process exit code: 2 for bad input, 3 for output failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            FleetError::Read { .. }
            | FleetError::Registry { .. }
            | FleetError::Argument(_)
            | FleetError::PlotNotADirectory(_) => 2,
            FleetError::Output(_) | FleetError::Plot { .. } => 3,
        }
    }
}

impl fmt::Display for FleetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FleetError::Read { path, source } => write!(f, "{}: cannot read the registry: {source}", path.display()),
            FleetError::Registry { file, error } => match (error.row(), error.column()) {
                (Some(row), Some(column)) => write!(f, "{file}:{row}:{column}: {error}"),
                (Some(row), None) => write!(f, "{file}:{row}: {error}"),
                _ => write!(f, "{file}: {error}"),
            },
            FleetError::Argument(message) => f.write_str(message),
            FleetError::PlotNotADirectory(path) => write!(
                f,
                "--plot {}: takes an *.svg or *.png file (the three plots on one page) or a directory \
                 (distributions.svg, axle_concepts.svg and mass_wheelbase.svg go into it)",
                path.display()
            ),
            FleetError::Output(e) => write!(f, "cannot write the output: {e}"),
            FleetError::Plot { path, message } => write!(f, "{}: cannot draw the plot: {message}", path.display()),
        }
    }
}

impl std::error::Error for FleetError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FleetError::Read { source, .. } | FleetError::Output(source) => Some(source),
            FleetError::Registry { error, .. } => Some(error),
            FleetError::Argument(_) | FleetError::PlotNotADirectory(_) | FleetError::Plot { .. } => None,
        }
    }
}

impl From<std::io::Error> for FleetError {
    fn from(e: std::io::Error) -> Self {
        FleetError::Output(e)
    }
}

/// Reads and parses a registry file, or the shipped one for `None`; returns the name messages use for it.
///
/// # Errors
/// [`FleetError::Read`] or [`FleetError::Registry`] (with `file:row:column`).
pub fn load_registry(path: Option<&std::path::Path>) -> Result<(String, Registry), FleetError> {
    let (file, text) = match path {
        Some(path) => {
            let text = vdamp_core::log::read_text_file(path)
                .map_err(|source| FleetError::Read { path: path.to_path_buf(), source })?;
            (path.display().to_string(), text)
        }
        None => (SHIPPED_NAME.to_string(), SHIPPED_REGISTRY.to_string()),
    };
    let registry = Registry::parse(&text).map_err(|error| FleetError::Registry { file: file.clone(), error })?;
    Ok((file, registry))
}

/// Runs `vdamp fleet`: reads and parses the registry, builds the parameter space, writes the top sets in the
/// chosen format to `stdout` and, with `--plot`, the SVG plots.
///
/// # Errors
/// [`FleetError`]; its message names `file:row:column` for a refused registry.
pub fn run(args: &FleetArgs, stdout: &mut dyn Write) -> Result<(), FleetError> {
    if args.top == 0 {
        return Err(FleetError::Argument("--top must be at least 1"));
    }
    if let Some(dir) = &args.plot {
        check_plot_dir(dir)?;
    }
    let (file, registry) = load_registry(args.registry.as_deref())?;
    let space = ParameterSpace::new(&registry);
    let top = space.top(args.top);
    let estimated: Vec<Estimated> = top.iter().map(ParameterSet::estimated).collect();
    match args.format {
        Format::Table => write_table(stdout, &file, &registry, &space, top, &estimated)?,
        Format::Csv => write_csv(stdout, top, &estimated)?,
        Format::Json => {
            serde_json::to_writer_pretty(&mut *stdout, &json_report(&file, &registry, &space, top, &estimated))
                .map_err(std::io::Error::from)?;
            writeln!(stdout)?;
        }
    }
    if let Some(dir) = &args.plot {
        plot_all(dir, &space)?;
    }
    Ok(())
}

/// `--plot` names an `*.svg` or `*.png` file, or a directory: another image's extension, or an existing file
/// of another kind, is refused rather than made into a directory of that name.
fn check_plot_dir(target: &Path) -> Result<(), FleetError> {
    if plot_file_kind(target).is_some() {
        return Ok(());
    }
    let image = target
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["jpg", "jpeg", "pdf", "gif", "webp"].contains(&e.to_ascii_lowercase().as_str()));
    if image || target.is_file() {
        return Err(FleetError::PlotNotADirectory(target.to_path_buf()));
    }
    Ok(())
}

/// Per cent with one decimal.
fn percent(share: f64) -> String {
    format!("{:.1}", 100.0 * share)
}

/// `min/avg/max` in units of 1000 (N/mm or kN·s/m), one decimal for springs, two for dampers.
fn band(values: [f64; 3], decimals: usize) -> String {
    format!("{:.d$}/{:.d$}/{:.d$}", values[0] / 1000.0, values[1] / 1000.0, values[2] / 1000.0, d = decimals)
}

fn write_table(
    out: &mut dyn Write,
    file: &str,
    registry: &Registry,
    space: &ParameterSpace,
    top: &[ParameterSet],
    estimated: &[Estimated],
) -> std::io::Result<()> {
    writeln!(out, "registry: {file}")?;
    writeln!(
        out,
        "{} models, {} vehicles; left out (< 10 vehicles): {} models, {} vehicles",
        registry.models.len(),
        space.total_vehicles,
        registry.small_models_left_out,
        registry.small_model_vehicles_left_out
    )?;
    for m in &registry.missing {
        writeln!(out, "missing {}: {} models, {} vehicles", m.column, m.models, m.vehicles)?;
    }
    writeln!(
        out,
        "{} class combinations; {} vehicles ({} %) have all six class parameters",
        space.sets.len(),
        space.classified_vehicles,
        percent(space.classified_vehicles as f64 / space.total_vehicles.max(1) as f64)
    )?;
    if let Some(last) = top.last() {
        writeln!(out, "top {} sets: {} % of the fleet", top.len(), percent(last.cumulative_share))?;
    }
    writeln!(
        out,
        "class centres; COG height and inertias of the whole vehicle at the average level; spring rate (N/mm) and \
         damping (kN·s/m) per corner, min/avg/max level"
    )?;
    writeln!(
        out,
        "{:>4} {:>7} {:>6} {:>6} {:>6} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>16} {:>16} {:>14} {:>14} {:>10} {:>6} {:>6}",
        "rank",
        "mass",
        "l",
        "tire",
        "track",
        "rim",
        "front",
        "h_cog",
        "Ixx",
        "Iyy",
        "Izz",
        "spring front",
        "spring rear",
        "damper front",
        "damper rear",
        "vehicles",
        "share",
        "cum."
    )?;
    writeln!(
        out,
        "{:>4} {:>7} {:>6} {:>6} {:>6} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>16} {:>16} {:>14} {:>14} {:>10} {:>6} {:>6}",
        "", "kg", "m", "mm", "m", "in", "share", "m", "kg·m²", "kg·m²", "kg·m²", "N/mm", "N/mm", "kN·s/m", "kN·s/m", "", "%", "%"
    )?;
    for (rank, (set, est)) in top.iter().zip(estimated).enumerate() {
        writeln!(
            out,
            "{:>4} {:>7.0} {:>6.3} {:>6.0} {:>6.3} {:>5.1} {:>6.3} {:>6.3} {:>6.0} {:>6.0} {:>6.0} {:>16} {:>16} {:>14} {:>14} {:>10} {:>6} {:>6}",
            rank + 1,
            set.value(Parameter::Mass),
            set.value(Parameter::Wheelbase),
            set.value(Parameter::MinTireWidth) * 1000.0,
            set.value(Parameter::FrontTrack),
            set.value(Parameter::WheelDiameter),
            set.value(Parameter::FrontAxleLoadShare),
            est.cog_height_m,
            est.roll_inertia_kgm2,
            est.pitch_inertia_kgm2,
            est.yaw_inertia_kgm2,
            band(est.spring_front_n_per_m, 1),
            band(est.spring_rear_n_per_m, 1),
            band(est.damping_front_ns_per_m, 2),
            band(est.damping_rear_ns_per_m, 2),
            set.vehicle_count,
            percent(set.share),
            percent(set.cumulative_share)
        )?;
    }
    Ok(())
}

const LEVEL_NAMES: [&str; 3] = ["min", "avg", "max"];

fn write_csv(out: &mut dyn Write, top: &[ParameterSet], estimated: &[Estimated]) -> std::io::Result<()> {
    let mut header: Vec<String> = vec!["rank".into()];
    header.extend(Parameter::ALL.iter().map(|p| p.name().to_string()));
    header.extend(
        [
            "track_rear_m",
            "tire_aspect_ratio",
            "front_axle",
            "rear_axle",
            "cog_height_m",
            "ixx_kgm2",
            "iyy_kgm2",
            "izz_kgm2",
        ]
        .map(String::from),
    );
    for figure in ["spring_front_n_per_m", "spring_rear_n_per_m", "damping_front_ns_per_m", "damping_rear_ns_per_m"] {
        header.extend(LEVEL_NAMES.iter().map(|level| format!("{figure}_{level}")));
    }
    header.extend(["vehicle_count", "model_count", "share", "cumulative_share"].map(String::from));
    writeln!(out, "{}", header.join(","))?;
    for (rank, (set, est)) in top.iter().zip(estimated).enumerate() {
        let mut row: Vec<String> = vec![(rank + 1).to_string()];
        row.extend(set.values.iter().map(|v| format!("{v:.6}")));
        row.push(format!("{:.4}", set.track_rear_m));
        row.push(format!("{:.4}", set.tire_aspect_ratio));
        row.push(set.front_axle.name().to_string());
        row.push(set.rear_axle.name().to_string());
        row.push(format!("{:.4}", est.cog_height_m));
        for v in [est.roll_inertia_kgm2, est.pitch_inertia_kgm2, est.yaw_inertia_kgm2] {
            row.push(format!("{v:.1}"));
        }
        for band in
            [est.spring_front_n_per_m, est.spring_rear_n_per_m, est.damping_front_ns_per_m, est.damping_rear_ns_per_m]
        {
            row.extend(band.iter().map(|v| format!("{v:.1}")));
        }
        row.push(set.vehicle_count.to_string());
        row.push(set.model_count.to_string());
        row.push(format!("{:.6}", set.share));
        row.push(format!("{:.6}", set.cumulative_share));
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

fn concept_json(vehicles: &[u64], unknown: u64) -> Value {
    let mut map = serde_json::Map::new();
    for (concept, &count) in AxleConcept::ALL.iter().zip(vehicles) {
        map.insert(concept.name().to_string(), json!(count));
    }
    map.insert("unknown".to_string(), json!(unknown));
    Value::Object(map)
}

fn json_report(
    file: &str,
    registry: &Registry,
    space: &ParameterSpace,
    top: &[ParameterSet],
    estimated: &[Estimated],
) -> Value {
    let distributions: Vec<Value> = space
        .distributions
        .iter()
        .map(|d| {
            json!({
                "parameter": d.parameter.name(),
                "min": d.min,
                "max": d.max,
                "class_width": d.class_width(),
                "vehicles": d.vehicles.to_vec(),
                "vehicles_without_value": d.vehicles_without_value,
            })
        })
        .collect();
    let sets: Vec<Value> = top
        .iter()
        .zip(estimated)
        .enumerate()
        .map(|(rank, (set, est))| {
            let mut values = serde_json::Map::new();
            for p in Parameter::ALL {
                values.insert(p.name().to_string(), json!(set.value(p)));
            }
            let levels = |b: [f64; 3]| json!({"min": b[0], "avg": b[1], "max": b[2]});
            json!({
                "rank": rank + 1,
                "classes": set.classes.to_vec(),
                "values": values,
                "track_rear_m": set.track_rear_m,
                "tire_aspect_ratio": set.tire_aspect_ratio,
                "front_axle": set.front_axle.name(),
                "rear_axle": set.rear_axle.name(),
                "vehicle_count": set.vehicle_count,
                "model_count": set.model_count,
                "share": set.share,
                "cumulative_share": set.cumulative_share,
                "estimated": {
                    "cog_height_m": est.cog_height_m,
                    "ixx_kgm2": est.roll_inertia_kgm2,
                    "iyy_kgm2": est.pitch_inertia_kgm2,
                    "izz_kgm2": est.yaw_inertia_kgm2,
                    "spring_front_n_per_m": levels(est.spring_front_n_per_m),
                    "spring_rear_n_per_m": levels(est.spring_rear_n_per_m),
                    "damping_front_ns_per_m": levels(est.damping_front_ns_per_m),
                    "damping_rear_ns_per_m": levels(est.damping_rear_ns_per_m),
                },
            })
        })
        .collect();
    let missing: Vec<Value> = registry
        .missing
        .iter()
        .map(|m| json!({"column": m.column, "models": m.models, "vehicles": m.vehicles}))
        .collect();
    json!({
        "registry": {
            "file": file,
            "models": registry.models.len(),
            "vehicles": space.total_vehicles,
            "small_models_left_out": registry.small_models_left_out,
            "small_model_vehicles_left_out": registry.small_model_vehicles_left_out,
            "missing": missing,
            "classified_vehicles": space.classified_vehicles,
            "class_combinations": space.sets.len(),
        },
        "levels": {
            "min": level_json(&Level::MINIMUM),
            "avg": level_json(&Level::AVERAGE),
            "max": level_json(&Level::MAXIMUM),
        },
        "distributions": distributions,
        "front_axles": concept_json(&space.front_axles.vehicles, space.front_axles.unknown),
        "rear_axles": concept_json(&space.rear_axles.vehicles, space.rear_axles.unknown),
        "mass_wheelbase": space.mass_wheelbase.iter().map(|row| row.to_vec()).collect::<Vec<_>>(),
        "sets": sets,
    })
}

fn level_json(level: &Level) -> Value {
    json!({
        "body_frequency_hz": level.body_frequency_hz,
        "damping_ratio": level.damping_ratio,
        "tire_stiffness_factor": level.tire_stiffness_factor,
        "mass_property_scatter": level.mass_property_scatter,
    })
}

/// Draws the fleet's plots: into a directory as `distributions.svg` (mass, wheelbase, minimum tire width,
/// wheel diameter), `axle_concepts.svg` and `mass_wheelbase.svg`, or, for a path named `*.svg` or `*.png`, all
/// three on one page in that file.
fn plot_all(target: &Path, space: &ParameterSpace) -> Result<(), FleetError> {
    crate::plot::ensure_font().map_err(|message| FleetError::Plot { path: target.to_path_buf(), message })?;
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: Box<dyn std::error::Error>| FleetError::Plot { path: path.clone(), message: e.to_string() }
    };
    if let Some(kind) = plot_file_kind(target) {
        let size = (1500, 1900);
        return match kind {
            PlotFile::Svg => draw_page(&SVGBackend::new(target, size).into_drawing_area(), space),
            PlotFile::Png => draw_page(&BitMapBackend::new(target, size).into_drawing_area(), space),
        }
        .map_err(fail(target));
    }
    let dir = target;
    std::fs::create_dir_all(dir).map_err(|e| FleetError::Plot { path: dir.to_path_buf(), message: e.to_string() })?;
    let svg = |name: &str,
               size: (u32, u32),
               draw: &dyn Fn(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> PlotResult| {
        let path = dir.join(name);
        let root = SVGBackend::new(&path, size).into_drawing_area();
        let drawn: PlotResult = (|| {
            root.fill(&WHITE)?;
            draw(&root)?;
            root.present()?;
            Ok(())
        })();
        drawn.map_err(fail(&path))
    };
    svg("distributions.svg", (1200, 900), &|a| draw_distributions(a, space))?;
    svg("axle_concepts.svg", (1500, 500), &|a| draw_axle_concepts(a, space))?;
    svg("mass_wheelbase.svg", (900, 750), &|a| draw_mass_wheelbase(a, space))?;
    Ok(())
}

/// The three plots on one page.
fn draw_page<DB: DrawingBackend>(root: &DrawingArea<DB, plotters::coord::Shift>, space: &ParameterSpace) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (top, rest) = root.split_vertically(900);
    let (middle, bottom) = rest.split_vertically(450);
    draw_distributions(&top, space)?;
    draw_axle_concepts(&middle, space)?;
    draw_mass_wheelbase(&bottom, space)?;
    root.present()?;
    Ok(())
}

/// An image file `--plot` can write, by the path's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PlotFile {
    Svg,
    Png,
}

fn plot_file_kind(path: &Path) -> Option<PlotFile> {
    match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
        "svg" => Some(PlotFile::Svg),
        "png" => Some(PlotFile::Png),
        _ => None,
    }
}

type PlotResult = Result<(), Box<dyn std::error::Error>>;

const MILLION: f64 = 1.0e6;

fn draw_distributions<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    space: &ParameterSpace,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let areas = root.split_evenly((2, 2));
    let shown = [Parameter::Mass, Parameter::Wheelbase, Parameter::MinTireWidth, Parameter::WheelDiameter];
    for (area, parameter) in areas.iter().zip(shown) {
        plot_histogram(area, space.distribution(parameter))?;
    }
    Ok(())
}
fn plot_histogram<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, d: &Distribution) -> PlotResult
where
    DB::ErrorType: 'static,
{
    if d.min > d.max {
        // No model has a value: nothing to draw but the caption.
        area.titled(&format!("{}: no values", d.parameter.label()), ("sans-serif", 20))?;
        return Ok(());
    }
    let width = d.class_width().max(f64::EPSILON);
    let top = d.vehicles.iter().copied().max().unwrap_or(0) as f64 / MILLION;
    let mut chart = ChartBuilder::on(area)
        .caption(d.parameter.label(), ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(d.min..(d.min + CLASS_COUNT as f64 * width), 0.0..(top * 1.1).max(1e-6))?;
    chart.configure_mesh().y_desc("vehicles (millions)").disable_x_mesh().draw()?;
    chart.draw_series(d.vehicles.iter().enumerate().map(|(class, &count)| {
        let (lo, hi) = d.class_bounds(class);
        Rectangle::new([(lo, 0.0), (hi, count as f64 / MILLION)], BLUE.mix(0.6).filled())
    }))?;
    Ok(())
}

fn draw_axle_concepts<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    space: &ParameterSpace,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let areas = root.split_evenly((1, 2));
    for (area, (title, d)) in areas.iter().zip([("front axle", &space.front_axles), ("rear axle", &space.rear_axles)]) {
        let mut counts: Vec<(String, u64)> =
            AxleConcept::ALL.iter().zip(d.vehicles).map(|(c, v)| (c.name().to_string(), v)).collect();
        counts.push(("unknown".to_string(), d.unknown));
        let top = counts.iter().map(|c| c.1).max().unwrap_or(0) as f64 / MILLION;
        let labels: Vec<String> = counts.iter().map(|c| c.0.clone()).collect();
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{title} concepts"), ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d((0..counts.len()).into_segmented(), 0.0..(top * 1.1).max(1e-6))?;
        chart
            .configure_mesh()
            .y_desc("vehicles (millions)")
            .disable_x_mesh()
            .x_label_formatter(&|x| match x {
                SegmentValue::CenterOf(i) => labels.get(*i).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .draw()?;
        chart.draw_series(
            Histogram::vertical(&chart)
                .style(GREEN.mix(0.7).filled())
                .margin(8)
                .data(counts.iter().enumerate().map(|(i, c)| (i, c.1 as f64 / MILLION))),
        )?;
    }
    Ok(())
}

fn draw_mass_wheelbase<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    space: &ParameterSpace,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let mass = space.distribution(Parameter::Mass);
    let wheelbase = space.distribution(Parameter::Wheelbase);
    if mass.min > mass.max || wheelbase.min > wheelbase.max {
        root.titled("mass × wheelbase: no models with both values", ("sans-serif", 20))?;
        return Ok(());
    }
    // The map on the left, its colour scale on the right.
    let (map, scale) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(150));
    let mass_end = mass.min + CLASS_COUNT as f64 * mass.class_width().max(f64::EPSILON);
    let wheelbase_end = wheelbase.min + CLASS_COUNT as f64 * wheelbase.class_width().max(f64::EPSILON);
    let mut chart = ChartBuilder::on(&map)
        .caption("vehicles per mass × wheelbase class", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(mass.min..mass_end, wheelbase.min..wheelbase_end)?;
    chart.configure_mesh().x_desc(Parameter::Mass.label()).y_desc(Parameter::Wheelbase.label()).draw()?;
    let most = space.mass_wheelbase.iter().flatten().copied().max().unwrap_or(0).max(1) as f64;
    let cells = space.mass_wheelbase.iter().enumerate().flat_map(|(m, row)| {
        row.iter().enumerate().filter(|(_, &count)| count > 0).map(move |(w, &count)| (m, w, count))
    });
    chart.draw_series(cells.map(|(m, w, count)| {
        let (m_lo, m_hi) = mass.class_bounds(m);
        let (w_lo, w_hi) = wheelbase.class_bounds(w);
        Rectangle::new([(m_lo, w_lo), (m_hi, w_hi)], map_colour(count as f64 / most).filled())
    }))?;
    // The colour scale: vehicles per class, on the map's square-root scale.
    let mut legend = ChartBuilder::on(&scale)
        .caption("vehicles", ("sans-serif", 16))
        .margin_top(45)
        .margin_bottom(55)
        .margin_left(10)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, 0.0..most)?;
    legend
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_label_style(("sans-serif", 15))
        .y_label_formatter(&|v| {
            if *v >= MILLION {
                format!("{:.1} M", v / MILLION)
            } else {
                format!("{:.0} k", v / 1e3)
            }
        })
        .draw()?;
    let steps = 100;
    legend.draw_series((0..steps).map(|k| {
        let (lo, hi) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        // Bands equal in count, coloured as a class of that count on the map.
        Rectangle::new([(0.0, lo * most), (1.0, hi * most)], map_colour(hi).filled())
    }))?;
    Ok(())
}

/// The map's colour of a class with `share` of the largest class's vehicles: white to dark blue on a
/// square-root scale, so that the few large classes do not hide the rest.
fn map_colour(share: f64) -> RGBColor {
    let t = share.clamp(0.0, 1.0).sqrt();
    let channel = |full: f64| (255.0 - t * (255.0 - full)).round().clamp(0.0, 255.0) as u8;
    RGBColor(channel(20.0), channel(50.0), channel(140.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> FleetArgs {
        FleetArgs { registry: None, top: DEFAULT_TOP, format: Format::Table, plot: None }
    }

    fn output(args: &FleetArgs) -> String {
        let mut out = Vec::new();
        run(args, &mut out).expect("fleet runs");
        String::from_utf8(out).expect("UTF-8")
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vdamp-fleet-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        fleet: FleetArgs,
    }

    #[test]
    fn arguments_parse_with_their_defaults() {
        use clap::Parser;
        let defaults = Cli::try_parse_from(["vdamp"]).unwrap().fleet;
        assert_eq!(defaults, args());
        let given =
            Cli::try_parse_from(["vdamp", "--registry", "r.csv", "--top", "7", "--format", "json", "--plot", "out"])
                .unwrap()
                .fleet;
        assert_eq!(given.registry, Some(PathBuf::from("r.csv")));
        assert_eq!((given.top, given.format), (7, Format::Json));
        assert_eq!(given.plot, Some(PathBuf::from("out")));
        assert!(Cli::try_parse_from(["vdamp", "--format", "xml"]).is_err());
        assert!(Cli::try_parse_from(["vdamp", "--top", "-3"]).is_err());
    }

    #[test]
    fn table_of_the_shipped_registry_lists_the_top_sets() {
        let text = output(&args());
        println!("{text}");
        assert!(text.contains("210 models"), "{text}");
        assert!(text.contains("left out (< 10 vehicles): 1 models, 8 vehicles"));
        assert!(text.contains("missing front_axle_load_share"));
        let ranks: Vec<usize> = text
            .lines()
            .filter(|l| l.split_whitespace().count() == 18)
            .filter_map(|l| l.split_whitespace().next()?.parse().ok())
            .collect();
        assert_eq!(ranks, (1..=DEFAULT_TOP).collect::<Vec<_>>());
    }

    #[test]
    fn csv_and_json_have_one_entry_per_set() {
        let csv = output(&FleetArgs { top: 7, format: Format::Csv, ..args() });
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 8);
        let columns = lines[0].split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == columns));
        assert!(lines[0].contains("damping_rear_ns_per_m_max"));
        let json: Value = serde_json::from_str(&output(&FleetArgs { top: 5, format: Format::Json, ..args() })).unwrap();
        assert_eq!(json["sets"].as_array().unwrap().len(), 5);
        assert_eq!(json["distributions"].as_array().unwrap().len(), 6);
        let first = &json["sets"][0];
        assert!(first["estimated"]["spring_front_n_per_m"]["min"].as_f64().unwrap() > 0.0);
        assert!(first["cumulative_share"].as_f64().unwrap() <= json["sets"][4]["cumulative_share"].as_f64().unwrap());
    }

    #[test]
    fn bad_registry_is_refused_with_file_row_and_column() {
        let dir = temp_dir("bad");
        let path = dir.join("bad.csv");
        let mut lines: Vec<&str> = SHIPPED_REGISTRY.lines().take(3).collect();
        let broken = lines[2].replacen(" R1", " Q1", 1);
        lines[2] = &broken;
        std::fs::write(&path, lines.join("\n")).unwrap();
        let err = run(&FleetArgs { registry: Some(path.clone()), ..args() }, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let message = err.to_string();
        assert!(message.starts_with(&format!("{}:3:11: ", path.display())), "{message}");
        assert!(message.contains("tire_sizes"), "{message}");

        let missing =
            run(&FleetArgs { registry: Some(dir.join("absent.csv")), ..args() }, &mut Vec::new()).unwrap_err();
        assert_eq!(missing.exit_code(), 2);
        let zero = run(&FleetArgs { top: 0, ..args() }, &mut Vec::new()).unwrap_err();
        assert_eq!(zero.exit_code(), 2);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_registry_without_masses_still_reports_and_plots() {
        let dir = temp_dir("empty");
        let path = dir.join("no_mass.csv");
        let text = "manufacturer,model_series,vehicle_count,mass_kg,wheelbase_mm,track_front_mm,track_rear_mm,\
length_mm,width_mm,height_mm,tire_sizes,front_axle,rear_axle,front_axle_load_share,source\n\
X,Y,100,,,,,,,,,,,,estimate\n";
        std::fs::write(&path, text).unwrap();
        let plots = dir.join("plots");
        let text = output(&FleetArgs { registry: Some(path), plot: Some(plots.clone()), ..args() });
        assert!(text.contains("missing mass_kg: 1 models, 100 vehicles"), "{text}");
        assert!(text.contains("0 class combinations"), "{text}");
        assert!(plots.join("mass_wheelbase.svg").exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn plots_are_svg_files() {
        let dir = temp_dir("plot");
        output(&FleetArgs { top: 3, plot: Some(dir.clone()), ..args() });
        for name in ["distributions.svg", "axle_concepts.svg", "mass_wheelbase.svg"] {
            let svg = std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(svg.contains("<svg") && svg.contains("<rect"), "{name}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

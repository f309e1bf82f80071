//! `vdamp sensitivity`: the paper's elementary effect analysis of the example car (or a vehicle file) as a
//! table, CSV or JSON, and a bar chart of the effects.
//!
//! The work is the core's ([`vdamp_core::sensitivity`]); this module sets up the study per damper
//! condition, sorts and presents the rows and draws the plot.
//!
//! Formats: `table` (the effects, rows sorted by their largest |effect|, one block per condition); `csv`
//! (long form, one row per condition × parameter × metric with the base, −h and +h values and the effect,
//! rows in the table's order); `json` (schema `vdamp-sensitivity-1`: `speed_kmh`, `relative_step`,
//! `vehicle`, `conditions`, each with `condition`, `base` and `parameters` in table order, every parameter
//! with `name`, `unit`, `note`, `base_value`, `low`, `high`, `effect` (objects by metric, `null` when the
//! crossing failed) and `error`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::{json, Map, Value};
use vdamp_core::criterion::Limits;
use vdamp_core::sensitivity::{elementary_effects, Effect, SensitivityConfig, Values, METRICS, METRIC_COUNT};
use vdamp_core::{Scenario, Vehicle};

use crate::check::{parse_limits, DEFAULT_LIMITS};
use crate::error::{CliError, CliResult};
use crate::simulate::{load_vehicle, Condition};

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Effects per parameter, sorted by the largest |effect|.
    Table,
    /// One row per condition, parameter and metric, with the raw values.
    Csv,
    /// Everything as one JSON document (schema `vdamp-sensitivity-1`).
    Json,
}

/// Arguments of `vdamp sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// Damper conditions to study, comma-separated (e.g. `intact,front_degraded,rear_degraded`).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "intact")]
    pub condition: Vec<Condition>,
    /// Crossing speed of the base crossing, km/h (the paper's test drive: 8.73).
    #[arg(long, allow_negative_numbers = true, default_value_t = 8.73)]
    pub speed_kmh: f64,
    /// Variation of each parameter, per cent (the paper: 10).
    #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
    pub step_percent: f64,
    /// Vehicle parameter file (JSON, as `vdamp simulate --print-vehicle` prints); default: the example Passat.
    #[arg(long, value_name = "FILE.json")]
    pub vehicle: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Draw the effects as horizontal bars per metric (SVG or PNG by the file's extension).
    #[arg(long, value_name = "OUT.svg|OUT.png")]
    pub plot: Option<PathBuf>,
}

/// One condition's study, rows sorted by their largest |effect| (failures first).
struct Study {
    condition: Condition,
    effects: Vec<Effect>,
}

/// Short column headers of the table, in the order of [`METRICS`].
const HEADERS: [&str; METRIC_COUNT] = ["ESD f.exc", "ESD f.osc", "ESD r.exc", "ESD r.osc", "K front", "K rear"];

/// Runs `vdamp sensitivity`.
pub fn run(args: &SensitivityArgs, quiet: bool, stdout: &mut dyn Write) -> CliResult<()> {
    if !(args.step_percent > 0.0 && args.step_percent <= 50.0) {
        return Err(CliError::input(format!("--step-percent {}: must be in (0, 50]", args.step_percent)));
    }
    if let Some(out) = &args.plot {
        plot_kind(out)?;
    }
    let vehicle = load_vehicle(args.vehicle.as_deref())?;
    let limits = parse_limits(DEFAULT_LIMITS, "fixtures/limits/default.json")?;
    let cfg = SensitivityConfig {
        relative_step: args.step_percent / 100.0,
        ..SensitivityConfig::paper(Limits { front: limits.front, rear: limits.rear })
    };
    let mut conditions = args.condition.clone();
    conditions.dedup();
    let mut studies = Vec::new();
    for condition in conditions {
        let scenario =
            Scenario { speed_kmh: args.speed_kmh, damper_state: condition.damper_state(), ..Scenario::default() };
        let started = Instant::now();
        let mut effects = elementary_effects(&vehicle, &scenario, &cfg).map_err(|e| {
            CliError::input(format!(
                "the base crossing ({}, {} km/h) cannot be judged: {e}",
                condition.name(),
                args.speed_kmh
            ))
        })?;
        effects.sort_by(|a, b| b.largest().total_cmp(&a.largest()));
        if !quiet {
            let failed = effects.iter().filter(|e| e.elasticity().is_none()).count();
            eprintln!(
                "{}: {} parameters, {} crossings in {:.2} s; {failed} with a failed crossing",
                condition.name(),
                effects.len(),
                2 * effects.len() + 1,
                started.elapsed().as_secs_f64()
            );
        }
        studies.push(Study { condition, effects });
    }
    let write_err = |e: std::io::Error| CliError::output(format!("stdout: {e}"));
    match args.format {
        Format::Table => write_table(stdout, &studies, cfg.relative_step).map_err(write_err)?,
        Format::Csv => write_csv(stdout, &studies).map_err(write_err)?,
        Format::Json => {
            let doc = json_report(&studies, &vehicle, args.speed_kmh, cfg.relative_step);
            let text = serde_json::to_string_pretty(&doc).map_err(|e| CliError::output(e.to_string()))?;
            writeln!(stdout, "{text}").map_err(write_err)?;
        }
    }
    if let Some(out) = &args.plot {
        plot(out, &studies)?;
    }
    Ok(())
}

fn write_table(out: &mut dyn Write, studies: &[Study], h: f64) -> std::io::Result<()> {
    writeln!(
        out,
        "elastic elementary effects (value(p·{:.2}) − value(p·{:.2})) / ({:.2}·value(p)); rows by largest |effect|",
        1.0 + h,
        1.0 - h,
        2.0 * h
    )?;
    for study in studies {
        writeln!(out)?;
        writeln!(out, "condition: {}", study.condition.name())?;
        if let Some(first) = study.effects.first() {
            let base = first.base.map(|v| format!("{v:.4e}"));
            writeln!(
                out,
                "base: ESD max front exc {} osc {}, rear exc {} osc {}; K front {:.1}, rear {:.1}",
                base[0], base[1], base[2], base[3], first.base[4], first.base[5]
            )?;
        }
        write!(out, "{:<38} {:>6} {:>12}", "parameter", "unit", "base value")?;
        for head in HEADERS {
            write!(out, " {head:>9}")?;
        }
        writeln!(out)?;
        for e in &study.effects {
            write!(out, "{:<38} {:>6} {:>12.5}", e.parameter.name, e.parameter.unit, e.base_value)?;
            match (e.elasticity(), e.error()) {
                (Some(values), _) => {
                    for v in values {
                        write!(out, " {v:>9.3}")?;
                    }
                    writeln!(out)?;
                }
                (None, message) => writeln!(out, "  {}", message.unwrap_or_default())?,
            }
        }
    }
    Ok(())
}

fn write_csv(out: &mut dyn Write, studies: &[Study]) -> std::io::Result<()> {
    writeln!(out, "condition,parameter,unit,base_value,metric,base,low,high,effect,error")?;
    let cell =
        |r: &Result<Values, _>, i: usize| r.as_ref().map(|v: &Values| format!("{:.6e}", v[i])).unwrap_or_default();
    for study in studies {
        for e in &study.effects {
            let effect = e.elasticity();
            // Error messages may contain commas; quote them (RFC 4180).
            let error = e.error().map(|m| format!("\"{}\"", m.replace('"', "\"\""))).unwrap_or_default();
            for (i, (metric, _)) in METRICS.iter().enumerate() {
                writeln!(
                    out,
                    "{},{},{},{},{metric},{:.6e},{},{},{},{error}",
                    study.condition.name(),
                    e.parameter.name,
                    e.parameter.unit,
                    e.base_value,
                    e.base[i],
                    cell(&e.low, i),
                    cell(&e.high, i),
                    effect.map(|v| format!("{:.6}", v[i])).unwrap_or_default(),
                )?;
            }
        }
    }
    Ok(())
}

fn metrics_json(values: Option<&Values>) -> Value {
    values.map_or(Value::Null, |v| {
        Value::Object(
            METRICS.iter().zip(v).map(|((name, _), x)| ((*name).to_string(), json!(x))).collect::<Map<_, _>>(),
        )
    })
}

fn json_report(studies: &[Study], vehicle: &Vehicle, speed_kmh: f64, h: f64) -> Value {
    let conditions: Vec<Value> = studies
        .iter()
        .map(|s| {
            // Table order in JSON: a consumer sorts as it likes.
            let mut effects: Vec<&Effect> = s.effects.iter().collect();
            let order: Vec<String> = vdamp_core::sensitivity::parameters().into_iter().map(|p| p.name).collect();
            effects.sort_by_key(|e| order.iter().position(|n| *n == e.parameter.name));
            json!({
                "condition": s.condition.name(),
                "base": metrics_json(s.effects.first().map(|e| &e.base)),
                "parameters": effects.iter().map(|e| json!({
                    "name": e.parameter.name,
                    "unit": e.parameter.unit,
                    "note": e.parameter.note,
                    "base_value": e.base_value,
                    "low": metrics_json(e.low.as_ref().ok()),
                    "high": metrics_json(e.high.as_ref().ok()),
                    "effect": metrics_json(e.elasticity().as_ref()),
                    "error": e.error(),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "schema": "vdamp-sensitivity-1",
        "speed_kmh": speed_kmh,
        "relative_step": h,
        "vehicle": vehicle.name,
        "metrics": METRICS.iter().map(|(n, u)| json!({"name": n, "unit": u})).collect::<Vec<_>>(),
        "conditions": conditions,
    })
}

#[derive(Clone, Copy)]
enum PlotKind {
    Svg,
    Png,
}

fn plot_kind(out: &Path) -> CliResult<PlotKind> {
    match out.extension().and_then(|x| x.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Ok(PlotKind::Svg),
        Some("png") => Ok(PlotKind::Png),
        _ => Err(CliError::input(format!("{}: name the plot *.svg or *.png", out.display()))),
    }
}

const COLOURS: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(255, 127, 14)];

/// The groups the plot shows the parameters in, each by the prefix of its parameters' names; the body's and
/// the load's parameters are those of no other group.
const GROUPS: [(&str, &str); 6] = [
    ("crossing", "scenario."),
    ("body and load", ""),
    ("front suspension", "front."),
    ("front tire", "front.tire."),
    ("rear suspension", "rear."),
    ("rear tire", "rear.tire."),
];

/// The group of parameter `name` ([`GROUPS`]): the longest prefix it has.
fn group_of(name: &str) -> usize {
    GROUPS
        .iter()
        .enumerate()
        .filter(|(_, (_, prefix))| !prefix.is_empty() && name.starts_with(prefix))
        .max_by_key(|(_, (_, prefix))| prefix.len())
        .map_or(1, |(i, _)| i)
}

/// A row of the plot: a group's heading, or a parameter (its name, and the label it is shown with).
enum Row<'a> {
    Heading(&'static str),
    Parameter(&'a str, &'a str),
}

/// The plot's rows: per group its heading, then its parameters in `names`' order (largest effect first).
fn rows<'a>(names: &[&'a str]) -> Vec<Row<'a>> {
    let mut rows = Vec::with_capacity(names.len() + GROUPS.len());
    for (g, (heading, prefix)) in GROUPS.iter().enumerate() {
        let members: Vec<&str> = names.iter().copied().filter(|n| group_of(n) == g).collect();
        if members.is_empty() {
            continue;
        }
        rows.push(Row::Heading(heading));
        rows.extend(members.into_iter().map(|n| Row::Parameter(n, n.strip_prefix(prefix).unwrap_or(n))));
    }
    rows
}

fn plot(out: &Path, studies: &[Study]) -> CliResult<()> {
    let fail = |err: String| CliError::output(format!("{}: cannot draw the plot: {err}", out.display()));
    crate::plot::ensure_font().map_err(CliError::output)?;
    let parameters = studies.first().map_or(0, |s| s.effects.len());
    // Three panels tall and two wide; a row 6 px per condition and at least its label's 18 px: an A4 page
    // printed at about 200 dpi.
    let row_px = (6 * studies.len()).max(18);
    let panel = ((parameters + GROUPS.len()) * row_px + 130).max(400) as u32;
    let size = (1800, 3 * panel);
    match plot_kind(out)? {
        PlotKind::Svg => draw(&SVGBackend::new(out, size).into_drawing_area(), studies).map_err(fail),
        PlotKind::Png => draw(&BitMapBackend::new(out, size).into_drawing_area(), studies).map_err(fail),
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, studies: &[Study]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let Some(first) = studies.first() else { return Ok(()) };
    // Rows by group, in each the first condition's order (largest at the top); the other conditions are looked
    // up by name.
    let names: Vec<&str> = first.effects.iter().map(|e| e.parameter.name.as_str()).collect();
    let rows = rows(&names);
    let c = studies.len();
    let slots = rows.len() * c;
    // Slot 0 is at the bottom: the first row takes the top `c` slots.
    let slot_of = |row: usize, k: usize| (rows.len() - 1 - row) * c + k;
    for (metric, area) in root.split_evenly((3, 2)).iter().enumerate() {
        let bars: Vec<(usize, usize, f64)> = studies
            .iter()
            .enumerate()
            .flat_map(|(k, s)| {
                let rows = &rows;
                s.effects.iter().filter_map(move |e| {
                    let row = rows.iter().position(|r| matches!(r, Row::Parameter(n, _) if *n == e.parameter.name))?;
                    Some((row, k, e.elasticity()?[metric]))
                })
            })
            .collect();
        let reach = bars.iter().fold(0.01_f64, |m, b| m.max(b.2.abs())) * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{}: elastic effect (Δvalue/value per Δp/p)", METRICS[metric].0), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(34)
            .y_label_area_size(300)
            .build_cartesian_2d(-reach..reach, (0..slots).into_segmented())
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .y_labels(slots)
            .disable_y_mesh()
            .y_label_formatter(&|y| match y {
                // Name each row once, at the middle slot of its conditions (the axis also asks for the segment
                // past the last one); a group's heading in capitals.
                SegmentValue::CenterOf(j) if j % c == c / 2 => rows
                    .len()
                    .checked_sub(1 + j / c)
                    .and_then(|i| rows.get(i))
                    .map(|r| match r {
                        Row::Heading(h) => format!("{} ▸", h.to_uppercase()),
                        Row::Parameter(_, label) => (*label).to_string(),
                    })
                    .unwrap_or_default(),
                _ => String::new(),
            })
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| fail(&e))?;
        // A light band behind each group's heading separates the groups.
        chart
            .draw_series(rows.iter().enumerate().filter(|(_, r)| matches!(r, Row::Heading(_))).map(|(row, _)| {
                Rectangle::new(
                    [(-reach, SegmentValue::Exact(slot_of(row, 0))), (reach, SegmentValue::Exact(slot_of(row, 0) + c))],
                    RGBColor(225, 225, 225).filled(),
                )
            }))
            .map_err(|e| fail(&e))?;
        chart
            .draw_series(bars.iter().map(|&(row, k, v)| {
                let slot = slot_of(row, k);
                Rectangle::new(
                    [(0.0, SegmentValue::Exact(slot)), (v, SegmentValue::Exact(slot + 1))],
                    COLOURS[k % COLOURS.len()].mix(0.8).filled(),
                )
            }))
            .map_err(|e| fail(&e))?;
        if metric == 0 {
            for (k, s) in studies.iter().enumerate() {
                let colour = COLOURS[k % COLOURS.len()];
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, SegmentValue<usize>)>>())
                    .map_err(|e| fail(&e))?
                    .label(s.condition.name())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], colour.filled()));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 16))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| fail(&e))?;
        }
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plot_groups_every_parameter_once() {
        let names = [
            "scenario.speed_kmh",
            "front.tire.radius_m",
            "rear.spring_rate_n_per_m",
            "mass_kg",
            "front.spring_rate_n_per_m",
            "rear.tire.width_m",
            "wheelbase_m",
        ];
        let labels: Vec<String> = rows(&names)
            .iter()
            .map(|r| match r {
                Row::Heading(h) => format!("[{h}]"),
                Row::Parameter(_, label) => (*label).to_string(),
            })
            .collect();
        assert_eq!(
            labels,
            [
                "[crossing]",
                "speed_kmh",
                "[body and load]",
                "mass_kg",
                "wheelbase_m",
                "[front suspension]",
                "spring_rate_n_per_m",
                "[front tire]",
                "radius_m",
                "[rear suspension]",
                "spring_rate_n_per_m",
                "[rear tire]",
                "width_m",
            ]
        );
    }

    #[test]
    fn json_has_every_parameter_with_values_and_effects() {
        let args = SensitivityArgs {
            condition: vec![Condition::FrontDegraded],
            speed_kmh: 8.73,
            step_percent: 10.0,
            vehicle: None,
            format: Format::Json,
            plot: None,
        };
        let mut out = Vec::new();
        run(&args, true, &mut out).expect("the study runs");
        let doc: Value = serde_json::from_slice(&out).expect("JSON");
        assert_eq!(doc["schema"], "vdamp-sensitivity-1");
        let condition = &doc["conditions"][0];
        assert_eq!(condition["condition"], "front_degraded");
        let params = condition["parameters"].as_array().unwrap();
        let names: Vec<&str> = params.iter().map(|p| p["name"].as_str().unwrap()).collect();
        let table: Vec<String> = vdamp_core::sensitivity::parameters().into_iter().map(|p| p.name).collect();
        assert_eq!(names, table, "table order");
        for p in params {
            // +10 % of 90° is 99°, outside the 80–90° the method is made for: a refusal is its answer there.
            if p["name"] == "scenario.angle_deg" && !p["error"].is_null() {
                continue;
            }
            assert!(p["error"].is_null(), "{p}");
            for (metric, _) in METRICS {
                for part in ["low", "high", "effect"] {
                    assert!(p[part][metric].as_f64().is_some_and(f64::is_finite), "{p}");
                }
            }
        }
        // Oil-empty front dampers: their rate has no effect at all.
        let damping = params.iter().find(|p| p["name"] == "front.damping_ns_per_m").unwrap();
        assert_eq!(damping["effect"]["k_front"].as_f64(), Some(0.0));
    }
}

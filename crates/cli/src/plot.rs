//! Plots of a judged crossing (plotters): the pitch rate with the four ranges shaded, and the four ESDs
//! with their maxima marked; and the font set-up every plot of the CLI shares.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use vdamp_core::criterion::{CornerState, Corners, Evaluation, Range};
use vdamp_core::evaluator::Evaluator;
use vdamp_core::Sample;

use crate::error::{CliError, CliResult};

const COLOURS: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];
const NAMES: [&str; 4] = ["front excitation", "front oscillation", "rear excitation", "rear oscillation"];

/// Where the text font comes from: Debian's fonts-dejavu-core (part of this machine kind's image).
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers the font plotters measures and draws text with (once per process).
///
/// # Errors
/// A message naming the font file when it cannot be read or parsed.
pub fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let bytes = std::fs::read(FONT_PATH).map_err(|e| format!("{FONT_PATH}: cannot read the plot font: {e}"))?;
        // plotters keeps fonts for the life of the process; leaking the one buffer is that lifetime.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{FONT_PATH}: not a usable font"))
    })
    .clone()
}

/// Draws the crossing to `out`: SVG or PNG by its extension.
pub fn crossing(out: &Path, title: &str, samples: &[Sample], e: &Evaluation, ev: &Evaluator) -> CliResult<()> {
    let fail =
        |err: &dyn std::fmt::Display| CliError::output(format!("{}: cannot draw the plot: {err}", out.display()));
    ensure_font().map_err(CliError::output)?;
    let size = (1000, 800);
    match out.extension().and_then(|x| x.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => {
            draw(&SVGBackend::new(out, size).into_drawing_area(), title, samples, e, ev).map_err(|m| fail(&m))
        }
        Some("png") => {
            draw(&BitMapBackend::new(out, size).into_drawing_area(), title, samples, e, ev).map_err(|m| fail(&m))
        }
        _ => Err(CliError::input(format!("{}: name the plot *.svg or *.png", out.display()))),
    }
}

/// Each axle's result and the value that decided it: the combined score against its threshold 0, or the
/// paper's K against its limit; and the corner the side evidence names on a failing axle.
fn decision(e: &Evaluation) -> String {
    let axle = |name: &str, a: &vdamp_core::criterion::AxleResult| {
        let result = if a.pass { "pass" } else { "FAIL" };
        match a.score {
            Some(score) => format!("{name} {result} (score {score:.2} {} 0)", if a.pass { "≤" } else { ">" }),
            None => format!("{name} {result} (K {:.1} {} {:.1})", a.k, if a.pass { "≤" } else { ">" }, a.limit),
        }
    };
    let corners = e.corners().as_array();
    let named = |pair: [usize; 2]| {
        let [left, right] = pair.map(|i| corners[i].state);
        match (left, right) {
            (CornerState::Fail, CornerState::Partner) => Some(Corners::NAMES[pair[0]]),
            (CornerState::Partner, CornerState::Fail) => Some(Corners::NAMES[pair[1]]),
            _ => None,
        }
    };
    let with_corner = |text: String, pair| match named(pair) {
        Some(corner) => format!("{text}, {} worn", corner.to_uppercase()),
        None => text,
    };
    format!("{}, {}", with_corner(axle("front", &e.front), [0, 1]), with_corner(axle("rear", &e.rear), [2, 3]))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    samples: &[Sample],
    e: &Evaluation,
    ev: &Evaluator,
) -> Result<(), String> {
    let fail = |err: &dyn std::fmt::Display| err.to_string();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (top, bottom) = root.split_vertically(420);
    let pitch = ev.last_pitch_rate(samples.len());
    let t0 = samples.first().map_or(0.0, |s| s.t);
    let t1 = samples.last().map_or(1.0, |s| s.t);
    let peak = pitch.iter().fold(0.01_f64, |m, v| m.max(v.abs())) * 1.1;
    let mut chart = ChartBuilder::on(&top)
        .caption(
            format!(
                "{}: {} at {:.1} km/h; {}",
                title.rsplit(['/', '\\']).next().unwrap_or(title),
                e.condition.name(),
                e.speed_mps * 3.6,
                decision(e)
            ),
            ("sans-serif", 17),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, -peak..peak)
        .map_err(|e| fail(&e))?;
    chart.configure_mesh().x_desc("time (s)").y_desc("pitch rate (rad/s)").draw().map_err(|e| fail(&e))?;
    let ranges: [Range; 4] = [
        e.instants.front_excitation,
        e.instants.front_oscillation,
        e.instants.rear_excitation,
        e.instants.rear_oscillation,
    ];
    for ((r, c), name) in ranges.iter().zip(COLOURS).zip(NAMES) {
        chart
            .draw_series(std::iter::once(Rectangle::new([(r.start_s, -peak), (r.end_s, peak)], c.mix(0.15).filled())))
            .map_err(|e| fail(&e))?
            .label(format!("{name} range"))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.mix(0.3).filled()));
    }
    chart
        .draw_series(LineSeries::new(samples.iter().zip(pitch).map(|(s, p)| (s.t, *p)), BLACK.stroke_width(1)))
        .map_err(|e| fail(&e))?
        .label("pitch rate, bias removed")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;

    let df = ev.bin_hz();
    let bins = (6.0 / df) as usize + 1;
    let top_esd = (0..4).flat_map(|i| ev.last_spectrum(i)[..bins].to_vec()).fold(1e-12_f64, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&bottom)
        .caption("energy spectral density |Δt·X(f)|² of the four ranges (maxima up to 5 Hz marked)", ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..6.0, 0.0..top_esd)
        .map_err(|e| fail(&e))?;
    chart.configure_mesh().x_desc("frequency (Hz)").y_desc("ESD ((rad/s)²·s²)").draw().map_err(|e| fail(&e))?;
    let maxima = [
        (e.front.excitation_peak_hz, e.front.excitation_esd_max),
        (e.front.oscillation_peak_hz, e.front.oscillation_esd_max),
        (e.rear.excitation_peak_hz, e.rear.excitation_esd_max),
        (e.rear.oscillation_peak_hz, e.rear.oscillation_esd_max),
    ];
    for i in 0..4 {
        let esd = ev.last_spectrum(i);
        let c = COLOURS[i];
        chart
            .draw_series(LineSeries::new((0..bins).map(|k| (k as f64 * df, esd[k])), c.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(NAMES[i])
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(std::iter::once(Circle::new(maxima[i], 5, c.filled()))).map_err(|e| fail(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

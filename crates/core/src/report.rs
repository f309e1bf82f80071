//! The inspection report a station hands out (`vdamp check --report`, Python's `CheckResult.to_html()`): one
//! self-contained HTML page per log (inline SVG and CSS, no script, nothing fetched) that prints on one A4
//! sheet. It leads with the verdict,
//! shows each axle's deciding value against its threshold on a scale of where the sweep's intact and
//! oil-empty cars fell, then the evidence (the pitch rate with its four ranges, the vertical motion of the
//! body above each axle), the crossing's figures and warnings, and the method with the source of its limits.
//! A refused log's report says why and what to do.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write as _;

use crate::criterion::{AxleResult, CornerResult, CornerState, CriterionConfig, Range};
use crate::evaluator::MethodName;
use crate::judge::Record;
use crate::sample::Sample;
use crate::sweep::limits::GroupPercentiles;

/// What a report is made from beside the log's result.
#[derive(Clone, Debug)]
pub struct Context<'a> {
    /// The method the log was judged with.
    pub method: MethodName,
    /// Where the sweep's intact and oil-empty axles fell in the deciding value, front and rear (from the limits
    /// file, [`crate::sweep::limits::LimitsInput::fleet_percentiles`]); `None` draws the scale without them.
    pub fleet: [Option<GroupPercentiles>; 2],
    /// Where the limits came from, as `vdamp check` names it.
    pub limits_source: &'a str,
    /// How the limits were derived (the limits file's `derivation`).
    pub derivation: &'a str,
    /// The criterion settings (the box's place, for the body's ends).
    pub cfg: CriterionConfig,
}

/// The evidence series of a judged log.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// The log's samples.
    pub samples: &'a [Sample],
    /// The bias-free pitch rate the criterion read, one value per sample.
    pub pitch_rate: &'a [f64],
}

const GREEN: &str = "#1a7f37";
const RED: &str = "#c62828";
const RANGE_COLOURS: [&str; 4] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"];
const RANGE_NAMES: [&str; 4] = ["front excitation", "front oscillation", "rear excitation", "rear oscillation"];

/// The report of one log, a whole HTML document.
#[must_use]
pub fn html(record: &Record, series: Option<&Series<'_>>, ctx: &Context<'_>) -> String {
    let file = record.file.as_deref().unwrap_or("log");
    let mut page = String::new();
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>vdamp report: {}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<header><h1>Shock absorber inspection</h1>\
         <p class=\"file\">{}</p></header>\n",
        escape(file),
        escape(file)
    );
    if let Some(e) = &record.evaluation {
        let (front_fails, rear_fails) = (!e.front.pass, !e.rear.pass);
        let (class, headline, detail) = match (front_fails, rear_fails) {
            (false, false) => ("pass", "PASS", "The dampers of both axles work."),
            (true, false) => ("fail", "FAIL", "The front axle's dampers are worn: have them replaced."),
            (false, true) => ("fail", "FAIL", "The rear axle's dampers are worn: have them replaced."),
            (true, true) => ("fail", "FAIL", "The dampers of both axles are worn: have them replaced."),
        };
        let _ = writeln!(
            page,
            "<section id=\"verdict\" class=\"verdict {class}\"><p class=\"headline\">{headline}</p>\
                 <p class=\"detail\">{detail}</p><p class=\"code\">verdict <code>{}</code></p></section>",
            record.verdict
        );
        page.push_str("<section class=\"axles\">\n");
        let corners = e.corners.as_array();
        for (name, axle, fleet, sides) in [
            ("Front axle", &e.front, ctx.fleet[0], [corners[0], corners[1]]),
            ("Rear axle", &e.rear, ctx.fleet[1], [corners[2], corners[3]]),
        ] {
            axle_card(&mut page, name, axle, fleet, ctx.method);
            estimate_and_corners(&mut page, axle, &sides);
            page.push_str("</div>\n");
        }
        page.push_str("</section>\n");
        let speed = record.speed_kmh.unwrap_or(f64::NAN);
        let _ = write!(
            page,
            "<section class=\"figures\"><h2>The crossing</h2><p>Speed {speed:.1} km/h; front axle on the bump \
                 at {:.2} s, rear axle at {:.2} s; gyro bias {:.4} rad/s, pitch-rate noise of the approach {:.4} \
                 rad/s.</p>",
            e.instants.front_axle_s, e.instants.rear_axle_s, e.gyro_bias_rad_s, e.noise_rad_s
        );
        warnings(&mut page, &record.warnings);
        page.push_str("</section>\n");
        if let Some(s) = series {
            let ranges = [
                e.instants.front_excitation,
                e.instants.front_oscillation,
                e.instants.rear_excitation,
                e.instants.rear_oscillation,
            ];
            let wheelbase = speed / 3.6 * (e.instants.rear_axle_s - e.instants.front_axle_s);
            evidence(&mut page, s, &ranges, (e.instants.front_axle_s, e.instants.rear_axle_s), wheelbase, ctx);
        }
    } else {
        let reason = record.reason.as_deref().unwrap_or("the log could not be judged");
        let _ = writeln!(
            page,
            "<section id=\"verdict\" class=\"verdict refused\"><p class=\"headline\">NO VERDICT</p>\
                 <p class=\"detail\">{}</p><p class=\"next\">What to do: {}</p>\
                 <p class=\"code\">verdict <code>refused</code></p></section>",
            escape(&capitalised(reason)),
            escape(next_step(reason))
        );
        warnings(&mut page, &record.warnings);
    }
    method_section(&mut page, ctx);
    page.push_str("</body>\n</html>\n");
    page
}

const STYLE: &str = "@page{size:A4;margin:10mm}*{box-sizing:border-box}\
body{font-family:'DejaVu Sans',Arial,Helvetica,sans-serif;color:#1b1b1b;max-width:190mm;margin:0 auto;font-size:9pt;\
line-height:1.3}header{display:flex;justify-content:space-between;align-items:baseline;border-bottom:2px solid #1b1b1b}\
h1{font-size:16pt;margin:0 0 2mm}h2{font-size:11pt;margin:3mm 0 1mm}.file{font-family:monospace;margin:0}\
.verdict{margin:3mm 0;padding:2mm 4mm;border-radius:2mm;color:#fff}.verdict p{margin:0}\
.pass{background:#1a7f37}.fail{background:#c62828}.refused{background:#6e6e6e}\
.headline{font-size:26pt;font-weight:bold;letter-spacing:1px}.detail{font-size:12pt}.next{font-size:11pt;margin-top:1mm}\
.code{font-size:8pt;opacity:.85}.axles{display:flex;gap:4mm}.axle{flex:1;border:1px solid #bbb;border-radius:2mm;\
padding:2mm 3mm}.axle h2{margin:0;font-size:13pt}.axle .state{font-size:18pt;font-weight:bold}\
.axle .state.pass{background:none;color:#1a7f37}.axle .state.fail{background:none;color:#c62828}.axle p{margin:1mm 0}\
.small{font-size:8pt;color:#444}svg{display:block;width:100%;height:auto}.warnings{margin:1mm 0;padding-left:5mm}\
.warnings li{color:#8a4b00}.pass-text{color:#1a7f37}.fail-text{color:#c62828}.partner-text{color:#8a4b00}\
figure{margin:2mm 0}figcaption{font-size:8.5pt;color:#333}footer{font-size:7.5pt;color:#444;border-top:1px solid #bbb;\
margin-top:2mm;padding-top:1mm}footer p{margin:.5mm 0}";

/// One axle's card: its state in large type, the deciding value against its threshold, and the scale.
fn axle_card(page: &mut String, name: &str, a: &AxleResult, fleet: Option<GroupPercentiles>, method: MethodName) {
    let (state, class) = if a.pass { ("pass", "pass") } else { ("FAIL", "fail") };
    let _ = write!(page, "<div class=\"axle\"><h2>{name}</h2><p class=\"state {class}\">{state}</p>");
    if let (MethodName::Combined, Some(score)) = (method, a.score) {
        let _ = write!(
            page,
            "<p>Score <b>{score:.2}</b> against the threshold <b>0</b>: above it the dampers are worn.</p>"
        );
        page.push_str(&scale(score, fleet, Scale::Linear, a.pass));
        let _ = write!(
            page,
            "<p class=\"small\">The paper's criterion K = {:.1} (its limit {:.1}), an input of the score.</p>",
            a.k, a.limit
        );
    } else {
        let _ = write!(
                page,
                "<p>The paper's criterion K <b>{:.1}</b> against its limit <b>{:.1}</b>: above it the dampers are worn.</p>",
                a.k, a.limit
            );
        page.push_str(&scale(a.k / a.limit, fleet.map(|f| relative(f, a.limit)), Scale::Log, a.pass));
    }
}

/// One small line under the axle's card: the damping estimate, and its two corners (left, right), each one's
/// state and, on a failing axle, the side evidence that it is the worn one.
fn estimate_and_corners(page: &mut String, a: &AxleResult, sides: &[CornerResult; 2]) {
    page.push_str("<p class=\"small\">");
    if let Some(d) = a.damping_left {
        let _ = write!(
            page,
            "Damping left (estimate): <b>{:.0} %</b> of an intact absorber's, 90 % range {:.0}–{:.0} %. ",
            100.0 * d[1],
            100.0 * d[0],
            100.0 * d[2]
        );
    }
    page.push_str("Corners: ");
    for (i, (side, c)) in ["left", "right"].iter().zip(sides).enumerate() {
        let (text, class) = match c.state {
            CornerState::Pass => ("pass", "pass"),
            CornerState::Fail => ("FAIL", "fail"),
            CornerState::Partner => ("partner", "partner"),
        };
        let evidence = match (c.state, c.worn_probability) {
            (CornerState::Pass, _) | (_, None) => String::new(),
            (_, Some(p)) => format!(" ({:.0} %)", 100.0 * p),
        };
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(page, "{sep}{side} <b class=\"{class}-text\">{text}</b>{evidence}");
    }
    if sides.iter().any(|c| c.state == CornerState::Partner) {
        page.push_str(" (%: the roll's evidence; the partner may be worn too)");
    }
    page.push_str(".</p>");
}

/// The fleet's percentiles of K divided by the limit, so that the threshold sits at 1.
fn relative(f: GroupPercentiles, limit: f64) -> GroupPercentiles {
    GroupPercentiles {
        intact_percentiles: f.intact_percentiles.map(|p| p.map(|v| v / limit)),
        oil_empty_percentiles: f.oil_empty_percentiles.map(|p| p.map(|v| v / limit)),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Scale {
    Linear,
    Log,
}

/// The scale of an axle's value: the sweep's intact cars (green) and oil-empty cars (red), each as its
/// middle 90 % (light) and 50 % (dark) with its median, the threshold, and this car's value. `value` is the
/// score (threshold 0) or K / limit (threshold 1, drawn on a log scale).
fn scale(value: f64, fleet: Option<GroupPercentiles>, kind: Scale, pass: bool) -> String {
    let threshold = if kind == Scale::Log { 1.0 } else { 0.0 };
    let map_in = |v: f64| if kind == Scale::Log { crate::math::ln(v.max(1e-6)) / core::f64::consts::LN_10 } else { v };
    let intact = fleet.and_then(|f| f.intact_percentiles);
    let worn = fleet.and_then(|f| f.oil_empty_percentiles);
    let mut lo = map_in(threshold).min(map_in(value));
    let mut hi = lo.max(map_in(value)).max(map_in(threshold));
    for p in intact.iter().chain(worn.iter()) {
        lo = lo.min(map_in(p[0]));
        hi = hi.max(map_in(p[4]));
    }
    let pad = ((hi - lo) * 0.08).max(if kind == Scale::Log { 0.1 } else { 1.0 });
    let (lo, hi) = (lo - pad, hi + pad);
    let (w, left, right) = (300.0, 8.0, 292.0);
    let x = |v: f64| left + (map_in(v) - lo) / (hi - lo) * (right - left);
    let mut svg = String::new();
    let _ = write!(
        svg,
        "<svg viewBox=\"0 0 {w} 92\" role=\"img\" aria-label=\"scale of the axle's value\" \
         xmlns=\"http://www.w3.org/2000/svg\" font-size=\"9\" font-family=\"DejaVu Sans, Arial, sans-serif\">"
    );
    for (row, (p, colour, label)) in
        [(intact, GREEN, "intact cars of the sweep"), (worn, RED, "oil-empty cars of the sweep")]
            .into_iter()
            .enumerate()
    {
        let y = 8.0 + row as f64 * 24.0;
        let Some(p) = p else { continue };
        let _ = write!(
            svg,
            "<rect x=\"{:.1}\" y=\"{y}\" width=\"{:.1}\" height=\"12\" fill=\"{colour}\" opacity=\"0.25\"/>\
             <rect x=\"{:.1}\" y=\"{y}\" width=\"{:.1}\" height=\"12\" fill=\"{colour}\" opacity=\"0.6\"/>\
             <line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y}\" y2=\"{}\" stroke=\"{colour}\" stroke-width=\"2\"/>\
             <text x=\"{:.1}\" y=\"{}\" fill=\"{colour}\">{label}</text>",
            x(p[0]),
            (x(p[4]) - x(p[0])).max(1.0),
            x(p[1]),
            (x(p[3]) - x(p[1])).max(1.0),
            x(p[2]),
            x(p[2]),
            y + 12.0,
            left,
            y + 21.0,
        );
    }
    let tx = x(threshold);
    let vx = x(value).clamp(left, right);
    let colour = if pass { GREEN } else { RED };
    let threshold_label = if kind == Scale::Log { "limit" } else { "threshold 0" };
    let value_label =
        if kind == Scale::Log { format!("this car: {value:.2} × limit") } else { format!("this car: {value:.1}") };
    let anchor = if vx > w / 2.0 { "end" } else { "start" };
    let _ = write!(
        svg,
        "<line x1=\"{left}\" x2=\"{right}\" y1=\"62\" y2=\"62\" stroke=\"#444\"/>\
         <line x1=\"{tx:.1}\" x2=\"{tx:.1}\" y1=\"4\" y2=\"66\" stroke=\"#000\" stroke-dasharray=\"3 2\"/>\
         <text x=\"{tx:.1}\" y=\"76\" text-anchor=\"middle\">{threshold_label}</text>\
         <path d=\"M{vx:.1} 62 l-5 -9 h10 z\" fill=\"{colour}\"/>\
         <text x=\"{vx:.1}\" y=\"88\" text-anchor=\"{anchor}\" fill=\"{colour}\" font-weight=\"bold\">{value_label}</text>"
    );
    if intact.is_none() && worn.is_none() {
        svg.push_str("<text x=\"8\" y=\"20\" fill=\"#444\">the limits file has no figures of the fleet</text>");
    }
    svg.push_str("</svg>");
    svg
}

fn warnings(page: &mut String, warnings: &[String]) {
    if warnings.is_empty() {
        return;
    }
    page.push_str("<ul class=\"warnings\">");
    for w in warnings {
        let _ = write!(page, "<li><b>Warning:</b> {}</li>", escape(w));
    }
    page.push_str("</ul>");
}

/// The evidence charts: the pitch rate with the four ranges the criterion reads, and the vertical
/// acceleration of the body above each axle (from `az`, the pitch rate and the roll rate at the box's place).
fn evidence(
    page: &mut String,
    s: &Series<'_>,
    ranges: &[Range; 4],
    axles_s: (f64, f64),
    wheelbase_m: f64,
    ctx: &Context<'_>,
) {
    let n = s.samples.len().min(s.pitch_rate.len());
    if n < 8 {
        return;
    }
    let t: Vec<f64> = s.samples[..n].iter().map(|x| x.t).collect();
    let (t_lo, t_hi) = ((axles_s.0 - 1.0).max(t[0]), (ranges[3].end_s + 0.5).min(t[n - 1]));
    page.push_str("<section class=\"evidence\"><h2>The evidence</h2>");
    let pitch =
        chart(&t, &[(&s.pitch_rate[..n], "#000", "pitch rate")], ranges, axles_s, (t_lo, t_hi), "pitch rate (rad/s)");
    let _ = write!(
        page,
        "<figure>{pitch}<figcaption>The body's pitch rate as the box measured it (nose-down positive, its bias removed). Shaded: the \
         ranges the paper's criterion compares, {}. Dashed: the axles reach the bump.</figcaption></figure>",
        RANGE_NAMES
            .iter()
            .zip(RANGE_COLOURS)
            .map(|(name, c)| format!("<span style=\"color:{c}\">■</span> {name}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if s.samples[..n].iter().all(|x| x.az.is_finite()) {
        let [front, rear] = ends(&s.samples[..n], &s.pitch_rate[..n], wheelbase_m, &ctx.cfg);
        let ends_chart = chart(
            &t,
            &[(&front, "#1f77b4", "front"), (&rear, "#d62728", "rear")],
            ranges,
            axles_s,
            (t_lo, t_hi),
            "m/s²",
        );
        let _ = write!(
            page,
            "<figure>{ends_chart}<figcaption>The body's vertical acceleration above the <span style=\"color:#1f77b4\">\
             front</span> and the <span style=\"color:#d62728\">rear</span> axle, less gravity (from az, the pitch rate \
             and the roll rate at the box's place, smoothed over 50 ms). Intact dampers stop each end's swing within \
             about one cycle after its axle's crossing; oil-empty ones let it ring.</figcaption></figure>"
        );
    }
    page.push_str("</section>\n");
}

/// The vertical acceleration of the body above the front and the rear axle, less its value at rest: `az` on
/// the centre line (the roll acceleration times the box's distance from it taken out) plus the pitch
/// acceleration times each axle's distance behind the box, all from 5-sample means.
fn ends(samples: &[Sample], pitch: &[f64], wheelbase_m: f64, cfg: &CriterionConfig) -> [Vec<f64>; 2] {
    let n = samples.len();
    let mean5 = |f: &dyn Fn(usize) -> f64, i: usize| {
        let (a, b) = (i.saturating_sub(2), (i + 3).min(n));
        (a..b).map(f).sum::<f64>() / (b - a) as f64
    };
    let dt = (samples[n - 1].t - samples[0].t) / (n - 1) as f64;
    let wx = |i: usize| if samples[i].wx.is_finite() { samples[i].wx } else { 0.0 };
    let derivative = |f: &dyn Fn(usize) -> f64, i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        (mean5(f, b) - mean5(f, a)) / ((b - a) as f64 * dt)
    };
    let centre: Vec<f64> =
        (0..n).map(|i| mean5(&|k| samples[k].az, i) - cfg.box_left_of_centre_m * derivative(&wx, i)).collect();
    let quiet = (n / 10).clamp(1, 50);
    let rest = centre[..quiet].iter().sum::<f64>() / quiet as f64;
    let pitch_accel: Vec<f64> = (0..n).map(|i| derivative(&|k| pitch[k], i)).collect();
    let levers = if wheelbase_m.is_finite() { cfg.end_levers_m(wheelbase_m) } else { [0.0, 0.0] };
    levers.map(|lever| (0..n).map(|i| centre[i] - rest + lever * pitch_accel[i]).collect())
}

/// A time chart of `lines` over `window` with the four ranges shaded and the axles' instants dashed.
fn chart(
    t: &[f64],
    lines: &[(&[f64], &str, &str)],
    ranges: &[Range; 4],
    axles_s: (f64, f64),
    window: (f64, f64),
    y_label: &str,
) -> String {
    let (w, h, left, right, top, bottom) = (640.0, 104.0, 52.0, 630.0, 6.0, 76.0);
    let inside: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= window.0 && t[i] <= window.1).collect();
    let peak = lines
        .iter()
        .flat_map(|(v, _, _)| inside.iter().map(|&i| v[i].abs()))
        .filter(|v| v.is_finite())
        .fold(1e-9_f64, f64::max)
        * 1.1;
    let x = |v: f64| left + (v - window.0) / (window.1 - window.0) * (right - left);
    let y = |v: f64| top + (peak - v) / (2.0 * peak) * (bottom - top);
    let mut svg = String::new();
    let _ = write!(
        svg,
        "<svg viewBox=\"0 0 {w} {h}\" role=\"img\" aria-label=\"{y_label} over time\" \
         xmlns=\"http://www.w3.org/2000/svg\" font-size=\"10\" font-family=\"DejaVu Sans, Arial, sans-serif\">"
    );
    for (r, c) in ranges.iter().zip(RANGE_COLOURS) {
        let (a, b) = (r.start_s.max(window.0), r.end_s.min(window.1));
        if b > a {
            let _ = write!(
                svg,
                "<rect x=\"{:.1}\" y=\"{top}\" width=\"{:.1}\" height=\"{}\" fill=\"{c}\" opacity=\"0.15\"/>",
                x(a),
                x(b) - x(a),
                bottom - top
            );
        }
    }
    let _ = write!(
        svg,
        "<rect x=\"{left}\" y=\"{top}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>\
         <line x1=\"{left}\" x2=\"{right}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#bbb\"/>",
        right - left,
        bottom - top,
        y(0.0),
        y(0.0)
    );
    for at in [axles_s.0, axles_s.1] {
        if at >= window.0 && at <= window.1 {
            let _ = write!(
                svg,
                "<line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{top}\" y2=\"{bottom}\" stroke=\"#000\" stroke-dasharray=\"4 3\"/>",
                x(at),
                x(at)
            );
        }
    }
    for (values, colour, _) in lines {
        let mut d = String::new();
        for (k, &i) in inside.iter().enumerate() {
            if values[i].is_finite() {
                let _ = write!(d, "{}{:.1} {:.1}", if k == 0 { "M" } else { " L" }, x(t[i]), y(values[i]));
            }
        }
        let _ = write!(svg, "<path d=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.2\"/>");
    }
    for v in [-peak / 1.1, 0.0, peak / 1.1] {
        let _ =
            write!(svg, "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>", left - 4.0, y(v) + 3.0, tick(v));
    }
    let step = if window.1 - window.0 > 6.0 { 1.0 } else { 0.5 };
    let mut tick_s = crate::math::ceil(window.0 / step) * step;
    while tick_s <= window.1 {
        let _ = write!(
            svg,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{tick_s:.1}</text>",
            x(tick_s),
            bottom + 12.0
        );
        tick_s += step;
    }
    let _ = write!(
        svg,
        "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">time (s)</text>\
         <text transform=\"translate(11 {:.1}) rotate(-90)\" text-anchor=\"middle\">{y_label}</text>",
        f64::midpoint(left, right),
        h - 4.0,
        f64::midpoint(top, bottom)
    );
    if lines.len() > 1 {
        for (k, (_, colour, name)) in lines.iter().enumerate() {
            let lx = right - 130.0 + k as f64 * 65.0;
            let _ = write!(
                svg,
                "<line x1=\"{lx}\" x2=\"{}\" y1=\"{}\" y2=\"{}\" stroke=\"{colour}\" stroke-width=\"2\"/>\
                 <text x=\"{}\" y=\"{}\">{name}</text>",
                lx + 14.0,
                top + 10.0,
                top + 10.0,
                lx + 17.0,
                top + 13.0
            );
        }
    }
    svg.push_str("</svg>");
    svg
}

fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 10.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

fn method_section(page: &mut String, ctx: &Context<'_>) {
    let method = match ctx.method {
        MethodName::Combined => {
            "the combined method: the paper's criterion K with the free motion of the body's end above each axle \
             and the floor's spectrum, read by small neural networks fitted on the fleet sweep; an axle fails when \
             its score is above 0"
        }
        MethodName::PaperEsd => {
            "the paper's criterion alone: K of the pitch rate's four ranges against a limit per axle"
        }
    };
    let _ = writeln!(
        page,
        "<footer><p><b>Method</b>: {method}. Limits: {}.</p><p>{}</p><p>vdamp {}: limits and accuracy come from \
         simulated crossings of the German fleet's parameter space. The default limits find a worn pair of an \
         axle's absorbers, not one worn absorber; the service calibration finds most single ones too and names \
         the corner.</p></footer>",
        escape(ctx.limits_source),
        escape(derivation_summary(ctx.derivation)),
        env!("CARGO_PKG_VERSION")
    );
}

/// The derivation's account of the sweep, without the list of the model's features that follows it.
fn derivation_summary(derivation: &str) -> &str {
    derivation.split("; each axle's limit").next().unwrap_or(derivation)
}

/// What the driver or the station should do after a refusal: the message's own advice where it has one.
fn next_step(reason: &str) -> &'static str {
    let r = reason.to_ascii_lowercase();
    if r.contains("too slow") || r.contains("too fast") || r.contains("drive again") {
        "drive over the bump again, square on and steadily at 7–9 km/h."
    } else if r.contains("accel-unit") || r.contains("gyro-unit") || r.contains("--columns") {
        "run the check again with the option the message names."
    } else if r.contains("mount") || r.contains("upside") || r.contains("axis") || r.contains("clipped") {
        "check how the box is mounted and its measuring ranges, then drive again."
    } else if r.contains("truncated") || r.contains("ends") || r.contains("too short") {
        "drive again and keep logging at least 3 s after the rear wheels have left the bump."
    } else {
        "check the box and its settings as the message says, then drive over the bump again."
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// `s` with the characters HTML gives a meaning escaped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_leaves_no_markup() {
        assert_eq!(escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }

    #[test]
    fn the_scale_places_the_car_beside_the_threshold() {
        let fleet = GroupPercentiles {
            intact_percentiles: Some([-40.0, -30.0, -25.0, -20.0, -10.0]),
            oil_empty_percentiles: Some([5.0, 10.0, 20.0, 30.0, 40.0]),
        };
        let svg = scale(12.5, Some(fleet), Scale::Linear, false);
        assert!(svg.contains("this car: 12.5") && svg.contains("threshold 0"), "{svg}");
        assert!(svg.contains("intact cars of the sweep") && svg.contains("oil-empty cars of the sweep"));
        let bare = scale(-3.0, None, Scale::Linear, true);
        assert!(bare.contains("no figures of the fleet") && !bare.contains("intact cars"));
    }

    #[test]
    fn refusals_say_what_to_do() {
        assert!(next_step("too fast: 16.0 km/h, where the method judges 5–15 km/h").contains("7–9 km/h"));
        let one_axle = crate::criterion::Refusal::OnlyOneAxle.to_string();
        assert!(next_step(&one_axle).contains("square on"), "{one_axle}");
        assert!(next_step("the rear axle's oscillation range needs the log to run to 6.59 s, it ends at 6.54 s")
            .contains("3 s"));
    }
}

//! A small hand-written SVG plot writer: small multiples of line charts with axes, ticks, vertical
//! marker lines (towers) and a legend, and optionally a schematic elevation of the bridge above
//! them ([`Elevation`]). Generic font families only (no network fonts).

use std::fmt::Write;

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Dashed stroke (e.g. a static line).
    pub dashed: bool,
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Vertical marker lines at these abscissae (e.g. towers).
    pub vlines: Vec<f64>,
    /// Plot positive values downward (deflection positive downward, as in the paper's figures).
    pub y_down: bool,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
}

const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];
const PANEL_W_GRID: f64 = 560.0;
const PANEL_W_SINGLE: f64 = 900.0;
const PANEL_H: f64 = 220.0;
const MARGIN_L: f64 = 70.0;
const MARGIN_R: f64 = 20.0;
const MARGIN_T: f64 = 30.0;
const MARGIN_B: f64 = 45.0;

/// Escapes text for XML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn nice_step(range: f64, target: usize) -> f64 {
    let raw = range / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let n = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    n * mag
}

fn fmt_tick(v: f64, step: f64) -> String {
    if v.abs() < step * 1e-9 {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&step) {
        // One notation for the whole axis.
        return format!("{v:.1e}");
    }
    if step >= 1.0 {
        format!("{v:.0}")
    } else {
        let digits = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.digits$}")
    }
}

/// Shortens a label to about `chars` characters.
fn fit(s: &str, chars: usize) -> String {
    if s.chars().count() <= chars {
        return s.to_string();
    }
    let mut t: String = s.chars().take(chars.saturating_sub(1)).collect();
    t.push('\u{2026}');
    t
}

fn bounds(panel: &Panel) -> (f64, f64, f64, f64) {
    let mut x0 = f64::INFINITY;
    let mut x1 = f64::NEG_INFINITY;
    let mut y0 = f64::INFINITY;
    let mut y1 = f64::NEG_INFINITY;
    for s in &panel.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return (0.0, 1.0, -1.0, 1.0);
    }
    if x1 - x0 <= 0.0 {
        x1 = x0 + 1.0;
    }
    if y1 - y0 <= 1e-300 {
        let d = y0.abs().max(1.0) * 0.5;
        y0 -= d;
        y1 += d;
    }
    let pad = 0.06 * (y1 - y0);
    (x0, x1, y0 - pad, y1 + pad)
}

fn draw_panel(out: &mut String, p: &Panel, ox: f64, oy: f64, panel_w: f64) {
    let (x0, x1, y0, y1) = bounds(p);
    let w = panel_w - MARGIN_L - MARGIN_R;
    let h = PANEL_H - MARGIN_T - MARGIN_B;
    let px = |x: f64| ox + MARGIN_L + (x - x0) / (x1 - x0) * w;
    let py = |y: f64| {
        let t = (y - y0) / (y1 - y0);
        if p.y_down {
            oy + MARGIN_T + t * h
        } else {
            oy + MARGIN_T + (1.0 - t) * h
        }
    };
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold">{}</text>"#,
        ox + MARGIN_L,
        oy + 18.0,
        escape(&fit(&p.title, (w / 7.5) as usize))
    );
    let _ = writeln!(
        out,
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"none\" stroke=\"#444\"/>",
        ox + MARGIN_L,
        oy + MARGIN_T
    );
    // Ticks.
    let xs = nice_step(x1 - x0, 6);
    let mut t = (x0 / xs).ceil() * xs;
    while t <= x1 + 1e-9 * xs {
        let _ = writeln!(
            out,
            "<line x1=\"{0:.1}\" y1=\"{1:.1}\" x2=\"{0:.1}\" y2=\"{2:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{0:.1}\" y=\"{3:.1}\" font-size=\"10\" text-anchor=\"middle\">{4}</text>",
            px(t),
            oy + MARGIN_T,
            oy + MARGIN_T + h,
            oy + MARGIN_T + h + 13.0,
            fmt_tick(t, xs)
        );
        t += xs;
    }
    let ys = nice_step(y1 - y0, 5);
    let mut t = (y0 / ys).ceil() * ys;
    while t <= y1 + 1e-9 * ys {
        let _ = writeln!(
            out,
            "<line x1=\"{0:.1}\" y1=\"{1:.1}\" x2=\"{2:.1}\" y2=\"{1:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{3:.1}\" y=\"{4:.1}\" font-size=\"10\" text-anchor=\"end\">{5}</text>",
            ox + MARGIN_L,
            py(t),
            ox + MARGIN_L + w,
            ox + MARGIN_L - 4.0,
            py(t) + 3.0,
            fmt_tick(t, ys)
        );
        t += ys;
    }
    if y0 < 0.0 && y1 > 0.0 {
        let _ = writeln!(
            out,
            "<line x1=\"{:.1}\" y1=\"{2:.1}\" x2=\"{:.1}\" y2=\"{2:.1}\" stroke=\"#888\"/>",
            ox + MARGIN_L,
            ox + MARGIN_L + w,
            py(0.0)
        );
    }
    for &v in &p.vlines {
        if v >= x0 && v <= x1 {
            let _ = writeln!(
                out,
                "<line x1=\"{0:.1}\" y1=\"{1:.1}\" x2=\"{0:.1}\" y2=\"{2:.1}\" stroke=\"#999\" stroke-dasharray=\"2,3\"/>",
                px(v),
                oy + MARGIN_T,
                oy + MARGIN_T + h
            );
        }
    }
    for (k, s) in p.series.iter().enumerate() {
        let mut pts = String::new();
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                let _ = write!(pts, "{:.2},{:.2} ", px(x), py(y));
            }
        }
        let dash = if s.dashed {
            r#" stroke-dasharray="6,4""#
        } else {
            ""
        };
        let color = COLORS[k % COLORS.len()];
        let _ = writeln!(
            out,
            r#"<polyline fill="none" stroke="{color}" stroke-width="1.5"{dash} points="{}"/>"#,
            pts.trim_end()
        );
        if !s.label.is_empty() {
            let lx = ox + MARGIN_L + w - 150.0;
            let ly = oy + MARGIN_T + 14.0 + 14.0 * k as f64;
            let _ = writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="146" height="14" fill="white" fill-opacity="0.85"/>"#,
                lx - 3.0,
                ly - 8.0
            );
            let _ = writeln!(
                out,
                r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{color}" stroke-width="1.5"{dash}/><text x="{:.1}" y="{:.1}" font-size="10">{}</text>"#,
                lx + 20.0,
                lx + 24.0,
                ly + 3.0,
                escape(&s.label)
            );
        }
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"#,
        ox + MARGIN_L + w / 2.0,
        oy + PANEL_H - 12.0,
        escape(&p.x_label)
    );
    let _ = writeln!(
        out,
        r#"<text transform="translate({:.1},{:.1}) rotate(-90)" font-size="11" text-anchor="middle">{}</text>"#,
        ox + 14.0,
        oy + MARGIN_T + h / 2.0,
        escape(&p.y_label)
    );
}

/// How the girder sits on one support (0 = left abutment ... n = right abutment) in an
/// [`Elevation`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SupportMark {
    /// A tower carrying a cable saddle stands there (else, inside the bridge, a pier).
    pub tower: bool,
    /// The girder is hinged there (interior supports: the spans either side bend independently).
    pub hinge: bool,
    /// The girder end is clamped (abutments only).
    pub clamped: bool,
    /// The support is an elastic bearing (a spring, not a rigid bearing).
    pub elastic: bool,
}

/// A schematic elevation of a bridge (not to scale vertically): the girder, its supports, the
/// cable, hangers and backstays. Each kind of mark is an SVG element with a `class` of its own
/// (`girder`, `tower`, `pier`, `hinge`, `pinned-end`, `clamped-end`, `elastic-bearing`,
/// `cable`, `free-cable`, `hanger`, `backstay`, `unsuspended`), so that a reader (or a test)
/// can find them.
#[derive(Debug, Clone, Default)]
pub struct Elevation {
    /// The supports' abscissae, `n + 1` of them, left to right.
    pub supports_x: Vec<f64>,
    /// Each support's marks, `n + 1`.
    pub supports: Vec<SupportMark>,
    /// Per span, whether it hangs from the cable.
    pub suspended: Vec<bool>,
    /// Per span, whether a cable runs above it (a free one over an unsuspended span).
    pub cable_over: Vec<bool>,
    /// Left and right backstays.
    pub backstays: [bool; 2],
}

const ELEVATION_H: f64 = 130.0;

fn draw_elevation(out: &mut String, e: &Elevation, oy: f64, width: f64) {
    let n = e.suspended.len();
    if n == 0 || e.supports_x.len() != n + 1 || e.supports.len() != n + 1 {
        return;
    }
    let (x0, x1) = (e.supports_x[0], e.supports_x[n]);
    let span = (x1 - x0).max(1e-300);
    // Room beyond the girder ends for the backstays.
    let w = width - 2.0 * MARGIN_L - 2.0 * 60.0;
    let px = |x: f64| MARGIN_L + 60.0 + (x - x0) / span * w;
    let deck = oy + 80.0;
    let top = oy + 22.0;
    let _ = writeln!(
        out,
        "<g class=\"elevation\"><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#444\">Elevation (schematic, not to scale vertically)</text>",
        MARGIN_L,
        oy + 10.0
    );
    // Where the cable is at each support: a tower's top, the deck (an anchorage), or nowhere.
    let cable_at = |j: usize| -> Option<f64> {
        let left = j > 0 && e.cable_over[j - 1];
        let right = j < n && e.cable_over[j];
        if e.supports[j].tower && (left || right) {
            Some(top)
        } else if left || right {
            Some(deck)
        } else {
            None
        }
    };
    for i in 0..n {
        if !e.cable_over[i] {
            continue;
        }
        let (xa, xb) = (px(e.supports_x[i]), px(e.supports_x[i + 1]));
        let (ya, yb) = (cable_at(i).unwrap_or(deck), cable_at(i + 1).unwrap_or(deck));
        if e.suspended[i] {
            let mut sag = ((deck - 6.0) - 0.5 * (ya + yb)).max(0.0);
            if ya.max(yb) >= deck - 1.0 {
                // Anchored at the deck on one side: no dip below the deck (monotone for
                // 4 sag <= the drop).
                sag = sag.min(0.9 * (yb - ya).abs() / 4.0);
            }
            let y = |t: f64| ya + (yb - ya) * t + 4.0 * sag * t * (1.0 - t);
            let mut pts = String::new();
            for k in 0..=40 {
                let t = k as f64 / 40.0;
                let _ = write!(pts, "{:.1},{:.1} ", xa + (xb - xa) * t, y(t));
            }
            let _ = writeln!(
                out,
                "<polyline class=\"cable\" fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1.5\" points=\"{}\"/>",
                pts.trim_end()
            );
            let hangers = (((xb - xa) / 12.0).floor() as usize).clamp(2, 40);
            for k in 1..hangers {
                let t = k as f64 / hangers as f64;
                let x = xa + (xb - xa) * t;
                let _ = writeln!(
                    out,
                    "<line class=\"hanger\" x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{deck:.1}\" stroke=\"#9ecae1\"/>",
                    y(t)
                );
            }
        } else {
            let _ = writeln!(
                out,
                "<line class=\"free-cable\" x1=\"{xa:.1}\" y1=\"{ya:.1}\" x2=\"{xb:.1}\" y2=\"{yb:.1}\" stroke=\"#1f77b4\" stroke-width=\"1.5\" stroke-dasharray=\"5,3\"/>"
            );
        }
    }
    // Without a cable nothing is suspended, and nothing is marked so.
    let has_cable = e.cable_over.iter().any(|&c| c);
    for i in 0..n {
        if has_cable && !e.suspended[i] {
            let _ = writeln!(
                out,
                "<text class=\"unsuspended\" x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#555\">unsuspended</text>",
                0.5 * (px(e.supports_x[i]) + px(e.supports_x[i + 1])),
                deck - 8.0
            );
        }
    }
    for (k, (j, dir)) in [(0usize, -1.0), (n, 1.0)].into_iter().enumerate() {
        if e.backstays[k] {
            let x = px(e.supports_x[j]);
            let _ = writeln!(
                out,
                "<line class=\"backstay\" x1=\"{x:.1}\" y1=\"{top:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#1f77b4\" stroke-width=\"1.5\"/>\
                 <rect class=\"anchorage\" x=\"{:.1}\" y=\"{:.1}\" width=\"10\" height=\"8\" fill=\"#666\"/>",
                x + dir * 50.0,
                deck + 8.0,
                x + dir * 50.0 - 5.0,
                deck + 8.0
            );
        }
    }
    let _ = writeln!(
        out,
        "<line class=\"girder\" x1=\"{:.1}\" y1=\"{deck:.1}\" x2=\"{:.1}\" y2=\"{deck:.1}\" stroke=\"#222\" stroke-width=\"3\"/>",
        px(x0),
        px(x1)
    );
    for (j, m) in e.supports.iter().enumerate() {
        let x = px(e.supports_x[j]);
        if m.tower {
            let _ = writeln!(
                out,
                "<line class=\"tower\" x1=\"{x:.1}\" y1=\"{top:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#555\" stroke-width=\"4\"/>",
                deck + 22.0
            );
        } else if j > 0 && j < n {
            let _ = writeln!(
                out,
                "<rect class=\"pier\" x=\"{:.1}\" y=\"{:.1}\" width=\"6\" height=\"16\" fill=\"#777\"/>",
                x - 3.0,
                deck + 6.0
            );
        }
        if m.elastic {
            let mut pts = format!("{x:.1},{:.1} ", deck + 2.0);
            for k in 0..6 {
                let dx = if k % 2 == 0 { -4.0 } else { 4.0 };
                let _ = write!(pts, "{:.1},{:.1} ", x + dx, deck + 4.0 + 2.5 * k as f64);
            }
            let _ = write!(pts, "{x:.1},{:.1}", deck + 20.0);
            let _ = writeln!(
                out,
                "<polyline class=\"elastic-bearing\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.2\" points=\"{pts}\"/>"
            );
        } else if j == 0 || j == n {
            if m.clamped {
                let dir = if j == 0 { -1.0 } else { 1.0 };
                let _ = writeln!(
                    out,
                    "<rect class=\"clamped-end\" x=\"{:.1}\" y=\"{:.1}\" width=\"6\" height=\"20\" fill=\"#222\"/>",
                    if dir < 0.0 { x - 6.0 } else { x },
                    deck - 10.0
                );
            } else {
                let _ = writeln!(
                    out,
                    "<polygon class=\"pinned-end\" points=\"{x:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"none\" stroke=\"#222\"/>",
                    deck + 2.0,
                    x - 6.0,
                    deck + 12.0,
                    x + 6.0,
                    deck + 12.0
                );
            }
        }
        if m.hinge && j > 0 && j < n {
            let _ = writeln!(
                out,
                "<circle class=\"hinge\" cx=\"{x:.1}\" cy=\"{deck:.1}\" r=\"3.5\" fill=\"white\" stroke=\"#222\" stroke-width=\"1.2\"/>"
            );
        }
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#444\">tall bar: tower; short bar: pier; circle: girder hinge; block: clamped end; triangle: pinned end; zigzag: elastic bearing; dashed: free cable</text>",
        MARGIN_L,
        oy + ELEVATION_H - 8.0
    );
    out.push_str("</g>\n");
}

/// A figure of panels in `cols` columns, with a title.
pub fn figure(title: &str, panels: &[Panel], cols: usize) -> String {
    figure_with_elevation(title, None, panels, cols)
}

/// A figure of panels in `cols` columns, with a title and, if given, the bridge's elevation
/// above the panels.
pub fn figure_with_elevation(
    title: &str,
    elevation: Option<&Elevation>,
    panels: &[Panel],
    cols: usize,
) -> String {
    let cols = cols.max(1).min(panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let panel_w = if cols == 1 {
        PANEL_W_SINGLE
    } else {
        PANEL_W_GRID
    };
    let width = panel_w * cols as f64;
    let top = 40.0
        + if elevation.is_some() {
            ELEVATION_H
        } else {
            0.0
        };
    let height = top + PANEL_H * rows as f64;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">
<rect width="100%" height="100%" fill="white"/>
<text x="{:.1}" y="26" font-size="16" font-weight="bold" text-anchor="middle">{}</text>"#,
        width / 2.0,
        escape(&fit(title, (width / 9.5) as usize))
    );
    if let Some(e) = elevation {
        draw_elevation(&mut out, e, 40.0, width);
    }
    for (i, p) in panels.iter().enumerate() {
        let ox = panel_w * (i % cols) as f64;
        let oy = top + PANEL_H * (i / cols) as f64;
        draw_panel(&mut out, p, ox, oy, panel_w);
    }
    out.push_str("</svg>\n");
    out
}

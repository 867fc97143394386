//! The envelope along the girder as SVG (`sections` with `?format=svg`): max/min bands of the
//! deflection, the bending moment and the acceleration against the position along the bridge,
//! the supports marked, units in the axis labels, an acceleration limit drawn when one is set.

use super::svg;
use crate::http::dto::sections::SectionDto;
use crate::model::Bridge;

/// The unit labels of a bridge: with a force unit, lengths are metres.
fn units(force_unit: Option<&str>) -> (String, String, String) {
    match force_unit {
        Some(f) => ("m".into(), format!("{f} m"), "m/s^2".into()),
        None => ("length".into(), "force length".into(), "length/s^2".into()),
    }
}

/// The figure; `acceleration_limit` a limit on the acceleration's magnitude, drawn at +-.
pub fn sections_svg(
    bridge: &Bridge,
    sections: &[SectionDto],
    force_unit: Option<&str>,
    acceleration_limit: Option<f64>,
    title: &str,
) -> String {
    let mut starts = vec![0.0];
    for s in bridge.spans() {
        starts.push(starts.last().copied().unwrap_or(0.0) + s.length);
    }
    let x: Vec<f64> = sections
        .iter()
        .map(|s| starts.get(s.span - 1).copied().unwrap_or(0.0) + s.x)
        .collect();
    let (ul, um, ua) = units(force_unit);
    let series = |label: &str, y: Vec<f64>, dashed: bool| svg::Series {
        label: label.into(),
        x: x.clone(),
        y,
        dashed,
    };
    let of = |f: &dyn Fn(&SectionDto) -> f64| sections.iter().map(f).collect::<Vec<f64>>();
    let x_label = format!("position along the bridge [{ul}] (dotted: supports)");
    let mut panels = vec![
        svg::Panel {
            title: "Deflection envelope (positive downward)".into(),
            series: vec![
                series("max", of(&|s| s.deflection.max), false),
                series("min", of(&|s| s.deflection.min), false),
                series("static max (exact)", of(&|s| s.static_deflection.max), true),
                series("static min (exact)", of(&|s| s.static_deflection.min), true),
            ],
            vlines: starts.clone(),
            y_down: true,
            x_label: x_label.clone(),
            y_label: format!("deflection [{ul}] (down)"),
        },
        svg::Panel {
            title: "Bending-moment envelope (sagging positive)".into(),
            series: vec![
                series("max", of(&|s| s.moment.max), false),
                series("min", of(&|s| s.moment.min), false),
                series("static max (exact)", of(&|s| s.static_moment.max), true),
                series("static min (exact)", of(&|s| s.static_moment.min), true),
            ],
            vlines: starts.clone(),
            y_down: false,
            x_label: x_label.clone(),
            y_label: format!("moment M [{um}]"),
        },
    ];
    let mut acc = vec![
        series("max", of(&|s| s.acceleration.max), false),
        series("min", of(&|s| s.acceleration.min), false),
    ];
    if let Some(a) = acceleration_limit {
        let ends = vec![0.0, starts.last().copied().unwrap_or(1.0)];
        acc.push(svg::Series {
            label: format!("limit +{a}"),
            x: ends.clone(),
            y: vec![a, a],
            dashed: true,
        });
        acc.push(svg::Series {
            label: format!("limit -{a}"),
            x: ends,
            y: vec![-a, -a],
            dashed: true,
        });
    }
    panels.push(svg::Panel {
        title: "Acceleration envelope (positive downward)".into(),
        series: acc,
        vlines: starts,
        y_down: false,
        x_label,
        y_label: format!("acceleration [{ua}]"),
    });
    svg::figure(title, &panels, 1)
}

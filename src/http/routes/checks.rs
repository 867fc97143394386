//! Field checks that more than one compute route makes: points on the bridge, a mode limit
//! within the server's, a load, damping. Each problem names its field.

use crate::engine::trains;
use crate::http::dto::common::PointDto;
use crate::http::dto::load::{DampingDto, LoadDto};
use crate::http::dto::problem::FieldProblem;
use crate::http::problem::bounded;
use crate::model::{Bridge, Connection};

/// A problem at the field `pointer`.
pub fn fp(pointer: impl Into<String>, detail: impl Into<String>) -> FieldProblem {
    FieldProblem {
        pointer: pointer.into(),
        detail: detail.into(),
    }
}

/// Field problems of requested points.
pub fn check_points(bridge: &Bridge, points: &[PointDto], at: &str) -> Vec<FieldProblem> {
    let n = bridge.spans().len();
    let mut errs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if p.span < 1 || p.span > n {
            errs.push(FieldProblem {
                pointer: format!("{at}/{i}/span"),
                detail: format!("must be a span number 1..={n}, got {}", p.span),
            });
            continue;
        }
        let l = bridge.spans()[p.span - 1].length;
        if !(p.x >= 0.0 && p.x <= l) {
            errs.push(FieldProblem {
                pointer: format!("{at}/{i}/x"),
                detail: format!("must be within 0..={l} (span {}), got {}", p.span, p.x),
            });
        }
    }
    errs
}

/// A moving-load request's `max_modes` within the server's limit for moving loads.
pub fn check_common(max_modes: Option<usize>, limit: usize, errs: &mut Vec<FieldProblem>) {
    if let Some(k) = max_modes
        && k > limit
    {
        errs.push(fp(
            "/max_modes",
            format!("must be <= {limit} (server limit for moving loads), got {k}"),
        ));
    }
}

/// Checks a load: exactly one of force / axles / train; speed required or forbidden.
pub fn check_load(load: &LoadDto, at: &str, speed_required: bool, errs: &mut Vec<FieldProblem>) {
    let given = [
        load.force.is_some(),
        load.axles.is_some(),
        load.train.is_some(),
    ]
    .iter()
    .filter(|b| **b)
    .count();
    if given != 1 {
        errs.push(fp(
            at,
            format!("give exactly one of `force`, `axles` and `train`, got {given}"),
        ));
    }
    if let Some(f) = load.force
        && !f.is_finite()
    {
        errs.push(fp(format!("{at}/force"), "must be a finite number"));
    }
    if let Some(axles) = &load.axles {
        if axles.is_empty() {
            errs.push(fp(format!("{at}/axles"), "must hold at least one axle"));
        }
        for (i, a) in axles.iter().enumerate() {
            if !(a.offset.is_finite() && a.offset >= 0.0) {
                errs.push(fp(
                    format!("{at}/axles/{i}/offset"),
                    format!("must be >= 0, got {}", a.offset),
                ));
            }
        }
    }
    if let Some(t) = &load.train
        && trains::builtin_kn(t).is_none()
    {
        errs.push(fp(
            format!("{at}/train"),
            format!(
                "unknown train `{}`; built in: {}",
                bounded(t),
                trains::builtin_names().join(", ")
            ),
        ));
    }
    match (speed_required, load.speed) {
        (true, None) => errs.push(fp(format!("{at}/speed"), "is required")),
        (false, Some(_)) => errs.push(fp(
            format!("{at}/speed"),
            "not allowed in a sweep: give `speeds` or `alpha` at the top level",
        )),
        _ => {}
    }
}

/// Checks damping: at most one form; each ratio of `per_mode` in [0, 1).
pub fn check_damping(d: &Option<DampingDto>, errs: &mut Vec<FieldProblem>) {
    let Some(d) = d else { return };
    let given = [d.ratio.is_some(), d.per_mode.is_some(), d.en1991.is_some()]
        .iter()
        .filter(|b| **b)
        .count();
    if given > 1 {
        errs.push(fp(
            "/damping",
            "give at most one of `ratio`, `per_mode` and `en1991`",
        ));
    }
    if let Some(v) = &d.per_mode {
        for (i, z) in v.iter().enumerate() {
            if !(z.is_finite() && (0.0..1.0).contains(z)) {
                errs.push(fp(
                    format!("/damping/per_mode/{i}"),
                    format!("must be in [0, 1), got {z}"),
                ));
            }
        }
    }
}

/// `tower_tops` needs towers in the cable equations: hinged saddles (Eqs. 7-9).
pub fn check_tower_tops(asked: Option<bool>, b: &Bridge, errs: &mut Vec<FieldProblem>) {
    if asked != Some(true) {
        return;
    }
    match b.cable().map(|c| c.connection) {
        Some(Connection::Hinged) if b.towers().is_empty() => errs.push(fp(
            "/tower_tops",
            "the bridge has no tower with a saddle (one span without backstays, or `null` \
             towers only): there is no tower top to report",
        )),
        Some(Connection::Hinged) => {}
        Some(Connection::Roller) => errs.push(fp(
            "/tower_tops",
            "needs saddles hinged to the towers (`bridge.cable.connection` \"hinged\"): on \
             roller saddles the towers take no horizontal force",
        )),
        None => errs.push(fp(
            "/tower_tops",
            "the bridge has no cable: no horizontal force acts on the tower tops",
        )),
    }
}

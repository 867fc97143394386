//! The bridge as data: the stiffening girder, its spans, the cable and the towers, validated once.
//!
//! A [`Bridge`] can only be built through [`Bridge::new`], which checks every rule of
//! [`validate`] and resolves the derived quantities the engines need (cable virtual lengths of
//! Eq. (5), tower flexibilities of Eqs. (8)-(9), mirror symmetry). Engines therefore never see an
//! invalid bridge.

pub mod validate;

pub use validate::{FieldError, MAGNITUDE, ValidationErrors};

/// How the stiffening girder is supported at the towers (paper, assumption (2), Fig. 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Girder {
    /// Hinged-span (two-hinged) girder: simply supported at every tower, spans bend independently.
    Hinged,
    /// Continuous over the towers: deflection zero there, slope and bending moment continuous.
    Continuous,
}

/// How the cable saddles are connected to the towers (paper, assumption (3), Fig. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Connection {
    /// Saddles on rollers: one additional horizontal tension `H_p` in the whole cable (Eq. 6).
    Roller,
    /// Saddles hinged to flexible towers: one `H_p,i` per span (Eqs. 7-9).
    Hinged,
}

/// Which girder model the frequency equation uses (see the paper notes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum GirderModel {
    /// Eq. (16) as printed: reproduces Table 3. Not self-adjoint when shear is on and a cable exists.
    #[default]
    Paper,
    /// Theta eliminated exactly from Eqs. (11)-(12): self-adjoint, mass-orthogonal modes.
    Exact,
}

/// The girder theory: Timoshenko effects, each switchable; both off is Bernoulli-Euler.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Theory {
    /// Shear deformation (the `s_i` terms of Eq. 17d).
    pub shear_deformation: bool,
    /// Rotary inertia (the `r_i` terms of Eq. 17c, `J_i = w_i I_i / (g A_i)`).
    pub rotary_inertia: bool,
    /// Paper (Eq. 16) or exact elimination.
    pub model: GirderModel,
}

impl Default for Theory {
    fn default() -> Self {
        Theory {
            shear_deformation: true,
            rotary_inertia: true,
            model: GirderModel::Paper,
        }
    }
}

impl Theory {
    /// The Bernoulli-Euler girder (both effects off).
    pub fn bernoulli_euler() -> Self {
        Theory {
            shear_deformation: false,
            rotary_inertia: false,
            model: GirderModel::Paper,
        }
    }
}

/// One span of the stiffening girder, `x` from its left end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// `L_i`, span length.
    pub length: f64,
    /// `w_i`, dead load (girder + cable) per unit length, a weight: mass per length is `w_i / g`.
    pub dead_load: f64,
    /// `E_i`, Young's modulus of the girder.
    pub youngs_modulus: f64,
    /// `G_i`, shear modulus of the girder.
    pub shear_modulus: f64,
    /// `I_i`, moment of inertia of the girder section.
    pub moment_of_inertia: f64,
    /// `A_i`, (reduced) girder area: rotary inertia `J_i = w_i I_i / (g A_i)`, shear stiffness `k_i A_i G_i`.
    pub area: f64,
    /// `k_i`, shear coefficient.
    pub shear_coefficient: f64,
}

impl Span {
    /// `E_i I_i`, bending stiffness.
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.moment_of_inertia
    }
    /// `k_i A_i G_i`, shear stiffness.
    pub fn shear_stiffness(&self) -> f64 {
        self.shear_coefficient * self.area * self.shear_modulus
    }
}

/// Geometry of the cable in one span: `y(x) = chord_slope x - 4 sag x (L - x) / L^2` (y up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableSegment {
    /// Sag below the chord at mid-span.
    pub sag: f64,
    /// Rise of the chord per unit length, left to right.
    pub chord_slope: f64,
    /// `L_c,i` of Eq. (5), either given or integrated from the geometry.
    pub virtual_length: f64,
}

/// Free cable beyond one end of the girder, down to its anchorage (issue 11): it carries `H_p`
/// but no load, and adds its virtual length to the cable equation (Eqs. 4-6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backstay {
    /// `L_c` of the backstay, Eq. (5) (for a straight backstay `L (1 + s^2)^(3/2)`); 0 is an
    /// inextensible backstay.
    pub virtual_length: f64,
    /// With hinged saddles, the tower at that girder end whose top the saddle is hinged to.
    pub tower: Option<Tower>,
}

/// A tower that carries a hinged saddle (Eqs. 7-9), with the cable unknowns either side of it.
///
/// Its top is pulled by `H_p` of the cable on its right minus that on its left; a side without
/// cable (the cable ends at the tower) pulls with nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaddleTower {
    /// The support it stands on: 0 = left abutment, ..., n = right abutment.
    pub support: usize,
    /// The tower itself.
    pub tower: Tower,
    /// The cable unknown on its left (a span's segment or the left backstay), if any.
    pub left: Option<usize>,
    /// The cable unknown on its right, if any.
    pub right: Option<usize>,
}

/// How the girder is held at an abutment (issue 11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum End {
    /// Deflection zero, bending moment zero (the paper's ends).
    #[default]
    Pinned,
    /// Deflection zero and the bending slope held: `Theta = 0` (not `eta' = 0`).
    Clamped,
}

/// The two abutments' end conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Ends {
    /// Support 0.
    pub left: End,
    /// Support n.
    pub right: End,
}

/// An interior support (pier or tower) as described: every key optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupportInput {
    /// Overrides the bridge-level girder at this support.
    pub girder: Option<Girder>,
    /// An elastic vertical bearing, force per length; `None` is rigid.
    pub stiffness: Option<f64>,
}

/// An interior support, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Hinged (the spans either side bend independently) or continuous over it.
    pub girder: Girder,
    /// Elastic vertical bearing stiffness (force per length); `None` is rigid.
    pub stiffness: Option<f64>,
}

/// The cable: its dead-load tension, its section and how it sits on the towers.
#[derive(Debug, Clone, PartialEq)]
pub struct Cable {
    /// `H_w`, horizontal tension under dead load.
    pub horizontal_tension: f64,
    /// `E_c`.
    pub youngs_modulus: f64,
    /// `A_c`.
    pub area: f64,
    /// Roller saddles or saddles hinged to the towers.
    pub connection: Connection,
    /// One entry per span, with its resolved virtual length: `None` where no cable runs above
    /// the span; over an unsuspended span a free segment (no hangers).
    pub segments: Vec<Option<CableSegment>>,
    /// Free cable beyond the left and the right girder end.
    pub backstays: [Option<Backstay>; 2],
}

/// A tower between two spans (tower `i` stands between spans `i` and `i+1`, 0-based here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tower {
    /// `L_t,i`, effective height.
    pub height: f64,
    /// `E_t`.
    pub youngs_modulus: f64,
    /// `I_t,i`.
    pub moment_of_inertia: f64,
    /// `N_i >= 0`, axial compression at the tower top (0 is Fig. 2b, > 0 Fig. 2c).
    pub axial_force: f64,
}

impl Tower {
    /// Horizontal flexibility of the tower top (displacement per unit horizontal force).
    ///
    /// Eq. (8): `L^3 / (3 E_t I_t)` without axial force; Eq. (9): `(L/N) (tan(KL)/(KL) - 1)` with
    /// `K = sqrt(N / (E_t I_t))` (the printed `E_t L_t` is a typo). Requires `K L < pi/2`.
    pub fn flexibility(&self) -> f64 {
        let ei = self.youngs_modulus * self.moment_of_inertia;
        let l = self.height;
        let cantilever = l * l * l / (3.0 * ei);
        if self.axial_force == 0.0 {
            return cantilever;
        }
        let u = (self.axial_force / ei).sqrt() * l;
        if u < 1e-3 {
            // tan(u)/u - 1 = u^2/3 + 2u^4/15 + 17u^6/315 + ...; (L/N) u^2 = L^3/(EI).
            let u2 = u * u;
            cantilever * (1.0 + 0.4 * u2 + (17.0 / 105.0) * u2 * u2)
        } else {
            (l / self.axial_force) * (u.tan() / u - 1.0)
        }
    }

    /// The tower-base moment per unit horizontal force at the top: `L` without axial force
    /// (Eq. 8's cantilever); with `N` the second-order cantilever of Eq. (9), `M = F L + N delta`
    /// with `delta = f F`, so `L + N f = L tan(K L) / (K L)` (the same [`Self::flexibility`] the
    /// cable equations use).
    pub fn moment_arm(&self) -> f64 {
        self.height + self.axial_force * self.flexibility()
    }

    /// `K_i L_t,i` of Eq. (9): the tower buckles at `pi/2`.
    pub fn buckling_parameter(&self) -> f64 {
        (self.axial_force / (self.youngs_modulus * self.moment_of_inertia)).sqrt() * self.height
    }
}

/// What a caller describes: a bridge before validation (plain numbers, optional parts).
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeInput {
    /// Optional label.
    pub name: Option<String>,
    /// Optional statement of units, e.g. "tonne-force, metre, second".
    pub units: Option<String>,
    /// Force unit, when stated (needed to combine with built-in data in kN).
    pub force_unit: Option<String>,
    /// `g`, in the model's length unit per s^2.
    pub gravity: f64,
    /// Girder support type.
    pub girder: Girder,
    /// Spans, left to right.
    pub spans: Vec<Span>,
    /// Per span, whether it hangs from the cable (`None`: every span does, when there is a cable).
    pub suspended: Option<Vec<bool>>,
    /// The cable, if any.
    pub cable: Option<CableInput>,
    /// Towers, `n - 1` of them, when given; `None` entries are piers without a cable saddle.
    pub towers: Option<Vec<Option<Tower>>>,
    /// Interior supports, `n - 1` of them, when given.
    pub supports: Option<Vec<SupportInput>>,
    /// The abutments.
    pub ends: Ends,
}

/// A cable as described, before its geometry is resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct CableInput {
    /// `H_w`.
    pub horizontal_tension: f64,
    /// `E_c`.
    pub youngs_modulus: f64,
    /// `A_c`.
    pub area: f64,
    /// Saddle connection.
    pub connection: Connection,
    /// Optional per-span geometry; a `None` entry: no cable above that span.
    pub segments: Option<Vec<Option<CableSegmentInput>>>,
    /// Free cable beyond the girder's left and right ends.
    pub backstays: [Option<Backstay>; 2],
}

/// A cable segment as described: every field optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CableSegmentInput {
    /// Default `w_i L_i^2 / (8 H_w)` over a suspended span, 0 over an unsuspended one.
    pub sag: Option<f64>,
    /// Default 0.
    pub chord_slope: Option<f64>,
    /// Override of Eq. (5).
    pub virtual_length: Option<f64>,
}

/// A validated bridge.
#[derive(Debug, Clone, PartialEq)]
pub struct Bridge {
    name: Option<String>,
    units: Option<String>,
    force_unit: Option<String>,
    gravity: f64,
    girder: Girder,
    spans: Vec<Span>,
    suspended: Vec<bool>,
    cable: Option<Cable>,
    towers: Vec<SaddleTower>,
    supports: Vec<Support>,
    ends: Ends,
    warnings: Vec<String>,
    symmetric: bool,
    /// The cable unknowns: how many, which one loads each span (suspended spans), which one
    /// runs over each span (free segments too), and the backstays'.
    unknowns: CableUnknowns,
    /// Cached Eqs. (6)-(9) flexibility, row-major.
    flexibility: Vec<f64>,
}

/// Where the cable's unknown forces `H_p` act.
#[derive(Debug, Clone, PartialEq, Default)]
struct CableUnknowns {
    count: usize,
    /// Per span: the unknown whose hangers load it (suspended spans only).
    loading: Vec<Option<usize>>,
    /// Per span: the unknown of the segment above it (free segments too).
    segment: Vec<Option<usize>>,
    /// Left and right backstays' unknowns.
    backstays: [Option<usize>; 2],
}

impl Bridge {
    /// Validates a description and resolves its derived quantities.
    pub fn new(input: BridgeInput) -> Result<Bridge, ValidationErrors> {
        validate::build(input)
    }

    /// Optional label.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }
    /// Optional statement of units.
    pub fn units(&self) -> Option<&str> {
        self.units.as_deref()
    }
    /// Stated force unit, if any.
    pub fn force_unit(&self) -> Option<&str> {
        self.force_unit.as_deref()
    }
    /// `g`.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// Girder support type.
    pub fn girder(&self) -> Girder {
        self.girder
    }
    /// The spans, left to right.
    pub fn spans(&self) -> &[Span] {
        &self.spans
    }
    /// The cable, if any.
    pub fn cable(&self) -> Option<&Cable> {
        self.cable.as_ref()
    }
    /// The towers that enter the model (hinged saddles only), left to right: one per saddle,
    /// the backstays' towers at the girder ends included.
    pub fn towers(&self) -> &[SaddleTower] {
        &self.towers
    }
    /// Whether span `i` hangs from the cable.
    pub fn is_suspended(&self, i: usize) -> bool {
        self.suspended[i]
    }
    /// The interior supports `1..n` (index `j - 1` for support `j`).
    pub fn supports(&self) -> &[Support] {
        &self.supports
    }
    /// The abutments.
    pub fn ends(&self) -> Ends {
        self.ends
    }
    /// The girder at support `j` (0 = left abutment ... n = right abutment): whether a bending
    /// moment is an unknown there. Interior: continuous over it; abutment: clamped.
    pub fn holds_moment(&self, j: usize) -> bool {
        let n = self.spans.len();
        if j == 0 {
            self.ends.left == End::Clamped
        } else if j == n {
            self.ends.right == End::Clamped
        } else {
            self.supports[j - 1].girder == Girder::Continuous
        }
    }
    /// Supports `0..=n` at which the bending moment is an unknown (continuity or a clamped
    /// end), left to right.
    pub fn moment_supports(&self) -> Vec<usize> {
        (0..=self.spans.len())
            .filter(|&j| self.holds_moment(j))
            .collect()
    }
    /// Interior supports on elastic bearings, `(support, stiffness)`, left to right.
    pub fn elastic_supports(&self) -> Vec<(usize, f64)> {
        self.supports
            .iter()
            .enumerate()
            .filter_map(|(k, s)| s.stiffness.map(|st| (k + 1, st)))
            .collect()
    }
    /// The bearing stiffness at support `j` (`None`: rigid, abutments always).
    pub fn support_stiffness(&self, j: usize) -> Option<f64> {
        if j == 0 || j >= self.spans.len() {
            None
        } else {
            self.supports[j - 1].stiffness
        }
    }
    /// Whether the bridge is the paper's kind: pinned ends, rigid supports, one girder type
    /// throughout, every span suspended, no backstays (the fast paths and the paper's tables
    /// assume it).
    pub fn is_paper_kind(&self) -> bool {
        self.ends == Ends::default()
            && self
                .supports
                .iter()
                .all(|s| s.stiffness.is_none() && s.girder == self.girder)
            && self.cable.as_ref().is_none_or(|c| {
                c.backstays.iter().all(Option::is_none)
                    && c.segments.iter().all(Option::is_some)
                    && self.suspended.iter().all(|&s| s)
            })
    }
    /// Things accepted but ignored (towers with a roller connection, ...).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// Whether every property equals its mirror image's to a relative 1e-9.
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }
    /// Total length of the bridge.
    pub fn total_length(&self) -> f64 {
        self.spans.iter().map(|s| s.length).sum()
    }
    /// `H_w`, or 0 without a cable.
    pub fn cable_tension(&self) -> f64 {
        self.cable.as_ref().map_or(0.0, |c| c.horizontal_tension)
    }
    /// The tension the girder of span `i` feels through its hangers: `H_w` if it is suspended,
    /// else 0 (an unsuspended span has neither the hanger term nor the `H_w` term).
    pub fn span_cable_tension(&self, i: usize) -> f64 {
        if self.suspended[i] {
            self.cable_tension()
        } else {
            0.0
        }
    }
    /// Number of unknown cable forces: 0 without a cable, 1 for rollers; for hinged saddles one
    /// per cable segment and backstay.
    pub fn cable_unknowns(&self) -> usize {
        self.unknowns.count
    }
    /// Which cable unknown loads span `i` through its hangers (`None`: no cable, or the span
    /// is not suspended).
    pub fn cable_unknown_of_span(&self, i: usize) -> Option<usize> {
        self.unknowns.loading[i]
    }
    /// Which cable unknown runs over span `i` (free segments too).
    pub fn cable_unknown_over_span(&self, i: usize) -> Option<usize> {
        self.unknowns.segment[i]
    }
    /// The left (`0`) and right (`1`) backstays' cable unknowns.
    pub fn backstay_unknowns(&self) -> [Option<usize>; 2] {
        self.unknowns.backstays
    }
    /// The mass per unit length of span `i`, `w_i / g`.
    pub fn mass_per_length(&self, i: usize) -> f64 {
        self.spans[i].dead_load / self.gravity
    }

    /// Eq. (6)-(9): the cable flexibility matrix `F` (nH x nH, row-major) such that the cable
    /// equations read `F h = (w_i / H_w) int eta_i dx` summed over the spans each unknown acts on.
    pub fn cable_flexibility(&self) -> Vec<f64> {
        self.flexibility.clone()
    }

    /// [`Self::cable_flexibility`] without a copy.
    pub fn cable_flexibility_matrix(&self) -> &[f64] {
        &self.flexibility
    }

    /// Eqs. (6)-(9): each cable unknown stretches its segments and backstays (`L_c / (E_c A_c)`),
    /// and each saddle tower adds the energy `f_t (H_right - H_left)^2 / 2` of its top's sway.
    pub(super) fn compute_cable_flexibility(&self) -> Vec<f64> {
        let Some(cable) = &self.cable else {
            return Vec::new();
        };
        let eca = cable.youngs_modulus * cable.area;
        let nh = self.unknowns.count;
        let mut f = vec![0.0; nh * nh];
        let stretches = cable
            .segments
            .iter()
            .zip(&self.unknowns.segment)
            .map(|(s, u)| (s.map(|s| s.virtual_length), *u))
            .chain(
                cable
                    .backstays
                    .iter()
                    .zip(self.unknowns.backstays)
                    .map(|(b, u)| (b.map(|b| b.virtual_length), u)),
            );
        for (lc, u) in stretches {
            if let (Some(lc), Some(u)) = (lc, u) {
                f[u * nh + u] += lc / eca;
            }
        }
        for t in &self.towers {
            let ft = t.tower.flexibility();
            for (a, sa) in [(t.left, -1.0), (t.right, 1.0)] {
                for (b, sb) in [(t.left, -1.0), (t.right, 1.0)] {
                    if let (Some(a), Some(b)) = (a, b) {
                        f[a * nh + b] += sa * sb * ft;
                    }
                }
            }
        }
        f
    }

    /// The same bridge with another girder type at every interior support.
    pub fn with_girder(&self, girder: Girder) -> Bridge {
        // The cable flexibility does not depend on the girder.
        Bridge {
            girder,
            supports: self
                .supports
                .iter()
                .map(|s| Support { girder, ..*s })
                .collect(),
            ..self.clone()
        }
    }

    /// The same bridge with spans replaced (used by section studies); re-derives symmetry.
    pub fn with_spans(&self, spans: Vec<Span>) -> Result<Bridge, ValidationErrors> {
        let n = self.spans.len();
        let interior = |j: usize| self.towers.iter().find(|t| t.support == j).map(|t| t.tower);
        validate::build(BridgeInput {
            name: self.name.clone(),
            units: self.units.clone(),
            force_unit: self.force_unit.clone(),
            gravity: self.gravity,
            girder: self.girder,
            spans,
            suspended: Some(self.suspended.clone()),
            cable: self.cable.as_ref().map(|c| CableInput {
                horizontal_tension: c.horizontal_tension,
                youngs_modulus: c.youngs_modulus,
                area: c.area,
                connection: c.connection,
                segments: Some(
                    c.segments
                        .iter()
                        .map(|s| {
                            s.map(|s| CableSegmentInput {
                                sag: (s.sag != 0.0).then_some(s.sag),
                                chord_slope: Some(s.chord_slope),
                                virtual_length: Some(s.virtual_length),
                            })
                        })
                        .collect(),
                ),
                backstays: c.backstays,
            }),
            towers: if self.towers.is_empty() {
                None
            } else {
                Some((1..n).map(interior).collect())
            },
            supports: Some(
                self.supports
                    .iter()
                    .map(|s| SupportInput {
                        girder: Some(s.girder),
                        stiffness: s.stiffness,
                    })
                    .collect(),
            ),
            ends: self.ends,
        })
    }
}

/// Eq. (5): `L_c = int_0^L (1 + y'^2)^(3/2) dx` for `y = h x - 4 f x (L - x) / L^2`.
///
/// `y' = u(x) = h - 4 f / L + 8 f x / L^2` is linear, so the integral is closed form:
/// `int (1 + u^2)^(3/2) du = [u (2 u^2 + 5) sqrt(1 + u^2) + 3 asinh(u)] / 8`.
pub fn virtual_length(length: f64, sag: f64, chord_slope: f64) -> f64 {
    let antiderivative =
        |u: f64| (u * (2.0 * u * u + 5.0) * (1.0 + u * u).sqrt() + 3.0 * u.asinh()) / 8.0;
    let du = 8.0 * sag / length; // total change of u over the span
    let u0 = chord_slope - 4.0 * sag / length;
    let u1 = u0 + du;
    if du.abs() < 1e-6 {
        // Nearly straight: midpoint rule is exact to O(du^2) relative; use Simpson for safety.
        let g = |u: f64| (1.0 + u * u).powf(1.5);
        return length * (g(u0) + 4.0 * g(0.5 * (u0 + u1)) + g(u1)) / 6.0;
    }
    (antiderivative(u1) - antiderivative(u0)) * length / du
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn virtual_lengths_of_the_example() {
        // Paper notes: main span 831.3886 m, side spans 292.93 m.
        let main = virtual_length(770.0, 76.0, 0.0);
        assert!((main - 831.3886).abs() < 1e-3, "{main}");
        let side = virtual_length(250.0, 8.319, 0.32398);
        assert!((side - 292.93).abs() < 5e-3, "{side}");
        let side_mirror = virtual_length(250.0, 8.319, -0.32398);
        assert!((side - side_mirror).abs() < 1e-9);
    }

    #[test]
    fn virtual_length_matches_quadrature() {
        let (l, f, h) = (300.0, 20.0, 0.1);
        let n = 20000;
        let mut s = 0.0;
        for k in 0..n {
            let x = (k as f64 + 0.5) * l / n as f64;
            let yp = h - 4.0 * f * (l - 2.0 * x) / (l * l);
            s += (1.0 + yp * yp).powf(1.5) * l / n as f64;
        }
        assert!((virtual_length(l, f, h) - s).abs() < 1e-6 * s);
    }

    #[test]
    fn tower_flexibility_limits() {
        let t0 = Tower {
            height: 135.9491,
            youngs_modulus: 2.1e7,
            moment_of_inertia: 6.640,
            axial_force: 0.0,
        };
        // Paper notes: L^3 / (3 E I) = 6.0065e-3 m/t.
        assert!((t0.flexibility() - 6.0065e-3).abs() < 1e-7);
        let tiny = Tower {
            axial_force: 1e-6,
            ..t0
        };
        assert!((tiny.flexibility() / t0.flexibility() - 1.0).abs() < 1e-9);
        let n = Tower {
            axial_force: 10455.6,
            ..t0
        };
        assert!(n.flexibility() > t0.flexibility());
        // The base moment's arm: L without N, L tan(u)/u with it.
        assert_eq!(t0.moment_arm(), t0.height);
        let u = n.buckling_parameter();
        assert!((n.moment_arm() / (n.height * u.tan() / u) - 1.0).abs() < 1e-12);
        // Just below and above the series switch the two formulas agree.
        let ei = 2.1e7 * 6.640;
        let n_switch = (1e-3 / 135.9491_f64).powi(2) * ei;
        let a = Tower {
            axial_force: n_switch * 0.999,
            ..t0
        };
        let b = Tower {
            axial_force: n_switch * 1.001,
            ..t0
        };
        assert!((a.flexibility() / b.flexibility() - 1.0).abs() < 1e-8);
    }
}

//! Solids of revolution: meridian profiles in the (r, y) half-plane, built from curves and
//! revolved around the +y axis.

use std::f64::consts::{PI, TAU};

use vnm_bake::Mesh;

use super::push_vertex;

/// A point of a meridian profile in the (r, y) half-plane, with its outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ProfilePoint {
    /// Distance from the +y axis (exactly 0 at a pole).
    pub(super) r: f64,
    /// Height.
    pub(super) y: f64,
    /// Radial component of the outward normal.
    pub(super) nr: f64,
    /// Vertical component of the outward normal.
    pub(super) ny: f64,
}

impl ProfilePoint {
    /// The point moved `distance` against its normal (into the solid), keeping the normal.
    pub(super) fn inset(self, distance: f64) -> Self {
        let r = if self.r == 0.0 {
            0.0
        } else {
            self.r - distance * self.nr
        };
        Self {
            r,
            y: self.y - distance * self.ny,
            ..self
        }
    }
}

/// A smooth run of profile points; consecutive sections meet at a crease, where both hold the
/// same point with different normals.
pub(super) type Section = Vec<ProfilePoint>;

/// Revolves a meridian profile around the +y axis (then moves it by `centre`).
///
/// The profile runs counter-clockwise in the (r, y) half-plane, from a pole on the axis at the
/// bottom to a pole on the axis at the top; only its first and last points may lie on the axis.
/// Each off-axis point becomes a ring of `segments` vertices, each pole a single vertex.
pub(super) fn revolve(sections: &[Section], segments: usize, centre: [f64; 3]) -> Mesh {
    /// Where a profile point's vertices start.
    #[derive(Clone, Copy)]
    enum Ring {
        /// A single vertex on the axis.
        Pole(u32),
        /// `segments` consecutive vertices.
        Loop(u32),
    }
    let directions: Vec<(f64, f64)> = (0..segments)
        .map(|j| {
            let angle = TAU * j as f64 / segments as f64;
            (angle.cos(), angle.sin())
        })
        .collect();
    let mut mesh = Mesh::default();
    for section in sections {
        let mut previous = None;
        for p in section {
            let ring = if p.r == 0.0 {
                Ring::Pole(push_vertex(
                    &mut mesh,
                    [centre[0], centre[1] + p.y, centre[2]],
                    [0.0, p.ny.signum(), 0.0],
                ))
            } else {
                let first = mesh.positions.len() as u32;
                for &(c, s) in &directions {
                    push_vertex(
                        &mut mesh,
                        [centre[0] + p.r * c, centre[1] + p.y, centre[2] - p.r * s],
                        [p.nr * c, p.ny, -p.nr * s],
                    );
                }
                Ring::Loop(first)
            };
            if let Some(below) = previous {
                for j in 0..segments as u32 {
                    let k = (j + 1) % segments as u32;
                    match (below, ring) {
                        (Ring::Loop(a), Ring::Loop(b)) => {
                            mesh.triangles.push([a + j, a + k, b + k]);
                            mesh.triangles.push([a + j, b + k, b + j]);
                        }
                        (Ring::Pole(a), Ring::Loop(b)) => mesh.triangles.push([a, b + k, b + j]),
                        (Ring::Loop(a), Ring::Pole(b)) => mesh.triangles.push([a + j, a + k, b]),
                        // Two poles in a row span nothing; the check reports the hole.
                        (Ring::Pole(_), Ring::Pole(_)) => {}
                    }
                }
            }
            previous = Some(ring);
        }
    }
    mesh
}

/// A piece of a meridian profile, parametrised by `s` in `[0, 1]`.
#[derive(Clone, Copy, Debug)]
pub(super) enum Curve {
    /// A straight segment.
    Line {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
    /// A circular arc, counter-clockwise from `from_angle` to `to_angle` (radians).
    Arc {
        /// Centre `[r, y]`.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
        /// Start angle.
        from_angle: f64,
        /// End angle (greater than the start angle).
        to_angle: f64,
    },
    /// `y` linear from `from[1]` to `to[1]` while `r` eases from `from[0]` to `to[0]` along a
    /// half cosine, so it meets vertical walls tangentially (shoulders, flares).
    EaseR {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
    /// `r` linear from `from[0]` to `to[0]` while `y` eases along a half cosine, so it meets
    /// horizontal floors tangentially (the punt of a bottle).
    EaseY {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
}

impl Curve {
    /// Position and tangent (derivative with respect to `s`) at `s`.
    fn eval(self, s: f64) -> ([f64; 2], [f64; 2]) {
        // Written as weighted sums so that s = 0 and s = 1 give the end values exactly.
        let ease = |a: f64, b: f64| {
            let w = (1.0 - (PI * s).cos()) / 2.0;
            (a * (1.0 - w) + b * w, (b - a) * PI * (PI * s).sin() / 2.0)
        };
        let lerp = |a: f64, b: f64| (a * (1.0 - s) + b * s, b - a);
        match self {
            Curve::Line { from, to } => {
                let (r, dr) = lerp(from[0], to[0]);
                let (y, dy) = lerp(from[1], to[1]);
                ([r, y], [dr, dy])
            }
            Curve::Arc {
                centre,
                radius,
                from_angle,
                to_angle,
            } => {
                let angle = from_angle + (to_angle - from_angle) * s;
                let (sin, cos) = angle.sin_cos();
                let speed = (to_angle - from_angle) * radius;
                (
                    [centre[0] + radius * cos, centre[1] + radius * sin],
                    [-speed * sin, speed * cos],
                )
            }
            Curve::EaseR { from, to } => {
                let (r, dr) = ease(from[0], to[0]);
                let (y, dy) = lerp(from[1], to[1]);
                ([r, y], [dr, dy])
            }
            Curve::EaseY { from, to } => {
                let (r, dr) = lerp(from[0], to[0]);
                let (y, dy) = ease(from[1], to[1]);
                ([r, y], [dr, dy])
            }
        }
    }

    /// `segments + 1` points from start to end; the normal is the tangent turned clockwise
    /// (outward for a counter-clockwise profile). Ends of lines and eased curves are exact.
    pub(super) fn sample(self, segments: usize) -> Section {
        (0..=segments)
            .map(|i| {
                let s = i as f64 / segments as f64;
                let ([r, y], [dr, dy]) = self.eval(s);
                let length = dr.hypot(dy);
                ProfilePoint {
                    r,
                    y,
                    nr: dy / length,
                    ny: -dr / length,
                }
            })
            .collect()
    }
}

/// Joins tangent-continuous curves, each sampled with its segment count, into one section
/// (the shared end points appear once).
pub(super) fn smooth_section(curves: &[(Curve, usize)]) -> Section {
    let mut section = Section::new();
    for &(curve, segments) in curves {
        let points = curve.sample(segments);
        let skip = usize::from(!section.is_empty());
        section.extend(points.into_iter().skip(skip));
    }
    section
}

/// A flat disc of radius `rim` at height `y` in `segments` rings: the top cap (from the rim in to
/// the axis, normal +y) when `top`, else the bottom cap (from the axis out to the rim, normal −y).
pub(super) fn disc(rim: f64, y: f64, segments: usize, top: bool) -> Section {
    let ny = if top { 1.0 } else { -1.0 };
    let mut points: Section = (0..=segments)
        .map(|i| {
            let r = match i {
                0 => 0.0,
                _ if i == segments => rim,
                _ => rim * i as f64 / segments as f64,
            };
            ProfilePoint { r, y, nr: 0.0, ny }
        })
        .collect();
    if top {
        points.reverse();
    }
    points
}

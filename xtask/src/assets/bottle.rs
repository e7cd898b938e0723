//! Scene 2 (Figure 2): a glass bottle holding red wine, an air pocket and a cork, as solids of
//! revolution.

use std::f64::consts::FRAC_PI_2;

use super::revolve::{disc, revolve, smooth_section, Curve, Section};
use super::{Look, Medium, Optics, Scene, CLEAR};

/// Segments around the bottle's axis.
const BOTTLE_SEGMENTS: usize = 96;
/// Outer body radius.
const BODY_RADIUS: f64 = 0.037;
/// Radius of the rounded heel between base and body.
const HEEL_RADIUS: f64 = 0.008;
/// Height of the punt (the base's dome) at the axis.
const PUNT_HEIGHT: f64 = 0.005;
/// Radius where the punt meets the flat standing ring.
const PUNT_RADIUS: f64 = 0.022;
/// Height where the cylindrical body ends and the shoulder starts.
const SHOULDER_BOTTOM: f64 = 0.185;
/// Height where the shoulder ends and the neck starts.
const SHOULDER_TOP: f64 = 0.240;
/// Outer neck radius.
const NECK_RADIUS: f64 = 0.014;
/// Height where the neck flares into the lip.
const LIP_BOTTOM: f64 = 0.284;
/// Height where the flare reaches the lip radius.
const LIP_FLARE_TOP: f64 = 0.288;
/// Outer lip radius.
const LIP_RADIUS: f64 = 0.0158;
/// Radius of the rounded outer edge of the lip.
const LIP_ROUNDING: f64 = 0.0015;
/// Height of the bottle (top of the lip).
const BOTTLE_HEIGHT: f64 = 0.300;
/// Glass wall thickness.
const WALL: f64 = 0.003;
/// Wine fill level (60 % of the cylindrical body height).
const FILL_LEVEL: f64 = 0.6 * SHOULDER_BOTTOM;
/// Top of the air pocket, a bit below the lip.
const AIR_TOP: f64 = 0.287;
/// Cork radius: between the inner (0.011) and outer (0.014) neck radius, so it plugs the neck.
const CORK_RADIUS: f64 = 0.0118;
/// Bottom of the cork, overlapping the top of the air pocket.
const CORK_BOTTOM: f64 = 0.281;
/// Top of the cork, 1.5 cm above the lip.
const CORK_TOP: f64 = BOTTLE_HEIGHT + 0.015;

// The wine ends in the body; the cork plugs the neck: wider than its inside, narrower than its
// outside, reaching down into the air pocket (which ends in the neck) and out above the lip.
const _: () = assert!(HEEL_RADIUS < FILL_LEVEL && FILL_LEVEL < SHOULDER_BOTTOM);
const _: () = assert!(NECK_RADIUS - WALL < CORK_RADIUS && CORK_RADIUS < NECK_RADIUS);
const _: () = assert!(SHOULDER_TOP < CORK_BOTTOM && CORK_BOTTOM < AIR_TOP);
const _: () = assert!(AIR_TOP < BOTTLE_HEIGHT && BOTTLE_HEIGHT + 0.01 < CORK_TOP);

/// The meridian profiles of the bottle's four media, in painter's order.
#[derive(Clone, Debug)]
struct BottleProfiles {
    /// Outer surface of the glass (the whole bottle as a solid).
    glass: Vec<Section>,
    /// Inner surface of the glass up to the fill level, capped.
    wine: Vec<Section>,
    /// Inner surface of the glass from the fill level to below the lip, capped.
    air: Vec<Section>,
    /// The cork plugging the neck.
    cork: Vec<Section>,
}

/// The outer profile's curves below the neck, from the bottom pole: punt, standing ring, heel,
/// body below and above the fill level, and shoulder, each with its segment count. The inner
/// surface of the glass is these curves inset by the wall.
fn bottle_lower_curves() -> [(Curve, usize); 6] {
    let heel_centre = [BODY_RADIUS - HEEL_RADIUS, HEEL_RADIUS];
    [
        (
            Curve::EaseY {
                from: [0.0, PUNT_HEIGHT],
                to: [PUNT_RADIUS, 0.0],
            },
            7,
        ),
        (
            Curve::Line {
                from: [PUNT_RADIUS, 0.0],
                to: [heel_centre[0], 0.0],
            },
            2,
        ),
        (
            Curve::Arc {
                centre: heel_centre,
                radius: HEEL_RADIUS,
                from_angle: -FRAC_PI_2,
                to_angle: 0.0,
            },
            6,
        ),
        (
            Curve::Line {
                from: [BODY_RADIUS, HEEL_RADIUS],
                to: [BODY_RADIUS, FILL_LEVEL],
            },
            3,
        ),
        (
            Curve::Line {
                from: [BODY_RADIUS, FILL_LEVEL],
                to: [BODY_RADIUS, SHOULDER_BOTTOM],
            },
            2,
        ),
        (
            Curve::EaseR {
                from: [BODY_RADIUS, SHOULDER_BOTTOM],
                to: [NECK_RADIUS, SHOULDER_TOP],
            },
            16,
        ),
    ]
}

/// The outer neck wall from the shoulder up to height `top`, with its segment count.
fn neck(top: f64) -> (Curve, usize) {
    (
        Curve::Line {
            from: [NECK_RADIUS, SHOULDER_TOP],
            to: [NECK_RADIUS, top],
        },
        4,
    )
}

/// The outer profile above the neck: flare, lip wall, rounded lip edge and top disc.
fn bottle_lip_curves() -> [(Curve, usize); 4] {
    let edge = [LIP_RADIUS - LIP_ROUNDING, BOTTLE_HEIGHT - LIP_ROUNDING];
    [
        (
            Curve::EaseR {
                from: [NECK_RADIUS, LIP_BOTTOM],
                to: [LIP_RADIUS, LIP_FLARE_TOP],
            },
            3,
        ),
        (
            Curve::Line {
                from: [LIP_RADIUS, LIP_FLARE_TOP],
                to: [LIP_RADIUS, edge[1]],
            },
            2,
        ),
        (
            Curve::Arc {
                centre: edge,
                radius: LIP_ROUNDING,
                from_angle: 0.0,
                to_angle: FRAC_PI_2,
            },
            3,
        ),
        (
            Curve::Line {
                from: [edge[0], BOTTLE_HEIGHT],
                to: [0.0, BOTTLE_HEIGHT],
            },
            3,
        ),
    ]
}

/// Insets every point of a section by the glass wall thickness.
fn inset(section: Section) -> Section {
    section.into_iter().map(|p| p.inset(WALL)).collect()
}

/// The meridian profiles of glass, wine, air and cork.
fn bottle_profiles() -> BottleProfiles {
    let lower = bottle_lower_curves();
    let (below_fill, above_fill) = lower.split_at(4);

    let mut outer = lower.to_vec();
    outer.push(neck(LIP_BOTTOM));
    outer.extend(bottle_lip_curves());
    let glass = vec![smooth_section(&outer)];

    let wine_wall = inset(smooth_section(below_fill));
    let fill_rim = wine_wall.last().map_or(0.0, |p| p.r);
    let wine = vec![wine_wall, disc(fill_rim, FILL_LEVEL, 4, true)];

    let mut air_curves = above_fill.to_vec();
    air_curves.push(neck(AIR_TOP));
    let air_wall = inset(smooth_section(&air_curves));
    let air_rim = air_wall.last().map_or(0.0, |p| p.r);
    let air = vec![
        disc(fill_rim, FILL_LEVEL, 4, false),
        air_wall,
        disc(air_rim, AIR_TOP, 3, true),
    ];

    let cork_wall = Curve::Line {
        from: [CORK_RADIUS, CORK_BOTTOM],
        to: [CORK_RADIUS, CORK_TOP],
    }
    .sample(3);
    let cork = vec![
        disc(CORK_RADIUS, CORK_BOTTOM, 2, false),
        cork_wall,
        disc(CORK_RADIUS, CORK_TOP, 2, true),
    ];

    BottleProfiles {
        glass,
        wine,
        air,
        cork,
    }
}

/// The scene of Figure 2: a glass bottle holding red wine, an air pocket and a cork.
pub(super) fn bottle_wine_scene() -> Scene {
    let profiles = bottle_profiles();
    let mesh = |sections: &[Section]| revolve(sections, BOTTLE_SEGMENTS, [0.0; 3]);
    Scene {
        name: "bottle of wine",
        object_name: "wine_bottle",
        file_name: "bottle_wine.glb",
        media: vec![
            Medium {
                name: "glass",
                optics: Optics::Solid {
                    sigma_t: [0.6, 0.5, 0.7],
                    // Clear glass: seen through.
                    scatter: 0.0,
                    ior: 1.5,
                    attenuation_distance: 0.5,
                    thickness: WALL,
                },
                look: CLEAR,
                mesh: mesh(&profiles.glass),
            },
            Medium {
                name: "wine",
                optics: Optics::Solid {
                    sigma_t: [8.0, 90.0, 110.0],
                    // A clear liquid (seen through the glass, its scatter is the glass's).
                    scatter: 0.0,
                    ior: 1.34,
                    attenuation_distance: 0.02,
                    thickness: 2.0 * (BODY_RADIUS - WALL),
                },
                look: CLEAR,
                mesh: mesh(&profiles.wine),
            },
            Medium {
                name: "air",
                optics: Optics::Void,
                look: Look {
                    roughness: 0.0,
                    ..CLEAR
                },
                mesh: mesh(&profiles.air),
            },
            Medium {
                name: "cork",
                optics: Optics::Solid {
                    sigma_t: [400.0, 500.0, 650.0],
                    scatter: 1.0,
                    ior: 1.5,
                    attenuation_distance: 0.004,
                    thickness: 2.0 * CORK_RADIUS,
                },
                // Opaque brown in viewers; the renderer uses the (large) sigma_t.
                look: Look {
                    base_color: [0.45, 0.30, 0.18, 1.0],
                    roughness: 0.8,
                    transmission: 0.0,
                },
                mesh: mesh(&profiles.cork),
            },
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance from point `p` to segment `a`-`b` in the (r, y) plane.
    fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
        let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
        (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
    }

    /// Whether segments `a`-`b` and `c`-`d` cross.
    fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
        let side = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
            ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])).signum()
        };
        side(a, b, c) != side(a, b, d) && side(c, d, a) != side(c, d, b)
    }

    /// The segments of a profile (creases contribute no segment).
    fn segments(sections: &[Section]) -> Vec<([f64; 2], [f64; 2])> {
        sections
            .iter()
            .flat_map(|s| s.windows(2).map(|w| ([w[0].r, w[0].y], [w[1].r, w[1].y])))
            .collect()
    }

    /// Whether `p` (off the axis) lies inside the region bounded by `outline` and the axis.
    fn inside(p: [f64; 2], outline: &[([f64; 2], [f64; 2])]) -> bool {
        // Count crossings of the ray from p towards +r.
        let crossings = outline
            .iter()
            .filter(|(a, b)| {
                (a[1] > p[1]) != (b[1] > p[1])
                    && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
            })
            .count();
        crossings % 2 == 1
    }

    #[test]
    fn inner_bottle_surfaces_stay_a_wall_inside_the_glass() {
        let profiles = bottle_profiles();
        let outer = segments(&profiles.glass);
        for (name, sections) in [("wine", &profiles.wine), ("air", &profiles.air)] {
            let inner = segments(sections);
            let mut closest = f64::INFINITY;
            for &(a, b) in &inner {
                assert!(
                    inside(a, &outer) || a[0] == 0.0,
                    "{name}: {a:?} outside the glass"
                );
                for &(c, d) in &outer {
                    assert!(!segments_cross(a, b, c, d), "{name} crosses the glass");
                    closest = closest
                        .min(point_segment_distance(a, c, d))
                        .min(point_segment_distance(c, a, b));
                }
            }
            eprintln!("{name}: closest to the outer glass surface {closest:.5} m");
            assert!(
                closest > 0.9 * WALL,
                "{name}: only {closest} m from the outside"
            );
        }
    }
}

//! The sweep: which points to measure. One axis at a time around a scene's baseline (the
//! paper's settings), not the cartesian product, so that a full run stays short.

use std::fmt;

use vnm_bake::LutMethod;
use vnm_render::{Lookup, Method};

/// Baseline taps (the paper's 21-tap TSM pattern).
pub(crate) const BASE_TAPS: u32 = vnm_render::DEFAULT_TAPS;
/// Baseline light-map side.
pub(crate) const BASE_LIGHT_MAP: u32 = vnm_render::DEFAULT_LIGHT_MAP;
/// Baseline LUT method: what `vnm bake` and `vnm render` use by default.
pub(crate) const BASE_LUT: LutMethod = LutMethod::Exact;

/// The values of each swept axis.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Axes {
    /// Voxels along the longest axis.
    pub(crate) res: Vec<u32>,
    /// Gather taps.
    pub(crate) taps: Vec<u32>,
    /// Light-map sides.
    pub(crate) light_map: Vec<u32>,
    /// Fixed raymarch step counts (the baseline raymarch is the DDA, `--raymarch-steps 0`).
    pub(crate) steps: Vec<u32>,
    /// Methods measured.
    pub(crate) methods: Vec<Method>,
}

impl Axes {
    /// The full sweep.
    pub(crate) fn full() -> Self {
        Self {
            res: vec![16, 25, 40, 60, 80],
            taps: vec![5, 9, 21, 41],
            light_map: vec![256, 512, 1024],
            steps: vec![4, 8, 16, 32, 64],
            methods: Method::ALL.to_vec(),
        }
    }

    /// The `--quick` sweep.
    pub(crate) fn quick() -> Self {
        Self {
            res: vec![16, 40],
            taps: vec![5, 21, 41],
            light_map: vec![256, 1024],
            steps: vec![8, 32],
            methods: Method::ALL.to_vec(),
        }
    }
}

/// Which axis a point varies (the others sit at the baseline).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Axis {
    /// The baseline itself.
    Baseline,
    /// Voxel resolution and LUT method.
    Res,
    /// Tap count.
    Taps,
    /// Light-map size.
    LightMap,
    /// Raymarch step count.
    Steps,
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::Baseline => "baseline",
            Axis::Res => "res",
            Axis::Taps => "taps",
            Axis::LightMap => "light_map",
            Axis::Steps => "steps",
        })
    }
}

/// A bake: resolution and LUT method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct BakeKey {
    /// Voxels along the longest axis.
    pub(crate) res: u32,
    /// LUT method.
    pub(crate) lut: LutMethod,
}

/// One measured configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Point {
    /// The axis it belongs to.
    pub(crate) axis: Axis,
    /// Gather method.
    pub(crate) method: Method,
    /// The bake it renders.
    pub(crate) bake: BakeKey,
    /// Gather taps.
    pub(crate) taps: u32,
    /// Light-map side.
    pub(crate) light_map: u32,
    /// Raymarch steps (`None`: the DDA; always `None` for other methods).
    pub(crate) steps: Option<u32>,
    /// `vnm`'s LUT lookup (the default, smooth, for every other method).
    pub(crate) lookup: Lookup,
}

/// The lookup every point uses unless it measures the paper's.
pub(crate) const BASE_LOOKUP: Lookup = Lookup::Smooth;

/// The points of one scene with baseline resolution `base_res`, in measuring order (grouped by
/// bake, so that each bake is made once). Duplicates of the baseline are dropped.
pub(crate) fn scene_points(axes: &Axes, base_res: u32) -> Vec<Point> {
    let base = BakeKey {
        res: base_res,
        lut: BASE_LUT,
    };
    let point = |axis, method, bake, taps, light_map, steps| Point {
        axis,
        method,
        bake,
        taps,
        light_map,
        steps,
        lookup: BASE_LOOKUP,
    };
    // `vnm` with the paper's nearest lookup beside the smooth one, on the same bake.
    let nearest = |axis, bake| Point {
        lookup: Lookup::Nearest,
        ..point(axis, Method::Vnm, bake, BASE_TAPS, BASE_LIGHT_MAP, None)
    };
    // And with the light cell table, on the same bake.
    let cells = |axis, bake| Point {
        lookup: Lookup::Cells,
        ..point(axis, Method::Vnm, bake, BASE_TAPS, BASE_LIGHT_MAP, None)
    };
    let has = |m: Method| axes.methods.contains(&m);
    let mut points = Vec::new();
    for &m in &axes.methods {
        points.push(point(
            Axis::Baseline,
            m,
            base,
            BASE_TAPS,
            BASE_LIGHT_MAP,
            None,
        ));
    }
    if has(Method::Vnm) {
        points.push(nearest(Axis::Baseline, base));
        points.push(cells(Axis::Baseline, base));
    }
    for &taps in &axes.taps {
        for &m in &axes.methods {
            points.push(point(Axis::Taps, m, base, taps, BASE_LIGHT_MAP, None));
        }
    }
    for &map in &axes.light_map {
        for &m in &axes.methods {
            points.push(point(Axis::LightMap, m, base, BASE_TAPS, map, None));
        }
    }
    if has(Method::Raymarch) {
        for &n in &axes.steps {
            points.push(point(
                Axis::Steps,
                Method::Raymarch,
                base,
                BASE_TAPS,
                BASE_LIGHT_MAP,
                Some(n),
            ));
        }
    }
    // Resolution (and LUT method): the methods that depend on the voxels. `tsm` does not.
    let mut res: Vec<u32> = axes.res.clone();
    res.sort_unstable();
    res.dedup();
    for r in res {
        for lut in [LutMethod::Dda, LutMethod::Exact] {
            let bake = BakeKey { res: r, lut };
            if has(Method::Vnm) {
                points.push(point(
                    Axis::Res,
                    Method::Vnm,
                    bake,
                    BASE_TAPS,
                    BASE_LIGHT_MAP,
                    None,
                ));
                if lut == BASE_LUT {
                    points.push(nearest(Axis::Res, bake));
                    points.push(cells(Axis::Res, bake));
                }
            }
            // The ray-march's volumes do not depend on the LUT method: raymarch once per resolution.
            if has(Method::Raymarch) && lut == BASE_LUT {
                points.push(point(
                    Axis::Res,
                    Method::Raymarch,
                    bake,
                    BASE_TAPS,
                    BASE_LIGHT_MAP,
                    None,
                ));
            }
        }
    }
    let mut seen = std::collections::HashSet::new();
    points.retain(|p| {
        let key = (p.method, p.lookup, p.bake, p.taps, p.light_map, p.steps);
        seen.insert(key)
    });
    // Group by bake (the baseline bake first), keeping the order within a bake.
    let mut order: Vec<BakeKey> = Vec::new();
    for p in &points {
        if !order.contains(&p.bake) {
            order.push(p.bake);
        }
    }
    order
        .iter()
        .flat_map(|k| points.iter().filter(move |p| p.bake == *k).copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_once_and_grouped_by_bake() {
        let points = scene_points(&Axes::full(), 25);
        let base: Vec<_> = points
            .iter()
            .filter(|p| {
                p.bake.res == 25
                    && p.bake.lut == BASE_LUT
                    && p.taps == BASE_TAPS
                    && p.light_map == BASE_LIGHT_MAP
                    && p.steps.is_none()
            })
            .collect();
        // Every method, and vnm with its three lookups.
        assert_eq!(base.len(), 6);
        assert_eq!(
            base.iter()
                .filter(|p| p.method == Method::Vnm && p.lookup == Lookup::Nearest)
                .count(),
            1
        );
        assert!(base.iter().all(|p| p.axis == Axis::Baseline));
        // Every bake's points are contiguous, the baseline bake first.
        assert_eq!(points[0].bake.res, 25);
        let mut keys: Vec<BakeKey> = Vec::new();
        for p in &points {
            if keys.last() != Some(&p.bake) {
                assert!(!keys.contains(&p.bake), "bake {:?} split", p.bake);
                keys.push(p.bake);
            }
        }
        // 5 resolutions x {dda, exact}.
        assert_eq!(keys.len(), 10);
        // tsm only at the baseline bake, steps only for raymarch.
        assert!(points
            .iter()
            .all(|p| p.method != Method::Tsm || p.bake == points[0].bake));
        assert!(points
            .iter()
            .all(|p| p.steps.is_none() || p.method == Method::Raymarch));
        // The nearest lookup at every resolution of the exact LUT, for vnm only.
        let nearest: Vec<u32> = points
            .iter()
            .filter(|p| p.lookup == Lookup::Nearest)
            .inspect(|p| assert_eq!((p.method, p.bake.lut), (Method::Vnm, BASE_LUT)))
            .map(|p| p.bake.res)
            .collect();
        assert_eq!(nearest, [25, 16, 40, 60, 80]);
        // The cell table beside it.
        let cells: Vec<u32> = points
            .iter()
            .filter(|p| p.lookup == Lookup::Cells)
            .inspect(|p| assert_eq!((p.method, p.bake.lut), (Method::Vnm, BASE_LUT)))
            .map(|p| p.bake.res)
            .collect();
        assert_eq!(cells, [25, 16, 40, 60, 80]);
    }
}

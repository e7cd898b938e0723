//! A scene's separate translucent objects ([`Scene::translucent_objects`]): each group of media
//! whose bounds meet ([`Scene::medium_groups`]) becomes a scene of its own, baked on its own grid.
//! A medium whose mesh is in separate pieces (one glTF material on cubes far apart) is taken
//! piece by piece: the pieces whose bounds meet no other medium's, or no other piece's of it,
//! are objects of their own.

use std::collections::HashSet;

use glam::DVec3;

use super::{Medium, Scene};
use crate::mesh::Mesh;

/// A medium in more pieces than this is kept whole (a scan's loose fragments: the pieces'
/// pairwise bounds test grows with their square).
const MAX_PIECES: usize = 64;

impl Scene {
    /// One scene per separate translucent object, each baked on its own grid: the groups of
    /// [`Scene::medium_groups`] in its order, each with its media cloned in the file's order and
    /// no opaque surfaces, lights, cameras or warnings. A group of void media only carves
    /// nothing and is left out ([`Scene::validate`] warns of it).
    ///
    /// With one object the scene's own `name` is kept, so its bake (and its cache hash) is the
    /// scene's. With several, each is named after its first non-void medium; when that name is
    /// taken by an earlier object, `-2`, `-3`, ... is appended (the first free one that no
    /// object's own name uses), so names are unique. An empty medium name counts as `object`.
    pub fn translucent_objects(&self) -> Vec<Scene> {
        let split = self.split_into_pieces();
        split.objects_of_pieces()
    }

    /// This scene with every medium in separate pieces whose bounds meet no other medium's
    /// split into one medium per group of its pieces that do meet something (in the file's
    /// order, each keeping its name): what [`Self::translucent_objects`] groups. A medium in one
    /// piece, or whose pieces all meet, is kept as it is (its bake unchanged).
    fn split_into_pieces(&self) -> Scene {
        // Every piece of every medium, with its bounds.
        let mut pieces: Vec<(usize, Vec<u32>, (DVec3, DVec3))> = Vec::new();
        for (i, m) in self.media.iter().enumerate() {
            let parts = connected_pieces(&m.mesh);
            if parts.len() <= 1 || parts.len() > MAX_PIECES {
                if let Some(b) = m.mesh.bounds() {
                    pieces.push((i, (0..m.mesh.triangles.len() as u32).collect(), b));
                }
                continue;
            }
            for triangles in parts {
                let b = triangles_bounds(&m.mesh, &triangles);
                pieces.push((i, triangles, b));
            }
        }
        // The pieces' groups by meeting bounds (union-find), then per medium its pieces by group.
        let meet =
            |a: &(DVec3, DVec3), b: &(DVec3, DVec3)| a.0.cmple(b.1).all() && b.0.cmple(a.1).all();
        let mut parent: Vec<usize> = (0..pieces.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for a in 0..pieces.len() {
            for b in a + 1..pieces.len() {
                if meet(&pieces[a].2, &pieces[b].2) {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    parent[ra.max(rb)] = ra.min(rb);
                }
            }
        }
        let mut media: Vec<Medium> = Vec::new();
        for (i, m) in self.media.iter().enumerate() {
            let mine: Vec<usize> = (0..pieces.len()).filter(|&k| pieces[k].0 == i).collect();
            let mut roots: Vec<usize> = mine.iter().map(|&k| root(&mut parent, k)).collect();
            roots.sort_unstable();
            roots.dedup();
            if roots.len() <= 1 {
                media.push(m.clone());
                continue;
            }
            for r in roots {
                let triangles: Vec<u32> = mine
                    .iter()
                    .filter(|&&k| root(&mut parent, k) == r)
                    .flat_map(|&k| pieces[k].1.iter().copied())
                    .collect();
                media.push(Medium {
                    mesh: sub_mesh(&m.mesh, &triangles),
                    ..m.clone()
                });
            }
        }
        // The objects are made of the media alone.
        Scene {
            name: self.name.clone(),
            media,
            ..Scene::default()
        }
    }

    /// [`Self::translucent_objects`] of a scene already split into pieces.
    fn objects_of_pieces(&self) -> Vec<Scene> {
        let groups: Vec<Vec<usize>> = self
            .medium_groups()
            .into_iter()
            .filter(|g| g.iter().any(|&i| !self.media[i].is_void))
            .collect();
        let own_names: Vec<String> = groups.iter().map(|g| self.object_name(g)).collect();
        let mut taken: HashSet<String> = HashSet::new();
        let single = groups.len() == 1;
        groups
            .iter()
            .zip(&own_names)
            .map(|(group, own)| {
                let name = if single {
                    self.name.clone()
                } else if taken.contains(own) {
                    (2..)
                        .map(|k| format!("{own}-{k}"))
                        .find(|n| !taken.contains(n) && !own_names.contains(n))
                        .unwrap_or_else(|| own.clone())
                } else {
                    own.clone()
                };
                taken.insert(name.clone());
                Scene {
                    name,
                    media: group.iter().map(|&i| self.media[i].clone()).collect(),
                    ..Scene::default()
                }
            })
            .collect()
    }

    /// The name of the object of the media `group`: its first non-void medium's (or first
    /// medium's), `object` when that is empty.
    fn object_name(&self, group: &[usize]) -> String {
        let first = group
            .iter()
            .map(|&i| &self.media[i])
            .find(|m| !m.is_void)
            .or_else(|| group.first().map(|&i| &self.media[i]));
        match first {
            Some(m) if !m.name.is_empty() => m.name.clone(),
            _ => "object".to_owned(),
        }
    }

    /// A warning for each group of void media only: nothing of it is baked.
    pub(super) fn stray_voids(&self) -> Vec<String> {
        self.medium_groups()
            .into_iter()
            .filter(|g| g.iter().all(|&i| self.media[i].is_void))
            .map(|g| {
                let names: Vec<&str> = g.iter().map(|&i| self.media[i].name.as_str()).collect();
                format!(
                    "void {} ({}) meets no other medium's bounds: it carves nothing and is not \
                     baked",
                    if g.len() == 1 { "medium" } else { "media" },
                    super::name_list(names.into_iter())
                )
            })
            .collect()
    }
}

/// The triangles of `mesh` in connected pieces (sharing a vertex position), in triangle order.
fn connected_pieces(mesh: &Mesh) -> Vec<Vec<u32>> {
    let welded = crate::mesh_check::weld(&mesh.positions);
    let mut parent: Vec<u32> = (0..welded.unique_count as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| root(&mut parent, welded.ids[v as usize]));
        for other in [b, c] {
            let (lo, hi) = (a.min(other), a.max(other));
            let (rl, rh) = (root(&mut parent, lo), root(&mut parent, hi));
            parent[rl.max(rh) as usize] = rl.min(rh);
        }
    }
    let mut pieces: Vec<Vec<u32>> = Vec::new();
    let mut piece_of_root = std::collections::HashMap::new();
    for (k, t) in mesh.triangles.iter().enumerate() {
        let r = root(&mut parent, welded.ids[t[0] as usize]);
        let p = *piece_of_root.entry(r).or_insert_with(|| {
            pieces.push(Vec::new());
            pieces.len() - 1
        });
        pieces[p].push(k as u32);
    }
    pieces
}

/// The bounds of `triangles` of `mesh`.
fn triangles_bounds(mesh: &Mesh, triangles: &[u32]) -> (DVec3, DVec3) {
    triangles
        .iter()
        .flat_map(|&t| mesh.triangles[t as usize])
        .map(|v| mesh.positions[v as usize])
        .fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        )
}

/// `mesh` with only `triangles` (in that order) and the vertices they use.
fn sub_mesh(mesh: &Mesh, triangles: &[u32]) -> Mesh {
    let mut index = vec![u32::MAX; mesh.positions.len()];
    let mut out = Mesh::default();
    let normals = mesh.normals.len() == mesh.positions.len();
    for &t in triangles {
        let tri = mesh.triangles[t as usize].map(|v| {
            if index[v as usize] == u32::MAX {
                index[v as usize] = out.positions.len() as u32;
                out.positions.push(mesh.positions[v as usize]);
                if normals {
                    out.normals.push(mesh.normals[v as usize]);
                }
            }
            index[v as usize]
        });
        out.triangles.push(tri);
    }
    out
}

//! A scene's separate translucent objects ([`Scene::translucent_objects`]): each group of media
//! whose bounds meet ([`Scene::medium_groups`]) becomes a scene of its own, baked on its own grid.

use std::collections::HashSet;

use super::Scene;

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

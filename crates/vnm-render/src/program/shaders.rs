//! The WGSL sources (embedded with `include_str!`) and the one include resolver used by the
//! renderer and by the naga validation test alike.
//!
//! A line `#include "name.wgsl"` is replaced by that file's text, once per shader (later
//! includes of the same file are dropped), recursively. Besides the files in shaders/, the
//! resolver serves *generated* includes made from the Rust definitions: `gpu_types.wgsl`
//! (constants and uniform structs, [`crate::model::gpu_data`]) and one `*_bindings.wgsl` per bind
//! group (`program::bindings`).

use crate::error::{RenderError, Result};

/// Every WGSL file, by name.
pub const SOURCES: &[(&str, &str)] = &[
    ("common.wgsl", include_str!("../../shaders/common.wgsl")),
    ("scene.wgsl", include_str!("../../shaders/scene.wgsl")),
    ("lut.wgsl", include_str!("../../shaders/lut.wgsl")),
    (
        "surface_id.wgsl",
        include_str!("../../shaders/surface_id.wgsl"),
    ),
    ("light.wgsl", include_str!("../../shaders/light.wgsl")),
    ("camera.wgsl", include_str!("../../shaders/camera.wgsl")),
    ("gather.wgsl", include_str!("../../shaders/gather.wgsl")),
    (
        "gather_stencil.wgsl",
        include_str!("../../shaders/gather_stencil.wgsl"),
    ),
    (
        "gather_vnm_tau.wgsl",
        include_str!("../../shaders/gather_vnm_tau.wgsl"),
    ),
    (
        "gather_cells.wgsl",
        include_str!("../../shaders/gather_cells.wgsl"),
    ),
    ("raymarch.wgsl", include_str!("../../shaders/raymarch.wgsl")),
    (
        "tap_coverage.wgsl",
        include_str!("../../shaders/tap_coverage.wgsl"),
    ),
    ("ggx.wgsl", include_str!("../../shaders/ggx.wgsl")),
    ("reflect.wgsl", include_str!("../../shaders/reflect.wgsl")),
    ("display.wgsl", include_str!("../../shaders/display.wgsl")),
    (
        "environment.wgsl",
        include_str!("../../shaders/environment.wgsl"),
    ),
    (
        "env_lookup.wgsl",
        include_str!("../../shaders/env_lookup.wgsl"),
    ),
    (
        "see_through.wgsl",
        include_str!("../../shaders/see_through.wgsl"),
    ),
    (
        "light_exit.wgsl",
        include_str!("../../shaders/light_exit.wgsl"),
    ),
    ("ground.wgsl", include_str!("../../shaders/ground.wgsl")),
    ("shadow.wgsl", include_str!("../../shaders/shadow.wgsl")),
    (
        "object_shadow.wgsl",
        include_str!("../../shaders/object_shadow.wgsl"),
    ),
    ("casters.wgsl", include_str!("../../shaders/casters.wgsl")),
    ("caster.wgsl", include_str!("../../shaders/caster.wgsl")),
    ("tint.wgsl", include_str!("../../shaders/tint.wgsl")),
    (
        "opaque_light.wgsl",
        include_str!("../../shaders/opaque_light.wgsl"),
    ),
    (
        "opaque_texture.wgsl",
        include_str!("../../shaders/opaque_texture.wgsl"),
    ),
    (
        "mesh_trace.wgsl",
        include_str!("../../shaders/mesh_trace.wgsl"),
    ),
    (
        "mesh_trace_open.wgsl",
        include_str!("../../shaders/mesh_trace_open.wgsl"),
    ),
    (
        "trace_pairs.wgsl",
        include_str!("../../shaders/trace_pairs.wgsl"),
    ),
    (
        "table_search.wgsl",
        include_str!("../../shaders/table_search.wgsl"),
    ),
];

/// The pass shaders (the files with entry points) and their entry points.
pub const PASSES: &[(&str, &[&str])] = &[
    ("light.wgsl", &["vs_light", "fs_light"]),
    ("camera.wgsl", &["vs_camera", "fs_camera"]),
    ("gather.wgsl", &["cs_gather", "cs_gather_cells"]),
    ("tap_coverage.wgsl", &["cs_coverage"]),
    ("reflect.wgsl", &["cs_reflect"]),
    (
        "display.wgsl",
        &["vs_display", "fs_display", "fs_display_layer"],
    ),
    ("environment.wgsl", &["cs_environment"]),
    ("see_through.wgsl", &["cs_see_through"]),
    ("light_exit.wgsl", &["vs_light_exit", "fs_light_exit"]),
    ("ground.wgsl", &["cs_ground"]),
    ("shadow.wgsl", &["vs_shadow", "fs_shadow"]),
    ("caster.wgsl", &["cs_caster"]),
    ("tint.wgsl", &["cs_tint"]),
    ("trace_pairs.wgsl", &["cs_trace_pairs"]),
    (
        "table_search.wgsl",
        &[
            "cs_count_rows",
            "cs_write_rows",
            "cs_expand_pairs",
            "cs_check_add",
        ],
    ),
];

/// The text of a generated include, if `name` is one.
fn generated(name: &str) -> Option<String> {
    if name == "gpu_types.wgsl" {
        return Some(crate::model::gpu_data::wgsl_prelude());
    }
    crate::program::bindings::all_groups()
        .into_iter()
        .find(|g| g.include == name)
        .map(|g| g.wgsl())
}

fn source(name: &str) -> Option<std::borrow::Cow<'static, str>> {
    SOURCES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| std::borrow::Cow::Borrowed(*s))
        .or_else(|| generated(name).map(std::borrow::Cow::Owned))
}

/// Compiles shader `name` (includes resolved) on `device`.
pub(crate) fn create_module(device: &wgpu::Device, name: &str) -> Result<wgpu::ShaderModule> {
    let source = resolve(name)?;
    Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    }))
}

/// The text of shader `name` with its includes resolved.
pub fn resolve(name: &str) -> Result<String> {
    let mut seen = Vec::new();
    let mut out = String::new();
    expand(name, &mut seen, &mut out, 0)?;
    Ok(out)
}

fn expand(name: &str, seen: &mut Vec<String>, out: &mut String, depth: usize) -> Result<()> {
    let err = |message: String| RenderError::Shader {
        shader: name.to_string(),
        message,
    };
    if depth > 16 {
        return Err(err("includes nest deeper than 16 levels".into()));
    }
    let text = source(name).ok_or_else(|| err("no such shader file".into()))?;
    seen.push(name.to_string());
    for line in text.lines() {
        if let Some(rest) = line.trim().strip_prefix("#include") {
            let included = rest.trim().trim_matches('"');
            if !seen.iter().any(|s| s == included) {
                expand(included, seen, out, depth + 1)?;
            }
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(file: &str) -> (String, naga::Module) {
        let text = resolve(file).unwrap();
        let module = naga::front::wgsl::parse_str(&text)
            .unwrap_or_else(|e| panic!("{file}: {}", e.emit_to_string(&text)));
        (text, module)
    }

    #[test]
    fn every_entry_point_validates_with_naga() {
        for (file, entries) in PASSES {
            let (text, module) = parse(file);
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{file}: {}", e.emit_to_string(&text)));
            for entry in *entries {
                assert!(
                    module.entry_points.iter().any(|e| e.name == *entry),
                    "{file} lacks entry point {entry}"
                );
            }
            assert_eq!(
                module.entry_points.len(),
                entries.len(),
                "{file}: unlisted entry points"
            );
        }
    }

    /// naga's reflection of every pass shader agrees with the Rust layout of every uniform
    /// struct it declares: member names, offsets and sizes, and the struct's size.
    #[test]
    fn naga_layout_of_every_uniform_struct_matches_rust() {
        let mut checked = 0;
        for (file, _) in PASSES {
            let (_, module) = parse(file);
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).unwrap();
            for (name, rust_size, fields) in crate::model::gpu_data::struct_layouts() {
                let Some((handle, ty)) = module
                    .types
                    .iter()
                    .find(|(_, t)| t.name.as_deref() == Some(name))
                else {
                    continue;
                };
                let naga::TypeInner::Struct { members, span } = &ty.inner else {
                    panic!("{file}: {name} is not a struct");
                };
                assert_eq!(*span as usize, rust_size, "{file}: size of {name}");
                assert_eq!(layouter[handle].size as usize, rust_size, "{file}: {name}");
                assert_eq!(members.len(), fields.len(), "{file}: members of {name}");
                for (m, f) in members.iter().zip(&fields) {
                    assert_eq!(m.name.as_deref(), Some(f.name), "{file}: {name}");
                    assert_eq!(m.offset as usize, f.offset, "{file}: {name}.{}", f.name);
                    assert_eq!(
                        layouter[m.ty].size as usize, f.size,
                        "{file}: size of {name}.{}",
                        f.name
                    );
                }
                checked += 1;
            }
        }
        // Frame, Medium, Media, Grid, Lut, Scene in three passes; every struct in display;
        // Frame, Medium, Media in reflect.
        assert!(checked >= 6 * 3 + 7 + 3, "only {checked} struct checks");
    }

    /// `VertexIn` in shaders/common.wgsl has the locations and types of `GpuVertex::LAYOUT`.
    #[test]
    fn vertex_input_matches_the_vertex_buffer_layout() {
        let (_, module) = parse("camera.wgsl");
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("VertexIn"))
            .expect("VertexIn");
        let naga::TypeInner::Struct { members, .. } = &ty.inner else {
            panic!("VertexIn is not a struct");
        };
        let attributes = crate::model::gpu_data::GpuVertex::LAYOUT.attributes;
        assert_eq!(members.len(), attributes.len());
        for (m, a) in members.iter().zip(attributes) {
            let Some(naga::Binding::Location { location, .. }) = m.binding else {
                panic!("VertexIn.{:?} has no location", m.name);
            };
            assert_eq!(location, a.shader_location);
            let expected = match a.format {
                wgpu::VertexFormat::Float32x3 => naga::TypeInner::Vector {
                    size: naga::VectorSize::Tri,
                    scalar: naga::Scalar::F32,
                },
                wgpu::VertexFormat::Float32x2 => naga::TypeInner::Vector {
                    size: naga::VectorSize::Bi,
                    scalar: naga::Scalar::F32,
                },
                wgpu::VertexFormat::Uint32 => naga::TypeInner::Scalar(naga::Scalar::U32),
                f => panic!("unexpected vertex format {f:?}"),
            };
            assert_eq!(module.types[m.ty].inner, expected, "VertexIn.{:?}", m.name);
        }
    }

    /// Every global a pass shader binds is a row of the generated bind group tables.
    #[test]
    fn shader_bindings_come_from_the_tables() {
        let groups = crate::program::bindings::all_groups();
        for (file, _) in PASSES {
            let (_, module) = parse(file);
            for (_, var) in module.global_variables.iter() {
                let Some(rb) = &var.binding else { continue };
                let name = var.name.as_deref().unwrap_or("");
                let found = groups.iter().any(|g| {
                    g.group == rb.group
                        && g.bindings
                            .get(rb.binding as usize)
                            .is_some_and(|b| b.name == name)
                });
                assert!(
                    found,
                    "{file}: {name} at @group({}) @binding({})",
                    rb.group, rb.binding
                );
            }
        }
    }

    #[test]
    fn resolver_rejects_unknown_files_and_includes_once() {
        assert!(resolve("nope.wgsl").is_err());
        let light = resolve("light.wgsl").unwrap();
        assert_eq!(light.matches("struct Frame {").count(), 1);
        assert!(!light.contains("#include"));
    }
}

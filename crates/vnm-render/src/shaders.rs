//! The WGSL sources (embedded with `include_str!`) and the one include resolver used by the
//! renderer and by the naga validation test alike.
//!
//! A line `#include "name.wgsl"` is replaced by that file's text, once per shader (later
//! includes of the same file are dropped), recursively.

use crate::error::{RenderError, Result};

/// Every WGSL file, by name.
pub const SOURCES: &[(&str, &str)] = &[
    ("common.wgsl", include_str!("../../../shaders/common.wgsl")),
    (
        "surface_id.wgsl",
        include_str!("../../../shaders/surface_id.wgsl"),
    ),
    ("light.wgsl", include_str!("../../../shaders/light.wgsl")),
    ("camera.wgsl", include_str!("../../../shaders/camera.wgsl")),
    ("gather.wgsl", include_str!("../../../shaders/gather.wgsl")),
    (
        "display.wgsl",
        include_str!("../../../shaders/display.wgsl"),
    ),
];

/// The pass shaders (the files with entry points) and their entry points.
pub const PASSES: &[(&str, &[&str])] = &[
    ("light.wgsl", &["vs_light", "fs_light"]),
    ("camera.wgsl", &["vs_camera", "fs_camera"]),
    ("gather.wgsl", &["cs_gather"]),
    ("display.wgsl", &["vs_display", "fs_display"]),
];

fn source(name: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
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

    #[test]
    fn every_entry_point_validates_with_naga() {
        for (file, entries) in PASSES {
            let text = resolve(file).unwrap();
            let module = naga::front::wgsl::parse_str(&text)
                .unwrap_or_else(|e| panic!("{file}: {}", e.emit_to_string(&text)));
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

    #[test]
    fn resolver_rejects_unknown_files_and_includes_once() {
        assert!(resolve("nope.wgsl").is_err());
        let light = resolve("light.wgsl").unwrap();
        assert_eq!(light.matches("struct Frame {").count(), 1);
        assert!(!light.contains("#include"));
    }
}

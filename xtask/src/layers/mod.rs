//! The layer check: every crate's modules import only downward, in the order that
//! docs/ARCHITECTURE.md writes down, and no two modules import each other in a loop.
//!
//! The order is read from the fenced blocks of docs/ARCHITECTURE.md whose info string is
//! `layers <source folder>`; each line is `layer: the layers it may import` (a layer is a
//! top-level module of the crate, a file or a folder). The check reads every `.rs` file of the
//! folder and takes its imports from the text: paths after `crate::`, `super::` and `self::`
//! (brace groups included, in `use` items and in expressions), and `use child::…` of a module's
//! own children. Comments and string literals are skipped. It fails on
//! - an import of a layer the importing layer may not import,
//! - an import of a crate-root item that is not a module (import it from its module),
//! - a loop between modules (file modules; a module's parent and children count as others),
//! - a top-level module that no line of the block names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// One `layers` block: the source folder and, per layer, the layers it may import.
#[derive(Debug)]
pub(crate) struct LayerOrder {
    pub(crate) root: PathBuf,
    pub(crate) allowed: BTreeMap<String, BTreeSet<String>>,
}

/// A module path inside a crate (`["renderer", "frame"]`; empty for the crate root).
type ModPath = Vec<String>;

/// `cargo xtask layers`: checks every crate and prints what breaks the order.
pub(crate) fn run() -> Result<()> {
    let root = crate::workspace_root();
    let mut problems = Vec::new();
    let orders = read_orders(&root.join("docs/ARCHITECTURE.md"), &root)?;
    for order in &orders {
        problems.extend(check(order)?);
    }
    for p in &problems {
        println!("{p}");
    }
    if !problems.is_empty() {
        bail!("{} layer problems", problems.len());
    }
    println!(
        "layers: {} crates keep to docs/ARCHITECTURE.md",
        orders.len()
    );
    Ok(())
}

/// Reads the `layers` blocks of `architecture` (relative folders resolved from `workspace`).
pub(crate) fn read_orders(architecture: &Path, workspace: &Path) -> Result<Vec<LayerOrder>> {
    let text = std::fs::read_to_string(architecture)
        .with_context(|| format!("reading {}", architecture.display()))?;
    let mut orders = Vec::new();
    let mut current: Option<LayerOrder> = None;
    for (n, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if let Some(order) = current.as_mut() {
            if trimmed.starts_with("```") {
                orders.extend(current.take());
                continue;
            }
            let Some((layer, deps)) = trimmed.split_once(':') else {
                bail!(
                    "{}:{}: a layers line is `layer: layers it may import`, not {trimmed:?}",
                    architecture.display(),
                    n + 1
                );
            };
            let deps: BTreeSet<String> = deps.split_whitespace().map(String::from).collect();
            order.allowed.insert(layer.trim().to_string(), deps);
        } else if let Some(folder) = trimmed.strip_prefix("```layers ") {
            current = Some(LayerOrder {
                root: workspace.join(folder.trim()),
                allowed: BTreeMap::new(),
            });
        }
    }
    if current.is_some() {
        bail!("{}: an unclosed layers block", architecture.display());
    }
    if orders.is_empty() {
        bail!("{}: no ```layers block", architecture.display());
    }
    Ok(orders)
}

/// Every module of the crate under `root` with its source text.
fn modules(root: &Path) -> Result<BTreeMap<ModPath, String>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in
            std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path
                .strip_prefix(root)
                .expect("under root")
                .with_extension("");
            let mut parts: ModPath = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if parts.last().is_some_and(|p| p == "mod") {
                parts.pop();
            }
            if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
                parts.clear();
            }
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            out.insert(parts, text);
        }
    }
    Ok(out)
}

/// The source with comments and string and char literals blanked (lengths kept).
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(if b[i] == b'\n' { b'\n' } else { b' ' });
                    i += 1;
                }
            }
        } else if b[i] == b'"' || (b[i] == b'r' && matches!(b.get(i + 1), Some(b'"' | b'#'))) {
            i = skip_string(b, i, &mut out);
        } else if b[i] == b'\'' && is_char_literal(b, i) {
            i = blank_quoted(b, i, b'\'', &mut out);
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether the `'` at `i` opens a char literal (not a lifetime).
fn is_char_literal(b: &[u8], i: usize) -> bool {
    matches!(
        (b.get(i + 1), b.get(i + 2)),
        (Some(b'\\'), _) | (Some(_), Some(b'\''))
    )
}

/// Blanks the string literal at `i` (plain or raw) into `out`; the index after it.
fn skip_string(b: &[u8], i: usize, out: &mut Vec<u8>) -> usize {
    if b[i] == b'r' {
        let mut hashes = 0;
        let mut j = i + 1;
        while j < b.len() && b[j] == b'#' {
            hashes += 1;
            j += 1;
        }
        if b.get(j) != Some(&b'"') {
            out.push(b[i]);
            return i + 1;
        }
        let close: Vec<u8> = std::iter::once(b'"')
            .chain(std::iter::repeat_n(b'#', hashes))
            .collect();
        let end = b[j + 1..]
            .windows(close.len())
            .position(|w| w == close.as_slice())
            .map_or(b.len(), |p| j + 1 + p + close.len());
        out.extend(
            b[i..end]
                .iter()
                .map(|c| if *c == b'\n' { b'\n' } else { b' ' }),
        );
        return end;
    }
    blank_quoted(b, i, b'"', out)
}

/// Blanks the `quote`-delimited literal at `i` (escapes included, line breaks kept) into
/// `out`; the index after it.
fn blank_quoted(b: &[u8], mut i: usize, quote: u8, out: &mut Vec<u8>) -> usize {
    out.push(b' ');
    i += 1;
    while i < b.len() && b[i] != quote {
        if b[i] == b'\\' {
            out.push(b' ');
            i += 1;
        }
        if i < b.len() {
            out.push(if b[i] == b'\n' { b'\n' } else { b' ' });
            i += 1;
        }
    }
    out.push(b' ');
    i + 1
}

/// The identifier at the start of `s`.
fn ident(s: &str) -> Option<&str> {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    (end > 0 && !s.as_bytes()[0].is_ascii_digit()).then(|| &s[..end])
}

/// The paths written at `s` (after a `crate::`-like prefix): `a::b::C`, or each item of a
/// brace group `{a::b, c::{D, E}}`, as segments (a group's inner groups are cut at the brace).
fn paths_at(s: &str) -> Vec<Vec<String>> {
    let mut segments = Vec::new();
    let mut rest = s;
    loop {
        rest = rest.trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            let mut out = Vec::new();
            for item in top_level_items(group) {
                for mut tail in paths_at(item) {
                    let mut full = segments.clone();
                    full.append(&mut tail);
                    out.push(full);
                }
            }
            return out;
        }
        let Some(id) = ident(rest) else {
            return vec![segments];
        };
        segments.push(id.to_string());
        rest = &rest[id.len()..];
        match rest.trim_start().strip_prefix("::") {
            Some(r) => rest = r,
            None => return vec![segments],
        }
    }
}

/// The comma-separated items of a brace group's inside, up to its closing brace.
fn top_level_items(group: &str) -> Vec<&str> {
    let mut items = Vec::new();
    let (mut depth, mut start) = (0usize, 0usize);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(&group[start..i]);
                return items;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&group[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items
}

/// Whether the byte before `i` ends an identifier or a path (so `x::crate::` is not ours).
fn preceded_by_path(code: &str, i: usize) -> bool {
    code[..i]
        .chars()
        .next_back()
        .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':' || c == '$')
}

/// The inline modules (`mod name { … }`) of `code`: byte range of their body and name.
fn inline_modules(code: &str) -> Vec<(std::ops::Range<usize>, String)> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("mod ") {
        if preceded_by_path(code, i) {
            continue;
        }
        let rest = &code[i + 4..];
        let Some(name) = ident(rest.trim_start()) else {
            continue;
        };
        let after = rest.trim_start()[name.len()..].trim_start();
        if !after.starts_with('{') {
            continue;
        }
        let open = code.len() - after.len();
        let mut depth = 0usize;
        for (j, c) in code[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        out.push((open..open + j, name.to_string()));
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The module that code at byte `at` of file module `file` is in (inside its inline modules).
fn module_at(file: &ModPath, inline: &[(std::ops::Range<usize>, String)], at: usize) -> ModPath {
    let mut m = file.clone();
    m.extend(
        inline
            .iter()
            .filter(|(r, _)| r.contains(&at))
            .map(|(_, n)| n.clone()),
    );
    m
}

/// The paths file module `from` imports in `code`, resolved from the crate root
/// (`["model", "view", "camera_ray"]`; paths inside its inline modules, such as `mod tests`,
/// relative to those).
fn imports_of(from: &ModPath, code: &str, children: &BTreeSet<String>) -> Vec<ModPath> {
    let inline = inline_modules(code);
    let mut out = Vec::new();
    for prefix in ["crate::", "super::", "self::"] {
        for (i, _) in code.match_indices(prefix) {
            if preceded_by_path(code, i) {
                continue;
            }
            let here = module_at(from, &inline, i);
            let mut base = match prefix {
                "crate::" => Vec::new(),
                "super::" => here[..here.len().saturating_sub(1)].to_vec(),
                _ => here,
            };
            let mut rest = &code[i + prefix.len()..];
            // `super::super::x`
            while let Some(r) = rest.strip_prefix("super::") {
                base.pop();
                rest = r;
            }
            for tail in paths_at(rest) {
                out.push([base.as_slice(), &tail].concat());
            }
        }
    }
    // `use child::…` (2018 paths relative to the module).
    for (i, _) in code.match_indices("use ") {
        if preceded_by_path(code, i) {
            continue;
        }
        let rest = &code[i + 4..];
        if let Some(id) = ident(rest.trim_start()) {
            if children.contains(id) {
                for tail in paths_at(rest) {
                    out.push([from.as_slice(), &tail].concat());
                }
            }
        }
    }
    out
}

/// The module an import reaches: its path's longest prefix that is a module.
fn target_module(path: &[String], mods: &BTreeMap<ModPath, String>) -> ModPath {
    (0..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| mods.contains_key(p))
        .unwrap_or_default()
}

/// Checks one crate against its order; every violation as a line.
pub(crate) fn check(order: &LayerOrder) -> Result<Vec<String>> {
    let mods = modules(&order.root)?;
    let mut problems = Vec::new();
    let top: BTreeSet<&str> = mods
        .keys()
        .filter_map(|m| m.first())
        .map(String::as_str)
        .collect();
    for layer in &top {
        if !order.allowed.contains_key(*layer) {
            problems.push(format!(
                "module `{layer}` of {} is in no layer of docs/ARCHITECTURE.md",
                order.root.display()
            ));
        }
    }
    let mut edges: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    for (from, text) in &mods {
        let children: BTreeSet<String> = mods
            .keys()
            .filter(|m| m.len() == from.len() + 1 && m.starts_with(from))
            .map(|m| m[from.len()].clone())
            .collect();
        let code = code_only(text);
        for path in imports_of(from, &code, &children) {
            let to = target_module(&path, &mods);
            let shown = format!("{} uses crate::{}", display(from), path.join("::"));
            if to.is_empty() {
                if from.is_empty() || path.is_empty() {
                    continue;
                }
                problems.push(format!(
                    "{shown}: `{}` is a crate-root item; import it from its module",
                    path[0]
                ));
                continue;
            }
            let (Some(src), Some(dst)) = (from.first(), to.first()) else {
                continue;
            };
            if src != dst && !order.allowed.get(src).is_some_and(|a| a.contains(dst)) {
                problems.push(format!(
                    "{shown}: layer `{src}` imports layer `{dst}`, against docs/ARCHITECTURE.md"
                ));
            }
            if to != *from {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    for cycle in cycles(&edges) {
        let names: Vec<String> = cycle.iter().map(display).collect();
        problems.push(format!("import loop: {}", names.join(" -> ")));
    }
    Ok(problems)
}

/// `crate` or `a::b`.
fn display(m: &ModPath) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

/// The strongly connected components of more than one module (Tarjan), each in a stable order.
fn cycles(edges: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    struct State<'a> {
        edges: &'a BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<&'a ModPath, usize>,
        low: BTreeMap<&'a ModPath, usize>,
        stack: Vec<&'a ModPath>,
        on_stack: BTreeSet<&'a ModPath>,
        out: Vec<Vec<ModPath>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a ModPath) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        if let Some(next) = s.edges.get(v) {
            for w in next {
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let lw = s.low[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if s.on_stack.contains(w) {
                    let iw = s.index[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

#[cfg(test)]
mod tests;

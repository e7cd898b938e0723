//! The layer check on the workspace and on small crates planted with each kind of problem.

use super::*;

/// The workspace's crates keep to docs/ARCHITECTURE.md.
#[test]
fn every_crate_imports_only_downward_and_without_loops() {
    let root = crate::workspace_root();
    let orders = read_orders(&root.join("docs/ARCHITECTURE.md"), &root).unwrap();
    assert!(
        orders.len() >= 3,
        "vnm-render, vnm-bake and the vnm crate: {orders:?}"
    );
    let mut problems = Vec::new();
    for order in &orders {
        problems.extend(check(order).unwrap());
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// A small crate on disk: `files` as (relative path, text).
fn crate_with(files: &[(&str, &str)]) -> tempdir::Dir {
    let dir = tempdir::Dir::new();
    for (path, text) in files {
        let p = dir.0.join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

/// A throwaway folder (xtask has no tempfile dependency).
mod tempdir {
    pub(super) struct Dir(pub(super) std::path::PathBuf);
    impl Dir {
        pub(super) fn new() -> Self {
            use std::sync::atomic::{AtomicU32, Ordering};
            static N: AtomicU32 = AtomicU32::new(0);
            let n = N.fetch_add(1, Ordering::Relaxed);
            let p = std::env::temp_dir().join(format!("vnm-layers-{}-{n}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            Self(p)
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

fn order(root: &Path, lines: &[(&str, &[&str])]) -> LayerOrder {
    LayerOrder {
        root: root.to_path_buf(),
        allowed: lines
            .iter()
            .map(|(l, d)| (l.to_string(), d.iter().map(|s| s.to_string()).collect()))
            .collect(),
    }
}

#[test]
fn a_planted_back_import_and_a_loop_fail() {
    let dir = crate_with(&[
        ("lib.rs", "mod low;\nmod high;\npub const ROOT: u32 = 1;\n"),
        (
            "low/mod.rs",
            "mod a;\nmod b;\n// crate::high in a comment is no import\nconst S: &str = \"crate::high\";\n",
        ),
        ("low/a.rs", "use super::b::B;\npub(crate) struct A;\n"),
        ("low/b.rs", "use crate::low::{a::A, self};\nuse crate::high::H;\nfn f() -> u32 { crate::ROOT }\n"),
        ("high.rs", "use crate::low::a::A;\npub(crate) struct H;\n"),
    ]);
    let problems = check(&order(&dir.0, &[("low", &[]), ("high", &["low"])])).unwrap();
    let text = problems.join("\n");
    assert!(text.contains("layer `low` imports layer `high`"), "{text}");
    assert!(text.contains("`ROOT` is a crate-root item"), "{text}");
    assert!(
        text.contains("import loop: high -> low::a -> low::b"),
        "{text}"
    );
    assert!(!text.contains("comment"), "{text}");
    assert_eq!(problems.len(), 3, "{text}");
}

#[test]
fn downward_imports_pass_and_an_unlisted_module_fails() {
    let dir = crate_with(&[
        (
            "lib.rs",
            "mod low;\nmod high;\nmod stray;\npub use high::H;\n",
        ),
        ("low.rs", "pub(crate) struct L;\n"),
        ("high.rs", "use crate::low::L;\npub struct H(L);\n"),
        ("stray.rs", "\n"),
    ]);
    let problems = check(&order(&dir.0, &[("low", &[]), ("high", &["low"])])).unwrap();
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("module `stray`"), "{problems:?}");
}

#[test]
fn super_in_an_inline_module_is_the_file_and_dollar_crate_is_no_import() {
    let from: ModPath = vec!["a".into()];
    let code = "macro_rules! m { () => { $crate::X } }\nmod tests {\n    use super::f;\n}\n";
    let got = imports_of(&from, code, &BTreeSet::new());
    assert_eq!(got, vec![vec!["a".to_string(), "f".to_string()]]);
}

#[test]
fn brace_groups_and_super_paths_resolve() {
    let from: ModPath = vec!["a".into(), "b".into()];
    let code = "use super::{c::D, e::{F, G}};\nlet x = crate::h::i(1);";
    let got = imports_of(&from, code, &BTreeSet::new());
    let want: Vec<ModPath> = [
        vec!["h", "i"],
        vec!["a", "c", "D"],
        vec!["a", "e", "F"],
        vec!["a", "e", "G"],
    ]
    .iter()
    .map(|p| p.iter().map(|s| s.to_string()).collect())
    .collect();
    assert_eq!(got, want);
}

//! Project tasks: `cargo xtask test [--lint] [ARGS]`, `cargo xtask layers`, `cargo xtask assets`.

#[cfg(feature = "assets")]
mod assets;
mod layers;
mod libtest;
mod setup;
mod test;

use std::path::PathBuf;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("test") => test::run(&args[1..]),
        #[cfg(feature = "assets")]
        Some("assets") => assets::generate(&workspace_root().join("assets")),
        #[cfg(not(feature = "assets"))]
        Some("assets") => Err(anyhow::anyhow!(
            "the asset generator is behind xtask's `assets` feature: \
             cargo run --release -p xtask --features assets -- assets"
        )),
        Some("layers") => layers::run(),
        _ => {
            eprintln!(
                "usage: cargo xtask <task>\n\n  test [--lint] [ARGS]  install what the tests need (as root), then fmt check, every test\n               with its time (release profile: what `cargo run --release` built is reused),\n               the doc tests; --lint adds clippy -D warnings after them (CI does);\n               ARGS (a name filter, libtest flags) go to every test binary\n  layers       check that every crate imports only downward (docs/ARCHITECTURE.md)\n  assets       regenerate the bundled scenes in assets/"
            );
            return std::process::ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The workspace root (the parent of xtask/).
pub(crate) fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."))
}

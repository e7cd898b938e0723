//! Project tasks: `cargo xtask test [ARGS]`, `cargo xtask assets`.

mod assets;
mod libtest;
mod setup;
mod test;

use std::path::PathBuf;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("test") => test::run(&args[1..]),
        Some("assets") => assets::generate(&workspace_root().join("assets")),
        _ => {
            eprintln!(
                "usage: cargo xtask <task>\n\n  test [ARGS]  install what the tests need (as root), then fmt check, clippy -D warnings,\n               every test with its time, the doc tests; ARGS (a name filter, libtest flags)\n               go to every test binary\n  assets       regenerate the bundled scenes in assets/"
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

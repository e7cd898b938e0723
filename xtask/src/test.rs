//! `cargo xtask test [--lint]`: set the machine up (see [`crate::setup`]), then check
//! formatting, run every test binary with per-test times, run the doc tests, with `--lint` run
//! clippy and rustdoc with warnings denied, and print the slowest tests and the totals.
//!
//! Everything builds in the release profile, so that after `cargo run --release` the tests
//! compile only the workspace's own crates and test binaries (the dependencies are the ones the
//! viewer's build made). Clippy is a check build of its own (cargo keeps check metadata apart
//! from built libraries), so it runs only when asked: CI asks (`.ci/run`), and it runs last, on
//! the release profile, after the tests have reported.
//!
//! Stable libtest prints no per-test times, so the test binaries are built with
//! `cargo test --no-run` and run here with `RUSTC_BOOTSTRAP=1` (read by libtest at run time to
//! allow `-Z unstable-options --format json --report-time`; set on the test processes only, so it
//! never reaches a compiler).

use std::ffi::OsString;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::Instant;

use anyhow::{bail, Context, Result};

use crate::libtest::{self, BinaryRun, Tally, TestBinary};

/// libtest's flags for one JSON event per line, with each test's execution time.
const LIBTEST_JSON: [&str; 5] = [
    "-Z",
    "unstable-options",
    "--format",
    "json",
    "--report-time",
];
/// libtest's exit code when some test failed.
const LIBTEST_FAILED: i32 = 101;
/// How many of the slowest tests are listed at the end.
const SLOWEST: usize = 10;

/// The docs step (with `--lint`, warnings denied): every crate's API docs, links resolved.
const DOCS: [&str; 5] = ["doc", "--release", "--workspace", "--no-deps", "--quiet"];

/// The feature that builds xtask's asset generator with the workspace, so its tests run too.
const XTASK_ASSETS: &str = "xtask/assets";

/// The clippy step: every target of the workspace, warnings denied, on the tests' profile.
const CLIPPY: [&str; 9] = [
    "clippy",
    "--release",
    "--workspace",
    "--all-targets",
    "--features",
    XTASK_ASSETS,
    "--",
    "-D",
    "warnings",
];

/// Runs the whole task. `args`: `--lint` (clippy after the tests), then a test name filter or
/// libtest flags for every test binary.
pub(crate) fn run(args: &[String]) -> Result<()> {
    let started = Instant::now();
    let lint = args.iter().any(|a| a == "--lint");
    let extra: Vec<String> = args.iter().filter(|a| *a != "--lint").cloned().collect();
    let extra = extra.as_slice();
    crate::setup::ensure_prerequisites()?;
    let runtime = RuntimeDir::create()?;
    let cargo = Cargo::new(crate::workspace_root(), runtime.path().to_path_buf());
    cargo.step("format", &["fmt", "--all", "--", "--check"])?;
    let binaries = cargo.build_tests()?;
    println!("xtask test: running {} test binaries", binaries.len());
    let width = binaries.iter().map(|b| b.name.len()).max().unwrap_or(0);
    let runs: Vec<BinaryRun> = binaries
        .iter()
        .map(|b| run_and_report(b, extra, runtime.path(), width))
        .collect();
    let mut doc_args = vec![
        "test",
        "--release",
        "--workspace",
        "--features",
        XTASK_ASSETS,
        "--doc",
    ];
    if !extra.is_empty() {
        doc_args.push("--");
        doc_args.extend(extra.iter().map(String::as_str));
    }
    let docs_ok = cargo.step_ok("doc tests", &doc_args)?;
    let lint_ok = if lint {
        let clippy = cargo.step_ok("clippy", &CLIPPY)?;
        let docs = cargo.step_ok_with_env("docs", &DOCS, ("RUSTDOCFLAGS", "-D warnings"))?;
        Some(clippy && docs)
    } else {
        println!(
            "xtask test: clippy not run (`cargo xtask test --lint` runs it after the tests; CI does)"
        );
        None
    };
    summarize(&runs, docs_ok, lint_ok, started)
}

/// Prints the slowest tests, what failed and the totals; an error when anything failed
/// (`lint_ok`: clippy's verdict, `None` when it did not run).
fn summarize(
    runs: &[BinaryRun],
    docs_ok: bool,
    lint_ok: Option<bool>,
    started: Instant,
) -> Result<()> {
    print_slowest(runs);
    let mut total = Tally::default();
    let mut failed = Vec::new();
    for run in runs {
        total.merge(run.tally());
        failed.extend(run.failures().map(|r| format!("{} {}", run.name, r.name)));
        if let Some(why) = &run.crash {
            // A crash counts as one failed test, so the totals never read "0 failed" after one.
            total.failed += 1;
            failed.push(format!("{} crashed: {why}", run.name));
        }
    }
    if !docs_ok {
        total.failed += 1;
        failed.push("the doc tests (cargo test --release --workspace --doc)".into());
    }
    if lint_ok == Some(false) {
        total.failed += 1;
        failed.push(format!(
            "the lints (cargo {}; RUSTDOCFLAGS=\"-D warnings\" cargo {})",
            CLIPPY.join(" "),
            DOCS.join(" ")
        ));
    }
    if !failed.is_empty() {
        println!("\nfailed:");
        for f in &failed {
            println!("  {f}");
        }
    }
    println!(
        "\nxtask test: finished in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    println!("{total}");
    println!(
        "{}",
        total.libtest_line(total.failed == 0, started.elapsed().as_secs_f64())
    );
    if total.failed > 0 {
        bail!("{} failed", plural(total.failed, "test"));
    }
    Ok(())
}

/// Prints the [`SLOWEST`] slowest tests: seconds, binary, test.
fn print_slowest(runs: &[BinaryRun]) {
    let top = libtest::slowest(runs, SLOWEST);
    if top.is_empty() {
        return;
    }
    let width = top.iter().map(|t| t.binary.len()).max().unwrap_or(0);
    println!("\nslowest tests:");
    for t in top {
        println!("  {:>8.2} s  {:<width$}  {}", t.secs, t.binary, t.test);
    }
}

/// `1 test`, `2 tests`.
fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// Runs one test binary and prints its progress line, then whatever explains a failure.
fn run_and_report(bin: &TestBinary, extra: &[String], runtime: &Path, width: usize) -> BinaryRun {
    print!("  {:<width$}  ", bin.name);
    // Progress output only: a failed flush loses nothing the summary needs.
    let _ = std::io::stdout().flush();
    let run = run_binary(bin, extra, runtime);
    let verdict = if run.crash.is_some() {
        "CRASHED"
    } else if run.ok() {
        "ok"
    } else {
        "FAILED"
    };
    println!("{verdict:<7}  {}  {:.1} s", run.tally(), run.secs);
    println!("    {}", run.tally().libtest_line(run.ok(), run.secs));
    if !run.ok() {
        print_failure(&run);
    }
    run
}

/// Prints the output of a binary's failed tests, and why it crashed.
fn print_failure(run: &BinaryRun) {
    for r in run.failures() {
        println!("---- {} {} ----", run.name, r.name);
        println!(
            "{}",
            r.stdout.as_deref().unwrap_or("(no output)").trim_end()
        );
    }
    if let Some(why) = &run.crash {
        println!("---- {} crashed: {why} ----", run.name);
        if !run.running.is_empty() {
            let names: Vec<&str> = run.running.iter().map(String::as_str).collect();
            println!("still running: {}", names.join(", "));
        }
    }
    if !run.other_output.trim().is_empty() {
        println!("---- {} other output ----", run.name);
        println!("{}", run.other_output.trim_end());
    }
}

/// Runs one test binary to the end and records what it reported.
fn run_binary(bin: &TestBinary, extra: &[String], runtime: &Path) -> BinaryRun {
    let start = Instant::now();
    let mut run = BinaryRun::new(&bin.name);
    match stream(bin, extra, runtime, &mut run) {
        Ok(status) if !status.success() && run.tally().failed == 0 => {
            run.crash = Some(format!(
                "exited with {status} without reporting a failed test"
            ));
        }
        // libtest exits with 101 after failed tests; anything else (a signal) is a crash too.
        Ok(status) if !status.success() && status.code() != Some(LIBTEST_FAILED) => {
            run.crash = Some(format!("exited with {status}"));
        }
        Ok(_) => {}
        Err(e) => run.crash = Some(format!("{e:#}")),
    }
    run.secs = start.elapsed().as_secs_f64();
    run
}

/// Starts the binary as cargo would (from its package's directory), feeds its stdout line by
/// line into `run` and collects its stderr; returns how it exited.
fn stream(
    bin: &TestBinary,
    extra: &[String],
    runtime: &Path,
    run: &mut BinaryRun,
) -> Result<ExitStatus> {
    let mut command = Command::new(&bin.executable);
    command
        .args(LIBTEST_JSON)
        .args(extra)
        .current_dir(&bin.manifest_dir)
        .env("RUSTC_BOOTSTRAP", "1")
        .env("XDG_RUNTIME_DIR", runtime)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cargo_run_env(&mut command, bin);
    let mut child = command
        .spawn()
        .with_context(|| format!("starting {}", bin.executable.display()))?;
    let stderr = child.stderr.take().context("no stderr pipe")?;
    let stderr_reader = std::thread::spawn(move || read_lossy(stderr));
    let stdout = child.stdout.take().context("no stdout pipe")?;
    let mut read_error = None;
    for line in BufReader::new(stdout).split(b'\n') {
        match line {
            Ok(bytes) => run.feed(&String::from_utf8_lossy(&bytes)),
            Err(e) => {
                read_error = Some(e);
                // Without its stdout the binary's results are lost: stop it rather than wait.
                let _ = child.kill();
                break;
            }
        }
    }
    let status = child
        .wait()
        .with_context(|| format!("waiting for {}", bin.name))?;
    run.other_output
        .push_str(&stderr_reader.join().unwrap_or_default());
    match read_error {
        Some(e) => Err(e).context("reading the test binary's output"),
        None => Ok(status),
    }
}

/// Everything a pipe gives until it closes, as text (empty when reading fails).
fn read_lossy(mut pipe: impl Read) -> String {
    let mut bytes = Vec::new();
    let _ = pipe.read_to_end(&mut bytes);
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The package variables `cargo test` gives a test process: the test's manifest, and none of
/// xtask's own (`cargo run` set them for this process).
fn cargo_run_env(command: &mut Command, bin: &TestBinary) {
    let ours = [
        "CARGO_CRATE_NAME",
        "CARGO_BIN_NAME",
        "CARGO_PRIMARY_PACKAGE",
    ];
    for (key, _) in std::env::vars_os() {
        let key_str = key.to_string_lossy();
        if key_str.starts_with("CARGO_PKG_") || ours.contains(&key_str.as_ref()) {
            command.env_remove(&key);
        }
    }
    command
        .env("CARGO_MANIFEST_DIR", &bin.manifest_dir)
        .env("CARGO_MANIFEST_PATH", &bin.manifest_path);
}

/// Runs cargo in the workspace root with the private runtime directory.
struct Cargo {
    program: OsString,
    root: PathBuf,
    runtime_dir: PathBuf,
}

impl Cargo {
    /// Cargo as `$CARGO` (the one that runs xtask), else `cargo` on `PATH`.
    fn new(root: PathBuf, runtime_dir: PathBuf) -> Self {
        let program = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        Self {
            program,
            root,
            runtime_dir,
        }
    }

    /// `cargo <args>`, ready to run.
    fn command(&self, args: &[&str]) -> Command {
        let mut command = Command::new(&self.program);
        command
            .args(args)
            .current_dir(&self.root)
            .env("XDG_RUNTIME_DIR", &self.runtime_dir);
        command
    }

    /// Runs one step with its output on the terminal; whether it succeeded.
    fn step_ok(&self, name: &str, args: &[&str]) -> Result<bool> {
        eprintln!("xtask test: {name}: cargo {}", args.join(" "));
        run_status(self.command(args), args)
    }

    /// [`Self::step_ok`] with one more environment variable.
    fn step_ok_with_env(
        &self,
        name: &str,
        args: &[&str],
        (key, value): (&str, &str),
    ) -> Result<bool> {
        eprintln!(
            "xtask test: {name}: {key}={value:?} cargo {}",
            args.join(" ")
        );
        let mut command = self.command(args);
        command.env(key, value);
        run_status(command, args)
    }

    /// Runs one step that must succeed.
    fn step(&self, name: &str, args: &[&str]) -> Result<()> {
        if !self.step_ok(name, args)? {
            bail!("{name} failed (cargo {})", args.join(" "));
        }
        Ok(())
    }

    /// Builds every test target of the workspace and lists the executables.
    fn build_tests(&self) -> Result<Vec<TestBinary>> {
        // Like `--message-format=json`, with compiler diagnostics rendered on stderr by cargo.
        let args = [
            "test",
            "--release",
            "--workspace",
            "--features",
            XTASK_ASSETS,
            "--no-run",
            "--message-format=json-render-diagnostics",
        ];
        eprintln!("xtask test: build tests: cargo {}", args.join(" "));
        let out = self
            .command(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .output()
            .with_context(|| format!("running cargo {}", args.join(" ")))?;
        if !out.status.success() {
            bail!("building the tests failed ({})", out.status);
        }
        let binaries = libtest::test_binaries(&String::from_utf8_lossy(&out.stdout));
        if binaries.is_empty() {
            bail!("cargo built no test executables");
        }
        Ok(binaries)
    }
}

/// Runs `command` (cargo `args`) with its output on the terminal; whether it succeeded.
fn run_status(mut command: Command, args: &[&str]) -> Result<bool> {
    let status = command
        .status()
        .with_context(|| format!("running cargo {}", args.join(" ")))?;
    Ok(status.success())
}

/// A private (0700) `XDG_RUNTIME_DIR` for the children, removed when dropped.
struct RuntimeDir(PathBuf);

impl RuntimeDir {
    /// Creates a fresh directory under the system's temporary directory.
    fn create() -> Result<Self> {
        let path = std::env::temp_dir().join(format!("vnm-xdg-{}", std::process::id()));
        // A stale one from an earlier process with the same id is ours to replace.
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir(&path).with_context(|| format!("creating {}", path.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o700))
                .with_context(|| format!("making {} private", path.display()))?;
        }
        Ok(Self(path))
    }

    /// The directory.
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

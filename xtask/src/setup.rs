//! What the tests need from outside cargo, and installing it: Mesa's lavapipe (a software Vulkan
//! adapter), Xvfb (tests/e2e/app_screenshot.rs runs the desktop app under `xvfb-run` when no display
//! is set), the X11 client libraries that winit loads at run time for that app, and python3 with
//! numpy and safetensors (tests/e2e/format_doc.rs runs the Python example of docs/FORMAT.md).
//! As root it also tries to install the `mitsuba` package (Mitsuba 3, for the comparison of the
//! see-through term in tests/e2e/bench_smoke.rs, which is skipped with a message without it); a
//! failure there is a warning, not an error.
//!
//! As root, what is missing is installed with apt-get and pip; otherwise the task fails with the
//! commands to run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use anyhow::{bail, Context, Result};

/// The Python modules the example of docs/FORMAT.md imports.
const PYTHON_MODULES: [&str; 2] = ["numpy", "safetensors"];
/// The Python package the Mitsuba comparison needs; installed when we can, not required.
const OPTIONAL_PYTHON_MODULE: &str = "mitsuba";
/// pip's flags for a quiet, unattended install.
const PIP_QUIET: [&str; 2] = ["--quiet", "--disable-pip-version-check"];

/// A Debian package and the files by which we know it is installed.
struct SystemPackage {
    name: &'static str,
    /// What the tests use it for (printed when it is installed).
    purpose: &'static str,
    /// Absolute paths, or bare names looked up on `PATH`.
    provides: Vec<PathBuf>,
}

impl SystemPackage {
    /// True when every file it provides is there.
    fn present(&self) -> bool {
        self.provides.iter().all(|p| exists(p))
    }
}

/// Makes sure every prerequisite is there, installing what is missing when we are root.
pub(crate) fn ensure_prerequisites() -> Result<()> {
    let missing: Vec<SystemPackage> = system_packages()
        .into_iter()
        .filter(|p| !p.present())
        .collect();
    let python_ok = python_has_modules();
    let optional_ok = python_imports(OPTIONAL_PYTHON_MODULE);
    if missing.is_empty() && python_ok && (optional_ok || !is_root()) {
        return Ok(());
    }
    if !is_root() {
        bail!("{}", not_root_message(&missing, python_ok));
    }
    let mut apt = Apt::default();
    for package in &missing {
        eprintln!(
            "xtask test: installing {} ({})",
            package.name, package.purpose
        );
        apt.install(package.name)?;
        if !package.present() {
            bail!(
                "{} was installed but {} is still missing",
                package.name,
                describe(&package.provides)
            );
        }
    }
    if !python_ok {
        install_python_modules(&mut apt)?;
    }
    if !optional_ok {
        install_optional_module();
    }
    Ok(())
}

/// Tries to install [`OPTIONAL_PYTHON_MODULE`] with pip; says so when it cannot.
fn install_optional_module() {
    eprintln!(
        "xtask test: installing {OPTIONAL_PYTHON_MODULE} (the Mitsuba comparison): python3 -m \
         pip install {OPTIONAL_PYTHON_MODULE}"
    );
    let installed = [&[][..], &["--break-system-packages"][..]]
        .iter()
        .any(|extra| {
            pip_install(extra, &[OPTIONAL_PYTHON_MODULE]).is_ok_and(|o| o.status.success())
        });
    if !installed || !python_imports(OPTIONAL_PYTHON_MODULE) {
        eprintln!(
            "xtask test: warning: {OPTIONAL_PYTHON_MODULE} could not be installed; the Mitsuba \
             comparison will be skipped"
        );
    }
}

/// True when `python3` imports `module` (or a comma-separated list of them).
fn python_imports(module: &str) -> bool {
    succeeds(Command::new("python3").args(["-c", &format!("import {module}")]))
}

/// The Debian packages the tests need on this machine.
fn system_packages() -> Vec<SystemPackage> {
    let mut packages = vec![SystemPackage {
        name: "mesa-vulkan-drivers",
        purpose: "Mesa lavapipe, the software Vulkan adapter",
        provides: vec![lavapipe_icd()],
    }];
    // With a display the app test opens its window there and needs no Xvfb.
    if std::env::var_os("DISPLAY").is_none() {
        packages.push(SystemPackage {
            name: "xvfb",
            purpose: "a virtual X display for tests/e2e/app_screenshot.rs",
            provides: vec!["Xvfb".into(), "xvfb-run".into()],
        });
    }
    // winit dlopens these for the app's window; neither Mesa nor Xvfb depends on them.
    for (name, library) in [
        ("libxcursor1", "libXcursor.so.1"),
        ("libxi6", "libXi.so.6"),
        ("libxkbcommon-x11-0", "libxkbcommon-x11.so.0"),
    ] {
        packages.push(SystemPackage {
            name,
            purpose: "an X11 library the desktop app loads (tests/e2e/app_screenshot.rs)",
            provides: vec![multiarch_lib(library)],
        });
    }
    packages
}

/// Where Debian puts a shared library for this architecture.
fn multiarch_lib(file: &str) -> PathBuf {
    PathBuf::from(format!(
        "/usr/lib/{}-linux-gnu/{file}",
        std::env::consts::ARCH
    ))
}

/// The Vulkan ICD that Mesa's lavapipe installs on Debian for this architecture.
fn lavapipe_icd() -> PathBuf {
    PathBuf::from(format!(
        "/usr/share/vulkan/icd.d/lvp_icd.{}.json",
        std::env::consts::ARCH
    ))
}

/// True when `path` exists: an absolute path as is, a bare name anywhere on `PATH`.
fn exists(path: &Path) -> bool {
    if path.is_absolute() {
        return path.exists();
    }
    std::env::var_os("PATH")
        .map(|dirs| std::env::split_paths(&dirs).any(|d| d.join(path).is_file()))
        .unwrap_or(false)
}

/// The paths as one comma-separated list, for messages.
fn describe(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// True when this process runs as root (by `id -u`; false when that cannot be run).
fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

/// What is missing and the commands that install it, for a user who is not root.
fn not_root_message(missing: &[SystemPackage], python_ok: bool) -> String {
    let mut what = Vec::new();
    let mut commands = Vec::new();
    if !missing.is_empty() {
        let names: Vec<&str> = missing.iter().map(|p| p.name).collect();
        for p in missing {
            what.push(format!(
                "{} ({}: {})",
                p.name,
                p.purpose,
                describe(&p.provides)
            ));
        }
        commands.push(format!("sudo apt-get install -y {}", names.join(" ")));
    }
    if !python_ok {
        what.push(format!(
            "python3 with {} (tests/e2e/format_doc.rs)",
            PYTHON_MODULES.join(" and ")
        ));
        commands.push(format!(
            "python3 -m pip install {}",
            PYTHON_MODULES.join(" ")
        ));
    }
    format!(
        "the tests need what is not installed here:\n  {}\nrun `cargo xtask test` as root to install it, or install it with:\n  {}",
        what.join("\n  "),
        commands.join("\n  ")
    )
}

/// True when `python3` imports every module in [`PYTHON_MODULES`].
fn python_has_modules() -> bool {
    python_imports(&PYTHON_MODULES.join(", "))
}

/// Installs numpy and safetensors with pip (and pip itself with apt when python3 lacks it).
fn install_python_modules(apt: &mut Apt) -> Result<()> {
    if !succeeds(Command::new("python3").args(["-m", "pip", "--version"])) {
        eprintln!("xtask test: installing python3-pip (python3 has no pip module)");
        apt.install("python3-pip")?;
    }
    eprintln!(
        "xtask test: installing {} (tests/e2e/format_doc.rs): python3 -m pip install {}",
        PYTHON_MODULES.join(" and "),
        PYTHON_MODULES.join(" ")
    );
    let first = pip_install(&[], &PYTHON_MODULES)?;
    if !first.status.success() {
        if !output_text(&first).contains("externally-managed-environment") {
            bail!("pip could not install them:\n{}", output_text(&first));
        }
        eprintln!("xtask test: the system Python is externally managed; retrying with --break-system-packages");
        let second = pip_install(&["--break-system-packages"], &PYTHON_MODULES)?;
        if !second.status.success() {
            bail!("pip could not install them:\n{}", output_text(&second));
        }
    }
    if !python_has_modules() {
        bail!(
            "pip installed {} but python3 still cannot import them",
            PYTHON_MODULES.join(" and ")
        );
    }
    Ok(())
}

/// Runs `python3 -m pip install --quiet ... MODULES`, capturing its output.
fn pip_install(extra: &[&str], modules: &[&str]) -> Result<Output> {
    Command::new("python3")
        .args(["-m", "pip", "install"])
        .args(PIP_QUIET)
        .args(extra)
        .args(modules)
        .output()
        .context("running python3 -m pip install")
}

/// apt-get, which refreshes its package lists once before the first install.
#[derive(Default)]
struct Apt {
    updated: bool,
}

impl Apt {
    /// Installs one package, quietly; its output is shown only when it fails.
    fn install(&mut self, package: &str) -> Result<()> {
        if !self.updated {
            apt_get(&["update", "-qq"])?;
            self.updated = true;
        }
        apt_get(&["install", "-y", "-qq", package])
    }
}

/// Runs `apt-get <args>` non-interactively and fails with its output when it fails.
fn apt_get(args: &[&str]) -> Result<()> {
    let command = format!("apt-get {}", args.join(" "));
    let out = Command::new("apt-get")
        .args(args)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .output()
        .with_context(|| format!("running {command}"))?;
    if !out.status.success() {
        bail!("{command} failed ({}):\n{}", out.status, output_text(&out));
    }
    Ok(())
}

/// A process's stdout and stderr, as text.
fn output_text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// True when the command runs and exits 0; its output is discarded.
fn succeeds(command: &mut Command) -> bool {
    command
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_for_a_user_names_the_exact_commands() {
        let missing = [SystemPackage {
            name: "xvfb",
            purpose: "a display",
            provides: vec!["Xvfb".into()],
        }];
        let text = not_root_message(&missing, false);
        assert!(
            text.contains("\n  sudo apt-get install -y xvfb\n"),
            "{text}"
        );
        assert!(
            text.ends_with("\n  python3 -m pip install numpy safetensors"),
            "{text}"
        );
        let text = not_root_message(&[], false);
        assert!(!text.contains("apt-get"), "{text}");
    }

    #[test]
    fn bare_names_are_looked_up_on_path() {
        assert!(exists(Path::new("/")));
        assert!(!exists(Path::new("/no/such/file/anywhere")));
        assert!(!exists(Path::new("no-such-binary-anywhere-xtask")));
    }
}

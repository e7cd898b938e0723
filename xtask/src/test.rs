//! `cargo xtask test`: make sure a software adapter exists, then fmt, clippy and every test.

use std::path::Path;
use std::process::Command;

use anyhow::{bail, Context};

/// The Vulkan ICD that Mesa's lavapipe installs on Debian.
const LAVAPIPE_ICD: &str = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";
const INSTALL: &str = "apt-get install -y mesa-vulkan-drivers";

pub(crate) fn run(extra: &[String]) -> anyhow::Result<()> {
    ensure_software_adapter()?;
    let root = crate::workspace_root();
    let runtime_dir = std::env::temp_dir().join(format!("vnm-xdg-{}", std::process::id()));
    std::fs::create_dir_all(&runtime_dir)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime_dir, std::fs::Permissions::from_mode(0o700))?;
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let step = |name: &str, args: &[&str]| -> anyhow::Result<()> {
        eprintln!("xtask test: {name}: cargo {}", args.join(" "));
        let status = Command::new(&cargo)
            .args(args)
            .current_dir(&root)
            .env("XDG_RUNTIME_DIR", &runtime_dir)
            .status()
            .with_context(|| format!("running cargo {}", args.join(" ")))?;
        if !status.success() {
            bail!("{name} failed ({status})");
        }
        Ok(())
    };
    step("format", &["fmt", "--all", "--", "--check"])?;
    step(
        "clippy",
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
    )?;
    let mut test_args = vec!["test", "--workspace"];
    test_args.extend(extra.iter().map(String::as_str));
    step("tests", &test_args)?;
    let _ = std::fs::remove_dir_all(&runtime_dir);
    Ok(())
}

/// Installs Mesa's lavapipe when it is missing and we are root; otherwise says how.
fn ensure_software_adapter() -> anyhow::Result<()> {
    if Path::new(LAVAPIPE_ICD).exists() {
        return Ok(());
    }
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false);
    if !is_root {
        bail!(
            "no software Vulkan adapter (Mesa lavapipe) found at {LAVAPIPE_ICD}; install it with:\n  sudo {INSTALL}"
        );
    }
    eprintln!("xtask test: installing Mesa lavapipe: {INSTALL}");
    let ok = |c: &mut Command| c.status().map(|s| s.success()).unwrap_or(false);
    let env = [("DEBIAN_FRONTEND", "noninteractive")];
    if !ok(Command::new("apt-get").args(["update", "-qq"]).envs(env))
        || !ok(Command::new("apt-get")
            .args(["install", "-y", "-qq", "mesa-vulkan-drivers"])
            .envs(env))
    {
        bail!("could not install Mesa lavapipe; run: {INSTALL}");
    }
    Ok(())
}

//! End-to-end test of the desktop app: `vnm view --screenshot` in a real window (under Xvfb when
//! no display is set) on the bundled scene, before and after moving a sigma_t slider through the
//! `--set` hook. Both runs share the test binary's bake cache: the first bakes the scene, the
//! second reads the cached bake.

use crate::common;

use std::path::Path;
use std::process::Command;

/// Set when this test re-runs itself under xvfb-run.
const UNDER_XVFB: &str = "VNM_APP_TEST_UNDER_XVFB";

/// The layout a `--screenshot` run prints (physical pixels).
struct Summary {
    view: [u32; 4],
    panel: [u32; 4],
    frames: u64,
    fps: f64,
}

fn run_view(out: &Path, extra: &[&str]) -> Summary {
    let runtime = tempfile::tempdir().expect("temporary XDG_RUNTIME_DIR");
    let mut args = vec![
        "view".to_string(),
        "--window-size".into(),
        "720x480".into(),
        "--frames".into(),
        "3".into(),
        "--screenshot".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let output = common::vnm_command()
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_RUNTIME_DIR", runtime.path())
        .output()
        .expect("run vnm view");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "vnm {args:?} failed\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("no JSON summary in\n{stdout}\nstderr:\n{stderr}"));
    let json: serde_json::Value = serde_json::from_str(line).expect("summary is JSON");
    let rect = |k: &str| -> [u32; 4] {
        let v: Vec<u32> = json[k]
            .as_array()
            .unwrap_or_else(|| panic!("{k} missing in {line}"))
            .iter()
            .map(|x| x.as_u64().expect("pixel coordinate") as u32)
            .collect();
        [v[0], v[1], v[2], v[3]]
    };
    Summary {
        view: rect("view"),
        panel: rect("panel"),
        frames: json["frames"].as_u64().unwrap_or(0),
        fps: json["fps"].as_f64().unwrap_or(0.0),
    }
}

/// Pixels of `rect` in `image`.
fn pixels(image: &image::RgbaImage, rect: [u32; 4]) -> Vec<[u8; 3]> {
    let mut out = Vec::new();
    for y in rect[1]..rect[3].min(image.height()) {
        for x in rect[0]..rect[2].min(image.width()) {
            let p = image.get_pixel(x, y).0;
            out.push([p[0], p[1], p[2]]);
        }
    }
    out
}

fn differs(a: [u8; 3], b: [u8; 3], by: i32) -> bool {
    a.iter()
        .zip(b)
        .any(|(x, y)| (*x as i32 - y as i32).abs() > by)
}

fn under_display() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let before = dir.path().join("before.png");
    let after = dir.path().join("after.png");

    let s = run_view(&before, &[]);
    assert!(s.frames >= 3, "only {} frames were rendered", s.frames);
    eprintln!("default view: {} frames, {:.2} fps", s.frames, s.fps);
    let a = image::open(&before).expect("screenshot PNG").to_rgba8();
    assert!(
        s.view[2] > s.view[0] + 50 && s.view[3] > s.view[1] + 50,
        "view {:?}",
        s.view
    );

    // The object: the view's pixels are not all its background, and not black.
    let view = pixels(&a, s.view);
    let background = vnm_render::model::tonemap::BACKGROUND;
    let object: Vec<_> = view
        .iter()
        .filter(|p| differs(**p, background, 12))
        .collect();
    let share = object.len() as f64 / view.len() as f64;
    assert!(
        share > 0.05,
        "only {:.1}% of the view differs from the background",
        share * 100.0
    );
    let mean = object
        .iter()
        .map(|p| p.iter().map(|c| *c as f64).sum::<f64>() / 3.0)
        .sum::<f64>()
        / object.len() as f64;
    assert!(mean > 25.0, "the object is black (mean {mean:.1})");

    // The panel: widgets (text, sliders) give many distinct colours and bright pixels.
    let panel = pixels(&a, s.panel);
    let mut distinct: Vec<[u8; 3]> = panel.clone();
    distinct.sort_unstable();
    distinct.dedup();
    let bright = panel.iter().filter(|p| p.iter().all(|c| *c > 150)).count();
    assert!(
        distinct.len() > 20 && bright > 200,
        "the panel does not look like widgets ({} colours, {bright} bright pixels)",
        distinct.len()
    );

    // Moving the jelly's density slider changes the object.
    let t = run_view(&after, &["--set", "medium.jelly.density=400"]);
    assert_eq!(t.view, s.view, "same layout expected");
    let b = image::open(&after).expect("screenshot PNG").to_rgba8();
    let changed = pixels(&a, s.view)
        .iter()
        .zip(pixels(&b, s.view))
        .filter(|(p, q)| differs(**p, *q, 8))
        .count();
    assert!(
        changed as f64 > 0.02 * view.len() as f64,
        "only {changed} view pixels changed after the density change"
    );
    let panel_changed = pixels(&a, s.panel)
        .iter()
        .zip(pixels(&b, s.panel))
        .filter(|(p, q)| differs(**p, *q, 8))
        .count();
    assert!(panel_changed > 0, "the slider in the panel did not move");
}

#[test]
fn app_renders_the_bundled_scene_and_reacts_to_sigma_t() {
    if std::env::var_os("DISPLAY").is_some() {
        under_display();
        return;
    }
    assert!(
        std::env::var_os(UNDER_XVFB).is_none(),
        "xvfb-run started this test without setting DISPLAY"
    );
    let me = std::env::current_exe().expect("test executable");
    let status = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(me)
        .args([
            "--exact",
            "app_renders_the_bundled_scene_and_reacts_to_sigma_t",
            "--nocapture",
        ])
        .env(UNDER_XVFB, "1")
        .status();
    match status {
        Ok(s) => assert!(s.success(), "the app test failed under xvfb-run"),
        Err(e) => panic!(
            "no DISPLAY and xvfb-run could not be started ({e}); install it with \
             `apt-get install -y xvfb`, or run the test on a display"
        ),
    }
}

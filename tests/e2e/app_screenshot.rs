//! End-to-end test of the desktop app: `vnm view --screenshot` in a real window (under Xvfb when
//! no display is set) on the bundled scene, before and after moving a sigma_t slider through the
//! `--set` hook, and after a scripted orbit (`--orbit`), whose final frame must be the frame of
//! a still camera at the same place. The runs share the test binary's bake cache: the first
//! bakes the scene, the others read the cached bake.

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
    /// The whole JSON line.
    json: serde_json::Value,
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
        json,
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

    // A scripted orbit: three turns of 10 degrees from the default 30, previews while it turns,
    // then the final frame, which is the frame of a camera that stood at 60 degrees all along
    // (the same renderer and settings: equal within one 8-bit step, the display's rounding).
    let orbit = dir.path().join("orbit.png");
    let still = dir.path().join("still.png");
    // The smooth lookup: neither run waits for a cell table (the default's is tested above).
    let o = run_view(&orbit, &["--orbit", "10", "--set", "lookup=smooth"]);
    assert_eq!(o.json["state"], "final", "{}", o.json);
    let fps_moving = o.json["fps_moving"].as_f64().unwrap_or(0.0);
    let converge_ms = o.json["converge_ms"].as_f64().unwrap_or(-1.0);
    assert!(
        fps_moving > 0.0 && converge_ms > 0.0,
        "no motion measured: {}",
        o.json
    );
    eprintln!("orbit: {fps_moving:.1} fps moving, converged in {converge_ms:.0} ms");
    let q = run_view(
        &still,
        &["--set", "camera.azimuth=60", "--set", "lookup=smooth"],
    );
    assert_eq!(q.view, o.view, "same layout expected");
    let (o_image, q_image) = (
        image::open(&orbit).expect("screenshot PNG").to_rgba8(),
        image::open(&still).expect("screenshot PNG").to_rgba8(),
    );
    let (o_view, q_view) = (pixels(&o_image, o.view), pixels(&q_image, o.view));
    let off = o_view
        .iter()
        .zip(&q_view)
        .filter(|(p, q)| differs(**p, **q, 1))
        .count();
    assert_eq!(
        off, 0,
        "{off} view pixels differ between the orbit's final frame and a still camera"
    );
    assert!(
        o_view.iter().zip(&view).any(|(p, q)| differs(*p, *q, 8)),
        "the orbit did not turn the camera"
    );

    // A scene of two translucent objects: each rendered by its own frame (the caster passes
    // run), and one of them moved by name through the object list.
    let scene = crate::render_objects::write_objects_scene(dir.path());
    let scene = scene.display().to_string();
    let (two, moved) = (dir.path().join("two.png"), dir.path().join("moved.png"));
    let lookup = ["--set", "lookup=smooth", "--res", "12"];
    let t = run_view(&two, &[&[scene.as_str()][..], &lookup[..]].concat());
    assert_eq!(t.json["state"], "final", "{}", t.json);
    assert!(
        t.json["pass_ms"].get("caster").is_some(),
        "no caster pass: {}",
        t.json
    );
    let m = run_view(
        &moved,
        &[
            &[scene.as_str(), "--set", "object.amber.translate=0,0.6,0"][..],
            &lookup[..],
        ]
        .concat(),
    );
    let (t_image, m_image) = (
        image::open(&two).expect("screenshot PNG").to_rgba8(),
        image::open(&moved).expect("screenshot PNG").to_rgba8(),
    );
    let moved_px = pixels(&t_image, t.view)
        .iter()
        .zip(pixels(&m_image, m.view))
        .filter(|(p, q)| differs(**p, *q, 8))
        .count();
    assert!(
        moved_px > 100,
        "only {moved_px} pixels changed when the amber moved"
    );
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
    // libtest names a test by its path inside the binary's crate.
    let name = format!(
        "{}::app_renders_the_bundled_scene_and_reacts_to_sigma_t",
        module_path!().split_once("::").map_or("", |(_, m)| m)
    );
    let output = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(me)
        .args(["--exact", &name, "--nocapture"])
        .env(UNDER_XVFB, "1")
        .output();
    match output {
        Ok(o) => {
            let stdout = String::from_utf8_lossy(&o.stdout);
            let stderr = String::from_utf8_lossy(&o.stderr);
            eprintln!("{stderr}");
            assert!(
                o.status.success(),
                "the app test failed under xvfb-run:\n{stdout}"
            );
            // A filter that matched nothing would pass too.
            assert!(
                stdout.contains("1 passed"),
                "the app test did not run under xvfb-run ({name}):\n{stdout}"
            );
        }
        Err(e) => panic!(
            "no DISPLAY and xvfb-run could not be started ({e}); install it with \
             `apt-get install -y xvfb`, or run the test on a display"
        ),
    }
}

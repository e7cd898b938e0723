//! `vnm bench` end to end on a tiny sweep (the bundled cube at 8³, 32² images, a 16-tap
//! reference): it writes results.csv with one measured row per point, results.md and the charts;
//! bad arguments are refused with a message. Needs the headless adapter unless
//! VNM_SKIP_GPU_TESTS=1.

use crate::common::vnm;
use vnm_render::Method;

/// Splits one CSV line (RFC 4180 quoting: `"a,b"`, `""` inside quotes).
fn csv_split(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// Whether a run failed for want of an adapter where `VNM_SKIP_GPU_TESTS=1` allows it (then
/// the test is skipped, saying so).
fn skipped_without_adapter(o: &std::process::Output, stderr: &str) -> bool {
    let skip = !o.status.success()
        && std::env::var("VNM_SKIP_GPU_TESTS").is_ok_and(|v| v == "1")
        && stderr.contains("adapter");
    if skip {
        eprintln!("skipping (VNM_SKIP_GPU_TESTS=1): {stderr}");
    }
    skip
}

#[test]
fn tiny_sweep_writes_csv_markdown_and_charts() {
    let out = tempfile::tempdir().expect("temp dir");
    let cube = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cube_cavity.glb=8");
    let o = vnm(&[
        "bench",
        "--no-bundled",
        "--scene",
        cube,
        "--res",
        "8",
        "--taps",
        "5",
        "--light-map",
        "64",
        "--steps",
        "4",
        "--error-size",
        "32",
        "--timing-size",
        "32",
        "--frames",
        "2",
        "--warmup",
        "1",
        "--reference-taps",
        "16",
        "--out",
        out.path().to_str().expect("utf-8 temp path"),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    if skipped_without_adapter(&o, &stderr) {
        return;
    }
    assert!(o.status.success(), "vnm bench failed: {stderr}");
    let csv = std::fs::read_to_string(out.path().join("results.csv")).expect("results.csv");
    let mut lines = csv.lines();
    let header = csv_split(lines.next().expect("header"));
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name} in {header:?}"))
    };
    let rows: Vec<Vec<String>> = lines.map(csv_split).collect();
    // Baseline (4 methods, and vnm's nearest and cells lookups) + taps 5 (4) + map 64 (4) + 4
    // raymarch steps (1) + exact LUT (1).
    assert_eq!(rows.len(), 16, "{csv}");
    let methods: Vec<&str> = rows.iter().map(|r| r[col("method")].as_str()).collect();
    for m in Method::ALL {
        assert!(methods.contains(&m.name()), "{m} missing from {methods:?}");
    }
    let mask = &rows[0][col("mask_pixels")];
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{r:?}");
        assert!(r[col("note")].is_empty(), "point not measured: {r:?}");
        for c in ["frame_ms", "gather_ms", "light_ms", "bake_s"] {
            let v: f64 = r[col(c)].parse().unwrap_or_else(|_| panic!("{c} in {r:?}"));
            assert!(v > 0.0 && v.is_finite(), "{c} = {v} in {r:?}");
        }
        for c in ["rel_rmse", "p99_rel"] {
            let v: f64 = r[col(c)].parse().unwrap_or_else(|_| panic!("{c} in {r:?}"));
            assert!(v.is_finite() && v >= 0.0, "{c} = {v} in {r:?}");
        }
        // Every method is compared over the same pixels.
        assert_eq!(&r[col("mask_pixels")], mask, "{r:?}");
        assert!(!r[col("adapter")].is_empty() && !r[col("cpu")].is_empty());
    }
    let md = std::fs::read_to_string(out.path().join("results.md")).expect("results.md");
    assert!(
        md.contains(&format!("| baseline | {} |", Method::Vnm)),
        "{md}"
    );
    for png in [
        "speed_error_cube_cavity.png",
        "bake_error_cube_cavity.png",
        "lut_mib.png",
    ] {
        let bytes = std::fs::read(out.path().join(png)).expect(png);
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is not a PNG");
    }
}

#[test]
fn bad_arguments_are_refused() {
    let out = tempfile::tempdir().expect("temp dir");
    let dir = out.path().to_str().expect("utf-8 temp path");
    for (args, needle) in [
        (vec!["bench"], "--out"),
        (vec!["bench", "--taps", "0", "--out", dir], "--taps 0"),
        (vec!["bench", "--taps", "65", "--out", dir], "--taps 65"),
        (vec!["bench", "--steps", "0", "--out", dir], "--steps 0"),
        (
            vec![
                "bench",
                "--no-bundled",
                "--scene",
                "x.glb=abc",
                "--out",
                dir,
            ],
            "RES",
        ),
        (
            vec![
                "bench",
                "--no-bundled",
                "--scene",
                "/no/such.glb",
                "--out",
                dir,
            ],
            "does not exist",
        ),
        (vec!["bench", "--no-bundled", "--out", dir], "no scene"),
    ] {
        let o = vnm(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// `vnm bench lut` on the cube at 8³ and 10³, 32² images: one row per (res, mode), both modes
/// rendered with an error, the light rows with a table build time and no fallback, the full
/// rows with the larger file; the chart is written.
#[test]
fn lut_sweep_compares_full_and_light() {
    let out = tempfile::tempdir().expect("temp dir");
    let cube = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cube_cavity.glb");
    let o = vnm(&[
        "bench",
        "lut",
        "--scene",
        cube,
        "--res",
        "8,10",
        "--base-res",
        "8",
        "--size",
        "32",
        "--light-map",
        "64",
        "--frames",
        "1",
        "--reference-taps",
        "16",
        "--out",
        out.path().to_str().expect("utf-8 temp path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.path().join("lut.csv")).expect("lut.csv");
    let rows: Vec<Vec<String>> = csv.lines().skip(1).map(csv_split).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let field = |r: &[String], k: usize| r[k].parse::<f64>().unwrap_or(f64::NAN);
    for pair in rows.chunks(2) {
        let (full, light) = (&pair[0], &pair[1]);
        assert_eq!((full[2].as_str(), light[2].as_str()), ("full", "light"));
        assert!(
            field(full, 5) > field(light, 5),
            "file MiB: {full:?} {light:?}"
        );
        assert!(full[8].is_empty() && field(light, 8) >= 0.0, "table ms");
        for r in pair {
            let e = field(r, 10);
            assert!(e.is_finite() && e < 1.0, "rel RMSE {r:?}");
            assert_eq!(r[11], "0", "fallbacks {r:?}");
        }
        // The same bake but for the pairs: the same picture.
        assert!(
            (field(full, 10) - field(light, 10)).abs() < 1e-3,
            "{full:?} {light:?}"
        );
    }
    assert!(out.path().join("lut-cube_cavity.png").is_file());
}

/// `vnm bench shading` times the surface terms added one at a time: the transmission row runs
/// only the light, camera and gather passes, each later row adds its passes (reflect, then the
/// environment, then the light exit and ground), every time positive; a bad size is refused.
#[test]
fn shading_cost_adds_one_term_at_a_time() {
    let out = tempfile::tempdir().expect("temp dir");
    let cube = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cube_cavity.glb");
    let dir = out.path().to_str().expect("utf-8 temp path");
    let run = |size: &str| {
        vnm(&[
            "bench",
            "shading",
            "--scene",
            &format!("{cube}=8"),
            "--size",
            size,
            "--light-map",
            "64",
            "--frames",
            "1",
            "--out",
            dir,
        ])
    };
    let bad = run("0");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--size 0"));
    let o = run("32");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.path().join("shading.csv")).expect("shading.csv");
    let passes_of = |terms: &str| -> Vec<String> {
        csv.lines()
            .skip(1)
            .map(csv_split)
            .filter(|r| r[1] == terms && r[2] != "frame")
            .inspect(|r| assert!(r[3].parse::<f64>().unwrap() > 0.0, "{r:?}"))
            .map(|r| r[2].clone())
            .collect()
    };
    let base = passes_of("transmission");
    assert_eq!(base, ["light", "tap coverage", "camera", "gather"], "{csv}");
    let mut before = base;
    for (terms, added) in [
        ("+ reflect", &["reflect"][..]),
        ("+ environment", &["environment"][..]),
        ("+ ground", &["ground"][..]),
    ] {
        let now = passes_of(terms);
        assert!(before.iter().all(|p| now.contains(p)), "{terms}: {now:?}");
        assert!(
            added.iter().all(|p| now.contains(&p.to_string())),
            "{terms}: {now:?}"
        );
        assert!(now.len() > before.len(), "{terms}: {now:?}");
        before = now;
    }
    // The light rows: a point light and a spot run the passes of "+ reflect"; 2 and 4 lights
    // too (their passes' times summed).
    for terms in [
        "+ reflect + point light",
        "+ reflect + spot light",
        "+ reflect + 2 point lights",
        "+ reflect + 4 point lights",
    ] {
        assert_eq!(passes_of(terms), passes_of("+ reflect"), "{terms}: {csv}");
    }
    let md = std::fs::read_to_string(out.path().join("shading.md")).expect("shading.md");
    assert!(md.contains("terms / gather"), "{md}");
}

/// `vnm bench mitsuba` on the glass ball: vnm's see-through term against Mitsuba 3's path
/// tracer (the `mitsuba` package; skipped, as the bench is, without it). vnm follows one
/// transmitted branch and Mitsuba every branch, so vnm is a little darker (3.4 % at this size)
/// and Mitsuba's absorbing media are noisy per pixel: the bounds are on 4² block means (7.0 %
/// measured, Mitsuba's own noise 2.6 %) and on the mean.
#[test]
fn the_see_through_term_agrees_with_mitsuba_on_a_glass_ball() {
    let out = tempfile::tempdir().expect("temp dir");
    let o = vnm(&[
        "bench",
        "mitsuba",
        "--scene",
        "ball",
        "--size",
        "48",
        "--spp",
        "512",
        "--out",
        out.path().to_str().expect("utf-8 temp path"),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    if stderr.contains("skipped: the mitsuba Python package is missing") {
        eprintln!("skipping: {stderr}");
        return;
    }
    let csv = std::fs::read_to_string(out.path().join("mitsuba.csv")).expect("mitsuba.csv");
    let row = csv_split(csv.lines().nth(1).expect("the ball's row"));
    let field = |i: usize| row[i].parse::<f64>().expect("a number");
    let (block_rmse, block_noise, mean_ratio) = (field(4), field(5), field(6));
    eprintln!("blocks {block_rmse:.4} (noise {block_noise:.4}), mean ratio {mean_ratio:.4}");
    assert!(block_rmse < 0.12, "{csv}");
    assert!(block_noise < 0.05, "{csv}");
    assert!((0.9..1.02).contains(&mean_ratio), "{csv}");
    assert!(out.path().join("ball/vnm.png").is_file());
    assert!(out.path().join("ball/mitsuba.png").is_file());
}

/// `vnm bench objects` on 1 and 2 bottles at 12³, 64² images: objects.md and objects.csv are
/// written, the CSV has a row per count with a positive frame time, and the two bottles cover
/// translucent pixels.
#[test]
fn object_count_bench_writes_a_row_per_count() {
    let out = tempfile::tempdir().expect("temp dir");
    let o = vnm(&[
        "bench",
        "objects",
        "--counts",
        "1,2",
        "--res",
        "12",
        "--size",
        "64",
        "--light-map",
        "64",
        "--frames",
        "1",
        "--reference-taps",
        "16",
        "--out",
        out.path().to_str().expect("utf-8 temp path"),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    if skipped_without_adapter(&o, &stderr) {
        return;
    }
    assert!(o.status.success(), "vnm bench objects failed: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let md = std::fs::read_to_string(out.path().join("objects.md")).expect("objects.md");
    assert!(md.contains("| objects | seen | covered px |"), "{md}");
    let csv = std::fs::read_to_string(out.path().join("objects.csv")).expect("objects.csv");
    let mut lines = csv.lines();
    let header = csv_split(lines.next().expect("header"));
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name} in {header:?}"))
    };
    let rows: Vec<Vec<String>> = lines.map(csv_split).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    let field = |r: &[String], c: &str| -> f64 {
        r[col(c)].parse().unwrap_or_else(|_| panic!("{c} in {r:?}"))
    };
    for (r, objects) in rows.iter().zip([1.0, 2.0]) {
        assert_eq!(r.len(), header.len(), "{r:?}");
        assert_eq!(field(r, "objects"), objects, "{csv}");
        let ms = field(r, "frame_ms");
        assert!(ms > 0.0 && ms.is_finite(), "frame_ms {ms} in {r:?}");
        // Each object against the reference of the scene (12 voxels, 16 taps: coarse).
        let (worst, all) = (field(r, "rel_rmse_worst"), field(r, "rel_rmse_all"));
        assert!(
            all <= worst && worst < 0.25,
            "rel RMSE {worst} / {all} in {r:?}"
        );
    }
    assert!(field(&rows[1], "covered_px") > 0.0, "{csv}");
}

//! `vnm render`'s measuring outputs end to end: `--compare REF.exr --error-map FILE.png` (the
//! relative RMSE it prints against one computed here from the two EXRs, the error map's pixels,
//! a mismatched reference refused with no output written) and `--stats FILE.json` (passes,
//! GPU resources and the tau table against the bake) and `--supersample N` (the frame at N times
//! the size, box-filtered).

use crate::common::*;

/// Renders the bundled cube (baked at 16) at 32x32 with `method` and the extra arguments.
fn render(method: &str, png: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let cube = baked("cube_cavity.glb", 16);
    vnm_command()
        .arg("render")
        .arg(cube)
        .args(["--method", method, "--size", "32x32", "--light-map", "128"])
        .args(["-o", s(png)])
        .args(extra)
        .output()
        .expect("run vnm")
}

/// The number after `label` in `text`.
fn number_after(text: &str, label: &str) -> f64 {
    let rest = text
        .split_once(label)
        .unwrap_or_else(|| panic!("{label} in {text}"))
        .1;
    let token: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    token
        .parse()
        .unwrap_or_else(|_| panic!("a number after {label} in {text}"))
}

#[test]
fn compare_prints_the_relative_rmse_and_writes_the_error_map() {
    let dir = scratch().join("render_compare");
    std::fs::create_dir_all(&dir).unwrap();
    let (tsm_png, tsm_exr) = (dir.join("tsm.png"), dir.join("tsm.exr"));
    ok(&render("tsm", &tsm_png, &["--exr", s(&tsm_exr)]));
    let (vnm_png, vnm_exr, map) = (
        dir.join("vnm.png"),
        dir.join("vnm.exr"),
        dir.join("err.png"),
    );
    let o = render(
        "vnm",
        &vnm_png,
        &[
            "--exr",
            s(&vnm_exr),
            "--compare",
            s(&tsm_exr),
            "--error-map",
            s(&map),
        ],
    );
    ok(&o);
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();
    let rel_rmse = number_after(&printed, "rel RMSE");

    // The same measure from the two EXRs: RGB over the pixels both cover.
    let (_, _, a) = read_exr(&vnm_exr);
    let (_, _, b) = read_exr(&tsm_exr);
    let (mut err2, mut ref2) = (0.0f64, 0.0f64);
    for (x, r) in a.iter().zip(&b).filter(|(x, r)| x[3] > 0.5 && r[3] > 0.5) {
        for c in 0..3 {
            err2 += (x[c] as f64 - r[c] as f64).powi(2);
            ref2 += (r[c] as f64).powi(2);
        }
    }
    let expected = (err2 / ref2).sqrt();
    assert!(
        expected > 0.01,
        "vnm and tsm differ on the cavity: {expected}"
    );
    // Printed with four decimals.
    assert!(
        (rel_rmse - expected).abs() < 6e-5,
        "printed {rel_rmse}, computed {expected}"
    );

    let map = image::open(&map).expect("error map").to_rgb8();
    assert_eq!(map.dimensions(), (32, 32));
    // Background black, some object pixels hot.
    assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0]);
    assert!(map.pixels().any(|p| p.0[0] > 200));

    // Against itself: zero.
    let o = render("tsm", &dir.join("again.png"), &["--compare", s(&tsm_exr)]);
    ok(&o);
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(number_after(&printed, "rel RMSE"), 0.0, "{printed}");
}

#[test]
fn a_reference_of_another_size_or_format_is_refused_before_any_output() {
    let dir = scratch().join("render_compare_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let small = dir.join("small.exr");
    ok(&vnm_command()
        .arg("render")
        .arg(baked("cube_cavity.glb", 16))
        .args(["--method", "tsm", "--size", "16x16", "--light-map", "128"])
        .args(["-o", s(&dir.join("small.png")), "--exr", s(&small)])
        .output()
        .expect("run vnm"));
    let not_exr = dir.join("not.exr");
    std::fs::write(&not_exr, b"not an image").unwrap();
    for (reference, says) in [
        (&small, "16x16 pixels, but this render is 32x32"),
        (&not_exr, "not a readable RGBA OpenEXR"),
    ] {
        let out = dir.join("out.png");
        let o = render("vnm", &out, &["--compare", s(reference)]);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(err.contains(s(reference)) && err.contains(says), "{err}");
        assert!(!out.exists(), "no output after a refused reference");
    }
}

#[test]
fn stats_name_the_adapter_the_passes_and_every_gpu_resource() {
    let dir = scratch().join("render_stats");
    std::fs::create_dir_all(&dir).unwrap();
    let stats = dir.join("stats.json");
    ok(&render(
        "vnm",
        &dir.join("vnm.png"),
        &["--stats", s(&stats)],
    ));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).expect("JSON");
    assert!(!json["adapter"]["name"]
        .as_str()
        .unwrap_or_default()
        .is_empty());
    for pass in ["light", "camera", "gather"] {
        assert!(
            json["ms"][pass].as_f64().is_some_and(|ms| ms > 0.0),
            "{pass}: {json}"
        );
    }
    let resources = json["gpu_resources"].as_array().expect("resources");
    let bytes = |r: &serde_json::Value| r["bytes"].as_u64().expect("bytes");
    assert_eq!(
        json["gpu_bytes"].as_u64(),
        Some(resources.iter().map(bytes).sum::<u64>())
    );
    // The tau table is the bake's LUT (rounded up to whole words, plus 4-byte placeholders for
    // the unused storage bindings).
    let bake = vnm_bake::read_bake(&baked("cube_cavity.glb", 16)).expect("bake");
    let lut = bake.lut.byte_len() as u64;
    let table = json["tau_table_bytes"].as_u64().expect("tau_table_bytes");
    assert!((lut..lut + 64).contains(&table), "table {table}, LUT {lut}");
    let names: Vec<&str> = resources
        .iter()
        .filter_map(|r| r["name"].as_str())
        .collect();
    for name in [
        "vnm voxel ids",
        "vnm raymarch cells",
        "vnm raymarch field",
        "target Radiance",
        "target LightVnm",
    ] {
        assert!(names.contains(&name), "{name} in {names:?}");
    }
    // The 32x32 radiance target holds 32 * 32 RGBA f32 texels.
    let radiance = resources
        .iter()
        .find(|r| r["name"] == "target Radiance")
        .unwrap();
    assert_eq!(bytes(radiance), 32 * 32 * 16);

    let o = vnm_command()
        .arg("render")
        .arg(baked("cube_cavity.glb", 16))
        .args(["--method", "reference", "--size", "8x8"])
        .args([
            "-o",
            s(&dir.join("ref.png")),
            "--stats",
            s(&dir.join("ref.json")),
        ])
        .output()
        .expect("run vnm");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--stats"), "{}", stderr(&o));
    assert!(!dir.join("ref.png").exists());
}

#[test]
fn supersampling_averages_the_frame_rendered_at_twice_the_size() {
    let dir = scratch().join("render_supersample");
    std::fs::create_dir_all(&dir).unwrap();
    let cube = baked("cube_cavity.glb", 16);
    let run = |size: &str, extra: &[&str], name: &str| {
        vnm_command()
            .arg("render")
            .arg(&cube)
            .args(["--size", size, "--light-map", "128"])
            .args(["-o", s(&dir.join(format!("{name}.png")))])
            .args(["--exr", s(&dir.join(format!("{name}.exr")))])
            .args(extra)
            .output()
            .expect("run vnm")
    };
    ok(&run("16x16", &["--supersample", "2"], "ss"));
    ok(&run("32x32", &[], "big"));
    let (w, h, ss) = read_exr(&dir.join("ss.exr"));
    assert_eq!((w, h), (16, 16));
    let (_, _, big) = read_exr(&dir.join("big.exr"));
    let mut edges = 0;
    for y in 0..16 {
        for x in 0..16 {
            let block = [(0, 0), (1, 0), (0, 1), (1, 1)]
                .map(|(dx, dy)| big[(2 * y + dy) * 32 + 2 * x + dx]);
            for c in 0..4 {
                let mean = block.iter().map(|p| p[c]).sum::<f32>() / 4.0;
                let got = ss[y * 16 + x][c];
                assert!(
                    (got - mean).abs() <= 1e-5 * mean.abs().max(1.0),
                    "({x}, {y}) channel {c}: {got} vs {mean}"
                );
            }
            let coverage = ss[y * 16 + x][3];
            edges += (coverage > 0.0 && coverage < 1.0) as usize;
        }
    }
    assert!(edges > 4, "{edges} partly covered pixels on the silhouette");
    let o = run(
        "16x16",
        &["--supersample", "2", "--aov", s(&dir.join("aov.exr"))],
        "bad",
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--supersample"), "{}", stderr(&o));
    assert!(!dir.join("bad.png").exists());
}

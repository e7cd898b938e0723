//! `vnm render`'s environment and ground end to end: a bad environment file (missing, a PNG,
//! a truncated .hdr) is refused naming it, with no output; `--no-reflect --no-background` is the
//! transmission's tone map over the flat background byte for byte (the image of before); an
//! `.hdr` environment and `--ground` render.

use crate::common::*;

fn render(dir: &std::path::Path, name: &str, extra: &[&str]) -> std::process::Output {
    let cube = baked("cube_cavity.glb", 16);
    vnm_command()
        .arg("render")
        .arg(cube)
        .args(["--size", "32x32", "--light-map", "128"])
        .args(["-o", s(&dir.join(format!("{name}.png")))])
        .args(["--exr", s(&dir.join(format!("{name}.exr")))])
        .args(extra)
        .output()
        .expect("run vnm")
}

fn png(path: &std::path::Path) -> Vec<u8> {
    image::open(path).expect("png").to_rgba8().into_raw()
}

#[test]
fn bad_environment_files_are_refused_before_any_output() {
    let dir = scratch().join("render_env_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let flat = dir.join("flat.png");
    image::save_buffer(&flat, &[0u8; 4 * 8], 4, 2, image::ColorType::Rgba8).unwrap();
    let cut = dir.join("cut.hdr");
    std::fs::write(
        &cut,
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n\x02\x02",
    )
    .unwrap();
    for (i, (file, says)) in [
        (dir.join("missing.hdr"), "no such file"),
        (flat, "not an HDR"),
        (cut, "truncated"),
    ]
    .into_iter()
    .enumerate()
    {
        let name = format!("out{i}");
        let o = render(&dir, &name, &["--env", s(&file)]);
        let err = stderr(&o);
        assert!(!o.status.success(), "{}: {err}", file.display());
        assert!(err.contains(s(&file)) && err.contains(says), "{err}");
        assert!(!dir.join(format!("{name}.png")).exists());
        assert!(!dir.join(format!("{name}.exr")).exists());
    }
    // The viewer refuses it before opening a window.
    let o = vnm_command()
        .args(["view", "--env", s(&dir.join("missing.hdr")), "--screenshot"])
        .arg(dir.join("shot.png"))
        .output()
        .expect("run vnm view");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("missing.hdr"), "{}", stderr(&o));
    assert!(!dir.join("shot.png").exists());
}

#[test]
fn without_reflection_and_background_the_image_is_the_transmission_of_before() {
    let dir = scratch().join("render_env_plain");
    std::fs::create_dir_all(&dir).unwrap();
    ok(&render(
        &dir,
        "plain",
        &["--no-reflect", "--no-background", "--no-ground"],
    ));
    let (_, _, radiance) = read_exr(&dir.join("plain.exr"));
    let expected = vnm_render::model::tonemap::to_srgb8(&radiance, 1.0, Default::default());
    assert_eq!(png(&dir.join("plain.png")), expected, "byte for byte");
    // The defaults add the environment: its reflection on the object, the studio behind it.
    ok(&render(&dir, "studio", &[]));
    let studio = png(&dir.join("studio.png"));
    assert_ne!(studio, expected);
    let background = vnm_render::model::tonemap::BACKGROUND;
    assert_ne!(&studio[..3], &background[..], "the corner shows the studio");
    // An .hdr environment (a sky brighter than the studio) and the ground.
    let sky = dir.join("sky.hdr");
    let buffer =
        image::Rgb32FImage::from_fn(32, 16, |_, y| image::Rgb([0.2, 0.4, 2.0 - y as f32 * 0.1]));
    image::DynamicImage::ImageRgb32F(buffer)
        .save_with_format(&sky, image::ImageFormat::Hdr)
        .unwrap();
    ok(&render(
        &dir,
        "sky",
        &["--env", s(&sky), "--env-rotation", "-30", "--ground"],
    ));
    let shot = png(&dir.join("sky.png"));
    assert_ne!(shot, studio);
    let (_, _, sky_radiance) = read_exr(&dir.join("sky.exr"));
    let (_, _, studio_radiance) = read_exr(&dir.join("studio.exr"));
    assert_ne!(
        sky_radiance, studio_radiance,
        "the object reflects the environment"
    );
}

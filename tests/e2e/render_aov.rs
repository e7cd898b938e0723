//! `vnm render --aov`: the channels of the AOV OpenEXR, for every method, against the radiance
//! image and an independent analytic computation on the bundled cube with a cavity.

use crate::common;

use std::collections::HashMap;
use std::path::Path;

use exr::prelude::*;
use vnm::aov_exr::CHANNELS;
use vnm::RenderMethod;

/// The channel names of docs/AOV.md's table, in its order (each row's first cell lists them
/// in backquotes).
fn documented_channels() -> Vec<String> {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/AOV.md"))
        .expect("docs/AOV.md");
    let table = doc
        .split_once("| channels | meaning |")
        .expect("the channel table")
        .1;
    table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .flat_map(|row| {
            let cell = row.split('|').nth(1).unwrap_or_default();
            cell.split(',')
                .map(|name| name.trim().trim_matches('`').to_string())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn the_channels_are_the_documented_ones() {
    assert_eq!(documented_channels(), CHANNELS);
}

/// Renders the bundled cube (baked once, at 16 voxels) with `--aov` (and `--exr`); returns the
/// channels by name and the radiance.
fn render(
    dir: &Path,
    method: RenderMethod,
    extra: &[&str],
) -> (HashMap<String, Vec<f32>>, Vec<[f32; 4]>) {
    let (png, exr, aov) = (
        dir.join(format!("{method}.png")),
        dir.join(format!("{method}.exr")),
        dir.join(format!("{method}-aov.exr")),
    );
    let cube = common::baked("cube_cavity.glb", 16);
    let o = common::vnm_command()
        .arg("render")
        .arg(cube)
        .args([
            "--method",
            method.name(),
            "--size",
            "40x40",
            "--light-map",
            "256",
            "--reference-taps",
            "64",
        ])
        .args(extra)
        .arg("-o")
        .arg(&png)
        .arg("--exr")
        .arg(&exr)
        .arg("--aov")
        .arg(&aov)
        .output()
        .expect("run vnm render");
    common::ok(&o);
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let layer = &image.layer_data[0];
    let mut channels = HashMap::new();
    for c in &layer.channel_data.list {
        let FlatSamples::F32(v) = &c.sample_data else {
            panic!("channel {} is not f32", c.name);
        };
        channels.insert(c.name.to_string(), v.clone());
    }
    let (width, height, rgba) = common::read_exr(&exr);
    assert_eq!((width, height), (40, 40));
    (channels, rgba)
}

/// Length of the segment `a -> b` inside the box |x|,|y|,|z| <= h minus inside the sphere.
fn jelly_length(a: [f64; 3], b: [f64; 3], h: f64, c: [f64; 3], r: f64) -> f64 {
    let d: Vec<f64> = (0..3).map(|k| b[k] - a[k]).collect();
    let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    let u: Vec<f64> = d.iter().map(|x| x / len).collect();
    let (mut t0, mut t1) = (0.0f64, len);
    for k in 0..3 {
        if u[k].abs() > 1e-12 {
            let (p, q) = ((-h - a[k]) / u[k], (h - a[k]) / u[k]);
            t0 = t0.max(p.min(q));
            t1 = t1.min(p.max(q));
        }
    }
    let in_box = (t1 - t0).max(0.0);
    let oc: Vec<f64> = (0..3).map(|k| a[k] - c[k]).collect();
    let half_b: f64 = (0..3).map(|k| oc[k] * u[k]).sum();
    let disc = half_b * half_b - (oc.iter().map(|x| x * x).sum::<f64>() - r * r);
    let in_sphere = if disc > 0.0 {
        let s = disc.sqrt();
        ((-half_b + s).min(len) - (-half_b - s).max(0.0)).max(0.0)
    } else {
        0.0
    };
    in_box - in_sphere
}

#[test]
fn aov_channels_for_every_method() {
    let dir = tempfile::tempdir().unwrap();
    for method in RenderMethod::ALL {
        let (ch, rgba) = render(dir.path(), method, &[]);
        let mut names: Vec<&str> = ch.keys().map(String::as_str).collect();
        names.sort();
        let mut expected = CHANNELS.to_vec();
        expected.sort();
        assert_eq!(names, expected, "{method}: channel names");
        let n = 40 * 40;
        let mut object = 0;
        for i in 0..n {
            let get = |name: &str| ch[name][i];
            // R, G, B are the numbers of --exr.
            for (c, name) in ["R", "G", "B"].iter().enumerate() {
                assert_eq!(get(name), rgba[i][c], "{method} px {i} {name}");
            }
            if get("mask") == 0.0 {
                assert_eq!(get("surface_id"), -1.0);
                // No opaque surface in this scene: nothing is seen off the object.
                assert_eq!(get("object_id"), -1.0);
                for name in CHANNELS
                    .iter()
                    .filter(|c| !matches!(**c, "mask" | "surface_id" | "object_id"))
                {
                    assert_eq!(get(name), 0.0, "{method}: {name} set off the object");
                }
                continue;
            }
            assert_eq!(get("mask"), 1.0);
            assert_eq!(
                get("object_id"),
                0.0,
                "{method} px {i}: the translucent object"
            );
            object += 1;
            // R, G, B = reflect + transmit, the reflection >= 0.
            for c in ["R", "G", "B"] {
                let (r, t) = (get(&format!("reflect.{c}")), get(&format!("transmit.{c}")));
                assert_eq!(get(c), r + t, "{method} px {i} {c}");
                assert!(
                    r >= 0.0 && r.is_finite(),
                    "{method} px {i}: reflect.{c} = {r}"
                );
            }
            let p = [get("P.X"), get("P.Y"), get("P.Z")];
            // On the cube's surface: one coordinate at +-0.05 (the cavity is never visible).
            let linf = p.iter().fold(0.0f32, |m, c| m.max(c.abs()));
            assert!(
                (linf - 0.05).abs() < 1e-4,
                "{method} px {i}: P {p:?} not on the cube"
            );
            let nrm = [get("N.X"), get("N.Y"), get("N.Z")];
            let len = nrm.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 2e-3, "{method} px {i}: |N| = {len}");
            assert!(get("surface_id") >= 0.0, "{method} px {i}: no surface id");
            for c in ["T.R", "T.G", "T.B"] {
                assert!(
                    (0.0..=1.0 + 1e-6).contains(&get(c)),
                    "{method} px {i}: {c} = {}",
                    get(c)
                );
            }
        }
        assert!(object > 400, "{method}: {object} object pixels");
    }
}

/// With one tap, T = exp(-tau) exactly, and the reference's tau is the exact optical thickness
/// of the light ray through x_out (analytic box-minus-sphere chord from the light's entry point).
#[test]
fn one_tap_reference_tau_is_the_exact_optical_thickness() {
    let dir = tempfile::tempdir().unwrap();
    // Light from behind and above: az 200, el 30 (the render's default).
    let (az, el) = (200f64.to_radians(), 30f64.to_radians());
    let w_l = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
    let sigma = [18.0, 24.0, 36.0];
    // The cavity: a UV sphere of radius r = 0.03 (32 x 22 segments) at (0.008, 0.005, 0), whose
    // faces sit up to dr = r (1 - cos(pi/22)) = 3.1e-4 inside the ideal sphere. A light ray at
    // distance d from its centre has its chord changed by about 2 dr r / sqrt(r^2 - d^2): rays
    // with d < 0.8 r are compared within 36 * 2 * dr / 0.6 = 0.04 in tau, rays missing the ideal
    // sphere by 1 mm within 1e-3 (pure box chords), and the ill-conditioned near-tangent rays
    // in between are not compared.
    let (centre, r) = ([0.008, 0.005, 0.0], 0.03);
    for method in RenderMethod::ALL {
        let (ch, _) = render(dir.path(), method, &["--taps", "1", "--light", "200,30"]);
        let mut worst = 0.0f64;
        let mut compared = 0;
        for (i, mask) in ch["mask"].iter().enumerate() {
            if *mask == 0.0 || ch["T.R"][i] == 0.0 && ch["tau.R"][i] == 0.0 {
                continue;
            }
            for (t, tau) in [("T.R", "tau.R"), ("T.G", "tau.G"), ("T.B", "tau.B")] {
                let expected = (-ch[tau][i]).exp();
                assert!(
                    (ch[t][i] - expected).abs() <= 1e-6 + 1e-5 * expected,
                    "{method} px {i}: {t} {} vs exp(-{}) = {expected}",
                    ch[t][i],
                    ch[tau][i]
                );
            }
            if method != RenderMethod::Reference {
                continue;
            }
            // The light ray through P enters the cube where it leaves it towards the light.
            let p = [
                ch["P.X"][i] as f64,
                ch["P.Y"][i] as f64,
                ch["P.Z"][i] as f64,
            ];
            let exit = (0..3)
                .filter(|k| w_l[*k].abs() > 1e-12)
                .map(|k| (w_l[k].signum() * 0.05 - p[k]) / w_l[k])
                .fold(f64::INFINITY, f64::min);
            let x_in = [
                p[0] + exit * w_l[0],
                p[1] + exit * w_l[1],
                p[2] + exit * w_l[2],
            ];
            let length = jelly_length(x_in, p, 0.05, centre, r);
            let oc: Vec<f64> = (0..3).map(|k| p[k] - centre[k]).collect();
            let along: f64 = (0..3).map(|k| oc[k] * w_l[k]).sum();
            let d = (oc.iter().map(|x| x * x).sum::<f64>() - along * along)
                .max(0.0)
                .sqrt();
            let tolerance = if d < 0.8 * r {
                0.04
            } else if d > r + 1e-3 {
                1e-3
            } else {
                continue;
            };
            for (c, tau) in ["tau.R", "tau.G", "tau.B"].iter().enumerate() {
                let err = (ch[*tau][i] as f64 - sigma[c] * length).abs();
                assert!(
                    err < tolerance,
                    "reference px {i}: tau off by {err} (d = {d})"
                );
                worst = worst.max(err);
            }
            compared += 1;
        }
        if method == RenderMethod::Reference {
            eprintln!("reference: {compared} pixels, worst centre-tau error {worst:.2e}");
            assert!(compared > 300, "only {compared} pixels compared");
        }
    }
}

/// `--no-reflect` gives the transmission term alone: no reflection, R, G, B = transmit, and the
/// same transmission as with reflection (the reflection leaves the gather alone). With the
/// light and the camera on the same side, the reflection is visible (a highlight somewhere).
#[test]
fn no_reflect_is_the_transmission_term() {
    let dir = tempfile::tempdir().unwrap();
    for method in RenderMethod::ALL {
        let sub = dir.path().join(method.name());
        std::fs::create_dir_all(&sub).unwrap();
        let front = ["--light", "10,30", "--camera", "-20,20"];
        let (with, _) = render(&sub, method, &front);
        let plain_dir = sub.join("plain");
        std::fs::create_dir_all(&plain_dir).unwrap();
        let args = [&front[..], &["--no-reflect"]].concat();
        let (plain, rgba) = render(&plain_dir, method, &args);
        let mut reflected = 0.0f32;
        for (i, mask) in plain["mask"].iter().enumerate() {
            for (k, c) in ["R", "G", "B"].iter().enumerate() {
                let transmit = &format!("transmit.{c}");
                assert_eq!(plain[&format!("reflect.{c}")][i], 0.0, "{method} px {i}");
                assert_eq!(plain[*c][i], plain[transmit][i], "{method} px {i} {c}");
                assert_eq!(rgba[i][k], plain[transmit][i], "{method} px {i} {c}");
                assert_eq!(with[transmit][i], plain[transmit][i], "{method} px {i} {c}");
                if *mask > 0.0 {
                    reflected = reflected.max(with[&format!("reflect.{c}")][i]);
                }
            }
        }
        assert!(reflected > 0.0, "{method}: no reflection anywhere");
        // A rougher surface changes the reflection, not the transmission.
        let rough_dir = sub.join("rough");
        std::fs::create_dir_all(&rough_dir).unwrap();
        let args = [&front[..], &["--roughness", "jelly=1"]].concat();
        let (rough, _) = render(&rough_dir, method, &args);
        assert_eq!(rough["transmit.R"], with["transmit.R"], "{method}");
        assert_ne!(rough["reflect.R"], with["reflect.R"], "{method}");
    }
}

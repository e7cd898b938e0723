#!/usr/bin/env python3
"""Reference render of a JSON scene with Mitsuba 3, for comparison with vnm.

Usage: mitsuba_render.py scene.json out.exr [--variant V]   |   mitsuba_render.py --self-test
Prints the render time in seconds (scene load + mi.render, including any JIT compilation) on
stdout. Errors: one line on stderr, exit 1; exit 3 ("mitsuba is not installed") if the import
fails. Relative paths in the JSON are taken relative to the JSON file.

Scene: each shape is an OBJ with a smooth `dielectric` BSDF and optional purely absorbing
`homogeneous` media (albedo 0) inside/outside; the camera is assumed to sit in vacuum. Mitsuba
computes smooth vertex normals for an OBJ without `vn` lines, so those are loaded with
`face_normals=True` (flat shading); an OBJ with `vn` lines keeps them as shading normals (the
geometric normal, which decides the medium transitions, is always the face normal). Integrator
`volpath`, rr_depth = max_depth (no Russian roulette); Mitsuba counts max_depth as interactions
(1: only directly visible emitters). Perspective pinhole, fov_axis 'y', `box` filter,
`independent` sampler (optional JSON "seed"). Output: float32 RGB EXR, row 0 at the top.

Environment (vnm: u = atan2(x, z)/2pi + 1/2, v = acos(y)/pi, texel centres at ((i+.5)/W,
(j+.5)/H), bilinear, wrapping in u, clamped in v). Mitsuba 3.9 `envmap` (emitters/envmap.cpp)
uses u_m = atan2(x, -z)/2pi (mod 1) = 1 - u with texel-centred columns, so the columns are
mirrored (no to_world needed); its rows are align-corners (row k at v = k/(H-1)), so the map is
re-gridded to 2H+1 rows: rows 2j+1 are vnm's rows (at v = (j+.5)/H), the even rows the means
of their neighbours (the poles repeat the edge rows). Mitsuba's bilinear lookup then reproduces
vnm's exactly; `--self-test` checks this texel by texel and by rendering bright patches.

Variant: llvm_ad_rgb when a libLLVM >= 16 is found (the system LLVM 15 aborts on drjit 1.5's
`fminimum`; DRJIT_LIBLLVM_PATH overrides the search), otherwise scalar_rgb.
"""
import glob, json, math, os, re, sys, tempfile, time

try:
    import numpy as np
except ImportError:  # reported in main() (mitsuba needs numpy too)
    np = None


class Fail(Exception):
    pass


def find_llvm():
    """Sets DRJIT_LIBLLVM_PATH (unless set) to the newest libLLVM >= 16 found; True if set."""
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return True
    pats = ["/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/lib/x86_64-linux-gnu/libLLVM*.so*",
            os.path.expanduser("~/.rustup/toolchains/*/lib/libLLVM*.so*")]
    found = []
    for path in (p for pat in pats for p in glob.glob(pat)):
        m = re.search(r"libLLVM(?:\.so)?[.-](\d+)", os.path.basename(path))
        if m and int(m.group(1)) >= 16 and os.path.getsize(os.path.realpath(path)) > 1 << 24:
            found.append((int(m.group(1)), path))  # (size: skips linker-script stubs)
    if found:
        os.environ["DRJIT_LIBLLVM_PATH"] = max(found)[1]
    return bool(found)


def env_bitmap(mi, rgb):
    """An envmap Bitmap for vnm's map `rgb` (H, W, 3): columns mirrored, rows re-gridded."""
    a = np.asarray(rgb, dtype=np.float32)[:, ::-1]
    out = np.empty((2 * a.shape[0] + 1,) + a.shape[1:], np.float32)
    out[0], out[-1], out[1::2], out[2:-1:2] = a[0], a[-1], a, 0.5 * (a[:-1] + a[1:])
    return mi.Bitmap(np.ascontiguousarray(out))


def vnm_lookup(rgb, d):
    """vnm's EnvMap::sample (bilinear, wrap u, clamp v) of unit direction d, in numpy."""
    h, w = rgb.shape[:2]
    u = math.atan2(d[0], d[2]) / (2 * math.pi) + 0.5
    v = math.acos(max(-1.0, min(1.0, d[1]))) / math.pi
    x, y = u * w - 0.5, v * h - 0.5
    i, j = math.floor(x), math.floor(y)
    fx, fy = x - i, y - j
    t = lambda ii, jj: rgb[min(max(jj, 0), h - 1), ii % w]
    top = t(i, j) * (1 - fx) + t(i + 1, j) * fx
    return top * (1 - fy) + (t(i, j + 1) * (1 - fx) + t(i + 1, j + 1) * fx) * fy


def scene_dict(mi, cfg, env_rgb, base="."):
    def vec(key, src, n=3):
        val = src.get(key)
        if not (isinstance(val, list) and len(val) == n and all(isinstance(x, (int, float)) for x in val)):
            raise Fail(f"'{key}' must be a list of {n} numbers")
        return [float(x) for x in val]

    def medium(sigma):
        if sigma is None:
            return None
        if not (isinstance(sigma, list) and len(sigma) == 3 and min(sigma) >= 0):
            raise Fail("sigma_t must be null or 3 non-negative numbers")
        peak = float(max(sigma)) or 1.0  # an "rgb" value must lie in [0, 1]: scale carries the peak
        return {"type": "homogeneous", "albedo": 0.0, "scale": peak,
                "sigma_t": {"type": "rgb", "value": [float(s) / peak for s in sigma]}}

    try:
        w, h, spp, depth = (int(cfg[k]) for k in ("width", "height", "spp", "max_depth"))
        cam, env = cfg["camera"], cfg["environment"]
        fov = float(cam["fov_y_deg"])
    except (KeyError, TypeError, ValueError) as e:
        raise Fail(f"scene JSON: missing or bad field {e}")
    if min(w, h, spp) < 1 or not 0 < fov < 180:
        raise Fail("scene JSON: width, height, spp must be >= 1 and 0 < fov_y_deg < 180")
    origin, target, up = vec("origin", cam), vec("target", cam), vec("up", cam)
    if np.linalg.norm(np.cross(np.subtract(target, origin), up)) < 1e-9:
        raise Fail("camera: target - origin must be non-zero and not parallel to up")
    T = mi.ScalarTransform4f
    scene = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": depth,
                       "rr_depth": depth if depth > 0 else 1 << 30, "hide_emitters": False},
        "sensor": {"type": "perspective", "fov": fov, "fov_axis": "y",
                   "near_clip": 1e-4, "far_clip": 1e6,
                   "to_world": T().look_at(origin=origin, target=target, up=up),
                   "sampler": {"type": "independent", "sample_count": spp,
                               "seed": int(cfg.get("seed", 0))},
                   "film": {"type": "hdrfilm", "width": w, "height": h, "pixel_format": "rgb",
                            "component_format": "float32", "rfilter": {"type": "box"}}},
        "env": {"type": "envmap", "bitmap": env_bitmap(mi, env_rgb),
                "scale": float(env.get("scale", 1.0))},
    }
    for k, s in enumerate(cfg.get("shapes", [])):
        obj = os.path.join(base, str(s.get("obj")))
        try:
            with open(obj) as f:
                has_vn = any(line.startswith("vn ") for line in f)
        except OSError as e:
            raise Fail(f"shape {k}: cannot read OBJ {obj}: {e.strerror}")
        shape = {"type": "obj", "filename": obj, "face_normals": not has_vn,
                 "bsdf": {"type": "dielectric", "int_ior": float(s.get("int_ior", 1.5)),
                          "ext_ior": float(s.get("ext_ior", 1.0))}}
        for side in ("interior", "exterior"):
            m = medium(s.get(f"{side}_sigma_t"))
            if m:
                shape[side] = m
        scene[f"shape_{k}"] = shape
    return scene


def read_rgb(mi, path):
    try:
        bmp = mi.Bitmap(path)
    except Exception as e:
        raise Fail(f"cannot read environment {path}: {str(e).splitlines()[0]}")
    return np.array(bmp.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))


def render(mi, cfg, env_rgb, out, base="."):
    t0 = time.perf_counter()
    scene = mi.load_dict(scene_dict(mi, cfg, env_rgb, base))
    img = np.array(mi.render(scene), dtype=np.float32)
    seconds = time.perf_counter() - t0
    mi.Bitmap(img, mi.Bitmap.PixelFormat.RGB).write(out)
    return seconds


def self_test(mi):
    import drjit as dr
    ok = True
    # 1. Mitsuba's envmap lookup equals vnm's, on a random map, at random and edge directions.
    rng = np.random.default_rng(1)
    rgb = rng.random((6, 12, 3), dtype=np.float32)
    emitter = mi.load_dict({"type": "envmap", "bitmap": env_bitmap(mi, rgb)})
    # (The exact poles x = z = 0 are left out: their azimuth is undefined, atan2 of signed zeros.)
    dirs = list(rng.normal(size=(200, 3))) + [(1e-3, 1, 2e-3), (-1e-3, -1, 1e-3), (0, 0, -1),
                                               (1e-4, 0.3, -1), (-1e-4, 0.3, -1), (0.1, -1, 0)]
    err = 0.0
    for d in dirs:
        d = np.asarray(d, float) / np.linalg.norm(d)
        si = dr.zeros(mi.SurfaceInteraction3f)
        si.wi = mi.Vector3f(*(float(-c) for c in d))
        got = np.array(emitter.eval(si)).ravel()[:3]
        err = max(err, float(np.abs(got - vnm_lookup(rgb, d)).max()))
    print(f"{'PASS' if err < 1e-5 else 'FAIL'} envmap lookup == vnm lookup (max abs err {err:.2e})")
    ok &= err < 1e-5
    # 2. Rendered patches (texels within 2.5 deg of a direction) land where a pinhole camera
    # (right = forward x up) projects that direction; read back from the written EXR.
    def dirn(az, el):  # vnm: azimuth from +z towards +x, elevation towards +y
        az, el = math.radians(az), math.radians(el)
        return np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])

    H, W = 256, 512
    jj, ii = np.mgrid[0:H, 0:W]
    phi, theta = 2 * np.pi * ((ii + 0.5) / W - 0.5), np.pi * (jj + 0.5) / H
    tex = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)], -1)
    cases = [("+x (u=0.75, v=0.5)", dirn(90, 0), {0: dirn(90, 0)}),
             ("+z up 30 deg (u=0.5, v=1/3)", dirn(0, 30), {1: dirn(0, 30)}),
             ("looking +z: R at +x side, B at -x side, G up", dirn(0, 0),
              {0: dirn(15, 0), 2: dirn(-15, 0), 1: dirn(0, 10)})]
    n, fov, up = 64, 60.0, np.array([0.0, 1.0, 0.0])
    with tempfile.TemporaryDirectory() as tmp:
        for name, f, patches in cases:
            env = np.zeros((H, W, 3), np.float32)
            for ch, d in patches.items():
                env[..., ch] += 100.0 * (tex @ d > math.cos(math.radians(2.5)))
            cfg = {"width": n, "height": n, "spp": 16, "max_depth": 4, "environment": {},
                   "camera": {"origin": [0, 0, 0], "target": f.tolist(), "up": up.tolist(),
                              "fov_y_deg": fov}}
            render(mi, cfg, env, os.path.join(tmp, "t.exr"))
            img = read_rgb(mi, os.path.join(tmp, "t.exr"))
            r = np.cross(f, up) / np.linalg.norm(np.cross(f, up))
            t, ys, xs = math.tan(math.radians(fov) / 2), *(np.mgrid[0:n, 0:n] + 0.5)
            for ch, d in patches.items():
                ex, ey = n / 2 * (1 + d @ r / (d @ f) / t), n / 2 * (1 - d @ np.cross(r, f) / (d @ f) / t)
                wgt = img[..., ch] / img[..., ch].sum()
                cx, cy = (xs * wgt).sum(), (ys * wgt).sum()
                good = math.hypot(cx - ex, cy - ey) < 0.75
                ok &= good
                print(f"{'PASS' if good else 'FAIL'} {name}: {'RGB'[ch]} patch at pixel "
                      f"({cx:.2f}, {cy:.2f}), expected ({ex:.2f}, {ey:.2f})")
    return ok


def main(argv):
    variant = None
    if "--variant" in argv[:-1]:
        i = argv.index("--variant")
        variant, argv = argv[i + 1], argv[:i] + argv[i + 2:]
    if np is None:
        print("numpy is not installed", file=sys.stderr)
        return 3
    try:
        if find_llvm():  # before the import: drjit reads DRJIT_LIBLLVM_PATH when it starts
            variant = variant or "llvm_ad_rgb"
        variant = variant or "scalar_rgb"
        import mitsuba as mi
    except ImportError:
        print("mitsuba is not installed", file=sys.stderr)
        return 3
    mi.set_variant(variant)
    if argv == ["--self-test"]:
        ok = self_test(mi)
        print(f"{'PASS' if ok else 'FAIL'} self-test ({variant})")
        return 0 if ok else 1
    if len(argv) != 2:
        raise Fail("usage: mitsuba_render.py scene.json out.exr | --self-test")
    try:
        with open(argv[0]) as f:
            cfg = json.load(f)
    except (OSError, ValueError) as e:
        raise Fail(f"cannot read scene {argv[0]}: {e}")
    base = os.path.dirname(os.path.abspath(argv[0]))
    env = cfg.get("environment") or {}
    if "exr" not in env:
        raise Fail("scene JSON: environment.exr missing")
    rgb = read_rgb(mi, os.path.join(base, env["exr"]))
    print(f"{render(mi, cfg, rgb, argv[1], base):.3f}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"mitsuba_render: {msg}", file=sys.stderr)
        sys.exit(1)

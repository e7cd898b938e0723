//! Base-colour textures of opaque surfaces: glTF `baseColorTexture` (image file, sampler wrap,
//! `KHR_texture_transform`, embedded data URI) and MTL `map_Kd` with `vt`, their texture
//! coordinates carried through the importers' vertex splits.

use std::path::Path;

use vnm_bake::{load_scene, Scene, TextureWrap};

fn load(path: &Path) -> Scene {
    load_scene(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A 4x2 image of distinct texels: texel `(x, y)` is `(60 x, 100 y, 7, 255)`.
fn write_png(path: &Path) -> Vec<u8> {
    let mut pixels = Vec::new();
    for y in 0..2u8 {
        for x in 0..4u8 {
            pixels.extend([60 * x, 100 * y, 7, 255]);
        }
    }
    image::save_buffer(path, &pixels, 4, 2, image::ExtendedColorType::Rgba8).unwrap();
    pixels
}

/// A glTF of a jelly cube (a medium) and a floor quad of material `floor` with TEXCOORD_0
/// `uvs`, the images `images` and textures `textures` (JSON arrays' items).
fn write_gltf(
    dir: &Path,
    floor: &str,
    uvs: [[f32; 2]; 4],
    images: &str,
    samplers: &str,
) -> std::path::PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    let put = |bin: &mut Vec<u8>, values: &[f32]| {
        values
            .iter()
            .for_each(|v| bin.extend_from_slice(&v.to_le_bytes()))
    };
    // The cube: 8 corners, 12 triangles.
    let corners: Vec<f32> = (0..8)
        .flat_map(|i| [(i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32])
        .collect();
    put(&mut bin, &corners);
    let cube: [u32; 36] = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    cube.iter()
        .for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
    let floor_at = bin.len();
    put(
        &mut bin,
        &[
            -2.0, -1.0, -2.0, 2.0, -1.0, -2.0, 2.0, -1.0, 2.0, -2.0, -1.0, 2.0,
        ],
    );
    let uv_at = bin.len();
    put(&mut bin, &uvs.concat());
    let index_at = bin.len();
    [0u32, 2, 1, 0, 3, 2]
        .iter()
        .for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_materials_volume", "KHR_texture_transform"],
  "buffers": [{{"uri": "scene.bin", "byteLength": {len}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 96}},
    {{"buffer": 0, "byteOffset": 96, "byteLength": 144}},
    {{"buffer": 0, "byteOffset": {floor_at}, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": {uv_at}, "byteLength": 32}},
    {{"buffer": 0, "byteOffset": {index_at}, "byteLength": 24}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}},
    {{"bufferView": 1, "componentType": 5125, "count": 36, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2, -1, -2], "max": [2, -1, 2]}},
    {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 4, "componentType": 5125, "count": 6, "type": "SCALAR"}}],
  "meshes": [
    {{"name": "cube", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}},
    {{"name": "floor", "primitives": [{{"attributes": {{"POSITION": 2, "TEXCOORD_0": 3}}, "indices": 4, "material": 1}}]}}],
  "materials": [
    {{"name": "jelly", "extensions": {{"KHR_materials_volume": {{"attenuationColor": [0.5, 0.5, 0.5], "attenuationDistance": 1.0}}}}}},
    {floor}],
  "images": [{images}],
  "samplers": [{samplers}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "nodes": [{{"mesh": 0}}, {{"name": "floor", "mesh": 1}}],
  "scenes": [{{"nodes": [0, 1]}}], "scene": 0}}"#,
        len = bin.len(),
    );
    let path = dir.join("scene.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn a_gltf_base_color_texture_is_read_with_its_sampler_and_transform() {
    let dir = tempfile::tempdir().unwrap();
    let pixels = write_png(&dir.path().join("wood.png"));
    let floor = r#"{"name": "wood", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 1.0, 1.0], "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.0], "scale": [0.5, 2.0]}}}}}"#;
    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    // glTF: 33071 clamp to edge, 33648 mirrored repeat.
    let sampler = r#"{"wrapS": 33071, "wrapT": 33648}"#;
    let scene = load(&write_gltf(
        dir.path(),
        floor,
        uvs,
        r#"{"uri": "wood.png"}"#,
        sampler,
    ));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.opaque.len(), 1);
    let floor = &scene.opaque[0];
    assert_eq!(
        floor.material.base_color,
        [0.5, 1.0, 1.0],
        "the factor is kept"
    );
    let texture = floor.texture.as_ref().expect("a texture");
    assert_eq!((texture.image.width, texture.image.height), (4, 2));
    assert_eq!(texture.image.pixels, pixels);
    assert_eq!(
        texture.image.wrap,
        [TextureWrap::ClampToEdge, TextureWrap::MirroredRepeat]
    );
    // Scaled by (0.5, 2), then offset by (0.25, 0): one per vertex (glTF's flat normals split
    // none of the quad's four, which share its face).
    assert_eq!(texture.uvs.len(), floor.mesh.positions.len());
    let mut got: Vec<[f32; 2]> = texture.uvs.clone();
    got.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let want = [[0.25, 0.0], [0.25, 2.0], [0.75, 0.0], [0.75, 2.0]];
    assert_eq!(got, want);
    // Texel (1, 0) at its centre, sRGB 60 -> linear 0.0452; texel (3, 1): 180/255, 100/255.
    let t = texture.image.sample([1.5 / 4.0, 0.25]);
    assert!((t[0] - vnm_bake::srgb_to_linear(60)).abs() < 1e-6, "{t:?}");
    let t = texture.image.sample([3.5 / 4.0, 0.75]);
    assert!((t[1] - vnm_bake::srgb_to_linear(100)).abs() < 1e-6, "{t:?}");
}

#[test]
fn an_embedded_gltf_image_is_read_and_a_broken_one_is_warned() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("tmp.png");
    write_png(&png);
    let bytes = std::fs::read(&png).unwrap();
    let uri = format!(
        r#"{{"uri": "data:image/png;base64,{}"}}"#,
        base64_encode(&bytes)
    );
    let floor = r#"{"name": "wood", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}"#;
    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let scene = load(&write_gltf(dir.path(), floor, uvs, &uri, "{}"));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let texture = scene.opaque[0].texture.as_ref().expect("a texture");
    assert_eq!(
        texture.image.wrap,
        [TextureWrap::Repeat; 2],
        "glTF's default"
    );
    assert_eq!(texture.uvs.len(), 4);
    // A PNG that is not one: the factor alone, the image and the reason named.
    let scene = load(&write_gltf(
        dir.path(),
        floor,
        uvs,
        r#"{"uri": "data:image/png;base64,AAAA"}"#,
        "{}",
    ));
    assert!(scene.opaque[0].texture.is_none());
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0]
            .starts_with("material \"wood\" (opaque): baseColorTexture not read (image 0: ")
            && scene.warnings[0].ends_with("its factor was used"),
        "{}",
        scene.warnings[0]
    );
}

/// Standard base64 (RFC 4648) with padding: the test's own, so the test needs no crate.
fn base64_encode(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn an_obj_map_kd_is_read_with_its_vt_through_the_crease_split() {
    let dir = tempfile::tempdir().unwrap();
    let pixels = write_png(&dir.path().join("checker.png"));
    // A box floor without `vn`: its crease normals split each corner into three vertices, and
    // each takes the `vt` of its own corner. `vt` u = x / 4 + 0.5, v = z / 4 + 0.5 (OBJ's v
    // up: vnm's is 1 - v).
    let mut obj = String::from("mtllib scene.mtl\no cube\nusemtl jelly\n");
    for p in [
        [0, 0, 0],
        [1, 0, 0],
        [1, 1, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [1, 1, 1],
        [0, 1, 1],
    ] {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    obj += "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";
    obj += "o floor\nusemtl wood\n";
    let corners = [
        [-2.0, -1.2, -2.0],
        [2.0, -1.2, -2.0],
        [2.0, -1.2, 2.0],
        [-2.0, -1.2, 2.0],
        [-2.0, -1.0, -2.0],
        [2.0, -1.0, -2.0],
        [2.0, -1.0, 2.0],
        [-2.0, -1.0, 2.0],
    ];
    for c in corners {
        obj += &format!(
            "v {} {} {}\nvt {} {}\n",
            c[0],
            c[1],
            c[2],
            c[0] / 4.0 + 0.5,
            c[2] / 4.0 + 0.5
        );
    }
    for f in [
        [1, 2, 3, 4],
        [8, 7, 6, 5],
        [1, 5, 6, 2],
        [4, 3, 7, 8],
        [1, 4, 8, 5],
        [2, 6, 7, 3],
    ] {
        let face: Vec<String> = f.iter().map(|i| format!("{}/{}", i + 8, i)).collect();
        obj += &format!("f {}\n", face.join(" "));
    }
    std::fs::write(dir.path().join("scene.obj"), obj).unwrap();
    std::fs::write(
        dir.path().join("scene.mtl"),
        "newmtl jelly\nvnm_sigma_t 1 1 1\n\nnewmtl wood\nKd 1 1 1\nmap_Kd -s 1 1 1 checker.png\n",
    )
    .unwrap();
    let scene = load(&dir.path().join("scene.obj"));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let floor = &scene.opaque[0];
    let texture = floor.texture.as_ref().expect("map_Kd read");
    assert_eq!(texture.image.pixels, pixels);
    assert_eq!(floor.mesh.positions.len(), 24, "8 corners, 3 normals each");
    assert_eq!(texture.uvs.len(), 24);
    for (p, uv) in floor.mesh.positions.iter().zip(&texture.uvs) {
        let want = [p.x as f32 / 4.0 + 0.5, 1.0 - (p.z as f32 / 4.0 + 0.5)];
        assert!(
            (uv[0] - want[0]).abs() < 1e-6 && (uv[1] - want[1]).abs() < 1e-6,
            "{p}: {uv:?}, not {want:?}"
        );
    }
}

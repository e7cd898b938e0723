// The opaque surfaces' base-colour textures (group 1's `opaque_textures`, `opaque_sampler` and
// `opaque_texture_words`; crates/vnm-render/src/gpu/opaque_textures.rs). A surface's word is
// `layer | wrap_u << 16 | wrap_v << 24`, or NO_TEXTURE. CPU mirrors: `TextureWrap::fold` and
// `TextureImage::sample` in vnm-bake (the finest level).

#include "scene.wgsl"

const TEXTURE_WRAP_REPEAT: u32 = 0u;
const TEXTURE_WRAP_MIRRORED: u32 = 1u;

// Coordinate `t` (in image widths) folded into [0, 1] by `wrap`; a clamped one stops half a
// texel of level 0 short of the edges, so the repeating sampler does not blend in the far edge.
fn fold_texture_coordinate(t: f32, wrap: u32, texels: f32) -> f32 {
    if (wrap == TEXTURE_WRAP_REPEAT) {
        return t - floor(t);
    }
    if (wrap == TEXTURE_WRAP_MIRRORED) {
        let m = t - 2.0 * floor(t * 0.5);
        return select(m, 2.0 - m, m > 1.0);
    }
    let half_texel = 0.5 / texels;
    return clamp(t, half_texel, 1.0 - half_texel);
}

// The linear base-colour texture of opaque surface `surface` at `uv` (white without one),
// sampled trilinearly with the derivatives of the unfolded coordinates (`duv_dx`, `duv_dy`,
// taken in uniform control flow), so the mip level does not jump where a coordinate folds.
fn opaque_texel(surface: u32, uv: vec2<f32>, duv_dx: vec2<f32>, duv_dy: vec2<f32>) -> vec4<f32> {
    let word = opaque_texture_words[surface];
    if (word == NO_TEXTURE) {
        return vec4<f32>(1.0);
    }
    let texels = vec2<f32>(textureDimensions(opaque_textures));
    let folded = vec2<f32>(
        fold_texture_coordinate(uv.x, (word >> 16u) & 0xFFu, texels.x),
        fold_texture_coordinate(uv.y, (word >> 24u) & 0xFFu, texels.y),
    );
    let c = textureSampleGrad(opaque_textures, opaque_sampler, folded, word & 0xFFFFu, duv_dx, duv_dy);
    return vec4<f32>(c.rgb, 1.0);
}

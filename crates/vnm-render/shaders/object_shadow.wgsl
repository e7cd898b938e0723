// The object's coloured shadow at one light-map texel: the transmittance of the light's ray
// through the object, T = Ft(entry) exp(-tau(s_enter, s_exit)) Ft(exit), with s_enter, x_in,
// Ft(entry) from the light map (the VNM) and s_exit, x_exit, Ft(exit) from the light-exit map,
// and tau the gather's LUT lookup scaled to the actual chord:
// |x_exit - x_in| tau_LUT(s_enter, s_exit) / |p_enter - p_exit| (a light bake's table row
// s_exit at s_enter; the entry medium's sigma_t within one voxel, without a surface id or where
// the table lacks the pair). The including shader binds the light maps (`light_irradiance`,
// `light_vnm`, `light_position`), the light-exit maps (`exit_ft`, `exit_id`, `exit_position`)
// and the bake (scene.wgsl, lut.wgsl). Read by the ground pass and the caster pass.
// CPU twin: `shadow_transmittance` in crates/vnm-render/src/cpu/ground.rs.

struct ObjectShadow {
    // The light's ray at the texel meets the object (enters and leaves it).
    hit: bool,
    // Where it leaves the object (world units; where it hits).
    exit: vec3<f32>,
    // Its transmittance (1 where it misses).
    transmittance: vec3<f32>,
}

fn transmittance_at_texel(t: vec2<i32>) -> ObjectShadow {
    var out = ObjectShadow(false, vec3<f32>(0.0), vec3<f32>(1.0));
    let entry = textureLoad(light_position, t, 0);
    let exit = textureLoad(exit_position, t, 0);
    if (entry.w <= 0.5 || exit.w <= 0.5) {
        return out;
    }
    let ft_in = textureLoad(light_irradiance, t, 0).a;
    let ft_out = textureLoad(exit_ft, t, 0).r;
    let s_in = textureLoad(light_vnm, t, 0).r;
    let s_out = textureLoad(exit_id, t, 0).r;
    let chord = distance(entry.xyz, exit.xyz);
    var sigma = media.medium[u32(round(entry.w - 1.0))].sigma_t;
    // The pair LUT, or a light bake's table: row s_out (its footprint holds the entry texel's
    // id, see tables/cpu_search.rs) at s_in; the entry medium's sigma_t where the table lacks it.
    if (s_in != SENTINEL && s_out != SENTINEL && s_in != s_out) {
        let stored = distance(surface_point(s_in), surface_point(s_out));
        if (stored > 0.0) {
            if (scene.lut.mode == LUT_MODE_LIGHT) {
                let read = table_tau(s_out, s_in);
                if (read.found) {
                    sigma = read.value / stored;
                }
            } else {
                sigma = lut_tau(s_in, s_out) / stored;
            }
        }
    }
    out.hit = true;
    out.exit = exit.xyz;
    out.transmittance = ft_in * ft_out * exp(-sigma * chord);
    return out;
}

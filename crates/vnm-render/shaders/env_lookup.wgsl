// The prefiltered environment looked up by direction and roughness, and reflected by the
// object's and the opaque surfaces: what the environment and see-through passes share. Needs the bindings `env` (Environment uniforms), `env_sky`,
// `env_levels` and `env_sampler` of the including pass.
// CPU twin: crates/vnm-render/src/model/env_prefilter.rs (`specular`, `EnvMap::sample`).

// Number of specular levels above level 0 (LEVEL_ROUGHNESS in env_prefilter.rs).
const SPECULAR_LEVELS: f32 = 4.0;

fn env_uv(d_in: vec3<f32>) -> vec2<f32> {
    // Turned into the environment's frame (`FrameParams::env_from_object`).
    let d = (env.env_from_object * vec4<f32>(d_in, 0.0)).xyz;
    let l2 = dot(d, d);
    var n = vec3<f32>(0.0, 1.0, 0.0);
    if (l2 > 1e-30) {
        n = d * inverseSqrt(l2);
    }
    let u = atan2(n.x, n.z) / (2.0 * PI) + 0.5;
    let v = acos(clamp(n.y, -1.0, 1.0)) / PI;
    return vec2<f32>(u, v);
}

fn env_level(uv: vec2<f32>, level: u32) -> vec3<f32> {
    if (level == 0u) {
        return textureSampleLevel(env_sky, env_sampler, uv, 0.0).rgb;
    }
    return textureSampleLevel(env_levels, env_sampler, uv, i32(level) - 1, 0.0).rgb;
}

// P(d, roughness): the two levels around the roughness blended linearly (`specular` in
// env_prefilter.rs).
fn env_specular(d: vec3<f32>, roughness: f32) -> vec3<f32> {
    let r = select(1.0, clamp(roughness, 0.0, 1.0), roughness == roughness);
    let t = r * SPECULAR_LEVELS;
    let k = min(u32(floor(t)), u32(SPECULAR_LEVELS) - 1u);
    let f = t - f32(k);
    let uv = env_uv(d);
    let a = env_level(uv, k);
    if (f > 0.0) {
        return mix(a, env_level(uv, k + 1u), f);
    }
    return a;
}

// The mirror direction at a surface of normal `n_in` seen from `v_in`: the normal turned to the
// viewer, n.v, and the direction reflected about it.
struct Mirror {
    n: vec3<f32>,
    n_dot_v: f32,
    r: vec3<f32>,
}

fn mirror(n_in: vec3<f32>, v_in: vec3<f32>) -> Mirror {
    var v = vec3<f32>(0.0);
    if (dot(v_in, v_in) > 1e-30) {
        v = normalize(v_in);
    }
    var n = vec3<f32>(0.0, 1.0, 0.0);
    if (dot(n_in, n_in) > 1e-30) {
        n = normalize(n_in);
    }
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let n_dot_v = clamp(dot(n, v), 0.0, 1.0);
    var r = 2.0 * n_dot_v * n - v;
    if (dot(r, r) > 1e-30) {
        r = normalize(r);
    } else {
        r = n;
    }
    return Mirror(n, n_dot_v, r);
}

// P(r, roughness) times the Fresnel reflectance `f`; 0 where not finite.
fn mirrored(m: Mirror, roughness: f32, f: vec3<f32>) -> vec3<f32> {
    let l = env_specular(m.r, roughness) * f;
    return select(vec3<f32>(0.0), l, l >= vec3<f32>(0.0) & l < vec3<f32>(3.0e38));
}

// The environment a dielectric surface of normal `n_in`, relative ior `eta` and `roughness`
// reflects towards `v_in`: F(n.v) P(R, roughness) with F = 1 - Ft (`reflect_environment` in
// env_prefilter.rs).
fn reflect_environment(n_in: vec3<f32>, v_in: vec3<f32>, eta: f32, roughness: f32) -> vec3<f32> {
    let m = mirror(n_in, v_in);
    let f = 1.0 - fresnel_transmittance(eta, m.n_dot_v);
    if (!(f > 0.0)) {
        return vec3<f32>(0.0);
    }
    return mirrored(m, roughness, vec3<f32>(f));
}

// The environment reflected towards `v_in` by an opaque surface of normal `n_in` (turned to the
// viewer) of material `m` (`opaque_environment` in env_prefilter.rs): Schlick's F from
// F0 = mix(0.04, base, metallic).
fn opaque_environment(n_in: vec3<f32>, v_in: vec3<f32>, m: OpaqueMaterial) -> vec3<f32> {
    let lobe = mirror(n_in, v_in);
    let f0 = mix(vec3<f32>(0.04), m.base_color, m.metallic);
    let f = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - lobe.n_dot_v, 5.0);
    return mirrored(lobe, m.roughness, f);
}

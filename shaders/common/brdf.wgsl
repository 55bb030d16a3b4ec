// Metallic-roughness BRDF (glTF 2.0 appendix B): Lambert diffuse plus GGX specular with
// the height-correlated Smith visibility term and Schlick's Fresnel. The CPU copy used
// by the scene tests is tests/src/shading.rs; keep the two equal.

const PI: f32 = 3.14159265358979;
const MIN_ROUGHNESS: f32 = 0.045;

fn fresnel_schlick(f0: vec3<f32>, cos_theta: f32) -> vec3<f32> {
    return f0 + (vec3<f32>(1.0) - f0) * pow(clamp(1.0 - cos_theta, 0.0, 1.0), 5.0);
}

fn distribution_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

fn visibility_smith_ggx_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-6);
}

struct SurfaceParams {
    base_color: vec3<f32>,
    metallic: f32,
    roughness: f32,
}

// Reflected radiance per unit incoming irradiance (already multiplied by N.L).
fn brdf_times_cos(s: SurfaceParams, n: vec3<f32>, v: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) {
        return vec3<f32>(0.0);
    }
    let n_dot_v = max(dot(n, v), 1e-4);
    let h = normalize(v + l);
    let n_dot_h = max(dot(n, h), 0.0);
    let v_dot_h = max(dot(v, h), 0.0);
    let roughness = max(s.roughness, MIN_ROUGHNESS);
    let alpha = roughness * roughness;
    let f0 = mix(vec3<f32>(0.04), s.base_color, s.metallic);
    let f = fresnel_schlick(f0, v_dot_h);
    let specular = f * distribution_ggx(n_dot_h, alpha) * visibility_smith_ggx_correlated(n_dot_v, n_dot_l, alpha);
    let diffuse = (vec3<f32>(1.0) - f) * (1.0 - s.metallic) * s.base_color / PI;
    return (diffuse + specular) * n_dot_l;
}

//! CPU copy of `shaders/common/brdf.wgsl` and `lights.wgsl`, evaluated at ray-cast hits to
//! predict what the forward pass writes.

use engine::glam::Vec3;
use std::f32::consts::PI;

const MIN_ROUGHNESS: f32 = 0.045;

pub fn fresnel_schlick(f0: Vec3, cos_theta: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - cos_theta).clamp(0.0, 1.0).powi(5)
}

fn distribution_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

fn visibility_smith_ggx_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl).max(1e-6)
}

/// Outgoing radiance per unit irradiance from direction `l`, times N·L.
pub fn brdf_times_cos(base_color: Vec3, metallic: f32, roughness: f32, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return Vec3::ZERO;
    }
    let n_dot_v = n.dot(v).max(1e-4);
    let h = (v + l).normalize();
    let n_dot_h = n.dot(h).max(0.0);
    let v_dot_h = v.dot(h).max(0.0);
    let alpha = roughness.max(MIN_ROUGHNESS).powi(2);
    let f0 = Vec3::splat(0.04).lerp(base_color, metallic);
    let f = fresnel_schlick(f0, v_dot_h);
    let specular = f * distribution_ggx(n_dot_h, alpha) * visibility_smith_ggx_correlated(n_dot_v, n_dot_l, alpha);
    let diffuse = (Vec3::ONE - f) * (1.0 - metallic) * base_color / PI;
    (diffuse + specular) * n_dot_l
}

/// Direction to the light (unit) and the irradiance it delivers at `p` before N·L, as
/// `sample_light` in `shaders/common/lights.wgsl` computes it.
pub fn sample_light(
    light: &engine::components::Light,
    global: &engine::components::GlobalTransform,
    p: Vec3,
) -> (Vec3, Vec3) {
    use engine::components::LightKind;
    let radiance = Vec3::from(light.color) * light.intensity;
    let dir = global.forward();
    let (range, cone) = match light.kind {
        LightKind::Directional => return (-dir, radiance),
        LightKind::Point { range } => (range, None),
        LightKind::Spot {
            range,
            inner_deg,
            outer_deg,
        } => (
            range,
            Some((inner_deg.to_radians().cos(), outer_deg.to_radians().cos())),
        ),
    };
    let offset = global.translation() - p;
    let dist2 = offset.length_squared().max(1e-8);
    let to_light = offset / dist2.sqrt();
    let ratio = dist2 / (range * range);
    let window = (1.0 - ratio * ratio).clamp(0.0, 1.0);
    let mut attenuation = window * window / dist2;
    if let Some((cos_inner, cos_outer)) = cone {
        let cos_angle = (-to_light).dot(dir);
        let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer).max(1e-4)).clamp(0.0, 1.0);
        attenuation *= t * t;
    }
    (to_light, radiance * attenuation)
}

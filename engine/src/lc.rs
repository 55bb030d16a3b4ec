//! The local-correction math on the CPU: a line-for-line twin of `local_correct` in
//! `shaders/common/local_correction.wgsl`, for CPU references, tools and the property tests
//! (which also check, on the GPU, that the two agree).

use glam::{Mat4, Vec3};

/// Stand-in for infinity, as in the WGSL.
pub const LC_FAR: f32 = 1e30;

/// The lookup vector H - C for a ray from `p` along `d` in the proxy box that
/// `world_to_box` maps to [-1, 1]^3, for a probe baked at `bake_position`.
pub fn local_correct(p: Vec3, d: Vec3, world_to_box: &Mat4, bake_position: Vec3) -> Vec3 {
    let p_box = world_to_box.transform_point3(p);
    let d_box = world_to_box.transform_vector3(d);
    let zero = d_box.cmpeq(Vec3::ZERO);
    let exit_face = Vec3::select(d_box.cmpgt(Vec3::ZERO), Vec3::ONE, Vec3::NEG_ONE);
    let safe = Vec3::select(zero, Vec3::ONE, d_box);
    let t_exit = Vec3::select(zero, Vec3::splat(LC_FAR), (exit_face - p_box) / safe);
    let t = t_exit.min_element().max(0.0);
    let hit = p + t * d;
    hit - bake_position
}

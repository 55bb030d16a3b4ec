// Local correction of cubemap lookups (DESIGN.md §2.1; Lagarde & Zanuttini, "Local
// image-based lighting with parallax-corrected cubemaps", SIGGRAPH 2012; Bala, "Local
// cubemaps", ARM 2014). Every local-cubemap lookup goes through `local_correct`.

// Stand-in for infinity: WGSL has none, and 1/0 is not guaranteed to give one.
const LC_FAR: f32 = 1e30;

// The lookup vector for a ray from `p` along `d`, for a probe baked at `bake_position`
// whose proxy box maps to [-1, 1]^3 under `world_to_box` (an affine map: oriented boxes
// work because the ray parameter t is the same in world and box space).
// `p` must be inside the box. Returns H - C, H being where the ray leaves the box.
fn local_correct(p: vec3<f32>, d: vec3<f32>, world_to_box: mat4x4<f32>, bake_position: vec3<f32>) -> vec3<f32> {
    let p_box = (world_to_box * vec4<f32>(p, 1.0)).xyz;
    let d_box = (world_to_box * vec4<f32>(d, 0.0)).xyz;
    // Per axis, the exit distance through the face the ray heads for; a zero component
    // never exits through that axis' faces.
    let safe = select(d_box, vec3<f32>(1.0), d_box == vec3<f32>(0.0));
    let t_pos = (vec3<f32>(1.0) - p_box) / safe;
    let t_neg = (vec3<f32>(-1.0) - p_box) / safe;
    let t_exit = select(max(t_pos, t_neg), vec3<f32>(LC_FAR), d_box == vec3<f32>(0.0));
    let t = max(min(min(t_exit.x, t_exit.y), t_exit.z), 0.0);
    let hit = p + t * d;
    return hit - bake_position;
}

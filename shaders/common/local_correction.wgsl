// Local correction of cubemap lookups (docs/techniques.md; Lagarde & Zanuttini, "Local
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
    // Per axis, the exit distance through the face the ray heads for: the +1 face when
    // the component is positive, the -1 face when negative (the larger of the two slab
    // distances, found with one division). A zero component never exits through that
    // axis' faces.
    let zero = d_box == vec3<f32>(0.0);
    let exit_face = select(vec3<f32>(-1.0), vec3<f32>(1.0), d_box > vec3<f32>(0.0));
    let safe = select(d_box, vec3<f32>(1.0), zero);
    let t_exit = select((exit_face - p_box) / safe, vec3<f32>(LC_FAR), zero);
    let t = max(min(min(t_exit.x, t_exit.y), t_exit.z), 0.0);
    let hit = p + t * d;
    return hit - bake_position;
}

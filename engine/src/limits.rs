//! What the renderer can hold, which the scene loader checks before anything is drawn:
//! the probe atlas's slots and a cube's mip chain. Input: none (constants) or a face
//! size; output: counts. Below the loader and the renderer, so the loader need not reach
//! into the renderer for them.

/// Probe slots in the atlas: the most cubes whose 6 layers each fit a cube array under
/// WebGPU's guaranteed 256 array layers. The scene loader refuses more probes.
pub const MAX_PROBES: usize = 42;
/// Probes a scene may hold: the atlas keeps one slot spare for re-bakes.
pub const MAX_SCENE_PROBES: usize = MAX_PROBES - 1;
/// Point lights with a cube shadow map at most (`shadows.point_lights`); each takes six
/// layers of the point-shadow array, one a cube face.
pub const MAX_POINT_SHADOWS: usize = 4;
/// Planar views a frame renders at most (`reflections.planar_views`): each is a layer of
/// the planar target, and a re-render of what its mirror shows.
pub const MAX_PLANAR_VIEWS: usize = 4;

/// Mips of a full chain down to 1x1 from an edge of `size` texels (the one place this is
/// computed: material textures, probe cubes, the bake's scratch cube, the loader's check).
pub fn full_chain(size: u32) -> u32 {
    32 - size.leading_zeros()
}

//! What a finished bake's point saw: per face texel, the depth of the nearest surface
//! each bake pass drew, and the one visibility test the bake key makes with it (may a
//! box show in the bake?). The bake pass produces it from its depth layers
//! (`bake_pass.rs`), the bake file stores it (`cache.rs`), and the key judges against it
//! (`key.rs`).
//!
//! Inputs: the bake's depth layers, or a bake file's seen-depths cube. Output:
//! [`SeenDistances`] and its [`SeenDistances::may_see`] test.

use super::inputs::{FACE_BASES, FACE_FAR, FACE_NEAR};
use crate::assets::Aabb;
use crate::cube_file::CubeData;
use glam::{Mat4, Vec3};

/// The smallest f16 at or above `x` (x ≥ 0), as f32: a distance stored in a bake file,
/// rounded away from the bake point so the visibility test stays conservative.
fn f16_at_or_above(x: f32) -> f32 {
    let h = half::f16::from_f32(x);
    if h.to_f32() >= x {
        h.to_f32()
    } else {
        half::f16::from_bits(h.to_bits() + 1).to_f32()
    }
}

/// What a finished bake's point saw: for each face texel, the view depth (metres along
/// the face's forward axis) of the nearest surface the bake drew there, in the radiance
/// pass (every static draw) and in the transmittance pass (the boundary alone); the far
/// plane where it saw nothing. Faces in cube order, rows from the top. Values are
/// f16-representable, rounded up, so the file holds them exactly.
#[derive(Clone, Debug)]
pub struct SeenDistances {
    /// Which depths these are: unique to each made (a clone is the same depths), so a
    /// judgement's kept results (`key.rs`, `SeenMemo`) know they are of this bake.
    id: u64,
    size: u32,
    radiance: Vec<f32>,
    boundary: Vec<f32>,
    /// The farthest depth of each [`TILE`]-texel square of each face, of each pass: a
    /// box nearer than none of a tile's surfaces is hidden in all of it.
    radiance_tiles: Vec<f32>,
    boundary_tiles: Vec<f32>,
}

impl PartialEq for SeenDistances {
    /// The same depths, whichever bake made them.
    fn eq(&self, other: &Self) -> bool {
        (self.size, &self.radiance, &self.boundary) == (other.size, &other.radiance, &other.boundary)
    }
}

/// Every face of a cube, as a set of faces (bit i: face i).
pub const ALL_FACES: u8 = 0b11_1111;

/// Edge in texels of the tiles whose farthest depth [`SeenDistances`] keeps.
const TILE: usize = 8;

/// The farthest depth of each tile of each face of `depths` (faces of `size`²).
fn tile_maxima(size: usize, depths: &[f32]) -> Vec<f32> {
    let tiles = size.div_ceil(TILE);
    let mut out = vec![0.0f32; 6 * tiles * tiles];
    for (i, d) in depths.iter().enumerate() {
        let (face, y, x) = (i / (size * size), (i / size) % size, i % size);
        let t = &mut out[face * tiles * tiles + (y / TILE) * tiles + x / TILE];
        *t = t.max(*d);
    }
    out
}

impl SeenDistances {
    /// From each face texel's view depth in the radiance and transmittance passes.
    pub fn new(size: u32, radiance: Vec<f32>, boundary: Vec<f32>) -> Self {
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = size as usize;
        SeenDistances {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            radiance_tiles: tile_maxima(n, &radiance),
            boundary_tiles: tile_maxima(n, &boundary),
            size,
            radiance,
            boundary,
        }
    }

    /// Which depths these are (unique per bake, or per bake file read).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Face edge in texels.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// From the bake's depth layers (`ProbeBakePass`: transmittance faces 0-5, radiance
    /// faces 6-11), depths in [0, 1] of a perspective with planes `near` and `far`.
    pub fn from_depths(size: u32, near: f32, far: f32, layers: &[Vec<f32>]) -> Self {
        let view_depth = |d: f32| f16_at_or_above((far * near / (far - d.clamp(0.0, 1.0) * (far - near))).min(far));
        let flatten = |faces: &[Vec<f32>]| -> Vec<f32> { faces.iter().flatten().map(|d| view_depth(*d)).collect() };
        SeenDistances::new(size, flatten(&layers[6..12]), flatten(&layers[..6]))
    }

    /// A bake point that saw nothing at all in any direction: every draw may be seen.
    /// (What a key is judged against before a bake's depths are known: conservative.)
    pub fn unobstructed(size: u32) -> Self {
        let n = 6 * (size * size) as usize;
        SeenDistances::new(size, vec![FACE_FAR; n], vec![FACE_FAR; n])
    }

    /// As a bake file stores it: one level, R the radiance pass's depth, G the boundary's.
    pub fn to_cube(&self) -> CubeData {
        let mut bytes = Vec::with_capacity(self.radiance.len() * 8);
        for (r, b) in self.radiance.iter().zip(&self.boundary) {
            for v in [*r, *b, 0.0, 0.0] {
                bytes.extend_from_slice(&half::f16::from_f32(v).to_le_bytes());
            }
        }
        CubeData {
            size: self.size,
            format: crate::cube_file::TexelFormat::Rgba16Float,
            levels: vec![bytes],
        }
    }

    /// From a bake file's cube ([`SeenDistances::to_cube`]).
    pub fn from_cube(cube: &CubeData) -> Self {
        let texel = |t: &[u8], channel: usize| half::f16::from_le_bytes([t[2 * channel], t[2 * channel + 1]]).to_f32();
        let texels = cube
            .levels
            .first()
            .map(Vec::as_slice)
            .unwrap_or_default()
            .chunks_exact(8);
        SeenDistances::new(
            cube.size,
            texels.clone().map(|t| texel(t, 0)).collect(),
            texels.map(|t| texel(t, 1)).collect(),
        )
    }

    /// Of the faces `faces` (bit i: face i), those where something inside the box
    /// `local` (a mesh's bounds, placed in the world by `model`) may show in the bake from
    /// `c`: at some face texel centre the ray from `c` enters the box no farther than the
    /// surface the bake drew there (`boundary`: in the transmittance pass, whose depths
    /// lie at or beyond the radiance pass's, so it covers both). Exact for the box;
    /// conservative for the mesh it holds. The box is tested where the mesh is
    /// (oriented), not as its world-axis bounds: a tilted wall's world bounds are a
    /// room's worth of space. A box holding `c` may show in every face.
    pub fn seen_faces(&self, c: Vec3, local: &Aabb, model: &Mat4, boundary: bool, faces: u8) -> u8 {
        if local.is_empty() || faces == 0 {
            return 0;
        }
        let inverse = model.inverse();
        if !inverse.is_finite() {
            return faces;
        }
        let c_local = inverse.transform_point3(c);
        if (local.min.cmple(c_local) & c_local.cmple(local.max)).all() {
            return faces;
        }
        let (depths, tile_depths) = if boundary {
            (&self.boundary, &self.boundary_tiles)
        } else {
            (&self.radiance, &self.radiance_tiles)
        };
        let tiles = (self.size as usize).div_ceil(TILE);
        let n = self.size as usize;
        if depths.len() != 6 * n * n {
            return faces;
        }
        let (near, far) = (FACE_NEAR, FACE_FAR);
        let corners: [Vec3; 8] = std::array::from_fn(|i| {
            model.transform_point3(Vec3::new(
                if i & 1 == 0 { local.min.x } else { local.max.x },
                if i & 2 == 0 { local.min.y } else { local.max.y },
                if i & 4 == 0 { local.min.z } else { local.max.z },
            )) - c
        });
        // Texel centres of a face: s (and t) = (2i + 1) / n - 1.
        let texel_range = |lo: f32, hi: f32| -> Option<(usize, usize)> {
            let first = (((lo + 1.0) * n as f32 - 1.0) * 0.5).ceil().max(0.0);
            let last = (((hi + 1.0) * n as f32 - 1.0) * 0.5).floor().min(n as f32 - 1.0);
            (first <= last).then_some((first as usize, last as usize))
        };
        let mut seen = 0u8;
        for (face, (right, up, forward)) in FACE_BASES.iter().enumerate() {
            if faces & (1 << face) == 0 {
                continue;
            }
            let view: [Vec3; 8] = corners.map(|v| Vec3::new(v.dot(*right), v.dot(*up), v.dot(*forward)));
            if view.iter().all(|v| v.z <= near) {
                continue;
            }
            // What can show is the box's part past the near plane: its corners there
            // and where its edges cross the plane (corner i's neighbours differ from it
            // in one bit). The face sees the part's projection, which its points bound.
            let mut s_range = (f32::INFINITY, f32::NEG_INFINITY);
            let mut t_range = s_range;
            let mut take = |v: Vec3| {
                let (s, t) = (v.x / v.z, -v.y / v.z);
                s_range = (s_range.0.min(s), s_range.1.max(s));
                t_range = (t_range.0.min(t), t_range.1.max(t));
            };
            for (i, v) in view.iter().enumerate() {
                if v.z >= near {
                    take(*v);
                }
                for bit in [1usize, 2, 4] {
                    let w = view[i | bit];
                    if i & bit == 0 && (v.z < near) != (w.z < near) {
                        take(v.lerp(w, (near - v.z) / (w.z - v.z)).with_z(near));
                    }
                }
            }
            let (Some((i0, i1)), Some((j0, j1))) = (
                texel_range(s_range.0.max(-1.0), s_range.1.min(1.0)),
                texel_range(t_range.0.max(-1.0), t_range.1.min(1.0)),
            ) else {
                continue;
            };
            let face_depths = &depths[face * n * n..(face + 1) * n * n];
            let face_tiles = &tile_depths[face * tiles * tiles..(face + 1) * tiles * tiles];
            // No point of the box is nearer than its nearest corner (depth is linear).
            let nearest = view.iter().map(|v| v.z).fold(f32::INFINITY, f32::min).max(near);
            // A millimetre and a thousandth: depth-buffer precision at the far end.
            let in_front = |depth: f32, enter: f32| enter <= depth * 1.001 + 1e-3;
            let hit = |i: usize, j: usize| {
                let depth = face_depths[j * n + i];
                // The box enters no nearer than its nearest point: a surface in front of
                // that hides it here without casting the ray.
                if !in_front(depth, nearest) {
                    return false;
                }
                let s = (2 * i + 1) as f32 / n as f32 - 1.0;
                let t = (2 * j + 1) as f32 / n as f32 - 1.0;
                // An affine map keeps the ray's parameter (the view depth, d's forward
                // part being 1): test in the mesh's space.
                let d = inverse.transform_vector3(*forward + s * *right - t * *up);
                let inv = d.recip();
                let a = (local.min - c_local) * inv;
                let b = (local.max - c_local) * inv;
                let enter = a.min(b).max_element().max(near);
                let exit = a.max(b).min_element().min(far);
                enter <= exit && in_front(depth, enter)
            };
            // Only tiles holding a surface beyond the box's nearest point can show it.
            let shows = (j0 / TILE..=j1 / TILE).any(|tj| {
                (i0 / TILE..=i1 / TILE).any(|ti| {
                    in_front(face_tiles[tj * tiles + ti], nearest)
                        && ((tj * TILE).max(j0)..=(tj * TILE + TILE - 1).min(j1))
                            .any(|j| ((ti * TILE).max(i0)..=(ti * TILE + TILE - 1).min(i1)).any(|i| hit(i, j)))
                })
            });
            if shows {
                seen |= 1 << face;
            }
        }
        seen
    }

    /// Whether the box may show in any face ([`SeenDistances::seen_faces`] of all six).
    pub fn may_see(&self, c: Vec3, local: &Aabb, model: &Mat4, boundary: bool) -> bool {
        self.seen_faces(c, local, model, boundary, ALL_FACES) != 0
    }
}

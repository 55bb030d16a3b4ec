//! CPU-side asset storage: meshes (one primitive each) and decoded textures. Entities
//! refer to them by handle; the renderer uploads them to the GPU on first use.

pub mod gltf_check;
pub mod gltf_import;
pub mod primitives;
pub mod texture;

pub use crate::bounds::Aabb;
use crate::components::{MeshHandle, TextureHandle};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec2, Vec3};
pub use texture::{Filter, SamplerDesc, TextureData, Wrap};

/// Interleaved vertex, the only layout the renderer uses.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// Linear RGBA vertex colour (white when the source has none).
    pub color: [f32; 4],
    /// xyz tangent, w = bitangent sign (glTF convention).
    pub tangent: [f32; 4],
}

/// One drawable primitive: triangle list, 32-bit indices.
#[derive(Clone, Debug)]
pub struct MeshData {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub bounds: Aabb,
}

impl MeshData {
    /// Builds a mesh, computing bounds and (where the source had none) tangents.
    pub fn new(name: String, mut vertices: Vec<Vertex>, indices: Vec<u32>, has_tangents: bool) -> Self {
        if !has_tangents {
            compute_tangents(&mut vertices, &indices);
        }
        let mut bounds = Aabb::EMPTY;
        for v in &vertices {
            bounds.grow(Vec3::from(v.position));
        }
        MeshData {
            name,
            vertices,
            indices,
            bounds,
        }
    }

    /// The same surface with every triangle split into four (edge midpoints, attributes
    /// interpolated): 4x the triangles, for measuring how costs grow with them.
    pub fn subdivided(&self) -> MeshData {
        let mut vertices = self.vertices.clone();
        let mut indices = Vec::with_capacity(self.indices.len() * 4);
        let mid = |a: &Vertex, b: &Vertex| {
            let m = |x: &[f32], y: &[f32], out: &mut [f32]| {
                for i in 0..out.len() {
                    out[i] = (x[i] + y[i]) * 0.5;
                }
            };
            let mut v = *a;
            m(&a.position, &b.position, &mut v.position);
            m(&a.normal, &b.normal, &mut v.normal);
            m(&a.uv, &b.uv, &mut v.uv);
            m(&a.color, &b.color, &mut v.color);
            m(&a.tangent, &b.tangent, &mut v.tangent);
            v
        };
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]];
            let base = vertices.len() as u32;
            let (va, vb, vc) = (
                self.vertices[a as usize],
                self.vertices[b as usize],
                self.vertices[c as usize],
            );
            vertices.extend_from_slice(&[mid(&va, &vb), mid(&vb, &vc), mid(&vc, &va)]);
            let (ab, bc, ca) = (base, base + 1, base + 2);
            indices.extend_from_slice(&[a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca]);
        }
        MeshData {
            name: self.name.clone(),
            vertices,
            indices,
            bounds: self.bounds,
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// World-space triangles of this mesh under `model` (for CPU ray casts and tests).
    pub fn world_triangles(&self, model: &Mat4) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        let model = *model;
        self.indices
            .chunks_exact(3)
            .map(move |t| [0, 1, 2].map(|k| model.transform_point3(Vec3::from(self.vertices[t[k] as usize].position))))
    }
}

/// Per-vertex tangents from UV derivatives, accumulated over the triangles that share a
/// vertex and Gram-Schmidt orthogonalised against the normal.
fn compute_tangents(vertices: &mut [Vertex], indices: &[u32]) {
    let mut tan = vec![Vec3::ZERO; vertices.len()];
    let mut bit = vec![Vec3::ZERO; vertices.len()];
    for t in indices.chunks_exact(3) {
        let [i0, i1, i2] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let (p0, p1, p2) = (
            Vec3::from(vertices[i0].position),
            Vec3::from(vertices[i1].position),
            Vec3::from(vertices[i2].position),
        );
        let (w0, w1, w2) = (
            Vec2::from(vertices[i0].uv),
            Vec2::from(vertices[i1].uv),
            Vec2::from(vertices[i2].uv),
        );
        let (e1, e2) = (p1 - p0, p2 - p0);
        let (d1, d2) = (w1 - w0, w2 - w0);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 {
            continue;
        }
        let r = 1.0 / det;
        let sdir = (e1 * d2.y - e2 * d1.y) * r;
        let tdir = (e2 * d1.x - e1 * d2.x) * r;
        for i in [i0, i1, i2] {
            tan[i] += sdir;
            bit[i] += tdir;
        }
    }
    for (i, v) in vertices.iter_mut().enumerate() {
        let n = Vec3::from(v.normal);
        let t = tan[i] - n * n.dot(tan[i]);
        let t = if t.length_squared() > 1e-12 {
            t.normalize()
        } else {
            n.any_orthonormal_vector()
        };
        let w = if n.cross(t).dot(bit[i]) < 0.0 { -1.0 } else { 1.0 };
        v.tangent = [t.x, t.y, t.z, w];
    }
}

/// All CPU assets of a loaded scene.
#[derive(Default)]
pub struct Assets {
    pub meshes: Vec<MeshData>,
    pub textures: Vec<TextureData>,
}

impl Assets {
    pub fn add_mesh(&mut self, mesh: MeshData) -> MeshHandle {
        self.meshes.push(mesh);
        MeshHandle((self.meshes.len() - 1) as u32)
    }
    pub fn add_texture(&mut self, texture: TextureData) -> TextureHandle {
        self.textures.push(texture);
        TextureHandle((self.textures.len() - 1) as u32)
    }
    pub fn mesh(&self, h: MeshHandle) -> &MeshData {
        &self.meshes[h.0 as usize]
    }
    pub fn texture(&self, h: TextureHandle) -> &TextureData {
        &self.textures[h.0 as usize]
    }
}

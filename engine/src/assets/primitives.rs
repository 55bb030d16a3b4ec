//! Procedural meshes the scene format can name directly (`mesh: Cube`), so scenes and
//! tests need no external files for simple geometry. All are centred on the origin with
//! extent 1 (cube side 1, sphere diameter 1, plane 1x1 in XZ facing +Y).

use super::{MeshData, Vertex};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::f32::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Primitive {
    Cube,
    Sphere,
    Plane,
}

impl Primitive {
    pub fn mesh(self) -> MeshData {
        match self {
            Primitive::Cube => cube(),
            Primitive::Sphere => uv_sphere(64, 32),
            Primitive::Plane => plane(),
        }
    }
}

fn vertex(p: Vec3, n: Vec3, uv: [f32; 2]) -> Vertex {
    Vertex {
        position: p.into(),
        normal: n.into(),
        uv,
        color: [1.0; 4],
        tangent: [0.0; 4],
    }
}

/// Unit cube, 4 vertices per face so each face has its own normal and full UV square.
pub fn cube() -> MeshData {
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    let mut vertices = Vec::with_capacity(24);
    let mut indices = Vec::with_capacity(36);
    for (n, u, v) in faces {
        let base = vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = (n + u * su + v * sv) * 0.5;
            vertices.push(vertex(p, n, [(su + 1.0) * 0.5, (1.0 - sv) * 0.5]));
        }
        indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    MeshData::new("cube".into(), vertices, indices, false)
}

/// Sphere of radius 0.5 with `segments` around Y and `rings` from pole to pole.
pub fn uv_sphere(segments: u32, rings: u32) -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for r in 0..=rings {
        let v = r as f32 / rings as f32;
        let theta = v * PI;
        for s in 0..=segments {
            let u = s as f32 / segments as f32;
            let phi = u * 2.0 * PI;
            // libm: bit-identical vertices on every platform (the bake hash covers them).
            let (st, ct, sp, cp) = (libm::sinf(theta), libm::cosf(theta), libm::sinf(phi), libm::cosf(phi));
            let n = Vec3::new(st * cp, ct, -st * sp);
            vertices.push(vertex(n * 0.5, n, [u, v]));
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            // Counter-clockwise seen from outside.
            if r != 0 {
                indices.extend_from_slice(&[a, b, a + 1]);
            }
            if r != rings - 1 {
                indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    MeshData::new("sphere".into(), vertices, indices, false)
}

/// 1x1 quad in the XZ plane, facing +Y.
pub fn plane() -> MeshData {
    let n = Vec3::Y;
    let vertices = vec![
        vertex(Vec3::new(-0.5, 0.0, 0.5), n, [0.0, 1.0]),
        vertex(Vec3::new(0.5, 0.0, 0.5), n, [1.0, 1.0]),
        vertex(Vec3::new(0.5, 0.0, -0.5), n, [1.0, 0.0]),
        vertex(Vec3::new(-0.5, 0.0, -0.5), n, [0.0, 0.0]),
    ];
    MeshData::new("plane".into(), vertices, vec![0, 1, 2, 0, 2, 3], false)
}

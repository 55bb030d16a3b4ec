//! A small CPU ray caster over the scene's own triangles: the independent reference GPU
//! images are checked against. Brute force per mesh, behind a per-mesh bounding-box test;
//! meant for test scenes of a few thousand triangles.

use engine::assets::Aabb;
use engine::components::{Camera, GlobalTransform, Material, MeshHandle};
use engine::glam::{Vec2, Vec3};
use engine::hecs::Entity;
use engine::scene::Scene;

#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
}

struct Triangle {
    p: [Vec3; 3],
    n: [Vec3; 3],
    uv: [Vec2; 3],
}

struct MeshInstance {
    entity: Entity,
    bounds: Aabb,
    material: Material,
    triangles: Vec<Triangle>,
}

#[derive(Clone, Debug)]
pub struct Hit {
    pub t: f32,
    pub position: Vec3,
    /// Interpolated vertex normal (unit), as the shaders see it.
    pub normal: Vec3,
    /// Geometric normal of the triangle (unit, winding order).
    pub face_normal: Vec3,
    pub uv: Vec2,
    pub entity: Entity,
    pub material: Material,
}

pub struct RayCaster {
    meshes: Vec<MeshInstance>,
}

fn ray_aabb(ray: &Ray, b: &Aabb, t_max: f32) -> bool {
    b.ray_entry(ray.origin, ray.dir).is_some_and(|t| t <= t_max)
}

/// Möller–Trumbore; returns (t, u, v) for hits in front of the origin.
fn ray_triangle(ray: &Ray, p: &[Vec3; 3]) -> Option<(f32, f32, f32)> {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let pv = ray.dir.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = ray.origin - p[0];
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = ray.dir.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > 1e-5).then_some((t, u, v))
}

impl RayCaster {
    /// Collects every drawn mesh entity's triangles in world space (not hidden ones, such
    /// as a switchable in a state that removes it).
    pub fn new(scene: &Scene) -> Self {
        let mut meshes = Vec::new();
        for (entity, mesh, material, global) in scene
            .world
            .query::<(Entity, &MeshHandle, &Material, &GlobalTransform)>()
            .without::<&engine::components::Hidden>()
            .iter()
        {
            let data = scene.assets.mesh(*mesh);
            let normal_matrix = engine::glam::Mat3::from_mat4(global.0).inverse().transpose();
            let triangles = data
                .indices
                .chunks_exact(3)
                .map(|t| {
                    let v = [0, 1, 2].map(|k| &data.vertices[t[k] as usize]);
                    Triangle {
                        p: v.map(|v| global.0.transform_point3(Vec3::from(v.position))),
                        n: v.map(|v| (normal_matrix * Vec3::from(v.normal)).normalize()),
                        uv: v.map(|v| Vec2::from(v.uv)),
                    }
                })
                .collect();
            meshes.push(MeshInstance {
                entity,
                bounds: data.bounds.transformed(&global.0),
                material: material.clone(),
                triangles,
            });
        }
        RayCaster { meshes }
    }

    /// The nearest hit along `ray`, if any.
    pub fn cast(&self, ray: &Ray) -> Option<Hit> {
        self.cast_excluding(ray, &[])
    }

    /// The nearest hit along `ray` on any entity but those in `skip`.
    pub fn cast_excluding(&self, ray: &Ray, skip: &[Entity]) -> Option<Hit> {
        let mut best: Option<(f32, &MeshInstance, &Triangle, f32, f32)> = None;
        for mesh in self.meshes.iter().filter(|m| !skip.contains(&m.entity)) {
            let t_max = best.as_ref().map(|b| b.0).unwrap_or(f32::INFINITY);
            if !ray_aabb(ray, &mesh.bounds, t_max) {
                continue;
            }
            for tri in &mesh.triangles {
                if let Some((t, u, v)) = ray_triangle(ray, &tri.p) {
                    if best.as_ref().is_none_or(|b| t < b.0) {
                        best = Some((t, mesh, tri, u, v));
                    }
                }
            }
        }
        best.map(|(t, mesh, tri, u, v)| {
            let w = 1.0 - u - v;
            Hit {
                t,
                position: ray.origin + ray.dir * t,
                normal: (tri.n[0] * w + tri.n[1] * u + tri.n[2] * v).normalize(),
                face_normal: (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]).normalize(),
                uv: tri.uv[0] * w + tri.uv[1] * u + tri.uv[2] * v,
                entity: mesh.entity,
                material: mesh.material.clone(),
            }
        })
    }
}

/// A pinhole camera built from the camera entity's position, orientation and field of
/// view alone (not from the renderer's projection matrix), so a wrong projection, a
/// flipped axis or a wrong aspect in the renderer shows up as a mismatch.
pub struct Pinhole {
    pub position: Vec3,
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub tan_half_fov_y: f32,
    pub aspect: f32,
}

impl Pinhole {
    pub fn new(scene: &Scene, camera: Entity, size: (u32, u32)) -> Self {
        let (cam, global) = {
            let mut q = scene.world.query_one::<(&Camera, &GlobalTransform)>(camera);
            let (c, g) = q.get().expect("camera entity");
            (c.clone(), *g)
        };
        let forward = global.forward();
        let right = global.0.x_axis.truncate().normalize();
        let up = right.cross(forward).normalize();
        Pinhole {
            position: global.translation(),
            forward,
            right,
            up,
            tan_half_fov_y: (cam.fov_y_deg.to_radians() * 0.5).tan(),
            aspect: size.0 as f32 / size.1 as f32,
        }
    }

    /// The ray through the centre of pixel (x, y), y down from the top row.
    pub fn ray(&self, x: u32, y: u32, size: (u32, u32)) -> Ray {
        let sx = ((x as f32 + 0.5) / size.0 as f32) * 2.0 - 1.0;
        let sy = 1.0 - ((y as f32 + 0.5) / size.1 as f32) * 2.0;
        let dir =
            self.forward + self.right * (sx * self.tan_half_fov_y * self.aspect) + self.up * (sy * self.tan_half_fov_y);
        Ray {
            origin: self.position,
            dir: dir.normalize(),
        }
    }
}

/// Bilinear sample (repeat wrap, texel centres at half-integers) of a texture at `uv`,
/// in linear RGBA (sRGB textures decoded first, as the GPU does).
pub fn sample_texture(tex: &engine::assets::TextureData, uv: Vec2) -> engine::glam::Vec4 {
    let (w, h) = (tex.width as i64, tex.height as i64);
    let fetch = |x: i64, y: i64| {
        let (x, y) = (x.rem_euclid(w) as usize, y.rem_euclid(h) as usize);
        let i = (y * w as usize + x) * 4;
        let c = |k: usize| {
            let v = tex.rgba8[i + k];
            if tex.srgb && k < 3 {
                crate::srgb_to_linear(v)
            } else {
                v as f32 / 255.0
            }
        };
        engine::glam::Vec4::new(c(0), c(1), c(2), c(3))
    };
    let x = uv.x * w as f32 - 0.5;
    let y = uv.y * h as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = fetch(x0, y0).lerp(fetch(x0 + 1, y0), fx);
    let bottom = fetch(x0, y0 + 1).lerp(fetch(x0 + 1, y0 + 1), fx);
    top.lerp(bottom, fy)
}

//! What the Add menu makes: each kind of object with sensible defaults, placed where the
//! designer looks. Input: the built scene and the viewport's camera (or, with no
//! viewport, the scene's first camera); output: the new entity's description, which
//! `Editor::add` puts in the document as one undo step.
//!
//! Placement: the ray through the viewport's centre is cast against the static opaque
//! surfaces (through glass and moving objects); a new object sits on the surface it reaches within [`REACH`] (a cube or
//! sphere on top of it, a plane or mirror flat on it), or [`AHEAD`] metres in front of
//! the eye when it reaches none. A probe is baked from a point in the room's air before
//! that surface and its box is fitted to the room around it (`engine::probe_fit`).

use engine::components::LightKind;
use engine::glam::{EulerRot, Quat, Vec3};
use engine::render::CameraView;
use engine::scene::{CameraDesc, EntityDesc, LightDesc, MaterialDesc, MeshSource, ProbeDesc, Scene, TransformDesc};
use engine::static_geometry::StaticGeometry;

/// How far the placement ray looks for a surface (metres).
pub const REACH: f32 = 20.0;
/// Where a new object goes when the ray reaches no surface: this far ahead of the eye.
pub const AHEAD: f32 = 3.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewObject {
    Probe,
    DirectionalLight,
    PointLight,
    SpotLight,
    PlanarReflector,
    Cube,
    Plane,
    Sphere,
    Camera,
}

impl NewObject {
    pub const ALL: [NewObject; 9] = [
        NewObject::Probe,
        NewObject::DirectionalLight,
        NewObject::PointLight,
        NewObject::SpotLight,
        NewObject::PlanarReflector,
        NewObject::Cube,
        NewObject::Plane,
        NewObject::Sphere,
        NewObject::Camera,
    ];

    /// The menu entry (its accessible name).
    pub fn label(self) -> &'static str {
        match self {
            NewObject::Probe => "Probe",
            NewObject::DirectionalLight => "Directional light",
            NewObject::PointLight => "Point light",
            NewObject::SpotLight => "Spot light",
            NewObject::PlanarReflector => "Planar reflector",
            NewObject::Cube => "Cube",
            NewObject::Plane => "Plane",
            NewObject::Sphere => "Sphere",
            NewObject::Camera => "Camera from view",
        }
    }

    /// The new entity's name before it is made unique.
    pub fn base_name(self) -> &'static str {
        match self {
            NewObject::Probe => "probe",
            NewObject::DirectionalLight => "sun",
            NewObject::PointLight => "point_light",
            NewObject::SpotLight => "spot_light",
            NewObject::PlanarReflector => "mirror",
            NewObject::Cube => "cube",
            NewObject::Plane => "plane",
            NewObject::Sphere => "sphere",
            NewObject::Camera => "camera",
        }
    }
}

/// Where the designer looks from and along.
#[derive(Clone, Copy, Debug)]
pub struct Gaze {
    pub eye: Vec3,
    pub rotation: Quat,
}

impl Gaze {
    pub fn of_view(view: &CameraView) -> Gaze {
        let (_, rotation, eye) = view.view.inverse().to_scale_rotation_translation();
        Gaze { eye, rotation }
    }

    /// The scene's first camera, or a view framing the scene.
    pub fn of_scene(scene: &Scene) -> Gaze {
        scene
            .camera(None)
            .and_then(|c| CameraView::of_entity(&scene.world, c, 16.0 / 9.0))
            .map(|v| Gaze::of_view(&v))
            .unwrap_or_else(|| {
                let t = engine::scene::framing_transform(&scene.bounds(), &super::viewport_camera(), 16.0 / 9.0);
                Gaze {
                    eye: t.translation,
                    rotation: t.rotation,
                }
            })
    }

    /// Along the viewport ray under the pointer at `p` (in the viewport `rect`).
    pub fn through(view: &CameraView, rect: egui::Rect, p: egui::Pos2) -> Gaze {
        let (eye, dir) = super::handles::pointer_ray(view, rect, p);
        Gaze {
            eye,
            rotation: engine::components::Transform::looking_at(eye, eye + dir, Vec3::Y).rotation,
        }
    }

    pub fn forward(&self) -> Vec3 {
        self.rotation * Vec3::NEG_Z
    }
}

/// Where a glTF model (its origin at its base) goes for `gaze`: on the surface it
/// reaches, or ahead of the eye.
pub fn placement(scene: &Scene, gaze: &Gaze) -> [f32; 3] {
    rounded(surface(&static_surfaces(scene), gaze).map_or(gaze.eye + gaze.forward() * AHEAD, |(p, _)| p))
}

/// What placement and a new probe's fit see: the scene's static opaque surfaces.
fn static_surfaces(scene: &Scene) -> StaticGeometry {
    StaticGeometry::of_world(&scene.world, &scene.assets, &[])
}

/// Euler angles in degrees as scene files store them (yaw · pitch · roll).
pub(super) fn euler_deg(rotation: Quat) -> [f32; 3] {
    let (yaw, pitch, roll) = rotation.to_euler(EulerRot::YXZ);
    [pitch, yaw, roll].map(|a| a.to_degrees() + 0.0)
}

fn rounded(v: Vec3) -> [f32; 3] {
    v.to_array().map(|x| (x * 1000.0).round() / 1000.0 + 0.0)
}

/// The surface the gaze reaches (point and unit normal facing the eye), if any.
fn surface(geometry: &StaticGeometry, gaze: &Gaze) -> Option<(Vec3, Vec3)> {
    let forward = gaze.forward();
    geometry.cast(gaze.eye, forward, REACH).map(|hit| {
        let normal = if hit.normal.dot(forward) > 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        (hit.position, normal)
    })
}

/// The description of a new `kind` object (named `name`), placed for `gaze`.
pub fn describe(kind: NewObject, name: &str, scene: &Scene, gaze: &Gaze) -> EntityDesc {
    let forward = gaze.forward();
    // Built once: the placement ray and a new probe's fit both cast against it.
    let geometry = static_surfaces(scene);
    let hit = surface(&geometry, gaze);
    let ahead = gaze.eye + forward * AHEAD;
    let (point, normal) = hit.unwrap_or((ahead, Vec3::Y));
    let on_surface = Quat::from_rotation_arc(Vec3::Y, normal);
    let mut desc = EntityDesc::new(name);
    let place = |translation: Vec3, rotation: Quat, scale: f32| TransformDesc {
        translation: rounded(translation),
        rotation_deg: euler_deg(rotation),
        scale: [scale; 3],
        look_at: None,
    };
    let pointing = |from: Vec3| TransformDesc {
        translation: rounded(from),
        look_at: Some(rounded(point)),
        ..Default::default()
    };
    let grey = || {
        Some(MaterialDesc {
            base_color: Some([0.7, 0.7, 0.7, 1.0]),
            roughness: Some(0.6),
            ..Default::default()
        })
    };
    match kind {
        NewObject::Cube | NewObject::Sphere => {
            desc.transform = place(point + normal * 0.5, Quat::IDENTITY, 1.0);
            let primitive = if kind == NewObject::Cube {
                engine::assets::primitives::Primitive::Cube
            } else {
                engine::assets::primitives::Primitive::Sphere
            };
            desc.mesh = Some(MeshSource::Primitive(primitive));
            desc.material = grey();
        }
        NewObject::Plane | NewObject::PlanarReflector => {
            // Just off the surface, so the two do not fight for depth.
            desc.transform = place(point + normal * 0.01, on_surface, 2.0);
            desc.mesh = Some(MeshSource::Primitive(engine::assets::primitives::Primitive::Plane));
            desc.material = grey();
            if kind == NewObject::PlanarReflector {
                desc.material = Some(MaterialDesc {
                    base_color: Some([0.95, 0.95, 0.95, 1.0]),
                    metallic: Some(1.0),
                    roughness: Some(0.02),
                    ..Default::default()
                });
                desc.planar_reflector = Some(Default::default());
            }
        }
        NewObject::PointLight => {
            desc.transform = place(point + normal * 0.5, Quat::IDENTITY, 1.0);
            desc.light = Some(light(LightKind::Point { range: 8.0 }, 5.0, false));
        }
        NewObject::SpotLight => {
            desc.transform = pointing(gaze.eye + forward * 0.5);
            desc.light = Some(light(
                LightKind::Spot {
                    range: 12.0,
                    inner_deg: 20.0,
                    outer_deg: 30.0,
                },
                20.0,
                false,
            ));
        }
        NewObject::DirectionalLight => {
            // From above and behind the eye, shining on the point looked at.
            desc.transform = pointing(point + Vec3::new(0.0, 6.0, 0.0) - forward * 4.0);
            desc.light = Some(light(LightKind::Directional, 3.0, true));
        }
        NewObject::Camera => {
            desc.transform = place(gaze.eye, gaze.rotation, 1.0);
            desc.camera = Some(CameraDesc::default());
        }
        NewObject::Probe => {
            // In the room's air: before the surface, at most 1.5 m off it.
            let bake_point = match hit {
                Some((p, _)) => p - forward * (p.distance(gaze.eye) * 0.5).min(1.5),
                None => ahead,
            };
            desc.transform = place(bake_point, Quat::IDENTITY, 4.0);
            let existing = engine::render::scene_probes(&scene.world);
            let (resolution, mips) = existing
                .first()
                .map_or((128, None), |(_, p)| (p.resolution, Some(p.mips)));
            desc.probe = Some(ProbeDesc {
                bake_point: Some(rounded(bake_point)),
                influence: None,
                blend_margin: 0.5,
                resolution,
                mips,
                hide: Vec::new(),
            });
            let sample = engine::probe_fit::RoomSample::cast(&geometry, bake_point, engine::probe_fit::FIT_DIRECTIONS);
            if let Some(fit) = engine::probe_fit::fit_proxy(&sample) {
                desc.transform = crate::commands::probes::fitted_transform(&fit);
            }
        }
    }
    desc
}

/// A white light; `lc_shadows` only for lights outside the rooms (a sun): a lamp is
/// placed inside one, where LC shadows do not apply.
fn light(kind: LightKind, intensity: f32, lc_shadows: bool) -> LightDesc {
    LightDesc {
        kind,
        color: [1.0; 3],
        intensity,
        softness: 1.0,
        lc_shadows,
    }
}

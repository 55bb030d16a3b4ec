//! What the Add menu makes: each kind of object with sensible defaults, placed where the
//! designer looks. Input: the built scene and the viewport's camera (or, with no
//! viewport, the scene's first camera); output: the new entity's description, which
//! `Editor::add` puts in the document as one undo step. The other edits that add or
//! remove entities are here too: delete, duplicate, a switch state, a glTF file.
//!
//! Placement: the ray through the viewport's centre is cast against the static opaque
//! surfaces (through glass and moving objects); a new object sits on the surface it reaches within [`REACH`] (a cube or
//! sphere on top of it, a plane or mirror flat on it), or [`AHEAD`] metres in front of
//! the eye when it reaches none. A probe is baked from a point in the room's air before
//! that surface and its box is fitted to the room around it (`engine::render::probes::fit`).

use super::document::{EditGroup, Field};
use super::state::Editor;
use anyhow::{Context, Result};
use engine::components::LightKind;
use engine::glam::{Quat, Vec3};
use engine::render::CameraView;
use engine::scene::{CameraDesc, EntityDesc, LightDesc, MaterialDesc, MeshSource, ProbeDesc, Scene, TransformDesc};
use engine::static_geometry::StaticGeometry;
use std::path::Path;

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
                let t =
                    engine::scene::framing_transform(&scene.bounds(), &super::screen::viewport_camera(), 16.0 / 9.0);
                Gaze {
                    eye: t.translation,
                    rotation: t.rotation,
                }
            })
    }

    /// Along the viewport ray under the pointer at `p` (in the viewport `rect`).
    pub fn through(view: &CameraView, rect: egui::Rect, p: egui::Pos2) -> Gaze {
        let (eye, dir) = super::screen::pointer_ray(view, rect, p);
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
        rotation_deg: TransformDesc::rotation_deg_of(rotation),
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
            let existing = engine::components::scene_probes(&scene.world);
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
            let sample = engine::render::probes::fit::RoomSample::cast(
                &geometry,
                bake_point,
                engine::render::probes::fit::FIT_DIRECTIONS,
            );
            if let Some(fit) = engine::render::probes::fit::fit_proxy(&sample) {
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

/// The document edits that add and remove entities: delete, duplicate, an object of the
/// Add menu, a switch state, a glTF file; each one undo step, named uniquely.
impl Editor {
    pub fn delete_selected(&mut self) {
        if let Some(i) = self.selected_index() {
            let name = self.doc.file.entities[i].name.clone();
            self.doc.seal();
            self.doc.edit(EditGroup::Delete, |f| {
                f.entities.remove(i);
            });
            self.doc.seal();
            self.selected = None;
            self.status = format!("deleted {name}");
        }
    }

    pub fn duplicate_selected(&mut self) {
        if let Some(i) = self.selected_index() {
            let mut copy = self.doc.file.entities[i].clone();
            copy.name = self.unique_name(&copy.name);
            copy.transform.translation[0] += 1.0;
            let name = copy.name.clone();
            self.doc.seal();
            self.doc.edit(EditGroup::Duplicate, |f| f.entities.insert(i + 1, copy));
            self.doc.seal();
            self.status = format!("duplicated as {name}");
            self.selected = Some(name);
        }
    }

    /// Adds a new `kind` object where `gaze` looks (`create.rs`), selected, as one undo
    /// step.
    pub fn add(&mut self, kind: super::create::NewObject, gaze: &super::create::Gaze) {
        let name = self.unique_name(kind.base_name());
        let desc = super::create::describe(kind, &name, &self.scene, gaze);
        self.doc.seal();
        self.doc.edit(EditGroup::Add, |f| f.entities.push(desc));
        self.doc.seal();
        self.status = format!("added {name}");
        self.selected = Some(name);
    }

    /// Gives the selected static entity one more switch state (its first switch gets a
    /// state for its transform as it is, and one to edit), as one undo step.
    pub fn add_switch_state(&mut self) {
        let Some(i) = self.selected_index() else { return };
        let desc = &self.doc.file.entities[i];
        if desc.mobility != engine::components::Mobility::Static {
            self.status = format!(
                "{} is dynamic: only static entities switch (their probes re-bake)",
                desc.name
            );
            return;
        }
        let transform = Some(desc.transform);
        let mut switch = desc.switch.clone().unwrap_or_else(|| engine::scene::SwitchDesc {
            states: vec![engine::scene::SwitchStateDesc {
                name: "state_1".into(),
                transform,
                hidden: false,
            }],
            initial: "state_1".into(),
        });
        let name = (1..)
            .map(|k| format!("state_{k}"))
            .find(|n| switch.states.iter().all(|s| &s.name != n))
            .expect("unbounded");
        switch.states.push(engine::scene::SwitchStateDesc {
            name: name.clone(),
            transform,
            hidden: false,
        });
        let entity = desc.name.clone();
        self.doc.seal();
        self.doc.edit(EditGroup::entity(&entity, Field::Switch), |f| {
            f.entities[i].switch = Some(switch)
        });
        self.doc.seal();
        self.status = format!("{entity}: added switch state {name}");
    }

    /// Adds an entity that instances the glTF file at `file`, placed at `position`. A
    /// relative path is relative to the working folder or, when no such file is there,
    /// to the folder of the last glTF added (which it then remembers).
    pub fn add_gltf(&mut self, file: &Path, position: [f32; 3]) -> Result<()> {
        let file = match &self.gltf_folder {
            Some(folder) if file.is_relative() && !file.exists() && folder.join(file).exists() => folder.join(file),
            _ => file.to_path_buf(),
        };
        let file = file.as_path();
        let absolute = std::fs::canonicalize(file).with_context(|| format!("{}", file.display()))?;
        // Check it loads before it enters the document.
        let mut assets = engine::assets::Assets::default();
        engine::assets::gltf_import::load_gltf(&absolute, &mut assets)?;
        let scene_dir = std::fs::canonicalize(
            self.doc
                .path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new(".")),
        )?;
        let reference = relative_path(&scene_dir, &absolute);
        let stem = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or("model".into());
        let name = self.unique_name(&stem);
        let desc = EntityDesc {
            name: name.clone(),
            transform: engine::scene::TransformDesc {
                translation: position,
                ..Default::default()
            },
            mesh: Some(engine::scene::MeshSource::Gltf(reference)),
            ..EntityDesc::new(&name)
        };
        self.doc.seal();
        self.doc.edit(EditGroup::Add, |f| f.entities.push(desc));
        self.doc.seal();
        self.status = format!("added {name} from {}", file.display());
        self.gltf_folder = absolute.parent().map(Path::to_path_buf);
        self.selected = Some(name);
        Ok(())
    }

    fn unique_name(&self, base: &str) -> String {
        let stem = base.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_');
        let stem = if stem.is_empty() { base } else { stem };
        (1..)
            .map(|i| format!("{stem}_{i}"))
            .find(|n| self.index_of(n).is_none())
            .expect("unbounded")
    }
}

/// `target` relative to `base`, with `/` separators (as scene files store paths).
fn relative_path(base: &Path, target: &Path) -> String {
    let base: Vec<_> = base.components().collect();
    let target: Vec<_> = target.components().collect();
    let common = base.iter().zip(&target).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = std::iter::repeat_n("..".to_string(), base.len() - common).collect();
    parts.extend(
        target[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}

//! The scene file's format: the serde types of a `.ron` scene (entities with their
//! transform, mesh, material, light, camera, probe and motion descriptions, the render
//! settings, camera paths) and parsing text into them. Input: the file's text; output:
//! a [`SceneFile`], or a syntax error with the line and column. No checks of meaning
//! here: `build.rs` makes each description its component and checks it there.

use crate::assets::primitives::Primitive;
use crate::camera_path::CameraPath;
use crate::components::*;
use crate::error::{EngineError, Result};
use crate::settings::RenderSettings;
use glam::{EulerRot, Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    #[serde(default)]
    pub settings: RenderSettings,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub entities: Vec<EntityDesc>,
    /// Scripted camera paths (`game play --path NAME`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub camera_paths: Vec<CameraPath>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntityDesc {
    pub name: String,
    /// Name of an earlier entity whose transform this one is relative to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    #[serde(default)]
    pub transform: TransformDesc,
    #[serde(default)]
    pub mobility: Mobility,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshSource>,
    /// Overrides applied field by field on top of the mesh's own material(s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialDesc>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<LightDesc>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraDesc>,
    /// A local-cubemap probe whose proxy box is this entity's transform applied to the
    /// unit cube (translation = centre, rotation, scale = size).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<ProbeDesc>,
    /// Name of the probe this entity's lookups use alone (instead of blending).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe_pin: Option<String>,
    /// `Boundary` (default for static entities: baked into LC shadows) or `Interior`
    /// (not baked: casts shadow-map shadows). Dynamic entities are always `Interior`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadow_role: Option<ShadowRole>,
    /// Constant rotation about a world axis (e.g. a sun sweeping the sky).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin: Option<Spin>,
    /// This entity's surface is a planar reflector (plane: its position and +Y axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar_reflector: Option<PlanarReflector>,
    /// Moves around a closed loop of waypoints (dynamic entities only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathFollow>,
    /// Bobs up and down (dynamic entities only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bob: Option<Bob>,
    /// Time of day: this directional light follows the sun's arc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub day_cycle: Option<DayCycle>,
    /// The player collects this entity by coming within `radius` metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collectible: Option<Collectible>,
    /// Named states (a door open or shut): static for the bakes in its current state;
    /// switching re-bakes the probes it affects.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch: Option<SwitchDesc>,
}

/// A switchable's states and the one it starts in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchDesc {
    pub states: Vec<SwitchStateDesc>,
    pub initial: String,
}

/// One state: the entity's transform in it (its own when omitted), and whether it is
/// hidden (a shutter rolled away).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchStateDesc {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transform: Option<TransformDesc>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hidden: bool,
}

impl EntityDesc {
    /// An entity with only a name: static, at the origin, no components.
    pub fn new(name: &str) -> EntityDesc {
        EntityDesc {
            name: name.to_string(),
            parent: None,
            transform: TransformDesc::default(),
            mobility: Mobility::default(),
            mesh: None,
            material: None,
            light: None,
            camera: None,
            probe: None,
            probe_pin: None,
            shadow_role: None,
            spin: None,
            planar_reflector: None,
            path: None,
            bob: None,
            day_cycle: None,
            collectible: None,
            switch: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeDesc {
    /// World position the cube is baked from (C); the proxy box centre when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bake_point: Option<[f32; 3]>,
    /// Where the probe applies; the proxy box grown by `blend_margin` when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub influence: Option<BoxDesc>,
    /// Metres inside the influence faces over which the weight falls from 1 to 0.
    #[serde(default = "default_blend_margin")]
    pub blend_margin: f32,
    /// Face size in texels: a power of two in 8..=1024.
    #[serde(default = "default_probe_resolution")]
    pub resolution: u32,
    /// Radiance mips (level k for roughness k/(mips-1)); default down to 4x4 texels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mips: Option<u32>,
    /// Entities (with their children) left out of this probe's bake.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hide: Vec<String>,
}

fn default_blend_margin() -> f32 {
    0.5
}
fn default_probe_resolution() -> u32 {
    128
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDesc {
    pub center: [f32; 3],
    pub size: [f32; 3],
    #[serde(default)]
    pub rotation_deg: [f32; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MeshSource {
    /// A glTF/GLB file, relative to the scene file.
    Gltf(String),
    Primitive(Primitive),
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransformDesc {
    pub translation: [f32; 3],
    /// Euler angles in degrees: (pitch about X, yaw about Y, roll about Z), applied as
    /// yaw * pitch * roll.
    pub rotation_deg: [f32; 3],
    pub scale: [f32; 3],
    /// If set, replaces `rotation_deg` so the entity's -Z axis points at this point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub look_at: Option<[f32; 3]>,
}

impl Default for TransformDesc {
    fn default() -> Self {
        TransformDesc {
            translation: [0.0; 3],
            rotation_deg: [0.0; 3],
            scale: [1.0; 3],
            look_at: None,
        }
    }
}

impl TransformDesc {
    pub fn to_transform(&self) -> Transform {
        let translation = Vec3::from(self.translation);
        let rotation = match self.look_at {
            Some(target) => Transform::looking_at(translation, target.into(), Vec3::Y).rotation,
            None => {
                let [p, y, r] = self.rotation_deg.map(f32::to_radians);
                Quat::from_euler(EulerRot::YXZ, y, p, r)
            }
        };
        Transform {
            translation,
            rotation,
            scale: self.scale.into(),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialDesc {
    /// Linear RGBA.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_color: Option<[f32; 4]>,
    /// PNG/JPEG, relative to the scene file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_color_texture: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metallic: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emissive: Option<[f32; 3]>,
    /// PNG/JPEG multiplied by `emissive`, relative to the scene file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emissive_texture: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transmission: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ior: Option<f32>,
    /// IOR spread between red and blue (per-channel refraction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub double_sided: Option<bool>,
    /// Metres per texture repeat of world-aligned texture coordinates (walls, floors:
    /// the texture keeps its size whatever the entity's scale).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world_uv: Option<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    pub kind: LightKind,
    #[serde(default = "white")]
    pub color: [f32; 3],
    pub intensity: f32,
    /// LC shadow softness, transmittance mips per metre (0: hard).
    #[serde(default = "default_softness")]
    pub softness: f32,
    /// LC shadows for this light (default true; say false for a lamp inside the room).
    #[serde(default = "yes")]
    pub lc_shadows: bool,
}

fn yes() -> bool {
    true
}

fn default_softness() -> f32 {
    1.0
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraDesc {
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Default for CameraDesc {
    fn default() -> Self {
        CameraDesc {
            fov_y_deg: 60.0,
            near: 0.05,
            far: 200.0,
        }
    }
}

/// Parses scene text; `path` names the file in errors.
pub fn parse_scene(path: &Path, text: &str) -> Result<SceneFile> {
    ron::Options::default()
        .from_str::<SceneFile>(text)
        .map_err(|e| EngineError::SceneSyntax {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
}

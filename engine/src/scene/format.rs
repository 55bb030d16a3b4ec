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
use std::collections::BTreeMap;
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
    /// Named materials, which an entity's `material: (of: "name", …)` takes and
    /// overrides field by field: a material written once for every entity that uses it.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub materials: BTreeMap<String, MaterialDesc>,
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
    /// Overrides applied field by field on top of the mesh's own material(s); a name
    /// alone (`material: "stone"`) is short for `(of: "stone")`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "named_or_described"
    )]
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
    /// A part (a scene file of entities, relative to this one) placed here: its
    /// entities become this entity's children, named `<name>/<theirs>` (`instances.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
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
            instance: None,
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
    /// A rotation as `rotation_deg` writes it (pitch, yaw, roll in degrees, applied as
    /// yaw · pitch · roll): what [`TransformDesc::to_transform`] turns back into it.
    pub fn rotation_deg_of(rotation: Quat) -> [f32; 3] {
        let (yaw, pitch, roll) = rotation.to_euler(EulerRot::YXZ);
        // `+ 0.0` writes -0 as 0.
        [pitch, yaw, roll].map(|a| a.to_degrees() + 0.0)
    }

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
    /// The named material (of the scene's `materials`) these fields override; the
    /// fields left out are its.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub of: Option<String>,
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

/// An entity's `material`: a named material's name alone, short for `(of: "name")`, or
/// a description; `Some(…)` around either, or `None`.
fn named_or_described<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<MaterialDesc>, D::Error> {
    struct Material;
    impl<'de> serde::de::Visitor<'de> for Material {
        type Value = Option<MaterialDesc>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a material `(field: value, …)` or a named material's name")
        }
        fn visit_str<E: serde::de::Error>(self, name: &str) -> std::result::Result<Self::Value, E> {
            Ok(Some(MaterialDesc {
                of: Some(name.to_string()),
                ..MaterialDesc::default()
            }))
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> std::result::Result<Self::Value, A::Error> {
            MaterialDesc::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(Some)
        }
        fn visit_some<D2: serde::Deserializer<'de>>(self, d: D2) -> std::result::Result<Self::Value, D2::Error> {
            d.deserialize_any(Material)
        }
        fn visit_none<E: serde::de::Error>(self) -> std::result::Result<Self::Value, E> {
            Ok(None)
        }
    }
    d.deserialize_any(Material)
}

impl MaterialDesc {
    /// These fields over `base`'s: each one this leaves out is `base`'s (`of` is
    /// `base`'s too, none for a named material).
    pub fn over(&self, base: &MaterialDesc) -> MaterialDesc {
        MaterialDesc {
            of: base.of.clone(),
            base_color: self.base_color.or(base.base_color),
            base_color_texture: self
                .base_color_texture
                .clone()
                .or_else(|| base.base_color_texture.clone()),
            metallic: self.metallic.or(base.metallic),
            roughness: self.roughness.or(base.roughness),
            emissive: self.emissive.or(base.emissive),
            emissive_texture: self.emissive_texture.clone().or_else(|| base.emissive_texture.clone()),
            transmission: self.transmission.or(base.transmission),
            ior: self.ior.or(base.ior),
            dispersion: self.dispersion.or(base.dispersion),
            double_sided: self.double_sided.or(base.double_sided),
            world_uv: self.world_uv.or(base.world_uv),
        }
    }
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

/// Parses scene text; `path` names the file in errors. `Some(…)` is never needed and
/// always accepted (RON's `implicit_some`): an optional field takes its value plain. An
/// error gives the line and column, the field it is in (`entity "floor" › material ›
/// base_color`) and, for the usual mistakes, what to write instead.
pub fn parse_scene(path: &Path, text: &str) -> Result<SceneFile> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let syntax = |e: ron::error::SpannedError, field: String| {
        let hint = hint(&e.code, text_at(text, e.span.start));
        EngineError::SceneSyntax {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: format!("{field}{}{hint}", e.code),
        }
    };
    let mut de = ron::Deserializer::from_str_with_options(text, &options).map_err(|e| syntax(e, String::new()))?;
    let file: SceneFile = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = field_path(text, &options, e.path());
        let spanned = de.span_error(e.into_inner());
        syntax(spanned, field)
    })?;
    de.end().map_err(|e| syntax(de.span_error(e), String::new()))?;
    Ok(file)
}

/// The text from `at` (a 1-based line and column) on.
fn text_at(text: &str, at: ron::error::Position) -> &str {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(at.line.saturating_sub(1))
        .map(str::len)
        .sum();
    let rest = &text[line_start.min(text.len())..];
    let column = rest
        .char_indices()
        .nth(at.col.saturating_sub(1))
        .map_or(rest.len(), |(i, _)| i);
    &rest[column..]
}

/// `field › field: ` for the error's field path, entities named by their `name` (by
/// their place in the list when the names cannot be read).
fn field_path(text: &str, options: &ron::Options, path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    /// Only the entities' names: every other field is skipped, so a file with a
    /// mistake inside an entity still gives them.
    #[derive(Deserialize)]
    struct Names {
        #[serde(default)]
        entities: Vec<NameOnly>,
    }
    #[derive(Deserialize)]
    struct NameOnly {
        #[serde(default)]
        name: String,
    }
    let names = options.from_str::<Names>(text).map(|n| n.entities).unwrap_or_default();
    let mut parts: Vec<String> = Vec::new();
    let mut segments = path.iter().peekable();
    while let Some(segment) = segments.next() {
        match segment {
            Segment::Map { key } if key == "entities" => {
                if let Some(Segment::Seq { index }) = segments.peek() {
                    parts.push(match names.get(*index).filter(|n| !n.name.is_empty()) {
                        Some(n) => format!("entity \"{}\"", n.name),
                        None => format!("entity #{}", index + 1),
                    });
                    segments.next();
                } else {
                    parts.push(key.clone());
                }
            }
            Segment::Map { key } => parts.push(key.clone()),
            Segment::Seq { index } => parts.push(format!("[{index}]")),
            Segment::Enum { variant } => parts.push(variant.clone()),
            Segment::Unknown => {}
        }
    }
    match parts.is_empty() {
        true => String::new(),
        false => format!("{}: ", parts.join(" › ")),
    }
}

/// What to write instead, for the mistakes a hand-written scene makes: `rest` is the
/// text where the parser stopped.
fn hint(code: &ron::error::Error, rest: &str) -> &'static str {
    use ron::error::Error as E;
    let word = rest.trim_start();
    if word.starts_with("Some") && !matches!(code, E::NoSuchEnumVariant { .. }) {
        return " (this field is not optional: write its value without `Some(…)`)";
    }
    let number = word.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.');
    match code {
        E::SuggestRawIdentifier(_) | E::ExpectedIdentifier | E::ExpectedNamedStructLike(_) if number => {
            " (fields are written by name, `(name: value, …)`: e.g. `Point(range: 8.0)`, not `Point(8.0)`)"
        }
        E::ExpectedStructLike | E::ExpectedArray if number => {
            " (a tuple is needed here, e.g. `(1.0, 2.0, 3.0)` for a vector, not a single number)"
        }
        E::ExpectedStructLike | E::ExpectedNamedStructLike(_) => {
            " (a description is needed here: `(field: value, …)`; see docs/scenes.md)"
        }
        E::NoSuchStructField { .. } => " (docs/scenes.md lists every field)",
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SceneFile> {
        parse_scene(Path::new("level.ron"), text)
    }

    /// The message of the error `text` gives.
    fn error(text: &str) -> String {
        match parse(text) {
            Ok(_) => panic!("loads: {text}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn some_is_never_needed_and_still_accepted() {
        let plain = r#"(entities: [
            (name: "floor", mesh: Primitive(Plane), material: (base_color: (0.5, 0.5, 0.5, 1.0), roughness: 0.8)),
            (name: "lamp", light: (kind: Point(range: 6.0), intensity: 2.0)),
            (name: "probe", probe: (resolution: 64, mips: 5)),
        ])"#;
        let wrapped = r#"(entities: [
            (name: "floor", mesh: Some(Primitive(Plane)), material: Some((base_color: Some((0.5, 0.5, 0.5, 1.0)), roughness: Some(0.8)))),
            (name: "lamp", light: Some((kind: Point(range: 6.0), intensity: 2.0))),
            (name: "probe", probe: Some((resolution: 64, mips: Some(5)))),
        ])"#;
        assert_eq!(parse(plain).unwrap(), parse(wrapped).unwrap());
        let file = parse(plain).unwrap();
        assert_eq!(file.entities[2].probe.as_ref().unwrap().mips, Some(5));
        assert_eq!(file.entities[0].material.as_ref().unwrap().roughness, Some(0.8));
    }

    #[test]
    fn a_named_materials_name_alone_is_short_for_of() {
        let short =
            parse(r#"(entities: [(name: "a", material: "stone"), (name: "b", material: Some("stone"))])"#).unwrap();
        let long = parse(r#"(entities: [(name: "a", material: (of: "stone")), (name: "b", material: (of: "stone"))])"#)
            .unwrap();
        assert_eq!(short, long);
        // Inside a description, errors still name the field.
        let e = error(r#"(entities: [(name: "floor", material: (base_color: (1.0, 0.5)))])"#);
        assert!(e.contains(r#"entity "floor" › material › base_color"#), "{e}");
        let e = error(r#"(entities: [(name: "floor", material: 0.5)])"#);
        assert!(
            e.contains(r#"entity "floor" › material"#) && e.contains("named material's name"),
            "{e}"
        );
    }

    #[test]
    fn a_positional_value_where_fields_are_named_names_the_field_and_the_fix() {
        let e = error(r#"(entities: [(name: "a"), (name: "lamp", light: (kind: Point(8.0)))])"#);
        assert!(e.starts_with("level.ron:1:"), "{e}");
        assert!(e.contains(r#"entity "lamp" › light › kind"#), "{e}");
        assert!(e.contains("by name") && e.contains("Point(range: 8.0)"), "{e}");
    }

    #[test]
    fn some_on_a_field_that_is_not_optional_says_to_drop_it() {
        let e = error(r#"(entities: [(name: "hall_probe", probe: (resolution: Some(64)))])"#);
        assert!(e.contains(r#"entity "hall_probe" › probe › resolution"#), "{e}");
        assert!(e.contains("without `Some(…)`"), "{e}");
    }

    #[test]
    fn a_wrong_variant_names_the_field_and_the_variants() {
        let e = error(r#"(entities: [(name: "cone", mesh: Primitive(Cone))])"#);
        assert!(e.contains(r#"entity "cone" › mesh"#), "{e}");
        assert!(e.contains("Cube") && e.contains("Sphere") && e.contains("Plane"), "{e}");
    }

    #[test]
    fn a_number_where_a_tuple_is_needed_says_so() {
        let e = error(r#"(entities: [(name: "wall", transform: (translation: 2.0))])"#);
        assert!(e.contains(r#"entity "wall" › transform › translation"#), "{e}");
        assert!(e.contains("a tuple is needed"), "{e}");
    }

    #[test]
    fn an_unknown_field_names_the_entity_even_past_the_first() {
        let e = error(r#"(entities: [(name: "a"), (name: "b"), (name: "c", colour: (1.0, 0.0, 0.0))])"#);
        assert!(e.contains(r#"entity "c""#) && e.contains("colour"), "{e}");
        // A syntax error the names cannot be read past: the entity's place instead.
        let e = error(r#"(entities: [(name: "a"), (name: "b", transform: (translation: (1.0, 2.0, 3.0))"#);
        assert!(e.starts_with("level.ron:"), "{e}");
    }
}

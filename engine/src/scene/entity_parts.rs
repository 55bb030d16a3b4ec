//! Each part of an entity's description made its component, checked beside its type: a
//! transform within range with a positive scale, a light's colour, intensity and cone, a
//! camera's planes in order, a switch's named states (one visible), material overrides,
//! a planar reflector's scale, a spin's axis. Input: the descriptions and where they sit
//! (file, entity, state); output: components, or an error naming all three and the field.

use super::format::*;
use super::loaded::scene_err;
use crate::assets::{Assets, SamplerDesc, TextureData};
use crate::components::*;
use crate::error::Result;
use crate::ranges::{self, Range};
use glam::Vec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Where a description sits, for its errors: the scene file, the entity and, for a
/// switch state's own transform, the state.
pub(super) struct At<'a> {
    pub(super) path: &'a Path,
    pub(super) entity: &'a str,
    pub(super) state: Option<&'a str>,
    /// What `entity` names: an entity, or a named material of `materials:`.
    pub(super) kind: &'static str,
}

impl<'a> At<'a> {
    pub(super) fn new(path: &'a Path, entity: &'a str) -> At<'a> {
        At {
            path,
            entity,
            state: None,
            kind: "entity",
        }
    }

    /// The named material `name` of the scene's `materials:`.
    pub(super) fn material(path: &'a Path, name: &'a str) -> At<'a> {
        At {
            kind: "named material",
            ..At::new(path, name)
        }
    }

    /// The same entity, inside one of its switch states.
    pub(super) fn in_state(&self, state: &'a str) -> At<'a> {
        At {
            state: Some(state),
            ..*self
        }
    }

    pub(super) fn err(&self, message: String) -> crate::error::EngineError {
        let state = self.state.map(|s| format!(", switch state `{s}`")).unwrap_or_default();
        scene_err(self.path, format!("{} `{}`{state}: {message}", self.kind, self.entity))
    }

    /// Every one of `values` within `range` (NaN is within none).
    pub(super) fn in_range(&self, what: &str, values: &[f32], range: Range) -> Result<()> {
        match range.first_outside(values) {
            None => Ok(()),
            Some(v) if values.len() == 1 => Err(self.err(format!("{what} {v:?} is outside {range}"))),
            Some(v) => Err(self.err(format!("{what} {values:?} has {v:?}, outside {range}"))),
        }
    }
}

impl TransformDesc {
    /// The transform: a position, angles and a positive scale within their ranges, and a
    /// `look_at` point away from the position (else it has no direction).
    pub(super) fn build(&self, at: &At) -> Result<Transform> {
        at.in_range("translation", &self.translation, ranges::POSITION)?;
        at.in_range("rotation_deg", &self.rotation_deg, ranges::ANGLE_DEG)?;
        at.in_range("scale", &self.scale, ranges::SCALE)?;
        if let Some(target) = self.look_at {
            at.in_range("look_at", &target, ranges::POSITION)?;
            if Vec3::from(target).distance(Vec3::from(self.translation)) < 1e-4 {
                return Err(at.err(format!("look_at {target:?} is the entity's own position")));
            }
        }
        Ok(self.to_transform())
    }
}

impl LightDesc {
    /// The light: colour, intensity, softness and range within their ranges, a spot cone
    /// that opens within 90 degrees.
    pub(super) fn build(&self, at: &At) -> Result<Light> {
        at.in_range("light color", &self.color, ranges::UNIT)?;
        at.in_range("light intensity", &[self.intensity], ranges::INTENSITY)?;
        at.in_range("light softness", &[self.softness], ranges::SOFTNESS)?;
        match self.kind {
            LightKind::Directional => {}
            LightKind::Point { range } => at.in_range("point light range", &[range], ranges::SIZE)?,
            LightKind::Spot {
                range,
                inner_deg,
                outer_deg,
            } => {
                at.in_range("spot light range", &[range], ranges::SIZE)?;
                if !(0.0 <= inner_deg && inner_deg < outer_deg && outer_deg < 90.0) {
                    return Err(at.err(format!(
                        "spot cone needs 0 <= inner_deg < outer_deg < 90, got {inner_deg}, {outer_deg}"
                    )));
                }
            }
        }
        Ok(Light {
            kind: self.kind,
            color: self.color,
            intensity: self.intensity,
            softness: self.softness,
            lc_shadows: self.lc_shadows,
        })
    }
}

impl CameraDesc {
    /// The camera, named after its entity: a field of view below 180 degrees and
    /// ordered near and far planes.
    pub(super) fn build(&self, at: &At) -> Result<Camera> {
        let c = self;
        at.in_range("camera fov_y_deg", &[c.fov_y_deg], ranges::FOV_Y_DEG)?;
        at.in_range("camera near", &[c.near], ranges::NEAR)?;
        at.in_range("camera far", &[c.far], ranges::FAR)?;
        if c.far <= c.near {
            return Err(at.err(format!("camera far {} must be beyond near {}", c.far, c.near)));
        }
        Ok(Camera {
            name: at.entity.to_string(),
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
        })
    }
}

impl SwitchDesc {
    /// The component: a static entity with two or more uniquely named states, starting in
    /// `initial`; a state without a transform keeps the entity's own.
    pub(super) fn build(&self, at: &At, desc: &EntityDesc) -> Result<Switchable> {
        if desc.mobility != Mobility::Static {
            return Err(at.err(
                "a switch belongs on a static entity (it is baked in its current state; dynamic objects never re-bake)"
                    .to_string(),
            ));
        }
        if self.states.len() < 2 {
            return Err(at.err(format!("a switch needs two or more states, got {}", self.states.len())));
        }
        let mut states = Vec::with_capacity(self.states.len());
        for s in &self.states {
            if s.name.trim().is_empty() {
                return Err(at.err(format!("switch state {} has an empty name", states.len())));
            }
            if states.iter().any(|x: &SwitchState| x.name == s.name) {
                return Err(at.err(format!("switch state `{}` is named twice", s.name)));
            }
            let transform = match &s.transform {
                Some(t) => t.build(&at.in_state(&s.name))?,
                None => desc.transform.build(at)?,
            };
            states.push(SwitchState {
                name: s.name.clone(),
                transform,
                hidden: s.hidden,
            });
        }
        if states.iter().all(|s| s.hidden) {
            return Err(at.err("every switch state is hidden; at least one must show the entity".to_string()));
        }
        let current = states.iter().position(|s| s.name == self.initial).ok_or_else(|| {
            let names: Vec<&str> = states.iter().map(|s| s.name.as_str()).collect();
            at.err(format!(
                "switch initial `{}` is not one of its states ({})",
                self.initial,
                names.join(", ")
            ))
        })?;
        Ok(Switchable { states, current })
    }
}

/// A planar reflector renders at up to twice the view's resolution.
pub(super) fn checked_reflector(r: PlanarReflector, at: &At) -> Result<PlanarReflector> {
    at.in_range("planar resolution_scale", &[r.resolution_scale], ranges::PLANAR_SCALE)?;
    Ok(r)
}

/// A spin turns about a finite, non-zero axis at a finite rate.
pub(super) fn checked_spin(spin: Spin, at: &At) -> Result<Spin> {
    at.in_range("spin axis", &spin.axis, ranges::POSITION)?;
    at.in_range("spin deg_per_second", &[spin.deg_per_second], ranges::SPIN_RATE)?;
    if Vec3::from(spin.axis).length_squared() < 1e-12 {
        return Err(at.err("spin axis is zero".to_string()));
    }
    Ok(spin)
}

impl MaterialDesc {
    /// Writes the overrides into `m`, each within its range (`ranges`); textures load once
    /// per file.
    pub(super) fn apply(
        &self,
        at: &At,
        m: &mut Material,
        assets: &mut Assets,
        texture_files: &mut HashMap<PathBuf, TextureHandle>,
    ) -> Result<()> {
        let o = self;
        let check = |what: &str, v: f32, range: Range| -> Result<f32> {
            at.in_range(&format!("material {what}"), &[v], range).map(|_| v)
        };
        if let Some(c) = o.base_color {
            at.in_range("material base_color", &c, ranges::UNIT)?;
            m.base_color = c;
        }
        if let Some(v) = o.metallic {
            m.metallic = check("metallic", v, ranges::UNIT)?;
        }
        if let Some(v) = o.roughness {
            m.roughness = check("roughness", v, ranges::UNIT)?;
        }
        if let Some(v) = o.transmission {
            m.transmission = check("transmission", v, ranges::UNIT)?;
        }
        if let Some(e) = o.emissive {
            at.in_range("material emissive", &e, ranges::EMISSIVE)?;
            m.emissive = e;
        }
        if let Some(tile) = o.world_uv {
            m.world_uv_tile = check("world_uv", tile, ranges::WORLD_UV_TILE)?;
        }
        if let Some(ior) = o.ior {
            m.ior = check("ior", ior, ranges::IOR)?;
        }
        if let Some(d) = o.dispersion {
            m.dispersion = check("dispersion", d, ranges::DISPERSION)?;
        }
        if let Some(d) = o.double_sided {
            m.double_sided = d;
        }
        let mut texture = |what: &str, rel: &String| -> Result<TextureHandle> {
            let file = crate::files::inside_project(at.path.parent().unwrap_or(Path::new("")), Path::new(rel))
                .map_err(|e| at.err(format!("material {what}: {e}")))?;
            Ok(*texture_files.entry(file.clone()).or_insert_with(|| {
                assets.add_texture(TextureData::load_or_fallback(&file, true, SamplerDesc::GLTF_DEFAULT))
            }))
        };
        if let Some(rel) = &o.base_color_texture {
            m.base_color_texture = Some(texture("base_color_texture", rel)?);
        }
        if let Some(rel) = &o.emissive_texture {
            m.emissive_texture = Some(texture("emissive_texture", rel)?);
        }
        Ok(())
    }
}

//! A scene file's reflection probes, built once the world's transforms are propagated
//! (a probe's boxes are placed by its entity's): each probe's proxy and influence boxes
//! and bake point checked, its `hide` names and the entities' `probe_pin` names
//! resolved. Input: the parsed file, the world built so far and its entities by name;
//! output: the `ReflectionProbe` and `PinnedProbe` components, or an error naming the
//! file, the entity and what is wrong.

use super::entity_parts::At;
use super::format::*;
use super::loaded::scene_err;
use crate::components::*;
use crate::error::Result;
use crate::hierarchy::with_descendants;
use crate::ranges;
use glam::{EulerRot, Quat, Vec3};
use hecs::{Entity, World};
use std::collections::HashMap;
use std::path::Path;

/// Builds the probes (their boxes come from world transforms, so after propagation),
/// resolves `hide` and `probe_pin` names, and checks what a probe needs to be valid.
pub(super) fn add_probes(
    path: &Path,
    file: &SceneFile,
    world: &mut World,
    by_name: &HashMap<&str, Entity>,
) -> Result<()> {
    let lookup = |who: &str, what: &str, name: &str| -> Result<Entity> {
        by_name.get(name).copied().ok_or_else(|| {
            scene_err(
                path,
                format!("entity `{who}`: {what} `{name}` is not an entity of the scene"),
            )
        })
    };
    let mut probes = 0;
    let mut first: Option<(String, u32, u32)> = None;
    for desc in &file.entities {
        let Some(p) = &desc.probe else { continue };
        let name = desc.name.as_str();
        let at = At::new(path, name);
        let entity = by_name[name];
        let global = world.get::<&GlobalTransform>(entity).map(|g| g.0).unwrap_or_default();
        let (scale, rotation, center) = global.to_scale_rotation_translation();
        if scale.min_element() <= 0.0 {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe proxy box size {scale:?} must be positive"),
            ));
        }
        let proxy = OrientedBox {
            center,
            rotation,
            size: scale,
        };
        at.in_range("blend_margin", &[p.blend_margin], ranges::MARGIN)?;
        let influence = match &p.influence {
            Some(b) => {
                at.in_range("influence center", &b.center, ranges::POSITION)?;
                at.in_range("influence size", &b.size, ranges::SIZE)?;
                at.in_range("influence rotation_deg", &b.rotation_deg, ranges::ANGLE_DEG)?;
                let [px, py, pz] = b.rotation_deg.map(f32::to_radians);
                OrientedBox {
                    center: b.center.into(),
                    rotation: Quat::from_euler(EulerRot::YXZ, py, px, pz),
                    size: b.size.into(),
                }
            }
            // The proxy grown by the margin, so surfaces on the room's own boundary (its
            // floor and walls) get full weight.
            None => OrientedBox {
                size: proxy.size + Vec3::splat(2.0 * p.blend_margin.max(0.0)),
                ..proxy
            },
        };
        let bake_position = match p.bake_point {
            Some(c) => {
                at.in_range("bake_point", &c, ranges::POSITION)?;
                Vec3::from(c)
            }
            None => center,
        };
        if !proxy.contains(bake_position) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: bake_point {bake_position:?} is outside the probe's proxy box (centre {center:?}, size {scale:?})"),
            ));
        }
        let res = p.resolution;
        if !(8..=1024).contains(&res) || !res.is_power_of_two() {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe resolution {res} must be a power of two in 8..=1024"),
            ));
        }
        let full_chain = crate::limits::full_chain(res);
        let mips = p.mips.unwrap_or(full_chain.saturating_sub(2).max(1));
        if mips == 0 || mips > full_chain {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe mips {mips} must be in 1..={full_chain} for resolution {res}"),
            ));
        }
        probes += 1;
        if probes > crate::limits::MAX_SCENE_PROBES {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: probe {probes} of the scene; a scene holds at most {} probes",
                    crate::limits::MAX_SCENE_PROBES
                ),
            ));
        }
        match &first {
            None => first = Some((name.to_string(), res, mips)),
            Some((other, r, m)) if (*r, *m) != (res, mips) => {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: probe resolution/mips {res}/{mips} differ from `{other}`'s {r}/{m}; all probes of a scene share them"),
                ));
            }
            Some(_) => {}
        }
        let mut hidden = Vec::new();
        for h in &p.hide {
            hidden.extend(with_descendants(world, lookup(name, "hidden entity", h)?));
        }
        let probe = ReflectionProbe {
            name: name.to_string(),
            bake_position,
            proxy,
            influence,
            blend_margin: p.blend_margin,
            resolution: res,
            mips,
            hidden,
        };
        world.insert_one(entity, probe).expect("entity exists");
    }
    let mut pins: HashMap<Entity, Entity> = HashMap::new();
    let mut pinned = Vec::new();
    for desc in &file.entities {
        let Some(pin) = &desc.probe_pin else { continue };
        let probe = lookup(&desc.name, "probe_pin", pin)?;
        if world.get::<&ReflectionProbe>(probe).is_err() {
            return Err(scene_err(
                path,
                format!("entity `{}`: probe_pin `{pin}` has no probe", desc.name),
            ));
        }
        pins.insert(by_name[desc.name.as_str()], probe);
        pinned.push(by_name[desc.name.as_str()]);
    }
    // A pin holds for the entity's descendants, down to one pinned otherwise.
    for (e, probe) in crate::hierarchy::inherited(world, &pinned, |e| pins.get(&e).copied()) {
        world.insert_one(e, PinnedProbe(probe)).expect("entity exists");
    }
    Ok(())
}

//! Building a scene: each entity description becomes its components (each checked beside
//! its type in `entity_parts.rs`), then the probes, shadow roles, limits and camera paths
//! of the whole file. Input: a parsed [`SceneFile`] and its path (the base
//! of relative asset paths); output: the [`Scene`], or an error naming the file, the
//! entity and what is wrong.

use super::entity_parts::{checked_reflector, checked_spin, At};
use super::format::*;
use super::loaded::{scene_err, Scene, MAX_ENTITIES, MAX_TRIANGLES};
use super::probe_parts::add_probes;
use crate::assets::gltf_import::{load_gltf, spawn_gltf};
use crate::assets::primitives::Primitive;
use crate::assets::Assets;
use crate::components::*;
use crate::error::Result;
use crate::hierarchy::propagate_transforms;
use crate::ranges;
use glam::Vec3;
use hecs::{Entity, World};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The material a built-in primitive gets before overrides: a neutral dielectric (the
/// glTF default material is fully metallic, which looks black without an environment).
pub fn primitive_material() -> Material {
    Material {
        metallic: 0.0,
        roughness: 0.6,
        ..Material::default()
    }
}

impl Scene {
    /// Builds the world from a parsed scene file; `path` is the base for relative paths.
    pub fn from_file(path: &Path, file: &SceneFile) -> Result<Scene> {
        // Parts first: what follows builds the file as if they were written in place.
        let file = &*super::instances::expand(path, file)?;
        let mut world = World::new();
        let mut assets = Assets::default();
        let mut gltf_stats = Vec::new();
        let mut by_name: HashMap<&str, Entity> = HashMap::new();
        let mut primitive_meshes: HashMap<Primitive, MeshHandle> = HashMap::new();
        let mut texture_files: HashMap<PathBuf, TextureHandle> = HashMap::new();
        let mut gltf_files: HashMap<PathBuf, crate::assets::gltf_import::GltfScene> = HashMap::new();

        // Every named material is checked, used or not: its numbers in range, its
        // textures inside the project, and no `of` of its own.
        for (name, m) in &file.materials {
            let at = At::material(path, name);
            if let Some(inner) = &m.of {
                return Err(at.err(format!("says `of: \"{inner}\"`, but a named material stands alone")));
            }
            m.apply(&at, &mut primitive_material(), &mut assets, &mut texture_files)?;
        }
        for desc in &file.entities {
            let name = desc.name.as_str();
            let at = At::new(path, name);
            if name.is_empty() {
                return Err(scene_err(path, "an entity's name is empty".to_string()));
            }
            let transform = desc.transform.build(&at)?;
            if by_name.contains_key(name) {
                return Err(scene_err(path, format!("entity name `{name}` is used twice")));
            }

            let e = world.spawn((Name(desc.name.clone()), transform, desc.mobility));
            by_name.insert(name, e);
            if let Some(parent) = &desc.parent {
                if parent == name {
                    return Err(scene_err(
                        path,
                        format!("entity `{name}` names itself as its own parent"),
                    ));
                }
                let p = *by_name.get(parent.as_str()).ok_or_else(|| {
                    scene_err(
                        path,
                        format!("entity `{name}`: parent `{parent}` is not an earlier entity"),
                    )
                })?;
                world.insert_one(e, Parent(p)).expect("entity just spawned");
            }

            let material = desc
                .material
                .as_ref()
                .map(|m| resolve_material(path, name, m, &file.materials))
                .transpose()?;
            let mut override_material = |base_material: &Material, assets: &mut Assets| -> Result<Material> {
                let mut m = base_material.clone();
                if let Some(o) = &material {
                    o.apply(&at, &mut m, assets, &mut texture_files)?;
                }
                Ok(m)
            };

            match &desc.mesh {
                Some(MeshSource::Primitive(p)) => {
                    let mesh = *primitive_meshes.entry(*p).or_insert_with(|| assets.add_mesh(p.mesh()));
                    let material = override_material(&primitive_material(), &mut assets)?;
                    let bounds = DrawBounds::new(assets.mesh(mesh).bounds);
                    world.insert(e, (mesh, material, bounds)).expect("entity just spawned");
                }
                Some(MeshSource::Gltf(rel)) => {
                    let file = crate::files::inside_project(path.parent().unwrap_or(Path::new("")), Path::new(rel))
                        .map_err(|e| at.err(format!("mesh Gltf: {e}")))?;
                    // Each file is loaded once; further entities instance the same meshes.
                    let gltf = match gltf_files.get(&file) {
                        Some(g) => g,
                        None => {
                            let g = load_gltf(&file, &mut assets)
                                .map_err(|err| scene_err(path, format!("entity `{name}`: {err}")))?;
                            gltf_stats.push((file.clone(), g.stats.clone()));
                            gltf_files.entry(file.clone()).or_insert(g)
                        }
                    };
                    let spawned = spawn_gltf(&mut world, &assets, gltf, e, desc.mobility);
                    // Overrides apply on top of each primitive's own material.
                    if desc.material.is_some() {
                        for s in spawned {
                            let current = world.get::<&Material>(s).ok().map(|m| (*m).clone());
                            if let Some(current) = current {
                                let m = override_material(&current, &mut assets)?;
                                world.insert_one(s, m).expect("entity just spawned");
                            }
                        }
                    }
                }
                None => {
                    if desc.material.is_some() {
                        return Err(scene_err(path, format!("entity `{name}`: has a material but no mesh")));
                    }
                }
            }

            if let Some(l) = &desc.light {
                world.insert_one(e, l.build(&at)?).expect("entity just spawned");
            }
            if let Some(r) = desc.planar_reflector {
                world
                    .insert_one(e, checked_reflector(r, &at)?)
                    .expect("entity just spawned");
            }
            if let Some(spin) = desc.spin {
                world
                    .insert_one(e, checked_spin(spin, &at)?)
                    .expect("entity just spawned");
            }
            add_motion(path, desc, &mut world, e)?;
            if let Some(switch) = &desc.switch {
                let switchable = switch.build(&at, desc)?;
                let initial = switchable.states[switchable.current].transform;
                world.insert(e, (switchable, initial)).expect("entity just spawned");
            }
            if let Some(c) = &desc.camera {
                world.insert_one(e, c.build(&at)?).expect("entity just spawned");
            }
        }
        propagate_transforms(&mut world);
        // Shadow roles: inherited by a glTF entity's children.
        for desc in &file.entities {
            if desc.mobility == Mobility::Dynamic && desc.shadow_role == Some(ShadowRole::Boundary) {
                return Err(scene_err(
                    path,
                    format!("entity `{}`: a dynamic entity cannot be a shadow boundary", desc.name),
                ));
            }
        }
        // Each file entity's own role, inherited by what a glTF instance spawned below it:
        // one walk down the hierarchy (deep chains load in linear time), in file order.
        let file_entities: Vec<Entity> = file.entities.iter().map(|d| by_name[d.name.as_str()]).collect();
        let own_roles: HashMap<Entity, ShadowRole> = file
            .entities
            .iter()
            .map(|desc| {
                (
                    by_name[desc.name.as_str()],
                    ShadowRole::of(desc.mobility, desc.shadow_role),
                )
            })
            .collect();
        for (e, role) in crate::hierarchy::inherited(&world, &file_entities, |e| own_roles.get(&e).copied()) {
            world.insert_one(e, role).expect("entity exists");
        }
        // Switchables start in their initial state (hidden ones with their descendants).
        let switchables: Vec<(Entity, usize)> = world
            .query::<(Entity, &Switchable)>()
            .iter()
            .map(|(e, s)| (e, s.current))
            .collect();
        for (e, state) in switchables {
            crate::systems::set_switch(&mut world, e, state);
        }
        propagate_transforms(&mut world);
        for setting in crate::settings::SETTINGS {
            setting
                .check(&file.settings)
                .map_err(|e| scene_err(path, format!("settings: `{}` {e}", setting.key)))?;
        }
        add_probes(path, file, &mut world, &by_name)?;
        check_reflectors(path, file, &world, &by_name)?;
        warn_lights_inside_probes(path, &world);
        check_limits(path, &world, &assets)?;
        let mut names = std::collections::HashSet::new();
        for p in &file.camera_paths {
            if let Some(problem) = p.problem() {
                return Err(scene_err(path, problem));
            }
            if !names.insert(p.name.as_str()) {
                return Err(scene_err(path, format!("camera path name `{}` is used twice", p.name)));
            }
            // One meaning for events everywhere (play, check, the web build): in time
            // order, within the path (an event past its end would never fire).
            let end = p.duration();
            for (i, ev) in p.events.iter().enumerate() {
                let what = format!(
                    "camera path `{}`, event {i} (`{}` to `{}`)",
                    p.name, ev.switch, ev.state
                );
                if !ranges::TIME_S.contains(ev.time) || ev.time > end {
                    return Err(scene_err(
                        path,
                        format!(
                            "{what}: time {} is outside [0, {end}], the path's time (an event past its end would never fire)",
                            ev.time
                        ),
                    ));
                }
                if i > 0 && ev.time < p.events[i - 1].time {
                    return Err(scene_err(
                        path,
                        format!(
                            "{what}: time {} comes before the previous event's {} s; list events in time order",
                            ev.time,
                            p.events[i - 1].time
                        ),
                    ));
                }
                let states = by_name
                    .get(ev.switch.as_str())
                    .and_then(|e| world.get::<&Switchable>(*e).ok().map(|s| (*s).clone()));
                let Some(states) = states else {
                    return Err(scene_err(
                        path,
                        format!("{what}: `{}` is not a switchable entity", ev.switch),
                    ));
                };
                if states.state(&ev.state).is_none() {
                    let names: Vec<&str> = states.states.iter().map(|s| s.name.as_str()).collect();
                    return Err(scene_err(
                        path,
                        format!(
                            "{what}: `{}` has no state `{}` (it has {})",
                            ev.switch,
                            ev.state,
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
        // Place animated entities where their animation starts (the sun at its hour).
        crate::systems::animate(&mut world, 0.0);
        propagate_transforms(&mut world);
        Ok(Scene {
            path: path.to_path_buf(),
            world,
            assets,
            settings: file.settings,
            gltf_stats,
            camera_paths: file.camera_paths.clone(),
        })
    }
}

/// Checks and attaches the animation and gameplay components of one entity.
fn add_motion(path: &Path, desc: &EntityDesc, world: &mut World, e: Entity) -> Result<()> {
    let name = desc.name.as_str();
    let at = At::new(path, name);
    let dynamic_only = |what: &str| -> Result<()> {
        if desc.mobility == Mobility::Static {
            return Err(at.err(format!("`{what}` moves the entity, so it must be `mobility: Dynamic`")));
        }
        Ok(())
    };
    if let Some(p) = &desc.path {
        dynamic_only("path")?;
        for point in &p.points {
            at.in_range("path point", point, ranges::POSITION)?;
        }
        at.in_range("path speed", &[p.speed], ranges::SPEED)?;
        if p.points.len() < 2 || p.length() <= 0.0 {
            return Err(at.err(format!(
                "a path needs two or more distinct points (got {})",
                p.points.len()
            )));
        }
        world.insert_one(e, p.clone()).expect("entity just spawned");
    }
    if let Some(b) = desc.bob {
        dynamic_only("bob")?;
        at.in_range("bob height", &[b.height], ranges::BOB_HEIGHT)?;
        at.in_range("bob period_s", &[b.period_s], ranges::PERIOD_S)?;
        at.in_range("bob phase_s", &[b.phase_s], ranges::TIME_S)?;
        world.insert_one(e, b).expect("entity just spawned");
    }
    if let Some(d) = desc.day_cycle {
        at.in_range("day_cycle hour", &[d.hour], ranges::HOUR)?;
        at.in_range(
            "day_cycle seconds_per_hour",
            &[d.seconds_per_hour],
            ranges::SECONDS_PER_HOUR,
        )?;
        at.in_range("day_cycle noon_azimuth_deg", &[d.noon_azimuth_deg], ranges::ANGLE_DEG)?;
        at.in_range(
            "day_cycle noon_elevation_deg",
            &[d.noon_elevation_deg],
            ranges::NOON_ELEVATION_DEG,
        )?;
        at.in_range("day_cycle sunrise and sunset", &[d.sunrise, d.sunset], ranges::HOUR)?;
        if !matches!(desc.light.map(|l| l.kind), Some(LightKind::Directional)) {
            return Err(at.err("day_cycle needs a Directional light on the entity".to_string()));
        }
        if d.sunrise >= d.sunset {
            return Err(at.err(format!(
                "day_cycle needs 0 <= sunrise < sunset <= 24 (got {}..{})",
                d.sunrise, d.sunset
            )));
        }
        let mut d = d;
        d.advance(0.0); // bring the start hour into daylight
        world.insert_one(e, d).expect("entity just spawned");
    }
    if let Some(c) = desc.collectible {
        at.in_range("collectible radius", &[c.radius], ranges::SIZE)?;
        world.insert_one(e, c).expect("entity just spawned");
    }
    Ok(())
}

/// Entity `name`'s material `m` with the named material it is `of` under its own fields.
fn resolve_material(
    path: &Path,
    name: &str,
    m: &MaterialDesc,
    named: &std::collections::BTreeMap<String, MaterialDesc>,
) -> Result<MaterialDesc> {
    let Some(of) = &m.of else { return Ok(m.clone()) };
    let base = named.get(of).ok_or_else(|| {
        let known: Vec<&str> = named.keys().map(String::as_str).collect();
        scene_err(
            path,
            format!(
                "entity `{name}`: material `of: \"{of}\"` names no material of `materials:` (it has: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ),
        )
    })?;
    Ok(m.over(base))
}

/// LC shadows treat the room's boundary as lying between the light and the room; a point
/// or spot light inside a probe's proxy box is not shadowed by that probe. Say so once
/// per light at load.
/// A planar reflector reflects in its entity's local XZ plane (normal: its +Y axis), so
/// its mesh must lie flat in that plane, as a `Plane` does, and cover some area once
/// placed; the renderer takes the mesh's bounds in that plane for the mirror's outline.
fn check_reflectors(path: &Path, file: &SceneFile, world: &World, by_name: &HashMap<&str, Entity>) -> Result<()> {
    for desc in file.entities.iter().filter(|d| d.planar_reflector.is_some()) {
        let err = |what: String| scene_err(path, format!("entity `{}`: planar_reflector: {what}", desc.name));
        let e = by_name[desc.name.as_str()];
        let (Ok(bounds), Ok(global)) = (world.get::<&DrawBounds>(e), world.get::<&GlobalTransform>(e)) else {
            return Err(err(
                "the entity has no mesh of its own to reflect in (give it `mesh: Primitive(Plane)`)".into(),
            ));
        };
        let (lo, hi) = (bounds.local.min, bounds.local.max);
        let extent = (hi.x - lo.x).max(hi.z - lo.z);
        let off_plane = lo.y.abs().max(hi.y.abs());
        if off_plane > 1e-4 * extent.max(1e-6) {
            return Err(err(format!(
                "its mesh is not flat in its local XZ plane (it spans y {:.3} to {:.3}); a mirror's mesh lies at y = 0, as a Plane does",
                lo.y, hi.y
            )));
        }
        let at = |x: f32, z: f32| global.0.transform_point3(Vec3::new(x, 0.0, z));
        let area = (at(hi.x, lo.z) - at(lo.x, lo.z))
            .cross(at(lo.x, hi.z) - at(lo.x, lo.z))
            .length();
        if area < 1e-6 {
            return Err(err(format!(
                "its surface has no area ({area:.2e} m², its mesh and scale placed): it could never be seen"
            )));
        }
    }
    Ok(())
}

fn warn_lights_inside_probes(path: &Path, world: &World) {
    let probes: Vec<ReflectionProbe> = world.query::<&ReflectionProbe>().iter().cloned().collect();
    for (name, light, global) in world.query::<(&Name, &Light, &GlobalTransform)>().iter() {
        if matches!(light.kind, LightKind::Directional) || !light.lc_shadows {
            continue;
        }
        let at = global.translation();
        for probe in probes.iter().filter(|p| p.proxy.contains(at)) {
            log::warn!(
                "{}: light `{}` at {at:?} is inside probe `{}`'s proxy box; LC shadows assume lights outside the boundary, so that probe does not shadow it (a point light's cube shadow map does, in the frame and in the probe's bake, within `shadows.point_lights`; a spot light's map shadows interior objects only, and its bake not at all); say `lc_shadows: false` on the light if that is meant",
                path.display(),
                name.0,
                probe.name
            );
        }
    }
}

fn check_limits(path: &Path, world: &World, assets: &Assets) -> Result<()> {
    let entities = world.len() as usize;
    if entities > MAX_ENTITIES {
        return Err(scene_err(
            path,
            format!("{entities} entities exceed the limit of {MAX_ENTITIES}"),
        ));
    }
    let triangles: usize = world
        .query::<&MeshHandle>()
        .iter()
        .map(|m| assets.mesh(*m).triangle_count())
        .sum();
    if triangles > MAX_TRIANGLES {
        return Err(scene_err(
            path,
            format!("{triangles} triangles exceed the limit of {MAX_TRIANGLES}"),
        ));
    }
    Ok(())
}

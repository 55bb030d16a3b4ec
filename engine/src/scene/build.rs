//! Building a scene: each entity description becomes its components, each checked
//! beside its type (a transform must be finite with no zero scale, a light's cone must
//! open, a camera's planes must be ordered...), then the probes, shadow roles, limits and
//! camera paths of the whole file. Input: a parsed [`SceneFile`] and its path (the base
//! of relative asset paths); output: the [`Scene`], or an error naming the file, the
//! entity and what is wrong.

use super::format::*;
use super::{scene_err, with_descendants, Scene, MAX_ENTITIES, MAX_TRIANGLES};
use crate::assets::gltf_import::{load_gltf, spawn_gltf};
use crate::assets::primitives::Primitive;
use crate::assets::{Assets, SamplerDesc, TextureData};
use crate::components::*;
use crate::error::Result;
use crate::systems::propagate_transforms;
use glam::{EulerRot, Quat, Vec3};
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

fn check_finite(path: &Path, entity: &str, what: &str, values: &[f32]) -> Result<()> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(scene_err(
            path,
            format!("entity `{entity}`: {what} {values:?} is not finite"),
        ));
    }
    Ok(())
}

impl Scene {
    /// Builds the world from a parsed scene file; `path` is the base for relative paths.
    pub fn from_file(path: &Path, file: &SceneFile) -> Result<Scene> {
        let base = path.parent().unwrap_or(Path::new("."));
        let mut world = World::new();
        let mut assets = Assets::default();
        let mut gltf_stats = Vec::new();
        let mut by_name: HashMap<&str, Entity> = HashMap::new();
        let mut primitive_meshes: HashMap<Primitive, MeshHandle> = HashMap::new();
        let mut texture_files: HashMap<PathBuf, TextureHandle> = HashMap::new();
        let mut gltf_files: HashMap<PathBuf, crate::assets::gltf_import::GltfScene> = HashMap::new();

        for desc in &file.entities {
            let name = desc.name.as_str();
            let at = At { path, entity: name };
            let transform = desc.transform.build(&at)?;
            if by_name.contains_key(name) {
                return Err(scene_err(path, format!("entity name `{name}` is used twice")));
            }

            let e = world.spawn((Name(desc.name.clone()), transform, desc.mobility));
            by_name.insert(name, e);
            if let Some(parent) = &desc.parent {
                let p = *by_name.get(parent.as_str()).ok_or_else(|| {
                    scene_err(
                        path,
                        format!("entity `{name}`: parent `{parent}` is not an earlier entity"),
                    )
                })?;
                world.insert_one(e, Parent(p)).expect("entity just spawned");
            }

            let mut override_material = |base_material: &Material, assets: &mut Assets| -> Result<Material> {
                let mut m = base_material.clone();
                if let Some(o) = &desc.material {
                    o.apply(&at, base, &mut m, assets, &mut texture_files)?;
                }
                Ok(m)
            };

            match &desc.mesh {
                Some(MeshSource::Primitive(p)) => {
                    let mesh = *primitive_meshes.entry(*p).or_insert_with(|| assets.add_mesh(p.mesh()));
                    let material = override_material(&primitive_material(), &mut assets)?;
                    world.insert(e, (mesh, material)).expect("entity just spawned");
                }
                Some(MeshSource::Gltf(rel)) => {
                    let file = base.join(rel);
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
                    let spawned = spawn_gltf(&mut world, gltf, e, desc.mobility);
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
            let role = ShadowRole::of(desc.mobility, desc.shadow_role);
            for e in with_descendants(&world, by_name[desc.name.as_str()]) {
                world.insert_one(e, role).expect("entity exists");
            }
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
        add_probes(path, file, &mut world, &by_name)?;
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
            let end = p.keys.last().map_or(0.0, |k| k.time);
            for pair in p.events.windows(2) {
                if pair[1].time < pair[0].time {
                    return Err(scene_err(
                        path,
                        format!(
                            "camera path `{}`: the event at {} s (`{}` to `{}`) comes after the one at {} s; list events in time order",
                            p.name, pair[1].time, pair[1].switch, pair[1].state, pair[0].time
                        ),
                    ));
                }
            }
            for ev in &p.events {
                if ev.time > end {
                    return Err(scene_err(
                        path,
                        format!(
                            "camera path `{}`: the event at {} s (`{}` to `{}`) is past the path's end at {end} s, so it would never fire",
                            p.name, ev.time, ev.switch, ev.state
                        ),
                    ));
                }
                let states = by_name
                    .get(ev.switch.as_str())
                    .and_then(|e| world.get::<&Switchable>(*e).ok().map(|s| (*s).clone()));
                let Some(states) = states else {
                    return Err(scene_err(
                        path,
                        format!(
                            "camera path `{}`: event switch `{}` is not a switchable entity",
                            p.name, ev.switch
                        ),
                    ));
                };
                if states.state(&ev.state).is_none() || !ev.time.is_finite() || ev.time < 0.0 {
                    return Err(scene_err(
                        path,
                        format!(
                            "camera path `{}`: event at {} s puts `{}` in state `{}`, which it does not have (or the time is not >= 0)",
                            p.name, ev.time, ev.switch, ev.state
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
    let dynamic_only = |what: &str| -> Result<()> {
        if desc.mobility == Mobility::Static {
            return Err(scene_err(
                path,
                format!("entity `{name}`: `{what}` moves the entity, so it must be `mobility: Dynamic`"),
            ));
        }
        Ok(())
    };
    if let Some(p) = &desc.path {
        dynamic_only("path")?;
        for point in &p.points {
            check_finite(path, name, "path point", point)?;
        }
        if p.points.len() < 2 || !(p.speed.is_finite() && p.speed >= 0.0) || p.length() <= 0.0 {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: a path needs two or more distinct points and a speed >= 0 (got {} points, speed {})",
                    p.points.len(),
                    p.speed
                ),
            ));
        }
        world.insert_one(e, p.clone()).expect("entity just spawned");
    }
    if let Some(b) = desc.bob {
        dynamic_only("bob")?;
        check_finite(path, name, "bob", &[b.height, b.period_s, b.phase_s])?;
        if b.period_s <= 0.0 {
            return Err(scene_err(
                path,
                format!("entity `{name}`: bob period_s {} must be > 0", b.period_s),
            ));
        }
        world.insert_one(e, b).expect("entity just spawned");
    }
    if let Some(d) = desc.day_cycle {
        check_finite(
            path,
            name,
            "day_cycle",
            &[
                d.hour,
                d.seconds_per_hour,
                d.noon_azimuth_deg,
                d.noon_elevation_deg,
                d.sunrise,
                d.sunset,
            ],
        )?;
        if !matches!(desc.light.map(|l| l.kind), Some(LightKind::Directional)) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: day_cycle needs a Directional light on the entity"),
            ));
        }
        if !(0.0 <= d.sunrise && d.sunrise < d.sunset && d.sunset <= 24.0) || d.seconds_per_hour < 0.0 {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: day_cycle needs 0 <= sunrise < sunset <= 24 and seconds_per_hour >= 0 (got {}..{}, {})",
                    d.sunrise, d.sunset, d.seconds_per_hour
                ),
            ));
        }
        if !(0.0..=90.0).contains(&d.noon_elevation_deg) {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: noon_elevation_deg {} is outside [0, 90]",
                    d.noon_elevation_deg
                ),
            ));
        }
        let mut d = d;
        d.advance(0.0); // bring the start hour into daylight
        world.insert_one(e, d).expect("entity just spawned");
    }
    if let Some(c) = desc.collectible {
        if !(c.radius.is_finite() && c.radius > 0.0) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: collectible radius {} must be > 0", c.radius),
            ));
        }
        world.insert_one(e, c).expect("entity just spawned");
    }
    Ok(())
}

/// Builds the probes (their boxes come from world transforms, so after propagation),
/// resolves `hide` and `probe_pin` names, and checks what a probe needs to be valid.
fn add_probes(path: &Path, file: &SceneFile, world: &mut World, by_name: &HashMap<&str, Entity>) -> Result<()> {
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
        let influence = match &p.influence {
            Some(b) => {
                check_finite(path, name, "influence center", &b.center)?;
                check_finite(path, name, "influence size", &b.size)?;
                check_finite(path, name, "influence rotation_deg", &b.rotation_deg)?;
                if b.size.iter().any(|v| *v <= 0.0) {
                    return Err(scene_err(
                        path,
                        format!("entity `{name}`: influence size {:?} must be positive", b.size),
                    ));
                }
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
                check_finite(path, name, "bake_point", &c)?;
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
        if !(p.blend_margin.is_finite() && p.blend_margin >= 0.0) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: blend_margin {} must be >= 0", p.blend_margin),
            ));
        }
        let res = p.resolution;
        if !(8..=1024).contains(&res) || !res.is_power_of_two() {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe resolution {res} must be a power of two in 8..=1024"),
            ));
        }
        let full_chain = crate::render::probes::full_chain(res);
        let mips = p.mips.unwrap_or(full_chain.saturating_sub(2).max(1));
        if mips == 0 || mips > full_chain {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe mips {mips} must be in 1..={full_chain} for resolution {res}"),
            ));
        }
        probes += 1;
        if probes > crate::render::uniforms::MAX_SCENE_PROBES {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: probe {probes} of the scene; a scene holds at most {} probes",
                    crate::render::uniforms::MAX_SCENE_PROBES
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
    for desc in &file.entities {
        let Some(pin) = &desc.probe_pin else { continue };
        let probe = lookup(&desc.name, "probe_pin", pin)?;
        if world.get::<&ReflectionProbe>(probe).is_err() {
            return Err(scene_err(
                path,
                format!("entity `{}`: probe_pin `{pin}` has no probe", desc.name),
            ));
        }
        for e in with_descendants(world, by_name[desc.name.as_str()]) {
            world.insert_one(e, PinnedProbe(probe)).expect("entity exists");
        }
    }
    Ok(())
}

/// LC shadows treat the room's boundary as lying between the light and the room; a point
/// or spot light inside a probe's proxy box is not shadowed by that probe. Say so once
/// per light at load.
fn warn_lights_inside_probes(path: &Path, world: &World) {
    let probes: Vec<ReflectionProbe> = world.query::<&ReflectionProbe>().iter().cloned().collect();
    for (name, light, global) in world.query::<(&Name, &Light, &GlobalTransform)>().iter() {
        if matches!(light.kind, LightKind::Directional) || !light.lc_shadows {
            continue;
        }
        let at = global.translation();
        for probe in probes.iter().filter(|p| p.proxy.contains(at)) {
            log::warn!(
                "{}: light `{}` at {at:?} is inside probe `{}`'s proxy box; LC shadows assume lights outside the boundary, so that probe does not shadow it (shadow maps still do); say `lc_shadows: false` on the light if that is meant",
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

/// Where a description sits, for its errors: the scene file and the entity.
struct At<'a> {
    path: &'a Path,
    entity: &'a str,
}

impl At<'_> {
    fn err(&self, message: String) -> crate::error::EngineError {
        scene_err(self.path, format!("entity `{}`: {message}", self.entity))
    }

    fn finite(&self, what: &str, values: &[f32]) -> Result<()> {
        check_finite(self.path, self.entity, what, values)
    }
}

impl TransformDesc {
    /// The transform: finite, with no zero scale (it could not be inverted).
    fn build(&self, at: &At) -> Result<Transform> {
        at.finite("translation", &self.translation)?;
        at.finite("rotation_deg", &self.rotation_deg)?;
        at.finite("scale", &self.scale)?;
        if self.scale.contains(&0.0) {
            return Err(at.err(format!("scale {:?} has a zero component", self.scale)));
        }
        Ok(self.to_transform())
    }
}

impl LightDesc {
    /// The light: a non-negative colour and intensity, a positive range, a spot cone
    /// that opens within 90 degrees.
    fn build(&self, at: &At) -> Result<Light> {
        at.finite("light color", &self.color)?;
        at.finite("light intensity", &[self.intensity])?;
        if !(self.softness.is_finite() && self.softness >= 0.0) {
            return Err(at.err(format!("light softness {} must be >= 0", self.softness)));
        }
        if self.intensity < 0.0 || self.color.iter().any(|c| *c < 0.0) {
            return Err(at.err("light color and intensity must be >= 0".to_string()));
        }
        match self.kind {
            LightKind::Directional => {}
            LightKind::Point { range } => {
                if !(range > 0.0 && range.is_finite()) {
                    return Err(at.err(format!("point light range {range} must be > 0")));
                }
            }
            LightKind::Spot {
                range,
                inner_deg,
                outer_deg,
            } => {
                if !(range > 0.0 && range.is_finite()) {
                    return Err(at.err(format!("spot light range {range} must be > 0")));
                }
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
    fn build(&self, at: &At) -> Result<Camera> {
        let c = self;
        if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0 && c.near > 0.0 && c.far > c.near) {
            return Err(at.err(format!(
                "camera needs 0 < fov_y_deg < 180 and 0 < near < far, got {c:?}"
            )));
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
    fn build(&self, at: &At, desc: &EntityDesc) -> Result<Switchable> {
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
            if states.iter().any(|x: &SwitchState| x.name == s.name) {
                return Err(at.err(format!("switch state `{}` is named twice", s.name)));
            }
            let transform = match &s.transform {
                Some(t) => t.build(at)?,
                None => desc.transform.build(at)?,
            };
            states.push(SwitchState {
                name: s.name.clone(),
                transform,
                hidden: s.hidden,
            });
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
fn checked_reflector(r: PlanarReflector, at: &At) -> Result<PlanarReflector> {
    if !(r.resolution_scale > 0.0 && r.resolution_scale <= 2.0) {
        return Err(at.err(format!(
            "planar resolution_scale {} must be in (0, 2]",
            r.resolution_scale
        )));
    }
    Ok(r)
}

/// A spin turns about a finite, non-zero axis at a finite rate.
fn checked_spin(spin: Spin, at: &At) -> Result<Spin> {
    at.finite("spin axis", &spin.axis)?;
    at.finite("spin rate", &[spin.deg_per_second])?;
    if Vec3::from(spin.axis).length_squared() < 1e-12 {
        return Err(at.err("spin axis is zero".to_string()));
    }
    Ok(spin)
}

impl MaterialDesc {
    /// Writes the overrides into `m`: factors in [0, 1], an IOR of at least 1, a bounded
    /// dispersion, positive world UV tiles; textures load once per file.
    fn apply(
        &self,
        at: &At,
        base: &Path,
        m: &mut Material,
        assets: &mut Assets,
        texture_files: &mut HashMap<PathBuf, TextureHandle>,
    ) -> Result<()> {
        let o = self;
        let unit = |what: &str, v: f32| -> Result<f32> {
            if (0.0..=1.0).contains(&v) {
                Ok(v)
            } else {
                Err(at.err(format!("material {what} {v} is outside [0, 1]")))
            }
        };
        if let Some(c) = o.base_color {
            at.finite("material base_color", &c)?;
            m.base_color = c;
        }
        if let Some(v) = o.metallic {
            m.metallic = unit("metallic", v)?;
        }
        if let Some(v) = o.roughness {
            m.roughness = unit("roughness", v)?;
        }
        if let Some(v) = o.transmission {
            m.transmission = unit("transmission", v)?;
        }
        if let Some(e) = o.emissive {
            at.finite("material emissive", &e)?;
            m.emissive = e;
        }
        if let Some(tile) = o.world_uv {
            if !(tile > 0.0 && tile.is_finite()) {
                return Err(at.err(format!("material world_uv {tile} must be a positive number of metres")));
            }
            m.world_uv_tile = tile;
        }
        if let Some(ior) = o.ior {
            if !(ior >= 1.0 && ior.is_finite()) {
                return Err(at.err(format!("material ior {ior} must be >= 1")));
            }
            m.ior = ior;
        }
        if let Some(d) = o.dispersion {
            if !(0.0..=0.5).contains(&d) {
                return Err(at.err(format!("material dispersion {d} is outside [0, 0.5]")));
            }
            m.dispersion = d;
        }
        if let Some(d) = o.double_sided {
            m.double_sided = d;
        }
        let mut texture = |rel: &String| {
            let file = base.join(rel);
            *texture_files.entry(file.clone()).or_insert_with(|| {
                assets.add_texture(TextureData::load_or_fallback(&file, true, SamplerDesc::GLTF_DEFAULT))
            })
        };
        if let Some(rel) = &o.base_color_texture {
            m.base_color_texture = Some(texture(rel));
        }
        if let Some(rel) = &o.emissive_texture {
            m.emissive_texture = Some(texture(rel));
        }
        Ok(())
    }
}

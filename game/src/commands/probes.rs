//! `game probes SCENE [--fit NAME [--write]]`: for each probe of a scene, its proxy box,
//! bake point, resolution and how far the box is from the room (`engine::render::probes::fit`'s
//! error figures), one line each. With `--fit`, the box fitted to the probe's room from
//! its bake point, how far that is from the file's box, and the figures of both; with
//! `--write` too, the fitted box stored in the scene file in place (comments and layout
//! kept, `scene_text.rs`). The editor's "Fit to room" and the `ProxyFit` check use the
//! same functions. A probe placed under a parent (a room's group) is fitted in world
//! space and written in the parent's space: translation, rotation and scale relative to
//! it, so the box follows the room when the room is moved or turned.

use crate::app::bad_input::BadInput;
use crate::ProbesArgs;
use anyhow::{anyhow, bail, Context, Result};
use engine::components::ReflectionProbe;
use engine::render::probes::fit::{fit_proxy, proxy_error, ProxyError, ProxyFit, RoomSample, FIT_DIRECTIONS};
use engine::scene::{EntityDesc, Scene, SceneFile, TransformDesc};
use engine::static_geometry::StaticGeometry;

/// The probe named `name` in `scene`.
pub fn probe_named(scene: &Scene, name: &str) -> Result<ReflectionProbe> {
    let probes = engine::components::scene_probes(&scene.world);
    let names: Vec<&str> = probes.iter().map(|(_, p)| p.name.as_str()).collect();
    probes
        .iter()
        .find(|(_, p)| p.name == name)
        .map(|(_, p)| p.clone())
        .ok_or_else(|| {
            anyhow::Error::new(BadInput(format!(
                "{}: no probe named `{name}` (probes: {})",
                scene.path.display(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )))
        })
}

/// What `probe`'s bake sees: the static opaque surfaces but those it hides.
pub fn seen_geometry(scene: &Scene, probe: &ReflectionProbe) -> StaticGeometry {
    StaticGeometry::of_world(&scene.world, &scene.assets, &probe.hidden)
}

pub fn error_of(scene: &Scene, probe: &ReflectionProbe) -> ProxyError {
    proxy_error(&seen_geometry(scene, probe), probe)
}

/// The box fitted to `probe`'s room from its bake point.
pub fn fit_of(scene: &Scene, probe: &ReflectionProbe) -> Result<ProxyFit> {
    fit_proxy(&RoomSample::cast(
        &seen_geometry(scene, probe),
        probe.bake_position,
        FIT_DIRECTIONS,
    ))
    .ok_or_else(|| {
        anyhow!(
            "{}: probe `{}` sees no surface from its bake point {}: nothing to fit to",
            scene.path.display(),
            probe.name,
            fmt3(probe.bake_position.to_array())
        )
    })
}

/// `v` to the millimetre (never -0.0, which a file would show as `-0.0`).
fn millimetres(v: f32) -> f32 {
    (v * 1000.0).round() / 1000.0 + 0.0
}

/// The entity's transform for a fitted box with no parent: its centre and size to the
/// millimetre, its yaw to a hundredth of a degree (what the file stores).
pub fn fitted_transform(fit: &ProxyFit) -> TransformDesc {
    TransformDesc {
        translation: fit.proxy.center.to_array().map(millimetres),
        rotation_deg: [0.0, (fit.yaw_deg * 100.0).round() / 100.0 + 0.0, 0.0],
        scale: fit.proxy.size.to_array().map(millimetres),
        look_at: None,
    }
}

/// How far (metres) a placed box may stray from the fitted one once written: the file's
/// millimetres and hundredths of a degree, with room for a scaled parent.
const PLACED_TOLERANCE: f32 = 0.005;

/// The transform that puts entity `name` of `scene` (its file `file`) on the fitted box:
/// [`fitted_transform`] without a parent; under one, the box in the parent's space (its
/// world matrix undone), rotation as the file's angles. Refused when the parent cannot
/// hold the box: a parent scaled unevenly with the box turned against its axes would
/// shear it, and a mirroring or zero scale has no box; the message says which.
pub fn placed_transform(scene: &Scene, file: &SceneFile, name: &str, fit: &ProxyFit) -> Result<TransformDesc> {
    use engine::glam::{Mat4, Quat, Vec3};
    let desc = file
        .entities
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| BadInput(format!("no entity named `{name}`")))?;
    let Some(parent) = &desc.parent else {
        return Ok(fitted_transform(fit));
    };
    let parent_entity = scene
        .world
        .query::<(engine::hecs::Entity, &engine::components::Name)>()
        .iter()
        .find(|(_, n)| n.0 == *parent)
        .map(|(e, _)| e)
        .ok_or_else(|| anyhow!("entity `{name}`: its parent `{parent}` is not in the scene"))?;
    let parent_world = scene
        .world
        .get::<&engine::components::GlobalTransform>(parent_entity)
        .map(|g| g.0)
        .map_err(|_| anyhow!("entity `{name}`: its parent `{parent}` has no place in the world"))?;
    let (parent_scale, parent_rotation, _) = parent_world.to_scale_rotation_translation();
    if parent_world.determinant() <= 1e-12 || parent_scale.min_element() <= 0.0 {
        bail!(
            "entity `{name}`: its parent `{parent}` has scale {}, which mirrors or flattens a box under it; \
             fit a probe under a parent with positive scale",
            fmt3(parent_scale.to_array())
        );
    }
    let world_box = Mat4::from_scale_rotation_translation(fit.proxy.size, fit.proxy.rotation, fit.proxy.center);
    let local = parent_world.inverse() * world_box;
    let (scale, rotation, translation) = local.to_scale_rotation_translation();
    let hundredths = |degrees: f32| (degrees * 100.0).round() / 100.0 + 0.0;
    let transform = TransformDesc {
        translation: translation.to_array().map(millimetres),
        rotation_deg: TransformDesc::rotation_deg_of(rotation).map(hundredths),
        scale: scale.to_array().map(millimetres),
        look_at: None,
    };
    // Where the written box lands: each corner within the tolerance of the fitted one's.
    let written = parent_world * transform.to_transform().matrix();
    let stray = (0..8)
        .map(|i| {
            let corner = Vec3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            );
            written
                .transform_point3(corner)
                .distance(world_box.transform_point3(corner))
        })
        .fold(0.0f32, f32::max);
    if stray > PLACED_TOLERANCE {
        let turned = (parent_rotation.inverse() * fit.proxy.rotation)
            .angle_between(Quat::IDENTITY)
            .to_degrees();
        bail!(
            "entity `{name}`: its parent `{parent}` is scaled unevenly ({}) and the fitted box is turned {turned:.2}° \
             against it, so a box under it would be sheared ({:.0} mm off at a corner); turn the parent with the \
             room, give it an even scale, or fit a probe without a parent",
            fmt3(parent_scale.to_array()),
            stray * 1e3
        );
    }
    Ok(transform)
}

/// `file` with entity `name`'s transform set to `transform`.
pub fn with_transform(file: &SceneFile, name: &str, transform: TransformDesc) -> Result<(usize, EntityDesc)> {
    let index = file
        .entities
        .iter()
        .position(|e| e.name == name)
        .ok_or_else(|| BadInput(format!("no entity named `{name}`")))?;
    Ok((
        index,
        EntityDesc {
            transform,
            ..file.entities[index].clone()
        },
    ))
}

fn fmt3(v: [f32; 3]) -> String {
    format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2])
}

fn figures(e: &ProxyError) -> String {
    // A mean above the 95th percentile looks like a mistake; it says that fewer than one
    // direction in twenty is off, and by far (a corner, a prop the box cuts through).
    let skew = if e.mean_deg > e.p95_deg {
        " (the mean is above p95: fewer than 5% of directions are off, by far)"
    } else {
        ""
    };
    format!(
        "error mean {:.2}° p95 {:.2}°{skew} (texel {:.2}°, {} directions), escaped {:.1}%, inside geometry: {}",
        e.mean_deg,
        e.p95_deg,
        e.texel_deg,
        e.measured,
        e.escaped * 100.0,
        if e.inside_geometry() { "yes" } else { "no" }
    )
}

fn describe(probe: &ReflectionProbe) -> String {
    let yaw = probe
        .proxy
        .rotation
        .to_euler(engine::glam::EulerRot::YXZ)
        .0
        .to_degrees();
    format!(
        "box centre {} size {} yaw {yaw:.2}°, bake point {}, {} px",
        fmt3(probe.proxy.center.to_array()),
        fmt3(probe.proxy.size.to_array()),
        fmt3(probe.bake_position.to_array()),
        probe.resolution
    )
}

pub fn run(args: ProbesArgs) -> Result<()> {
    let path = crate::scene_path(&args.scene)?;
    if args.write && args.fit.is_none() {
        return Err(BadInput("--write stores a fitted box: say which probe with --fit NAME".into()).into());
    }
    let mut scene = Scene::load(&path)?;
    // Switched as play switches them: the static geometry the probes see changes with them.
    for (entity, state) in crate::app::session::switches_named(&scene, &args.switches)? {
        engine::systems::set_switch(&mut scene.world, entity, state);
    }
    engine::hierarchy::propagate_transforms(&mut scene.world);
    let Some(name) = &args.fit else {
        let probes = engine::components::scene_probes(&scene.world);
        if probes.is_empty() {
            println!("{}: no probes", path.display());
        }
        for (_, probe) in probes {
            println!(
                "{}: {}; {}",
                probe.name,
                describe(&probe),
                figures(&error_of(&scene, &probe))
            );
        }
        return Ok(());
    };
    let probe = probe_named(&scene, name)?;
    let fit = fit_of(&scene, &probe)?;
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let file = engine::scene::parse_scene(&path, &text)?;
    let transform = placed_transform(&scene, &file, name, &fit).with_context(|| format!("{}", path.display()))?;
    let (index, desc) = with_transform(&file, name, transform).with_context(|| format!("{}", path.display()))?;
    let mut fitted_file = file.clone();
    fitted_file.entities[index] = desc;
    let fitted_scene = Scene::from_file(&path, &fitted_file)
        .with_context(|| format!("{}: the fitted box for `{name}` does not load", path.display()))?;
    let fitted_probe = probe_named(&fitted_scene, name)?;
    let open: Vec<&str> = ["-X", "+X", "-Y", "+Y", "-Z", "+Z"]
        .iter()
        .zip(fit.open_sides)
        .filter(|(_, open)| *open)
        .map(|(side, _)| *side)
        .collect();
    println!(
        "{name} in the file: {}; {}",
        describe(&probe),
        figures(&error_of(&scene, &probe))
    );
    println!(
        "{name} fitted:      {}; {}; open sides: {}",
        describe(&fitted_probe),
        figures(&error_of(&fitted_scene, &fitted_probe)),
        if open.is_empty() {
            "none".to_string()
        } else {
            open.join(" ")
        }
    );
    let from = probe.proxy.bounds();
    let to = fitted_probe.proxy.bounds();
    println!(
        "{name} moved: faces min {} max {} m (centre {:.3} m)",
        fmt3((to.min - from.min).to_array()),
        fmt3((to.max - from.max).to_array()),
        probe.proxy.center.distance(fitted_probe.proxy.center)
    );
    if args.write {
        // A fit to nothing is no fit: refuse to store it.
        if error_of(&scene, &probe).inside_geometry() {
            bail!(
                "{}: nothing written: `{name}`'s bake point is inside geometry (it sees mostly back faces), \
                 so the fit is the box of what holds it; move the bake point into the room first",
                path.display()
            );
        }
        if !open.is_empty() {
            bail!(
                "{}: nothing written: no wall bounds `{name}`'s room on its {} side(s), so the fitted box \
                 stops there at whatever the bake point last saw; close the room or write the box by hand",
                path.display(),
                open.join(" ")
            );
        }
        write_transform(&path, &text, &fitted_file, name, &transform)?;
        println!("wrote {}'s box to {}", name, path.display());
    }
    Ok(())
}

/// Stores `transform` as entity `name`'s in the scene file at `path` (whose text is
/// `text`), editing the text in place; the result must parse to `expected`.
pub fn write_transform(
    path: &std::path::Path,
    text: &str,
    expected: &SceneFile,
    name: &str,
    transform: &TransformDesc,
) -> Result<()> {
    let value = transform_ron(transform);
    let edited = crate::commands::scene_text::set_entity_field(text, name, "transform", &value)
        .with_context(|| format!("{}: editing `{name}`'s transform in place", path.display()))?;
    let parsed = engine::scene::parse_scene(path, &edited)?;
    if &parsed != expected {
        bail!(
            "{}: editing `{name}`'s transform in place changed more than its box (a bug: the file is left as it was)",
            path.display()
        );
    }
    crate::app::atomic_write::write_atomically(path, edited.as_bytes(), &mut |w, b| w.write_all(b))
}

/// A transform as scene RON, without the fields at their defaults.
fn transform_ron(t: &TransformDesc) -> String {
    let v = |a: [f32; 3]| format!("({:?}, {:?}, {:?})", a[0], a[1], a[2]);
    let mut fields = vec![format!("translation: {}", v(t.translation))];
    if t.rotation_deg != [0.0; 3] {
        fields.push(format!("rotation_deg: {}", v(t.rotation_deg)));
    }
    if t.scale != [1.0; 3] {
        fields.push(format!("scale: {}", v(t.scale)));
    }
    format!("({})", fields.join(", "))
}

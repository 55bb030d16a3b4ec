//! The editor driven through its UI (egui_kittest, by accessible names, no window) and
//! its bake path on the GPU.

use super::document::{Document, Field};
use super::state::Editor;
use super::{editor_ui, Viewport};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use engine::components::{Light, Mobility, ReflectionProbe};
use engine::glam::Vec3;
use std::path::{Path, PathBuf};

fn level() -> Editor {
    Editor::open(&engine::scene::default_scene_path().unwrap()).unwrap()
}

fn harness(editor: Editor) -> Harness<'static, Editor> {
    Harness::builder().with_size(egui::vec2(1500.0, 1400.0)).build_ui_state(
        |ui, ed: &mut Editor| editor_ui(ui, ed, &mut Viewport::default()),
        editor,
    )
}

fn select(h: &mut Harness<'_, Editor>, name: &str) {
    h.get_by_role_and_label(Role::Button, name).click();
    h.run();
    assert_eq!(h.state().selected.as_deref(), Some(name));
}

fn set_number(h: &mut Harness<'_, Editor>, label: &str, value: f64) {
    h.get_by_role_and_label(Role::SpinButton, label)
        .set_value_accesskit(value);
    h.run();
}

fn undo(h: &mut Harness<'_, Editor>) {
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
}

fn world_light(ed: &Editor, name: &str) -> Light {
    *ed.scene.world.get::<&Light>(ed.entity_named(name).unwrap()).unwrap()
}

fn world_probe(ed: &Editor, name: &str) -> ReflectionProbe {
    (*ed.scene
        .world
        .get::<&ReflectionProbe>(ed.entity_named(name).unwrap())
        .unwrap())
    .clone()
}

#[test]
fn inspector_edits_reach_the_world_and_undo_restores_them() {
    let mut h = harness(level());

    // A light's intensity.
    select(&mut h, "alcove_lamp");
    assert_eq!(world_light(h.state(), "alcove_lamp").intensity, 4.0);
    set_number(&mut h, "intensity", 9.5);
    assert_eq!(world_light(h.state(), "alcove_lamp").intensity, 9.5);
    assert!(h.state().doc.dirty() && h.state().title().starts_with('*'));
    assert!(
        h.state().stale.contains(&"alcove_probe".to_string()),
        "lights are baked: {:?}",
        h.state().stale
    );

    // A probe's proxy box (its scale) and influence box.
    select(&mut h, "alcove_probe");
    set_number(&mut h, "scale x", 5.2);
    set_number(&mut h, "influence size z", 6.0);
    let probe = world_probe(h.state(), "alcove_probe");
    assert!(
        (probe.proxy.size - Vec3::new(5.2, 3.5, 5.0)).length() < 1e-5,
        "{:?}",
        probe.proxy
    );
    assert!((probe.influence.size.z - 6.0).abs() < 1e-5, "{:?}", probe.influence);

    // An entity's mobility.
    select(&mut h, "pedestal");
    let pedestal = |ed: &Editor| {
        *ed.scene
            .world
            .get::<&Mobility>(ed.entity_named("pedestal").unwrap())
            .unwrap()
    };
    assert_eq!(pedestal(h.state()), Mobility::Static);
    h.get_by_role_and_label(Role::RadioButton, "Dynamic").click();
    h.run();
    assert_eq!(pedestal(h.state()), Mobility::Dynamic);

    // Each edit is one undo step, newest first.
    undo(&mut h);
    assert_eq!(pedestal(h.state()), Mobility::Static);
    undo(&mut h);
    assert!((world_probe(h.state(), "alcove_probe").influence.size.z - 5.4).abs() < 1e-5);
    undo(&mut h);
    assert!((world_probe(h.state(), "alcove_probe").proxy.size.x - 4.6).abs() < 1e-5);
    undo(&mut h);
    assert_eq!(world_light(h.state(), "alcove_lamp").intensity, 4.0);
    assert!(!h.state().doc.dirty());
    // And redo brings the first edit back.
    h.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    h.run();
    assert_eq!(world_light(h.state(), "alcove_lamp").intensity, 9.5);
}

#[test]
fn render_settings_and_menu_actions_go_through_the_document() {
    let mut h = harness(level());
    h.get_by_role_and_label(Role::CheckBox, "LC correction").click();
    h.run();
    assert!(!h.state().scene.settings.lc.correction);
    h.get_by_role_and_label(Role::RadioButton, "2048").click();
    h.run();
    assert_eq!(h.state().scene.settings.shadows.map_size, 2048);
    select(&mut h, "sled_ring");
    h.get_by_role_and_label(Role::Button, "Duplicate").click();
    h.run();
    assert_eq!(h.state().selected.as_deref(), Some("sled_ring_1"));
    assert!(h.state().entity_named("sled_ring_1").is_some());
    h.get_by_role_and_label(Role::Button, "Delete").click();
    h.run();
    assert!(h.state().entity_named("sled_ring_1").is_none());
    // Quitting with unsaved changes asks first.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Q);
    h.run();
    assert!(h.state().confirm_quit && !h.state().quit);
    h.get_by_role_and_label(Role::Button, "Cancel").click();
    h.run();
    assert!(!h.state().confirm_quit && !h.state().quit);
}

/// A copy of the shipped level in a scratch folder whose `models` and `textures` lead
/// to the real ones, so saving never touches the shipped file.
fn scratch_level(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = root.join("target/test-scenes").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    for sub in ["models", "parts", "textures"] {
        let target = std::fs::canonicalize(root.join("assets").join(sub)).unwrap();
        std::os::unix::fs::symlink(target, dir.join(sub)).unwrap();
    }
    let path = dir.join("scenes/level.ron");
    std::fs::copy(engine::scene::default_scene_path().unwrap(), &path).unwrap();
    path
}

/// Every entity's name, world transform, mobility, material, light and probe.
fn world_fingerprint(scene: &engine::scene::Scene) -> Vec<String> {
    use engine::components::*;
    let mut rows: Vec<String> = scene
        .world
        .query::<(
            &Name,
            Option<&GlobalTransform>,
            Option<&Mobility>,
            Option<&Material>,
            Option<&Light>,
            Option<&ReflectionProbe>,
        )>()
        .iter()
        .map(|(n, g, m, mat, l, p)| {
            let p = p.map(|p| (p.name.clone(), p.proxy, p.influence, p.bake_position, p.resolution));
            format!("{} {:?} {m:?} {mat:?} {l:?} {p:?}", n.0, g.map(|g| g.0))
        })
        .collect();
    rows.sort();
    rows
}

#[test]
fn save_then_load_gives_an_equal_world() {
    let path = scratch_level("editor-roundtrip");
    let mut ed = Editor::open(&path).unwrap();
    let i = ed.index_of("pillar_2").unwrap();
    let mut desc = ed.doc.file.entities[i].clone();
    desc.transform.translation = [4.5, 0.0, -2.5];
    ed.edit_entity(i, Field::Transform, desc);
    ed.sync();
    ed.doc.save().unwrap();
    assert!(!ed.doc.dirty());
    let reloaded = Document::open(&path).unwrap();
    assert_eq!(reloaded.file, ed.doc.file, "the document survives the save");
    let scene = engine::scene::Scene::from_file(&path, &reloaded.file).unwrap();
    assert_eq!(
        world_fingerprint(&scene),
        world_fingerprint(&ed.scene),
        "and so does the world"
    );
    assert_eq!(
        std::fs::read(path.with_file_name("level.ron.bak")).unwrap(),
        std::fs::read(engine::scene::default_scene_path().unwrap()).unwrap(),
        "the previous version is kept"
    );
}

/// A scratch copy of the level open in the editor, with a renderer that has every probe
/// baked (and the editor told so).
fn baked_scratch_level(gpu: &engine::gpu::Gpu, name: &str) -> (PathBuf, Editor, engine::render::Renderer) {
    let path = scratch_level(name);
    let mut ed = Editor::open(&path).unwrap();
    let renderer = baked_renderer(gpu, &mut ed);
    (path, ed, renderer)
}

/// A renderer with every probe of `ed`'s world baked, and `ed` told so.
fn baked_renderer(gpu: &engine::gpu::Gpu, ed: &mut Editor) -> engine::render::Renderer {
    let mut renderer = engine::render::Renderer::new(gpu, wgpu::TextureFormat::Rgba8Unorm, &ed.scene.settings).unwrap();
    let scene = &ed.scene;
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    for (e, p) in engine::components::scene_probes(&ed.scene.world) {
        ed.mark_baked(&p.name, renderer.seen(e).expect("baked").clone());
    }
    renderer
}

fn probe_entity(ed: &Editor, name: &str) -> engine::hecs::Entity {
    engine::components::scene_probes(&ed.scene.world)
        .into_iter()
        .find(|(_, p)| p.name == name)
        .unwrap()
        .0
}

/// The radiance bake (mip 0) in `probe`'s bound atlas slot.
fn radiance(gpu: &engine::gpu::Gpu, r: &engine::render::Renderer, probe: engine::hecs::Entity) -> Vec<u8> {
    r.probe_atlas()
        .download(
            gpu,
            r.atlas_slot(probe).unwrap(),
            engine::render::ProbeTexture::Radiance,
        )
        .unwrap()
        .levels[0]
        .clone()
}

/// The re-bake path the window uses: moving a static wall makes the probes stale and
/// the time-sliced re-bake changes their bakes; moving a dynamic object neither makes
/// them stale nor starts a bake.
#[test]
fn rebake_follows_static_edits_and_ignores_dynamic_ones() {
    let Some(gpu) = scene_tests::gpu() else { return };
    let (path, mut ed, mut renderer) = baked_scratch_level(&gpu, "editor-rebake");
    let hall = probe_entity(&ed, "hall_probe");
    // The probe's bound slot: a re-bake moves it into the atlas's spare slot.
    let bake = |r: &engine::render::Renderer| radiance(&gpu, r, hall);
    let before = bake(&renderer);
    let edit = |ed: &mut Editor, renderer: &mut engine::render::Renderer, name: &str, dz: f32| {
        let i = ed.index_of(name).unwrap();
        let mut desc = ed.doc.file.entities[i].clone();
        desc.transform.translation[2] += dz;
        ed.edit_entity(i, Field::Transform, desc);
        ed.doc.seal();
        ed.sync();
        super::bakes::follow_rebuild(renderer, &gpu, ed);
    };
    let bakes = renderer.bakes_done();

    edit(&mut ed, &mut renderer, "sled_ring", 1.0);
    assert!(ed.stale.is_empty(), "{:?}", ed.stale);
    assert_eq!(renderer.bakes_done(), bakes, "no bake for a dynamic edit");

    edit(&mut ed, &mut renderer, "wall_north", 0.6);
    // The hall's and the ice sculpture's bake points see the hall's north wall; the
    // alcove's, behind the shut door, does not: its bake stays current.
    assert_eq!(ed.stale, ["hall_probe", "ice_probe"]);
    let stale = ed.stale.len();
    ed.request_rebake();
    let mut frames = 0;
    let mut frame_ms = Vec::new();
    while ed.bake_job.is_some() {
        let start = std::time::Instant::now();
        super::bakes::run_bake_steps(&mut ed, &mut renderer, &gpu).unwrap();
        frame_ms.push(start.elapsed().as_secs_f64() * 1e3);
        frames += 1;
        assert!(frames < 200, "the bake never ends");
    }
    frame_ms.sort_by(f64::total_cmp);
    eprintln!(
        "re-bake of {stale} probes over {frames} frames: bake work per frame median {:.1} ms, max {:.1} ms",
        frame_ms[frame_ms.len() / 2],
        frame_ms[frame_ms.len() - 1]
    );
    let steps = engine::render::probes::bake_pass::BAKE_STEPS as usize;
    assert!(
        frames >= stale * steps / super::bakes::BAKE_STEPS_PER_FRAME as usize,
        "spread over {frames} frames"
    );
    assert!(ed.stale.is_empty(), "{:?}", ed.stale);
    assert_eq!(renderer.bakes_done(), bakes + stale);
    assert_ne!(bake(&renderer), before, "the moved wall is in the new bake");
    // The bakes went where `play` looks for them.
    let dir = engine::render::probes::cache::bake_dir(&path);
    assert!(dir.join("hall_probe.ktx2").exists() && dir.join("hall_probe.transmittance.ktx2").exists());
}

/// A light edit stales no bake and starts no re-bake: the window loop relights the
/// probes it reaches within the frame, and each relit radiance is what baking the
/// edited scene afresh gives, byte for byte.
#[test]
fn a_light_edit_relights_the_probes_without_a_rebake() {
    let Some(gpu) = scene_tests::gpu() else { return };
    let (_, mut ed, mut renderer) = baked_scratch_level(&gpu, "editor-relight");
    let before = radiance(&gpu, &renderer, probe_entity(&ed, "hall_probe"));
    let (bakes, relights) = (renderer.bakes_done(), renderer.relights_done());
    let i = ed.index_of("sun").unwrap();
    let mut desc = ed.doc.file.entities[i].clone();
    let light = desc.light.as_mut().unwrap();
    light.color = [1.0, 0.4, 0.2];
    light.intensity *= 1.5;
    ed.edit_entity(i, Field::Light, desc);
    ed.doc.seal();
    ed.sync();
    super::bakes::follow_rebuild(&mut renderer, &gpu, &mut ed);
    assert!(ed.stale.is_empty(), "a light edit stales no bake: {:?}", ed.stale);
    assert!(
        ed.relight_due.contains(&"hall_probe".to_string()),
        "{:?}",
        ed.relight_due
    );
    super::bakes::run_relights(&mut ed, &mut renderer, &gpu).unwrap();
    assert!(ed.relight_due.is_empty());
    assert_eq!(renderer.bakes_done(), bakes, "relit, not re-baked");
    assert!(renderer.relights_done() > relights);
    let relit = radiance(&gpu, &renderer, probe_entity(&ed, "hall_probe"));
    assert_ne!(relit, before, "the sun's new colour is in the reflections");
    let fresh = baked_renderer(&gpu, &mut ed);
    assert!(
        relit == radiance(&gpu, &fresh, probe_entity(&ed, "hall_probe")),
        "the relit probe is the fresh bake's bytes"
    );
    // Nothing further to do until the next edit.
    ed.update_stale();
    assert!(ed.relight_due.is_empty() && ed.stale.is_empty());
}

#[test]
fn scratch_paths_are_relative_to_the_scene() {
    // The scratch copy resolves its assets through the links (a sanity check of the
    // fixture the save and bake tests rely on).
    let path = scratch_level("editor-paths");
    assert!(Path::new(&path).with_file_name("../models/crystal.gltf").exists());
}

/// The viewport with a (stand-in) frame and the level's main camera: a click on a pillar
/// selects it, and dragging the translate handle's x axis moves it along +X, one undo
/// step for the whole drag.
#[test]
fn viewport_click_picks_and_the_handle_drags_along_its_axis() {
    let mut rig = Rig::new();
    let at = rig.screen(Vec3::new(5.0, 2.5, -3.0));
    rig.h.hover_at(at);
    rig.h.run();
    rig.h.drag_at(at);
    rig.h.run();
    rig.h.drop_at(at);
    rig.h.run();
    assert_eq!(rig.h.state().0.selected.as_deref(), Some("pillar_2"));

    // The handle: origin at the pillar's translation, x tip 0.12 x the distance along +X.
    let origin = Vec3::new(5.0, 0.0, -3.0);
    let (o, tip) = (
        rig.screen(origin),
        rig.screen(origin + Vec3::X * rig.handle_length(origin)),
    );
    let grab = o + (tip - o) * 0.7;
    rig.drag(grab, grab + (tip - o).normalized() * 60.0, egui::Modifiers::NONE);
    let moved = rig.entity("pillar_2").transform.translation;
    assert!(
        moved[0] > 5.2 && (moved[1]).abs() < 1e-4 && (moved[2] + 3.0).abs() < 1e-4,
        "{moved:?}"
    );
    rig.undo();
    let back = rig.entity("pillar_2").transform.translation;
    assert_eq!(back, [5.0, 0.0, -3.0], "one undo undoes the whole drag");
}

/// The Checks panel runs the scene's checks, approves a view (its image is written and
/// it passes), and adds a View check from the viewport's camera to the checks file.
#[test]
fn checks_panel_runs_approves_and_adds_a_view_check() {
    let Some(_gpu) = scene_tests::gpu() else { return };
    let path = scratch_level("checks_panel");
    let checks = path.with_file_name("level.checks.ron");
    std::fs::write(
        &checks,
        "(\n    checks: [\n        (name: \"main\", check: View(camera: Scene(\"main\"), size: (64, 36))),\n        (name: \"clean\", check: LoadsClean(allowed: [])),\n    ],\n)\n",
    )
    .unwrap();
    let editor = Editor::open(&path).unwrap();
    let camera = engine::render::CameraView::of_entity(
        &editor.scene.world,
        editor.scene.camera(Some("overview")).unwrap(),
        16.0 / 9.0,
    )
    .unwrap();
    let mut h = Harness::builder().with_size(egui::vec2(1500.0, 1400.0)).build_ui_state(
        move |ui, ed: &mut Editor| {
            let mut viewport = Viewport {
                view: Some(camera),
                ..Viewport::default()
            };
            editor_ui(ui, ed, &mut viewport)
        },
        editor,
    );
    h.get_by_label("Checks").click();
    h.run();
    h.get_by_role_and_label(Role::Button, "Run checks").click();
    h.run();
    let outcome = |ed: &Editor, name: &str| ed.checks.iter().find(|r| r.name == name).map(|r| r.outcome);
    assert_eq!(
        outcome(h.state(), "main"),
        Some(crate::check::Outcome::Fail),
        "no approved image yet"
    );
    assert_eq!(outcome(h.state(), "clean"), Some(crate::check::Outcome::Pass));

    h.get_by_role_and_label(Role::Button, "Approve main").click();
    h.run();
    assert!(path.with_file_name("level.checks/main.png").is_file());
    assert_eq!(
        outcome(h.state(), "main"),
        Some(crate::check::Outcome::Approved),
        "{:?}",
        h.state().checks
    );

    h.get_by_role_and_label(Role::Button, "Add view check").click();
    h.run();
    let text = std::fs::read_to_string(&checks).unwrap();
    assert!(
        text.contains("(name: \"view_1\", check: View(camera: LookAt(("),
        "{text}"
    );
    let parsed = crate::check::format::load(&checks).unwrap();
    assert_eq!(parsed.checks.len(), 3);
    // The eye is the viewport camera's (the level's overview camera).
    assert!(text.contains("LookAt((-7.600, 4.600, 5.600)"), "{text}");
}

/// Opens the Add menu and clicks `label` in it.
fn add_from_menu(h: &mut Harness<'_, Editor>, label: &str) {
    h.get_by_role_and_label(Role::Button, "Add").click();
    h.run();
    h.get_by_role_and_label(Role::Button, label).click();
    h.run();
}

fn redo(h: &mut Harness<'_, Editor>) {
    h.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    h.run();
}

/// Each kind of object from the Add menu: it enters the world selected, where the
/// camera looks, with what makes it that kind; undo takes it out and redo brings it
/// back; the whole set saves and loads back to the same world.
#[test]
fn the_add_menu_makes_each_kind_of_object_with_undo_and_redo() {
    use super::create::NewObject;
    use engine::components::{Camera, LightKind, PlanarReflector};
    let path = scratch_level("editor-add");
    let mut h = harness(Editor::open(&path).unwrap());
    let before = h.state().doc.file.entities.len();
    let mut added = Vec::new();
    for kind in NewObject::ALL {
        add_from_menu(&mut h, kind.label());
        let ed = h.state();
        let name = ed.selected.clone().expect("the new object is selected");
        assert!(name.starts_with(kind.base_name()), "{name}");
        assert!(ed.build_error.is_none(), "{name}: {:?}", ed.build_error);
        let entity = ed
            .entity_named(&name)
            .unwrap_or_else(|| panic!("{name} is in the world"));
        let world = &ed.scene.world;
        let has = match kind {
            NewObject::Probe => world.get::<&ReflectionProbe>(entity).is_ok(),
            NewObject::DirectionalLight => world
                .get::<&Light>(entity)
                .is_ok_and(|l| l.kind == LightKind::Directional),
            NewObject::PointLight => world
                .get::<&Light>(entity)
                .is_ok_and(|l| matches!(l.kind, LightKind::Point { .. })),
            NewObject::SpotLight => world
                .get::<&Light>(entity)
                .is_ok_and(|l| matches!(l.kind, LightKind::Spot { .. })),
            NewObject::PlanarReflector => world.get::<&PlanarReflector>(entity).is_ok(),
            NewObject::Cube | NewObject::Plane | NewObject::Sphere => {
                world.get::<&engine::components::MeshHandle>(entity).is_ok()
            }
            NewObject::Camera => world.get::<&Camera>(entity).is_ok(),
        };
        assert!(has, "{name} is a {kind:?}");
        undo(&mut h);
        assert!(h.state().entity_named(&name).is_none(), "undo removes {name}");
        redo(&mut h);
        assert!(h.state().entity_named(&name).is_some(), "redo brings {name} back");
        added.push(name);
    }
    let ed = h.state();
    assert_eq!(ed.doc.file.entities.len(), before + NewObject::ALL.len());

    // Placed where the scene's first camera (`main`) looks: a CPU ray cast along its
    // view (past what was added, through glass and moving objects, as placement sees)
    // finds the surface the cube rests on.
    let main = ed.entity_named("main").unwrap();
    let view = ed
        .scene
        .world
        .get::<&engine::components::GlobalTransform>(main)
        .unwrap()
        .0;
    let eye = view.transform_point3(Vec3::ZERO);
    let ray = scene_tests::raycast::Ray {
        origin: eye,
        dir: view.transform_vector3(Vec3::NEG_Z).normalize(),
    };
    let mut skip: Vec<_> = added.iter().map(|n| ed.entity_named(n).unwrap()).collect();
    for (entity, material, mobility) in ed
        .scene
        .world
        .query::<(engine::hecs::Entity, &engine::components::Material, Option<&Mobility>)>()
        .iter()
    {
        if material.transmission > 0.0 || mobility == Some(&Mobility::Dynamic) {
            skip.push(entity);
        }
    }
    let hit = scene_tests::raycast::RayCaster::new(&ed.scene)
        .cast_excluding(&ray, &skip)
        .expect("the main camera looks at a surface");
    let normal = if hit.face_normal.dot(ray.dir) > 0.0 {
        -hit.face_normal
    } else {
        hit.face_normal
    };
    let cube = Vec3::from(
        ed.doc.file.entities[ed.index_of("cube_1").unwrap()]
            .transform
            .translation,
    );
    // (On the plane added before it, which lies 1 cm off that surface.)
    assert!(
        cube.distance(hit.position + normal * 0.51) < 0.002,
        "the cube {cube} rests on {hit:?}"
    );
    // The camera is the view's: at the eye.
    let camera = Vec3::from(
        ed.doc.file.entities[ed.index_of("camera_1").unwrap()]
            .transform
            .translation,
    );
    assert!(camera.distance(eye) < 1e-3, "{camera} vs {eye}");
    // The new probe's box is the hall's (fitted from a bake point in the hall).
    let probe = world_probe(ed, "probe_1");
    let hall = world_probe(ed, "hall_probe");
    assert!(hall.proxy.contains(probe.bake_position), "{probe:?}");
    assert!(
        (probe.proxy.size - hall.proxy.size).abs().max_element() < 0.01,
        "{:?} vs {:?}",
        probe.proxy,
        hall.proxy
    );

    // Saved and loaded back: the same world.
    let mut ed = h.into_state();
    ed.doc.save().unwrap();
    let reloaded = Document::open(&path).unwrap();
    assert_eq!(reloaded.file, ed.doc.file);
    let scene = engine::scene::Scene::from_file(&path, &reloaded.file).unwrap();
    assert_eq!(world_fingerprint(&scene), world_fingerprint(&ed.scene));
    for name in added {
        assert!(
            reloaded.file.entities.iter().any(|e| e.name == name),
            "{name} was saved"
        );
    }
}

/// "Fit to room" moves a probe's box dragged off its walls back onto them, as one undo
/// step, and the inspector's figures follow.
#[test]
fn fit_to_room_puts_a_shrunk_box_back_on_the_walls() {
    let mut h = harness(level());
    select(&mut h, "alcove_probe");
    let shipped = world_probe(h.state(), "alcove_probe").proxy;
    let good = h.state_mut().proxy_error("alcove_probe").unwrap();
    set_number(&mut h, "scale x", 3.6);
    h.state_mut().doc.seal();
    let shrunk = h.state_mut().proxy_error("alcove_probe").unwrap();
    assert!(shrunk.mean_deg > 2.0 * good.mean_deg, "{shrunk:?} vs {good:?}");
    h.get_by_role_and_label(Role::Button, "Fit to room").click();
    h.run();
    let fitted = world_probe(h.state(), "alcove_probe").proxy;
    assert!(
        (fitted.center - shipped.center).abs().max_element() < 0.01,
        "{fitted:?} vs {shipped:?}"
    );
    assert!(
        (fitted.size - shipped.size).abs().max_element() < 0.01,
        "{fitted:?} vs {shipped:?}"
    );
    let after = h.state_mut().proxy_error("alcove_probe").unwrap();
    assert!((after.mean_deg - good.mean_deg).abs() < 0.05, "{after:?} vs {good:?}");
    // One undo step back to the shrunk box.
    undo(&mut h);
    assert!((world_probe(h.state(), "alcove_probe").proxy.size.x - 3.6).abs() < 1e-4);
}

/// A static entity gets switch states from the Add menu; a dynamic one cannot.
#[test]
fn switch_states_are_added_to_static_entities() {
    let mut h = harness(level());
    select(&mut h, "pedestal");
    add_from_menu(&mut h, "Switch state on selection");
    let ed = h.state();
    let desc = &ed.doc.file.entities[ed.index_of("pedestal").unwrap()];
    let switch = desc.switch.as_ref().expect("a switch");
    assert_eq!(switch.states.len(), 2);
    assert!(ed
        .scene
        .world
        .get::<&engine::components::Switchable>(ed.entity_named("pedestal").unwrap())
        .is_ok());
    undo(&mut h);
    let ed = h.state();
    assert!(ed.doc.file.entities[ed.index_of("pedestal").unwrap()].switch.is_none());
}

/// The viewport harness of the handle tests: the level seen from its main camera, with a
/// stand-in frame, and the world → screen map of that view.
struct Rig {
    h: Harness<'static, (Editor, Viewport)>,
    view: engine::render::CameraView,
    rect: egui::Rect,
}

impl Rig {
    fn new() -> Rig {
        Rig::of_height(900.0)
    }

    fn of_height(height: f32) -> Rig {
        let mut h = Harness::builder().with_size(egui::vec2(1500.0, height)).build_ui_state(
            |ui, (ed, vp): &mut (Editor, Viewport)| editor_ui(ui, ed, vp),
            (level(), Viewport::default()),
        );
        h.run();
        let rect = h.state().1.rect.expect("the viewport has a rectangle");
        let view = {
            let ed = &h.state().0;
            let camera = ed.scene.camera(Some("main")).unwrap();
            engine::render::CameraView::of_entity(&ed.scene.world, camera, rect.width() / rect.height()).unwrap()
        };
        h.state_mut().1.texture = Some(egui::TextureId::Managed(0));
        h.state_mut().1.view = Some(view);
        Rig { h, view, rect }
    }

    fn screen(&self, p: Vec3) -> egui::Pos2 {
        let ndc = self.view.view_proj().project_point3(p);
        egui::pos2(
            self.rect.left() + (ndc.x * 0.5 + 0.5) * self.rect.width(),
            self.rect.top() + (0.5 - ndc.y * 0.5) * self.rect.height(),
        )
    }

    /// The world length of the handles at `p` (as the viewport draws them).
    fn handle_length(&self, p: Vec3) -> f32 {
        (p - self.view.position).length().max(0.5) * 0.12
    }

    fn select(&mut self, name: &str) {
        self.h.get_by_role_and_label(Role::Button, name).click();
        self.h.run();
        assert_eq!(self.h.state().0.selected.as_deref(), Some(name));
    }

    /// A left drag from `from` through `to` in steps, with `modifiers` held.
    fn drag(&mut self, from: egui::Pos2, to: egui::Pos2, modifiers: egui::Modifiers) {
        let h = &mut self.h;
        h.event(egui::Event::ModifiersChanged(modifiers));
        h.hover_at(from);
        h.run();
        h.drag_at(from);
        h.run();
        for k in 1..=8 {
            h.hover_at(from + (to - from) * (k as f32 / 8.0));
            h.run();
        }
        h.drop_at(to);
        h.run();
        h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
        h.run();
    }

    fn entity(&self, name: &str) -> engine::scene::EntityDesc {
        let ed = &self.h.state().0;
        ed.doc.file.entities[ed.index_of(name).unwrap()].clone()
    }

    fn undo(&mut self) {
        self.h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
        self.h.run();
    }
}

/// E picks the rotate rings: dragging the one about +Y with Ctrl turns the pillar by a
/// whole number of 15° steps about Y alone; R picks scale: dragging the X tip out with
/// Ctrl scales X alone to a tenth; each drag is one undo step.
#[test]
fn rotate_and_scale_handles_snap_with_ctrl() {
    let mut rig = Rig::new();
    rig.select("pillar_2");
    let origin = Vec3::new(5.0, 0.0, -3.0);
    let length = rig.handle_length(origin);
    rig.h.key_press(egui::Key::E);
    rig.h.run();
    assert_eq!(rig.h.state().1.tool, super::handles::Tool::Rotate);
    // From the ring's +X point an eighth of the way round it.
    let o = rig.screen(origin);
    let from = rig.screen(origin + Vec3::X * length);
    let to = rig.screen(origin + (Vec3::X + Vec3::NEG_Z).normalize() * length);
    rig.drag(from, to, egui::Modifiers::COMMAND);
    let turned = rig.entity("pillar_2").transform.rotation_deg;
    assert!(
        turned[0].abs() < 1e-3 && turned[2].abs() < 1e-3,
        "about Y alone: {turned:?}"
    );
    assert!(turned[1].abs() > 1.0, "it turned: {turned:?} ({o:?} {from:?} {to:?})");
    let steps = turned[1] / 15.0;
    assert!((steps - steps.round()).abs() < 1e-3, "snapped to 15°: {turned:?}");
    // Towards -Z from +X is a turn of +45° about +Y (right-handed).
    assert!((turned[1] - 45.0).abs() < 1e-3, "{turned:?}");
    rig.undo();
    assert_eq!(rig.entity("pillar_2").transform.rotation_deg, [0.0; 3]);

    rig.h.key_press(egui::Key::R);
    rig.h.run();
    let (o, tip) = (rig.screen(origin), rig.screen(origin + Vec3::X * length));
    rig.drag(tip, tip + (tip - o) * 0.43, egui::Modifiers::COMMAND);
    let scale = rig.entity("pillar_2").transform.scale;
    assert!(scale[0] > 1.2 && scale[1] == 1.0 && scale[2] == 1.0, "{scale:?}");
    assert!(
        (scale[0] * 10.0 - (scale[0] * 10.0).round()).abs() < 1e-3,
        "snapped to 0.1: {scale:?}"
    );
    rig.undo();
    assert_eq!(rig.entity("pillar_2").transform.scale, [1.0; 3]);
}

/// A probe's proxy box moves face by face (the opposite face stays, Ctrl snaps the
/// size to 0.25 m), its influence box likewise (made explicit from the default), and
/// its bake point drags in the view's plane; one undo step each.
#[test]
fn a_probes_box_faces_and_bake_point_drag() {
    let mut rig = Rig::new();
    rig.h.state_mut().0.selected = Some("alcove_probe".into());
    rig.h.run();
    let probe = rig.entity("alcove_probe");
    let (centre, size) = (
        Vec3::from(probe.transform.translation),
        Vec3::from(probe.transform.scale),
    );
    // The proxy's -Z face (nearer the main camera than +Z? either way: drag it outward).
    let face = centre - Vec3::Z * size.z * 0.5;
    let out = rig.screen(face - Vec3::Z * rig.handle_length(face));
    let at = rig.screen(face);
    rig.drag(at, at + (out - at) * 0.6, egui::Modifiers::COMMAND);
    let moved = rig.entity("alcove_probe");
    let (c, s) = (
        Vec3::from(moved.transform.translation),
        Vec3::from(moved.transform.scale),
    );
    assert!(s.z > size.z, "the box grew: {s} from {size}");
    assert!(
        ((s.z - size.z) / 0.25 - ((s.z - size.z) / 0.25).round()).abs() < 1e-3,
        "0.25 m steps: {s}"
    );
    assert!(
        (c.z + s.z * 0.5 - (centre.z + size.z * 0.5)).abs() < 1e-4,
        "the +Z face stays: {c} {s}"
    );
    assert_eq!((s.x, s.y), (size.x, size.y));
    rig.undo();
    assert_eq!(rig.entity("alcove_probe").transform, probe.transform);

    // The influence box's +Y face (the shipped influence is explicit).
    let influence = probe.probe.as_ref().unwrap().influence.unwrap();
    let top = Vec3::from(influence.center) + Vec3::Y * influence.size[1] * 0.5;
    let up = rig.screen(top + Vec3::Y * rig.handle_length(top));
    let at = rig.screen(top);
    rig.drag(at, at + (up - at) * 0.5, egui::Modifiers::NONE);
    let grown = rig.entity("alcove_probe").probe.unwrap().influence.unwrap();
    assert!(grown.size[1] > influence.size[1], "{grown:?}");
    assert!((grown.center[1] - grown.size[1] * 0.5 - (influence.center[1] - influence.size[1] * 0.5)).abs() < 1e-4);
    rig.undo();

    // The bake point, dragged to the right on screen, moves right in the view's plane.
    let bake = Vec3::from(probe.probe.as_ref().unwrap().bake_point.unwrap());
    let at = rig.screen(bake);
    rig.drag(at, at + egui::vec2(30.0, 0.0), egui::Modifiers::NONE);
    let moved = Vec3::from(rig.entity("alcove_probe").probe.unwrap().bake_point.unwrap());
    let right = rig.view.view.inverse().transform_vector3(Vec3::X);
    let shift = moved - bake;
    assert!(
        shift.dot(right) > 0.05 && (shift - right * shift.dot(right)).length() < 1e-3,
        "{shift} along {right}"
    );
    let seen = rig.screen(moved);
    assert!(
        (seen.x - at.x - 30.0).abs() < 1.0 && (seen.y - at.y).abs() < 1.0,
        "it follows the pointer: {seen:?} vs {at:?}"
    );
    rig.undo();
    assert_eq!(rig.entity("alcove_probe").probe, probe.probe);
}

/// The door's states in the inspector: previewing `open` shows it open in the world (the
/// bakes are still judged for the shut door the file starts with), editing the open
/// state's transform moves the previewed door, and the file's start shuts it again.
#[test]
fn a_switch_state_is_previewed_and_edited() {
    let mut h = harness(level());
    h.state_mut().selected = Some("alcove_door".into());
    h.run();
    let door = |ed: &Editor| {
        *ed.scene
            .world
            .get::<&engine::components::Transform>(ed.entity_named("alcove_door").unwrap())
            .unwrap()
    };
    let shut = door(h.state());
    let stale = h.state().stale.clone();
    h.get_by_role_and_label(Role::RadioButton, "preview open").click();
    h.run();
    let open = door(h.state());
    assert!(
        (open.translation - Vec3::new(6.5, 1.6, -1.42)).length() < 1e-4,
        "{open:?}"
    );
    assert_eq!(h.state().stale, stale, "judged for the file's states");
    set_number(&mut h, "open translation x", 6.0);
    h.state_mut().doc.seal();
    let ed = h.state();
    let states = &ed.doc.file.entities[ed.index_of("alcove_door").unwrap()]
        .switch
        .as_ref()
        .unwrap()
        .states;
    assert_eq!(states[1].transform.unwrap().translation[0], 6.0);
    assert!(
        (door(ed).translation.x - 6.0).abs() < 1e-5,
        "the previewed door follows"
    );
    h.get_by_role_and_label(Role::RadioButton, "the file's start").click();
    h.run();
    assert_eq!(door(h.state()), shut);
    assert!(h.state().preview.is_none());
    undo(&mut h);
    let ed = h.state();
    let states = &ed.doc.file.entities[ed.index_of("alcove_door").unwrap()]
        .switch
        .as_ref()
        .unwrap()
        .states;
    assert_eq!(states[1].transform.unwrap().translation[0], 6.5);
}

/// While a switch state is previewed, the probes it changes re-bake in the background
/// (as in play); ending the preview re-bakes them back to bakes equal, texel for texel,
/// to the ones made for the file's states.
#[test]
fn previewing_a_switch_state_rebakes_its_probes_and_back() {
    let Some(gpu) = scene_tests::gpu() else { return };
    let (_, mut ed, mut renderer) = baked_scratch_level(&gpu, "editor-preview");
    let alcove = probe_entity(&ed, "alcove_probe");
    let bake = |r: &engine::render::Renderer| radiance(&gpu, r, alcove);
    let shut = bake(&renderer);
    let mut previews = super::bakes::PreviewBakes::default();
    let settle = |ed: &Editor, renderer: &mut engine::render::Renderer, previews: &mut super::bakes::PreviewBakes| {
        let before = renderer.bakes_done();
        for frame in 0.. {
            super::bakes::run_preview_bakes(previews, ed, renderer, &gpu).unwrap();
            let scene = &ed.scene;
            let rebaker = previews.rebaker.as_mut().unwrap();
            if !rebaker.busy(renderer, scene.by_ref()) {
                break;
            }
            assert!(frame < 400, "the re-bakes never end");
        }
        renderer.bakes_done() - before
    };
    assert_eq!(
        settle(&ed, &mut renderer, &mut previews),
        0,
        "nothing to re-bake before a preview"
    );
    let open = ed.doc.file.entities[ed.index_of("alcove_door").unwrap()]
        .switch
        .as_ref()
        .unwrap()
        .states
        .iter()
        .position(|s| s.name == "open")
        .unwrap();
    ed.set_preview(Some(("alcove_door".into(), open)));
    let rebaked = settle(&ed, &mut renderer, &mut previews);
    assert!(
        rebaked >= 2,
        "the hall's and the alcove's probes see the door: {rebaked}"
    );
    assert_ne!(bake(&renderer), shut, "the alcove's bake shows the open door");
    assert!(ed.stale.is_empty(), "{:?}", ed.stale);
    ed.set_preview(None);
    let back = settle(&ed, &mut renderer, &mut previews);
    assert_eq!(back, rebaked, "the same probes re-bake back");
    assert_eq!(bake(&renderer), shut, "to the bake of the shut door");
}

/// The Camera paths panel: a key added at the viewport camera, the time scrubbed (the
/// viewport camera follows the path), an event added at that time, a new path from the
/// view; each one undo step, and the world's paths follow the document.
#[test]
fn camera_paths_are_edited_from_the_view() {
    let mut rig = Rig::of_height(3000.0);
    rig.h
        .get_by_role_and_label(Role::DisclosureTriangle, "Camera paths")
        .click();
    rig.h.run();
    rig.h.get_by_role_and_label(Role::RadioButton, "path tour").click();
    rig.h.run();
    let tour = |rig: &Rig| {
        rig.h
            .state()
            .0
            .doc
            .file
            .camera_paths
            .iter()
            .find(|p| p.name == "tour")
            .unwrap()
            .clone()
    };
    let before = tour(&rig);
    rig.h.get_by_role_and_label(Role::Button, "Add key at the view").click();
    rig.h.run();
    let after = tour(&rig);
    assert_eq!(after.keys.len(), before.keys.len() + 1);
    let key = after.keys.last().unwrap();
    assert!(Vec3::from(key.position).distance(rig.view.position) < 1e-3, "{key:?}");
    assert!(key.time > before.duration());
    let world_tour = |rig: &Rig| rig.h.state().0.scene.camera_path("tour").unwrap().keys.len();
    assert_eq!(world_tour(&rig), after.keys.len(), "the world's path follows");
    rig.undo();
    assert_eq!(tour(&rig), before);

    // Scrubbing puts the viewport camera on the path.
    rig.h
        .get_by_role_and_label(Role::Slider, "time")
        .set_value_accesskit(2.0);
    rig.h.run();
    let request = rig
        .h
        .state_mut()
        .1
        .camera_request
        .take()
        .expect("the camera goes to the path");
    let want = before.sample(rig.h.state().0.path_time);
    assert!(
        (request.translation - want.translation).length() < 1e-4,
        "{request:?} vs {want:?}"
    );
    let time = rig.h.state().0.path_time;
    rig.h
        .get_by_role_and_label(Role::Button, &format!("Add event at {time:.2} s"))
        .click();
    rig.h.run();
    let events = tour(&rig).events;
    assert_eq!(events.len(), before.events.len() + 1);
    assert!(events.iter().any(|e| e.time == time), "{events:?}");
    rig.undo();

    rig.h
        .get_by_role_and_label(Role::Button, "New path from the view")
        .click();
    rig.h.run();
    let ed = &rig.h.state().0;
    let path = ed.scene.camera_path("path_1").expect("the new path is in the world");
    assert_eq!(path.keys.len(), 2);
    assert!(path.problem().is_none());
}

/// The rest of an entity: switching on a spin gives the world a Spin with the defaults,
/// a collectible its radius; a parent is picked from the entities earlier in the file.
#[test]
fn motion_gameplay_and_parent_are_edited() {
    // Tall, so the inspector's lower sections and the combo's popup are on screen.
    let mut h = Harness::builder().with_size(egui::vec2(1500.0, 3000.0)).build_ui_state(
        |ui, ed: &mut Editor| editor_ui(ui, ed, &mut Viewport::default()),
        level(),
    );
    select(&mut h, "pedestal");
    h.get_by_role_and_label(Role::DisclosureTriangle, "Motion and gameplay")
        .click();
    h.run();
    h.get_by_role_and_label(Role::CheckBox, "spins").click();
    h.run();
    let ed = h.state();
    let entity = ed.entity_named("pedestal").unwrap();
    assert!(ed.scene.world.get::<&engine::components::Spin>(entity).is_ok());
    h.get_by_role_and_label(Role::CheckBox, "collectible").click();
    h.run();
    set_number(&mut h, "pick-up radius", 2.5);
    let ed = h.state();
    let desc = &ed.doc.file.entities[ed.index_of("pedestal").unwrap()];
    assert_eq!(desc.collectible.unwrap().radius, 2.5);
    undo(&mut h);
    undo(&mut h);
    undo(&mut h);
    let ed = h.state();
    let desc = &ed.doc.file.entities[ed.index_of("pedestal").unwrap()];
    assert!(desc.spin.is_none() && desc.collectible.is_none(), "{desc:?}");

    h.get_by_role_and_label(Role::DisclosureTriangle, "Hierarchy and bakes")
        .click();
    h.run();
    h.get_by_role_and_label(Role::ComboBox, "parent").click();
    h.run();
    // The popup's entry (the outliner has a button of the same name); one after the
    // pedestal in the file is not offered.
    let offered = h.get_all_by_role_and_label(Role::Button, "ice_sculpture").count();
    assert_eq!(offered, 1, "only the outliner's");
    h.get_all_by_role_and_label(Role::Button, "wall_north")
        .last()
        .unwrap()
        .click_accesskit();
    h.run();
    let ed = h.state();
    let desc = &ed.doc.file.entities[ed.index_of("pedestal").unwrap()];
    assert_eq!(desc.parent.as_deref(), Some("wall_north"));
    assert!(ed.build_error.is_none(), "{:?}", ed.build_error);
}

/// A right click on the floor opens "Add here": the cube lands on the floor where the
/// pointer was, not where the view's centre looks.
#[test]
fn add_here_places_on_the_surface_under_the_pointer() {
    let mut rig = Rig::new();
    let spot = Vec3::new(2.0, 0.0, 1.5);
    let at = rig.screen(spot);
    rig.h.hover_at(at);
    rig.h.run();
    for pressed in [true, false] {
        rig.h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }
    rig.h.run();
    rig.h.get_by_role_and_label(Role::Button, "Cube").click();
    rig.h.run();
    let cube = Vec3::from(rig.entity("cube_1").transform.translation);
    assert!(cube.distance(spot + Vec3::Y * 0.5) < 0.02, "{cube}");
}

/// The world entity called `name`, document entity or not.
fn named_in_world(ed: &Editor, name: &str) -> engine::hecs::Entity {
    let mut q = ed
        .scene
        .world
        .query::<(engine::hecs::Entity, &engine::components::Name)>();
    let found = q.iter().find(|(_, n)| n.0 == name).map(|(e, _)| e);
    found.unwrap_or_else(|| panic!("no `{name}` in the world"))
}

/// An instance is one node: the outliner lists it and not its part's entities, its
/// inspector names the part, and Open part (refused while the scene has unsaved edits)
/// edits the part's own file; saved, the edit shows in every instance once Back returns
/// to the scene.
#[test]
fn an_instance_is_one_node_and_open_part_edits_it_for_every_instance() {
    let path = scratch_level("editor-parts");
    let parts = path.parent().unwrap().with_file_name("parts");
    // The scratch copy links the shipped parts; this test writes its own.
    std::fs::remove_file(&parts).unwrap();
    std::fs::create_dir_all(&parts).unwrap();
    let shipped = engine::scene::default_scene_path().unwrap();
    std::fs::copy(shipped.with_file_name("../parts/pillar.ron"), parts.join("pillar.ron")).unwrap();

    let mut h = harness(Editor::open(&path).unwrap());
    select(&mut h, "pillar_1");
    assert!(h.query_by_role_and_label(Role::Button, "pillar_1/shaft").is_none());
    let shaft = named_in_world(h.state(), "pillar_1/shaft");
    assert_eq!(h.state().owner_name(shaft).as_deref(), Some("pillar_1"));
    h.get_by_label("instance of ../parts/pillar.ron");

    // An unsaved move holds the scene open.
    let i = h.state().index_of("pillar_1").unwrap();
    let mut moved = h.state().doc.file.entities[i].clone();
    moved.transform.translation[1] = 0.5;
    h.state_mut().edit_entity(i, Field::Transform, moved);
    h.run();
    h.get_by_role_and_label(Role::Button, "Open part").click();
    h.run();
    assert_eq!(h.state().doc.path, path, "{}", h.state().status);
    assert!(h.state().status.contains("save or undo"), "{}", h.state().status);
    undo(&mut h);
    h.get_by_role_and_label(Role::Button, "Open part").click();
    h.run();
    assert!(h.state().doc.path.ends_with("parts/pillar.ron"), "{}", h.state().status);

    // The part alone: its shaft, shortened and saved.
    select(&mut h, "shaft");
    let mut shaft = h.state().doc.file.entities[0].clone();
    shaft.transform.scale = [1.0, 0.5, 1.0];
    h.state_mut().edit_entity(0, Field::Transform, shaft);
    h.run();
    h.state_mut().doc.save().unwrap();
    h.get_by_role_and_label(Role::Button, "Back").click();
    h.run();
    let ed = h.state();
    assert_eq!(ed.doc.path, path);
    assert!(ed.return_to.is_empty());
    for n in 1..=4 {
        let e = named_in_world(ed, &format!("pillar_{n}/shaft"));
        let global = ed.scene.world.get::<&engine::components::GlobalTransform>(e).unwrap().0;
        let height = global.y_axis.truncate().length();
        assert!((height - 0.5).abs() < 1e-6, "pillar_{n}: {height}");
    }
}

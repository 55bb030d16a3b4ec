//! Probe bakes on disk: the KTX2 container round-trips through the `ktx2` crate texel
//! for texel, the bake key tells a current bake from a stale one, damaged files are
//! rejected, and `sync_probes` loads what is current and re-bakes what is not.

use engine::components::scene_probes;
use engine::components::{Mobility, Name, Transform};
use engine::cube_file::{decode_ktx2, encode_ktx2, CubeData, Supercompression, TexelFormat};
use engine::glam::Vec3;
use engine::hecs::Entity;
use engine::render::probes::cache::{probe_file, ProbeStatus};
use engine::render::probes::startup::sync_probes;
use engine::render::probes::{key::BakeJudge, seen::SeenDistances};
use engine::render::target::OffscreenTarget;
use engine::render::{ProbeTexture, Renderer};
use engine::scene::Scene;
use scene_tests::{fixture, require_gpu};
use std::path::Path;

fn test_cube(size: u32, mips: usize, format: TexelFormat) -> CubeData {
    let levels = (0..mips)
        .map(|m| {
            let n = CubeData::level_bytes(size, m, format);
            (0..n).map(|i| ((i * 7 + m * 13) % 251) as u8).collect()
        })
        .collect();
    CubeData { size, format, levels }
}

const FORMATS: [(TexelFormat, ktx2::Format, u32, usize); 5] = [
    (TexelFormat::Rgba16Float, ktx2::Format::R16G16B16A16_SFLOAT, 2, 4),
    (TexelFormat::Rgba8Unorm, ktx2::Format::R8G8B8A8_UNORM, 1, 4),
    (TexelFormat::Rg11b10Ufloat, ktx2::Format::B10G11R11_UFLOAT_PACK32, 4, 3),
    (TexelFormat::Bc6hUfloat, ktx2::Format::BC6H_UFLOAT_BLOCK, 1, 1),
    (TexelFormat::Rg32Float, ktx2::Format::R32G32_SFLOAT, 4, 2),
];

#[test]
fn ktx2_round_trips_through_the_ktx2_crate() {
    for (format, ktx_format, type_size, samples) in FORMATS {
        for compression in [Supercompression::None, Supercompression::Zstd] {
            let cube = test_cube(16, 4, format);
            let bytes = encode_ktx2(&cube, 0x1234_5678_9abc_def0, compression);
            let reader = ktx2::Reader::new(&bytes[..]).expect("the ktx2 crate parses our file");
            let h = reader.header();
            assert_eq!(h.format, Some(ktx_format));
            assert_eq!(
                (h.pixel_width, h.pixel_height, h.face_count, h.level_count, h.type_size),
                (16, 16, 6, 4, type_size)
            );
            let zstd = compression == Supercompression::Zstd;
            assert_eq!(
                h.supercompression_scheme,
                zstd.then_some(ktx2::SupercompressionScheme::Zstandard)
            );
            let dfd = reader.basic_dfd().expect("basic data format descriptor");
            let plane = if zstd { 0 } else { format.block_bytes() };
            assert_eq!(dfd.bytes_planes[0] as usize, plane, "{format:?} {compression:?}");
            assert_eq!(dfd.sample_information.len(), samples, "{format:?}'s samples");
            assert_eq!(reader.transfer_function(), Some(ktx2::TransferFunction::Linear));
            // The whole descriptor is the one the ktx2 crate generates for the format (the
            // writer takes it from there; before, a hand-written twin matched it field for
            // field, BC6H's colour model, 4x4 block and 128-bit sample included), with no
            // bytes per plane for supercompressed data, as the spec asks.
            let (mut expected, expected_type_size) = ktx2::dfd::Basic::from_format(ktx_format).unwrap();
            if zstd {
                expected.bytes_planes = [0; 8];
            }
            assert_eq!(
                *dfd, expected,
                "{format:?} {compression:?}: our DFD against the ktx2 crate's"
            );
            assert_eq!(type_size, expected_type_size, "{format:?}");
            for (m, level) in reader.levels().enumerate() {
                assert_eq!(
                    level.uncompressed_byte_length as usize,
                    cube.levels[m].len(),
                    "level {m}"
                );
                if !zstd {
                    assert_eq!(level.data, &cube.levels[m][..], "level {m}");
                }
            }
            let (back, hash) = decode_ktx2(Path::new("mem.ktx2"), &bytes, 16, 4, format).unwrap();
            assert_eq!(back, cube, "{format:?} {compression:?}");
            assert_eq!(hash, 0x1234_5678_9abc_def0);
        }
    }
}

/// A real bake's files: Zstandard makes them smaller than the texels, and the old
/// uncompressed files of the same bake read the same.
#[test]
fn compressed_bakes_are_smaller_and_read_like_uncompressed_ones() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    let cubes = bake_cubes(&gpu, &scene);
    for cube in &cubes {
        let plain = encode_ktx2(cube, 1, Supercompression::None);
        let packed = encode_ktx2(cube, 1, Supercompression::Zstd);
        eprintln!(
            "{:?} {}²: {} bytes uncompressed, {} with Zstandard ({:.0}%)",
            cube.format,
            cube.size,
            plain.len(),
            packed.len(),
            100.0 * packed.len() as f64 / plain.len() as f64
        );
        assert!(packed.len() < plain.len());
        let mips = cube.levels.len() as u32;
        for bytes in [&plain, &packed] {
            let (back, _) = decode_ktx2(Path::new("bake.ktx2"), bytes, cube.size, mips, cube.format).unwrap();
            assert_eq!(&back, cube);
        }
    }
}

/// Two processes baking the same stale scene at once (parallel test runs, an editor and
/// a `game bake`) write the same bake files. Each write must still land whole: the file
/// left behind is one writer's cube, never a mix, and no writer fails because the other
/// took its temporary file away.
#[test]
fn concurrent_writers_of_one_bake_file_each_land_whole() {
    let dir = scene_tests::out_dir().join("concurrent-bake-writes");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("probe.ktx2");
    let size = 32;
    let cubes: Vec<CubeData> = (0..4u8)
        .map(|w| {
            let mut cube = test_cube(size, 3, TexelFormat::Rgba16Float);
            for level in &mut cube.levels {
                level.iter_mut().for_each(|b| *b = b.wrapping_add(w));
            }
            cube
        })
        .collect();
    std::thread::scope(|scope| {
        for (w, cube) in cubes.iter().enumerate() {
            let path = &path;
            scope.spawn(move || {
                for round in 0..25 {
                    engine::cube_file::write_ktx2(path, cube, w as u64)
                        .unwrap_or_else(|e| panic!("writer {w}, round {round}: {e}"));
                }
            });
        }
    });
    let bytes = std::fs::read(&path).unwrap();
    let (read, hash) = decode_ktx2(&path, &bytes, size, 3, TexelFormat::Rgba16Float).unwrap();
    assert_eq!(read, cubes[hash as usize], "the file is not writer {hash}'s cube");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["probe.ktx2"], "temporary files left behind");
}

#[test]
fn damaged_or_mismatched_files_are_rejected() {
    for compression in [Supercompression::None, Supercompression::Zstd] {
        let cube = test_cube(8, 2, TexelFormat::Rg11b10Ufloat);
        let bytes = encode_ktx2(&cube, 7, compression);
        let p = Path::new("bad.ktx2");
        // A flipped byte in the last level's data (the largest, stored last).
        let mut corrupt = bytes.clone();
        let at = corrupt.len() - 40;
        corrupt[at] ^= 0x5a;
        let mut cases = vec![
            (
                "truncated",
                bytes[..bytes.len() - 100].to_vec(),
                8,
                2,
                TexelFormat::Rg11b10Ufloat,
            ),
            (
                "garbage",
                b"not a ktx file at all, no".to_vec(),
                8,
                2,
                TexelFormat::Rg11b10Ufloat,
            ),
            ("wrong size", bytes.clone(), 16, 2, TexelFormat::Rg11b10Ufloat),
            ("wrong mips", bytes.clone(), 8, 3, TexelFormat::Rg11b10Ufloat),
            ("wrong format", bytes.clone(), 8, 2, TexelFormat::Rgba16Float),
        ];
        if compression == Supercompression::Zstd {
            cases.push(("corrupt", corrupt, 8, 2, TexelFormat::Rg11b10Ufloat));
        }
        for (what, data, size, mips, format) in cases {
            let err = decode_ktx2(p, &data, size, mips, format).unwrap_err().to_string();
            eprintln!("{compression:?} {what}: {err}");
            assert!(err.contains("bad.ktx2"), "{what}: {err}");
        }
        let mut wrong_version = bytes.clone();
        wrong_version[5] = b'1'; // «KTX 10»
        assert!(decode_ktx2(p, &wrong_version, 8, 2, TexelFormat::Rg11b10Ufloat).is_err());
    }
}

fn entity(scene: &Scene, name: &str) -> Entity {
    scene_tests::entity_named(scene, name)
}

/// A dynamic entity with the floor's mesh at `at`.
fn spawn_dynamic_ball(scene: &mut Scene, at: Vec3) -> Entity {
    let mesh = *scene
        .world
        .get::<&engine::components::MeshHandle>(entity(scene, "floor"))
        .unwrap();
    scene.world.spawn((
        Name("ball".into()),
        Transform::from_translation(at),
        Mobility::Dynamic,
        mesh,
        engine::components::Material::default(),
        engine::components::DrawBounds::new(scene.assets.mesh(mesh).bounds),
    ))
}

/// The key judged against a bake that saw everything (every static draw counts).
#[test]
fn the_key_follows_static_content_only() {
    let mut scene = Scene::load(&fixture("tests/scenes/lc_room.ron")).unwrap();
    let probe = scene_probes(&scene.world)[0].1.clone();
    let seen = SeenDistances::unobstructed(probe.resolution);
    let key = |scene: &Scene, probe: &engine::components::ReflectionProbe| {
        let mut rooms = engine::render::rooms::KeptRoomGraph::default();
        let rooms = rooms.for_bakes(scene.by_ref());
        BakeJudge::new(scene.by_ref(), rooms).key(probe, &seen)
    };
    let base = key(&scene, &probe);
    assert_eq!(base, key(&scene, &probe), "deterministic");

    // A dynamic entity, moved anywhere, leaves the key alone.
    let ball = spawn_dynamic_ball(&mut scene, Vec3::new(0.5, 1.0, 0.5));
    engine::systems::propagate_transforms(&mut scene.world);
    assert_eq!(base, key(&scene, &probe));
    scene.world.get::<&mut Transform>(ball).unwrap().translation.x += 1.0;
    engine::systems::propagate_transforms(&mut scene.world);
    assert_eq!(base, key(&scene, &probe));
    // So does the exposure, which the bake never reads.
    scene.settings.exposure *= 2.0;
    assert_eq!(base, key(&scene, &probe));

    // Moving a static wall, or changing a probe setting, makes the bake stale.
    let wall = entity(&scene, "wall_neg_x");
    scene.world.get::<&mut Transform>(wall).unwrap().translation.x -= 0.1;
    engine::systems::propagate_transforms(&mut scene.world);
    let moved = key(&scene, &probe);
    assert_ne!(base.light, moved.light);
    assert_ne!(base.surface, moved.surface);
    let mut other = probe.clone();
    other.bake_position.x += 0.1;
    assert_ne!(moved, key(&scene, &other));
    // So does making a boundary wall an interior object (it leaves the transmittance bake).
    scene
        .world
        .insert_one(wall, engine::components::ShadowRole::Interior)
        .unwrap();
    assert_ne!(moved, key(&scene, &probe));
}

#[test]
fn sync_loads_current_bakes_and_rebakes_stale_ones() {
    let gpu = require_gpu!();
    let dir = scene_tests::repo_root().join("target/test-bakes/sync");
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::load(&fixture("tests/scenes/lc_room.ron")).unwrap();
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    let report = sync_probes(&mut renderer, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
    assert_eq!(
        report,
        vec![("probe".to_string(), ProbeStatus::Baked("no bake on disk".into()))]
    );
    let baked = renderer
        .probe_atlas()
        .download(&gpu, 0, ProbeTexture::Radiance)
        .unwrap();
    assert!(probe_file(&dir, "probe").exists());

    // A fresh renderer loads the file: same texels, no bake.
    let mut fresh = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    let report = sync_probes(&mut fresh, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
    assert_eq!(report, vec![("probe".to_string(), ProbeStatus::Loaded)]);
    assert_eq!(
        fresh.probe_atlas().download(&gpu, 0, ProbeTexture::Radiance).unwrap(),
        baked,
        "loaded texels equal the baked ones"
    );

    // A static change makes it stale: re-baked, and the bake differs.
    let wall = entity(&scene, "wall_neg_z");
    scene
        .world
        .get::<&mut engine::components::Material>(wall)
        .unwrap()
        .emissive = [1.0, 1.0, 1.0];
    let report = sync_probes(&mut fresh, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
    assert!(
        matches!(&report[0].1, ProbeStatus::Baked(why) if why.contains("changed")),
        "{report:?}"
    );
    assert_ne!(
        fresh.probe_atlas().download(&gpu, 0, ProbeTexture::Radiance).unwrap(),
        baked
    );

    // A truncated file is not trusted: a radiance file is relit from the surface bake
    // (and written again), any other file re-baked.
    let current = fresh.probe_atlas().download(&gpu, 0, ProbeTexture::Radiance).unwrap();
    let truncate = |file: &Path| {
        let bytes = std::fs::read(file).unwrap();
        std::fs::write(file, &bytes[..bytes.len() / 2]).unwrap();
    };
    truncate(&probe_file(&dir, "probe"));
    let report = sync_probes(&mut fresh, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
    assert!(
        matches!(&report[0].1, ProbeStatus::Relit(why) if why.contains("unreadable")),
        "{report:?}"
    );
    assert_eq!(
        fresh.probe_atlas().download(&gpu, 0, ProbeTexture::Radiance).unwrap(),
        current
    );
    let report = sync_probes(&mut fresh, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
    assert_eq!(report, vec![("probe".to_string(), ProbeStatus::Loaded)], "written back");
    for file in engine::render::probes::cache::all_files(&dir, "probe").iter().skip(1) {
        truncate(file);
        let report = sync_probes(&mut fresh, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
        assert!(
            matches!(&report[0].1, ProbeStatus::Baked(why) if why.contains("unreadable")),
            "{}: {report:?}",
            file.display()
        );
        assert_eq!(
            fresh.probe_atlas().download(&gpu, 0, ProbeTexture::Radiance).unwrap(),
            current
        );
    }
}

/// A re-bake spread over frames draws into the atlas's spare slot: until its last step
/// the probe stays bound to its old bake, unchanged texel for texel (no frame can sample
/// a half-updated cube or faces of two states); the last step swaps the slots in one go,
/// and the new bake equals a full bake of the new state made from scratch.
#[test]
fn a_staged_rebake_keeps_the_old_bake_bound_until_it_swaps_in_the_new() {
    let gpu = require_gpu!();
    // The room with a window: moving the sill changes the transmittance (the window's
    // light), which the first steps draw, as well as the radiance, which the last writes.
    let mut scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    let probe = entity(&scene, "probe");
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let both =
        |r: &Renderer, slot: u32| ProbeTexture::ALL.map(|which| r.probe_atlas().download(&gpu, slot, which).unwrap());
    let old_slot = renderer.probe_atlas().slot(probe).unwrap();
    assert_eq!(
        renderer.probe_atlas().spare_slot(),
        Some(old_slot + 1),
        "one spare slot after the probes"
    );
    let old = both(&renderer, old_slot);

    // A static wall moves: the re-bake runs step by step, as the editor and play run it.
    let sill = entity(&scene, "wall_pos_x_below");
    scene.world.get::<&mut Transform>(sill).unwrap().translation.y += 0.4;
    engine::systems::propagate_transforms(&mut scene.world);
    let steps = engine::render::probes::bake_pass::BAKE_STEPS;
    let mut new_slot = None;
    for step in 0..steps {
        new_slot = renderer.rebake_step(&gpu, scene.by_ref(), probe, step).unwrap();
        gpu.wait_idle();
        if step + 1 < steps {
            assert_eq!(new_slot, None);
            assert_eq!(
                renderer.probe_atlas().slot(probe),
                Some(old_slot),
                "still bound to the old bake"
            );
            assert!(both(&renderer, old_slot) == old, "step {step} touched the bound bake");
        }
    }
    let new_slot = new_slot.expect("the last step swaps");
    assert_ne!(new_slot, old_slot);
    assert_eq!(renderer.probe_atlas().slot(probe), Some(new_slot));
    assert_eq!(
        renderer.probe_atlas().spare_slot(),
        Some(old_slot),
        "the old slot is the spare now"
    );
    let rebaked = both(&renderer, new_slot);
    for (which, (new, before)) in ProbeTexture::ALL.iter().zip(rebaked.iter().zip(&old)) {
        assert!(new != before, "{which:?}: the moved sill is in the new bake");
    }

    // A full bake of the new state in a fresh renderer: the same texels.
    let mut fresh = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    fresh.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let full = both(&fresh, fresh.probe_atlas().slot(probe).unwrap());
    for (which, (a, b)) in ProbeTexture::ALL.iter().zip(rebaked.iter().zip(&full)) {
        assert!(a == b, "{which:?}: the staged re-bake differs from a full bake");
    }
}

/// Background re-bakes: a switch re-bakes the probe it affects over frames (one bake
/// step a frame with a zero budget) and the result equals a full bake of the new state; a
/// switch made while it runs restarts it for the latest state; a switch back to the
/// baked state stops it; a dynamic object's move starts none.
#[test]
fn switching_a_static_rebakes_its_probe_in_the_background() {
    use engine::components::{SwitchState, Switchable};
    use engine::render::probes::rebake::Rebaker;
    let gpu = require_gpu!();
    let mut scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    let probe = entity(&scene, "probe");
    let sill = entity(&scene, "wall_pos_x_below");
    let low = *scene.world.get::<&Transform>(sill).unwrap();
    let raised = |dy: f32| {
        let mut t = low;
        t.translation.y += dy;
        t
    };
    let states = ["low", "raised", "high"]
        .iter()
        .zip([raised(0.0), raised(0.4), raised(0.8)])
        .map(|(name, transform)| SwitchState {
            name: name.to_string(),
            transform,
            hidden: false,
        })
        .collect();
    scene.world.insert_one(sill, Switchable { states, current: 0 }).unwrap();
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let mut rebaker = Rebaker::new(&mut renderer, scene.by_ref());
    let switch = |scene: &mut Scene, rebaker: &mut Rebaker, state: usize| {
        rebaker.switch(&mut scene.world, sill, state);
    };
    let frames = |scene: &Scene, renderer: &mut Renderer, rebaker: &mut Rebaker, n: usize| {
        for _ in 0..n {
            rebaker.run(renderer, &gpu, scene.by_ref(), 0.0).unwrap();
        }
    };
    let radiance = |r: &Renderer| {
        r.probe_atlas()
            .download(&gpu, r.probe_atlas().slot(probe).unwrap(), ProbeTexture::Radiance)
            .unwrap()
    };
    let full_bake = |scene: &Scene| {
        let mut fresh = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        fresh.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
        radiance(&fresh)
    };
    let steps = engine::render::probes::bake_pass::BAKE_STEPS as usize;

    // A dynamic object's move starts nothing.
    let ball = spawn_dynamic_ball(&mut scene, Vec3::new(0.0, 1.0, 0.0));
    engine::systems::propagate_transforms(&mut scene.world);
    scene.world.get::<&mut Transform>(ball).unwrap().translation.x += 1.0;
    engine::systems::propagate_transforms(&mut scene.world);
    rebaker.changed();
    assert!(
        !rebaker.busy(&mut renderer, scene.by_ref()),
        "a dynamic move re-bakes nothing"
    );
    // Nor does a moving sun: LC shadows follow it without a bake.
    let sun = entity(&scene, "sun");
    scene.world.get::<&mut Transform>(sun).unwrap().translation.z += 0.7;
    engine::systems::propagate_transforms(&mut scene.world);
    rebaker.changed();
    assert!(
        !rebaker.busy(&mut renderer, scene.by_ref()),
        "a moving sun re-bakes nothing"
    );
    let bakes = renderer.bakes_done();
    frames(&scene, &mut renderer, &mut rebaker, 3);
    assert_eq!(renderer.bakes_done(), bakes);

    // Raise the sill: one step a frame, swapped in after the last.
    let before = radiance(&renderer);
    switch(&mut scene, &mut rebaker, 1);
    frames(&scene, &mut renderer, &mut rebaker, steps - 1);
    assert_eq!(rebaker.rebakes_done, 0);
    assert!(
        radiance(&renderer) == before,
        "the old bake stays bound while the re-bake runs"
    );
    frames(&scene, &mut renderer, &mut rebaker, 1);
    assert_eq!(rebaker.rebakes_done, 1);
    assert!(!rebaker.busy(&mut renderer, scene.by_ref()));
    assert!(
        radiance(&renderer) == full_bake(&scene),
        "the re-bake equals a full bake of the new state"
    );

    // Switched again half-way: the re-bake restarts for the latest state.
    switch(&mut scene, &mut rebaker, 2);
    frames(&scene, &mut renderer, &mut rebaker, steps / 2);
    switch(&mut scene, &mut rebaker, 0);
    frames(&scene, &mut renderer, &mut rebaker, 2 * steps);
    assert_eq!((rebaker.rebakes_done, rebaker.restarts), (2, 1));
    assert!(
        radiance(&renderer) == full_bake(&scene),
        "the bake is of the latest state"
    );

    // Switched away and back before the re-bake ends: it stops, the bound bake is current.
    switch(&mut scene, &mut rebaker, 1);
    frames(&scene, &mut renderer, &mut rebaker, 3);
    switch(&mut scene, &mut rebaker, 0);
    frames(&scene, &mut renderer, &mut rebaker, steps);
    assert_eq!(rebaker.rebakes_done, 2, "nothing to re-bake after switching back");
    assert!(!rebaker.busy(&mut renderer, scene.by_ref()));
}

/// Frost Hall's shutters and door. Closing the east shutter re-bakes the hall's and the
/// ice sculpture's probes but not the alcove's, which it is out of reach of; and a full
/// bake of the alcove's probe with the shutter closed equals the bake it keeps, texel for
/// texel (the window is not in sight of its bake point), so skipping it loses nothing.
/// Opening the door re-bakes all three. A CPU ray from the hall to crystal_6 meets the
/// door while it is shut, and reaches the crystal once it is open.
#[test]
fn frost_hall_shutters_and_door_rebake_the_probes_they_reach() {
    use engine::components::Switchable;
    use engine::render::probes::rebake::Rebaker;
    use scene_tests::raycast::{Ray, RayCaster};
    let gpu = require_gpu!();
    let mut scene = Scene::load(&fixture("assets/scenes/default.ron")).unwrap();
    let state_of = |scene: &Scene, name: &str| {
        let s = scene.world.get::<&Switchable>(entity(scene, name)).unwrap();
        s.states[s.current].name.clone()
    };
    assert_eq!(state_of(&scene, "shutter_w"), "open");
    assert_eq!(state_of(&scene, "shutter_e"), "open");
    assert_eq!(state_of(&scene, "alcove_door"), "closed");

    let crystal = entity(&scene, "crystal_6");
    let door = entity(&scene, "alcove_door");
    let to_crystal = |scene: &Scene| {
        let target = scene
            .world
            .get::<&engine::components::GlobalTransform>(crystal)
            .unwrap()
            .translation();
        let origin = Vec3::new(5.0, target.y, target.z);
        let hit = RayCaster::new(scene).cast(&Ray {
            origin,
            dir: (target - origin).normalize(),
        });
        hit.map(|h| h.entity)
    };
    assert_eq!(to_crystal(&scene), Some(door), "shut, the door hides crystal_6");

    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let alcove = entity(&scene, "alcove_probe");
    let both = |r: &Renderer, probe: Entity| {
        ProbeTexture::ALL.map(|which| {
            r.probe_atlas()
                .download(&gpu, r.probe_atlas().slot(probe).unwrap(), which)
                .unwrap()
        })
    };
    let alcove_before = both(&renderer, alcove);
    let mut rebaker = Rebaker::new(&mut renderer, scene.by_ref());
    let run_to_end = |scene: &Scene, renderer: &mut Renderer, rebaker: &mut Rebaker| {
        let (bakes, done) = (renderer.bakes_done(), rebaker.rebakes_done);
        let mut frames = 0;
        while rebaker.busy(renderer, scene.by_ref()) {
            rebaker.run(renderer, &gpu, scene.by_ref(), 0.0).unwrap();
            frames += 1;
            assert!(frames < 200, "the re-bake never ends");
        }
        (renderer.bakes_done() - bakes, rebaker.rebakes_done - done)
    };

    let shutter = entity(&scene, "shutter_e");
    let closed = scene
        .world
        .get::<&Switchable>(shutter)
        .unwrap()
        .state("closed")
        .unwrap();
    assert!(rebaker.switch(&mut scene.world, shutter, closed));
    let (_, rebaked) = run_to_end(&scene, &mut renderer, &mut rebaker);
    assert_eq!(rebaked, 2, "the hall's and the ice's probes, not the alcove's");
    assert!(both(&renderer, alcove) == alcove_before, "the alcove's bake is kept");
    let mut fresh = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    fresh.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    assert!(
        both(&fresh, alcove) == alcove_before,
        "a full bake of the alcove's probe with the shutter closed is the bake it kept"
    );
    let hall = entity(&scene, "hall_probe");
    assert!(
        both(&fresh, hall) == both(&renderer, hall),
        "the hall's re-bake equals a full bake"
    );

    let open = scene.world.get::<&Switchable>(door).unwrap().state("open").unwrap();
    assert!(rebaker.switch(&mut scene.world, door, open));
    let (_, rebaked) = run_to_end(&scene, &mut renderer, &mut rebaker);
    assert_eq!(rebaked, 3, "the open door is in sight of every probe");
    assert!(both(&renderer, alcove) != alcove_before, "the alcove sees the hall now");
    assert_ne!(to_crystal(&scene), Some(door), "open, the door is out of the way");
}

/// Radiance in `Rg11b10Ufloat` as the GPU reads it: red bits 0-10, green 11-21, blue
/// 22-31, each a 5-bit exponent (bias 15) over a 6- or 5-bit mantissa.
fn rg11b10_texel(word: u32) -> [f32; 3] {
    let small = |bits: u32, mantissa_bits: u32| {
        let (exponent, mantissa) = (bits >> mantissa_bits, bits & ((1 << mantissa_bits) - 1));
        let fraction = mantissa as f32 / (1 << mantissa_bits) as f32;
        if exponent == 0 {
            fraction * 2f32.powi(-14)
        } else {
            (1.0 + fraction) * 2f32.powi(exponent as i32 - 15)
        }
    };
    [
        small(word & 0x7FF, 6),
        small((word >> 11) & 0x7FF, 6),
        small(word >> 22, 5),
    ]
}

fn bake_cubes(gpu: &engine::gpu::Gpu, scene: &Scene) -> Vec<CubeData> {
    bake_cubes_into(gpu, scene, None)
}

/// Bakes `scene` in the formats its settings stand for (and writes the bake into `dir`)
/// and returns its first probe's cubes (radiance, transmittance) as the atlas holds them.
fn bake_cubes_into(gpu: &engine::gpu::Gpu, scene: &Scene, dir: Option<&Path>) -> Vec<CubeData> {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    if let Some(dir) = dir {
        sync_probes(&mut renderer, gpu, scene, dir, true, |_, _, _| {}).unwrap();
    } else {
        renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    }
    let (entity, _) = scene_probes(&scene.world)[0].clone();
    let slot = renderer.probe_atlas().slot(entity).unwrap();
    ProbeTexture::ALL
        .iter()
        .map(|which| renderer.probe_atlas().download(gpu, slot, *which).unwrap())
        .collect()
}

/// The packed bake is the 16-bit bake, stored: every radiance texel within the 11/10-bit
/// floats' rounding (half a unit in the last place: 1/128 and 1/64 relative), every
/// transmittance texel within half an 8-bit step. And the atlas gives back what it was
/// given: a packed cube uploaded to another slot downloads byte for byte.
#[test]
fn packed_bakes_hold_the_float16_bake_to_the_formats_precision() {
    let gpu = require_gpu!();
    let mut scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    scene.settings.bake.format = engine::settings::ProbeStorage::Float16;
    let full = bake_cubes(&gpu, &scene);
    scene.settings.bake.format = engine::settings::ProbeStorage::Packed;
    let packed = bake_cubes(&gpu, &scene);
    assert_eq!(packed[0].format, TexelFormat::Rg11b10Ufloat);
    assert_eq!(packed[1].format, TexelFormat::Rgba8Unorm);
    let half = |bytes: &[u8], i: usize| half::f16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]).to_f32();
    let (mut worst_radiance, mut worst_transmittance, mut lit) = (0.0f32, 0.0f32, 0);
    for (m, (f, p)) in full[0].levels.iter().zip(&packed[0].levels).enumerate() {
        for (t, word) in p.chunks_exact(4).enumerate() {
            let got = rg11b10_texel(u32::from_le_bytes(word.try_into().unwrap()));
            for (c, got) in got.into_iter().enumerate() {
                let want = half(f, 4 * t + c).max(0.0);
                let allowed = if c == 2 { 1.0 / 64.0 } else { 1.0 / 128.0 };
                // Below the smallest normal the step is absolute.
                let error = (got - want).abs() / want.max(2f32.powi(-14));
                worst_radiance = worst_radiance.max(error / allowed);
                lit += (want > 0.01) as usize;
                assert!(
                    error <= allowed * 1.001,
                    "radiance level {m} texel {t} channel {c}: {got} for {want}"
                );
            }
        }
    }
    for (f, p) in full[1].levels.iter().zip(&packed[1].levels) {
        for (i, byte) in p.iter().enumerate() {
            let error = (*byte as f32 / 255.0 - half(f, i).clamp(0.0, 1.0)).abs();
            worst_transmittance = worst_transmittance.max(error * 255.0);
        }
    }
    eprintln!(
        "packed against float16: radiance within {worst_radiance:.2} of its rounding bound ({lit} lit channels), transmittance within {worst_transmittance:.2} of an 8-bit step"
    );
    assert!(lit > 1000, "the bake should see light: {lit}");
    assert!(worst_transmittance <= 0.5 + 1e-3, "{worst_transmittance}");

    // Upload and download: the same bytes.
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.configure_probes(&gpu, &scene.world, &scene.settings);
    let (entity, _) = scene_probes(&scene.world)[0].clone();
    let slot = renderer.probe_atlas().slot(entity).unwrap();
    for (which, cube) in ProbeTexture::ALL.iter().zip(&packed) {
        renderer.probe_atlas_mut().upload(&gpu, slot, *which, cube);
        assert_eq!(
            &renderer.probe_atlas().download(&gpu, slot, *which).unwrap(),
            cube,
            "{which:?}"
        );
    }
}

/// A BC6H bake (`bake.format=bc6h`, on an adapter that samples BC) is the 16-bit bake's
/// radiance encoded as BC6H: its blocks decode (bcdec) to within BC6H's error of the
/// float16 bake — mean relative error under 1% and 99th percentile under 8%, above
/// what the compression trial measured on Frost Hall (0.0037, 0.025) and on the checker
/// mirror room (0.0049, 0.052), its worst case — and they are not the float16
/// bake's texels rounded another way (the worst texel is off by more than Rg11b10's
/// rounding). Transmittance is stored as in the packed format. The atlas gives back
/// what it was given, block for block.
#[test]
fn bc6h_bakes_hold_the_float16_bake_within_bc6hs_error() {
    let gpu = require_gpu!();
    if !samples_bc(&gpu) {
        return;
    }
    let mut scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    scene.settings.bake.format = engine::settings::ProbeStorage::Float16;
    let full = bake_cubes(&gpu, &scene);
    scene.settings.bake.format = engine::settings::ProbeStorage::Bc6h;
    let bc6h = bake_cubes(&gpu, &scene);
    assert_eq!(bc6h[0].format, TexelFormat::Bc6hUfloat);
    assert_eq!(bc6h[1].format, TexelFormat::Rgba8Unorm);
    let mut errors = Vec::new();
    for (m, (f, b)) in full[0].levels.iter().zip(&bc6h[0].levels).enumerate() {
        let s = full[0].level_size(m);
        assert_eq!(b.len(), 6 * TexelFormat::Bc6hUfloat.image_bytes(s), "level {m}'s bytes");
        let face_blocks = TexelFormat::Bc6hUfloat.image_bytes(s);
        for face in 0..6 {
            let want =
                TexelFormat::Rgba16Float.decode_image(&f[face * (s * s * 8) as usize..][..(s * s * 8) as usize], s);
            let got = TexelFormat::Bc6hUfloat.decode_image(&b[face * face_blocks..][..face_blocks], s);
            for (w, g) in want.iter().zip(&got) {
                for c in 0..3 {
                    errors.push((w[c] - g[c]).abs() / w[c].abs().max(0.02));
                }
            }
        }
    }
    errors.sort_by(|a, b| a.total_cmp(b));
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let p99 = errors[errors.len() * 99 / 100];
    let worst = errors[errors.len() - 1];
    eprintln!("bc6h against float16: relative error mean {mean:.4}, p99 {p99:.4}, worst {worst:.4}");
    assert!(mean < 0.01 && p99 < 0.08, "mean {mean}, p99 {p99}");
    assert!(
        worst > 1.0 / 64.0,
        "blocks that match the float16 bake this closely are not BC6H: {worst}"
    );
    assert_eq!(
        bc6h[1],
        bake_cubes(&gpu, &{
            let mut packed = scene_tests::scene_file("tests/scenes/window_room.ron");
            packed.settings.bake.format = engine::settings::ProbeStorage::Packed;
            scene_tests::build_scene("tests/scenes/window_room.ron", &packed)
        })[1],
        "transmittance as the packed format stores it"
    );

    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.configure_probes(&gpu, &scene.world, &scene.settings);
    let (entity, _) = scene_probes(&scene.world)[0].clone();
    let slot = renderer.probe_atlas().slot(entity).unwrap();
    renderer
        .probe_atlas_mut()
        .upload(&gpu, slot, ProbeTexture::Radiance, &bc6h[0]);
    assert_eq!(
        renderer
            .probe_atlas()
            .download(&gpu, slot, ProbeTexture::Radiance)
            .unwrap(),
        bc6h[0]
    );
}

/// A bake on disk loads only into an atlas of the formats it is stored in (the formats
/// are not in the key: each file names its own), so the atlas holds what baking again
/// would. For every atlas this adapter holds (`auto` among them) and every stored format,
/// after a load the atlas is byte for byte its own bake: a bake in its formats loads as
/// stored, any other (a float16 one too: the radiance bake reads the atlas's own
/// transmittance, so its texels depend on that format) is re-baked, saying what it was
/// stored as.
#[test]
fn a_bake_loads_only_into_an_atlas_of_its_own_formats() {
    use engine::render::probes::atlas::{AdapterFormats, ProbeFormats};
    use engine::settings::ProbeStorage;
    let gpu = require_gpu!();
    let dir = scene_tests::repo_root().join("target/test-bakes/formats");
    let mut scene = Scene::load(&fixture("tests/scenes/window_room.ron")).unwrap();
    let adapter = AdapterFormats::of(&gpu);
    let all = [
        ProbeStorage::Auto,
        ProbeStorage::Float16,
        ProbeStorage::Packed,
        ProbeStorage::Bc6h,
    ];
    let held: Vec<(ProbeStorage, ProbeFormats)> = all
        .into_iter()
        .filter_map(|s| ProbeFormats::for_adapter(s, adapter).ok().map(|f| (s, f)))
        .collect();
    assert!(
        held.len() == all.len() || !scene_tests::in_ci(),
        "CI's lavapipe holds every format"
    );
    let (mut loaded, mut relit, mut rebaked) = (0, 0, 0);
    for (i, &(atlas_storage, atlas)) in held.iter().enumerate() {
        if held[..i].iter().any(|(_, f)| *f == atlas) {
            continue;
        }
        scene.settings.bake.format = atlas_storage;
        let own = bake_cubes(&gpu, &scene);
        for &(stored, stored_formats) in &held[1..] {
            let _ = std::fs::remove_dir_all(&dir);
            scene.settings.bake.format = stored;
            let files = bake_cubes_into(&gpu, &scene, Some(&dir));
            assert_eq!(
                [files[0].format, files[1].format],
                [stored_formats.radiance, stored_formats.transmittance]
            );

            scene.settings.bake.format = atlas_storage;
            let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
            let report = sync_probes(&mut renderer, &gpu, &scene, &dir, false, |_, _, _| {}).unwrap();
            let case = format!("a {stored:?} bake into a {atlas_storage:?} atlas ({atlas:?})");
            if stored_formats == atlas {
                assert_eq!(report, vec![("probe".to_string(), ProbeStatus::Loaded)], "{case}");
                loaded += 1;
            } else if stored_formats.transmittance == atlas.transmittance {
                // The surface bake holds: only the radiance is made again, by a relight.
                assert!(
                    matches!(&report[0].1, ProbeStatus::Relit(why) if why.contains("stored as")),
                    "{case}: {report:?}"
                );
                relit += 1;
            } else {
                assert!(
                    matches!(&report[0].1, ProbeStatus::Baked(why) if why.contains("stored as")),
                    "{case}: {report:?}"
                );
                rebaked += 1;
            }
            for (which, own) in ProbeTexture::ALL.iter().zip(&own) {
                assert!(
                    &renderer.probe_atlas().download(&gpu, 0, *which).unwrap() == own,
                    "{case}: the atlas's {which:?} is not its own bake's, byte for byte"
                );
            }
        }
    }
    eprintln!("{loaded} stored bakes loaded, {relit} relit, {rebaked} re-baked");
}

/// A BC6H atlas on a scene without probes (issue 44, row 7): its one-texel stand-in was
/// not a whole BC6H block, so creating the renderer raised validation errors and the
/// frame came out black. Now the stand-in is one block: no validation error, and the
/// frame is the packed atlas's, byte for byte (a scene without probes samples none).
#[test]
fn a_bc6h_atlas_without_probes_renders_as_the_packed_one() {
    let gpu = require_gpu!();
    if !samples_bc(&gpu) {
        return;
    }
    let mut scene = Scene::load(&fixture("tests/scenes/floor_lights.ron")).unwrap();
    assert!(scene_probes(&scene.world).is_empty());
    let packed = scene_tests::render(&gpu, &scene, None, (160, 90)).unwrap();
    scene.settings.bake.format = engine::settings::ProbeStorage::Bc6h;
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let bc6h = scene_tests::render(&gpu, &scene, None, (160, 90)).unwrap();
    if let Some(e) = pollster::block_on(scope.pop()) {
        panic!("validation error with a BC6H atlas: {e}");
    }
    assert!(packed.pixels().any(|p| p.0[..3] != [0, 0, 0]), "the frame is black");
    assert_eq!(bc6h, packed);
}

/// Whether the adapter samples BC formats; CI's lavapipe does, so there a missing one fails.
fn samples_bc(gpu: &engine::gpu::Gpu) -> bool {
    let has = gpu.device.features().contains(wgpu::Features::TEXTURE_COMPRESSION_BC);
    if !has {
        assert!(
            !scene_tests::in_ci(),
            "CI's lavapipe samples BC formats; this adapter does not"
        );
        eprintln!("skipping: the adapter has no BC texture compression");
    }
    has
}

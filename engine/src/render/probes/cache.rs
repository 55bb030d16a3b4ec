//! Baked probes on disk, load, relight or re-bake: seven cube files per probe
//! (`cube_file.rs`) next to the scene in `<scene>.bake/`, each naming its texel format
//! and holding one of the bake's keys (`key.rs`): `<probe>.transmittance.ktx2` (LC
//! shadows), `<probe>.seen.ktx2` (what the bake point saw: the depths the key is judged
//! against) and the surface bake's four targets, `<probe>.<target>.ktx2`
//! (`surface.rs`), hold the surface key; `<probe>.ktx2`, the radiance, holds the light
//! key. A run loads a bake whose surface key, judged against its own seen depths,
//! matches the scene's and whose formats are the atlas's (what `bake.format` stands for
//! on this adapter), and re-bakes (saying why) one that is missing, stale, unreadable or
//! in other formats; nothing is ever used stale. Of a current bake, a radiance file
//! whose light key differs (a light was edited) or that is missing or unreadable is not
//! re-baked but relit from the surface bake (`relight.rs`), and written again.
//! [`probe_costs`] says what each probe costs on the GPU and on disk (`game inspect`,
//! `game bench`).

use super::atlas::ProbeFormats;
use super::key::BakeJudge;
use super::key_parts::{describe_changes, NamedParts};
use super::seen::SeenDistances;
use super::surface::SURFACE_TARGETS;
use crate::components::ReflectionProbe;
use crate::cube_file::{read_ktx2, write_ktx2, CubeData, TexelFormat};
use crate::error::Result;
use crate::render::rooms::KeptRoomGraph;
use crate::render::{ProbeTexture, Renderer};
use hecs::Entity;
use std::path::{Path, PathBuf};

/// Where a scene's bakes live: `<dir>/<scene stem>.bake/`.
pub fn bake_dir(scene_path: &Path) -> PathBuf {
    let stem = scene_path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    scene_path.with_file_name(format!("{stem}.bake"))
}

/// The file of probe `name` in `dir`.
pub fn probe_file(dir: &Path, name: &str) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!("{safe}.ktx2"))
}

/// What became of each probe when a scene's bakes were synchronised.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProbeStatus {
    /// A current bake was read from disk.
    Loaded,
    /// A current bake was read from disk and its radiance relit, because of the reason
    /// given (a light changed; the radiance file missing or unreadable).
    Relit(String),
    /// Baked now, because of the reason given (missing, stale, unreadable, forced).
    Baked(String),
    /// Baked now (the reason first), but its files could not be written (the second: a
    /// bake folder that is a file, or not writable): the bake serves this run from memory
    /// and is made again next time.
    Unsaved(String, String),
}

impl ProbeStatus {
    /// Whether the probe was baked this run (saved or not).
    pub fn baked(&self) -> bool {
        matches!(self, ProbeStatus::Baked(_) | ProbeStatus::Unsaved(..))
    }
}

/// The files of probe `name` in `dir`: radiance and transmittance.
pub fn probe_files(dir: &Path, name: &str) -> [(ProbeTexture, PathBuf); 2] {
    let radiance = probe_file(dir, name);
    let transmittance = radiance.with_extension("transmittance.ktx2");
    [
        (ProbeTexture::Radiance, radiance),
        (ProbeTexture::Transmittance, transmittance),
    ]
}

/// The file of what probe `name`'s bake point saw, in `dir`.
pub fn seen_file(dir: &Path, name: &str) -> PathBuf {
    probe_file(dir, name).with_extension("seen.ktx2")
}

/// The files of probe `name`'s surface bake in `dir`, in target order.
pub fn surface_files(dir: &Path, name: &str) -> Vec<PathBuf> {
    let file = probe_file(dir, name);
    SURFACE_TARGETS
        .iter()
        .map(|t| file.with_extension(format!("{}.ktx2", t.name)))
        .collect()
}

/// The file beside probe `name`'s bake in `dir` that keeps its key's parts by entity
/// (`key::NamedParts`), to say what changed when the key no longer matches. Messages
/// only: a bake missing it, or with a damaged one, is as current as its key says.
pub fn parts_file(dir: &Path, name: &str) -> PathBuf {
    probe_file(dir, name).with_extension("parts")
}

/// Why `probe`'s bake whose point saw `seen` is stale for the scene `judge` judges: the
/// entities whose part of the key changed since the bake, from its parts file in `dir`
/// (or, without a readable one, that the key differs).
fn why_stale(dir: &Path, probe: &ReflectionProbe, judge: &BakeJudge, seen: &SeenDistances) -> String {
    let stored = crate::files::read_asset_file(&parts_file(dir, &probe.name))
        .ok()
        .and_then(|bytes| NamedParts::from_text(&String::from_utf8_lossy(&bytes)));
    let changes = stored.map(|old| judge.named_parts(probe, seen, None).changes_since(&old));
    match changes {
        Some(changes) if !changes.is_empty() => {
            format!("the scene changed since the bake: {}", describe_changes(&changes))
        }
        _ => "the scene changed since the bake (its key differs)".to_string(),
    }
}

/// Every file of probe `name`'s bake in `dir` (not its parts file: messages only).
pub fn all_files(dir: &Path, name: &str) -> Vec<PathBuf> {
    probe_files(dir, name)
        .into_iter()
        .map(|(_, f)| f)
        .chain([seen_file(dir, name)])
        .chain(surface_files(dir, name))
        .collect()
}

/// What one probe costs: its GPU bytes (radiance, transmittance, surface bake) and its
/// bake files' bytes on disk (all seven; `None` when not baked).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeCost {
    pub name: String,
    pub resolution: u32,
    pub mips: u32,
    pub radiance_bytes: usize,
    pub transmittance_bytes: usize,
    pub surface_bytes: usize,
    pub file_bytes: Option<u64>,
    /// The surface bake's files alone.
    pub surface_file_bytes: Option<u64>,
}

/// The costs of `scene`'s probes (in slot order) stored in `formats`, with the bake
/// files in `dir`; and the atlas's GPU bytes (every probe's slot and the spare).
pub fn probe_costs(
    scene: &crate::scene::Scene,
    dir: &std::path::Path,
    formats: ProbeFormats,
) -> (Vec<ProbeCost>, usize) {
    let probes = crate::components::scene_probes(&scene.world);
    let costs: Vec<ProbeCost> = probes
        .iter()
        .map(|(_, probe)| {
            let (radiance_bytes, transmittance_bytes) =
                super::atlas::probe_gpu_bytes(probe.resolution, probe.mips, formats);
            let bytes = |files: Vec<PathBuf>| -> Option<u64> {
                files.iter().map(|f| std::fs::metadata(f).ok().map(|m| m.len())).sum()
            };
            ProbeCost {
                name: probe.name.clone(),
                resolution: probe.resolution,
                mips: probe.mips,
                radiance_bytes,
                transmittance_bytes,
                surface_bytes: super::surface::surface_gpu_bytes(probe.resolution),
                file_bytes: bytes(all_files(dir, &probe.name)),
                surface_file_bytes: bytes(surface_files(dir, &probe.name)),
            }
        })
        .collect();
    // One face size and mip count for all (the loader checks), one spare slot.
    let atlas = costs.first().map_or(0, |c| {
        (c.radiance_bytes + c.transmittance_bytes + c.surface_bytes) * (costs.len() + 1)
    });
    (costs, atlas)
}

/// A probe whose bake on disk is missing or stale, and why.
#[derive(Clone, Debug)]
pub struct StaleProbe {
    pub entity: Entity,
    pub slot: u32,
    pub name: String,
    pub why: String,
}

/// Sizes the renderer's probe atlas for `scene` and loads each probe's bakes from `dir`
/// when they are current (none with `force`), relighting those whose stored radiance is
/// not (it writes nothing: `startup.rs` does). Returns the probes loaded (or relit)
/// and the ones still to bake.
pub fn load_current(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    dir: &Path,
    force: bool,
) -> (Vec<(String, ProbeStatus)>, Vec<StaleProbe>) {
    let probes = renderer.configure_probes(gpu, &scene.world, &scene.settings);
    let rooms = renderer.bake_rooms(scene.by_ref()).clone();
    let judge = BakeJudge::new(scene.by_ref(), &rooms);
    let mut loaded = Vec::new();
    let mut stale = Vec::new();
    let mut to_relight = Vec::new();
    for (entity, probe) in &probes {
        // configure_probes gave every probe a slot (the loader refuses more than fit).
        let Some(slot) = renderer.probes.slot(*entity) else {
            continue;
        };
        let reason = if force {
            Some("forced".to_string())
        } else {
            match read_current_bake(dir, probe, &judge, renderer.probes.formats) {
                Ok(bake) => {
                    renderer
                        .probes
                        .upload(gpu, slot, ProbeTexture::Transmittance, &bake.transmittance);
                    renderer.probes.surface.upload(gpu, slot, &bake.surface);
                    match bake.radiance {
                        Ok(radiance) => {
                            renderer.probes.upload(gpu, slot, ProbeTexture::Radiance, &radiance);
                            loaded.push((probe.name.clone(), ProbeStatus::Loaded));
                        }
                        Err(why) => {
                            log::info!("probe `{}`: {why}; relighting", probe.name);
                            to_relight.push(*entity);
                            loaded.push((probe.name.clone(), ProbeStatus::Relit(why)));
                        }
                    }
                    renderer.set_seen(*entity, bake.seen);
                    None
                }
                Err(why) => Some(why),
            }
        };
        match reason {
            None => {}
            Some(why) => {
                if !force {
                    log::warn!("probe `{}`: {why}; re-baking", probe.name);
                }
                stale.push(StaleProbe {
                    entity: *entity,
                    slot,
                    name: probe.name.clone(),
                    why,
                });
            }
        }
    }
    if let Err(e) = renderer.relight_probes(gpu, scene.by_ref(), &to_relight) {
        // A device lost now fails the first frame with its own error; the probes are
        // re-baked rather than shown with another light's radiance.
        log::error!("relighting loaded probes failed: {e}; re-baking them");
        loaded.retain(|(_, status)| !matches!(status, ProbeStatus::Relit(_)));
        for entity in to_relight {
            if let (Some(slot), Ok(p)) = (
                renderer.probes.slot(entity),
                scene.world.get::<&ReflectionProbe>(entity),
            ) {
                stale.push(StaleProbe {
                    entity,
                    slot,
                    name: p.name.clone(),
                    why: format!("its relight failed: {e}"),
                });
            }
        }
    }
    (loaded, stale)
}

/// Writes the radiance of the probes `report` says were relit, with its light key, so the
/// next load takes it as stored; one that cannot be written is relit again next time.
pub(super) fn save_relit(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    dir: &Path,
    report: &mut [(String, ProbeStatus)],
) {
    if !crate::files::BAKES_PERSIST || !report.iter().any(|(_, s)| matches!(s, ProbeStatus::Relit(_))) {
        return;
    }
    let rooms = renderer.bake_rooms(scene.by_ref()).clone();
    let judge = BakeJudge::new(scene.by_ref(), &rooms);
    for (entity, probe) in crate::components::scene_probes(&scene.world) {
        let Some((_, ProbeStatus::Relit(why))) = report.iter_mut().find(|(n, _)| *n == probe.name) else {
            continue;
        };
        let written = match (renderer.probes.slot(entity), renderer.seen(entity)) {
            (Some(slot), Some(seen)) => renderer
                .probes
                .download(gpu, slot, ProbeTexture::Radiance)
                .and_then(|cube| write_ktx2(&probe_file(dir, &probe.name), &cube, judge.key(&probe, seen).light)),
            _ => continue,
        };
        if let Err(e) = written {
            log::warn!("probe `{}`: relit, but its radiance not written: {e}", probe.name);
            *why = format!("{why}; not written: {e}");
        }
    }
}

/// Bakes the probes [`load_current`] found stale (in memory: nothing is written).
pub fn bake_stale(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    stale: &[StaleProbe],
    progress: impl FnMut(usize, usize, &str),
) -> Result<()> {
    let entities: Vec<Entity> = stale.iter().map(|p| p.entity).collect();
    renderer.bake_selected(gpu, scene.by_ref(), &entities, progress)
}

/// A current bake read from its files: what the surface key judges, and the radiance,
/// or why it is to be relit.
struct StoredBake {
    transmittance: CubeData,
    surface: Vec<CubeData>,
    seen: SeenDistances,
    radiance: std::result::Result<CubeData, String>,
}

/// `probe`'s bake in `dir`, when it is current for the scene `judge` judges and stored
/// in the `atlas` formats, or why not (missing, stale, unreadable, in other formats).
/// The formats are not in the key, as the file names its own; a bake in others is
/// re-baked rather than converted, because the atlas would then hold other texels than
/// baking again gives (a BC6H or packed cube holds less than the bake). Its radiance is
/// taken when its light key matches and it is readable; else the reason to relight it.
fn read_current_bake(
    dir: &Path,
    probe: &ReflectionProbe,
    judge: &BakeJudge,
    atlas: ProbeFormats,
) -> std::result::Result<StoredBake, String> {
    let seen_path = seen_file(dir, &probe.name);
    let [(_, radiance_path), (_, transmittance_path)] = probe_files(dir, &probe.name);
    let surface_paths = surface_files(dir, &probe.name);
    if std::iter::once(&seen_path)
        .chain([&transmittance_path])
        .chain(&surface_paths)
        .any(|f| !crate::files::exists(f))
    {
        return Err("no bake on disk".to_string());
    }
    let (seen, baked_key) = read_ktx2(&seen_path, probe.resolution, 1, TexelFormat::Rgba16Float)
        .map_err(|e| format!("unreadable bake: {e}"))?;
    let seen = SeenDistances::from_cube(&seen);
    let key = judge.key(probe, &seen);
    if key.surface != baked_key {
        return Err(why_stale(dir, probe, judge, &seen));
    }
    // One of the bake's files, of `mips` levels in `format`, holding `want` as its key.
    let read = |file: &Path, mips: u32, format: TexelFormat, want: u64| match read_ktx2(
        file,
        probe.resolution,
        mips,
        format,
    ) {
        Ok((cube, stored)) if stored == want => Ok(cube),
        Ok(_) => Err("its files are of different bakes (keys differ)".to_string()),
        Err(crate::error::EngineError::BakeFormat { stored, .. }) => Err(format!(
            "its {} is stored as {stored}, and this adapter's atlas holds {format:?} (bake.format)",
            file.display()
        )),
        Err(e) => Err(format!("unreadable bake: {e}")),
    };
    let transmittance = read(
        &transmittance_path,
        super::atlas::full_chain(probe.resolution),
        atlas.transmittance,
        baked_key,
    )?;
    let surface = surface_paths
        .iter()
        .zip(SURFACE_TARGETS)
        .map(|(file, target)| read(file, 1, target.format, baked_key))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let radiance = if !crate::files::exists(&radiance_path) {
        Err("its radiance is not on disk".to_string())
    } else {
        match read_ktx2(&radiance_path, probe.resolution, probe.mips, atlas.radiance) {
            Ok((cube, stored)) if stored == key.light => Ok(cube),
            Ok(_) => Err("the lights changed since its radiance was stored".to_string()),
            Err(crate::error::EngineError::BakeFormat { stored, .. }) => Err(format!(
                "its radiance is stored as {stored}, and this adapter's atlas holds {:?}",
                atlas.radiance
            )),
            Err(e) => Err(format!("its radiance is unreadable: {e}")),
        }
    };
    Ok(StoredBake {
        transmittance,
        surface,
        seen,
        radiance,
    })
}

/// Whether each probe of `scene` has a current bake in `dir` for an atlas of `atlas`
/// formats (`Renderer::probes.formats`: what `bake.format` stands for on the adapter),
/// by name: `None` when it does, else why not. Reads the files; needs no GPU.
pub fn bake_status(scene: &crate::scene::Scene, dir: &Path, atlas: ProbeFormats) -> Vec<(String, Option<String>)> {
    let mut rooms = KeptRoomGraph::default();
    let rooms = rooms.for_bakes(scene.by_ref());
    let judge = BakeJudge::new(scene.by_ref(), rooms);
    crate::components::scene_probes(&scene.world)
        .iter()
        .map(|(_, probe)| (probe.name.clone(), read_current_bake(dir, probe, &judge, atlas).err()))
        .collect()
}

/// Writes the bound bake of probe entity `entity` (its cubes, its surface bake and what
/// it saw) to `dir`
/// with its key for the scene `judge` judges, so the next load finds it current.
pub fn save_probe(
    renderer: &Renderer,
    gpu: &crate::gpu::Gpu,
    judge: &BakeJudge,
    probe: (Entity, &ReflectionProbe),
    dir: &Path,
) -> Result<()> {
    let (entity, desc) = probe;
    let (Some(slot), Some(seen)) = (renderer.probes.slot(entity), renderer.seen(entity)) else {
        return Err(crate::error::EngineError::Device(format!(
            "probe `{}` has no finished bake to save",
            desc.name
        )));
    };
    let key = judge.key(desc, seen);
    for (which, file) in probe_files(dir, &desc.name) {
        let cube = renderer.probes.download(gpu, slot, which)?;
        let holds = match which {
            ProbeTexture::Radiance => key.light,
            ProbeTexture::Transmittance => key.surface,
        };
        write_ktx2(&file, &cube, holds)?;
    }
    for (file, cube) in surface_files(dir, &desc.name)
        .iter()
        .zip(renderer.probes.surface.download(gpu, slot)?)
    {
        write_ktx2(file, &cube, key.surface)?;
    }
    crate::files::write_replacing(
        &parts_file(dir, &desc.name),
        judge.named_parts(desc, seen, None).to_text().as_bytes(),
    )?;
    // Last: a bake whose seen file is missing reads as not on disk.
    write_ktx2(&seen_file(dir, &desc.name), &seen.to_cube(), key.surface)
}

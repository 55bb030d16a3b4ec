//! Baked probes on disk, load or re-bake: three cube files per probe (`cube_file.rs`),
//! `<probe>.ktx2` (radiance), `<probe>.transmittance.ktx2` (LC shadows) and
//! `<probe>.seen.ktx2` (what the bake point saw: the depths the bake key is judged
//! against), next to the scene in `<scene>.bake/`, each holding the bake's key
//! (`key.rs`) and naming its texel format. A run loads a bake whose key, judged
//! against its own seen depths, matches the scene's and whose formats are the atlas's
//! (what `bake.format` stands for on this adapter), and re-bakes (saying why) one that
//! is missing, stale, unreadable or in other formats; nothing is ever used stale.
//! [`probe_costs`] says what each probe costs on the GPU and on disk (`game inspect`,
//! `game bench`).

use super::atlas::ProbeFormats;
use super::key::BakeJudge;
use super::seen::SeenDistances;
use crate::components::ReflectionProbe;
use crate::cube_file::{read_ktx2, write_ktx2, CubeData, TexelFormat};
use crate::error::Result;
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

/// What one probe costs: its GPU bytes (radiance, transmittance) and its bake files'
/// bytes on disk (radiance, transmittance, seen distances; `None` when not baked).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeCost {
    pub name: String,
    pub resolution: u32,
    pub mips: u32,
    pub radiance_bytes: usize,
    pub transmittance_bytes: usize,
    pub file_bytes: Option<u64>,
}

/// The costs of `scene`'s probes (in slot order) stored in `formats`, with the bake
/// files in `dir`; and the atlas's GPU bytes (every probe's slot and the spare).
pub fn probe_costs(
    scene: &crate::scene::Scene,
    dir: &std::path::Path,
    formats: ProbeFormats,
) -> (Vec<ProbeCost>, usize) {
    let probes = crate::render::scene_probes(&scene.world);
    let costs: Vec<ProbeCost> = probes
        .iter()
        .map(|(_, probe)| {
            let (radiance_bytes, transmittance_bytes) =
                super::atlas::probe_gpu_bytes(probe.resolution, probe.mips, formats);
            let files = probe_files(dir, &probe.name)
                .into_iter()
                .map(|(_, f)| f)
                .chain([seen_file(dir, &probe.name)]);
            ProbeCost {
                name: probe.name.clone(),
                resolution: probe.resolution,
                mips: probe.mips,
                radiance_bytes,
                transmittance_bytes,
                file_bytes: files.map(|f| std::fs::metadata(f).ok().map(|m| m.len())).sum(),
            }
        })
        .collect();
    // One face size and mip count for all (the loader checks), one spare slot.
    let atlas = costs
        .first()
        .map_or(0, |c| (c.radiance_bytes + c.transmittance_bytes) * (costs.len() + 1));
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
/// when they are current (none with `force`). Returns the probes loaded and the ones
/// still to bake.
pub fn load_current(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    dir: &Path,
    force: bool,
) -> (Vec<(String, ProbeStatus)>, Vec<StaleProbe>) {
    let probes = renderer.configure_probes(gpu, &scene.world, &scene.settings);
    let judge = BakeJudge::new(&scene.world, &scene.assets, &scene.settings);
    let mut loaded = Vec::new();
    let mut stale = Vec::new();
    for (entity, probe) in &probes {
        // configure_probes gave every probe a slot (the loader refuses more than fit).
        let Some(slot) = renderer.probes.slot(*entity) else {
            continue;
        };
        let reason = if force {
            Some("forced".to_string())
        } else {
            match read_current_bake(dir, probe, &judge, renderer.probes.formats) {
                Ok((cubes, seen)) => {
                    for (which, cube) in &cubes {
                        renderer.probes.upload(gpu, slot, *which, cube);
                    }
                    renderer.set_seen(*entity, seen);
                    None
                }
                Err(why) => Some(why),
            }
        };
        match reason {
            None => loaded.push((probe.name.clone(), ProbeStatus::Loaded)),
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
    (loaded, stale)
}

/// Makes the renderer's probes current for `scene`: loads each probe's bakes from `dir`
/// when their hash matches, bakes the others (all of them with `force`) and writes their
/// files (natively; see `files::BAKES_PERSIST`). Reports what happened to each probe, by
/// name.
pub fn sync_probes(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    dir: &Path,
    force: bool,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<Vec<(String, ProbeStatus)>> {
    let (mut report, to_bake) = load_current(renderer, gpu, scene, dir, force);
    if to_bake.is_empty() {
        return Ok(report);
    }
    let start = web_time::Instant::now();
    bake_stale(renderer, gpu, scene, &to_bake, &mut progress)?;
    let baked = start.elapsed();
    let judge = BakeJudge::new(&scene.world, &scene.assets, &scene.settings);
    for probe in to_bake {
        if crate::files::BAKES_PERSIST {
            let desc = scene.world.get::<&ReflectionProbe>(probe.entity).map(|p| (*p).clone());
            if let Ok(desc) = desc {
                // The bake is made and bound: a folder that cannot take it costs the next
                // run a bake, not this run its frame.
                if let Err(e) = save_probe(renderer, gpu, &judge, (probe.entity, &desc), dir) {
                    log::warn!("probe `{}`: baked, but not written: {e}", probe.name);
                    report.push((probe.name, ProbeStatus::Unsaved(probe.why, e.to_string())));
                    continue;
                }
            }
        }
        report.push((probe.name, ProbeStatus::Baked(probe.why)));
    }
    log::info!(
        "baked {} probe(s) in {:.1} ms on the GPU, then wrote them in {:.1} ms",
        report.iter().filter(|(_, s)| s.baked()).count(),
        baked.as_secs_f64() * 1e3,
        (start.elapsed() - baked).as_secs_f64() * 1e3
    );
    Ok(report)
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
    renderer.bake_selected(gpu, &scene.world, &scene.assets, &scene.settings, &entities, progress)
}

/// Both cubes of `probe`'s bake in `dir` and what its bake point saw, when the bake is
/// current for the scene `judge` judges and stored in the `atlas` formats, or why not
/// (missing, stale, unreadable, in other formats). The formats are not in the key, as
/// the file names its own; a bake in others is re-baked rather than converted, because
/// the atlas would then hold other texels than baking again gives (a radiance bake reads
/// the atlas's own transmittance, and a BC6H or packed cube holds less than the bake).
fn read_current_bake(
    dir: &Path,
    probe: &ReflectionProbe,
    judge: &BakeJudge,
    atlas: ProbeFormats,
) -> std::result::Result<(Vec<(ProbeTexture, CubeData)>, SeenDistances), String> {
    let shapes = |which| match which {
        ProbeTexture::Radiance => probe.mips,
        ProbeTexture::Transmittance => super::atlas::full_chain(probe.resolution),
    };
    let seen_path = seen_file(dir, &probe.name);
    let files = probe_files(dir, &probe.name);
    if std::iter::once(&seen_path)
        .chain(files.iter().map(|(_, f)| f))
        .any(|f| !crate::files::exists(f))
    {
        return Err("no bake on disk".to_string());
    }
    let (seen, baked_key) = read_ktx2(&seen_path, probe.resolution, 1, TexelFormat::Rgba16Float)
        .map_err(|e| format!("unreadable bake: {e}"))?;
    let seen = SeenDistances::from_cube(&seen);
    if judge.key(probe, &seen).full != baked_key {
        return Err("the scene changed since the bake (its key differs)".to_string());
    }
    let mut cubes = Vec::new();
    for (which, file) in files {
        match read_ktx2(&file, probe.resolution, shapes(which), atlas.of_texture(which)) {
            Ok((cube, stored)) if stored == baked_key => cubes.push((which, cube)),
            Ok(_) => return Err("its files are of different bakes (keys differ)".to_string()),
            Err(crate::error::EngineError::BakeFormat { stored, .. }) => {
                return Err(format!(
                    "its {which:?} is stored as {stored}, and this adapter's atlas holds {:?} (bake.format)",
                    atlas.of_texture(which)
                ))
            }
            Err(e) => return Err(format!("unreadable bake: {e}")),
        }
    }
    Ok((cubes, seen))
}

/// Whether each probe of `scene` has a current bake in `dir` for an atlas of `atlas`
/// formats (`Renderer::probes.formats`: what `bake.format` stands for on the adapter),
/// by name: `None` when it does, else why not. Reads the files; needs no GPU.
pub fn bake_status(scene: &crate::scene::Scene, dir: &Path, atlas: ProbeFormats) -> Vec<(String, Option<String>)> {
    let judge = BakeJudge::new(&scene.world, &scene.assets, &scene.settings);
    crate::render::scene_probes(&scene.world)
        .iter()
        .map(|(_, probe)| (probe.name.clone(), read_current_bake(dir, probe, &judge, atlas).err()))
        .collect()
}

/// Writes the bound bake of probe entity `entity` (both cubes and what it saw) to `dir`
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
    let key = judge.key(desc, seen).full;
    for (which, file) in probe_files(dir, &desc.name) {
        let cube = renderer.probes.download(gpu, slot, which)?;
        write_ktx2(&file, &cube, key)?;
    }
    write_ktx2(&seen_file(dir, &desc.name), &seen.to_cube(), key)
}

//! Reusable parts: an entity that says `instance: "../parts/pillar.ron"` stands for the
//! entities of that scene file, placed below it, as Godot instances a scene. Expanding
//! turns a file with instances into the same file written out in place: each part entity
//! named `<instance>/<name>`, its top-level entities children of the instance entity, the
//! names it gives (`parent`, a probe's `hide`, `probe_pin`) and its named materials
//! qualified the same way, its relative paths rebased onto the scene's folder. So static,
//! probes and switches inside a part work as if written in place, and the bake key sees
//! through instances (it sees only the expanded world). Input: a parsed [`SceneFile`]
//! and its path; output: the expanded file (the same one, borrowed, when it has no
//! instance), or an error naming the file, the entity and what is wrong.

use super::format::{EntityDesc, MaterialDesc, MeshSource, SceneFile};
use super::loaded::{scene_err, MAX_ENTITIES};
use crate::error::Result;
use crate::files::{inside_project, normalize};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Most parts nested in one another (a part instancing a part …): deeper is refused, so
/// a mistake cannot expand without end.
pub const MAX_INSTANCE_DEPTH: usize = 8;

/// `file` with every instance expanded in place (see the module's paragraph).
pub fn expand<'f>(path: &Path, file: &'f SceneFile) -> Result<Cow<'f, SceneFile>> {
    if file.entities.iter().all(|e| e.instance.is_none()) {
        return Ok(Cow::Borrowed(file));
    }
    let mut out = SceneFile {
        entities: Vec::with_capacity(file.entities.len()),
        ..file.clone()
    };
    let mut expander = Expander {
        scene: path,
        parts: HashMap::new(),
        chain: vec![normalize(path)],
    };
    let top = Placement {
        file: path.to_path_buf(),
        prefix: String::new(),
        parent: None,
        folder: PathBuf::new(),
    };
    expander.place(&mut out, &file.entities, &top)?;
    Ok(Cow::Owned(out))
}

/// Where one file's entities go: the file they are written in, the prefix of their names
/// and the instance entity they hang below (none at the top), and that file's folder
/// relative to the scene's (what their relative paths are rebased by).
struct Placement {
    file: PathBuf,
    prefix: String,
    parent: Option<String>,
    folder: PathBuf,
}

struct Expander<'a> {
    /// The scene file being loaded (errors about instances name it).
    scene: &'a Path,
    /// Each part file read so far, by its normalised path: read and parsed once however
    /// often it is instanced.
    parts: HashMap<PathBuf, SceneFile>,
    /// The files being expanded, outermost first: a part that instances one of them
    /// would never end.
    chain: Vec<PathBuf>,
}

impl Expander<'_> {
    fn place(&mut self, out: &mut SceneFile, entities: &[EntityDesc], at: &Placement) -> Result<()> {
        let err = |name: &str, what: String| scene_err(&at.file, format!("entity `{name}`: {what}"));
        for desc in entities {
            let mut placed = desc.clone();
            placed.instance = None;
            if let Some(instance) = &at.parent {
                placed.name = format!("{}{}", at.prefix, desc.name);
                placed.parent = Some(match &desc.parent {
                    Some(p) => format!("{}{p}", at.prefix),
                    None => instance.clone(),
                });
                if let Some(probe) = &mut placed.probe {
                    for hidden in &mut probe.hide {
                        *hidden = format!("{}{hidden}", at.prefix);
                    }
                }
                if let Some(pin) = &mut placed.probe_pin {
                    *pin = format!("{}{pin}", at.prefix);
                }
                if let Some(MeshSource::Gltf(rel)) = &mut placed.mesh {
                    *rel = self
                        .rebased(at, rel)
                        .map_err(|e| err(&desc.name, format!("mesh Gltf: {e}")))?;
                }
                if let Some(m) = &mut placed.material {
                    if let Some(of) = &m.of {
                        if !self.part(&at.file).materials.contains_key(of) {
                            return Err(err(
                                &desc.name,
                                format!("material `of: \"{of}\"` names no material of this part's `materials:`"),
                            ));
                        }
                        m.of = Some(qualified(at, of));
                    }
                    self.rebase_textures(at, m).map_err(|e| err(&desc.name, e))?;
                }
            }
            let Some(rel) = &desc.instance else {
                out.entities.push(placed);
                continue;
            };
            // Everything but the placement left at its default (the transform compared
            // apart: a NaN in it is the transform's error, said when it is built).
            let placement_only = EntityDesc {
                parent: desc.parent.clone(),
                instance: desc.instance.clone(),
                ..EntityDesc::new(&desc.name)
            };
            let without_transform = EntityDesc {
                transform: placement_only.transform,
                ..desc.clone()
            };
            if without_transform != placement_only {
                return Err(err(
                    &desc.name,
                    format!("an instance of `{rel}` takes only `name`, `parent` and `transform`; the part's own entities carry the rest (open the part to edit them)"),
                ));
            }
            let part_path = inside_project(at.file.parent().unwrap_or(Path::new("")), Path::new(rel))
                .map_err(|e| err(&desc.name, format!("instance: {e}")))?;
            let part_key = normalize(&part_path);
            if self.chain.contains(&part_key) {
                let names: Vec<String> = self.chain.iter().map(|p| p.display().to_string()).collect();
                return Err(err(
                    &desc.name,
                    format!(
                        "instance `{rel}` is a file being expanded ({} → {}): a part cannot contain itself",
                        names.join(" → "),
                        part_key.display()
                    ),
                ));
            }
            if self.chain.len() > MAX_INSTANCE_DEPTH {
                return Err(err(
                    &desc.name,
                    format!("instance `{rel}` nests parts deeper than {MAX_INSTANCE_DEPTH}"),
                ));
            }
            self.read_part(&part_path, &part_key)?;
            let inner = Placement {
                prefix: format!("{}/", placed.name),
                parent: Some(placed.name.clone()),
                folder: normalize(&at.folder.join(rel))
                    .parent()
                    .map(Path::to_path_buf)
                    .unwrap_or_default(),
                file: part_key.clone(),
            };
            out.entities.push(placed);
            let part = self.part(&part_key).clone();
            for (name, m) in &part.materials {
                let mut m = m.clone();
                self.rebase_textures(&inner, &mut m)
                    .map_err(|e| scene_err(&part_key, format!("named material `{name}`: {e}")))?;
                out.materials.insert(qualified(&inner, name), m);
            }
            self.chain.push(part_key);
            self.place(out, &part.entities, &inner)?;
            self.chain.pop();
            if out.entities.len() > MAX_ENTITIES {
                return Err(scene_err(
                    self.scene,
                    format!("its instances expand to more than {MAX_ENTITIES} entities"),
                ));
            }
        }
        Ok(())
    }

    /// Reads and parses the part at `path` once; a part holds entities and named
    /// materials only (the scene's settings and camera paths are the scene's).
    fn read_part(&mut self, path: &Path, key: &Path) -> Result<()> {
        if self.parts.contains_key(key) {
            return Ok(());
        }
        let bytes = crate::files::read_asset_file(path)?;
        let text = std::str::from_utf8(&bytes).map_err(|e| scene_err(path, format!("not UTF-8 text: {e}")))?;
        let part = super::format::parse_scene(path, text)?;
        if part.settings != crate::settings::RenderSettings::default() {
            return Err(scene_err(
                path,
                "a part has no `settings:` of its own (an instance takes its scene's); remove them",
            ));
        }
        if !part.camera_paths.is_empty() {
            return Err(scene_err(
                path,
                "a part has no `camera_paths:` (they belong to the scene that instances it)",
            ));
        }
        if part.entities.is_empty() {
            return Err(scene_err(path, "the part holds no entities"));
        }
        self.parts.insert(key.to_path_buf(), part);
        Ok(())
    }

    fn part(&self, key: &Path) -> &SceneFile {
        &self.parts[key]
    }

    /// `rel`, named in the part `at.file`, as the scene's folder names it: it must stay
    /// inside the part's own project (the scene's loader checks the scene's).
    fn rebased(&self, at: &Placement, rel: &str) -> std::result::Result<String, String> {
        inside_project(at.file.parent().unwrap_or(Path::new("")), Path::new(rel))?;
        Ok(normalize(&at.folder.join(rel)).to_string_lossy().into_owned())
    }

    fn rebase_textures(&self, at: &Placement, m: &mut MaterialDesc) -> std::result::Result<(), String> {
        for texture in [&mut m.base_color_texture, &mut m.emissive_texture]
            .into_iter()
            .flatten()
        {
            *texture = self.rebased(at, texture)?;
        }
        Ok(())
    }
}

/// A part's named material as the expanded scene names it: the part's path from the
/// scene's folder, `#`, its name (one entry however often the part is instanced).
fn qualified(at: &Placement, name: &str) -> String {
    let file = at
        .file
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!("{}#{name}", normalize(&at.folder.join(file)).display())
}

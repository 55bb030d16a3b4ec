//! The editor's model, apart from the window and the GPU: the document, the world built
//! from it, the selection, what each probe's bake is current for, and the requests the
//! UI makes of the GPU side (re-bake, debug images). The egui panels (`ui.rs`) edit
//! this; kittest drives those panels against it without a window or a GPU.

use super::document::{Document, EditGroup, Field};
use anyhow::Result;
use engine::components::scene_probes;
use engine::components::ReflectionProbe;
use engine::components::{Name, Parent};
use engine::hecs::Entity;
use engine::render::probes::key::{BakeJudge, BakeKey};
use engine::render::probes::key_parts::{describe_changes, NamedParts};
use engine::render::probes::seen::SeenDistances;
use engine::render::probes::seen_memo::SeenMemo;
use engine::render::rooms::KeptRoomGraph;
use engine::scene::{EntityDesc, MaterialDesc, Scene};
use std::collections::HashMap;
use std::path::Path;

/// Debug images the editor can show beside the viewport.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum DebugImage {
    #[default]
    None,
    /// The six faces of this probe's radiance bake (mip 0), as a cross.
    ProbeFaces(String),
    /// The first shadow map's depth.
    ShadowMap,
}

/// A bake spread over frames: probes by name, each in `BAKE_STEPS` steps.
#[derive(Clone, Debug)]
pub struct BakeJob {
    pub probes: Vec<String>,
    /// Index into `probes` and step within it.
    pub probe: usize,
    pub step: u32,
}

impl BakeJob {
    pub fn progress(&self) -> f32 {
        let steps = engine::render::probes::bake_pass::BAKE_STEPS as usize;
        let done = self.probe * steps + self.step as usize;
        done as f32 / (self.probes.len() * steps).max(1) as f32
    }
}

/// What the inspector's material fields edit for an entity `of` a named material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaterialScope {
    /// The named material: every entity of it follows.
    Named,
    /// This entity's overrides over it.
    Entity,
}

pub struct Editor {
    pub doc: Document,
    /// The world built from the document (the last version that built).
    pub scene: Scene,
    built_revision: u64,
    /// Bumped whenever `scene` is rebuilt (the GPU side re-uploads its assets).
    pub scene_generation: u64,
    /// Why the current document does not build (the world shows the last good one).
    pub build_error: Option<String>,
    /// The selected entity, by name (names are unique in a scene).
    pub selected: Option<String>,
    pub show_gizmos: bool,
    /// The viewport's shading view (not part of the scene file).
    pub debug_view: engine::settings::DebugView,
    pub debug_image: DebugImage,
    /// Per probe name: the key of the scene its bake in the atlas was made from, and
    /// what that bake's point saw (what the key is judged against).
    pub baked: HashMap<String, (u64, SeenDistances)>,
    /// Probes whose bake no longer matches the scene.
    pub stale: Vec<String>,
    /// Per stale probe, what changed since its bake: the entities whose part of its key
    /// changed (`engine::render::probes::key::NamedParts`), or that it has none.
    pub stale_why: HashMap<String, String>,
    /// Per probe name: its bake's key in parts, by entity (what `stale_why` compares).
    baked_parts: HashMap<String, NamedParts>,
    /// Per probe name: the light key of the radiance the atlas holds for it (its bake's,
    /// or its last relight's).
    pub lit: HashMap<String, u64>,
    /// Current probes whose lights changed since: the window loop relights them at once
    /// (no re-bake: a light edit changes no surface).
    pub relight_due: Vec<String>,
    /// What the inspector's material fields edit for an entity of a named material.
    pub material_scope: MaterialScope,
    /// The name typed for "Make named".
    pub material_name: String,
    /// The rooms the bake faces cull to, and what each bake's point was found to see:
    /// kept between judgements, so judging after an edit tests only what it changed.
    judging: (KeptRoomGraph, SeenMemo),
    pub bake_job: Option<BakeJob>,
    /// The last thing done or gone wrong, for the status bar.
    pub status: String,
    /// Set when the user asked to quit with unsaved changes (the UI asks first).
    pub confirm_quit: bool,
    /// Set when the user confirmed quitting.
    pub quit: bool,
    /// Path typed into "Add glTF" (kept after an add), and the folder of the last glTF
    /// added, where a bare file name is looked for next.
    pub gltf_to_add: String,
    pub gltf_folder: Option<std::path::PathBuf>,
    /// The last run of the scene's checks (the Checks panel).
    pub checks: Vec<crate::check::CheckResult>,
    /// The last proxy error measured: the world's generation, the probe, the figures.
    proxy_error: Option<(u64, String, engine::render::probes::fit::ProxyError)>,
    /// A switchable shown in another state than the file starts it in: its name and the
    /// state's index. The world holds the state; the window loop re-bakes the probes it
    /// changes in the background, as play does (not written to disk).
    pub preview: Option<(String, usize)>,
    /// The camera path the Camera paths panel edits, and its scrubbed time.
    pub path_selected: Option<String>,
    pub path_time: f32,
    /// The scenes a part was opened from, outermost first: Back returns to the last.
    pub return_to: Vec<std::path::PathBuf>,
    /// The planar views of the viewport's last frame (the Planar reflector section says
    /// whether the selected mirror has one).
    pub planar_views: Vec<engine::render::PlanarViewStats>,
}

impl Editor {
    pub fn open(path: &Path) -> Result<Editor> {
        let doc = Document::open(path)?;
        let scene = Scene::from_file(path, &doc.file)?;
        Ok(Editor::with(doc, scene))
    }

    pub fn with(doc: Document, scene: Scene) -> Editor {
        let mut editor = Editor {
            built_revision: doc.revision,
            doc,
            scene,
            scene_generation: 0,
            build_error: None,
            selected: None,
            show_gizmos: true,
            debug_view: engine::settings::DebugView::None,
            debug_image: DebugImage::None,
            baked: HashMap::new(),
            stale: Vec::new(),
            stale_why: HashMap::new(),
            baked_parts: HashMap::new(),
            lit: HashMap::new(),
            relight_due: Vec::new(),
            judging: Default::default(),
            material_scope: MaterialScope::Named,
            material_name: String::new(),
            bake_job: None,
            status: String::new(),
            confirm_quit: false,
            planar_views: Vec::new(),
            quit: false,
            gltf_to_add: String::new(),
            gltf_folder: None,
            checks: Vec::new(),
            proxy_error: None,
            preview: None,
            path_selected: None,
            path_time: 0.0,
            return_to: Vec::new(),
        };
        editor.update_stale();
        editor
    }

    /// The title bar: file name, and a dirty marker.
    pub fn title(&self) -> String {
        let name = self
            .doc
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        format!("{}{name} — game edit", if self.doc.dirty() { "*" } else { "" })
    }

    /// Rebuilds the world if the document changed since the last build. A document that
    /// does not build (say, a zero scale typed in) keeps the last good world and shows
    /// why; nothing panics and the edit can be undone.
    pub fn sync(&mut self) {
        if self.doc.revision == self.built_revision {
            return;
        }
        self.built_revision = self.doc.revision;
        match Scene::from_file(&self.doc.path, &self.doc.file) {
            Ok(scene) => {
                self.scene = scene;
                self.scene_generation += 1;
                self.build_error = None;
                if let Some(name) = &self.selected {
                    if self.index_of(name).is_none() {
                        self.selected = None;
                    }
                }
                self.update_stale();
                self.apply_preview();
            }
            Err(e) => self.build_error = Some(e.to_string()),
        }
    }

    /// Shows switchable `entity` in state `state` (None: as the file starts it).
    pub fn set_preview(&mut self, preview: Option<(String, usize)>) {
        if preview == self.preview {
            return;
        }
        // Back to the state the file starts in first (the world was built in it).
        if let Some((name, _)) = self.preview.take() {
            let initial = self
                .index_of(&name)
                .and_then(|i| self.doc.file.entities[i].switch.as_ref())
                .and_then(|s| s.states.iter().position(|st| st.name == s.initial));
            if let (Some(e), Some(initial)) = (self.entity_named(&name), initial) {
                engine::systems::set_switch(&mut self.scene.world, e, initial);
            }
        }
        self.preview = preview;
        self.apply_preview();
        engine::systems::propagate_transforms(&mut self.scene.world);
        if self.preview.is_none() {
            self.update_stale();
        }
    }

    /// Puts the previewed switchable in its state; a preview whose entity or state is
    /// gone ends.
    fn apply_preview(&mut self) {
        let Some((name, state)) = self.preview.clone() else {
            return;
        };
        let exists = |e: &engine::hecs::Entity| {
            self.scene
                .world
                .get::<&engine::components::Switchable>(*e)
                .is_ok_and(|s| state < s.states.len())
        };
        match self.entity_named(&name).filter(exists) {
            Some(e) => {
                engine::systems::set_switch(&mut self.scene.world, e, state);
                engine::systems::propagate_transforms(&mut self.scene.world);
            }
            None => self.preview = None,
        }
    }

    /// The selected entity as its handles see it: with the previewed state's transform
    /// in place of its own when it is previewed in a state that has one.
    pub fn handle_target(&self, index: usize) -> EntityDesc {
        let mut desc = self.doc.file.entities[index].clone();
        if let Some(t) = self.previewed_state(index).and_then(|s| s.transform) {
            desc.transform = t;
        }
        desc
    }

    /// Stores what the handles made of `handle_target(index)`.
    pub fn store_handle_edit(&mut self, index: usize, field: Field, edited: EntityDesc) {
        let state = self
            .preview
            .as_ref()
            .filter(|_| self.previewed_state(index).is_some_and(|s| s.transform.is_some()))
            .map(|(_, k)| *k);
        let mut desc = edited;
        let field = match state {
            Some(k) => {
                let own = self.doc.file.entities[index].clone();
                let mut switch = own.switch.clone().expect("previewed");
                switch.states[k].transform = Some(desc.transform);
                desc.transform = own.transform;
                desc.switch = Some(switch);
                Field::Switch
            }
            None => field,
        };
        self.edit_entity(index, field, desc);
    }

    /// The switch state entity `index` is previewed in, if it is.
    fn previewed_state(&self, index: usize) -> Option<&engine::scene::SwitchStateDesc> {
        let (name, k) = self.preview.as_ref()?;
        let desc = &self.doc.file.entities[index];
        (desc.name == *name)
            .then(|| desc.switch.as_ref()?.states.get(*k))
            .flatten()
    }

    /// Recomputes which probes' bakes are out of date: the surface key
    /// (`engine::render::probes::key`) of the scene now, judged against what each bake
    /// saw, differs from its bake's; and which current ones are to be relit: their light
    /// key differs from the one their radiance in the atlas was lit with.
    pub fn update_stale(&mut self) {
        // Judged for the scene as the file starts it: not while a switch state shows.
        if self.preview.is_some() {
            return;
        }
        let scene = &self.scene;
        let (rooms, memo) = &mut self.judging;
        let judge = BakeJudge::new(scene.by_ref(), rooms.for_bakes(scene.by_ref()));
        self.stale.clear();
        self.stale_why.clear();
        self.relight_due.clear();
        for (e, p) in scene_probes(&scene.world) {
            match self.baked.get(&p.name) {
                Some((key, seen)) => {
                    let now = judge.key_remembering((e, &p), seen, memo);
                    if now.surface != *key {
                        // Judged again in parts, for this probe only: it is stale.
                        let changes = self.baked_parts.get(&p.name).map_or_else(Vec::new, |old| {
                            judge.named_parts(&p, seen, Some((e, &mut *memo))).changes_since(old)
                        });
                        let why = match changes.is_empty() {
                            true => "its key differs".to_string(),
                            false => describe_changes(&changes),
                        };
                        self.stale_why.insert(p.name.clone(), why);
                        self.stale.push(p.name);
                    } else if self.lit.get(&p.name) != Some(&now.light) {
                        self.relight_due.push(p.name);
                    }
                }
                None => {
                    self.stale_why.insert(p.name.clone(), "not baked".to_string());
                    self.stale.push(p.name);
                }
            }
        }
    }

    /// The key of the bake of `probe` (on its entity) that saw `seen` for the scene now,
    /// and its parts by entity, judged once with the results the editor keeps.
    fn judged(
        scene: &Scene,
        (rooms, memo): &mut (KeptRoomGraph, SeenMemo),
        (entity, probe): (Entity, &ReflectionProbe),
        seen: &SeenDistances,
    ) -> (BakeKey, NamedParts) {
        let rooms = rooms.for_bakes(scene.by_ref());
        let judge = BakeJudge::new(scene.by_ref(), rooms);
        let key = judge.key_remembering((entity, probe), seen, memo);
        (key, judge.named_parts(probe, seen, Some((entity, memo))))
    }

    /// Records that `probe`'s radiance in the atlas was relit under the scene's lights now.
    pub fn mark_relit(&mut self, probe: &str) {
        if let Some((e, p)) = scene_probes(&self.scene.world)
            .into_iter()
            .find(|(_, p)| p.name == probe)
        {
            if let Some((_, seen)) = self.baked.get(probe) {
                let (key, _) = Self::judged(&self.scene, &mut self.judging, (e, &p), seen);
                self.lit.insert(p.name, key.light);
            }
        }
        self.relight_due.retain(|n| n != probe);
    }

    /// Records that `probe`'s bake, whose point saw `seen`, now matches the scene.
    pub fn mark_baked(&mut self, probe: &str, seen: SeenDistances) {
        if let Some((e, p)) = scene_probes(&self.scene.world)
            .into_iter()
            .find(|(_, p)| p.name == probe)
        {
            let (key, parts) = Self::judged(&self.scene, &mut self.judging, (e, &p), &seen);
            self.baked_parts.insert(p.name.clone(), parts);
            self.lit.insert(p.name.clone(), key.light);
            self.baked.insert(p.name, (key.surface, seen));
        }
        self.update_stale();
    }

    /// Starts a time-sliced re-bake of the stale probes (or all, when none is stale).
    pub fn request_rebake(&mut self) {
        let mut probes = self.stale.clone();
        if probes.is_empty() {
            probes = scene_probes(&self.scene.world)
                .into_iter()
                .map(|(_, p)| p.name)
                .collect();
        }
        if !probes.is_empty() {
            self.status = format!("re-baking {}", probes.join(", "));
            self.bake_job = Some(BakeJob {
                probes,
                probe: 0,
                step: 0,
            });
        }
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.doc.file.entities.iter().position(|e| e.name == name)
    }

    pub fn selected_index(&self) -> Option<usize> {
        self.selected.as_deref().and_then(|n| self.index_of(n))
    }

    /// The document entity a world entity belongs to: itself, or the nearest ancestor
    /// named in the document (a glTF file's nodes are children of the entity that
    /// loads it).
    pub fn owner_name(&self, mut entity: Entity) -> Option<String> {
        for _ in 0..64 {
            if let Ok(name) = self.scene.world.get::<&Name>(entity) {
                if self.index_of(&name.0).is_some() {
                    return Some(name.0.clone());
                }
            }
            entity = self.scene.world.get::<&Parent>(entity).ok()?.0;
        }
        None
    }

    /// The world entity built for document entity `name`.
    pub fn entity_named(&self, name: &str) -> Option<Entity> {
        self.scene
            .world
            .query::<(Entity, &Name)>()
            .iter()
            .filter(|(e, n)| n.0 == name && self.scene.world.get::<&Parent>(*e).is_err())
            .map(|(e, _)| e)
            .next()
    }

    /// Edits the selected entity's description; `field` is what changes (undo grouping).
    pub fn edit_entity(&mut self, index: usize, field: Field, desc: EntityDesc) -> bool {
        let group = EditGroup::entity(&self.doc.file.entities[index].name, field);
        self.doc.edit(group, |f| f.entities[index] = desc)
    }

    /// Sets the named material `name` (of the file's `materials:`) to `material`: every
    /// entity `of` it follows, one undo step per drag. Returns whether it changed.
    pub fn edit_named_material(&mut self, name: &str, material: MaterialDesc) -> bool {
        self.doc.edit(EditGroup::Material { name: name.to_string() }, |f| {
            if let Some(m) = f.materials.get_mut(name) {
                *m = MaterialDesc { of: None, ..material };
            }
        })
    }

    /// How many entities take their material from the named material `name`.
    pub fn material_users(&self, name: &str) -> usize {
        (self.doc.file.entities.iter())
            .filter(|e| e.material.as_ref().and_then(|m| m.of.as_deref()) == Some(name))
            .count()
    }

    /// Makes entity `index`'s material the new named material `name`, in one undo step:
    /// the material has the fields the entity has now (its overrides over the named
    /// material it was `of`, if any), and the entity takes it with no override, so the
    /// world does not change. Refused for an empty name or one the file has.
    pub fn make_material_named(&mut self, index: usize, name: &str) -> Result<()> {
        let name = name.trim();
        anyhow::ensure!(!name.is_empty(), "a named material needs a name");
        let file = &self.doc.file;
        anyhow::ensure!(
            !file.materials.contains_key(name),
            "the scene already has a material named `{name}`"
        );
        let own = file.entities[index].material.clone().unwrap_or_default();
        let fields = match own.of.as_ref().and_then(|of| file.materials.get(of)) {
            Some(base) => own.over(base),
            None => own,
        };
        let named = MaterialDesc { of: None, ..fields };
        let entity = MaterialDesc {
            of: Some(name.to_string()),
            ..MaterialDesc::default()
        };
        self.doc.seal();
        self.doc.edit(EditGroup::MakeNamed, |f| {
            f.materials.insert(name.to_string(), named);
            f.entities[index].material = Some(entity);
        });
        self.doc.seal();
        self.status = format!(
            "made `{}`'s material the named material `{name}`",
            self.doc.file.entities[index].name
        );
        Ok(())
    }

    /// Fits the selected probe's proxy box to the room around its bake point, as one
    /// undo step; the figures before and after go to the status bar.
    pub fn fit_selected_probe(&mut self) {
        let Some(i) = self.selected_index() else { return };
        let name = self.doc.file.entities[i].name.clone();
        let fitted = crate::commands::probes::probe_named(&self.scene, &name).and_then(|probe| {
            let fit = crate::commands::probes::fit_of(&self.scene, &probe)?;
            let transform = crate::commands::probes::placed_transform(&self.scene, &self.doc.file, &name, &fit)?;
            let (_, desc) = crate::commands::probes::with_transform(&self.doc.file, &name, transform)?;
            Ok((probe, desc))
        });
        match fitted {
            Ok((probe, desc)) => {
                let before = crate::commands::probes::error_of(&self.scene, &probe);
                self.doc.seal();
                self.edit_entity(i, Field::Transform, desc);
                self.doc.seal();
                self.status = format!(
                    "fitted {name}'s box to its room (error before: mean {:.2}°, p95 {:.2}°)",
                    before.mean_deg, before.p95_deg
                );
            }
            Err(e) => self.status = format!("cannot fit {name}: {e:#}"),
        }
    }

    /// The proxy error figures of probe `name` in the world as built, measured once per
    /// world.
    pub fn proxy_error(&mut self, name: &str) -> Option<engine::render::probes::fit::ProxyError> {
        if let Some((generation, probe, error)) = &self.proxy_error {
            if *generation == self.scene_generation && probe == name {
                return Some(*error);
            }
        }
        let probe = crate::commands::probes::probe_named(&self.scene, name).ok()?;
        let error = crate::commands::probes::error_of(&self.scene, &probe);
        self.proxy_error = Some((self.scene_generation, name.to_string(), error));
        Some(error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level() -> Editor {
        Editor::open(&engine::scene::default_scene_path().unwrap()).unwrap()
    }

    #[test]
    fn moving_a_static_wall_makes_bakes_stale_and_a_dynamic_object_does_not() {
        let mut ed = level();
        // Bakes that saw everything: every static draw their faces draw is in their keys.
        for name in ["hall_probe", "alcove_probe", "ice_probe"] {
            ed.mark_baked(name, SeenDistances::unobstructed(32));
        }
        assert!(ed.stale.is_empty(), "{:?}", ed.stale);
        let sled = ed.index_of("sled_ring").unwrap();
        let mut desc = ed.doc.file.entities[sled].clone();
        desc.transform.translation[2] += 1.0;
        assert!(ed.edit_entity(sled, Field::Transform, desc));
        ed.sync();
        assert!(ed.stale.is_empty(), "a dynamic edit needs no bake: {:?}", ed.stale);
        let wall = ed.index_of("wall_north").unwrap();
        let mut desc = ed.doc.file.entities[wall].clone();
        desc.transform.translation[2] += 0.5;
        ed.edit_entity(wall, Field::Transform, desc);
        ed.sync();
        // Not the alcove's: its bake faces skip the hall behind the shut door (room
        // culling), so its bake never draws the hall's north wall.
        assert_eq!(ed.stale, ["hall_probe", "ice_probe"]);
        // Each says what changed: the wall first (moved, it also opens the hall's faces
        // onto more of the level, which those bakes saw nothing of).
        for probe in ["hall_probe", "ice_probe"] {
            let why = &ed.stale_why[probe];
            assert!(why.starts_with("`wall_north` changed"), "{probe}: {why}");
        }
        ed.request_rebake();
        assert_eq!(ed.bake_job.as_ref().unwrap().probes.len(), 2);
    }

    /// The material of the entity named `name` in the built world.
    fn material(ed: &Editor, name: &str) -> engine::components::Material {
        let e = ed.entity_named(name).unwrap();
        (*ed.scene.world.get::<&engine::components::Material>(e).unwrap()).clone()
    }

    /// An edit of a named material reaches every entity of it (one undo step takes it
    /// back) and stales the bakes that draw one; making an entity's material named
    /// changes nothing the world shows, and a taken or empty name is refused.
    #[test]
    fn a_named_material_edit_reaches_every_user_and_making_one_changes_no_material() {
        let mut ed = level();
        for name in ["hall_probe", "alcove_probe", "ice_probe"] {
            ed.mark_baked(name, SeenDistances::unobstructed(32));
        }
        let users: Vec<String> = (ed.doc.file.entities.iter())
            .filter(|e| e.material.as_ref().and_then(|m| m.of.as_deref()) == Some("frost_stone"))
            .filter(|e| e.material.as_ref().is_some_and(|m| m.roughness.is_none()))
            .map(|e| e.name.clone())
            .collect();
        assert!(users.len() > 10, "Frost Hall's stone: {users:?}");
        // 17 entities write `material: "frost_stone"`, 4 `(of: "frost_stone", ...)`.
        assert_eq!(ed.material_users("frost_stone"), 21);
        let before: Vec<f32> = users.iter().map(|u| material(&ed, u).roughness).collect();
        let mut stone = ed.doc.file.materials["frost_stone"].clone();
        stone.roughness = Some(0.25);
        assert!(ed.edit_named_material("frost_stone", stone));
        ed.sync();
        for u in &users {
            assert_eq!(material(&ed, u).roughness, 0.25, "{u} follows its named material");
        }
        // The probes whose faces draw the stone see it change, each naming a user.
        assert!(!ed.stale.is_empty());
        for probe in &ed.stale {
            let why = &ed.stale_why[probe];
            assert!(
                users.iter().any(|u| why.contains(&format!("`{u}` changed"))),
                "{probe}: {why}"
            );
        }
        assert!(ed.doc.undo());
        ed.sync();
        let after: Vec<f32> = users.iter().map(|u| material(&ed, u).roughness).collect();
        assert_eq!(after, before, "one undo step takes the edit back");
        assert!(ed.stale.is_empty(), "{:?}", ed.stale);

        let door = ed.index_of("alcove_door").unwrap();
        assert!(ed.doc.file.entities[door].material.as_ref().unwrap().of.is_none());
        let shown = material(&ed, "alcove_door");
        ed.make_material_named(door, "door_wood").unwrap();
        ed.sync();
        let m = ed.doc.file.entities[door].material.clone().unwrap();
        assert_eq!(m.of.as_deref(), Some("door_wood"));
        assert_eq!(
            MaterialDesc { of: None, ..m },
            MaterialDesc::default(),
            "no override left"
        );
        assert_eq!(material(&ed, "alcove_door"), shown, "the door looks as it did");
        assert!(ed.stale.is_empty(), "nothing a bake sees changed: {:?}", ed.stale);
        assert!(ed.make_material_named(door, "door_wood").is_err(), "a taken name");
        assert!(ed.make_material_named(door, "  ").is_err(), "an empty name");
    }

    #[test]
    fn an_edit_that_does_not_build_keeps_the_last_world_and_says_why() {
        let mut ed = level();
        let generation = ed.scene_generation;
        let i = ed.index_of("pedestal").unwrap();
        let mut desc = ed.doc.file.entities[i].clone();
        desc.transform.scale = [0.0, 1.0, 1.0];
        ed.edit_entity(i, Field::Transform, desc);
        ed.sync();
        assert!(
            ed.build_error
                .as_deref()
                .unwrap()
                .contains("entity `pedestal`: scale [0.0, 1.0, 1.0] has 0.0, outside"),
            "{:?}",
            ed.build_error
        );
        assert_eq!(ed.scene_generation, generation);
        ed.doc.undo();
        ed.sync();
        assert!(ed.build_error.is_none());
    }

    #[test]
    fn duplicate_delete_and_add_gltf_change_the_document() {
        let mut ed = level();
        let count = ed.doc.file.entities.len();
        ed.selected = Some("pedestal".into());
        ed.duplicate_selected();
        assert_eq!(ed.selected.as_deref(), Some("pedestal_1"));
        ed.delete_selected();
        assert_eq!(ed.doc.file.entities.len(), count);
        let crystal = engine::scene::default_scene_path()
            .unwrap()
            .with_file_name("../models/crystal.gltf");
        ed.add_gltf(&crystal, [1.0, 2.0, 3.0]).unwrap();
        let added = &ed.doc.file.entities[count];
        assert_eq!(
            added.mesh,
            Some(engine::scene::MeshSource::Gltf("../models/crystal.gltf".into()))
        );
        assert_eq!(added.name, "crystal_7", "crystal_1..6 are taken");
        ed.sync();
        assert!(ed.build_error.is_none(), "{:?}", ed.build_error);
        assert!(ed.entity_named("crystal_7").is_some());
        assert!(ed.add_gltf(Path::new("no/such.gltf"), [0.0; 3]).is_err());
        assert_eq!(ed.doc.file.entities.len(), count + 1);
        // A bare name is found in the folder of the last glTF added.
        ed.add_gltf(Path::new("pillar.gltf"), [0.0; 3]).unwrap();
        assert_eq!(
            ed.doc.file.entities[count + 1].mesh,
            Some(engine::scene::MeshSource::Gltf("../models/pillar.gltf".into()))
        );
    }
}

//! The edited scene file: the parsed RON (`SceneFile`) is the document, every edit a
//! change to it with an undo snapshot, and saving writes it back atomically.
//!
//! Undo groups edits by an [`EditGroup`] (the entity and field being changed) until it is
//! sealed — when the pointer is released and no field has focus — so dragging a value
//! is one undo step, not one per frame. Saving goes through a temporary file in the same
//! folder (flushed and synced), keeps the previous file as `<name>.ron.bak`, then renames
//! the temporary file over the scene: a failure at any point leaves the original intact.
//! The scene format rejects unknown fields at load, so nothing a save would drop can be
//! in a loaded document. (Comments in the file are not kept by a save.)

use crate::app::atomic_write::{write_atomically, WriteFn};
use anyhow::{Context, Result};
use engine::scene::{parse_scene, SceneFile};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The part of an entity an edit changes (one inspector section, or the viewport's
/// translate handle for `Transform`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Transform,
    Mobility,
    Material,
    Light,
    Probe,
    Planar,
    Switch,
    Relations,
    Motion,
}

/// What an edit changes: consecutive edits of the same group, until the group is
/// sealed, are one undo step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EditGroup {
    Entity {
        name: String,
        field: Field,
    },
    Add,
    Delete,
    Duplicate,
    Settings,
    CameraPaths,
    /// The named material `name` (of the file's `materials:`), edited for every user.
    Material {
        name: String,
    },
    /// An entity's material made into a named material.
    MakeNamed,
}

impl EditGroup {
    pub fn entity(name: &str, field: Field) -> EditGroup {
        EditGroup::Entity {
            name: name.to_string(),
            field,
        }
    }
}

pub struct Document {
    pub path: PathBuf,
    pub file: SceneFile,
    /// The file as last loaded or saved (the dirty marker compares against it).
    saved: SceneFile,
    undo: Vec<SceneFile>,
    redo: Vec<SceneFile>,
    /// The edit group still open (a drag in progress), if any.
    open_group: Option<EditGroup>,
    /// Bumped by every change (edit, undo, redo): the world is rebuilt when it moves.
    pub revision: u64,
}

impl Document {
    pub fn open(path: &Path) -> Result<Document> {
        let bytes = engine::files::read_asset_file(path)?;
        let text = String::from_utf8(bytes).with_context(|| format!("{}: not UTF-8 text", path.display()))?;
        let file = parse_scene(path, &text)?;
        Ok(Document::new(path, file))
    }

    pub fn new(path: &Path, file: SceneFile) -> Document {
        Document {
            path: path.to_path_buf(),
            saved: file.clone(),
            file,
            undo: Vec::new(),
            redo: Vec::new(),
            open_group: None,
            revision: 0,
        }
    }

    /// Applies `change` to the document. A change that leaves it equal is no edit. Edits
    /// of the same `group`, until [`Document::seal`], share one undo step.
    pub fn edit(&mut self, group: EditGroup, change: impl FnOnce(&mut SceneFile)) -> bool {
        let before = self.file.clone();
        change(&mut self.file);
        if self.file == before {
            return false;
        }
        if self.open_group.as_ref() != Some(&group) {
            self.undo.push(before);
            self.open_group = Some(group);
        }
        self.redo.clear();
        self.revision += 1;
        true
    }

    /// Ends the open edit group: the next edit is a new undo step.
    pub fn seal(&mut self) {
        self.open_group = None;
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    pub fn undo(&mut self) -> bool {
        self.seal();
        match self.undo.pop() {
            Some(previous) => {
                self.redo.push(std::mem::replace(&mut self.file, previous));
                self.revision += 1;
                true
            }
            None => false,
        }
    }

    pub fn redo(&mut self) -> bool {
        self.seal();
        match self.redo.pop() {
            Some(next) => {
                self.undo.push(std::mem::replace(&mut self.file, next));
                self.revision += 1;
                true
            }
            None => false,
        }
    }

    /// Unsaved changes.
    pub fn dirty(&self) -> bool {
        self.file != self.saved
    }

    /// The document as RON text, in the layout the shipped scenes use.
    pub fn to_ron(&self) -> Result<String> {
        // Optional fields plain, without `Some(…)`, as the loader takes them.
        let config = ron::ser::PrettyConfig::new()
            .indentor("    ".to_string())
            .struct_names(false)
            .separate_tuple_members(false)
            .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
        let body = ron::ser::to_string_pretty(&self.file, config).context("serialising the scene")?;
        Ok(format!(
            "// Saved by `game edit` (comments are not kept by the editor).\n{body}\n"
        ))
    }

    pub fn save(&mut self) -> Result<()> {
        self.save_with(&mut |w: &mut dyn Write, bytes: &[u8]| w.write_all(bytes))
    }

    /// [`Document::save`] with the bytes written by `write` (tests inject failures).
    pub fn save_with(&mut self, write: WriteFn) -> Result<()> {
        let text = self.to_ron()?;
        // What is saved must load: never replace a good file with one the engine rejects.
        parse_scene(&self.path, &text).context("the saved text would not load back (a bug in the editor)")?;
        write_atomically(&self.path, text.as_bytes(), write)?;
        self.saved = self.file.clone();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_text() -> &'static str {
        r#"(entities: [(name: "box", mesh: Some(Primitive(Cube))), (name: "lamp", light: Some((kind: Point(range: 5.0), intensity: 2.0)))])"#
    }

    fn temp_scene(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("editor-doc-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("scene.ron");
        std::fs::write(&path, scene_text()).unwrap();
        path
    }

    #[test]
    fn edits_group_until_sealed_and_undo_redo_walk_them() {
        let path = temp_scene("undo");
        let mut doc = Document::open(&path).unwrap();
        let x = |doc: &Document| doc.file.entities[0].transform.translation[0];
        // A drag: three edits in one group, one undo step.
        for v in [1.0, 2.0, 3.0] {
            assert!(doc.edit(EditGroup::entity("box", Field::Transform), |f| f.entities[0]
                .transform
                .translation[0] = v));
        }
        doc.seal();
        assert!(doc.edit(EditGroup::entity("box", Field::Transform), |f| f.entities[0]
            .transform
            .translation[0] =
            4.0));
        assert!(
            !doc.edit(EditGroup::entity("box", Field::Transform), |f| f.entities[0]
                .transform
                .translation[0] =
                4.0),
            "no change, no edit"
        );
        assert!(doc.dirty());
        assert!(doc.undo());
        assert_eq!(x(&doc), 3.0);
        assert!(doc.undo());
        assert_eq!(x(&doc), 0.0);
        assert!(!doc.dirty());
        assert!(!doc.undo());
        assert!(doc.redo() && doc.redo());
        assert_eq!(x(&doc), 4.0);
        // A new edit after an undo drops the redo branch.
        doc.undo();
        doc.edit(EditGroup::entity("lamp", Field::Light), |f| {
            f.entities[1].light.as_mut().unwrap().intensity = 9.0
        });
        assert!(!doc.can_redo());
    }

    #[test]
    fn save_round_trips_and_keeps_a_backup() {
        let path = temp_scene("save");
        let mut doc = Document::open(&path).unwrap();
        doc.edit(EditGroup::entity("lamp", Field::Light), |f| {
            f.entities[1].light.as_mut().unwrap().intensity = 7.5
        });
        doc.save().unwrap();
        assert!(!doc.dirty());
        let reloaded = Document::open(&path).unwrap();
        assert_eq!(reloaded.file, doc.file);
        let backup = std::fs::read_to_string(path.with_file_name("scene.ron.bak")).unwrap();
        assert_eq!(backup, scene_text());
        let saved = std::fs::read_to_string(&path).unwrap();
        assert!(!saved.contains("None"), "unset options are left out:\n{saved}");
    }

    #[test]
    fn a_save_that_fails_halfway_leaves_the_original_intact() {
        let path = temp_scene("fail");
        let mut doc = Document::open(&path).unwrap();
        doc.edit(EditGroup::entity("lamp", Field::Light), |f| {
            f.entities[1].light.as_mut().unwrap().intensity = 7.5
        });
        let err = doc
            .save_with(&mut |w: &mut dyn Write, bytes: &[u8]| {
                w.write_all(&bytes[..bytes.len() / 2])?;
                Err(std::io::Error::other("disk full (injected)"))
            })
            .unwrap_err();
        assert!(format!("{err:#}").contains("disk full (injected)"), "{err:#}");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            scene_text(),
            "original untouched"
        );
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            leftovers,
            ["scene.ron"],
            "no temporary file, no backup of a failed save"
        );
        assert!(doc.dirty(), "the edit is still unsaved");
    }
}

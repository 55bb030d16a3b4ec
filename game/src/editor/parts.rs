//! Parts in the editor: an instance (`instance: "../parts/pillar.ron"`) is one node of
//! the document; its inspector places it (transform, parent) and opens the part's own
//! file, and Back returns to the scene that placed it, rebuilt with the part as saved.
//! Input: the selected instance's description; output: the editor switched to another
//! document (the world rebuilt, so the window loop re-uploads it), or a status saying
//! why not.

use super::document::{Document, Field};
use super::state::Editor;
use super::widgets::{commit, vec3};
use anyhow::{Context, Result};
use engine::scene::Scene;
use std::path::Path;

impl Editor {
    /// Opens the part that entity `name` instances, keeping this scene to go back to.
    /// Unsaved edits stay: the switch is refused until they are saved or undone.
    pub fn open_part(&mut self, name: &str) -> Result<()> {
        let index = self
            .index_of(name)
            .with_context(|| format!("no entity `{name}` in the scene"))?;
        let Some(rel) = self.doc.file.entities[index].instance.clone() else {
            anyhow::bail!("entity `{name}` is not an instance of a part");
        };
        let folder = self.doc.path.parent().unwrap_or(Path::new("")).to_path_buf();
        let part = engine::files::inside_project(&folder, Path::new(&rel))
            .map_err(|e| anyhow::anyhow!("entity `{name}`: instance: {e}"))?;
        let part = engine::files::normalize(&part);
        let from = self.doc.path.clone();
        self.switch_document(&part)?;
        self.return_to.push(from);
        Ok(())
    }

    /// Back to the scene the open part was opened from (it is loaded again, so every
    /// instance shows the part as saved).
    pub fn back_to_scene(&mut self) -> Result<()> {
        let Some(scene) = self.return_to.last().cloned() else {
            anyhow::bail!("this document was not opened from a scene");
        };
        self.switch_document(&scene)?;
        self.return_to.pop();
        Ok(())
    }

    /// Makes the file at `path` the document, with its world; the editor's view settings
    /// and the way back stay. Refused while the document has unsaved changes.
    fn switch_document(&mut self, path: &Path) -> Result<()> {
        if self.doc.dirty() {
            anyhow::bail!("save or undo the changes to {} first", self.doc.path.display());
        }
        let doc = Document::open(path)?;
        let scene = Scene::from_file(path, &doc.file)?;
        let kept = (
            self.scene_generation + 1,
            std::mem::take(&mut self.return_to),
            self.show_gizmos,
            self.debug_view,
        );
        *self = Editor::with(doc, scene);
        (self.scene_generation, self.return_to, self.show_gizmos, self.debug_view) = kept;
        self.status = format!("opened {}", path.display());
        Ok(())
    }
}

/// The inspector of an instance: where the part is placed, and the part it places.
pub(super) fn instance_inspector(ui: &mut egui::Ui, ed: &mut Editor, index: usize) {
    let mut desc = ed.doc.file.entities[index].clone();
    let rel = desc.instance.clone().unwrap_or_default();
    egui::CollapsingHeader::new("Transform")
        .default_open(true)
        .show(ui, |ui| {
            let t = &mut desc.transform;
            vec3(ui, "translation", &mut t.translation, 0.05);
            vec3(ui, "rotation", &mut t.rotation_deg, 1.0);
            vec3(ui, "scale", &mut t.scale, 0.02);
        });
    commit(ed, index, Field::Transform, &desc);
    super::fields::relations_section(ui, ed, index);
    egui::CollapsingHeader::new("Part").default_open(true).show(ui, |ui| {
        ui.label(format!("instance of {rel}"));
        ui.weak("its entities are edited in the part's own file, for every instance");
        if ui.button("Open part").clicked() {
            let name = desc.name.clone();
            if let Err(e) = ed.open_part(&name) {
                ed.status = format!("{e:#}");
            }
        }
    });
}

/// The way back, shown above the inspector while a part is open.
pub(super) fn back_bar(ui: &mut egui::Ui, ed: &mut Editor) {
    let Some(scene) = ed.return_to.last().cloned() else {
        return;
    };
    ui.horizontal(|ui| {
        ui.label(format!("editing a part of {}", scene.display()));
        if ui.button("Back").clicked() {
            if let Err(e) = ed.back_to_scene() {
                ed.status = format!("{e:#}");
            }
        }
    });
}

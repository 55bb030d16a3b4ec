//! `docs/scenes.md` is the scene format's reference, and this keeps it whole: every field
//! the loader deserialises (each `pub` field of each `Deserialize` struct, and each named
//! field of an enum's variants, in the files that define the scene format, less the
//! `#[serde(skip)]` ones) is named in it as `` `field` ``, and every `ron` example in it
//! loads and builds. The field list is read from the source, so a field added to the
//! format and not to the page fails here.

use anyhow::{bail, Context, Result};
use scene_tests::repo_root;

/// The files whose `Deserialize` types make up a scene file (the render settings are
/// `--set`'s keys, documented in docs/cli.md and checked by the settings table's test).
const FORMAT_SOURCES: &[&str] = &[
    "engine/src/scene/format.rs",
    "engine/src/components.rs",
    "engine/src/motion.rs",
    "engine/src/camera_path.rs",
    "engine/src/assets/primitives.rs",
];

/// The fields `source` deserialises: `pub name:` lines of structs deriving `Deserialize`,
/// and `name: type` inside the braces of their enums' variants, skipping `#[serde(skip)]`.
fn deserialized_fields(source: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut derives = false;
    let mut inside: Option<&str> = None;
    let mut skip_next = false;
    for line in source.lines() {
        let t = line.trim();
        if inside.is_none() {
            if t.starts_with("#[derive(") {
                derives = t.contains("Deserialize");
            } else if derives && (t.starts_with("pub struct ") || t.starts_with("pub enum ")) && t.ends_with('{') {
                inside = Some(if t.starts_with("pub struct ") { "struct" } else { "enum" });
            } else if !t.starts_with("#[") && !t.starts_with("///") {
                derives = false;
            }
            continue;
        }
        if line.starts_with('}') {
            inside = None;
            derives = false;
            continue;
        }
        // `#[serde(skip)]` or `skip_deserializing`; not `skip_serializing_if`, which
        // still reads the field.
        if t == "#[serde(skip)]" || t.contains("skip_deserializing") {
            skip_next = true;
            continue;
        }
        let name_of = |s: &str| s.split(':').next().unwrap_or("").trim().to_string();
        match inside {
            Some("struct") if t.starts_with("pub ") && t.contains(':') => {
                if !skip_next {
                    fields.push(name_of(&t["pub ".len()..]));
                }
                skip_next = false;
            }
            Some("enum") => {
                // `Point { range: f32 },` and `Spot { range: f32, inner_deg: f32, ... }`.
                if let (Some(open), Some(close)) = (t.find('{'), t.rfind('}')) {
                    for part in t[open + 1..close].split(',') {
                        if part.contains(':') {
                            fields.push(name_of(part));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    fields
}

/// The format's fields `doc` does not name as `` `field` ``.
fn missing_from(doc: &str, fields: &[String]) -> Vec<String> {
    fields
        .iter()
        .filter(|f| !doc.contains(&format!("`{f}`")))
        .cloned()
        .collect()
}

fn format_fields() -> Result<Vec<String>> {
    let mut fields = Vec::new();
    for source in FORMAT_SOURCES {
        let path = repo_root().join(source);
        let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
        fields.extend(deserialized_fields(&text));
    }
    fields.sort();
    fields.dedup();
    Ok(fields)
}

fn scenes_doc() -> Result<String> {
    let path = repo_root().join("docs/scenes.md");
    std::fs::read_to_string(&path).with_context(|| path.display().to_string())
}

#[test]
fn every_field_of_the_format_is_in_the_reference() -> Result<()> {
    let fields = format_fields()?;
    // The reading of the source finds the fields it must (and so would find a new one).
    for known in [
        "name",
        "blend_margin",
        "world_uv",
        "range",
        "outer_deg",
        "deg_per_second",
        "events",
        "hide",
    ] {
        if !fields.iter().any(|f| f == known) {
            bail!("the source reading missed `{known}`: {fields:?}");
        }
    }
    // Runtime state the loader skips is not a field.
    for skipped in ["travelled", "applied"] {
        if fields.iter().any(|f| f == skipped) {
            bail!("`{skipped}` is #[serde(skip)]: {fields:?}");
        }
    }
    let doc = scenes_doc()?;
    let missing = missing_from(&doc, &fields);
    if !missing.is_empty() {
        bail!("docs/scenes.md does not name these fields of the scene format: {missing:?}");
    }
    // And a page without one of them is caught.
    let without = doc.replace("`world_uv`", "world-aligned UVs");
    if missing_from(&without, &fields) != ["world_uv"] {
        bail!("a page missing `world_uv` was not caught");
    }
    Ok(())
}

#[test]
fn every_example_in_the_reference_loads() -> Result<()> {
    let doc = scenes_doc()?;
    let mut examples = Vec::new();
    let mut block: Option<String> = None;
    for line in doc.lines() {
        match (&mut block, line.trim_start()) {
            (None, "```ron") => block = Some(String::new()),
            (Some(text), "```") => {
                examples.push(std::mem::take(text));
                block = None;
            }
            (Some(text), _) => {
                text.push_str(line);
                text.push('\n');
            }
            _ => {}
        }
    }
    if examples.len() < 2 {
        bail!(
            "docs/scenes.md has {} ron examples, expected a starting scene and the one of each kind",
            examples.len()
        );
    }
    for (i, example) in examples.iter().enumerate() {
        // Relative paths resolve as from a file in assets/scenes/, where scenes live.
        let path = repo_root().join(format!("assets/scenes/docs_example_{i}.ron"));
        let scene = engine::scene::Scene::from_bytes(&path, example.as_bytes())
            .with_context(|| format!("example {i} of docs/scenes.md:\n{example}"))?;
        if scene.world.is_empty() {
            bail!("example {i} is empty");
        }
    }
    Ok(())
}

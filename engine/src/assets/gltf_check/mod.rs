//! Whole-file glTF validation, in the manner of the Khronos glTF-Validator: every object
//! in the file is checked, whether a scene reaches it or not. Input: the parsed JSON
//! (`gltf::json::Root`), the GLB binary chunk and the folder external URIs resolve
//! against. Output: [`Findings`], each naming the object by its JSON pointer
//! (`/bufferViews/0/byteStride`) and the validator's issue code where it has one
//! ([`CODES`] is the table), plus the buffers' bytes for the importer.
//!
//! What the validator calls an error is an error here, except the problems the engine
//! has one safe reading of (a non-unit rotation is normalised, say): those are warnings,
//! marked `loads_around` in [`CODES`]. `tests/tests/gltf_validator.rs` runs the real
//! validator over the project's glTF corpus and holds the engine to it.
//!
//! The findings and the issue-code table are in `findings.rs`, the URIs and buffers in
//! `uris.rs`; this file holds the checks of the JSON.

mod findings;
mod uris;

pub use findings::{json_pointer, row, Code, Finding, Findings, Severity, CODES};
pub use uris::{data_uri, load_buffers, percent_decode};
use uris::{shorten, uri_syntax_problem};

use gltf::json;

/// The GLB container's header, before the `gltf` crate reads it: a total length under
/// its own 12 bytes underflows a subtraction there (found by fuzzing).
pub fn check_glb_header(bytes: &[u8], findings: &mut Findings) {
    let Some(rest) = bytes.strip_prefix(b"glTF") else {
        return;
    };
    let word = |at: usize| {
        rest.get(at..at + 4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    };
    // In the header's order, stopping at the first fault as the validator does.
    match (word(0), word(4)) {
        (None, _) | (_, None) => findings.add("GLB_LENGTH_TOO_SMALL", "", "the GLB header is cut short"),
        (Some(version), _) if version != 2 => findings.add(
            "GLB_INVALID_VERSION",
            "",
            format!("GLB version {version}; only 2 exists"),
        ),
        (_, Some(length)) if length < 12 => findings.add(
            "GLB_LENGTH_TOO_SMALL",
            "",
            format!("GLB length {length} is shorter than the 12-byte header"),
        ),
        _ => {}
    }
}

/// A parse failure of the JSON, as a finding: serde names the line and column.
pub fn parse_failure(message: &str, findings: &mut Findings) {
    let code = if message.contains("missing field") {
        "UNDEFINED_PROPERTY"
    } else if message.contains("invalid type") || message.contains("invalid value") {
        "TYPE_MISMATCH"
    } else {
        "INVALID_JSON"
    };
    findings.add(code, "", message.to_string());
}

/// The checks on the JSON alone, every object of every array. Returns whether the
/// document is sound enough for the `gltf` crate's typed view of it (the accessor and
/// importer stages index and unwrap through it without checks).
pub fn check_json(root: &json::Root, findings: &mut Findings) -> bool {
    let before = findings.0.len();
    check_references_gltf_would_panic_on(root, findings);
    if findings.0[before..].iter().any(|f| f.severity == Severity::Error) {
        return false;
    }
    check_buffer_views(root, findings);
    check_nodes(root, findings);
    check_scenes(root, findings);
    check_extensions(root, findings);
    check_image_uris(root, findings);
    // gltf-json's own validator: references, required properties, enum values, over the
    // whole root. Where a check above already named an object, its finding stands. Any
    // fault it sees makes the typed view unsafe: it unwraps each value it checked (an
    // accessor `type` of " VEC3" panicked there; found by fuzzing).
    let mut references_sound = true;
    use json::validation::Validate;
    root.validate(root, json::Path::new, &mut |path: &dyn Fn() -> json::Path, error| {
        use json::validation::Error as E;
        let pointer = json_pointer(path().as_str());
        references_sound = false;
        let (code, message) = match error {
            E::IndexOutOfBounds => ("UNRESOLVED_REFERENCE", "refers to an object that does not exist"),
            E::Missing => ("UNDEFINED_PROPERTY", "a required property is missing"),
            E::Invalid => ("VALUE_NOT_IN_LIST", "the value is not one the specification allows"),
            E::Oversize => ("VALUE_NOT_IN_RANGE", "the value exceeds what this machine can address"),
            E::Unsupported => ("UNSUPPORTED_EXTENSION_REQUIRED", "needs an extension the engine lacks"),
        };
        if !findings.has_at(&pointer) {
            findings.add(code, pointer, message);
        }
    });
    references_sound
}

/// gltf-json's validator indexes a few arrays without a check (a POSITION accessor out
/// of range panics) and `gltf`'s `Image::source` unwraps what it leaves unchecked: exactly
/// one of `uri` and `bufferView`, and a `mimeType` with a view (found by fuzzing).
fn check_references_gltf_would_panic_on(root: &json::Root, findings: &mut Findings) {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &prim.attributes {
                if accessor.value() >= root.accessors.len() {
                    findings.add(
                        "UNRESOLVED_REFERENCE",
                        format!("/meshes/{m}/primitives/{p}/attributes/{}", semantic_name(semantic)),
                        format!(
                            "accessor {} does not exist ({} accessors)",
                            accessor.value(),
                            root.accessors.len()
                        ),
                    );
                }
            }
        }
    }
    for (i, image) in root.images.iter().enumerate() {
        let at = format!("/images/{i}");
        match (&image.uri, &image.buffer_view) {
            (Some(_), None) => {}
            (None, Some(view)) if view.value() >= root.buffer_views.len() => findings.add(
                "UNRESOLVED_REFERENCE",
                format!("{at}/bufferView"),
                format!(
                    "buffer view {} does not exist ({} views)",
                    view.value(),
                    root.buffer_views.len()
                ),
            ),
            (None, Some(_)) if image.mime_type.is_none() => {
                findings.add("UNSATISFIED_DEPENDENCY", at, "has a bufferView but no mimeType")
            }
            (None, Some(_)) => {}
            (Some(_), Some(_)) => findings.add("ONE_OF_MISMATCH", at, "has both a uri and a bufferView"),
            (None, None) => findings.add("ONE_OF_MISMATCH", at, "has neither a uri nor a bufferView"),
        }
    }
}

fn semantic_name(semantic: &json::validation::Checked<json::mesh::Semantic>) -> String {
    match semantic {
        json::validation::Checked::Valid(s) => s.to_string(),
        json::validation::Checked::Invalid => "(invalid)".to_string(),
    }
}

/// byteStride: 4 to 252, a multiple of 4, at most byteLength; the view within its buffer.
fn check_buffer_views(root: &json::Root, findings: &mut Findings) {
    for (i, view) in root.buffer_views.iter().enumerate() {
        let length = view.byte_length.0;
        if let Some(stride) = view.byte_stride.map(|s| s.0 as u64) {
            let at = format!("/bufferViews/{i}/byteStride");
            if !(4..=252).contains(&stride) {
                findings.add(
                    "VALUE_NOT_IN_RANGE",
                    &at,
                    format!("byteStride {stride} is not within 4..=252"),
                );
            } else if !stride.is_multiple_of(4) {
                findings.add(
                    "VALUE_MULTIPLE_OF",
                    &at,
                    format!("byteStride {stride} is not a multiple of 4"),
                );
            }
            if stride > length {
                findings.add(
                    "BUFFER_VIEW_TOO_BIG_BYTE_STRIDE",
                    &at,
                    format!("byteStride {stride} is greater than byteLength {length}"),
                );
            }
        }
        if let Some(buffer) = root.buffers.get(view.buffer.value()) {
            let offset = view.byte_offset.map(|o| o.0).unwrap_or(0);
            if offset.checked_add(length).is_none_or(|end| end > buffer.byte_length.0) {
                findings.add(
                    "BUFFER_VIEW_TOO_LONG",
                    format!("/bufferViews/{i}/byteLength"),
                    format!(
                        "offset {offset} + length {length} does not fit buffer {} of byteLength {}",
                        view.buffer.value(),
                        buffer.byte_length.0
                    ),
                );
            }
        }
    }
}

/// The node graph must be a forest: no node with two parents, no loops, whether a
/// scene reaches the nodes or not. Rotations must be unit quaternions.
fn check_nodes(root: &json::Root, findings: &mut Findings) {
    let n = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for (i, node) in root.nodes.iter().enumerate() {
        for (k, child) in node.children.iter().flatten().enumerate() {
            let c = child.value();
            if c >= n {
                continue; // UNRESOLVED_REFERENCE, from the reference check
            }
            match parent[c] {
                Some(first) if first != i => findings.add(
                    "NODE_PARENT_OVERRIDE",
                    format!("/nodes/{i}/children/{k}"),
                    format!("node {c} already has parent {first}"),
                ),
                _ => parent[c] = Some(i),
            }
        }
        if let Some(rotation) = node.rotation {
            let length = glam::Vec4::from_array(rotation.0).length();
            // The validator's tolerance, measured against it (tests/tests/gltf_validator.rs).
            if (length - 1.0).abs() > 0.00769 {
                findings.add(
                    "ROTATION_NON_UNIT",
                    format!("/nodes/{i}/rotation"),
                    format!("rotation has length {length}; loaded normalised"),
                );
            }
        }
    }
    // With one parent each, a loop is a parent chain that comes back to its start.
    for start in 0..n {
        let mut at = parent[start];
        for _ in 0..n {
            match at {
                Some(p) if p == start => {
                    findings.add("NODE_LOOP", format!("/nodes/{start}"), "node is part of a node loop");
                    break;
                }
                Some(p) => at = parent[p],
                None => break,
            }
        }
    }
}

/// A scene lists root nodes only.
fn check_scenes(root: &json::Root, findings: &mut Findings) {
    let mut has_parent = vec![false; root.nodes.len()];
    for node in &root.nodes {
        for child in node.children.iter().flatten() {
            if let Some(slot) = has_parent.get_mut(child.value()) {
                *slot = true;
            }
        }
    }
    for (s, scene) in root.scenes.iter().enumerate() {
        for (k, node) in scene.nodes.iter().enumerate() {
            if has_parent.get(node.value()).copied().unwrap_or(false) {
                findings.add(
                    "SCENE_NON_ROOT_NODE",
                    format!("/scenes/{s}/nodes/{k}"),
                    format!("node {} is not a root node", node.value()),
                );
            }
        }
    }
}

/// Extensions a file may list as required: the ones whose data the importer reads.
pub const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
];

fn check_extensions(root: &json::Root, findings: &mut Findings) {
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext.as_str()) {
            findings.add(
                "UNSUPPORTED_EXTENSION_REQUIRED",
                format!("/extensionsRequired/{i}"),
                format!("requires extension `{ext}`, which the engine does not support"),
            );
        }
    }
}

/// Image URIs are only read when a material draws with them; their syntax is checked
/// here for every image.
fn check_image_uris(root: &json::Root, findings: &mut Findings) {
    for (i, image) in root.images.iter().enumerate() {
        if let Some(uri) = &image.uri {
            let at = format!("/images/{i}/uri");
            if let Some(problem) = uri_syntax_problem(uri) {
                findings.add("INVALID_URI", at, format!("`{}`: {problem}", shorten(uri)));
            } else if let Some(payload) = uri.strip_prefix("data:") {
                if let Err(problem) = data_uri(payload) {
                    findings.add("INVALID_URI", at, format!("data URI: {problem}"));
                }
            }
        }
    }
}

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

use crate::assets::read_asset_file;
use gltf::json;
use std::fmt;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

/// One problem in a file: where (a JSON pointer, RFC 6901), what (an issue code) and a
/// sentence for a person.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Finding {
    pub severity: Severity,
    pub code: &'static str,
    pub pointer: String,
    pub message: String,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let pointer = if self.pointer.is_empty() { "/" } else { &self.pointer };
        write!(f, "{pointer}: {} [{}]", self.message, self.code)
    }
}

/// An issue code the engine reports, its severity here and, for a code the validator
/// calls an error, why the engine can load around it when it does.
pub struct Code {
    pub code: &'static str,
    /// The JSON pointers the row applies to (a prefix; empty: all). The first matching
    /// row gives a finding its severity.
    pub scope: &'static str,
    /// Also a code of the Khronos validator (else the engine's own).
    pub validator: bool,
    pub severity: Severity,
    pub loads_around: Option<&'static str>,
}

const fn error(code: &'static str) -> Code {
    Code {
        code,
        scope: "",
        validator: true,
        severity: Severity::Error,
        loads_around: None,
    }
}

const fn loads_around(code: &'static str, scope: &'static str, how: &'static str) -> Code {
    Code {
        code,
        scope,
        validator: true,
        severity: Severity::Warning,
        loads_around: Some(how),
    }
}

const fn own(code: &'static str, severity: Severity) -> Code {
    Code {
        code,
        scope: "",
        validator: false,
        severity,
        loads_around: None,
    }
}

/// Every code the engine reports. The validator's codes keep the validator's meaning;
/// `docs/gltf.md` prints this table for people.
pub const CODES: &[Code] = &[
    error("INVALID_JSON"),
    error("UNDEFINED_PROPERTY"),
    error("TYPE_MISMATCH"),
    error("VALUE_NOT_IN_RANGE"),
    error("VALUE_MULTIPLE_OF"),
    // A warning in the validator (enums may grow); the engine cannot read an unknown
    // accessor type or primitive mode, so here it is an error.
    error("VALUE_NOT_IN_LIST"),
    error("UNRESOLVED_REFERENCE"),
    error("ONE_OF_MISMATCH"),
    error("UNSATISFIED_DEPENDENCY"),
    error("GLB_INVALID_VERSION"),
    error("GLB_LENGTH_TOO_SMALL"),
    error("INVALID_URI"),
    error("BUFFER_DATA_URI_MIME_TYPE_INVALID"),
    error("BUFFER_MISSING_GLB_DATA"),
    error("BUFFER_BYTE_LENGTH_MISMATCH"),
    error("BUFFER_VIEW_TOO_BIG_BYTE_STRIDE"),
    error("BUFFER_VIEW_TOO_LONG"),
    error("ACCESSOR_TOO_LONG"),
    error("ACCESSOR_SMALL_BYTESTRIDE"),
    error("ACCESSOR_SPARSE_INDEX_OOB"),
    error("ACCESSOR_INDEX_OOB"),
    error("ACCESSOR_INVALID_FLOAT"),
    error("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT"),
    error("MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT"),
    error("MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT"),
    error("NODE_LOOP"),
    error("NODE_PARENT_OVERRIDE"),
    error("SCENE_NON_ROOT_NODE"),
    loads_around(
        "ROTATION_NON_UNIT",
        "",
        "the quaternion is normalised (lengths within 0.00769 of 1 pass, as in the validator)",
    ),
    loads_around(
        "MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE",
        "",
        "a view without byteStride is read as tightly packed, which is its only reading",
    ),
    loads_around(
        "MESH_PRIMITIVE_TOO_FEW_TEXCOORDS",
        "",
        "the texture is sampled at texture coordinate (0, 0) across the primitive",
    ),
    loads_around(
        "IO_ERROR",
        "/images/",
        "an image that cannot be read is drawn with the fallback checker texture",
    ),
    loads_around(
        "IMAGE_DATA_INVALID",
        "",
        "an image that does not decode is drawn with the fallback checker texture",
    ),
    error("IO_ERROR"),
    own("NON_RELATIVE_URI", Severity::Warning),
    own("UNSUPPORTED_EXTENSION_REQUIRED", Severity::Error),
    own("NO_SCENE", Severity::Warning),
    own("UNSUPPORTED_FEATURE", Severity::Warning),
    own("PRIMITIVE_NOT_DRAWN", Severity::Warning),
    own("NORMALS_REPLACED", Severity::Warning),
];

/// The table row of `code` at `pointer`; every code the engine emits has one.
pub fn row(code: &str, pointer: &str) -> Option<&'static Code> {
    CODES.iter().find(|c| c.code == code && pointer.starts_with(c.scope))
}

/// What a check found in one file, in the order found.
#[derive(Clone, Debug, Default)]
pub struct Findings(pub Vec<Finding>);

impl Findings {
    /// Records `code` at `pointer` with the severity the table gives it.
    pub fn add(&mut self, code: &'static str, pointer: impl Into<String>, message: impl Into<String>) {
        let pointer = pointer.into();
        let severity = row(code, &pointer).map(|c| c.severity).unwrap_or(Severity::Error);
        // One finding per object and code: two checks may see the same fault.
        if self.0.iter().any(|f| f.code == code && f.pointer == pointer) {
            return;
        }
        self.0.push(Finding {
            severity,
            code,
            pointer,
            message: message.into(),
        });
    }

    pub fn errors(&self) -> impl Iterator<Item = &Finding> {
        self.0.iter().filter(|f| f.severity == Severity::Error)
    }

    pub fn warnings(&self) -> impl Iterator<Item = &Finding> {
        self.0.iter().filter(|f| f.severity == Severity::Warning)
    }

    pub fn has_errors(&self) -> bool {
        self.errors().next().is_some()
    }

    fn has_at(&self, pointer: &str) -> bool {
        self.0.iter().any(|f| f.pointer == pointer)
    }
}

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

/// Every buffer's bytes, at least `byteLength` long and padded to a multiple of four
/// (accessors may read whole words); `None` where a finding says why not.
pub fn load_buffers(
    root: &json::Root,
    base: &Path,
    mut blob: Option<Vec<u8>>,
    findings: &mut Findings,
) -> Vec<Option<Vec<u8>>> {
    root.buffers
        .iter()
        .enumerate()
        .map(|(i, buffer)| {
            let at = format!("/buffers/{i}");
            let data = match &buffer.uri {
                None if i == 0 && blob.is_some() => blob.take(),
                None => {
                    findings.add(
                        "BUFFER_MISSING_GLB_DATA",
                        &at,
                        "names the GLB binary chunk, which is missing",
                    );
                    None
                }
                Some(uri) => buffer_uri(uri, base, &format!("{at}/uri"), findings),
            };
            let mut data = data?;
            let declared = buffer.byte_length.0;
            if (data.len() as u64) < declared {
                findings.add(
                    "BUFFER_BYTE_LENGTH_MISMATCH",
                    &at,
                    format!("{} bytes, shorter than its byteLength {declared}", data.len()),
                );
                return None;
            }
            data.resize(data.len().next_multiple_of(4), 0);
            Some(data)
        })
        .collect()
}

fn buffer_uri(uri: &str, base: &Path, at: &str, findings: &mut Findings) -> Option<Vec<u8>> {
    if let Some(problem) = uri_syntax_problem(uri) {
        findings.add("INVALID_URI", at, format!("`{}`: {problem}", shorten(uri)));
        return None;
    }
    if let Some(payload) = uri.strip_prefix("data:") {
        return match data_uri(payload) {
            Ok((media_type, bytes)) => {
                if !matches!(media_type, "application/octet-stream" | "application/gltf-buffer") {
                    findings.add(
                        "BUFFER_DATA_URI_MIME_TYPE_INVALID",
                        at,
                        format!("data URI media type `{media_type}`; a buffer is application/octet-stream or application/gltf-buffer"),
                    );
                    return None;
                }
                Some(bytes)
            }
            Err(problem) => {
                findings.add("INVALID_URI", at, format!("data URI: {problem}"));
                None
            }
        };
    }
    if is_non_relative(uri) {
        findings.add(
            "NON_RELATIVE_URI",
            at,
            format!("`{uri}` is not relative to the file; glTF assets should be"),
        );
    }
    let file = match crate::files::inside_project(base, Path::new(&percent_decode(uri))) {
        Ok(file) => file,
        Err(e) => {
            findings.add("IO_ERROR", at, format!("{e}: not read"));
            return None;
        }
    };
    match read_asset_file(&file) {
        Ok(bytes) => Some(bytes),
        Err(e) => {
            findings.add("IO_ERROR", at, e.to_string());
            None
        }
    }
}

/// The bytes of a `data:` URI after its scheme: `[media type][;base64],payload`. The
/// payload is percent-encoded unless `;base64` is given. Returns the media type too.
pub fn data_uri(payload: &str) -> Result<(&str, Vec<u8>), String> {
    let (header, data) = payload
        .split_once(',')
        .ok_or_else(|| "no `,` between the media type and the data".to_string())?;
    match header.strip_suffix(";base64") {
        Some(media_type) => {
            use base64::Engine as _;
            // Padding is optional in data URIs, as in the validator.
            let engine = base64::engine::GeneralPurpose::new(
                &base64::alphabet::STANDARD,
                base64::engine::GeneralPurposeConfig::new()
                    .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
            );
            let bytes = engine.decode(data).map_err(|e| format!("bad base64: {e}"))?;
            Ok((media_type, bytes))
        }
        None => Ok((header, percent_decode(data).into_bytes())),
    }
}

/// What RFC 3986 forbids that a glTF URI can get wrong: a malformed `data:` header, or an
/// authority with an unclosed IPv6 bracket or a port that is not a number.
fn uri_syntax_problem(uri: &str) -> Option<String> {
    if let Some(payload) = uri.strip_prefix("data:") {
        return (!payload.contains(',')).then(|| "a data URI needs `,` before its data".to_string());
    }
    let after_scheme = scheme(uri).map(|s| &uri[s.len() + 1..])?;
    let authority = after_scheme.strip_prefix("//")?;
    let authority = authority.split(['/', '?', '#']).next().unwrap_or("");
    let host_port = authority.rsplit_once('@').map(|(_, h)| h).unwrap_or(authority);
    let port = if let Some(v6) = host_port.strip_prefix('[') {
        let Some((_, rest)) = v6.split_once(']') else {
            return Some("an IPv6 host without its closing `]`".to_string());
        };
        if !rest.is_empty() && !rest.starts_with(':') {
            return Some("text after the IPv6 host that is not a port".to_string());
        }
        rest.strip_prefix(':')
    } else if host_port.contains(['[', ']']) {
        return Some("`[` or `]` outside an IPv6 host".to_string());
    } else {
        host_port.split_once(':').map(|(_, p)| p)
    };
    match port {
        Some(p) if !p.bytes().all(|b| b.is_ascii_digit()) => Some(format!("port `{p}` is not a number")),
        _ => None,
    }
}

/// The URI's scheme, if it has one (`ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":"`). A
/// single letter is taken for a Windows drive, not a scheme.
fn scheme(uri: &str) -> Option<&str> {
    let (scheme, _) = uri.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && scheme.len() > 1
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(scheme)
}

fn is_non_relative(uri: &str) -> bool {
    let drive = uri.len() > 2 && uri.as_bytes()[0].is_ascii_alphabetic() && uri[1..].starts_with([':']);
    scheme(uri).is_some() || drive || uri.starts_with('/') || uri.starts_with('\\') || uri.contains('#')
}

fn shorten(uri: &str) -> String {
    if uri.len() > 60 {
        format!("{}…", &uri[..uri.floor_char_boundary(60)])
    } else {
        uri.to_string()
    }
}

/// Decodes `%XX` escapes (glTF URIs are RFC 3986 encoded).
pub fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Some(v) = std::str::from_utf8(&bytes[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok())
            {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// gltf-json's path (`meshes[0].primitives[0].attributes["POSITION"]`) as a JSON
/// pointer (`/meshes/0/primitives/0/attributes/POSITION`).
pub fn json_pointer(path: &str) -> String {
    let path = path.split(" = ").next().unwrap_or(path);
    let mut out = String::new();
    let mut chars = path.chars().peekable();
    let mut segment_start = true;
    while let Some(c) = chars.next() {
        match c {
            '.' => segment_start = true,
            '[' => {
                out.push('/');
                let quoted = chars.peek() == Some(&'"');
                if quoted {
                    chars.next();
                }
                for d in chars.by_ref() {
                    if d == ']' || (quoted && d == '"') {
                        break;
                    }
                    out.push(d);
                }
                if quoted {
                    chars.next(); // the `]` after the closing quote
                }
                segment_start = false;
            }
            c => {
                if segment_start {
                    out.push('/');
                    segment_start = false;
                }
                out.push(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gltf_json_paths_become_json_pointers() {
        assert_eq!(
            json_pointer("meshes[0].primitives[12].attributes[\"POSITION\"]"),
            "/meshes/0/primitives/12/attributes/POSITION"
        );
        assert_eq!(json_pointer("bufferViews[3].byteStride"), "/bufferViews/3/byteStride");
        assert_eq!(json_pointer("scene"), "/scene");
        assert_eq!(json_pointer("accessors[1].type = \"VEC7\""), "/accessors/1/type");
    }

    #[test]
    fn data_uris_decode_with_or_without_base64_and_padding() {
        assert_eq!(data_uri("application/octet-stream;base64,AAA=").unwrap().1, vec![0, 0]);
        assert_eq!(data_uri("application/octet-stream;base64,AAA").unwrap().1, vec![0, 0]);
        assert_eq!(
            data_uri("application/gltf-buffer,%01%02").unwrap(),
            ("application/gltf-buffer", vec![1, 2])
        );
        assert!(data_uri("application/octet-stream;base64,@@@@").is_err());
        assert!(data_uri("application/octet-stream;base64AAAA").is_err());
    }

    #[test]
    fn uri_syntax() {
        assert!(uri_syntax_problem("http://[::1").is_some());
        assert!(uri_syntax_problem("http://host:80x/a.bin").is_some());
        assert!(uri_syntax_problem("data:").is_some());
        for fine in [
            "a b.bin",
            "a%20b.bin",
            "http://[::1]:8080/x",
            "C:\\x.bin",
            "x.bin#frag",
            "data:,",
        ] {
            assert!(uri_syntax_problem(fine).is_none(), "{fine}");
        }
        assert!(is_non_relative("/dev/zero") && is_non_relative("file:///x") && is_non_relative("C:\\x.bin"));
        assert!(!is_non_relative("models/a%20b.bin"));
    }

    /// docs/gltf.md is the table for people: every code is in it.
    #[test]
    fn the_documented_table_lists_every_code() {
        let doc = include_str!("../../../docs/gltf.md");
        for c in CODES {
            assert!(doc.contains(&format!("`{}`", c.code)), "docs/gltf.md lacks {}", c.code);
        }
    }

    #[test]
    fn every_code_has_one_row() {
        for (i, a) in CODES.iter().enumerate() {
            let same = |b: &Code| b.code == a.code && b.scope.starts_with(a.scope);
            assert!(!CODES[i + 1..].iter().any(same), "{} shadows a later row", a.code);
            assert_eq!(
                a.loads_around.is_some(),
                a.validator && a.severity == Severity::Warning,
                "{}",
                a.code
            );
        }
    }
}

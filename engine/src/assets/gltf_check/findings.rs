//! The findings of a glTF check and the table of the issue codes it emits, with the
//! severity each has here and whether the Khronos glTF-Validator reports it too. Input:
//! what the checks (`mod.rs`, `uris.rs`) find; output: [`Findings`] naming each object
//! by its JSON pointer.

use std::fmt;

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

    pub(super) fn has_at(&self, pointer: &str) -> bool {
        self.0.iter().any(|f| f.pointer == pointer)
    }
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

    /// docs/gltf.md is the table for people: every code is in it.
    #[test]
    fn the_documented_table_lists_every_code() {
        let doc = include_str!("../../../../docs/gltf.md");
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

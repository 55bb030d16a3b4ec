//! The buffers of a glTF file and the URIs that name them: the GLB chunk, data URIs
//! and files next to the glTF (inside its folder), each a finding where it fails. Input:
//! the parsed JSON, the folder URIs resolve against, the GLB binary chunk; output: the
//! buffers' bytes for the importer.

use super::findings::Findings;
use crate::files::read_asset_file;
use gltf::json;
use std::path::Path;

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
pub(super) fn uri_syntax_problem(uri: &str) -> Option<String> {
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

pub(super) fn shorten(uri: &str) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}

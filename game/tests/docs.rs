//! The docs stay true to the code. In the README and every `docs/*.md`:
//! - every `game <command> … --flag` in a code span names a command and flags that command's
//!   `--help` lists;
//! - every repository path in a code span (`engine/src/…`, `shaders/…`, `tests/…`, …)
//!   exists;
//! - every `module::item` or `Type::item` `docs/architecture.md` names is defined in the
//!   engine's or the game's source (a `fn`, `struct`, `enum`, `const`, `trait`, `type`,
//!   `mod` or enum variant of that name).
//!
//! Each check also runs on a sample of what it must catch, so a checker that finds
//! nothing cannot pass.

mod common;
use common::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The README and every doc, by path.
fn docs() -> Vec<(String, String)> {
    let mut out = vec![(
        "README.md".to_string(),
        std::fs::read_to_string(root().join("README.md")).unwrap(),
    )];
    let mut files: Vec<_> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    for f in files {
        out.push((
            format!("docs/{}", f.file_name().unwrap().to_string_lossy()),
            std::fs::read_to_string(&f).unwrap(),
        ));
    }
    out
}

/// The text of every inline code span of `markdown` (between single backticks).
fn code_spans(markdown: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            continue;
        }
        let mut parts = line.split('`');
        parts.next();
        while let Some(span) = parts.next() {
            out.push(span);
            parts.next();
        }
    }
    out
}

/// `(command, flags)` of each `game COMMAND … --flag …` span.
fn game_invocations(span: &str) -> Option<(String, Vec<String>)> {
    let mut words = span.split_whitespace();
    if words.next() != Some("game") {
        return None;
    }
    let command = words.next()?.to_string();
    if !command.chars().all(|c| c.is_ascii_lowercase()) {
        return None;
    }
    let flags = words
        .filter(|w| w.trim_start_matches('[').starts_with("--"))
        .map(|w| {
            w.trim_start_matches('[')
                .split(['=', ']', ',', ')', '.'])
                .next()
                .unwrap_or("")
                .to_string()
        })
        .filter(|f| f.len() > 2)
        .collect();
    Some((command, flags))
}

/// Which of `invocations` name a command or flag the binary's help does not list.
fn unknown_flags(invocations: &[(String, String, Vec<String>)], help: &dyn Fn(&str) -> Option<String>) -> Vec<String> {
    let mut out = Vec::new();
    for (doc, command, flags) in invocations {
        let Some(text) = help(command) else {
            out.push(format!("{doc}: `game {command}` is no command"));
            continue;
        };
        for flag in flags {
            let listed = [" ", "\n", "=", ","]
                .iter()
                .any(|end| text.contains(&format!("{flag}{end}")));
            if flag != "--help" && !listed {
                out.push(format!("{doc}: `game {command}` has no {flag}"));
            }
        }
    }
    out
}

#[test]
fn every_command_and_flag_the_docs_name_exists() {
    let mut invocations = Vec::new();
    for (doc, text) in docs() {
        for span in code_spans(&text) {
            if let Some((command, flags)) = game_invocations(span) {
                invocations.push((doc.clone(), command, flags));
            }
        }
    }
    assert!(invocations.len() > 20, "the docs name commands: {}", invocations.len());
    let mut helps: BTreeMap<String, Option<String>> = BTreeMap::new();
    let help = |command: &str| -> Option<String> {
        let o = game_headless(&[command, "--help"]);
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    for (_, command, _) in &invocations {
        helps.entry(command.clone()).or_insert_with(|| help(command));
    }
    let lookup = |command: &str| helps.get(command).cloned().flatten();
    let unknown = unknown_flags(&invocations, &lookup);
    assert!(
        unknown.is_empty(),
        "the docs name what the binary lacks:\n{}",
        unknown.join("\n")
    );
    // The check catches a flag and a command that do not exist.
    let wrong = vec![
        (
            "sample".to_string(),
            "render".to_string(),
            vec!["--no-such-flag".to_string()],
        ),
        ("sample".to_string(), "nosuch".to_string(), vec![]),
    ];
    assert_eq!(
        unknown_flags(&wrong, &|c| lookup(c)
            .or_else(|| (c == "render").then(|| help(c)).flatten()))
        .len(),
        2
    );
}

/// Whether `span` reads as a path inside the repository: from its root (`engine/…`,
/// `docs/…`), or a source file named from its crate's `src/` (`render/probes/atlas.rs`).
fn repository_path(span: &str) -> Option<&str> {
    const ROOTS: [&str; 9] = [
        "engine/", "game/", "web/", "tests/", "shaders/", "scripts/", "assets/", "docs/", ".ci/",
    ];
    let path = span.trim_end_matches([':', '.', ',']);
    let plain = path.chars().all(|c| c.is_ascii_alphanumeric() || "/._-".contains(c));
    let source = path.contains('/') && (path.ends_with(".rs") || path.ends_with(".wgsl"));
    (plain && (ROOTS.iter().any(|r| path.starts_with(r)) || source) && !path.contains("..")).then_some(path)
}

/// Where a path the docs name may be read from: the root, or a crate's sources (the
/// architecture names engine files from `engine/src/`, game files from `game/src/`).
const BASES: [&str; 5] = ["", "engine/src/", "game/src/", "web/src/", "shaders/"];

fn missing_paths(spans: &[(String, String)], root: &Path) -> Vec<String> {
    spans
        .iter()
        .filter_map(|(doc, span)| repository_path(span).map(|p| (doc, p)))
        // A pattern or a placeholder (`<probe>.ktx2`, `NAME.wgsl`, `bench_world_N.ron`,
        // `*.ron`) is no file.
        .filter(|(_, p)| !p.contains('*') && !p.contains("NAME") && !p.contains('<') && !p.contains("_N."))
        .filter(|(_, p)| !BASES.iter().any(|base| root.join(base).join(p).exists()))
        // What a run makes (`tests/web/.venv`, `tests/oracle/node_modules`) is ignored by
        // git and absent from a fresh clone: the docs may name it.
        .filter(|(_, p)| !git_ignores(root, p))
        .map(|(doc, p)| format!("{doc}: {p}"))
        .collect()
}

/// Whether git ignores `path` in the repository at `root` (a file or folder a run makes;
/// a folder pattern such as `.venv/` matches a path that is not there only with its
/// slash).
fn git_ignores(root: &Path, path: &str) -> bool {
    [path.to_string(), format!("{}/", path.trim_end_matches('/'))]
        .iter()
        .any(|p| {
            std::process::Command::new("git")
                .args(["check-ignore", "-q", "--no-index", p])
                .current_dir(root)
                .status()
                .is_ok_and(|s| s.success())
        })
}

#[test]
fn every_path_the_docs_name_exists() {
    let mut spans = Vec::new();
    for (doc, text) in docs() {
        for span in code_spans(&text) {
            spans.push((doc.clone(), span.to_string()));
        }
    }
    let named = spans.iter().filter(|(_, s)| repository_path(s).is_some()).count();
    assert!(named > 50, "the docs name files: {named}");
    let missing = missing_paths(&spans, &root());
    assert!(
        missing.is_empty(),
        "the docs name files that are not there:\n{}",
        missing.join("\n")
    );
    let wrong = vec![("sample".to_string(), "engine/src/render/no_such_pass.rs".to_string())];
    assert_eq!(
        missing_paths(&wrong, &root()).len(),
        1,
        "the check catches a missing file"
    );
}

/// Every name the engine's and the game's sources define.
fn defined_names() -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    let mut stack = vec![
        root().join("engine/src"),
        root().join("game/src"),
        root().join("web/src"),
    ];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            names.insert(path.file_stem().unwrap().to_string_lossy().into_owned());
            let text = std::fs::read_to_string(&path).unwrap();
            for line in text.lines() {
                let words: Vec<&str> = line
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .filter(|w| !w.is_empty())
                    .collect();
                for pair in words.windows(2) {
                    if ["fn", "struct", "enum", "const", "trait", "type", "mod", "static"].contains(&pair[0]) {
                        names.insert(pair[1].to_string());
                    }
                }
                // Enum variants and fields: `Name,`, `Name {`, `Name(` at a line's start.
                let trimmed = line.trim_start();
                if let Some(first) = words.first() {
                    if trimmed.starts_with(first) && first.chars().next().is_some_and(|c| c.is_ascii_uppercase()) {
                        names.insert(first.to_string());
                    }
                }
            }
        }
    }
    names
}

/// The `a::b` paths (each segment an identifier) in `spans`, as their segments.
fn item_paths(spans: &[&str]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for span in spans {
        for token in span.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')) {
            if !token.contains("::") {
                continue;
            }
            let segments: Vec<String> = token.split("::").map(str::to_string).collect();
            if segments.iter().all(|s| !s.is_empty()) {
                out.push(segments);
            }
        }
    }
    out
}

fn undefined_items(paths: &[Vec<String>], names: &BTreeSet<String>) -> Vec<String> {
    const OUTSIDE: [&str; 9] = [
        "wgpu", "std", "glam", "hecs", "egui", "winit", "serde", "ktx2", "web_time",
    ];
    paths
        .iter()
        .filter(|p| !OUTSIDE.contains(&p[0].as_str()) && p[0] != "crate" && p[0] != "self")
        .filter(|p| {
            p.iter()
                .any(|s| !names.contains(s) && !["engine", "game", "lc_web"].contains(&s.as_str()))
        })
        .map(|p| p.join("::"))
        .collect()
}

#[test]
fn every_item_the_architecture_names_is_defined() {
    let text = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let spans = code_spans(&text);
    let paths = item_paths(&spans);
    assert!(paths.len() > 15, "the architecture names items: {}", paths.len());
    let names = defined_names();
    let undefined = undefined_items(&paths, &names);
    assert!(
        undefined.is_empty(),
        "docs/architecture.md names items the source does not define:\n{}",
        undefined.join("\n")
    );
    let wrong = vec![vec!["cache".to_string(), "no_such_function".to_string()]];
    assert_eq!(
        undefined_items(&wrong, &names).len(),
        1,
        "the check catches an undefined item"
    );
}

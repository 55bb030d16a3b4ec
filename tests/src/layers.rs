//! A crate's layers, read from its sources: which top-level module names which
//! (`crate::x` in code, comments left out), and whether a chain of them comes back to
//! where it started. A cycle means two layers that cannot be understood, tested or
//! changed apart. Input: a crate's `src` folder; output: the graph and any cycle in it
//! (`tests/tests/layers.rs` checks the engine's and the game's).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module → the top-level modules its code names.
/// The crate roots: they declare every module, so they are not a layer.
const ROOTS: [&str; 2] = ["lib", "main"];

pub type Graph = BTreeMap<String, BTreeSet<String>>;

fn source_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            source_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The graph of `src`'s top-level modules (the crate roots `lib.rs` and `main.rs`, which
/// declare the modules and dispatch to them, are left out).
pub fn module_graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    source_files(src, &mut files);
    let module_of = |path: &Path| -> String {
        let rel = path.strip_prefix(src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .into_owned();
        first.trim_end_matches(".rs").to_string()
    };
    let modules: BTreeSet<String> = files
        .iter()
        .map(|f| module_of(f))
        .filter(|m| !ROOTS.contains(&m.as_str()))
        .collect();
    let mut graph = Graph::new();
    for file in &files {
        let from = module_of(file);
        if ROOTS.contains(&from.as_str()) {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        let edges = graph.entry(from.clone()).or_default();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            for (i, _) in code.match_indices("crate::") {
                let rest = &code[i + 7..];
                // `crate::{a::X, b}` names each of a and b.
                let named: Vec<&str> = match rest.strip_prefix('{') {
                    Some(group) => group.split([',', '}']).map(str::trim).collect(),
                    None => vec![rest],
                };
                for path in named {
                    let name: String = path
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if name != from && modules.contains(&name) {
                        edges.insert(name);
                    }
                }
            }
        }
    }
    graph
}

/// A cycle of the graph, if it has one (depth-first search for a back edge).
pub fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(node: &str, graph: &Graph, path: &mut Vec<String>, done: &mut BTreeSet<String>) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|n| n == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|start| visit(start, graph, &mut Vec::new(), &mut done))
}

/// A file's module path inside its crate: `render/probes/key.rs` → `render::probes::key`,
/// `render/probes/mod.rs` → `render::probes`, the crate roots → the empty path.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    let is_root = parts.is_empty() && ROOTS.contains(&stem);
    if stem != "mod" && !is_root {
        parts.push(stem.to_string());
    }
    parts
}

/// The code of a line: without its `//` comment and the text of its string literals (a
/// path inside a message names nothing).
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => in_string = false,
                _ => {}
            }
        } else if c == '"' {
            in_string = true;
            out.push_str("\"\"");
        } else if c == '/' && chars.peek() == Some(&'/') {
            break;
        } else {
            out.push(c);
        }
    }
    out
}

/// Expands the path tree at the start of `text` (`a::b::{c, d::{e, f}}`) into its paths.
fn path_tree(text: &str) -> Vec<Vec<String>> {
    fn parse(s: &[char], i: &mut usize) -> Vec<Vec<String>> {
        let mut prefix = Vec::new();
        loop {
            while *i < s.len() && s[*i] == ' ' {
                *i += 1;
            }
            if *i < s.len() && s[*i] == '{' {
                *i += 1;
                let mut out = Vec::new();
                loop {
                    for tail in parse(s, i) {
                        out.push(prefix.iter().cloned().chain(tail).collect());
                    }
                    while *i < s.len() && s[*i] == ' ' {
                        *i += 1;
                    }
                    match s.get(*i) {
                        Some(',') => *i += 1,
                        Some('}') => {
                            *i += 1;
                            break;
                        }
                        _ => break,
                    }
                    while *i < s.len() && s[*i] == ' ' {
                        *i += 1;
                    }
                    if s.get(*i) == Some(&'}') {
                        *i += 1;
                        break;
                    }
                }
                return out;
            }
            let start = *i;
            while *i < s.len() && (s[*i].is_ascii_alphanumeric() || s[*i] == '_') {
                *i += 1;
            }
            if *i == start {
                return vec![prefix];
            }
            prefix.push(s[start..*i].iter().collect());
            if s.get(*i) == Some(&':') && s.get(*i + 1) == Some(&':') {
                *i += 2;
            } else {
                return vec![prefix];
            }
        }
    }
    let chars: Vec<char> = text.chars().collect();
    parse(&chars, &mut 0)
}

/// File → the other files of the crate its code names. A path is resolved to the file
/// of its longest prefix that is a module: `crate::a::b::Item` names `a/b.rs` (or
/// `a/b/mod.rs`), `super::x` is taken from the enclosing module (an inline `mod tests {`
/// counts as one), and a `use` of a child module (`use probes::atlas::X;` in
/// `render/mod.rs`) from the file's own. Files are named by their path under `src`.
pub fn file_graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    source_files(src, &mut files);
    let rel = |f: &Path| f.strip_prefix(src).unwrap().to_string_lossy().replace('\\', "/");
    let modules: BTreeMap<Vec<String>, String> = files
        .iter()
        .map(|f| (module_path(f.strip_prefix(src).unwrap()), rel(f)))
        .collect();
    let resolve = |path: &[String]| -> Option<&String> { (1..=path.len()).rev().find_map(|n| modules.get(&path[..n])) };
    let mut graph = Graph::new();
    for file in &files {
        let from = rel(file);
        let own = module_path(file.strip_prefix(src).unwrap());
        let text = std::fs::read_to_string(file).unwrap();
        let edges = graph.entry(from.clone()).or_default();
        // The module a line's code is in: the file's, or an inline one inside it.
        let mut inline: Vec<(String, i32)> = Vec::new();
        let mut depth = 0i32;
        for line in text.lines() {
            let code = code_of(line);
            let trimmed = code.trim_start();
            let here: Vec<String> = own
                .iter()
                .cloned()
                .chain(inline.iter().map(|(m, _)| m.clone()))
                .collect();
            let mut named: Vec<Vec<String>> = Vec::new();
            let use_tail = ["use ", "pub use ", "pub(crate) use ", "pub(super) use "]
                .iter()
                .find_map(|p| trimmed.strip_prefix(p));
            if let Some(tail) = use_tail {
                let first: String = tail
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let mut child = here.clone();
                child.push(first.clone());
                if !["crate", "super", "self"].contains(&first.as_str()) && modules.contains_key(&child) {
                    for p in path_tree(tail) {
                        named.push(here.iter().cloned().chain(p).collect());
                    }
                }
            }
            let bytes = code.as_bytes();
            for (i, _) in code.match_indices("crate::") {
                if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b'$') {
                    continue;
                }
                for p in path_tree(&code[i + 7..]) {
                    named.push(p);
                }
            }
            for (i, _) in code.match_indices("super::") {
                if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':') {
                    continue;
                }
                let mut base = here.clone();
                let mut rest = &code[i..];
                while let Some(r) = rest.strip_prefix("super::") {
                    base.pop();
                    rest = r;
                }
                for p in path_tree(rest) {
                    named.push(base.iter().cloned().chain(p).collect());
                }
            }
            for (i, _) in code.match_indices("self::") {
                if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':') {
                    continue;
                }
                for p in path_tree(&code[i + 6..]) {
                    named.push(here.iter().cloned().chain(p).collect());
                }
            }
            for path in named {
                if let Some(to) = resolve(&path) {
                    if *to != from {
                        edges.insert(to.clone());
                    }
                }
            }
            // Inline modules: `mod name {` opens one, its closing brace ends it.
            let opens = code.matches('{').count() as i32;
            let closes = code.matches('}').count() as i32;
            let words: Vec<&str> = trimmed.split_whitespace().collect();
            let at = if words.first() == Some(&"mod") { 1 } else { 2 };
            if words.len() > at && (words[0] == "mod" || words.get(1) == Some(&"mod")) && code.trim_end().ends_with('{')
            {
                inline.push((words[at].trim_end_matches('{').to_string(), depth));
            }
            depth += opens - closes;
            while inline.last().is_some_and(|(_, d)| depth <= *d) {
                inline.pop();
            }
        }
    }
    graph
}

/// Every group of nodes that reach one another (the strongly connected components of
/// more than one node, Tarjan's algorithm): all the rings of a graph at once, so a
/// failing check names each of them.
pub fn rings(graph: &Graph) -> Vec<Vec<String>> {
    struct State<'g> {
        graph: &'g Graph,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        out: Vec<Vec<String>>,
    }
    fn connect<'g>(node: &'g str, s: &mut State<'g>) {
        let i = s.index.len();
        s.index.insert(node, i);
        s.low.insert(node, i);
        s.stack.push(node);
        for next in s.graph.get(node).into_iter().flatten() {
            let next = next.as_str();
            if !s.index.contains_key(next) {
                connect(next, s);
                let low = s.low[node].min(s.low[next]);
                s.low.insert(node, low);
            } else if s.stack.contains(&next) {
                let low = s.low[node].min(s.index[next]);
                s.low.insert(node, low);
            }
        }
        if s.low[node] == s.index[node] {
            let at = s.stack.iter().position(|n| *n == node).unwrap();
            let group: Vec<String> = s.stack.drain(at..).map(str::to_string).collect();
            if group.len() > 1 {
                s.out.push(group);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for node in graph.keys() {
        if !s.index.contains_key(node.as_str()) {
            connect(node, &mut s);
        }
    }
    for group in &mut s.out {
        group.sort();
    }
    s.out.sort();
    s.out
}

//! The engine's and the game's layers form no cycle, nor do their files, and the bottom
//! layers name nothing above them (`scene_tests::layers` reads the sources). The checker
//! itself is shown to find a cycle where there is one.

use scene_tests::layers::{file_graph, find_cycle, module_graph, rings, Graph};
use scene_tests::repo_root;

#[test]
fn the_engines_modules_form_no_cycle() {
    let graph = module_graph(&repo_root().join("engine/src"));
    assert!(graph.len() > 15, "read too few modules: {graph:?}");
    // The layers the code should keep: the bottom ones name no module above them.
    for (module, below) in [
        ("bounds", vec![]),
        ("limits", vec![]),
        ("hierarchy", vec!["components"]),
    ] {
        let named: Vec<&String> = graph[module].iter().collect();
        assert!(
            named.iter().all(|n| below.contains(&n.as_str())),
            "{module} names {named:?}"
        );
    }
    if let Some(cycle) = find_cycle(&graph) {
        panic!("the engine's modules form a cycle: {}", cycle.join(" -> "));
    }
}

#[test]
fn the_games_modules_form_no_cycle() {
    let graph = module_graph(&repo_root().join("game/src"));
    // The library's parts and the binary's.
    for module in ["play", "hud", "egui_paint", "app", "commands", "check", "editor"] {
        assert!(graph.contains_key(module), "{module} not read: {graph:?}");
    }
    // The binary's layers, bottom up: each names only those below it.
    let layers = ["app", "commands", "check", "editor"];
    for (i, module) in layers.iter().enumerate() {
        let above: Vec<&String> = graph[*module]
            .iter()
            .filter(|n| layers[i..].contains(&n.as_str()))
            .collect();
        assert!(above.is_empty(), "{module} names {above:?}, a layer at or above it");
    }
    if let Some(cycle) = find_cycle(&graph) {
        panic!("the game's modules form a cycle: {}", cycle.join(" -> "));
    }
}

/// The check finds a cycle where there is one, and none where there is none.
#[test]
fn a_cycle_is_found_and_named() {
    let graph = |edges: &[(&str, &str)]| {
        let mut g = Graph::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    let acyclic = graph(&[("scene", "systems"), ("systems", "hierarchy"), ("scene", "hierarchy")]);
    assert_eq!(find_cycle(&acyclic), None);
    let cyclic = graph(&[("scene", "systems"), ("systems", "hierarchy"), ("hierarchy", "scene")]);
    assert_eq!(
        find_cycle(&cyclic).map(|c| c.join(" -> ")),
        Some("hierarchy -> scene -> systems -> hierarchy".to_string())
    );
}

/// No files of a crate name each other, directly or around a ring, within a folder or
/// across. What two files share goes into a file below both (as `render/probes/inputs.rs`
/// and `seen.rs` broke the bake pass's ring with the bake key, `settings/values.rs` the
/// settings', `commands/headless/bench_rounds.rs` the benchmarks', `editor/screen.rs` the
/// editor's).
#[test]
fn no_files_form_a_ring() {
    for krate in ["engine/src", "game/src", "web/src", "tests/src"] {
        let graph = file_graph(&repo_root().join(krate));
        assert!(graph.len() >= 3, "{krate}: read too few files: {graph:?}");
        let found = rings(&graph);
        let show = found.iter().map(|r| r.join(" <-> ")).collect::<Vec<_>>().join("\n");
        assert!(found.is_empty(), "{krate}: files that name each other:\n{show}");
    }
}

/// The file graph resolves `crate::`, `super::` (from an inline test module too), groups
/// and a `use` of a child module to the files they name, and finds the ring they make.
#[test]
fn the_file_graph_sees_each_kind_of_path() {
    let src = std::env::temp_dir().join(format!("layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&src);
    std::fs::create_dir_all(src.join("a")).unwrap();
    let write = |name: &str, text: &str| std::fs::write(src.join(name), text).unwrap();
    write("lib.rs", "pub mod a;\npub mod b;\n");
    write("a/mod.rs", "pub mod x;\npub mod y;\nuse x::X;\n");
    write("a/x.rs", "use super::{y::{Y, Z}, self_named};\npub struct X;\n");
    write("a/y.rs", "// crate::b::B in a comment names nothing\nlet s = \"crate::b\";\npub struct Y;\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n");
    write("b.rs", "pub struct B;\n");
    let graph = file_graph(&src);
    let named = |f: &str| graph[f].iter().cloned().collect::<Vec<_>>();
    assert_eq!(named("a/mod.rs"), ["a/x.rs"]);
    assert_eq!(named("a/x.rs"), ["a/mod.rs", "a/y.rs"]);
    assert!(named("a/y.rs").is_empty(), "{graph:?}");
    assert_eq!(
        find_cycle(&graph).map(|c| c.join(" -> ")),
        Some("a/mod.rs -> a/x.rs -> a/mod.rs".to_string())
    );
    assert_eq!(rings(&graph), [["a/mod.rs", "a/x.rs"]]);
    // Without the group's `self_named` (an item of a/mod.rs), no ring.
    write("a/x.rs", "use super::y::{Y, Z};\nuse crate::b::B;\n");
    let graph = file_graph(&src);
    assert_eq!(graph["a/x.rs"].iter().cloned().collect::<Vec<_>>(), ["a/y.rs", "b.rs"]);
    assert_eq!(find_cycle(&graph), None);
    assert!(rings(&graph).is_empty());
    std::fs::remove_dir_all(&src).unwrap();
}

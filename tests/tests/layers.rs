//! The engine's and the game's layers form no cycle, and the bottom layers name nothing
//! above them (`scene_tests::layers` reads the sources). The checker itself is shown to
//! find a cycle where there is one.

use scene_tests::layers::{find_cycle, module_graph, Graph};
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

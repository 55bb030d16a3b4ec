//! Scenes the property tests share: a small deterministic generator, Frost Hall with
//! small probes, and generated rooms (walls with a window, boxes inside and out, a
//! switchable shutter, a sun and a lamp, one or two probes), each seed its own layout.

use engine::glam::Vec3;
use engine::scene::{parse_scene, Scene, SceneFile};

/// A small deterministic generator (xorshift64*): the edits are the same every run.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
    /// A factor away from 1 (0.5–0.8 or 1.25–2): an edit large enough to show.
    pub fn factor(&mut self) -> f32 {
        if self.below(2) == 0 {
            self.range(0.5, 0.8)
        } else {
            self.range(1.25, 2.0)
        }
    }
    pub fn offset(&mut self, size: f32) -> Vec3 {
        Vec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0)).normalize_or_zero() * size
    }
}

/// Frost Hall's file.
pub const FROST_HALL: &str = "assets/scenes/default.ron";

/// Frost Hall's file with small probes (the bake's cost, not its logic, scales with
/// them), for tests that edit it before building.
pub fn frost_hall_file() -> SceneFile {
    small_probes(crate::scene_file(FROST_HALL))
}

/// `file` with every probe at 32² faces and its default mips.
fn small_probes(mut file: SceneFile) -> SceneFile {
    for e in &mut file.entities {
        if let Some(p) = e.probe.as_mut() {
            p.resolution = 32;
            p.mips = None;
        }
    }
    file
}

/// Frost Hall with small probes.
pub fn frost_hall() -> Scene {
    crate::build_scene(FROST_HALL, &frost_hall_file())
}

/// A generated room: walls with openings, boxes inside and out, a switchable shutter,
/// a sun and a point light, one or two probes. `seed` picks the layout.
pub fn generated_file(seed: u64) -> SceneFile {
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut entities = Vec::new();
    let wall = |name: &str, t: (f32, f32, f32), rot: (f32, f32, f32), s: (f32, f32, f32), c: f32| {
        format!(
            "(name: \"{name}\", transform: (translation: ({}, {}, {}), rotation_deg: ({}, {}, {}), scale: ({}, {}, {})), mesh: Some(Primitive(Plane)), material: Some((base_color: Some(({c}, {c}, {c}, 1.0)), roughness: Some(0.9))))",
            t.0, t.1, t.2, rot.0, rot.1, rot.2, s.0, s.1, s.2
        )
    };
    entities.push(wall("floor", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (8.0, 1.0, 8.0), 0.6));
    entities.push(wall(
        "ceiling",
        (0.0, 3.0, 0.0),
        (180.0, 0.0, 0.0),
        (8.0, 1.0, 8.0),
        0.8,
    ));
    entities.push(wall(
        "wall_neg_z",
        (0.0, 1.5, -4.0),
        (90.0, 0.0, 0.0),
        (8.0, 1.0, 3.0),
        0.7,
    ));
    entities.push(wall(
        "wall_pos_z",
        (0.0, 1.5, 4.0),
        (-90.0, 0.0, 0.0),
        (8.0, 1.0, 3.0),
        0.7,
    ));
    entities.push(wall(
        "wall_neg_x",
        (-4.0, 1.5, 0.0),
        (0.0, 0.0, -90.0),
        (3.0, 1.0, 8.0),
        0.7,
    ));
    // The +X wall with a window whose position the seed picks.
    let z0 = rng.range(-2.5, 1.0);
    let z1 = z0 + rng.range(1.0, 2.0);
    entities.push(wall(
        "wall_pos_x_below",
        (4.0, 0.5, 0.0),
        (0.0, 0.0, 90.0),
        (1.0, 1.0, 8.0),
        0.7,
    ));
    entities.push(wall(
        "wall_pos_x_above",
        (4.0, 2.6, 0.0),
        (0.0, 0.0, 90.0),
        (0.8, 1.0, 8.0),
        0.7,
    ));
    entities.push(wall(
        "wall_pos_x_a",
        (4.0, 1.6, (z0 - 4.0) * 0.5),
        (0.0, 0.0, 90.0),
        (1.2, 1.0, z0 + 4.0),
        0.7,
    ));
    entities.push(wall(
        "wall_pos_x_b",
        (4.0, 1.6, (z1 + 4.0) * 0.5),
        (0.0, 0.0, 90.0),
        (1.2, 1.0, 4.0 - z1),
        0.7,
    ));
    // Boxes inside (static and dynamic) and one outside, beyond the window.
    for i in 0..3 + rng.below(3) {
        let (x, z) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let s = rng.range(0.3, 0.8);
        let mobility = if i % 3 == 2 { "Dynamic" } else { "Static" };
        let role = if i % 2 == 0 { "Interior" } else { "Boundary" };
        entities.push(format!(
            "(name: \"box_{i}\", mobility: {mobility}, shadow_role: Some({role}), transform: (translation: ({x}, {}, {z}), scale: ({s}, {s}, {s})), mesh: Some(Primitive(Cube)), material: Some((base_color: Some(({}, {}, {}, 1.0)), metallic: Some({}), roughness: Some({}))))",
            s * 0.5,
            rng.range(0.2, 0.9),
            rng.range(0.2, 0.9),
            rng.range(0.2, 0.9),
            rng.range(0.0, 1.0),
            rng.range(0.1, 0.9)
        ));
    }
    entities.push(format!(
        "(name: \"outside\", transform: (translation: ({}, 1.5, {}), scale: (1.0, 3.0, 1.0)), mesh: Some(Primitive(Cube)), material: Some((base_color: Some((0.9, 0.5, 0.2, 1.0)))))",
        rng.range(7.0, 10.0),
        (z0 + z1) * 0.5 + rng.range(-1.0, 1.0)
    ));
    entities.push(format!(
        "(name: \"shutter\", transform: (translation: (4.05, 1.6, {})), mesh: Some(Primitive(Cube)), material: Some((base_color: Some((0.5, 0.4, 0.3, 1.0)))), switch: Some((states: [(name: \"open\", transform: Some((translation: (4.05, 1.6, {}), scale: (0.05, 1.2, {})))), (name: \"closed\", transform: Some((translation: (4.05, 1.6, {}), scale: (0.05, 1.2, {}))))], initial: \"open\")))",
        (z0 + z1) * 0.5,
        z1 + 0.6,
        z1 - z0,
        (z0 + z1) * 0.5,
        z1 - z0
    ));
    entities.push(format!(
        "(name: \"sun\", transform: (translation: (6.0, 4.0, {}), look_at: Some((0.0, 0.0, 0.0))), light: Some((kind: Directional, color: (1.0, 0.95, 0.9), intensity: 3.0, softness: {})))",
        rng.range(-2.0, 2.0),
        rng.range(0.0, 1.0)
    ));
    entities.push(format!(
        "(name: \"lamp\", transform: (translation: ({}, 2.5, {})), light: Some((kind: Point(range: 5.0), color: (1.0, 0.8, 0.6), intensity: 4.0)))",
        rng.range(-3.0, 0.0),
        rng.range(-3.0, 3.0)
    ));
    let probes = 1 + rng.below(2);
    for i in 0..probes {
        let x = if probes == 1 { 0.0 } else { -2.0 + 4.0 * i as f32 };
        let w = 8.0 / probes as f32;
        entities.push(format!(
            "(name: \"probe_{i}\", transform: (translation: ({x}, 1.5, 0.0), scale: ({w}, 3.0, 8.0)), probe: Some((resolution: 32, bake_point: Some(({x}, 1.4, 0.3)))))"
        ));
    }
    entities.push(
        "(name: \"camera\", transform: (translation: (0.0, 1.6, 3.0), look_at: Some((0.0, 1.0, 0.0))), camera: Some((fov_y_deg: 60.0, near: 0.05, far: 50.0)))".to_string(),
    );
    let text = format!(
        "(settings: (ambient: (sky: (0.3, 0.35, 0.4), ground: (0.1, 0.1, 0.1), intensity: 0.5)), entities: [{}])",
        entities.join(",\n")
    );
    parse_scene(std::path::Path::new("generated.ron"), &text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

pub fn generated(seed: u64) -> Scene {
    Scene::from_file(&crate::fixture("tests/scenes/generated.ron"), &generated_file(seed))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The culling benchmark's row of eight rooms joined by doorways
/// (`assets/scenes/bench_world_8.ron`), each with its probe, at small probes: where
/// bake faces skip rooms (a face that does not look down the row sees its own room and
/// the next at most).
pub const ROW_OF_ROOMS: &str = "assets/scenes/bench_world_8.ron";

pub fn row_of_rooms() -> Scene {
    crate::build_scene(ROW_OF_ROOMS, &small_probes(crate::scene_file(ROW_OF_ROOMS)))
}

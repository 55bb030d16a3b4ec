//! Rooms and the openings between them, for culling what the camera cannot see through
//! any opening. An indoor level already knows its rooms: each probe's proxy box is one,
//! fitted to the room's walls for local correction (influence boxes overlap for
//! blending, so they do not find walls). [`RoomGraph::build`] finds the openings of
//! every room's six faces by casting short segments through each face, on a grid of
//! [`OPENING_GRID`] spacing, against the static, opaque, visible geometry. A segment
//! crosses only the gap between the room and the room past the face (where walls and
//! doors stand, not props); one that gets through is an opening cell, leading into that
//! room, or outdoors. What one view sees of them (the walk through the openings, portal
//! culling) is `room_view.rs`.
//!
//! Inputs: the world (probes, static mesh entities with their bounds and materials), the
//! assets (triangles). Output: the rooms and their openings, kept built while what they
//! are built from stays (`KeptRoomGraph`). What it may miss: an opening narrower than
//! the grid (a crack under a shut door is treated as shut), and what is seen through a
//! transmissive surface is kept (glass does not close an opening).

use crate::bounds::Aabb;
use crate::components::{
    closes_openings, DrawBounds, GlobalTransform, Hidden, Material, MeshHandle, Mobility, ReflectionProbe,
};
use glam::{Mat4, Vec3};
use hecs::World;
use std::hash::{Hash, Hasher};

/// Spacing of the segments cast through a room's faces, in metres.
pub const OPENING_GRID: f32 = 0.1;
/// The widest gap between two rooms' boxes across which they are neighbours (the
/// thickest wall between them); openings past a face with no room this near lead
/// outdoors, which keeps them, conservatively.
pub const WALL_REACH: f32 = 0.5;
/// How far each segment reaches into the rooms on either side of the gap it crosses.
const INSIDE: f32 = 0.02;

/// Where an opening leads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Room(usize),
    Outdoors,
}

/// An opening between a room and a neighbour (or outdoors): the box around its open
/// cells on the room's face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Opening {
    pub room: usize,
    pub to: Side,
    pub bounds: Aabb,
}

/// A level's rooms and their openings.
#[derive(Clone, Debug, Default)]
pub struct RoomGraph {
    /// Each room's box (its probe's proxy box's bounds), in probe order.
    pub rooms: Vec<Aabb>,
    pub openings: Vec<Opening>,
}

/// A static triangle that can close an opening, with its bounds.
struct Blocker {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    bounds: Aabb,
}

/// Whether the segment from `p` to `q` crosses triangle `t` (Möller-Trumbore, both
/// faces).
fn segment_hits(p: Vec3, q: Vec3, t: &Blocker) -> bool {
    let dir = q - p;
    let (e1, e2) = (t.b - t.a, t.c - t.a);
    let h = dir.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-12 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - t.a;
    let u = s.dot(h) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(e1);
    let v = dir.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let along = e2.dot(qv) * inv;
    (0.0..=1.0).contains(&along)
}

/// A static entity that can close an opening: its mesh, world matrix and bounds.
type Blocking = (MeshHandle, Mat4, Aabb);

/// The rooms of `world`: its probes' proxy boxes' bounds, in probe order.
fn room_boxes(world: &World) -> Vec<Aabb> {
    crate::components::scene_probes(world)
        .iter()
        .map(|(_, p)| p.proxy.bounds())
        .collect()
}

/// Every face of `rooms` rooms, in the graph's order: (index, room, axis, outward).
fn room_faces(rooms: usize) -> impl Iterator<Item = (usize, usize, usize, f32)> {
    (0..rooms * 6).map(|i| (i, i / 6, (i % 6) / 2, if i % 2 == 0 { -1.0 } else { 1.0 }))
}

/// The boxes of the blockers in `old` but not `new` and in `new` but not `old` (as
/// multisets: a moved blocker is in both lists, once at each place).
fn changed_blockers(old: &[Blocking], new: &[Blocking]) -> Vec<Aabb> {
    let bits = |(mesh, matrix, bounds): &Blocking| {
        (
            mesh.0,
            matrix.to_cols_array().map(f32::to_bits),
            [bounds.min.to_array(), bounds.max.to_array()].map(|v| v.map(f32::to_bits)),
        )
    };
    let mut count: std::collections::HashMap<_, (i64, Aabb)> = std::collections::HashMap::new();
    for b in old {
        count.entry(bits(b)).or_insert((0, b.2)).0 += 1;
    }
    for b in new {
        count.entry(bits(b)).or_insert((0, b.2)).0 -= 1;
    }
    count
        .into_values()
        .filter(|(n, _)| *n != 0)
        .map(|(_, bounds)| bounds)
        .collect()
}

/// The static entities that can close an opening, with their world matrix and bounds.
fn blockers(world: &World) -> Vec<Blocking> {
    world
        .query::<(&MeshHandle, &Material, &GlobalTransform, &DrawBounds, Option<&Mobility>)>()
        .without::<&Hidden>()
        .iter()
        .filter(|(_, m, _, _, mobility)| closes_openings(m, *mobility))
        .map(|(h, _, g, b, _)| (*h, g.0, b.world))
        .collect()
}

/// A key of what the graph is built from: the rooms, and the static blockers' entities,
/// meshes and placements (a switched door moves or hides one). The renderer rebuilds
/// the graph when it changes.
/// It runs every frame, so it allocates nothing: each part is hashed on its own and the
/// hashes are summed, which makes the key independent of the query's order.
pub fn graph_key(world: &World) -> u64 {
    fn hash_of(part: impl Hash) -> u64 {
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        part.hash(&mut hasher);
        hasher.finish()
    }
    let bits = |b: &Aabb| [b.min.to_array(), b.max.to_array()].map(|v| v.map(f32::to_bits));
    let rooms = world
        .query::<&ReflectionProbe>()
        .iter()
        .map(|p| hash_of(bits(&p.proxy.bounds())))
        .fold(0u64, u64::wrapping_add);
    world
        .query::<(hecs::Entity, &MeshHandle, &Material, &DrawBounds, Option<&Mobility>)>()
        .without::<&Hidden>()
        .iter()
        .filter(|(_, _, m, _, mobility)| closes_openings(m, *mobility))
        .map(|(e, h, _, b, _)| hash_of((e.to_bits().get(), h.0, bits(&b.world))))
        .fold(hash_of(rooms), u64::wrapping_add)
}

/// A level's room graph kept built: rebuilt only when what it is built from changed
/// ([`graph_key`]: a switched door, a moved probe), as finding openings casts thousands
/// of segments; and then only the room faces a change can reach: a blocker moved,
/// shown or hidden changes no face whose slab (what the face's segments cross) neither
/// its old nor its new box meets; a room's box changed rebuilds all. The result equals
/// [`RoomGraph::build`]'s (`tests/tests/culling.rs` compares them over random edits).
/// The renderer keeps one for its frames and bakes, the editor one for its judgements.
#[derive(Clone, Debug, Default)]
pub struct KeptRoomGraph {
    built: Option<KeptBuild>,
    /// Room faces found again by the last rebuild, and faces in all.
    pub last_rebuild: (usize, usize),
}

/// A graph and what it was built from.
#[derive(Clone, Debug)]
struct KeptBuild {
    key: u64,
    graph: RoomGraph,
    blockers: Vec<Blocking>,
    /// Each room face's openings: six a room (axis by axis, the min side first).
    faces: Vec<Vec<Opening>>,
}

impl KeptRoomGraph {
    /// The rooms of `world` and their openings.
    pub fn get(&mut self, world: &World, assets: &crate::assets::Assets) -> &RoomGraph {
        let key = graph_key(world);
        if self.built.as_ref().is_none_or(|b| b.key != key) {
            let start = web_time::Instant::now();
            let rooms = room_boxes(world);
            let blockers = blockers(world);
            let old = self.built.take().filter(|b| b.graph.rooms == rooms);
            // The boxes of blockers gone or come (moved ones are both).
            let changed: Option<Vec<Aabb>> = old.as_ref().map(|old| changed_blockers(&old.blockers, &blockers));
            let mut rebuilt = 0;
            let faces: Vec<Vec<Opening>> = room_faces(rooms.len())
                .map(|(i, r, axis, outward)| {
                    let slab = face_slab(&rooms[r], axis, outward);
                    match (&old, &changed) {
                        (Some(old), Some(changed)) if !changed.iter().any(|b| b.intersects(&slab)) => {
                            old.faces[i].clone()
                        }
                        _ => {
                            rebuilt += 1;
                            face_openings(&rooms, r, axis, outward, &blockers, assets)
                        }
                    }
                })
                .collect();
            self.last_rebuild = (rebuilt, faces.len());
            let graph = RoomGraph {
                openings: faces.iter().flatten().copied().collect(),
                rooms,
            };
            log::info!(
                "rooms: {} rooms, {} openings, {rebuilt} of {} faces found in {:.1} ms",
                graph.rooms.len(),
                graph.openings.len(),
                faces.len(),
                start.elapsed().as_secs_f64() * 1e3
            );
            self.built = Some(KeptBuild {
                key,
                graph,
                blockers,
                faces,
            });
        }
        &self.built.as_ref().expect("built above").graph
    }

    /// The rooms bake faces cull to under the scene's culling settings: the level's, or
    /// none without room culling (what a `BakeJudge` of the world's bakes takes; a fresh
    /// `KeptRoomGraph` where none is kept).
    pub fn for_bakes(&mut self, scene: crate::scene::SceneRef<'_>) -> &RoomGraph {
        static NO_ROOMS: RoomGraph = RoomGraph::NONE;
        if scene.settings.culling.culls_rooms() {
            self.get(scene.world, scene.assets)
        } else {
            &NO_ROOMS
        }
    }
}

impl RoomGraph {
    /// No rooms: no view skips anything for rooms.
    pub const NONE: RoomGraph = RoomGraph {
        rooms: Vec::new(),
        openings: Vec::new(),
    };

    /// The rooms of `world` (its probes, in name order) and their openings.
    pub fn build(world: &World, assets: &crate::assets::Assets) -> RoomGraph {
        let rooms = room_boxes(world);
        let blockers = blockers(world);
        let openings = room_faces(rooms.len())
            .flat_map(|(_, r, axis, outward)| face_openings(&rooms, r, axis, outward, &blockers, assets))
            .collect();
        RoomGraph { rooms, openings }
    }
}

/// The openings of room `r`'s face across `axis` on its `outward` side (−1: the min
/// face, +1: the max face), one per room (or outdoors) its open cells lead to.
fn face_openings(
    rooms: &[Aabb],
    r: usize,
    axis: usize,
    outward: f32,
    blockers: &[Blocking],
    assets: &crate::assets::Assets,
) -> Vec<Opening> {
    let room = &rooms[r];
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let face = if outward > 0.0 { room.max[axis] } else { room.min[axis] };
    // Only triangles in the slab the segments cross can close a cell.
    let slab = face_slab(room, axis, outward);
    let mut triangles = Vec::new();
    for (mesh, matrix, bounds) in blockers {
        if !bounds.intersects(&slab) {
            continue;
        }
        for [a, b, c] in assets.mesh(*mesh).world_triangles(matrix) {
            let mut tb = Aabb::EMPTY;
            for x in [a, b, c] {
                tb.grow(x);
            }
            if tb.intersects(&slab) {
                triangles.push(Blocker { a, b, c, bounds: tb });
            }
        }
    }
    let (su, sv) = (room.max[u] - room.min[u], room.max[v] - room.min[v]);
    let (nu, nv) = (
        (su / OPENING_GRID).ceil().max(1.0) as usize,
        (sv / OPENING_GRID).ceil().max(1.0) as usize,
    );
    let (du, dv) = (su / nu as f32, sv / nv as f32);
    // The rooms past this face within reach (each segment looks among these only).
    let mut reach = slab;
    reach.min[axis] -= INSIDE;
    reach.max[axis] += INSIDE;
    let near: Vec<(usize, Aabb)> = rooms
        .iter()
        .enumerate()
        .filter(|(o, other)| *o != r && other.intersects(&reach))
        .map(|(o, other)| (o, *other))
        .collect();
    let mut found: Vec<Opening> = Vec::new();
    for i in 0..nu {
        let pu = room.min[u] + (i as f32 + 0.5) * du;
        // The triangles across this row of cells: each segment tests only these.
        let row: Vec<&Blocker> = triangles
            .iter()
            .filter(|t| t.bounds.min[u] <= pu && pu <= t.bounds.max[u])
            .collect();
        for j in 0..nv {
            let mut p = Vec3::ZERO;
            p[u] = pu;
            p[v] = room.min[v] + (j as f32 + 0.5) * dv;
            // The segment crosses only the gap between this room and the nearest room
            // past the face (or, with none within reach, the face itself): where walls
            // and doors stand. Props inside either room never close an opening.
            let (to, gap) = neighbour(&near, p, axis, face, outward);
            let (mut inside, mut beyond) = (p, p);
            inside[axis] = face - outward * INSIDE;
            beyond[axis] = face + outward * (gap + INSIDE);
            let pv = p[v];
            let closed = row
                .iter()
                .filter(|t| t.bounds.min[v] <= pv && pv <= t.bounds.max[v])
                .any(|t| segment_hits(inside, beyond, t));
            if closed {
                continue;
            }
            // The cell, on the face, as a box spanning the segment.
            let mut cell = Aabb::EMPTY;
            for (a, b) in [(-0.5, -0.5), (0.5, 0.5)] {
                let mut c = p;
                c[u] += a * du;
                c[v] += b * dv;
                c[axis] = face;
                cell.grow(c);
            }
            cell.grow({
                let mut c = cell.center();
                c[axis] = beyond[axis];
                c
            });
            match found.iter_mut().find(|o| o.to == to) {
                Some(o) => o.bounds = o.bounds.union(&cell),
                None => found.push(Opening {
                    room: r,
                    to,
                    bounds: cell,
                }),
            }
        }
    }
    // Each cell was judged at its centre: grow the openings by a cell, so an opening's
    // edge between two cell centres is still inside.
    for o in &mut found {
        o.bounds.min[u] -= du;
        o.bounds.max[u] += du;
        o.bounds.min[v] -= dv;
        o.bounds.max[v] += dv;
    }
    found
}

/// The slab the segments of `room`'s face across `axis` on its `outward` side cross:
/// the face, out to [`WALL_REACH`] past it and [`INSIDE`] into both rooms. Only what
/// meets it can close one of the face's cells.
fn face_slab(room: &Aabb, axis: usize, outward: f32) -> Aabb {
    let face = if outward > 0.0 { room.max[axis] } else { room.min[axis] };
    let mut slab = *room;
    slab.min[axis] = face.min(face + outward * WALL_REACH) - INSIDE;
    slab.max[axis] = face.max(face + outward * WALL_REACH) + INSIDE;
    slab
}

/// The room of `near` (the other rooms near the face) past point `p` on a room's face
/// (at `face` across `axis`, `outward`), the first one a step out of the face enters
/// within [`WALL_REACH`], and the gap to it; or outdoors, with no gap.
fn neighbour(near: &[(usize, Aabb)], p: Vec3, axis: usize, face: f32, outward: f32) -> (Side, f32) {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut best: Option<(usize, f32)> = None;
    for &(o, other) in near {
        let across = (other.min[u]..=other.max[u]).contains(&p[u]) && (other.min[v]..=other.max[v]).contains(&p[v]);
        if !across {
            continue;
        }
        // Where a step out of the face enters the other room, and leaves it.
        let (enter, leave) = if outward > 0.0 {
            (other.min[axis] - face, other.max[axis] - face)
        } else {
            (face - other.max[axis], face - other.min[axis])
        };
        if leave <= INSIDE || enter > WALL_REACH {
            continue;
        }
        let gap = enter.max(0.0);
        if best.is_none_or(|(_, g)| gap < g) {
            best = Some((o, gap));
        }
    }
    best.map_or((Side::Outdoors, 0.0), |(o, gap)| (Side::Room(o), gap))
}

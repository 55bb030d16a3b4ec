//! What one view sees of the level's rooms (`rooms.rs`: the rooms and their openings):
//! a walk of the room graph from the room(s) the eye stands in, through the openings
//! the view sees, narrowing the view to each opening's screen rectangle as it goes
//! (portal culling). Inputs: the graph, the eye and its view-projection (the camera's,
//! a mirror's, a bake face's). Output: a [`RoomFilter`] of the rooms it may see, over
//! [`RoomSet`]s; conservative: a room is skipped only when no chain of openings in view
//! reaches it, and a draw that touches no room (outdoors) is never skipped.

use super::rooms::{RoomGraph, Side};
use crate::bounds::Aabb;
use glam::{Mat4, Vec3, Vec4};

impl RoomGraph {
    /// The rooms the camera at `eye` with view-projection `view_proj` may see (by index),
    /// or None when it stands in no room (then no room is skipped).
    pub fn visible(&self, eye: Vec3, view_proj: &Mat4) -> Option<Vec<bool>> {
        let start: Vec<usize> = (0..self.rooms.len()).filter(|&r| self.rooms[r].contains(eye)).collect();
        if start.is_empty() {
            return None;
        }
        // Per node (rooms, then outdoors), the screen rectangle it is seen through.
        let outdoors = self.rooms.len();
        let mut seen: Vec<Option<Rect>> = vec![None; outdoors + 1];
        let mut queue: Vec<usize> = Vec::new();
        for r in start {
            seen[r] = Some(Rect::FULL);
            queue.push(r);
        }
        let node = |s: Side| match s {
            Side::Room(r) => r,
            Side::Outdoors => outdoors,
        };
        // Per node, its openings and the node each leads to; per opening, its screen
        // rectangle once found (a walk visits a node again as its rectangle grows).
        let mut adjacent: Vec<Vec<(usize, usize)>> = vec![Vec::new(); outdoors + 1];
        for (i, o) in self.openings.iter().enumerate() {
            let (a, b) = (o.room, node(o.to));
            adjacent[a].push((i, b));
            if b != a {
                adjacent[b].push((i, a));
            }
        }
        let mut rects: Vec<Option<Option<Rect>>> = vec![None; self.openings.len()];
        // Rectangles only grow, so this ends; the cap guards against slow creep.
        let mut steps = 0;
        while let Some(n) = queue.pop() {
            steps += 1;
            if steps > 64 * (outdoors + 1) * (self.openings.len() + 1) {
                return None;
            }
            let through = seen[n].expect("queued nodes are seen");
            for &(i, next) in &adjacent[n] {
                let opening = *rects[i].get_or_insert_with(|| Rect::of_box(&self.openings[i].bounds, view_proj));
                let Some(rect) = opening.and_then(|r| r.intersect(&through)) else {
                    continue;
                };
                let grown = match seen[next] {
                    Some(old) if old.contains(&rect) => continue,
                    Some(old) => old.union(&rect),
                    None => rect,
                };
                seen[next] = Some(grown);
                queue.push(next);
            }
        }
        Some(seen[..outdoors].iter().map(Option::is_some).collect())
    }
}

/// The rooms one view may see, from a walk through the rooms' openings.
/// The default keeps everything.
#[derive(Clone, Debug, Default)]
pub struct RoomFilter {
    /// The rooms' boxes, in the graph's order (what [`RoomSet`]s index).
    rooms: Vec<Aabb>,
    seen: RoomSet,
    unseen: RoomSet,
}

impl RoomFilter {
    /// The rooms of `graph` a view from `eye` through `view_proj` may see; everything
    /// when the eye stands in no room.
    pub fn new(graph: &RoomGraph, eye: Vec3, view_proj: &Mat4) -> Self {
        let Some(visible) = graph.visible(eye, view_proj) else {
            return RoomFilter::default();
        };
        let mut filter = RoomFilter {
            rooms: graph.rooms.clone(),
            ..RoomFilter::default()
        };
        for (room, visible) in visible.into_iter().enumerate() {
            if visible { &mut filter.seen } else { &mut filter.unseen }.insert(room);
        }
        filter
    }

    /// Whether a draw bounded by `b` may be seen: it touches a room the view may see, or
    /// none it cannot (outdoors, or in no room).
    pub fn keeps(&self, b: &Aabb) -> bool {
        self.keeps_touching(RoomSet::touching(&self.rooms, b))
    }

    /// [`RoomFilter::keeps`] for a draw that touches the rooms `touching` (of the same
    /// graph): where many views test one draw, its rooms are found once.
    pub fn keeps_touching(&self, touching: RoomSet) -> bool {
        touching.intersects(self.seen) || !touching.intersects(self.unseen)
    }
}

/// A set of a room graph's rooms (by index): a level has at most
/// [`MAX_SCENE_PROBES`](crate::limits::MAX_SCENE_PROBES) probes, and so rooms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct RoomSet(u64);

const _: () = assert!(crate::limits::MAX_SCENE_PROBES <= 64, "a RoomSet holds 64 rooms");

impl RoomSet {
    /// The rooms of `rooms` (boxes) that `b` intersects.
    pub fn touching(rooms: &[Aabb], b: &Aabb) -> RoomSet {
        let mut set = RoomSet::default();
        for (i, room) in rooms.iter().enumerate().take(64) {
            if room.intersects(b) {
                set.insert(i);
            }
        }
        set
    }

    fn insert(&mut self, room: usize) {
        if room < 64 {
            self.0 |= 1 << room;
        }
    }

    pub fn intersects(self, other: RoomSet) -> bool {
        self.0 & other.0 != 0
    }
}

/// A rectangle of normalised device coordinates, x and y in [−1, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    min: [f32; 2],
    max: [f32; 2],
}

impl Rect {
    const FULL: Rect = Rect {
        min: [-1.0, -1.0],
        max: [1.0, 1.0],
    };

    /// The screen rectangle of box `b` seen through `view_proj`: of its part past the
    /// near plane (its corners there, and where its edges cross the plane), clamped to
    /// the screen; None when no part is past the near plane or on screen.
    fn of_box(b: &Aabb, view_proj: &Mat4) -> Option<Rect> {
        let clip: Vec<Vec4> = b.corners().iter().map(|c| *view_proj * c.extend(1.0)).collect();
        let mut points: Vec<Vec4> = clip.iter().copied().filter(|c| c.z >= 0.0).collect();
        // Corner i's neighbours differ from it in one bit of its index (x, y, z).
        for i in 0..8usize {
            for bit in [1usize, 2, 4] {
                let j = i | bit;
                if j == i {
                    continue;
                }
                let (a, c) = (clip[i], clip[j]);
                if (a.z >= 0.0) != (c.z >= 0.0) {
                    points.push(a + (c - a) * (a.z / (a.z - c.z)));
                }
            }
        }
        let mut r = Rect {
            min: [f32::INFINITY; 2],
            max: [f32::NEG_INFINITY; 2],
        };
        for c in &points {
            if c.w <= 1e-6 {
                // Past the near plane, w is at least the near distance; should a
                // projection say otherwise, keep the whole screen rather than divide.
                return Some(Rect::FULL);
            }
            for k in 0..2 {
                let ndc = c[k] / c.w;
                r.min[k] = r.min[k].min(ndc);
                r.max[k] = r.max[k].max(ndc);
            }
        }
        if points.is_empty() {
            return None;
        }
        r.intersect(&Rect::FULL)
    }

    fn intersect(&self, o: &Rect) -> Option<Rect> {
        let r = Rect {
            min: [self.min[0].max(o.min[0]), self.min[1].max(o.min[1])],
            max: [self.max[0].min(o.max[0]), self.max[1].min(o.max[1])],
        };
        (r.min[0] <= r.max[0] && r.min[1] <= r.max[1]).then_some(r)
    }

    fn union(&self, o: &Rect) -> Rect {
        Rect {
            min: [self.min[0].min(o.min[0]), self.min[1].min(o.min[1])],
            max: [self.max[0].max(o.max[0]), self.max[1].max(o.max[1])],
        }
    }

    fn contains(&self, o: &Rect) -> bool {
        self.min[0] <= o.min[0] && self.min[1] <= o.min[1] && self.max[0] >= o.max[0] && self.max[1] >= o.max[1]
    }
}

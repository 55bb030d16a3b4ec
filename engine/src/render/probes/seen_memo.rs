//! What each probe's bake point was found to see of each draw, kept between
//! judgements of its bake (`key.rs`, `BakeJudge::key_remembering`), so a judgement after
//! an edit tests only the draws it moved against the bake's depths. A result is a pure
//! function of the depths, the bake point, the draw's box and which pass it is in; the
//! draw's entity and mesh only find it. Input: the draws' places and the seen depths;
//! output: per draw, the faces that may see it.

use super::seen::SeenDistances;
use crate::assets::Aabb;
use crate::components::MeshHandle;
use crate::render::gpu_scene::DrawItem;
use glam::{Mat4, Vec3};
use hecs::Entity;
use std::collections::HashMap;

/// Where a draw's mesh box was, as bits: a visibility result holds for this place only.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Placement {
    local: [u32; 6],
    model: [u32; 16],
    boundary: bool,
}

impl Placement {
    fn of(local: &Aabb, model: &Mat4, boundary: bool) -> Self {
        let (min, max) = (local.min.to_array(), local.max.to_array());
        Placement {
            local: std::array::from_fn(|i| if i < 3 { min[i] } else { max[i - 3] }.to_bits()),
            model: model.to_cols_array().map(f32::to_bits),
            boundary,
        }
    }
}

/// One probe's visibility results: for its bake's depths from its bake point, per draw
/// (entity and mesh), where the draw was, the faces tested there and those of them that
/// may see it.
#[derive(Default)]
pub(super) struct ProbeMemo {
    /// The bake the results are of ([`SeenDistances::id`]) and its bake point's bits.
    bake: Option<(u64, [u32; 3])>,
    results: HashMap<(Entity, MeshHandle), FaceResults>,
    /// Draws tested against the depths in the judgement running.
    pub(super) tested: usize,
}

/// A draw's visibility results in one place.
#[derive(Clone, Copy)]
struct FaceResults {
    at: Placement,
    tested: u8,
    seen: u8,
}

impl ProbeMemo {
    /// Before a judgement against `seen` from `c`: results of another bake are void.
    pub(super) fn start(&mut self, seen: &SeenDistances, c: Vec3) {
        let bake = Some((seen.id(), c.to_array().map(f32::to_bits)));
        if self.bake != bake {
            self.results.clear();
            self.bake = bake;
        }
    }

    /// Of `faces`, those where the bake point may see draw `d` at `shape`: kept results
    /// for faces tested with the draw there, `test`'s (of the faces it asks) for the rest.
    pub(super) fn seen_faces(
        &mut self,
        d: &DrawItem,
        (local, model): (&Aabb, &Mat4),
        boundary: bool,
        faces: u8,
        test: impl FnOnce(u8) -> u8,
    ) -> u8 {
        let at = Placement::of(local, model, boundary);
        let kept = self
            .results
            .get(&(d.entity, d.mesh))
            .filter(|r| r.at == at)
            .copied()
            .unwrap_or(FaceResults { at, tested: 0, seen: 0 });
        let untested = faces & !kept.tested;
        if untested == 0 {
            return kept.seen & faces;
        }
        self.tested += 1;
        let results = FaceResults {
            at,
            tested: kept.tested | untested,
            seen: kept.seen | test(untested),
        };
        self.results.insert((d.entity, d.mesh), results);
        results.seen & faces
    }
}

/// Each probe's visibility results between judgements ([`BakeJudge::key_remembering`]):
/// what play's re-baker and the editor keep, so a judgement after a switch or an edit
/// tests only what changed.
#[derive(Default)]
pub struct SeenMemo {
    pub(super) probes: HashMap<Entity, ProbeMemo>,
    /// Draws tested against a bake's depths so far (judgements' work, for the bench and
    /// the tests that show an edit is judged by testing only what it changed).
    pub tested: usize,
}

impl SeenMemo {
    /// Forgets the results of probes not in `probes` (deleted ones).
    pub fn keep_only(&mut self, probes: &[Entity]) {
        self.probes.retain(|e, _| probes.contains(e));
    }
}

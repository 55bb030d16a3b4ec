//! What the renderer keeps for its bakes, beside its frame's passes: the bake pass, what
//! each bound bake's point saw (the depths the bake key is judged against) and the
//! depths of finished bakes still on their way back from the GPU. Input: finished bakes'
//! read-backs and bake files' depths; output: each probe's seen depths.

use super::bake_pass::{PendingDepths, ProbeBakePass};
use super::seen::SeenDistances;
use crate::error::Result;
use hecs::Entity;
use std::collections::HashMap;

pub struct BakeState {
    pass: ProbeBakePass,
    seen: HashMap<Entity, SeenDistances>,
    pending: Vec<(Entity, PendingDepths)>,
}

impl BakeState {
    pub fn new(pass: ProbeBakePass) -> BakeState {
        BakeState {
            pass,
            seen: HashMap::new(),
            pending: Vec::new(),
        }
    }

    pub fn pass(&self) -> &ProbeBakePass {
        &self.pass
    }

    pub fn pass_mut(&mut self) -> &mut ProbeBakePass {
        &mut self.pass
    }

    /// What the bound bake of `probe` saw, once known.
    pub fn seen(&self, probe: Entity) -> Option<&SeenDistances> {
        self.seen.get(&probe)
    }

    /// `probe`'s bound bake saw `seen` (read from its file): what an earlier bake still
    /// on its way back would have said no longer counts.
    pub fn set_seen(&mut self, probe: Entity, seen: SeenDistances) {
        self.pending.retain(|(e, _)| *e != probe);
        self.seen.insert(probe, seen);
    }

    /// `probe`'s latest bake's depths are on their way back (they replace any earlier
    /// one's still coming).
    pub fn expect_depths(&mut self, probe: Entity, depths: PendingDepths) {
        self.pending.retain(|(e, _)| *e != probe);
        self.pending.push((probe, depths));
    }

    /// Takes in the depths that have arrived. Returns whether none is still on its way.
    pub fn poll(&mut self) -> Result<bool> {
        let mut still = Vec::new();
        for (probe, mut pending) in std::mem::take(&mut self.pending) {
            match pending.try_finish() {
                Some(seen) => {
                    self.seen.insert(probe, seen?);
                }
                None => still.push((probe, pending)),
            }
        }
        self.pending = still;
        Ok(self.pending.is_empty())
    }

    /// Whether the depths of `probe`'s latest bake are still on their way.
    pub fn pending(&self, probe: Entity) -> bool {
        self.pending.iter().any(|(e, _)| *e == probe)
    }
}

//! What reaches each draw: the probes it blends and the lights it is lit by, chosen on
//! the CPU from its world bounds so that its fragments touch only those.
//!
//! Inputs: the draw's bounds, the probes (atlas slot and influence bounds) and the
//! frame's lights. Output: a [`DrawReach`] per draw, written into its `DrawUniforms`.
//! A probe reaches a draw when its influence box overlaps the draw's bounds (its weight
//! is zero everywhere else); when more than [`MAX_DRAW_PROBES`] do, the ones overlapping
//! the most are kept. A point or spot light reaches a draw when its range sphere touches
//! the bounds; a directional light reaches everything.

use crate::assets::Aabb;
use crate::components::OrientedBox;
use crate::render::uniforms::{DrawReach, GpuLight, MAX_DRAW_PROBES, MAX_LIGHTS};
use glam::Vec3;
use hecs::Entity;

/// A probe as the selection sees it.
#[derive(Clone, Copy, Debug)]
pub struct ProbeInfluence {
    pub entity: Entity,
    pub slot: u32,
    /// World bounds of the influence box (conservative for a rotated box).
    pub bounds: Aabb,
}

impl ProbeInfluence {
    pub fn new(entity: Entity, slot: u32, influence: &OrientedBox) -> Self {
        ProbeInfluence {
            entity,
            slot,
            bounds: influence.bounds(),
        }
    }
}

/// Which probes shade the draws of a pass.
#[derive(Clone, Copy, Debug)]
pub enum ProbeChoice<'a> {
    /// Each draw: the probes whose influence overlaps its bounds, and its pinned probe.
    Overlapping(&'a [ProbeInfluence]),
    /// Every draw: the probe in this slot alone (a bake's own probe, for its shadows).
    Only(u32),
}

/// The size of the overlap of two boxes, or None when they are apart. Flat boxes (a
/// plane's bounds) count with a millimetre of thickness, so they still rank.
fn overlap(a: &Aabb, b: &Aabb) -> Option<f32> {
    let extent = a.max.min(b.max) - a.min.max(b.min);
    (extent.min_element() >= 0.0).then(|| extent.max(Vec3::splat(1e-3)).element_product())
}

/// The probes that shade a draw with world `bounds` (largest overlap first, ties by
/// slot), and the slot of its pinned probe if that probe is among `choice`'s.
pub fn draw_probes(bounds: &Aabb, pinned: Option<Entity>, choice: ProbeChoice<'_>) -> DrawReach {
    let mut reach = DrawReach::default();
    match choice {
        ProbeChoice::Only(slot) => {
            reach.probe_slots[0] = slot;
            reach.probe_count = 1;
        }
        ProbeChoice::Overlapping(probes) => {
            // The best MAX_DRAW_PROBES so far, in order, kept by insertion: no allocation
            // per draw per frame.
            let mut best = [(0.0f32, 0u32); MAX_DRAW_PROBES];
            let mut count = 0;
            for p in probes {
                let Some(volume) = overlap(bounds, &p.bounds) else {
                    continue;
                };
                let ranks_before = |(v, slot): &(f32, u32)| *v > volume || (*v == volume && *slot < p.slot);
                let at = best[..count].iter().take_while(|b| ranks_before(b)).count();
                if at < MAX_DRAW_PROBES {
                    count = (count + 1).min(MAX_DRAW_PROBES);
                    best.copy_within(at..count - 1, at + 1);
                    best[at] = (volume, p.slot);
                }
            }
            for (dst, (_, slot)) in reach.probe_slots.iter_mut().zip(&best[..count]) {
                *dst = *slot;
            }
            reach.probe_count = count as u32;
            reach.pinned_probe = pinned
                .and_then(|e| probes.iter().find(|p| p.entity == e))
                .map(|p| p.slot);
        }
    }
    reach
}

/// Bit i set: `lights[i]` reaches `bounds` (lights past [`MAX_LIGHTS`] are never drawn).
pub fn light_mask(bounds: &Aabb, lights: &[GpuLight]) -> u32 {
    lights
        .iter()
        .take(MAX_LIGHTS)
        .enumerate()
        .filter(|(_, l)| l.reaches(bounds))
        .fold(0, |mask, (i, _)| mask | (1 << i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::uniforms::{LIGHT_DIRECTIONAL, LIGHT_POINT};

    fn aabb(min: [f32; 3], max: [f32; 3]) -> Aabb {
        Aabb {
            min: Vec3::from(min),
            max: Vec3::from(max),
        }
    }

    fn probe(slot: u32, min: [f32; 3], max: [f32; 3]) -> ProbeInfluence {
        ProbeInfluence {
            entity: Entity::DANGLING,
            slot,
            bounds: aabb(min, max),
        }
    }

    #[test]
    fn probes_are_chosen_by_overlap_largest_first_at_most_four() {
        // Eight probes along x, each 1 m wide; a draw covering x 1.5..6.25 overlaps slot 1
        // by 0.5 m, slots 2-5 by 1 m and slot 6 by 0.25 m: six, of which the four
        // largest are kept.
        let probes: Vec<ProbeInfluence> = (0..8)
            .map(|i| probe(i, [i as f32, 0.0, 0.0], [i as f32 + 1.0, 1.0, 1.0]))
            .collect();
        let bounds = aabb([1.5, 0.0, 0.0], [6.25, 1.0, 1.0]);
        let reach = draw_probes(&bounds, None, ProbeChoice::Overlapping(&probes));
        assert_eq!(reach.probe_count, 4);
        assert_eq!(reach.probe_slots, [2, 3, 4, 5]);
        let two = aabb([1.5, 0.0, 0.0], [2.75, 1.0, 1.0]);
        let reach = draw_probes(&two, None, ProbeChoice::Overlapping(&probes));
        assert_eq!((reach.probe_count, &reach.probe_slots[..2]), (2, &[2, 1][..]));
        let far = aabb([20.0, 0.0, 0.0], [21.0, 1.0, 1.0]);
        assert_eq!(
            draw_probes(&far, None, ProbeChoice::Overlapping(&probes)).probe_count,
            0
        );
    }

    #[test]
    fn a_flat_draw_still_overlaps() {
        let probes = [probe(3, [0.0, -1.0, 0.0], [4.0, 3.0, 4.0])];
        let floor = aabb([1.0, 0.0, 1.0], [2.0, 0.0, 2.0]);
        let reach = draw_probes(&floor, None, ProbeChoice::Overlapping(&probes));
        assert_eq!((reach.probe_count, reach.probe_slots[0]), (1, 3));
    }

    #[test]
    fn lights_out_of_range_are_masked_out() {
        let point = |x: f32, range: f32| GpuLight {
            position: [x, 0.0, 0.0],
            kind: LIGHT_POINT,
            range,
            ..Default::default()
        };
        let sun = GpuLight {
            kind: LIGHT_DIRECTIONAL,
            ..Default::default()
        };
        let bounds = aabb([0.0, -1.0, -1.0], [1.0, 1.0, 1.0]);
        // In range (3 m from the box, range 4), out of range (3 m, range 2), the sun.
        let lights = [point(4.0, 4.0), point(4.0, 2.0), sun];
        assert_eq!(light_mask(&bounds, &lights), 0b101);
    }
}

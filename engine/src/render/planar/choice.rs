//! Which reflectors get a planar view this frame, within `reflections.planar_views`, and
//! how strongly each view shows.
//!
//! Inputs, once a frame: the reflectors the camera can see (facing it, in its view, in a
//! room it may see), each with its screen coverage and distance, and the budget. Output:
//! the chosen views, each with its layer of the planar target and its weight (0..1). The
//! largest reflectors on screen win, nearest first on ties. A reflector holding a view
//! keeps it until another covers [`HYSTERESIS`] times its area, so a slowly moving camera
//! does not swap views back and forth. A view that is gained or lost while its
//! reflector stays in sight fades in or out over [`FADE_FRAMES`] frames (the probes'
//! reflection shows under it), so nothing pops; a fading-out view keeps its layer until
//! it is gone, so a frame never renders more views than the budget. A reflector that
//! leaves the view loses its view at once: nothing of it is on screen to pop.

use hecs::Entity;

/// How many times the area of a reflector holding a view another must cover to take
/// the view from it.
pub const HYSTERESIS: f32 = 1.25;
/// Frames a view takes to fade in or out.
pub const FADE_FRAMES: u32 = 8;

/// A reflector the camera can see this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub entity: Entity,
    /// Its outline's area on screen, in pixels.
    pub coverage: f32,
    /// From the camera, in metres (the tie-break: nearest first).
    pub distance: f32,
}

/// A reflector given a view this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChosenView {
    pub entity: Entity,
    /// Its layer of the planar target.
    pub layer: u32,
    /// How much of the planar view shows over the probes' reflection (fades).
    pub weight: f32,
}

/// The views chosen last frame and what was seen then (state between frames).
#[derive(Clone, Debug)]
pub struct PlanarChoice {
    views: Vec<ChosenView>,
    /// The reflectors seen last frame.
    seen: Vec<Entity>,
    /// Whether a frame was chosen yet: the first frame's views start whole.
    started: bool,
    hysteresis: f32,
}

impl Default for PlanarChoice {
    fn default() -> Self {
        Self::with_hysteresis(HYSTERESIS)
    }
}

impl PlanarChoice {
    /// A choice whose holders keep their views against challengers below `hysteresis`
    /// times their coverage (1: none; tests show what that does).
    pub fn with_hysteresis(hysteresis: f32) -> Self {
        PlanarChoice {
            views: Vec::new(),
            seen: Vec::new(),
            started: false,
            hysteresis,
        }
    }

    /// This frame's views of `candidates` (the reflectors in sight), at most `budget`,
    /// in layer order.
    pub fn choose(&mut self, candidates: &[Candidate], budget: usize) -> Vec<ChosenView> {
        let step = 1.0 / FADE_FRAMES as f32;
        let seen = |e: Entity| candidates.iter().any(|c| c.entity == e);
        // Out of sight: gone at once. Over a lowered budget: the last chosen go.
        self.views.retain(|v| seen(v.entity));
        self.views.truncate(budget);
        let holds = |e: Entity, views: &[ChosenView]| views.iter().any(|v| v.entity == e);
        let mut ranked: Vec<(f32, &Candidate)> = candidates
            .iter()
            .map(|c| {
                let bonus = if holds(c.entity, &self.views) {
                    self.hysteresis
                } else {
                    1.0
                };
                (c.coverage * bonus, c)
            })
            .collect();
        ranked.sort_by(|(a, ca), (b, cb)| {
            b.total_cmp(a)
                .then(ca.distance.total_cmp(&cb.distance))
                .then(ca.entity.cmp(&cb.entity))
        });
        let wanted: Vec<Entity> = ranked.iter().take(budget).map(|(_, c)| c.entity).collect();
        for v in &mut self.views {
            v.weight = if wanted.contains(&v.entity) {
                (v.weight + step).min(1.0)
            } else {
                v.weight - step
            };
        }
        self.views.retain(|v| v.weight > 1e-6);
        for e in wanted {
            if holds(e, &self.views) || self.views.len() >= budget {
                continue;
            }
            let layer = (0..budget as u32)
                .find(|l| self.views.iter().all(|v| v.layer != *l))
                .expect("fewer views than the budget");
            // A reflector already in sight fades in; one just come into view (or the
            // first frame) shows whole: nothing showed there before.
            let weight = if self.started && self.seen.contains(&e) {
                step
            } else {
                1.0
            };
            self.views.push(ChosenView {
                entity: e,
                layer,
                weight,
            });
        }
        self.views.sort_by_key(|v| v.layer);
        self.seen = candidates.iter().map(|c| c.entity).collect();
        self.started = true;
        self.views.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entities(n: usize) -> Vec<Entity> {
        let mut world = hecs::World::new();
        (0..n).map(|_| world.spawn(())).collect()
    }

    fn candidate(entity: Entity, coverage: f32, distance: f32) -> Candidate {
        Candidate {
            entity,
            coverage,
            distance,
        }
    }

    fn holders(views: &[ChosenView]) -> Vec<Entity> {
        let mut e: Vec<Entity> = views.iter().filter(|v| v.weight >= 1.0).map(|v| v.entity).collect();
        e.sort();
        e
    }

    #[test]
    fn the_largest_reflectors_get_the_views_nearest_first_on_ties() {
        let e = entities(4);
        let mut choice = PlanarChoice::default();
        let views = choice.choose(
            &[
                candidate(e[0], 100.0, 1.0),
                candidate(e[1], 900.0, 5.0),
                candidate(e[2], 500.0, 3.0),
                candidate(e[3], 500.0, 2.0),
            ],
            2,
        );
        assert_eq!(views.len(), 2);
        assert_eq!(views[0].entity, e[1]);
        assert_eq!(views[1].entity, e[3], "the nearer of the two equal ones");
        assert!(views.iter().all(|v| v.weight == 1.0), "the first frame shows whole");
        // Nothing in sight: no views.
        assert!(choice.choose(&[], 2).is_empty());
    }

    #[test]
    fn a_lost_view_fades_out_before_its_layer_goes_to_the_next() {
        let e = entities(2);
        let mut choice = PlanarChoice::default();
        choice.choose(&[candidate(e[0], 500.0, 1.0), candidate(e[1], 100.0, 1.0)], 1);
        // e[1] grows past e[0] by more than the hysteresis: e[0] fades out first, with
        // e[1] waiting, never two views at once.
        let big = [candidate(e[0], 500.0, 1.0), candidate(e[1], 1000.0, 1.0)];
        let mut weights = Vec::new();
        for _ in 0..2 * FADE_FRAMES + 2 {
            let views = choice.choose(&big, 1);
            assert_eq!(views.len(), 1);
            weights.push((views[0].entity == e[1], views[0].weight));
        }
        let out: Vec<f32> = weights.iter().filter(|(new, _)| !new).map(|(_, w)| *w).collect();
        let inn: Vec<f32> = weights.iter().filter(|(new, _)| *new).map(|(_, w)| *w).collect();
        assert_eq!(out.len(), FADE_FRAMES as usize - 1, "{weights:?}");
        assert!(out.windows(2).all(|w| w[1] < w[0]), "{out:?}");
        assert!(inn.windows(2).all(|w| w[1] >= w[0]), "{inn:?}");
        assert_eq!(*inn.last().unwrap(), 1.0);
        // Out of view: gone at once; the other, in sight all along, fades in.
        let views = choice.choose(&[candidate(e[0], 500.0, 1.0)], 1);
        assert_eq!((views[0].entity, views[0].weight), (e[0], 1.0 / FADE_FRAMES as f32));
        // Nothing in sight, then one coming into view: it shows whole.
        assert!(choice.choose(&[], 1).is_empty());
        let views = choice.choose(&[candidate(e[1], 500.0, 1.0)], 1);
        assert_eq!((views[0].entity, views[0].weight), (e[1], 1.0));
    }

    /// Two reflectors of about the same size, their coverages swaying across each other
    /// as a walking camera's would: with hysteresis the view changes hands once; without
    /// it, at every crossing (the check can fail).
    #[test]
    fn holders_keep_their_views_against_small_swings() {
        let e = entities(3);
        let swaps = |hysteresis: f32| {
            let mut choice = PlanarChoice::with_hysteresis(hysteresis);
            let mut last = Vec::new();
            let mut changes = 0;
            for frame in 0..800 {
                let t = frame as f32 / 800.0;
                // e[1] overtakes e[0] slowly, with a sway of 10% on top; e[2] is small.
                let sway = 1.0 + 0.1 * (frame as f32 * 0.15).sin();
                let views = choice.choose(
                    &[
                        candidate(e[0], 1000.0, 2.0),
                        candidate(e[1], (700.0 + 600.0 * t) * sway, 2.0),
                        candidate(e[2], 100.0, 2.0),
                    ],
                    1,
                );
                let now = holders(&views);
                if !now.is_empty() && now != last {
                    changes += 1;
                    last = now;
                }
            }
            changes
        };
        // The first view, then one hand-over.
        let (held, unheld) = (swaps(HYSTERESIS), swaps(1.0));
        eprintln!("whole views changed hands {held} times with hysteresis, {unheld} without");
        assert_eq!(held, 2);
        assert!(unheld > 4, "without hysteresis the view flickers: {unheld}");
    }

    #[test]
    fn a_lowered_budget_drops_views_at_once() {
        let e = entities(3);
        let mut choice = PlanarChoice::default();
        let all: Vec<Candidate> = e.iter().map(|e| candidate(*e, 100.0, 1.0)).collect();
        assert_eq!(choice.choose(&all, 3).len(), 3);
        assert_eq!(choice.choose(&all, 1).len(), 1);
    }
}

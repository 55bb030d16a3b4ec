//! The player in the level, shared by native play and the web build: the controller, the
//! colliders it walks against (the static ones, rebuilt after a switch, and the moving
//! ones each frame), where it respawns after a fall, and the doors and shutters within
//! its reach. Input: the world, a scripted camera path or the controller's input, the
//! frame's time step; output: the camera's transform for the frame.

use crate::play::collision::{Colliders, MovingColliders};
use crate::play::controller::CameraController;
use engine::assets::Assets;
use engine::camera_path::{CameraPath, PathEvent};
use engine::components::{GlobalTransform, Name, Switchable, Transform};
use engine::hecs::{Entity, World};
use engine::render::probes::rebake::Rebaker;

/// How near the player must be to a switchable for E to switch it (metres).
pub const SWITCH_REACH: f32 = 3.0;
/// Below this height the player has fallen out of the level.
const FALLEN_Y: f32 = -20.0;

pub struct Player {
    pub controller: CameraController,
    pub colliders: Colliders,
    pub moving: MovingColliders,
    /// Where the player starts (and respawns after falling out of the level).
    pub start: Transform,
}

/// A switchable within reach: its entity and name, and the state E puts it in.
pub struct Reachable {
    pub entity: Entity,
    pub name: String,
    pub next: usize,
    pub next_name: String,
}

impl Reachable {
    /// What switching does, not the state it is in: the touch screen's action button.
    pub fn action(&self) -> String {
        format!("Switch {} to {}", self.name, self.next_name)
    }

    /// The HUD's line for it with keys: what E does.
    pub fn hint(&self) -> String {
        format!("E: switch {} to {}", self.name, self.next_name)
    }
}

impl Player {
    pub fn new(world: &World, assets: &Assets, start: Transform, orbit_distance: f32) -> Player {
        Player {
            controller: CameraController::from_transform(&start, orbit_distance),
            colliders: Colliders::of_static(world, assets),
            moving: MovingColliders::of_dynamic(world),
            start,
        }
    }

    /// This frame's camera: the path's at `time`, else the player's after `dt` seconds of
    /// input, colliding with the level (back to the start after a fall).
    pub fn step(&mut self, world: &World, assets: &Assets, path: Option<&CameraPath>, time: f32, dt: f32) -> Transform {
        if let Some(path) = path {
            let t = path.sample(time);
            self.controller.position = t.translation;
            return t;
        }
        self.moving.update(world, assets);
        let obstacles = self.colliders.boxes.iter().chain(&self.moving.boxes);
        self.controller.update(dt, obstacles);
        if self.controller.position.y < FALLEN_Y {
            log::warn!("fell out of the level; back to the start");
            let mode = self.controller.mode;
            self.controller = CameraController::from_transform(&self.start, self.controller.orbit_distance);
            self.controller.set_mode(mode);
        }
        self.controller.transform()
    }

    /// The nearest switchable within [`SWITCH_REACH`] of the eye.
    pub fn switch_in_reach(&self, world: &World) -> Option<Reachable> {
        let eye = self.controller.position;
        let mut q = world.query::<(Entity, &Switchable, &Name, &GlobalTransform)>();
        q.iter()
            .map(|(e, s, n, g)| (e, s, n, g.translation().distance(eye)))
            .filter(|(_, _, _, d)| *d <= SWITCH_REACH)
            .min_by(|a, b| a.3.total_cmp(&b.3))
            .map(|(entity, s, n, _)| {
                let next = (s.current + 1) % s.states.len();
                Reachable {
                    entity,
                    name: n.0.clone(),
                    next,
                    next_name: s.states[next].name.clone(),
                }
            })
    }

    /// Puts `entity` in `state`: through the rebaker when there is one (its probes then
    /// re-bake in the background), and the colliders follow.
    pub fn switch(
        &mut self,
        world: &mut World,
        assets: &Assets,
        rebaker: Option<&mut Rebaker>,
        entity: Entity,
        state: usize,
    ) {
        let changed = match rebaker {
            Some(rebaker) => rebaker.switch(world, entity, state),
            None => {
                let changed = engine::systems::set_switch(world, entity, state);
                engine::systems::propagate_transforms(world);
                changed
            }
        };
        if changed {
            self.colliders = Colliders::of_static(world, assets);
        }
    }
}

impl Player {
    /// Makes the scripted path's switch events whose time has come (`time`, seconds
    /// into the path) and drops them from `events`.
    pub fn make_due_switches(
        &mut self,
        world: &mut World,
        assets: &Assets,
        mut rebaker: Option<&mut Rebaker>,
        events: &mut Vec<PathEvent>,
        time: f32,
    ) {
        events.retain(|event| {
            if event.time > time {
                return true;
            }
            if let Some((entity, state)) = switch_named(world, &event.switch, &event.state) {
                self.switch(world, assets, rebaker.as_deref_mut(), entity, state);
            }
            false
        });
    }

    /// E: switches the switchable within reach, if any, to its next state.
    pub fn switch_nearest(&mut self, world: &mut World, assets: &Assets, rebaker: Option<&mut Rebaker>) {
        if let Some(r) = self.switch_in_reach(world) {
            self.switch(world, assets, rebaker, r.entity, r.next);
        }
    }
}

/// The switchable called `name` and the index of its state `state` (a path event).
pub fn switch_named(world: &World, name: &str, state: &str) -> Option<(Entity, usize)> {
    world
        .query::<(Entity, &Name, &Switchable)>()
        .iter()
        .find(|(_, n, _)| n.0 == name)
        .and_then(|(e, _, s)| s.state(state).map(|i| (e, i)))
}

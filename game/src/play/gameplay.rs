//! The game: find and collect every `Collectible` in the level (Frost Hall's glowing
//! crystals). Walking into one picks it up (it leaves the world); the HUD shows the
//! count, and a win message with the time once all are found.

use engine::components::{Collectible, GlobalTransform, Name};
use engine::glam::Vec3;
use engine::hecs::{Entity, World};

#[derive(Clone, Debug, Default)]
pub struct CrystalHunt {
    pub total: usize,
    /// Names of the collected entities, in the order found.
    pub collected: Vec<String>,
    /// Seconds played.
    pub elapsed: f32,
    /// When the last one was found.
    pub won_at: Option<f32>,
}

impl CrystalHunt {
    pub fn new(world: &World) -> Self {
        CrystalHunt {
            total: world.query::<&Collectible>().iter().count(),
            ..Default::default()
        }
    }

    /// True when the level has something to collect (else the HUD shows no counter).
    pub fn active(&self) -> bool {
        self.total > 0
    }

    pub fn won(&self) -> bool {
        self.won_at.is_some()
    }

    /// Advances the clock and collects what the player's body (a vertical segment from
    /// `feet` up `height` metres) is within reach of. Returns the names collected now.
    pub fn update(&mut self, world: &mut World, feet: Vec3, height: f32, dt: f32) -> Vec<String> {
        if !self.won() {
            self.elapsed += dt;
        }
        let reached: Vec<(Entity, String)> = world
            .query::<(Entity, &Collectible, &GlobalTransform, Option<&Name>)>()
            .iter()
            .filter(|(_, c, g, _)| {
                let p = g.0.w_axis.truncate();
                let on_body = Vec3::new(feet.x, p.y.clamp(feet.y, feet.y + height), feet.z);
                p.distance(on_body) <= c.radius
            })
            .map(|(e, _, _, n)| (e, n.map_or_else(|| format!("{e:?}"), |n| n.0.clone())))
            .collect();
        for (e, _) in &reached {
            for part in engine::scene::with_descendants(world, *e) {
                let _ = world.despawn(part);
            }
        }
        let names: Vec<String> = reached.into_iter().map(|(_, n)| n).collect();
        self.collected.extend(names.iter().cloned());
        if self.active() && self.collected.len() == self.total && self.won_at.is_none() {
            self.won_at = Some(self.elapsed);
        }
        names
    }

    /// "Crystals 2 / 6".
    pub fn progress(&self) -> String {
        format!("Crystals {} / {}", self.collected.len(), self.total)
    }

    /// The win message, once won.
    pub fn win_message(&self) -> Option<String> {
        self.won_at.map(|t| {
            let s = t.round() as u32;
            format!(
                "All {} crystals found in {}:{:02}!  The hall is yours.",
                self.total,
                s / 60,
                s % 60
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::components::Transform;
    use engine::glam::Mat4;

    fn crystal(world: &mut World, name: &str, at: Vec3) -> Entity {
        let e = world.spawn((
            Name(name.into()),
            Transform::from_translation(at),
            GlobalTransform(Mat4::from_translation(at)),
            Collectible { radius: 1.0 },
        ));
        // A child part (as a glTF mesh node would be): leaves with its parent.
        world.spawn((
            engine::components::Parent(e),
            Transform::IDENTITY,
            GlobalTransform(Mat4::from_translation(at)),
        ));
        e
    }

    #[test]
    fn walking_into_crystals_collects_them_and_the_last_one_wins() {
        let mut world = World::new();
        crystal(&mut world, "a", Vec3::new(0.0, 1.0, -3.0));
        crystal(&mut world, "b", Vec3::new(5.0, 1.0, 0.0));
        let mut hunt = CrystalHunt::new(&world);
        assert_eq!(hunt.total, 2);
        assert!(hunt.update(&mut world, Vec3::ZERO, 1.8, 1.0).is_empty());
        // 0.9 m in front of the body at chest height: within the 1 m radius.
        assert_eq!(hunt.update(&mut world, Vec3::new(0.0, 0.0, -2.1), 1.8, 1.0), vec!["a"]);
        assert_eq!(world.len(), 2, "the crystal and its child part are gone");
        assert_eq!(hunt.progress(), "Crystals 1 / 2");
        assert!(!hunt.won());
        // Standing on a ledge 1.5 m up, 0.5 m beside it: above the crystal, still in reach.
        hunt.update(&mut world, Vec3::new(5.5, 1.5, 0.0), 1.8, 1.0);
        assert_eq!(hunt.won_at, Some(3.0));
        assert_eq!(world.len(), 0);
        assert!(hunt.win_message().unwrap().contains("All 2 crystals found in 0:03"));
        // The clock stops once won.
        hunt.update(&mut world, Vec3::ZERO, 1.8, 5.0);
        assert_eq!(hunt.elapsed, 3.0);
    }

    #[test]
    fn out_of_reach_above_or_beside_is_not_collected() {
        let mut world = World::new();
        crystal(&mut world, "high", Vec3::new(0.0, 3.5, 0.0));
        let mut hunt = CrystalHunt::new(&world);
        assert!(hunt.update(&mut world, Vec3::ZERO, 1.8, 0.1).is_empty()); // head at 1.8: 1.7 m below
        assert!(hunt.update(&mut world, Vec3::new(1.1, 3.0, 0.0), 1.8, 0.1).is_empty());
        assert_eq!(
            hunt.update(&mut world, Vec3::new(0.0, 1.8, 0.0), 1.8, 0.1),
            vec!["high"]
        );
    }
}

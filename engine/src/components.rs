//! ECS components. The scene is a `hecs::World`; these are the only component types the
//! engine's systems read. `Mobility` is the distinction every later technique uses: the
//! local-cubemap bake sees `Static` entities only, the runtime techniques (shadow maps,
//! planar reflections) handle `Dynamic` ones. The components that move entities over
//! time are `motion.rs`'s, named here too.

pub use crate::motion::{Bob, DayCycle, PathFollow, Spin};
use glam::{Mat3, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// Human-readable entity name (unique names are not required, but cameras are found by it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Name(pub String);

/// Local transform, relative to the `Parent` if there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    pub fn from_translation(translation: Vec3) -> Self {
        Transform {
            translation,
            ..Self::IDENTITY
        }
    }

    pub fn from_matrix(m: Mat4) -> Self {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        Transform {
            translation,
            rotation,
            scale,
        }
    }

    /// A transform at `eye` whose forward axis (-Z, the camera and light convention)
    /// points at `target`. Falls back to another up vector when looking straight up/down.
    pub fn looking_at(eye: Vec3, target: Vec3, up: Vec3) -> Self {
        let forward = (target - eye).normalize_or(Vec3::NEG_Z);
        let up = if forward.cross(up).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            up
        };
        let right = forward.cross(up).normalize();
        let true_up = right.cross(forward);
        let rotation = Quat::from_mat3(&Mat3::from_cols(right, true_up, -forward));
        Transform {
            translation: eye,
            rotation: rotation.normalize(),
            scale: Vec3::ONE,
        }
    }

    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// The parent in the transform hierarchy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parent(pub hecs::Entity);

/// World matrix, written by [`crate::systems::propagate_transforms`]; never edited by hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlobalTransform(pub Mat4);

impl Default for GlobalTransform {
    fn default() -> Self {
        GlobalTransform(Mat4::IDENTITY)
    }
}

impl GlobalTransform {
    pub fn translation(&self) -> Vec3 {
        self.0.w_axis.truncate()
    }
    /// The -Z axis of the world matrix: where cameras look and lights shine.
    pub fn forward(&self) -> Vec3 {
        (-self.0.z_axis.truncate()).normalize_or(Vec3::NEG_Z)
    }
}

/// Index of a mesh (one primitive: one vertex/index set, drawn with one material) in
/// [`crate::assets::Assets::meshes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshHandle(pub u32);

/// A mesh entity's bounds: its mesh's box, and that box in world space, which
/// [`crate::systems::propagate_transforms`] refreshes when the entity's world matrix
/// changes (static entities never again after loading). Every view culls draws by it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawBounds {
    pub local: crate::bounds::Aabb,
    pub world: crate::bounds::Aabb,
}

impl DrawBounds {
    /// The bounds of a mesh with box `local`, placed by the next transform propagation.
    pub fn new(local: crate::bounds::Aabb) -> Self {
        DrawBounds {
            local,
            world: crate::bounds::Aabb::EMPTY,
        }
    }

    /// Places the box by world matrix `global`.
    pub fn place(&mut self, global: &Mat4) {
        self.world = self.local.transformed(global);
    }

    /// The world box of a mesh entity: the one its `DrawBounds` keeps, or (an entity
    /// spawned without one, by hand) its mesh's box `mesh_box` placed by `global`.
    pub fn world_of(kept: Option<&DrawBounds>, mesh_box: &crate::bounds::Aabb, global: &Mat4) -> crate::bounds::Aabb {
        kept.map_or_else(|| mesh_box.transformed(global), |b| b.world)
    }
}

/// Index of a texture in [`crate::assets::Assets::textures`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureHandle(pub u32);

/// glTF metallic-roughness material. Factors are in linear space; the base-colour texture
/// is sRGB-encoded and multiplied by `base_color` and the vertex colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: Option<String>,
    pub base_color: [f32; 4],
    pub base_color_texture: Option<TextureHandle>,
    pub metallic: f32,
    pub roughness: f32,
    pub emissive: [f32; 3],
    /// sRGB emissive texture, multiplied by `emissive`.
    pub emissive_texture: Option<TextureHandle>,
    pub normal_texture: Option<TextureHandle>,
    pub normal_scale: f32,
    /// KHR_materials_transmission: fraction of light transmitted through the surface.
    pub transmission: f32,
    /// KHR_materials_ior: index of refraction (glTF default 1.5).
    pub ior: f32,
    /// Spread of the IOR between red and blue for refraction (0: none). Per-channel
    /// IOR: red uses ior - dispersion/2, blue ior + dispersion/2.
    pub dispersion: f32,
    pub double_sided: bool,
    /// World-aligned texturing for architecture: when > 0, texture coordinates come from
    /// the world position projected along the dominant axis of the surface normal, one
    /// texture repeat per `world_uv_tile` metres, so a wall scaled to any size keeps its
    /// texel density. 0 uses the mesh's own UVs.
    pub world_uv_tile: f32,
}

impl Material {
    /// The textures this material samples, in bind-group order.
    pub fn textures(&self) -> MaterialTextures {
        MaterialTextures {
            base_color: self.base_color_texture,
            normal: self.normal_texture,
            emissive: self.emissive_texture,
        }
    }
}

/// The texture set of a material: the key of its GPU bind group.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct MaterialTextures {
    pub base_color: Option<TextureHandle>,
    pub normal: Option<TextureHandle>,
    pub emissive: Option<TextureHandle>,
}

impl Default for Material {
    /// The glTF default material: white, fully metallic factor 1 and roughness 1 per the
    /// spec. (glTF's default is metallic = 1; a file without a material uses this.)
    fn default() -> Self {
        Material {
            name: None,
            base_color: [1.0; 4],
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            emissive: [0.0; 3],
            emissive_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            transmission: 0.0,
            ior: 1.5,
            dispersion: 0.0,
            double_sided: false,
            world_uv_tile: 0.0,
        }
    }
}

/// Static entities never move after load and are baked into local cubemaps; dynamic
/// entities may move every frame and are handled by shadow maps and planar reflections.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Mobility {
    #[default]
    Static,
    Dynamic,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LightKind {
    /// Shines along the entity's -Z axis; `intensity` is illuminance (lux-like units).
    Directional,
    /// Radiates from the entity's position; `intensity` is luminous intensity, falling
    /// off with inverse square distance and smoothly to zero at `range`.
    Point { range: f32 },
    /// A point light restricted to a cone around -Z: full inside `inner_deg`, fading to
    /// zero at `outer_deg` (half-angles, degrees).
    Spot { range: f32, inner_deg: f32, outer_deg: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: [f32; 3],
    pub intensity: f32,
    /// Local-cubemap shadow softness k, in transmittance mips per metre between the
    /// shaded point and where its ray to the light leaves the room (0: hard shadows).
    pub softness: f32,
    /// Whether the probes' boundary transmittance shadows this light (LC shadows). A light
    /// inside the room should say `false`: the technique assumes lights outside.
    pub lc_shadows: bool,
}

/// What an entity is to shadows. `Boundary`: part of the room's shell, baked into the
/// probes' transmittance (its shadows come from local cubemaps). `Interior`: an object
/// inside the room, not baked; it casts shadow-map shadows. Static entities default to
/// `Boundary`, dynamic ones are always `Interior`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ShadowRole {
    #[default]
    Boundary,
    Interior,
}

impl ShadowRole {
    /// The role of an entity of `mobility` that says `role` (or nothing): the one place
    /// the defaults are decided.
    pub fn of(mobility: Mobility, role: Option<ShadowRole>) -> ShadowRole {
        match mobility {
            Mobility::Dynamic => ShadowRole::Interior,
            Mobility::Static => role.unwrap_or_default(),
        }
    }
}

/// A perspective camera looking along its entity's -Z axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: String,
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// WebGPU clip space: right-handed view, depth in [0, 1].
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }
}

/// An oriented box: `transform` maps the unit cube [-0.5, 0.5]^3 to the box (its scale is
/// the box size, its rotation the box orientation). Axis-aligned boxes have no rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox {
    pub center: Vec3,
    pub rotation: Quat,
    pub size: Vec3,
}

impl OrientedBox {
    /// World → box space, where the box is [-1, 1]^3. Affine maps keep a ray's parameter
    /// `t`, so ray/box exits computed in this space hold in world space.
    pub fn world_to_unit(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.size * 0.5, self.rotation, self.center).inverse()
    }

    /// World → box space in metres (rotation and translation only).
    pub fn world_to_local(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.center).inverse()
    }

    pub fn contains(&self, p: Vec3) -> bool {
        let q = self.world_to_unit().transform_point3(p);
        q.abs().max_element() <= 1.0
    }

    /// World-axis bounds of the box (conservative for a rotated one).
    pub fn bounds(&self) -> crate::bounds::Aabb {
        let unit = crate::bounds::Aabb {
            min: Vec3::splat(-0.5),
            max: Vec3::splat(0.5),
        };
        unit.transformed(&Mat4::from_scale_rotation_translation(
            self.size,
            self.rotation,
            self.center,
        ))
    }
}

/// A local-cubemap probe: a cubemap baked from `bake_position` (C) of the static scene,
/// looked up with local correction against the `proxy` box, applied to fragments inside
/// `influence` with weights that fall off over `blend_margin` metres inside its faces.
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionProbe {
    pub name: String,
    pub bake_position: Vec3,
    pub proxy: OrientedBox,
    pub influence: OrientedBox,
    pub blend_margin: f32,
    /// Face size in texels (a power of two).
    pub resolution: u32,
    /// Radiance mip levels; level k is prefiltered for roughness k / (mips - 1).
    pub mips: u32,
    /// Entities hidden from this probe's bake (a refractive object baked from inside).
    pub hidden: Vec<hecs::Entity>,
}

/// A planar reflector (a mirror, a polished floor, water): the plane through the
/// entity's position with its +Y axis as normal. Each frame the scene is drawn mirrored
/// about it into a reflection target `resolution_scale` times the view's size, which its
/// surface then shows over the local-cubemap reflection.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanarReflector {
    pub resolution_scale: f32,
}

impl Default for PlanarReflector {
    fn default() -> Self {
        PlanarReflector { resolution_scale: 0.5 }
    }
}

/// Pins an entity's lookups to one probe instead of blending the probes around it (a
/// refractive object uses the probe baked at its own centre).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PinnedProbe(pub hecs::Entity);

/// Hidden: neither drawn nor baked (with its descendants), e.g. a switchable in a state
/// that removes it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Hidden;

/// A static entity with named states (transform, hidden); `current` indexes `states`.
/// Switching changes the static scene, so the probes it affects are re-baked.
#[derive(Clone, Debug, PartialEq)]
pub struct Switchable {
    pub states: Vec<SwitchState>,
    pub current: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SwitchState {
    pub name: String,
    pub transform: Transform,
    pub hidden: bool,
}

impl Switchable {
    /// The index of the state called `name`.
    pub fn state(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }
}

/// Something the player can pick up (the level's crystals): collected when the player
/// comes within `radius` metres of its centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Collectible {
    pub radius: f32,
}

/// Whether an entity can close an opening: static (a dynamic one moves through it) and
/// opaque (a transmissive surface is seen through). Hidden ones are not drawn at all.
/// One rule for the room graph (`render/rooms.rs`) and the ray casts of
/// `static_geometry.rs`, so a fitted box and the room culling agree on what is a wall.
pub fn closes_openings(material: &Material, mobility: Option<&Mobility>) -> bool {
    mobility.copied().unwrap_or_default() == Mobility::Static
        && material.transmission <= 0.0
        && material.base_color[3] >= 1.0
}

/// The world's probes in a stable order (by name, then entity): the atlas's slot order,
/// and the rooms' order in the room graph.
pub fn scene_probes(world: &hecs::World) -> Vec<(hecs::Entity, ReflectionProbe)> {
    let mut probes: Vec<(hecs::Entity, ReflectionProbe)> = world
        .query::<(hecs::Entity, &ReflectionProbe)>()
        .iter()
        .map(|(e, p)| (e, p.clone()))
        .collect();
    probes.sort_by(|a, b| a.1.name.cmp(&b.1.name).then(a.0.cmp(&b.0)));
    probes
}

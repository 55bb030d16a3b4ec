//! Step 1 of a frame: what it draws, gathered from the world once. The lights (with
//! their shadow-map layers), the probes the frame shades with, the reflectors that get a
//! planar view and their mirrored views, the rooms a view can see, the draws every view
//! needs with the probes and lights that reach each (their uniforms written), what each
//! view submits of them, and the frame's shader features. Inputs: the scene (world,
//! assets, settings) and the camera; output: a `PreparedFrame` (`frame.rs`: these
//! `FrameInputs`, the camera view's targets and uniforms), which the passes of
//! `Renderer::render` take.

use super::frame::{FrameInputs, PreparedFrame};
use super::gpu_scene::{self, DrawItem};
use super::planar::choice::Candidate;
use super::planar::mirror::{self, Footprint, ViewRect};
use super::planar::{self, MirrorView, PlanarReflectionPass, Plane};
use super::probes::reach::{ProbeChoice, ProbeInfluence};
use super::room_view::RoomFilter;
use super::rooms;
use super::shadow_views::ShadowView;
use super::uniforms::{FrameUniforms, GpuLight, MAX_LIGHTS};
use super::variant::{FrameFeatures, FrameVariant};
use super::visibility::{self, FrameViews, ViewDraws};
use super::{CameraView, Renderer};
use crate::bounds;
use crate::components::{
    DrawBounds, GlobalTransform, Hidden, Light, Material, PlanarReflector, ReflectionProbe, ShadowRole,
};
use crate::error::Result;
use crate::gpu::Gpu;
use crate::scene::SceneRef;
use crate::settings::{PlanarMode, RenderSettings, ShadowMode};
use glam::{Mat4, UVec2, Vec3};
use hecs::{Entity, World};

/// Draws no view of a frame needed (left out of its draw list before their uniforms),
/// counted as culled by the views that would have drawn them.
#[derive(Default)]
struct Unneeded {
    all: u32,
    /// Of them, shadow casters (each shadow map would have drawn them).
    casters: u32,
    /// Of them, draws each mirror's view would have drawn.
    mirrored: u32,
}

/// A planar reflector of the scene, as the frame sees it.
struct SceneReflector {
    entity: Entity,
    reflector: PlanarReflector,
    plane: Plane,
    /// Its surface: the mesh's flat local bounds placed in the world (a convex quad).
    outline: [Vec3; 4],
    bounds: bounds::Aabb,
    /// Seen from both sides (a double-sided material); else only from its +Y side.
    double_sided: bool,
}

impl SceneReflector {
    /// Whether its reflecting face turns towards a camera at `eye`.
    fn faces(&self, eye: Vec3) -> bool {
        self.double_sided || self.plane.signed_distance(eye) > 0.0
    }
}

/// The shadow roles that cast shadow-map shadows: interior objects, or everything in
/// `shadowmap` mode (LC shadows take the room's shell otherwise).
fn shadow_casters(settings: &RenderSettings) -> impl Fn(ShadowRole) -> bool + Copy {
    let everything = settings.shadows.mode == ShadowMode::Shadowmap;
    move |role: ShadowRole| everything || role == ShadowRole::Interior
}

impl Renderer {
    /// The scene's lights, gathered once a frame. Lights beyond [`MAX_LIGHTS`] are
    /// dropped, with one warning.
    fn scene_lights(&mut self, world: &World) -> Vec<(Light, GlobalTransform)> {
        let mut lights: Vec<(Light, GlobalTransform)> = world
            .query::<(&Light, &GlobalTransform)>()
            .iter()
            .map(|(l, g)| (*l, *g))
            .collect();
        if lights.len() > MAX_LIGHTS {
            if !self.warned_lights {
                log::warn!(
                    "{} lights in the scene; only the first {MAX_LIGHTS} are used",
                    lights.len()
                );
                self.warned_lights = true;
            }
            lights.truncate(MAX_LIGHTS);
        }
        lights
    }

    /// The probes this frame shades with (none when no technique looks them up), written into
    /// their atlas slots.
    fn frame_probes(&self, queue: &wgpu::Queue, world: &World, settings: &RenderSettings) -> Vec<ProbeInfluence> {
        let mut query = world.query::<(Entity, &ReflectionProbe)>();
        let probes: Vec<(Entity, &ReflectionProbe)> = if settings.uses_probes() {
            query.iter().collect()
        } else {
            Vec::new()
        };
        self.probes.write_uniforms(queue, &probes)
    }

    /// What the frame renders, as shader features: each technique that is switched on
    /// and has something to work with this frame.
    fn frame_variant(settings: &RenderSettings, probes: bool, shadow_maps: bool, planar: bool) -> FrameVariant {
        let mut features = FrameFeatures::empty();
        features.set(FrameFeatures::LC_REFLECTIONS, probes && settings.reflections.lc);
        features.set(FrameFeatures::LOCAL_CORRECTION, settings.lc.correction);
        features.set(FrameFeatures::DISTANCE_ROUGHNESS, settings.lc.distance_roughness);
        features.set(FrameFeatures::NORMAL_BLEND, settings.lc.normal_blend);
        // Refraction also runs without probes: it then shows the ambient, or the
        // reflection past the critical angle.
        features.set(FrameFeatures::LC_REFRACTION, settings.lc.refraction);
        features.set(FrameFeatures::LC_SHADOWS, probes && settings.shadows.lc_on());
        features.set(FrameFeatures::SHADOW_MAPS, shadow_maps);
        features.set(FrameFeatures::PLANAR_REFLECTION, planar);
        FrameVariant {
            features,
            pcf_radius: settings.shadows.pcf_radius(),
            debug_view: settings.debug_view,
        }
    }

    /// The scene's planar reflectors (hidden ones excepted): the plane through each one's
    /// position with its +Y axis for normal, and its surface's outline.
    fn reflectors(world: &World) -> Vec<SceneReflector> {
        let mut query = world.query::<(
            Entity,
            &PlanarReflector,
            &GlobalTransform,
            &DrawBounds,
            Option<&Material>,
            Option<&Hidden>,
        )>();
        query
            .iter()
            .filter(|(.., hidden)| hidden.is_none())
            .map(|(entity, r, g, b, material, _)| {
                let (lo, hi) = (b.local.min, b.local.max);
                let outline = [
                    Vec3::new(lo.x, 0.0, lo.z),
                    Vec3::new(hi.x, 0.0, lo.z),
                    Vec3::new(hi.x, 0.0, hi.z),
                    Vec3::new(lo.x, 0.0, hi.z),
                ]
                .map(|p| g.0.transform_point3(p));
                SceneReflector {
                    entity,
                    reflector: *r,
                    plane: Plane::from_point_normal(g.translation(), g.0.y_axis.truncate()),
                    outline,
                    bounds: b.world,
                    double_sided: material.is_some_and(|m| m.double_sided),
                }
            })
            .collect()
    }

    /// The planar views of this frame from `camera` (a view of `size` pixels): the
    /// reflectors it can see (facing it, on screen, in a room it may see), chosen
    /// within the budget (`planar/choice.rs`), each with its mirrored camera cropped to
    /// the rect its footprint covers. In layer order; the draws are filled in later.
    fn planar_views(
        &mut self,
        reflectors: &[SceneReflector],
        camera: &CameraView,
        size: (u32, u32),
        rooms: &RoomFilter,
        budget: u32,
    ) -> Vec<(usize, MirrorView, CameraView)> {
        let seen: Vec<(usize, Footprint)> = reflectors
            .iter()
            .enumerate()
            .filter(|(_, r)| r.faces(camera.position) && rooms.keeps(&r.bounds))
            .filter_map(|(i, r)| mirror::footprint(&r.outline, &camera.view_proj(), size).map(|f| (i, f)))
            .filter(|(_, f)| f.area > 0.0)
            .collect();
        let candidates: Vec<Candidate> = seen
            .iter()
            .map(|(i, f)| Candidate {
                entity: reflectors[*i].entity,
                coverage: f.area,
                distance: reflectors[*i].bounds.center().distance(camera.position),
            })
            .collect();
        let chosen = self.planar.choice_mut().choose(&candidates, budget as usize);
        chosen
            .into_iter()
            .filter_map(|v| {
                let (i, footprint) = seen.iter().find(|(i, _)| reflectors[*i].entity == v.entity)?;
                let r = &reflectors[*i];
                let whole = planar::mirrored_view(camera, &r.plane);
                let rect = ViewRect::around(footprint, size, r.reflector.resolution_scale);
                let cropped = CameraView {
                    proj: rect.crop() * whole.proj,
                    ..whole
                };
                let view = MirrorView {
                    reflector: r.entity,
                    layer: v.layer,
                    weight: v.weight,
                    camera: cropped,
                    rect,
                    draws: ViewDraws::default(),
                };
                Some((*i, view, whole))
            })
            .collect()
    }

    /// Step 1 of a frame: what it draws, gathered from the world once. Chooses the planar
    /// views, plans the shadow maps, culls the draws to each view from `camera` (a view
    /// of its size in pixels; `visibility.rs`; no camera: every draw, to build every
    /// variant), uploads what the needed draws need on first
    /// use, writes their uniforms (with the probes and lights that reach each) and the
    /// probes', and builds the pipelines the frame's variants need that are not built yet.
    pub(super) fn extract(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        view: Option<(&CameraView, (u32, u32))>,
    ) -> Result<FrameInputs> {
        let SceneRef {
            world,
            assets,
            settings,
        } = scene;
        let camera = view.map(|(c, _)| c);
        let (device, queue) = (&gpu.device, &gpu.queue);
        let lights = self.scene_lights(world);
        let unshadowed: Vec<GpuLight> = lights.iter().map(|(l, g)| GpuLight::new(l, g, None)).collect();
        let probes = self.frame_probes(queue, world, settings);
        let reflectors = match settings.reflections.planar {
            PlanarMode::Off => Vec::new(),
            _ => Self::reflectors(world),
        };
        let culling = settings.culling.frustum.then_some(camera).flatten();
        let rooms = match culling.filter(|_| settings.culling.culls_rooms()) {
            Some(camera) => RoomFilter::new(self.room_graph(world, assets), camera.position, &camera.view_proj()),
            None => RoomFilter::default(),
        };
        // The planar views: each chosen reflector's index, its view (draws filled in
        // below) and its uncropped mirrored camera.
        let mut planar_views = match view {
            Some((camera, size)) if !reflectors.is_empty() => {
                self.planar_views(&reflectors, camera, size, &rooms, settings.reflections.planar_views)
            }
            _ => Vec::new(),
        };
        let planar_layer_size = match view {
            Some((_, size)) => reflectors
                .iter()
                .map(|r| ViewRect::grid(size, r.reflector.resolution_scale))
                .fold(UVec2::ONE, UVec2::max),
            None => UVec2::ONE,
        };
        // The scene's bounds and what the camera and the mirrors see of them, when shadow
        // maps are on (the bounds once a frame: the plan and the face culling share them).
        // A map fitted to the views covers each mirror's whole mirrored view, not its
        // crop, so the map does not move as a mirror's outline moves on screen.
        let scene_bounds = settings
            .shadows
            .maps_on()
            .then(|| crate::scene::world_bounds(world, assets));
        let seen = camera.zip(scene_bounds.as_ref()).map(|(c, bounds)| {
            let views: Vec<Mat4> = std::iter::once(c.view_proj())
                .chain(planar_views.iter().map(|(_, _, whole)| whole.view_proj()))
                .collect();
            (visibility::seen_part(bounds, &views), c.position)
        });
        let shadow_plan = match &scene_bounds {
            // Directional maps cover what the views see; lamps that light none of it
            // get no map.
            Some(bounds) => {
                let receivers = seen.as_ref().filter(|_| settings.shadows.fit_view).map(|(r, _)| r);
                let seen = seen.as_ref().map(|(r, at)| (r, *at));
                self.shadow_maps.plan(&lights, bounds, receivers, seen, settings)
            }
            None => Vec::new(),
        };
        let planned: Vec<ShadowView> = shadow_plan.iter().flatten().copied().collect();
        let views = FrameViews {
            camera: culling.map(|c| bounds::Frustum::from_view_proj(&c.view_proj())),
            rooms,
            mirrors: match culling {
                Some(_) => planar_views
                    .iter()
                    .map(|(_, m, _)| bounds::Frustum::from_view_proj(&m.camera.view_proj()))
                    .collect(),
                None => Vec::new(),
            },
            shadows: match culling {
                Some(_) => planned
                    .iter()
                    .map(|v| v.culling(settings.shadows.pcf_radius()))
                    .collect(),
                None => Vec::new(),
            },
        };
        let casts = shadow_casters(settings);
        // A point light's faces take every caster (LC cannot shadow a lamp in its room).
        let point_maps = planned.iter().any(|v| v.point);
        let mirror_selects = PlanarReflectionPass::selects(settings);
        // Whether anything casts at all (culled or not): a frame whose casters are all
        // out of sight keeps its shadow maps, so its variants do not change.
        let mut any_caster = false;
        let mut unneeded = Unneeded::default();
        let any_mirror = !planar_views.is_empty();
        let mut draws = gpu_scene::draw_list(world, assets, ProbeChoice::Overlapping(&probes), &unshadowed, |d| {
            let caster = casts(d.shadow_role) || point_maps;
            any_caster |= caster;
            let needed = views.needs(&d.bounds, caster && !planned.is_empty());
            if !needed {
                unneeded.all += 1;
                unneeded.casters += u32::from(caster);
                unneeded.mirrored += u32::from(any_mirror && mirror_selects(d.planar, d.mobility));
            }
            needed
        });
        // Each reflector shows its own view (a receiver without one, the probes alone).
        for d in draws.iter_mut().filter(|d| d.planar) {
            if let Some((_, m, _)) = planar_views.iter().find(|(_, m, _)| m.reflector == d.entity) {
                d.uniforms.planar_view = m.layer + 1;
            }
        }
        self.scene.upload(device, queue, assets, &mut draws);
        // Shadow maps only for lights that have something to cast a shadow.
        let maps_on = !planned.is_empty() && any_caster;
        let planned = if maps_on { planned } else { Vec::new() };
        let planned_draws: Vec<ViewDraws> = (0..planned.len())
            .map(|i| {
                let point = planned[i].point;
                let mut casters = ViewDraws::new(
                    &draws,
                    |d| point || casts(d.shadow_role),
                    |d| views.shadows.get(i).is_none_or(|s| views.shadow_needs(s, &d.bounds)),
                );
                casters.add_culled(unneeded.casters);
                casters
            })
            .collect();
        // A directional or spot map with no caster to draw is left out, its light given
        // no layer: an empty map is lit everywhere, as no lookup is. (A lamp's cube keeps
        // its empty faces: the others may hold casters.)
        let drawn = |v: &ShadowView, d: &ViewDraws| v.point || d.counts().submitted > 0;
        let lights: Vec<GpuLight> = lights
            .iter()
            .enumerate()
            .map(|(i, (l, g))| {
                let first = shadow_plan.get(i).and_then(|views| views.first());
                let layer = first
                    .filter(|v| {
                        let at = planned.iter().position(|p| p.layer == v.layer && p.point == v.point);
                        at.is_some_and(|k| drawn(&planned[k], &planned_draws[k]))
                    })
                    .map(|v| v.layer);
                GpuLight::new(l, g, layer)
            })
            .collect();
        // A lamp's face that looks at nothing the views see is not drawn: no lookup
        // lands on it (it keeps what it held, and is kept again if that is still right).
        // The views are grown by the lookups' reach past a receiver (normal offset,
        // kernel); the face's volume is the hull of its corners.
        let face_seen = |v: &ShadowView| {
            if culling.is_none() || !v.point {
                return true;
            }
            let margin = v.culling(settings.shadows.pcf_radius()).margin;
            let face = bounds::Frustum::from_view_proj(&v.view_proj);
            let corners = bounds::Frustum::corners_of(&v.view_proj);
            let in_scene = seen.as_ref().is_none_or(|(b, _)| face.intersects(&b.grown(margin)));
            in_scene && (views.camera.iter().chain(&views.mirrors)).any(|f| f.grown(margin).intersects_hull(&corners))
        };
        let (shadow_views, shadow_draws): (Vec<ShadowView>, Vec<ViewDraws>) = planned
            .into_iter()
            .zip(planned_draws)
            .filter(|(v, d)| drawn(v, d) && face_seen(v))
            .unzip();
        let mut camera_draws = ViewDraws::new(&draws, |_| true, |d| views.camera_sees(&d.bounds));
        camera_draws.add_culled(unneeded.all);
        // What each mirror's view submits: the draws its reflector's plane does not hide
        // from the camera, in its cropped view (planar views exist only with a camera).
        if let Some(camera) = camera {
            for (k, (i, m, _)) in planar_views.iter_mut().enumerate() {
                let plane = &reflectors[*i].plane;
                let in_view = |d: &DrawItem| {
                    PlanarReflectionPass::in_front(plane, camera.position, &d.bounds)
                        && views.mirrors.get(k).is_none_or(|f| f.intersects(&d.bounds))
                };
                m.draws = ViewDraws::new(&draws, |d| mirror_selects(d.planar, d.mobility), in_view);
                m.draws.add_culled(unneeded.mirrored);
            }
        }
        let frame = Self::frame_variant(settings, !probes.is_empty(), maps_on, !reflectors.is_empty());
        self.forward.prepare_variants(device, frame, &draws)?;
        Ok(FrameInputs {
            draws,
            unneeded: unneeded.all,
            camera_draws,
            shadow_draws,
            mirrors: planar_views.into_iter().map(|(_, m, _)| m).collect(),
            planar_layer_size,
            lights,
            shadow_views,
            variant: frame,
        })
    }

    /// The level's rooms and their openings, rebuilt when the static geometry or the
    /// probes changed (a switched door).
    pub fn room_graph(&mut self, world: &World, assets: &crate::assets::Assets) -> &rooms::RoomGraph {
        self.rooms.get(world, assets)
    }

    /// Step 1 of a frame: extracts what it draws, writes the camera's uniforms and
    /// finds the camera view's targets (of `size`, with the samples the settings ask
    /// for and the adapter takes). Returns them as the frame the later steps consume.
    pub(super) fn prepare(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        camera: &CameraView,
        size: (u32, u32),
    ) -> Result<PreparedFrame> {
        let settings = scene.settings;
        // The camera view's samples: the setting's, or the most the adapter takes below it.
        let samples = [4, 2, 1]
            .into_iter()
            .filter(|n| *n <= settings.msaa.max(1))
            .find(|n| *n == 1 || self.sample_counts.contains(n))
            .unwrap_or(1);
        if samples != settings.msaa && !self.warned_samples {
            self.warned_samples = true;
            log::warn!(
                "msaa {}: the adapter does not take it; drawing with {samples}",
                settings.msaa
            );
        }
        self.forward.set_samples(&gpu.device, samples)?;
        let inputs = self.extract(gpu, scene, Some((camera, size)))?;
        self.view.write(
            &gpu.queue,
            &FrameUniforms::new(camera.view_proj(), camera.position, settings, &inputs.lights),
        );
        Ok(PreparedFrame {
            inputs,
            // Handles of the kept targets and the camera's binding: the frame holds what
            // it draws into, the renderer keeps them for the next frame of this size.
            targets: self.targets.for_frame(&gpu.device, size, samples).clone(),
            view: self.view.clone(),
        })
    }
}

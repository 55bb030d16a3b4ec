//! Shader variants of the scene shader (`shaders/forward.wgsl`): which features one
//! pipeline contains. A variant is a [`VariantKey`] — the frame's features (what the
//! frame renders: LC reflections, correction, refraction, LC shadows, shadow maps with
//! their PCF kernel, planar reflection, the debug view) and the draw's material features
//! (textures, transmission, dispersion, double-sided, planar receiver, pinned probe).
//! Its output is the pipeline-overridable constants of `shaders/common/variant.wgsl`
//! ([`VariantKey::constants`]), same names: naga substitutes them when the pipeline is
//! created and the driver folds the branches on them away, so an off feature costs
//! nothing. Keys are normalised: a bit that cannot change the code of that pairing (a
//! planar receiver in a frame without a planar reflection, say) is cleared, so no two
//! pipelines hold the same code.

use crate::components::Material;
use crate::settings::DebugView;
use bitflags::bitflags;

bitflags! {
    /// What a frame (or a pass of it) renders. Names as in `shaders/common/variant.wgsl`.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub struct FrameFeatures: u32 {
        const LC_REFLECTIONS = 1 << 0;
        const LOCAL_CORRECTION = 1 << 1;
        const LC_REFRACTION = 1 << 2;
        const LC_SHADOWS = 1 << 3;
        const SHADOW_MAPS = 1 << 4;
        const PLANAR_REFLECTION = 1 << 5;
        /// Probe lookups sharpen with the distance to the room (`distance_roughness`).
        const DISTANCE_ROUGHNESS = 1 << 6;
        /// Overlapping probes share a surface by whether it faces their bake points
        /// (`lc.normal_blend`).
        const NORMAL_BLEND = 1 << 7;
    }
}

bitflags! {
    /// What a draw's material uses. Names as in `shaders/common/variant.wgsl`.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub struct MaterialFeatures: u32 {
        const BASE_COLOR_TEXTURE = 1 << 0;
        const NORMAL_TEXTURE = 1 << 1;
        const EMISSIVE_TEXTURE = 1 << 2;
        const TRANSMISSION = 1 << 3;
        const DISPERSION = 1 << 4;
        const DOUBLE_SIDED = 1 << 5;
        const PLANAR_RECEIVER = 1 << 6;
        const PINNED_PROBE = 1 << 7;
    }
}

impl MaterialFeatures {
    /// The features of `material` on a draw that is a planar reflector's surface
    /// (`planar_receiver`) and has a pinned probe in the atlas (`pinned`).
    pub fn of(material: &Material, planar_receiver: bool, pinned: bool) -> Self {
        let mut out = MaterialFeatures::empty();
        out.set(Self::BASE_COLOR_TEXTURE, material.base_color_texture.is_some());
        out.set(Self::NORMAL_TEXTURE, material.normal_texture.is_some());
        out.set(Self::EMISSIVE_TEXTURE, material.emissive_texture.is_some());
        out.set(Self::TRANSMISSION, material.transmission > 0.0);
        out.set(Self::DISPERSION, material.dispersion > 0.0);
        out.set(Self::DOUBLE_SIDED, material.double_sided);
        out.set(Self::PLANAR_RECEIVER, planar_receiver);
        out.set(Self::PINNED_PROBE, pinned);
        out
    }
}

/// The frame's half of a variant key: its features, PCF kernel and debug view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameVariant {
    pub features: FrameFeatures,
    /// PCF kernel radius in taps (edge 2r + 1); meaningful with shadow maps.
    pub pcf_radius: u32,
    pub debug_view: DebugView,
}

/// One pipeline's worth of scene-shader code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey {
    pub frame: FrameVariant,
    pub material: MaterialFeatures,
}

impl VariantKey {
    /// The key for a draw of `material` features in a `frame`, with the bits that make no
    /// difference to that pairing cleared.
    pub fn new(frame: FrameVariant, material: MaterialFeatures) -> Self {
        use FrameFeatures as F;
        use MaterialFeatures as M;
        let mut f = frame.features;
        let mut m = material;
        // Refraction is drawn only through transmissive materials; dispersion only bends it.
        if !m.contains(M::TRANSMISSION) {
            f.remove(F::LC_REFRACTION);
        }
        if !f.contains(F::LC_REFRACTION) {
            m.remove(M::TRANSMISSION | M::DISPERSION);
        }
        // The planar reflection shows only on its receiver.
        if !(f.contains(F::PLANAR_REFLECTION) && m.contains(M::PLANAR_RECEIVER)) {
            f.remove(F::PLANAR_REFLECTION);
            m.remove(M::PLANAR_RECEIVER);
        }
        // A pinned probe replaces the blend of radiance lookups (reflection, refraction).
        if !f.intersects(F::LC_REFLECTIONS | F::LC_REFRACTION) {
            m.remove(M::PINNED_PROBE);
        }
        if !f.intersects(F::LC_REFLECTIONS | F::LC_REFRACTION | F::LC_SHADOWS) {
            f.remove(F::LOCAL_CORRECTION | F::NORMAL_BLEND);
        }
        // The distance comes from the correction, and only radiance lookups use it.
        if !f.contains(F::LOCAL_CORRECTION) || !f.intersects(F::LC_REFLECTIONS | F::LC_REFRACTION) {
            f.remove(F::DISTANCE_ROUGHNESS);
        }
        let pcf_radius = if f.contains(F::SHADOW_MAPS) {
            frame.pcf_radius
        } else {
            0
        };
        VariantKey {
            frame: FrameVariant {
                features: f,
                pcf_radius,
                debug_view: frame.debug_view,
            },
            material: m,
        }
    }

    /// The key of the LC shadow bake's transmittance entry point, which reads only the
    /// base colour (and culls by sidedness).
    pub fn transmittance(material: MaterialFeatures) -> Self {
        VariantKey {
            frame: FrameVariant::default(),
            material: material & (MaterialFeatures::BASE_COLOR_TEXTURE | MaterialFeatures::DOUBLE_SIDED),
        }
    }

    pub fn double_sided(&self) -> bool {
        self.material.contains(MaterialFeatures::DOUBLE_SIDED)
    }

    /// The pipeline-overridable constants of this variant, every one of
    /// `shaders/common/variant.wgsl` (a missing one would fall back to its WGSL default).
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let on = |b: bool| if b { 1.0 } else { 0.0 };
        let f = self.frame.features;
        let mut out: Vec<(&'static str, f64)> = FrameFeatures::all()
            .iter_names()
            .map(|(name, bit)| (name, on(f.contains(bit))))
            .collect();
        out.extend(
            MaterialFeatures::all()
                .iter_names()
                .map(|(name, bit)| (name, on(self.material.contains(bit)))),
        );
        out.push(("PCF_RADIUS", self.frame.pcf_radius as f64));
        out.push(("DEBUG_VIEW", self.frame.debug_view.code() as f64));
        out
    }

    /// A short readable name for labels and logs, e.g. `LC_SHADOWS|SHADOW_MAPS pcf1 /
    /// BASE_COLOR_TEXTURE`.
    pub fn label(&self) -> String {
        let mut frame = names(self.frame.features.iter_names());
        if self.frame.pcf_radius > 0 {
            frame += &format!(" pcf{}", self.frame.pcf_radius);
        }
        if self.frame.debug_view != DebugView::None {
            frame += &format!(" debug={:?}", self.frame.debug_view);
        }
        format!("{frame} / {}", names(self.material.iter_names()))
    }
}

fn names<B>(flags: impl Iterator<Item = (&'static str, B)>) -> String {
    flags.map(|(n, _)| n).collect::<Vec<_>>().join("|")
}

/// The material features of every mesh entity of `world`, each pinned draw counted as
/// pinned (as when its probe is in the atlas): what the scene's draws can ask for.
pub fn world_material_features(world: &hecs::World) -> Vec<MaterialFeatures> {
    use crate::components::{MeshHandle, PinnedProbe, PlanarReflector};
    let mut out: Vec<MaterialFeatures> = world
        .query::<(&MeshHandle, &Material, Option<&PlanarReflector>, Option<&PinnedProbe>)>()
        .iter()
        .map(|(_, m, planar, pinned)| MaterialFeatures::of(m, planar.is_some(), pinned.is_some()))
        .collect();
    out.sort();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_bits_are_cleared() {
        let frame = FrameVariant {
            features: FrameFeatures::all() - FrameFeatures::SHADOW_MAPS,
            pcf_radius: 2,
            debug_view: DebugView::None,
        };
        let opaque = VariantKey::new(frame, MaterialFeatures::DISPERSION | MaterialFeatures::PINNED_PROBE);
        assert!(!opaque.frame.features.contains(FrameFeatures::LC_REFRACTION));
        assert!(!opaque.frame.features.contains(FrameFeatures::PLANAR_REFLECTION));
        assert!(!opaque.material.contains(MaterialFeatures::DISPERSION));
        assert!(opaque.material.contains(MaterialFeatures::PINNED_PROBE));
        assert_eq!(opaque.frame.pcf_radius, 0, "no shadow maps, no kernel");
        let glass = VariantKey::new(frame, MaterialFeatures::TRANSMISSION | MaterialFeatures::DISPERSION);
        assert!(glass.frame.features.contains(FrameFeatures::LC_REFRACTION));
        assert!(glass.material.contains(MaterialFeatures::DISPERSION));
        let unlit = VariantKey::new(FrameVariant::default(), MaterialFeatures::PINNED_PROBE);
        assert!(unlit.material.is_empty());
    }

    #[test]
    fn every_constant_is_named_once() {
        let key = VariantKey::new(FrameVariant::default(), MaterialFeatures::empty());
        let constants = key.constants();
        let mut names: Vec<&str> = constants.iter().map(|(n, _)| *n).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), constants.len());
        assert_eq!(names.len(), 8 + 8 + 2);
    }
}

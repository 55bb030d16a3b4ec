//! Settings whose values have names (`--set shadows.mode=pcf`, the editor's choices):
//! the [`Named`] trait, its names for each choice of `values.rs`, and
//! [`ReflectionPreset`], both reflection techniques named at once. Input: a name or a
//! value; output: the other.

use super::values::*;
use std::str::FromStr;

/// An enumeration whose values have names on the command line and in the UI.
pub trait Named: Copy + PartialEq + Sized + 'static {
    /// Every value's name; a value may have two (an alias), the first is its own.
    const NAMES: &'static [(&'static str, Self)];

    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .expect("every value is named")
    }

    fn parse_name(name: &str) -> std::result::Result<Self, String> {
        let name = name.trim().to_ascii_lowercase();
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::NAMES.iter().map(|(n, _)| *n).collect();
                format!("`{name}` is not one of {}", names.join(", "))
            })
    }
}

macro_rules! parse_by_name {
    ($($t:ty),*) => {$(
        impl FromStr for $t {
            type Err = String;
            fn from_str(name: &str) -> std::result::Result<Self, String> {
                <$t as Named>::parse_name(name)
            }
        }
    )*};
}
parse_by_name!(Tonemap, ShadowMode, PlanarMode, DebugView, ReflectionPreset);

impl Named for Tonemap {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("aces", Tonemap::Aces),
        ("reinhard", Tonemap::Reinhard),
        ("clamp", Tonemap::Clamp),
    ];
}

impl Named for ShadowMode {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("lc", ShadowMode::Lc),
        ("lc-only", ShadowMode::LcOnly),
        ("interior-maps", ShadowMode::InteriorMaps),
        ("shadowmap", ShadowMode::Shadowmap),
        ("none", ShadowMode::None),
    ];
}

impl Named for PlanarMode {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("off", PlanarMode::Off),
        ("dynamic", PlanarMode::Dynamic),
        ("all", PlanarMode::All),
    ];
}

impl Named for ProbeStorage {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("auto", ProbeStorage::Auto),
        ("packed", ProbeStorage::Packed),
        ("float16", ProbeStorage::Float16),
        ("bc6h", ProbeStorage::Bc6h),
    ];
}

impl Named for DebugView {
    /// `shaded` is the editor's word for the plain image.
    const NAMES: &'static [(&'static str, Self)] = &[
        ("none", DebugView::None),
        ("shaded", DebugView::None),
        ("lc-visibility", DebugView::LcVisibility),
        ("reflection", DebugView::Reflection),
        ("proxy-error", DebugView::ProxyError),
    ];
}

/// Both reflection techniques at once, for benchmarks: `reflections.mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReflectionPreset {
    /// Local cubemaps alone.
    Lc,
    /// Local cubemaps for the room, planar for dynamic objects (the default).
    LcPlanar,
    /// The classic technique: a planar view of everything, no cubemaps.
    PlanarAll,
}

impl Named for ReflectionPreset {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("lc", ReflectionPreset::Lc),
        ("lc+planar", ReflectionPreset::LcPlanar),
        ("planar-all", ReflectionPreset::PlanarAll),
    ];
}

impl ReflectionPreset {
    /// Sets both reflection techniques as the preset has them.
    pub fn apply(self, reflections: &mut ReflectionSettings) {
        (reflections.lc, reflections.planar) = self.parts();
    }

    pub(super) fn parts(self) -> (bool, PlanarMode) {
        match self {
            ReflectionPreset::Lc => (true, PlanarMode::Off),
            ReflectionPreset::LcPlanar => (true, PlanarMode::Dynamic),
            ReflectionPreset::PlanarAll => (false, PlanarMode::All),
        }
    }

    /// The preset `reflections` amounts to, if any.
    pub(super) fn of(reflections: &ReflectionSettings) -> Option<ReflectionPreset> {
        [
            ReflectionPreset::Lc,
            ReflectionPreset::LcPlanar,
            ReflectionPreset::PlanarAll,
        ]
        .into_iter()
        .find(|p| p.parts() == (reflections.lc, reflections.planar))
    }
}

/// The first name of each value of `T`, in order: the choices a UI offers.
pub fn choices<T: Named>() -> Vec<&'static str> {
    let mut out: Vec<(&'static str, T)> = Vec::new();
    for &(name, value) in T::NAMES {
        if !out.iter().any(|(_, v)| *v == value) {
            out.push((name, value));
        }
    }
    out.into_iter().map(|(n, _)| n).collect()
}

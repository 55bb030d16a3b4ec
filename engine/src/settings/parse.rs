//! Reading and checking setting values: `--set KEY=VALUE` overrides (`RenderSettings::set`,
//! `apply_overrides`), each row's parse and range check (`Setting::apply`, `check`, also
//! run on a scene file's `settings:` block), the help text and the HUD's number keys.
//! Input: key and value strings, or settings read by serde; output: the settings, or an
//! error naming the key.

use super::table::{Kind, Setting, DEPRECATED, SETTINGS};
use super::values::*;
use crate::error::{EngineError, Result};

fn bad(key: &str, message: String) -> EngineError {
    EngineError::Setting {
        key: key.to_string(),
        message,
    }
}

fn parse_f32(value: &str) -> std::result::Result<f32, String> {
    value
        .trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{value}` is not a finite number"))
}

fn parse_bool(value: &str) -> std::result::Result<bool, String> {
    match value.trim() {
        "true" | "on" | "1" => Ok(true),
        "false" | "off" | "0" => Ok(false),
        _ => Err(format!("`{value}` is not true/false")),
    }
}

/// The largest component of a colour setting (linear radiance of the ambient sky).
pub const MAX_RGB: f32 = 1000.0;

fn parse_rgb(value: &str) -> std::result::Result<[f32; 3], String> {
    let parts: Vec<&str> = value.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("`{value}` is not r,g,b"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_f32(p)?;
    }
    Ok(out)
}

impl Setting {
    /// The setting of `key`, if there is one.
    pub fn find(key: &str) -> Option<&'static Setting> {
        SETTINGS.iter().find(|s| s.key == key)
    }

    /// Parses `value` and writes it into `settings` if the setting allows it (else
    /// `settings` is left as it was).
    pub fn apply(&self, settings: &mut RenderSettings, value: &str) -> std::result::Result<(), String> {
        let mut next = *settings;
        match &self.kind {
            Kind::Bool { set, .. } => set(&mut next, parse_bool(value)?),
            Kind::Choice { set, .. } => set(&mut next, value)?,
            Kind::Number { set, .. } => set(&mut next, parse_f32(value)?),
            Kind::Whole { set, .. } => set(
                &mut next,
                value
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{value}` is not a whole number"))?,
            ),
            Kind::Rgb { set, .. } => set(&mut next, parse_rgb(value)?),
        }
        self.check(&next)?;
        *settings = next;
        Ok(())
    }

    /// Whether the value `settings` holds is one this setting allows: `apply` checks a
    /// `--set` through it, and a scene's `settings:` block (read by serde) too.
    pub fn check(&self, settings: &RenderSettings) -> std::result::Result<(), String> {
        match &self.kind {
            Kind::Bool { .. } | Kind::Choice { .. } => Ok(()),
            Kind::Number {
                range, above_min, get, ..
            } => {
                let v = get(settings);
                let low_ok = if *above_min {
                    v > *range.start()
                } else {
                    v >= *range.start()
                };
                if low_ok && v <= *range.end() {
                    return Ok(());
                }
                let low = if *above_min { ">" } else { ">=" };
                Err(format!("{v} must be {low} {} and <= {}", range.start(), range.end()))
            }
            Kind::Whole { valid, get, .. } => {
                let v = get(settings);
                if valid(v) {
                    Ok(())
                } else {
                    Err(format!("{v} is not {}", self.values()))
                }
            }
            Kind::Rgb { get, .. } => {
                let rgb = get(settings);
                if rgb.iter().all(|c| (0.0..=MAX_RGB).contains(c)) {
                    Ok(())
                } else {
                    Err(format!("{rgb:?} must have each component in [0, {MAX_RGB}]"))
                }
            }
        }
    }

    /// What the setting takes, for help texts.
    pub fn values(&self) -> String {
        match &self.kind {
            Kind::Choice { names, .. } => names().join(" | "),
            _ => self.values.to_string(),
        }
    }

    /// The current value as `--set` would write it.
    pub fn value(&self, settings: &RenderSettings) -> String {
        match &self.kind {
            Kind::Bool { get, .. } => get(settings).to_string(),
            Kind::Choice { get, .. } => get(settings).unwrap_or("-").to_string(),
            Kind::Number { get, .. } => format!("{}", get(settings)),
            Kind::Whole { get, .. } => get(settings).to_string(),
            Kind::Rgb { get, .. } => {
                let [r, g, b] = get(settings);
                format!("{r},{g},{b}")
            }
        }
    }
}

/// The `--set` help: every key with its values, default and meaning, one per line.
pub fn help() -> String {
    let defaults = RenderSettings::default();
    let mut out = String::new();
    for s in SETTINGS {
        out.push_str(&format!(
            "  {} = {} (default {}): {}\n",
            s.key,
            s.values(),
            s.value(&defaults),
            s.help
        ));
    }
    for d in DEPRECATED {
        out.push_str(&format!("  {} (deprecated: use {})\n", d.key, d.instead));
    }
    out
}

impl RenderSettings {
    /// Applies one `KEY=VALUE` override.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        if let Some(setting) = Setting::find(key) {
            return setting.apply(self, value).map_err(|e| bad(key, e));
        }
        if let Some(old) = DEPRECATED.iter().find(|d| d.key == key) {
            let on = parse_bool(value).map_err(|e| bad(key, e))?;
            log::warn!("setting `{key}` is deprecated: use {}", old.instead);
            (old.apply)(self, on);
            return Ok(());
        }
        let known: Vec<&str> = SETTINGS.iter().map(|s| s.key).collect();
        Err(bad(key, format!("unknown setting; known: {}", known.join(", "))))
    }

    /// Applies `KEY=VALUE` strings in order (as given on the command line).
    pub fn apply_overrides<S: AsRef<str>>(&mut self, overrides: &[S]) -> Result<()> {
        for o in overrides {
            let o = o.as_ref();
            let (k, v) = o
                .split_once('=')
                .ok_or_else(|| bad(o, "expected KEY=VALUE".to_string()))?;
            self.set(k.trim(), v)?;
        }
        Ok(())
    }

    /// The settings the play HUD shows, in the order of their number keys (1, 2, ...).
    pub fn hud_settings() -> impl Iterator<Item = &'static Setting> {
        SETTINGS.iter().filter(|s| s.shown.hud)
    }

    /// Number key `n` (1-based) of the HUD: flips its flag, or steps its choice (or its
    /// offered whole numbers) on.
    pub fn toggle_hud_setting(&mut self, n: usize) {
        let Some(setting) = Self::hud_settings().nth(n.wrapping_sub(1)) else {
            return;
        };
        match &setting.kind {
            Kind::Bool { get, set } => set(self, !get(self)),
            Kind::Choice { names, get, set } => {
                let names = names();
                let at = get(self).and_then(|n| names.iter().position(|x| *x == n));
                let next = names[at.map(|i| (i + 1) % names.len()).unwrap_or(0)];
                set(self, next).expect("a listed name parses");
            }
            Kind::Whole { offered, get, set, .. } if !offered.is_empty() => {
                let at = offered.iter().position(|v| *v == get(self));
                set(self, offered[at.map(|i| (i + 1) % offered.len()).unwrap_or(0)]);
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::named::choices;
    use super::*;

    #[test]
    fn every_setting_reads_back_what_it_writes_and_rejects_nonsense() {
        for s in SETTINGS {
            let mut settings = RenderSettings::default();
            let value = s.value(&settings);
            if value != "-" {
                s.apply(&mut settings, &value)
                    .unwrap_or_else(|e| panic!("{}={value}: {e}", s.key));
                assert_eq!(settings, RenderSettings::default(), "{}", s.key);
            }
            assert!(
                s.apply(&mut settings, "nonsense").is_err(),
                "{} accepts nonsense",
                s.key
            );
        }
    }

    /// The render scale's numbers: out of range, not a number or a zero target, each an
    /// error naming the key, and the settings left as they were.
    #[test]
    fn render_scale_values_out_of_range_are_errors_naming_the_setting() {
        for (key, value) in [
            ("render.scale", "0.1"),
            ("render.scale", "1.5"),
            ("render.scale", "NaN"),
            ("render.min_scale", "0"),
            ("render.target_ms", "0"),
            ("render.target_ms", "nan"),
            ("render.target_ms", "-5"),
        ] {
            let mut settings = RenderSettings::default();
            let err = settings.set(key, value).expect_err(&format!("{key}={value} was taken"));
            assert!(err.to_string().contains(key), "{key}={value}: {err}");
            assert_eq!(
                settings,
                RenderSettings::default(),
                "{key}={value} changed the settings"
            );
        }
        let mut settings = RenderSettings::default();
        settings.set("render.scale", "0.5").unwrap();
        settings.set("render.target_ms", "16.7").unwrap();
        assert_eq!((settings.render.scale, settings.render.target_ms), (0.5, 16.7));
    }

    #[test]
    fn deprecated_keys_map_onto_the_merged_ones() {
        let mut s = RenderSettings::default();
        s.set("shadows.lc", "false").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::InteriorMaps);
        s.set("shadows.map", "false").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::None);
        s.set("shadows.mode", "lc").unwrap();
        s.set("shadows.map", "off").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::LcOnly);
        let mut s = RenderSettings::default();
        s.set("lc.probes", "false").unwrap();
        assert!(!s.uses_probes(), "{s:?}");
        assert_eq!(s.shadows.mode, ShadowMode::InteriorMaps, "the shadow maps stay");
        s.set("lc.probes", "true").unwrap();
        assert!(s.reflections.lc && s.lc.refraction && s.shadows.lc_on());
    }

    #[test]
    fn hud_number_keys_switch_the_hud_rows() {
        let mut s = RenderSettings::default();
        let shadows = RenderSettings::hud_settings()
            .position(|x| x.key == "shadows.mode")
            .unwrap()
            + 1;
        let mut seen = vec![s.shadows.mode];
        for _ in 0..5 {
            s.toggle_hud_setting(shadows);
            seen.push(s.shadows.mode);
        }
        assert_eq!(seen.first(), seen.last(), "five modes cycle back");
        assert_eq!(seen.len() - 1, choices::<ShadowMode>().len());
        let reflections = RenderSettings::hud_settings()
            .position(|x| x.key == "reflections.lc")
            .unwrap()
            + 1;
        s.toggle_hud_setting(reflections);
        assert!(!s.reflections.lc);
    }

    /// The command-line manual lists every key, and the README's keys table the HUD's
    /// number keys, as many as the table has.
    #[test]
    fn the_docs_list_every_key() {
        let manual = include_str!("../../../docs/cli.md");
        for s in SETTINGS {
            assert!(
                manual.contains(&format!("`{}`", s.key)),
                "docs/cli.md lacks `{}`",
                s.key
            );
        }
        let readme = include_str!("../../../README.md");
        let hud_rows = RenderSettings::hud_settings().count();
        assert!(
            readme.contains(&format!("| 1 – {hud_rows} | the HUD's rows")),
            "README's number keys"
        );
    }

    #[test]
    fn choices_are_the_first_name_of_each_value() {
        assert_eq!(
            choices::<DebugView>(),
            ["none", "lc-visibility", "reflection", "proxy-error"]
        );
        assert_eq!("shaded".parse::<DebugView>(), Ok(DebugView::None));
    }
}

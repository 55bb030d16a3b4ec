//! Render scale: the 3D view drawn at a fraction of the output's size and scaled up by
//! tone mapping (the HUD stays at the output's resolution), and the dynamic mode that
//! moves the fraction to hold a frame-time target, as mobile engines render below the
//! display's resolution.
//!
//! Inputs: the output's size, the `render.*` settings (`scale`: the fixed fraction, or
//! the top of the dynamic range; `min_scale`, `dynamic`, `target_ms`) and, in dynamic
//! mode, each frame's time. Outputs: [`render_size`], and [`DynamicScale`]'s fraction for
//! the next frame.
//!
//! The dynamic mode decides on the median of [`WINDOW`] frames (a stall or a re-bake
//! does not move it), on a grid of [`STEP`], and takes a cost model that charges every
//! millisecond to pixels (time as the square of the scale). Shrinking from a frame over
//! the target, that model is optimistic, so the scale comes down in steps from above;
//! growing, it is pessimistic, and the scale grows only when the model says the larger
//! frame would still be within [`GROW_BELOW`] of the target. A frame that overshot would
//! need a time above [`SHRINK_ABOVE`] to shrink again, which the growth rule leaves no
//! room for, so the scale settles instead of pumping.

use crate::settings::RenderScaleSettings;

/// A view's size for an output of `size` at `scale` (the frame's `render.scale`, a
/// mirror's `resolution_scale`): each side rounded, at least one pixel.
pub fn render_size(size: (u32, u32), scale: f32) -> (u32, u32) {
    let side = |n: u32| ((n as f32 * scale).round() as u32).max(1);
    (side(size.0), side(size.1))
}

/// The grid the dynamic scale moves on.
pub const STEP: f32 = 0.05;
/// Frames whose median time one decision takes.
pub const WINDOW: usize = 12;
/// A window's median above this share of the target shrinks the scale.
pub const SHRINK_ABOVE: f32 = 1.05;
/// The scale grows only when the cost model puts the larger frame below this share of
/// the target.
pub const GROW_BELOW: f32 = 0.9;
/// The most the scale moves in one decision.
pub const MAX_MOVE: f32 = 0.15;

/// The dynamic scale's state between frames.
#[derive(Clone, Debug)]
pub struct DynamicScale {
    scale: f32,
    window: Vec<f32>,
    grow_below: f32,
}

impl DynamicScale {
    /// Starts at the top of the range (`render.scale`).
    pub fn new(settings: &RenderScaleSettings) -> Self {
        Self::with_growth_margin(settings, GROW_BELOW)
    }

    /// A controller that grows while the model puts the larger frame below `grow_below`
    /// of the target (1: no margin; tests show what that does).
    pub fn with_growth_margin(settings: &RenderScaleSettings, grow_below: f32) -> Self {
        DynamicScale {
            scale: settings.scale,
            window: Vec::with_capacity(WINDOW),
            grow_below,
        }
    }

    /// The fraction the next frame is drawn at.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// Takes the time of a frame drawn at [`Self::scale`] and returns the scale for the
    /// next: `render.scale` itself when the mode is off.
    pub fn update(&mut self, frame_ms: f32, settings: &RenderScaleSettings) -> f32 {
        let (lo, hi) = (settings.min_scale.min(settings.scale), settings.scale);
        if !settings.dynamic {
            self.scale = hi;
            self.window.clear();
            return self.scale;
        }
        self.scale = self.scale.clamp(lo, hi);
        if frame_ms.is_finite() && frame_ms > 0.0 {
            self.window.push(frame_ms);
        }
        if self.window.len() < WINDOW {
            return self.scale;
        }
        self.window.sort_by(f32::total_cmp);
        let ms = self.window[WINDOW / 2];
        self.window.clear();
        let target = settings.target_ms;
        let model = |s: f32| ms * (s / self.scale).powi(2);
        let next = if ms > target * SHRINK_ABOVE {
            // The grid point at or below what the model says would take the target.
            let wanted = self.scale * (target / ms).sqrt();
            let floor = (wanted / STEP).floor() * STEP;
            floor.max(self.scale - MAX_MOVE).min(self.scale - STEP)
        } else {
            // The largest grid step up the model keeps below the margin, if any.
            let mut s = self.scale;
            while s + STEP <= (self.scale + MAX_MOVE + 1e-4).min(hi + 1e-4)
                && model(s + STEP) < target * self.grow_below
            {
                s += STEP;
            }
            s
        };
        self.scale = ((next / STEP).round() * STEP).clamp(lo, hi);
        self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dynamic(target_ms: f32) -> RenderScaleSettings {
        RenderScaleSettings {
            scale: 1.0,
            dynamic: true,
            min_scale: 0.25,
            target_ms,
        }
    }

    /// Runs `frames` frames of a GPU whose frame takes `fixed + pixels * scale²` ms with
    /// a noise of ±`noise` (a fixed pseudo-random sequence); returns the scale of each.
    fn run(
        controller: &mut DynamicScale,
        settings: &RenderScaleSettings,
        cost: (f32, f32),
        noise: f32,
        frames: usize,
    ) -> Vec<f32> {
        let mut seed = 12345u32;
        (0..frames)
            .map(|_| {
                seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
                let jitter = (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0;
                let s = controller.scale();
                let ms = (cost.0 + cost.1 * s * s) * (1.0 + noise * jitter);
                controller.update(ms, settings);
                s
            })
            .collect()
    }

    /// How many times the scale turned from going down to going up or back.
    fn reversals(scales: &[f32]) -> usize {
        let moves: Vec<f32> = scales
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| d.abs() > 1e-6)
            .collect();
        moves.windows(2).filter(|m| m[0].signum() != m[1].signum()).count()
    }

    #[test]
    fn render_sizes_round_each_side_and_keep_a_pixel() {
        assert_eq!(render_size((1280, 720), 1.0), (1280, 720));
        assert_eq!(render_size((1280, 720), 0.5), (640, 360));
        assert_eq!(render_size((1082, 2402), 0.75), (812, 1802));
        assert_eq!(render_size((3, 1), 0.25), (1, 1));
    }

    #[test]
    fn the_scale_settles_below_the_target_without_pumping() {
        // Frames of 10 ms fixed + 40 ms of pixels at full scale, against targets the
        // full frame misses by far and by a little; 5% noise.
        for target in [20.0, 30.0, 45.0] {
            let settings = dynamic(target);
            let mut controller = DynamicScale::new(&settings);
            let scales = run(&mut controller, &settings, (10.0, 40.0), 0.05, 600);
            let last = *scales.last().unwrap();
            let settled = &scales[300..];
            eprintln!(
                "target {target} ms: scale {last:.2} ({:.1} ms), reversals {}",
                10.0 + 40.0 * last * last,
                reversals(&scales)
            );
            assert!(
                settled.iter().all(|s| *s == last),
                "target {target}: still moving after 300 frames"
            );
            assert!(
                10.0 + 40.0 * last * last <= target * SHRINK_ABOVE,
                "target {target}: settled over it at {last}"
            );
            assert!(reversals(&scales) <= 1, "target {target}: pumped {scales:?}");
            // Not needlessly low: one step up would miss the target's margin.
            let up = last + STEP;
            assert!(
                last == 1.0 || 10.0 + 40.0 * up * up > target * 0.8,
                "target {target}: settled low at {last}"
            );
        }
    }

    /// Without the growth margin, a scale just under the target grows into frames over it
    /// and shrinks back, over and over (the check can fail).
    #[test]
    fn without_the_margin_it_pumps() {
        let settings = dynamic(30.0);
        let mut controller = DynamicScale::with_growth_margin(&settings, 1.2);
        let scales = run(&mut controller, &settings, (10.0, 40.0), 0.05, 600);
        assert!(reversals(&scales) > 4, "{} reversals", reversals(&scales));
    }

    #[test]
    fn off_it_is_the_setting_and_on_it_stays_in_its_range() {
        let mut settings = dynamic(1.0);
        settings.dynamic = false;
        settings.scale = 0.75;
        let mut controller = DynamicScale::new(&settings);
        assert_eq!(controller.update(500.0, &settings), 0.75);
        // An unreachable target: down to the bottom of the range, and no lower.
        settings.dynamic = true;
        settings.min_scale = 0.5;
        let scales = run(&mut controller, &settings, (10.0, 40.0), 0.0, 200);
        assert_eq!(*scales.last().unwrap(), 0.5);
        assert!(scales.windows(2).all(|w| w[1] <= w[0]), "straight down: {scales:?}");
        // A generous one: up to the top, and no higher.
        settings.target_ms = 1000.0;
        let scales = run(&mut controller, &settings, (10.0, 40.0), 0.0, 200);
        assert_eq!(*scales.last().unwrap(), 0.75);
    }
}

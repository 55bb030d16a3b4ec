//! The page's input turned into the play session's: keys by their physical code
//! (`KeyboardEvent.code`, onto winit's `KeyCode` by `game::play::session::key_from_code`, so
//! every key native play reads works here too), mouse look under pointer lock (a click
//! on the canvas takes it, Esc gives it back), and on touch screens a virtual stick on
//! the left half (walks: its direction presses W/A/S/D), a drag on the right half
//! (looks), the `#lc-jump` button (Space) and the `#lc-action` button (E: the switch
//! within reach). Listeners record into a queue that [`Input::apply`] drains once a
//! frame; [`Input::shell_input`] says which input the HUD's words are for (touch on a
//! coarse pointer or after a touch) and where the stick is drawn.

use anyhow::Result;
use game::play::session::{key_from_code, InputMode, PlaySession, ShellAction, ShellInput, StickView};
use glam::Vec2;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use winit::keyboard::KeyCode;

/// Pixels from the stick's first touch before it walks.
const STICK_DEAD_ZONE: f32 = 12.0;
/// A look drag turns this many times faster than the mouse (a finger moves less).
const TOUCH_LOOK_GAIN: f32 = 2.0;
/// The drawn stick's ring, in CSS pixels: the knob stops at its edge.
const STICK_RADIUS: f32 = 56.0;

#[derive(Default)]
struct State {
    /// Key events since the last frame: the code, pressed, auto-repeated.
    keys: Vec<(KeyCode, bool, bool)>,
    look: Vec2,
    /// The stick touch: its id, where it started and where it is.
    stick: Option<(i32, Vec2, Vec2)>,
    /// Keys the stick holds down now.
    stick_keys: Vec<KeyCode>,
    look_touch: Option<(i32, Vec2)>,
    pointer_locked: bool,
    /// A touch has been seen: this is a touch screen.
    touched: bool,
    /// The page's pointer is coarse (a finger), before any touch.
    coarse: bool,
    /// The action button was tapped since the last frame.
    action: bool,
}

pub struct Input {
    state: Rc<RefCell<State>>,
    canvas: web_sys::HtmlCanvasElement,
}

fn listen<E: JsCast + 'static>(target: &web_sys::EventTarget, kind: &str, mut f: impl FnMut(E) + 'static) {
    let closure = Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
        if let Ok(e) = e.dyn_into::<E>() {
            f(e);
        }
    });
    let options = web_sys::AddEventListenerOptions::new();
    options.set_passive(false);
    let _ = target.add_event_listener_with_callback_and_add_event_listener_options(
        kind,
        closure.as_ref().unchecked_ref(),
        &options,
    );
    // The listeners live as long as the page.
    closure.forget();
}

impl Input {
    pub fn install(canvas: &web_sys::HtmlCanvasElement) -> Result<Input> {
        let state = Rc::new(RefCell::new(State {
            coarse: crate::page::coarse_pointer(),
            ..State::default()
        }));
        let window = crate::page::window()?;
        let document = window.document().ok_or_else(|| anyhow::anyhow!("no document"))?;

        let s = state.clone();
        listen(&window, "keydown", move |e: web_sys::KeyboardEvent| {
            if let Some(k) = key_from_code(&e.code()) {
                s.borrow_mut().keys.push((k, true, e.repeat()));
                // Esc must still leave pointer lock, as the browser does it.
                if k != KeyCode::Escape {
                    e.prevent_default();
                }
            }
        });
        let s = state.clone();
        listen(&window, "keyup", move |e: web_sys::KeyboardEvent| {
            if let Some(k) = key_from_code(&e.code()) {
                s.borrow_mut().keys.push((k, false, false));
            }
        });

        let c = canvas.clone();
        listen(canvas, "mousedown", move |_: web_sys::MouseEvent| {
            c.request_pointer_lock();
        });
        let s = state.clone();
        let d = document.clone();
        listen(&document, "pointerlockchange", move |_: web_sys::Event| {
            s.borrow_mut().pointer_locked = d.pointer_lock_element().is_some();
        });
        let s = state.clone();
        listen(&document, "mousemove", move |e: web_sys::MouseEvent| {
            let mut s = s.borrow_mut();
            if s.pointer_locked {
                s.look += Vec2::new(e.movement_x() as f32, e.movement_y() as f32);
            }
        });

        // Touch: the left half walks (a stick from the first touch), the right half looks.
        let width = {
            let c = canvas.clone();
            move || c.client_width().max(1) as f32
        };
        let point = |t: &web_sys::Touch| Vec2::new(t.client_x() as f32, t.client_y() as f32);
        let s = state.clone();
        let w = width.clone();
        listen(canvas, "touchstart", move |e: web_sys::TouchEvent| {
            e.prevent_default();
            let mut s = s.borrow_mut();
            s.touched = true;
            let touches = e.changed_touches();
            for i in 0..touches.length() {
                let Some(t) = touches.get(i) else { continue };
                let p = point(&t);
                if p.x < w() * 0.5 {
                    if s.stick.is_none() {
                        s.stick = Some((t.identifier(), p, p));
                    }
                } else if s.look_touch.is_none() {
                    s.look_touch = Some((t.identifier(), p));
                }
            }
        });
        let s = state.clone();
        listen(canvas, "touchmove", move |e: web_sys::TouchEvent| {
            e.prevent_default();
            let mut s = s.borrow_mut();
            let touches = e.changed_touches();
            for i in 0..touches.length() {
                let Some(t) = touches.get(i) else { continue };
                let p = point(&t);
                if let Some((id, start, _)) = s.stick {
                    if id == t.identifier() {
                        s.stick = Some((id, start, p));
                    }
                }
                if let Some((id, last)) = s.look_touch {
                    if id == t.identifier() {
                        s.look += (p - last) * TOUCH_LOOK_GAIN;
                        s.look_touch = Some((id, p));
                    }
                }
            }
        });
        for kind in ["touchend", "touchcancel"] {
            let s = state.clone();
            listen(canvas, kind, move |e: web_sys::TouchEvent| {
                let mut s = s.borrow_mut();
                let touches = e.changed_touches();
                for i in 0..touches.length() {
                    let Some(t) = touches.get(i) else { continue };
                    if s.stick.is_some_and(|(id, _, _)| id == t.identifier()) {
                        s.stick = None;
                    }
                    if s.look_touch.is_some_and(|(id, _)| id == t.identifier()) {
                        s.look_touch = None;
                    }
                }
            });
        }
        if let Some(jump) = document.get_element_by_id("lc-jump") {
            let s = state.clone();
            listen(&jump, "touchstart", move |e: web_sys::TouchEvent| {
                e.prevent_default();
                s.borrow_mut().keys.push((KeyCode::Space, true, false));
            });
            let s = state.clone();
            listen(&jump, "touchend", move |_: web_sys::TouchEvent| {
                s.borrow_mut().keys.push((KeyCode::Space, false, false));
            });
            let s = state.clone();
            listen(&jump, "click", move |_: web_sys::MouseEvent| {
                let mut s = s.borrow_mut();
                s.keys.push((KeyCode::Space, true, false));
                s.keys.push((KeyCode::Space, false, false));
            });
        }
        if let Some(action) = document.get_element_by_id("lc-action") {
            let s = state.clone();
            listen(&action, "touchstart", move |e: web_sys::TouchEvent| {
                e.prevent_default();
                s.borrow_mut().action = true;
            });
            let s = state.clone();
            listen(&action, "click", move |_: web_sys::MouseEvent| {
                s.borrow_mut().action = true;
            });
        }
        Ok(Input {
            state,
            canvas: canvas.clone(),
        })
    }

    /// Feeds this frame's input to the session; returns what the keys ask of the page.
    pub fn apply(&mut self, session: &mut PlaySession) -> Vec<ShellAction> {
        let mut s = self.state.borrow_mut();
        let actions = std::mem::take(&mut s.keys)
            .into_iter()
            .map(|(k, pressed, repeat)| session.key(k, pressed, repeat))
            .filter(|a| *a != ShellAction::None)
            .collect();
        if std::mem::take(&mut s.action) {
            session.use_switch();
        }
        let controller = &mut session.player.controller;
        // The stick's direction holds the matching movement keys.
        let wanted: Vec<KeyCode> = match s.stick {
            Some((_, start, now)) => {
                let d = now - start;
                let mut keys = Vec::new();
                if d.length() > STICK_DEAD_ZONE {
                    let n = d.normalize();
                    if n.y < -0.38 {
                        keys.push(KeyCode::KeyW);
                    }
                    if n.y > 0.38 {
                        keys.push(KeyCode::KeyS);
                    }
                    if n.x < -0.38 {
                        keys.push(KeyCode::KeyA);
                    }
                    if n.x > 0.38 {
                        keys.push(KeyCode::KeyD);
                    }
                }
                keys
            }
            None => Vec::new(),
        };
        for k in &s.stick_keys {
            if !wanted.contains(k) {
                controller.key(*k, false);
            }
        }
        for k in &wanted {
            controller.key(*k, true);
        }
        s.stick_keys = wanted;
        // Motion reaches this queue only under pointer lock or from a look drag, so the
        // controller always takes it as looking.
        controller.mouse_look = true;
        controller.mouse_motion(std::mem::take(&mut s.look));
        actions
    }

    /// The input as the HUD words it: touch on a coarse pointer or once a touch came
    /// (then dragging looks, so nothing says "click to look around"), with the stick
    /// where it is drawn: under the thumb, or at rest low on the left, where a thumb
    /// should go.
    pub fn shell_input(&self) -> ShellInput {
        let s = self.state.borrow();
        let mode = if s.touched || s.coarse {
            InputMode::Touch
        } else {
            InputMode::Keyboard
        };
        let (w, h) = (
            self.canvas.client_width().max(1) as f32,
            self.canvas.client_height().max(1) as f32,
        );
        let stick = (mode == InputMode::Touch).then(|| match s.stick {
            Some((_, start, now)) => StickView {
                centre: start.into(),
                knob: (start + (now - start).clamp_length_max(STICK_RADIUS)).into(),
                radius: STICK_RADIUS,
                held: true,
            },
            None => {
                let rest = Vec2::new((0.2 * w).min(140.0), h - (0.22 * h).min(170.0));
                StickView {
                    centre: rest.into(),
                    knob: rest.into(),
                    radius: STICK_RADIUS,
                    held: false,
                }
            }
        });
        ShellInput {
            grabbed: s.pointer_locked || mode == InputMode::Touch,
            mode,
            stick,
        }
    }
}

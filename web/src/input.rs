//! The page's input turned into the play session's: keys by their physical code
//! (`KeyboardEvent.code`, onto winit's `KeyCode` by `game::play::session::key_from_code`, so
//! every key native play reads works here too), mouse look under pointer lock (a click
//! on the canvas takes it, Esc gives it back), and on touch screens a virtual stick on
//! the left half (walks: its direction presses W/A/S/D), a drag on the right half
//! (looks) and the `#lc-jump` button (Space). Listeners record into a queue that
//! [`Input::apply`] drains once a frame.

use anyhow::Result;
use game::play::session::{key_from_code, PlaySession, ShellAction};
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
}

pub struct Input {
    state: Rc<RefCell<State>>,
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
        let state = Rc::new(RefCell::new(State::default()));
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
        Ok(Input { state })
    }

    /// Feeds this frame's input to the session; returns what the keys ask of the page.
    pub fn apply(&mut self, session: &mut PlaySession) -> Vec<ShellAction> {
        let mut s = self.state.borrow_mut();
        let actions = std::mem::take(&mut s.keys)
            .into_iter()
            .map(|(k, pressed, repeat)| session.key(k, pressed, repeat))
            .filter(|a| *a != ShellAction::None)
            .collect();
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

    /// Whether moving looks around now: under pointer lock, or on a touch screen (a
    /// drag on the right half), so the HUD does not say "click to look around".
    pub fn looking(&self) -> bool {
        let s = self.state.borrow();
        s.pointer_locked || s.touched
    }
}

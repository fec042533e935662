//! The keyboard: the labelling keys ([`LABEL_KEYS`]), undo and redo, frame steps, play/pause
//! and quit, taken out of the frame's input before any widget sees them.

use eframe::egui;
use egui::{Key, Modifiers};

use crate::session::{Foot, GaitEvent};

/// The labelling keys, as the window shows them.
pub const KEY_HELP: &str = "Q left heel strike · W left toe off · O right heel strike · P right toe off · \
Del remove nearest · Ctrl+Z undo · Ctrl+Shift+Z / Ctrl+Y redo · Left/Right arrow step a frame (Shift: 10) · \
Alt+Left/Right move the nearest label a frame · Space play/pause · Ctrl+Q quit · \
drag a mark to move it (solid mark: heel strike, dashed: toe off)";

/// The keyboard help (F1 or ?): key, what it does.
pub const HELP_ROWS: &[(&str, &str)] = &[
    (
        "Q / W",
        "left heel strike / left toe off at the current frame",
    ),
    (
        "O / P",
        "right heel strike / right toe off at the current frame",
    ),
    (
        "Del, Backspace",
        "remove the label nearest to the current time",
    ),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z, Ctrl+Y", "redo"),
    ("Left / Right", "one frame back / forward (with Shift: 10)"),
    (
        "Alt+Left / Alt+Right",
        "move the label nearest to the current time one frame back / forward (the time follows it)",
    ),
    ("Space", "play / pause"),
    ("F1, ?", "this help (Esc closes it)"),
    ("Ctrl+Q", "quit (asks first when labels are not saved)"),
    (
        "drag a mark",
        "move a label on the track (solid: heel strike, dashed: toe off)",
    ),
    ("click, drag the track", "move in time"),
    ("click the plot", "move in time to the clicked instant"),
    (
        "plot: Ctrl + wheel",
        "zoom in time at the pointer (the y axis follows the curves shown)",
    ),
    (
        "plot: wheel, drag",
        "move in time; right-drag a box: zoom to its span; \"Reset view\": the whole trial",
    ),
    (
        "3D view: left drag",
        "orbit; right or middle drag, or Shift + left drag: pan",
    ),
    (
        "3D view: wheel",
        "zoom; double-click: the first view (also \"reset view\")",
    ),
];

/// The labelling keys: key → (event, foot).
pub const LABEL_KEYS: [(Key, GaitEvent, Foot); 4] = [
    (Key::Q, GaitEvent::HeelStrike, Foot::Left),
    (Key::W, GaitEvent::ToeOff, Foot::Left),
    (Key::O, GaitEvent::HeelStrike, Foot::Right),
    (Key::P, GaitEvent::ToeOff, Foot::Right),
];

/// The window's keyboard: labelling, undo/redo, frame steps, play/pause, in the order the keys
/// were pressed (a slow frame can carry several). The keys are taken out of the frame's input
/// before any widget sees them (so a focused slider does not also move). None while a text
/// field has the focus or `blocked` (a dialog or the quit question is open: the keys are
/// theirs).
pub fn take_actions(ctx: &egui::Context, blocked: bool) -> Vec<KeyAction> {
    if ctx.text_edit_focused() || blocked {
        return Vec::new();
    }
    ctx.input_mut(|i| {
        let mut actions = Vec::new();
        i.events.retain(|e| match e {
            egui::Event::Key {
                key,
                pressed: true,
                modifiers,
                ..
            } => match KeyAction::of(*key, *modifiers) {
                Some(a) => {
                    actions.push(a);
                    false
                }
                None => true,
            },
            _ => true,
        });
        actions
    })
}

/// What a key press does in the window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyAction {
    Label(GaitEvent, Foot),
    RemoveNearest,
    Undo,
    Redo,
    Step(i64),
    /// Move the nearest label by this many frames.
    Nudge(i64),
    PlayPause,
    Quit,
    Help,
}

impl KeyAction {
    fn of(key: Key, m: Modifiers) -> Option<KeyAction> {
        if m.command || m.ctrl {
            return match key {
                Key::Z if m.shift => Some(KeyAction::Redo),
                Key::Y => Some(KeyAction::Redo),
                Key::Z => Some(KeyAction::Undo),
                Key::Q => Some(KeyAction::Quit),
                _ => None,
            };
        }
        if m.alt {
            return match key {
                Key::ArrowLeft => Some(KeyAction::Nudge(-1)),
                Key::ArrowRight => Some(KeyAction::Nudge(1)),
                _ => None,
            };
        }
        if m.mac_cmd {
            return None;
        }
        // "?" is Shift + "/" on most layouts.
        if key == Key::Slash && m.shift {
            return Some(KeyAction::Help);
        }
        let step = if m.shift { 10 } else { 1 };
        match key {
            Key::F1 | Key::Questionmark => Some(KeyAction::Help),
            Key::ArrowLeft => Some(KeyAction::Step(-step)),
            Key::ArrowRight => Some(KeyAction::Step(step)),
            Key::Delete | Key::Backspace => Some(KeyAction::RemoveNearest),
            Key::Space => Some(KeyAction::PlayPause),
            _ => LABEL_KEYS
                .iter()
                .find(|(k, _, _)| *k == key)
                .map(|&(_, e, s)| KeyAction::Label(e, s)),
        }
    }
}

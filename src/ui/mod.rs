//! The desktop application (feature `gui`): eframe with the wgpu renderer.
//!
//! The window always calls the real core: it opens trials with [`crate::io`], and shows what the
//! readers produced. Errors are shown in the window; nothing here panics on user data.
//!
//! Hand labelling: the keys in [`KEY_HELP`] put a heel strike or a toe off of one foot at the
//! current frame; the labels are drawn on the label track under the time slider (one row per
//! foot, drag a mark to move it) and as lines on the GRF plot. Every change is saved at once in
//! the trial's session file ([`crate::session`]); the session is read again with the trial.
//!
//! Persisted through eframe's storage: the recent files and the view settings ([`Settings`]).
//!
//! Where to look (each panel owns its state and reads or changes only [`state::Shared`]; the
//! files name each other without a cycle, `tests/layers.rs`):
//! - [`state`]: what the panels share (the trial on screen and its analysis, the subject's
//!   values, the time, the settings) and what changes it;
//! - [`app`]: the app, which holds the shared state and the panels, opens trials and does
//!   what a chosen file is for; [`window`]: one frame of the window, panel by panel, and the menu;
//! - [`plots`]: the curves under the 3D view and their export;
//! - [`keys`]: the keyboard; [`labelling`]: what the labelling keys and menus do, the labels
//!   panel and the quit question;
//! - [`files`]: reading trials, the file dialogs; [`frame_stats`]: `--frame-stats N`;
//! - [`trial_panel`], [`markerset_panel`], [`detectors`], [`adaptation`]: the side panels;
//! - [`timeline_panel`] over [`timeline`] (the tracks); [`view_panel`] over [`scene`] and
//!   [`viewport`] (the 3D scene and its widget); [`labels`]: the hand labels and their session
//!   file.

pub mod adaptation;
pub mod app;
pub mod c3d_events;
pub mod decimate;
pub mod detectors;
pub mod dialog;
pub mod facts;
pub mod files;
pub mod frame_stats;
pub mod keys;
pub mod labelling;
pub mod labels;
pub mod markerset_panel;
pub mod plate_contacts;
pub mod plots;
pub mod scene;
pub mod state;
pub mod timeline;
pub mod timeline_panel;
pub mod trial_panel;
pub mod view_panel;
pub mod viewport;
pub mod window;

use std::path::PathBuf;

use eframe::egui;

pub use app::App;
pub use frame_stats::{process_cpu_s, FrameStats};
pub use keys::{KEY_HELP, LABEL_KEYS};
pub use plots::{adapted_colour, PlotChoice, Series, SeriesKind};
pub use state::{Loaded, Settings, Shared, SubjectPanel, Tool, WindowOptions};

/// eframe's application id: names the storage directory (`~/.local/share/locoproof/`).
pub const APP_ID: &str = "locoproof";
/// How many files File ▸ Open Recent remembers.
pub const MAX_RECENT: usize = 10;

/// Depth bits eframe gives egui's pass, so that the 3D view can draw into it.
const HOST_DEPTH_BITS: u8 = 24;

/// Opens the window. For screenshots and demonstrations, three environment variables set what it
/// opens on: `LOCOPROOF_START_S` (the time, s, on the file's clock), `LOCOPROOF_PLOT` (a plot's
/// name with `-` for spaces: `knee-moment`) and `LOCOPROOF_PANEL` (`trial`, `markerset`,
/// `detectors`, `adaptation`).
pub fn run(file: Option<PathBuf>, window: WindowOptions) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("locoproof")
            .with_app_id(APP_ID)
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        // A depth buffer in egui's pass lets the 3D view draw straight into it (see
        // `viewport`), single-sampled: on a software renderer that is the cheap path.
        depth_buffer: HOST_DEPTH_BITS,
        ..Default::default()
    };
    // For screenshots of a given instant and plot (README, "Without a display").
    let start_s = std::env::var("LOCOPROOF_START_S")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|t| t.is_finite());
    // The command line offers the panels it knows; the marker-set panel also opens this way.
    let panel = std::env::var("LOCOPROOF_PANEL")
        .ok()
        .and_then(|v| Tool::parse(&v));
    let plot = std::env::var("LOCOPROOF_PLOT")
        .ok()
        .and_then(|v| PlotChoice::parse(&v));
    // Several plots stacked, top to bottom: `LOCOPROOF_PLOTS=vertical-GRF,knee-angle,knee-moment`.
    let stack: Option<Vec<String>> = std::env::var("LOCOPROOF_PLOTS")
        .ok()
        .map(|v| v.split(',').map(str::to_string).collect());
    eframe::run_native(
        APP_ID,
        options,
        Box::new(move |cc| {
            let mut app = App::from_storage(cc.storage, file, eframe::storage_dir(APP_ID));
            app.tool = window.panel;
            app.view.msaa = window.msaa;
            app.view.host_depth = eframe::egui_wgpu::depth_format_from_bits(HOST_DEPTH_BITS, 0);
            app.frame_stats = window.frame_stats.map(FrameStats::new);
            for (p, v) in window.adapt {
                app.adaptation.set(p, v);
            }
            if let Some(p) = panel {
                app.tool = p;
            }
            if let Some(t) = start_s {
                app.shared.time_s = t;
            }
            if let Some(p) = plot {
                app.plots.choice = p;
            }
            if let Some(names) = &stack {
                app.plots.set_stack(names);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// `n` and a noun in the number `n` asks for: "1 hand label", "2 hand labels", "0 events".
/// `many` is the plural when it is not the singular with an `s`.
pub fn count(n: usize, one: &str, many: Option<&str>) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        match many {
            Some(m) => format!("{n} {m}"),
            None => format!("{n} {one}s"),
        }
    }
}

/// Text from the core (checks' bounds, refusals, notes) with the characters the window's
/// proportional font cannot draw written in ones it can (`→` as `->`, `∝` as `~` …), so that
/// nothing shows as a box.
pub fn plain(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '→' => out.push_str("->"),
            '←' => out.push_str("<-"),
            '∝' => out.push('~'),
            '′' => out.push('\''),
            '″' => out.push('"'),
            '✓' => out.push_str("ok"),
            '✗' => out.push('x'),
            '─' => out.push('-'),
            '▸' => out.push('>'),
            '⁻' => out.push('-'),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    /// Every character the window writes in its proportional font is one the font has (a
    /// missing one is a box on screen, and a panic under egui_kittest); `plain` replaces the
    /// ones it lacks.
    #[test]
    fn the_proportional_font_draws_what_the_window_writes() {
        let ctx = eframe::egui::Context::default();
        ctx.run_ui(Default::default(), |_ui| {})
            .drop_without_applying_deltas();
        let id = eframe::egui::FontId::proportional(12.0);
        let used = "–—≤≥…·×²³γαθ°±≈µ%•";
        for c in used.chars() {
            assert!(ctx.fonts_mut(|f| f.has_glyph(&id, c)), "{c}");
        }
        let replaced = super::plain("a → b ∝ c ′ ″ ✓ ✗ ─ ▸ ⁻ ←");
        for c in replaced.chars() {
            assert!(ctx.fonts_mut(|f| f.has_glyph(&id, c)), "{c} in {replaced}");
        }
    }
}

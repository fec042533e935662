//! Frame-time measurement of the running window (`--frame-stats N`, README "Frame time").

use eframe::egui;

use super::state::Tool;

/// Frame-time measurement of the running window (`--frame-stats N`): the window repaints
/// continuously while playing the trial; after `target` frames it prints the statistics.
pub struct FrameStats {
    pub target: usize,
    last: Option<std::time::Instant>,
    /// Wall time between consecutive frames, ms.
    pub intervals_ms: Vec<f64>,
    /// egui's CPU time of each frame's update (layout, our code, tessellation), ms.
    pub cpu_ms: Vec<f64>,
    /// The 3D view's prepare + record + submit, ms.
    pub viewport_ms: Vec<f64>,
    /// The scene building (instances, arrows), ms.
    pub scene_ms: Vec<f64>,
    /// The 3D pass on the device (a wait after its submit), ms.
    pub gpu_ms: Vec<f64>,
    /// Wait for the 3D pass after its submit, to time it (`LOCOPROOF_WAIT_GPU=1`); this
    /// serialises the frame, so the intervals are measured without it by default.
    pub wait_for_gpu: bool,
    /// The process's CPU time (all threads: ours, egui's, the software rasteriser's) at the
    /// first measured frame, s.
    cpu_start_s: Option<f64>,
    /// The process's CPU time per frame over the measurement, ms (Linux only).
    pub process_cpu_ms_per_frame: Option<f64>,
}

/// The CPU time (user + system, all threads) of this process so far, s: `/proc/self/stat`
/// fields 14–15 in USER_HZ (100 per second on Linux). `None` elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = stat.get(stat.rfind(')')? + 1..)?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    // rest starts at field 3 (state): utime is field 14, stime 15.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

impl FrameStats {
    pub fn new(target: usize) -> FrameStats {
        FrameStats {
            target: target.max(2),
            last: None,
            intervals_ms: Vec::new(),
            cpu_ms: Vec::new(),
            viewport_ms: Vec::new(),
            scene_ms: Vec::new(),
            gpu_ms: Vec::new(),
            wait_for_gpu: std::env::var_os("LOCOPROOF_WAIT_GPU").is_some_and(|v| v == "1"),
            cpu_start_s: None,
            process_cpu_ms_per_frame: None,
        }
    }

    /// The summary line.
    pub fn report(&self) -> String {
        let stat = |v: &[f64]| {
            let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            if s.is_empty() {
                return "–".to_string();
            }
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let p95 = s[((s.len() as f64 * 0.95) as usize).min(s.len() - 1)];
            format!(
                "mean {mean:.2} ms, median {:.2} ms, p95 {p95:.2} ms",
                s[s.len() / 2]
            )
        };
        format!(
            "frame stats over {} frames: interval {}; process CPU (all threads) {} per frame; egui CPU {}; scene build {}; 3D prepare+submit {}; 3D pass on the device {}",
            self.intervals_ms.len(),
            stat(&self.intervals_ms),
            self.process_cpu_ms_per_frame
                .map_or("–".to_string(), |v| format!("{v:.1} ms")),
            stat(&self.cpu_ms),
            stat(&self.scene_ms),
            stat(&self.viewport_ms),
            stat(&self.gpu_ms)
        )
    }
}

impl FrameStats {
    /// Counts this frame for `--frame-stats N`; after N frames, prints the statistics and
    /// closes the window (`true`: done). `sample_count` is the 3D view's multisampling (0: no
    /// view), `tool` the side panel shown.
    pub fn tick(
        &mut self,
        ctx: &egui::Context,
        frame: &eframe::Frame,
        sample_count: u32,
        tool: Tool,
    ) -> bool {
        let st = self;
        let now = std::time::Instant::now();
        if let Some(last) = st.last {
            st.intervals_ms.push((now - last).as_secs_f64() * 1e3);
            // egui's CPU time of the previous frame's update.
            if let Some(cpu) = frame.info().cpu_usage {
                st.cpu_ms.push(f64::from(cpu) * 1e3);
            }
        }
        st.last = Some(now);
        if st.cpu_start_s.is_none() {
            st.cpu_start_s = process_cpu_s();
        }
        ctx.request_repaint();
        if st.intervals_ms.len() < st.target {
            return false;
        }
        st.process_cpu_ms_per_frame = st
            .cpu_start_s
            .zip(process_cpu_s())
            .map(|(a, b)| (b - a) * 1e3 / st.intervals_ms.len() as f64);
        let size = ctx.content_rect().size() * ctx.pixels_per_point();
        let adapter = frame
            .wgpu_render_state()
            .map(|rs| {
                let i = rs.adapter.get_info();
                format!("{} ({:?})", i.name, i.backend)
            })
            .unwrap_or_else(|| "no wgpu".into());
        eprintln!(
            "{} at {:.0}x{:.0} px, 3D view MSAA {sample_count}x, {adapter}, panel {tool:?}",
            st.report(),
            size.x,
            size.y,
        );
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        true
    }
}

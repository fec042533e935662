use clap::Parser;
use locoproof::cli::{self, Cli, WindowArgs};

fn main() -> std::process::ExitCode {
    let args = Cli::parse();
    let window = (args.file.clone(), args.window.clone());
    let result = match &args.command {
        Some(cmd) => cli::run(cmd).map(|done| (done, gui_args(cmd).unwrap_or(window))),
        None => Ok((false, window)),
    };
    match result {
        Ok((true, _)) => std::process::ExitCode::SUCCESS,
        Ok((false, (file, window))) => launch_gui(file, &window),
        Err(e) if cli::output::is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            cli::output::note(&format!("error: {e:#}"));
            std::process::ExitCode::FAILURE
        }
    }
}

type GuiArgs = (Option<std::path::PathBuf>, WindowArgs);

#[cfg(feature = "gui")]
fn gui_args(cmd: &cli::Command) -> Option<GuiArgs> {
    match cmd {
        cli::Command::Gui { file, window } => Some((file.clone(), window.clone())),
        _ => None,
    }
}

#[cfg(not(feature = "gui"))]
fn gui_args(_: &cli::Command) -> Option<GuiArgs> {
    None
}

#[cfg(feature = "gui")]
fn launch_gui(file: Option<std::path::PathBuf>, window: &WindowArgs) -> std::process::ExitCode {
    use locoproof::ui::{Tool, WindowOptions};
    let options = WindowOptions {
        panel: window
            .panel
            .as_deref()
            .and_then(Tool::parse)
            .unwrap_or(Tool::Trial),
        frame_stats: window.frame_stats,
        msaa: window.msaa,
        adapt: window.adapt.clone().map(|a| a.0).unwrap_or_default(),
    };
    match locoproof::ui::run(file, options) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "gui"))]
fn launch_gui(_: Option<std::path::PathBuf>, _: &WindowArgs) -> std::process::ExitCode {
    eprintln!("this build has no window (built without the `gui` feature); see `locoproof --help`");
    std::process::ExitCode::from(2)
}

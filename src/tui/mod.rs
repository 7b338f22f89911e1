//! The terminal interface (ratatui + crossterm). It holds view state and formats what the
//! core returns; all numbers come from a [`Session`](crate::session::Session) run by the
//! [`engine`]. Three ways in: an interactive session, a headless script run, and tests
//! that drive [`app::App`] and render to a `TestBackend`.

pub mod action;
pub mod app;
pub mod engine;
pub mod excite;
pub mod knobs;
pub mod mc_worker;
pub mod mode;
pub mod protocol;
pub mod redraw;
pub mod robot;
pub mod script;
pub mod theme;
pub mod view;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use crossterm::event::{self, Event, KeyEventKind};

use crate::dataset::Dataset;
use crate::settings::RawSettings;
use app::App;
use engine::Worker;
use theme::Theme;

/// Errors of the interface layer.
#[derive(Debug, thiserror::Error)]
pub enum TuiError {
    #[error(transparent)]
    Core(#[from] crate::error::Error),
    #[error(transparent)]
    Config(#[from] crate::settings::file::ConfigError),
    #[error(transparent)]
    Theme(#[from] theme::ThemeError),
    #[error(transparent)]
    Script(#[from] script::ScriptError),
    #[error(
        "the interface needs a terminal, and standard {0} is not one: run it in a terminal, \
         give --script FILE for a headless run, or use idim identify for a batch report"
    )]
    NotATerminal(&'static str),
    /// The terminal's error, said once (not also as a source, which would repeat it).
    #[error("terminal: {0}")]
    Terminal(std::io::Error),
    #[error("invalid --size `{0}`: expected WIDTHxHEIGHT, e.g. 100x30")]
    Size(String),
    /// A headless run's final screen could not be written to standard output.
    #[error("cannot write the screen to standard output")]
    Output(#[source] std::io::Error),
}

impl From<std::io::Error> for TuiError {
    fn from(e: std::io::Error) -> Self {
        TuiError::Terminal(e)
    }
}

/// Settings file used when `--config` is not given.
pub const DEFAULT_CONFIG: &str = "idim.toml";

/// How the interface is started; the binary fills it from the flags of `idim tui`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Settings given on the command line (they override the settings file's).
    pub settings: RawSettings,
    /// Settings file (TOML); written by the interface's save key.
    pub config: Option<PathBuf>,
    /// Theme name (dark, light, mono) or path to a theme TOML file.
    pub theme: Option<String>,
    /// Draw with ASCII characters only.
    pub ascii: bool,
    /// Run a script of actions headless instead of an interactive session.
    pub script: Option<PathBuf>,
    /// Screen size of a headless run, `WIDTHxHEIGHT`.
    pub size: String,
    /// Where a headless run writes its final screen (standard output if omitted).
    pub screen_out: Option<PathBuf>,
    /// Select knobs and methods by clicking (the terminal's own text selection then needs
    /// Shift in most terminals, so it is off unless asked for).
    pub mouse: bool,
    /// The methods the interface runs (LS always; `d` adds or removes DIDIM).
    pub methods: Vec<crate::method::Method>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            settings: RawSettings::default(),
            config: None,
            theme: None,
            ascii: false,
            script: None,
            size: "100x30".into(),
            screen_out: None,
            mouse: false,
            methods: crate::method::Method::ALL.to_vec(),
        }
    }
}

/// Everything needed to start the interface, resolved from the arguments.
pub struct Launch {
    pub data: Arc<Dataset>,
    pub app: App,
}

/// Loads the data, the settings (config file, then flags) and the theme into a new app.
pub fn launch(args: &Options, data: Dataset) -> Result<Launch, TuiError> {
    let config_path = args
        .config
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_CONFIG));
    let from_file = match &args.config {
        Some(p) if p.exists() => crate::settings::file::load(p)?,
        _ => RawSettings::default(),
    };
    let raw = from_file.overridden_by(&args.settings);
    let settings = raw
        .validate(data.sample_rate(), &data.scalars)
        .map_err(|e| {
            match crate::settings::file::blame_the_file(e, &args.settings, &from_file, &config_path)
            {
                crate::settings::file::FileOrSettingError::File(e) => TuiError::Config(e),
                crate::settings::file::FileOrSettingError::Setting(e) => TuiError::Core(e),
            }
        })?;
    let theme = Theme::asked(args.theme.as_deref())?;
    let name = Path::new(&data.source)
        .file_name()
        .map_or(data.source.clone(), |n| n.to_string_lossy().into_owned());
    let info = app::DataInfo {
        name,
        source: data.source.clone(),
        samples: data.len(),
        fs: data.sample_rate(),
        scalars: data.scalars,
    };
    let mut app = App::new(info, raw, settings, config_path.clone(), theme, args.ascii);
    app.set_methods(&args.methods);
    app.inputs.extend(args.script.iter().cloned());
    app.inputs.extend(
        args.theme
            .iter()
            .filter(|t| Path::new(t).is_file())
            .map(PathBuf::from),
    );
    if args.config.is_some() && !config_path.exists() {
        app.say(
            format!(
                "settings file {} does not exist yet: the defaults apply, and w creates it",
                config_path.display()
            ),
            app::StatusKind::Info,
        );
    }
    Ok(Launch {
        data: Arc::new(data),
        app,
    })
}

/// `idim tui`: a script run when `--script` is given, else the interactive interface.
pub fn run(args: &Options, data: Dataset) -> Result<(), TuiError> {
    let Launch { data, app } = launch(args, data)?;
    match &args.script {
        Some(script) => script::run_file(script, &args.size, args.screen_out.as_deref(), data, app),
        None => interactive(data, app, args.mouse),
    }
}

/// Restores the terminal when dropped (errors and early returns included; panics are
/// covered by the hook `ratatui::try_init` installs, and by this drop while unwinding).
struct TerminalGuard {
    pub(crate) mouse: bool,
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        let _ = crossterm::execute!(std::io::stdout(), crossterm::event::DisableBracketedPaste);
        if self.mouse {
            let _ = crossterm::execute!(std::io::stdout(), crossterm::event::DisableMouseCapture);
        }
        ratatui::restore();
    }
}

/// The terminal of an interactive screen (the axis's, the robot's, the excitation's), in
/// raw mode with bracketed paste and, when asked, mouse capture; restored when the guard
/// drops.
fn open_terminal(mouse: bool) -> Result<(ratatui::DefaultTerminal, TerminalGuard), TuiError> {
    use std::io::IsTerminal as _;
    // Checked before the terminal is touched: crossterm's own error on a pipe names the
    // device, not what to do instead.
    if !std::io::stdin().is_terminal() {
        return Err(TuiError::NotATerminal("input"));
    }
    if !std::io::stdout().is_terminal() {
        return Err(TuiError::NotATerminal("output"));
    }
    let terminal = ratatui::try_init()?;
    let guard = TerminalGuard { mouse };
    // A paste comes as one event, not as keys (a megabyte took a redraw per character).
    crossterm::execute!(std::io::stdout(), crossterm::event::EnableBracketedPaste)?;
    if mouse {
        crossterm::execute!(std::io::stdout(), crossterm::event::EnableMouseCapture)?;
    }
    Ok((terminal, guard))
}

fn interactive(data: Arc<Dataset>, mut app: App, mouse: bool) -> Result<(), TuiError> {
    let (mut terminal, _guard) = open_terminal(mouse)?;
    app.ask_before_quit = true;
    let worker = Worker::start(data);
    let (mc_replies, mc_inbox) = std::sync::mpsc::channel();
    let mut mc: Option<mc_worker::McWorker> = None;
    // Engine commands to the worker; Monte Carlo commands to their own thread.
    let dispatch = |commands: Vec<app::Command>, mc: &mut Option<mc_worker::McWorker>| {
        let mut engine = Vec::new();
        for c in commands {
            match c {
                app::Command::StartMonteCarlo { id, config, runs } => {
                    *mc = Some(mc_worker::McWorker::start(
                        id,
                        *config,
                        runs,
                        mc_replies.clone(),
                    ));
                }
                app::Command::CancelMonteCarlo => {
                    if let Some(w) = mc.as_ref() {
                        w.cancel();
                    }
                }
                other => engine.push(other),
            }
        }
        worker.send(engine);
    };
    dispatch(app.start(), &mut mc);
    let mut split_escape = action::SplitEscape::default();
    let mut redraw = redraw::Redraw::default();
    while !app.quit {
        let size = terminal.size()?;
        // Nothing on the axis's screen moves by itself: it is drawn when something changed.
        if redraw.due((size.width, size.height), None) {
            terminal.draw(|f| view::render(&app, f))?;
        }
        // While the workers compute, look for their replies every 2 ms (a reply is drawn
        // as soon as it comes); idle, wake every 25 ms.
        let wait = if app.computing() { 2 } else { 25 };
        if event::poll(Duration::from_millis(wait))? {
            redraw.changed();
            match event::read()? {
                Event::Key(key) if key.kind == KeyEventKind::Press => {
                    app.set_terminal_size(size.width, size.height);
                    if let Some(key) = split_escape.filter(key, std::time::Instant::now()) {
                        let commands = app.key(key);
                        dispatch(commands, &mut mc);
                    }
                }
                Event::Mouse(m) => {
                    let area = ratatui::layout::Rect::new(0, 0, size.width, size.height);
                    if let Some(action) = mouse_action(&app, area, m) {
                        let commands = app.update(action);
                        dispatch(commands, &mut mc);
                    }
                }
                Event::Paste(text) => app.paste(&text),
                _ => {} // resize and others: the next draw uses the new size
            }
        }
        while let Ok(reply) = worker.replies.try_recv() {
            redraw.changed();
            let commands = app.receive(reply);
            dispatch(commands, &mut mc);
        }
        while let Ok(reply) = mc_inbox.try_recv() {
            redraw.changed();
            let commands = app.receive(reply);
            dispatch(commands, &mut mc);
        }
    }
    Ok(())
}

/// A left click selects what is under it; the wheel moves the knob selection.
fn mouse_action(
    app: &App,
    area: ratatui::layout::Rect,
    m: crossterm::event::MouseEvent,
) -> Option<action::Action> {
    use crossterm::event::{MouseButton, MouseEventKind};
    match m.kind {
        MouseEventKind::Down(MouseButton::Left) => view::click(app, area, m.column, m.row),
        MouseEventKind::ScrollUp => Some(action::Action::Up),
        MouseEventKind::ScrollDown => Some(action::Action::Down),
        _ => None,
    }
}

//! The terminal interface for robots (`idim tui DATA --robot FILE`): the base parameters of
//! LS, IV, AIV and DIDIM in a table that scrolls and filters by joint, a joint selector for
//! the residual autocorrelation, the efforts and the iterations, the shared cut-offs and
//! each joint's gains as knobs, and the same step-through of the iterations as the axis's.
//!
//! It is its own small app beside the axis's: a robot's numbers come from a
//! [`RobotSession`](crate::robot::session::RobotSession) (n joints, base parameters), not
//! from the axis's session, and an iteration takes a second on UR5, so the engine steps the
//! methods in turn and the screen is drawn after each. Scripts (`--script`) run it headless
//! on a virtual screen, as the axis's do.

pub mod app;
pub mod engine;
pub mod layout;
pub mod view;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use crossterm::event::{self, Event, KeyEventKind};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use super::TuiError;
use super::script::{ScriptError, parse_size};
use crate::method::Method;
use crate::robot::base_parameters::{BaseParameters, joint_of_name};
use crate::robot::data::RobotData;
use crate::robot::description::RobotDescription;
use crate::robot::options::RobotOptions;
use crate::robot::session::RobotTuning;
use app::{RobotApp, RobotInfo};
use engine::{RobotEngine, RobotInputs, RobotWorker};

/// Random states and seed of the base parameters' QR (the batch commands' own).
pub use crate::robot::base_parameters::{BASE_SEED, BASE_STATES};

/// How the robot interface is started.
#[derive(Debug, Clone)]
pub struct RobotTuiOptions {
    pub data: PathBuf,
    pub robot: PathBuf,
    pub options: RobotOptions,
    pub methods: Vec<Method>,
    pub theme: Option<String>,
    /// The settings file the options were read from, if any (an input no output may
    /// overwrite).
    pub config: Option<PathBuf>,
    pub ascii: bool,
    pub script: Option<PathBuf>,
    pub size: String,
    pub screen_out: Option<PathBuf>,
}

/// The app and the engine's inputs for `args`: the description, the data, the base
/// parameters and the start's tuning.
pub fn launch(args: &RobotTuiOptions) -> Result<(RobotApp, RobotInputs), TuiError> {
    let robot = RobotDescription::load(&args.robot)?;
    let data = RobotData::load(&args.data, &robot)?;
    // The controllers are the closed-loop methods' (a log without references runs LS alone,
    // and its description need not have any).
    if data.qg.is_some() {
        robot.controllers()?;
    }
    // On a record without references (LS alone), where the user chose no filters, the knobs
    // start at the record's motion's band, as the batch command's filters.
    let (options, _) = args.options.for_record(&robot, &data)?;
    options
        .settings_for(&robot, data.ts())?
        .check_cutoffs(&robot.model.chain.joint_names(), data.ts())?;
    let base = BaseParameters::of_model(&robot.model, BASE_STATES, BASE_SEED);
    let theme = super::theme::Theme::asked(args.theme.as_deref())?;
    let info = robot_info(&robot, &base, &data, &args.data);
    let tuning = RobotTuning::of(&robot, &options);
    let mut methods = vec![Method::Ls];
    // Without references only LS can run (the others simulate the loop on them).
    if data.qg.is_some() {
        methods.extend(args.methods.iter().filter(|m| **m != Method::Ls));
    }
    let mut app = RobotApp::new(info, tuning, methods.clone(), theme, args.ascii);
    // Said as a warning: the data were changed to be read, and the first recompute's
    // answer must not clear it as it clears its own "recomputing".
    if !data.notes.is_empty() {
        app.say(data.notes.join("; "), true);
    }
    if data.qg.is_none() && args.methods.iter().any(|m| *m != Method::Ls) {
        app.say(
            format!(
                "{} has no references (qg_<joint> columns): LS only; IV, AIV and DIDIM simulate the loop on them",
                data.source
            ),
            true,
        );
    }
    let inputs = RobotInputs {
        robot: Arc::new(robot),
        base: Arc::new(base),
        data: Arc::new(data),
        options,
        methods,
    };
    Ok((app, inputs))
}

fn robot_info(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    path: &Path,
) -> RobotInfo {
    let chain = &robot.model.chain;
    let names = base.names();
    let parameter_joint = names
        .iter()
        .map(|n| chain.joint_index(joint_of_name(n)))
        .collect();
    let truth = robot.true_parameters();
    RobotInfo {
        robot: chain.name.clone(),
        data: path.file_name().map_or(path.display().to_string(), |n| {
            n.to_string_lossy().into_owned()
        }),
        data_path: path.display().to_string(),
        robot_path: robot.path.display().to_string(),
        samples: data.samples(),
        fs: 1.0 / data.ts(),
        joints: chain.joint_names(),
        effort_units: chain.joints.iter().map(|j| j.kind.effort_unit()).collect(),
        urdf_values: base.values(&truth),
        names,
        parameter_joint,
    }
}

/// `idim tui DATA --robot FILE`: a script run when `--script` is given, else the
/// interactive interface.
pub fn run(args: &RobotTuiOptions) -> Result<(), TuiError> {
    let (app, inputs) = launch(args)?;
    match &args.script {
        Some(script) => run_script(script, args, app, inputs),
        None => interactive(app, inputs),
    }
}

fn interactive(mut app: RobotApp, inputs: RobotInputs) -> Result<(), TuiError> {
    let (mut terminal, _guard) = super::open_terminal(false)?;
    app.ask_before_quit = true;
    app.clock = true;
    let worker = RobotWorker::start(inputs);
    worker.send(app.start());
    let mut split_escape = super::action::SplitEscape::default();
    // Drawn when something changed, and while a run goes every CLOCK_REDRAW for its clock:
    // drawing at every poll took a tenth of a core from the two the methods run on.
    let mut redraw = crate::tui::redraw::Redraw::default();
    while !app.quit {
        let size = terminal.size()?;
        app.size = (size.width, size.height);
        let clock = app.computing().then_some(CLOCK_REDRAW);
        if redraw.due(app.size, clock) {
            terminal.draw(|f| view::render(&app, f))?;
        }
        let wait = if app.computing() { 5 } else { 25 };
        if event::poll(Duration::from_millis(wait))? {
            redraw.changed();
            match event::read()? {
                Event::Key(key) if key.kind == KeyEventKind::Press => {
                    if let Some(key) = split_escape.filter(key, std::time::Instant::now()) {
                        worker.send(app.key(key));
                    }
                }
                Event::Paste(text) => app.paste(&text),
                _ => {}
            }
        }
        while let Ok(reply) = worker.replies.try_recv() {
            app.receive(reply);
            redraw.changed();
        }
    }
    Ok(())
}

/// How often the screen is drawn while a run goes and nothing else changes: its clock's
/// tenths of a second.
const CLOCK_REDRAW: Duration = Duration::from_millis(100);

/// A headless robot session: the app, its engine, a virtual screen.
pub struct RobotHeadless {
    pub app: RobotApp,
    pub engine: RobotEngine,
    pub terminal: Terminal<TestBackend>,
}

impl RobotHeadless {
    /// Starts a session and waits for every method to stop.
    pub fn new(mut app: RobotApp, inputs: RobotInputs, width: u16, height: u16) -> Self {
        let mut engine = RobotEngine::new(inputs);
        app.size = (width, height);
        for command in app.start() {
            for reply in engine.settle(command) {
                app.receive(reply);
            }
        }
        RobotHeadless {
            app,
            engine,
            terminal: Terminal::new(TestBackend::new(width, height))
                .expect("a test backend never fails"),
        }
    }

    /// Applies one script line: `key K`, `resize W H`, `snapshot NAME` (the name is
    /// returned), each waiting for the work it starts.
    pub fn line(&mut self, text: &str) -> Result<Option<String>, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            [] => Ok(None),
            ["snapshot", name] => super::script::snapshot_name(name).map(Some),
            ["key", k] => {
                let key =
                    super::action::parse_key(k).ok_or_else(|| format!("unknown key `{k}`"))?;
                for command in self.app.key(key) {
                    for reply in self.engine.settle(command) {
                        self.app.receive(reply);
                    }
                }
                Ok(None)
            }
            ["resize", w, h] => {
                let (w, h) = parse_size(&format!("{w}x{h}"))
                    .map_err(|_| format!("resize: `{w} {h}` is not a size (e.g. resize 80 24)"))?;
                self.app.size = (w, h);
                self.terminal =
                    Terminal::new(TestBackend::new(w, h)).expect("a test backend never fails");
                Ok(None)
            }
            _ => Err(format!(
                "cannot read `{text}`: a robot script has key K, resize W H and snapshot NAME"
            )),
        }
    }

    /// The screen as text.
    pub fn screen(&mut self) -> String {
        let app = &self.app;
        self.terminal
            .draw(|f| view::render(app, f))
            .expect("a test backend never fails");
        super::view::screen_text(self.terminal.backend().buffer())
    }
}

fn run_script(
    path: &Path,
    args: &RobotTuiOptions,
    app: RobotApp,
    inputs: RobotInputs,
) -> Result<(), TuiError> {
    let (w, h) = parse_size(&args.size)?;
    let (file, text) = super::script::read_script(path)?;
    let urdf = inputs.robot.urdf.clone();
    let theme = args.theme.as_deref().map(Path::new).filter(|p| p.is_file());
    let inputs_read: Vec<&Path> = [path, &args.data, &args.robot, &urdf]
        .into_iter()
        .chain(args.config.as_deref())
        .chain(theme)
        .collect();
    let mut session = RobotHeadless::new(app, inputs, w, h);
    let dir = super::script::snapshot_dir(args.screen_out.as_deref());
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        let err = |message: String| ScriptError {
            file: file.clone(),
            line: i + 1,
            message,
        };
        if let Some(name) = session.line(line).map_err(err)? {
            let out = dir.join(format!("{name}.txt"));
            super::script::write_output(&out, &session.screen(), &inputs_read).map_err(err)?;
        }
        if let Some(why) = session.app.not_written.take() {
            return Err(err(why).into());
        }
        if session.app.quit {
            break;
        }
    }
    let screen = session.screen();
    match &args.screen_out {
        Some(p) => super::script::write_output(p, &screen, &inputs_read).map_err(|message| {
            ScriptError {
                file,
                line: 0,
                message,
            }
        })?,
        None => {
            use std::io::Write as _;
            std::io::stdout()
                .lock()
                .write_all(screen.as_bytes())
                .map_err(TuiError::Output)?;
        }
    }
    Ok(())
}

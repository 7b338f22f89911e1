//! The robot interface's view state: which knob, joint, method and pane are selected, the
//! table's scroll and filter, and the last snapshot the engine sent. Keys become
//! [`RobotCommand`]s; replies of an older tuning are dropped.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::engine::{RobotCommand, RobotReply};
use crate::choice::Choice;
use crate::method::Method;
use crate::robot::session::{RobotSnapshot, RobotTuning};
use crate::tui::theme::Theme;
use crate::tui::view::batch::shell_word;

/// A knob of the robot interface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotKnob {
    Fq,
    Fp,
    /// The decimation factor (found from fp until it is turned or given).
    Nd,
    LowSpeed,
    MaxIter,
    MaxAr,
    /// The selected joint's position gain.
    Kp,
    /// The selected joint's velocity gain.
    Kv,
    /// The selected joint's own position cut-off (the shared fq unless set).
    JointFq,
    /// The selected joint's own decimate cut-off (the shared fp unless set).
    JointFp,
}

impl RobotKnob {
    pub const ALL: [RobotKnob; 10] = [
        RobotKnob::Fq,
        RobotKnob::Fp,
        RobotKnob::Nd,
        RobotKnob::LowSpeed,
        RobotKnob::MaxIter,
        RobotKnob::MaxAr,
        RobotKnob::Kp,
        RobotKnob::Kv,
        RobotKnob::JointFq,
        RobotKnob::JointFp,
    ];

    /// The knob's name, as the settings file and the command line call it (`kp` and `kv`
    /// are the description's keys of the selected joint).
    pub fn name(self) -> &'static str {
        match self {
            RobotKnob::Fq => "fq",
            RobotKnob::Fp => "fp",
            RobotKnob::Nd => "nd",
            RobotKnob::LowSpeed => "low_speed",
            RobotKnob::MaxIter => "max_iter",
            RobotKnob::MaxAr => "max_ar",
            RobotKnob::Kp => "kp",
            RobotKnob::Kv => "kv",
            RobotKnob::JointFq => "fq",
            RobotKnob::JointFp => "fp",
        }
    }
}

/// What the lower pane shows for the selected joint and method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LowerPane {
    Autocorrelation,
    Signals,
    Iterations,
    /// The selected joint's residual, measured minus model effort, over the record.
    Residual,
}

impl LowerPane {
    fn next(self) -> Self {
        match self {
            LowerPane::Autocorrelation => LowerPane::Signals,
            LowerPane::Signals => LowerPane::Iterations,
            LowerPane::Iterations => LowerPane::Residual,
            LowerPane::Residual => LowerPane::Autocorrelation,
        }
    }
}

/// What the data and the robot are, for the title.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotInfo {
    pub robot: String,
    pub data: String,
    /// The data's and the description's paths as given (for the command line).
    pub data_path: String,
    pub robot_path: String,
    pub samples: usize,
    pub fs: f64,
    pub joints: Vec<String>,
    /// Each joint's effort unit.
    pub effort_units: Vec<&'static str>,
    /// The base parameters' names, and the joint of each (its leading standard
    /// parameter's).
    pub names: Vec<String>,
    pub parameter_joint: Vec<Option<usize>>,
    /// The URDF's (and the description's) value of each base parameter.
    pub urdf_values: Vec<f64>,
}

/// The robot interface's state.
pub struct RobotApp {
    pub info: RobotInfo,
    pub tuning: RobotTuning,
    /// The tuning the interface started with (`X` returns to it).
    pub start_tuning: RobotTuning,
    pub nyquist: f64,
    pub knob: usize,
    pub joint: usize,
    /// Only the selected joint's base parameters in the table.
    pub filter: bool,
    pub scroll: usize,
    /// The method the lower pane shows and s, S and x act on.
    pub method: Method,
    pub methods: Vec<Method>,
    pub pane: LowerPane,
    /// The part of the record the efforts and residual panes plot.
    pub time_window: crate::tui::mode::TimeWindow,
    pub snapshot: Option<RobotSnapshot>,
    pub generation: u64,
    /// Methods running on, per the engine's last answer; a recompute queued and not answered.
    pub running: Vec<Method>,
    pub recomputing: bool,
    /// The status line the last recompute started with (`… recomputing`): its answer clears
    /// that line, not one said since (a file written while it computed).
    recompute_status: Option<(String, bool)>,
    pub status: Option<(String, bool)>,
    pub help: Option<usize>,
    /// The command line and description lines of the tuning shown (`c`).
    pub command: bool,
    /// The warnings window, open at this scroll.
    pub warnings: Option<usize>,
    /// What `p` pinned: the tuning then and each stopped method's estimate.
    pub pinned: Option<(
        RobotTuning,
        Vec<(Method, crate::robot::identify::RobotEstimate)>,
    )>,
    /// The changes-since-the-pin window, open at this scroll.
    pub changes: Option<usize>,
    /// The text typed into the selected knob (Enter opened it; Enter applies, Esc cancels).
    pub editing: Option<String>,
    /// Why the last `w` wrote nothing, until a script reads it (a script that writes must
    /// not succeed without its file).
    pub not_written: Option<String>,
    pub quit: bool,
    /// Ask before `q` quits with a tuning neither written nor the start's (the live
    /// interface; a script's `q` quits at once).
    pub ask_before_quit: bool,
    /// Whether the status line says how long a run has taken and about how long it has
    /// left (the live interface; a script's screens hold no times).
    pub clock: bool,
    /// When the last recompute was asked, with the clock on.
    started: Option<std::time::Instant>,
    /// With the clock on, each iterative method's iterations' clock: when it was first
    /// shown started, and when and at how many iterations it was last shown iterated.
    method_clocks: Vec<MethodClock>,
    /// Each iterative method's iterations in the last run that ended: what the next run's
    /// time left is reckoned from (a knob turn seldom changes them).
    last_iterations: Vec<(Method, usize)>,
    /// The tuning the last `w` wrote.
    written_tuning: Option<RobotTuning>,
    /// The key before was a `q` that asked.
    quit_asked: bool,
    pub ascii: bool,
    pub theme: Theme,
    pub size: (u16, u16),
}

/// A method's iterations' clock in a run.
#[derive(Debug, Clone, Copy)]
struct MethodClock {
    method: Method,
    start: std::time::Instant,
    last: std::time::Instant,
    done: usize,
}

/// How far a run is, for the status line ([`RobotApp::progress`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunProgress {
    /// Every iterative method's iterations so far.
    pub iterations: usize,
    /// Seconds since the recompute (the clock on).
    pub elapsed: Option<f64>,
    /// About how many seconds are left, once it can be told.
    pub left: Option<f64>,
}

/// The longest value typed into a knob.
const MAX_TYPED_NUMBER: usize = 24;

/// Whether `c` may be part of a typed number (`-1.5e+3`).
fn typed_number_char(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')
}

/// A knob's relative step for gains, and the cut-offs' step in Hz.
const GAIN_STEP: f64 = 1.1;
const CUTOFF_STEP_HZ: f64 = 5.0;

/// The largest decimation factor the nd knob takes.
const MAX_ND: f64 = 100.0;

impl RobotApp {
    pub fn new(
        info: RobotInfo,
        tuning: RobotTuning,
        methods: Vec<Method>,
        theme: Theme,
        ascii: bool,
    ) -> Self {
        let nyquist = info.fs / 2.0;
        let method = methods
            .iter()
            .copied()
            .find(|m| *m != Method::Ls)
            .unwrap_or(Method::Ls);
        RobotApp {
            info,
            start_tuning: tuning.clone(),
            tuning,
            nyquist,
            knob: 0,
            joint: 0,
            filter: false,
            scroll: 0,
            method,
            methods,
            pane: LowerPane::Autocorrelation,
            time_window: Default::default(),
            snapshot: None,
            generation: 0,
            running: Vec::new(),
            recomputing: false,
            recompute_status: None,
            status: None,
            help: None,
            command: false,
            warnings: None,
            pinned: None,
            changes: None,
            editing: None,
            not_written: None,
            quit: false,
            ask_before_quit: false,
            clock: false,
            started: None,
            method_clocks: Vec::new(),
            last_iterations: Vec::new(),
            written_tuning: None,
            quit_asked: false,
            ascii,
            theme,
            size: (100, 30),
        }
    }

    /// The first commands: a recompute at the start's tuning.
    pub fn start(&mut self) -> Vec<RobotCommand> {
        self.recompute()
    }

    fn recompute(&mut self) -> Vec<RobotCommand> {
        self.generation += 1;
        self.recomputing = true;
        self.started = self.clock.then(std::time::Instant::now);
        self.method_clocks.clear();
        self.recompute_status = self.status.clone();
        vec![RobotCommand::Recompute {
            generation: self.generation,
            tuning: self.tuning.clone(),
        }]
    }

    pub fn computing(&self) -> bool {
        self.recomputing || !self.running.is_empty()
    }

    /// Each iterative method's iterations in the snapshot shown.
    fn iterations(&self) -> Vec<(Method, usize)> {
        self.snapshot.as_ref().map_or_else(Vec::new, |s| {
            s.methods
                .iter()
                .filter(|m| m.state.is_some())
                .map(|m| (m.method, m.history.len() - 1))
                .collect()
        })
    }

    /// With the clock on, each method's clock moved to the snapshot just shown.
    fn clock_methods(&mut self) {
        if self.started.is_none() {
            return;
        }
        let now = std::time::Instant::now();
        for (method, done) in self.iterations() {
            match self.method_clocks.iter_mut().find(|c| c.method == method) {
                Some(clock) if clock.done != done => (clock.last, clock.done) = (now, done),
                Some(_) => {}
                None => self.method_clocks.push(MethodClock {
                    method,
                    start: now,
                    last: now,
                    done,
                }),
            }
        }
    }

    /// How far the run in progress is: the iterations of every method so far, and with
    /// the clock on the time since the recompute and, once each running method has
    /// iterated, about how long is left. Each running method is reckoned to take as many
    /// iterations as in the last run that ended, each as long as its own so far (from its
    /// start, AIV's smoothing not counted); the methods run side by side, so the longest
    /// of theirs is what is left.
    pub fn progress(&self) -> RunProgress {
        let iterations = self.iterations();
        let elapsed = self.started.map(|t| t.elapsed().as_secs_f64());
        let left = self.running.iter().try_fold(0.0_f64, |most, m| {
            let clock = self
                .method_clocks
                .iter()
                .find(|c| c.method == *m && c.done > 0)?;
            let last = self.last_iterations.iter().find(|(k, _)| k == m)?.1;
            let each = (clock.last - clock.start).as_secs_f64() / clock.done as f64;
            let left =
                each * last.saturating_sub(clock.done) as f64 - clock.last.elapsed().as_secs_f64();
            Some(most.max(left.max(0.0)))
        });
        RunProgress {
            iterations: iterations.iter().map(|(_, n)| n).sum(),
            elapsed,
            left,
        }
    }

    pub fn say(&mut self, text: impl Into<String>, warning: bool) {
        self.status = Some((text.into(), warning));
    }

    /// The rows of the table: every base parameter, or the selected joint's.
    pub fn table_rows(&self) -> Vec<usize> {
        (0..self.info.names.len())
            .filter(|&k| !self.filter || self.info.parameter_joint[k] == Some(self.joint))
            .collect()
    }

    /// The snapshot's view of `method`.
    pub fn method_snapshot(
        &self,
        method: Method,
    ) -> Option<&crate::robot::session::MethodSnapshot> {
        self.snapshot
            .as_ref()?
            .methods
            .iter()
            .find(|m| m.method == method)
    }

    /// A reply from the engine.
    pub fn receive(&mut self, reply: RobotReply) {
        match reply {
            RobotReply::Snapshot {
                generation,
                snapshot,
                running,
            } if generation == self.generation => {
                if self.recomputing
                    && self.status.as_ref().is_some_and(|(_, warning)| !warning)
                    && self.status == self.recompute_status
                {
                    self.status = None; // "recomputing" is answered
                }
                self.snapshot = Some(*snapshot);
                self.running = running;
                self.running.sort_by_key(|m| m.index());
                self.recomputing = false;
                if self.running.is_empty() {
                    self.last_iterations = self.iterations();
                }
                self.clock_methods();
            }
            RobotReply::Failed {
                generation,
                message,
                running,
            } if generation == self.generation => {
                self.recomputing = false;
                self.running = running;
                self.say(message, true);
            }
            RobotReply::Said {
                generation,
                message,
                running,
            } if generation == self.generation => {
                self.running = running;
                self.say(message, false);
            }
            _ => {} // an older tuning's
        }
    }

    /// A key pressed.
    pub fn key(&mut self, key: KeyEvent) -> Vec<RobotCommand> {
        if key.code == KeyCode::Char('c') && key.modifiers.contains(KeyModifiers::CONTROL) {
            self.quit = true;
            return vec![];
        }
        // Ctrl or Alt with a key is its own key, never the plain one (Ctrl-W must not write,
        // Ctrl-S must not step); only text entry reads them (Ctrl-U clears).
        let held = key
            .modifiers
            .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT);
        if held && self.editing.is_none() {
            return vec![];
        }
        let asked = std::mem::take(&mut self.quit_asked);
        if self.too_small() {
            if matches!(key.code, KeyCode::Char('q')) {
                self.quit_or_ask(asked);
            }
            return vec![];
        }
        if let Some(scroll) = self.help {
            self.help = scrolled(key, scroll, '?');
            return vec![];
        }
        if let Some(scroll) = self.warnings {
            self.warnings = scrolled(key, scroll, '!');
            return vec![];
        }
        if let Some(scroll) = self.changes {
            self.changes = scrolled(key, scroll, 'P');
            return vec![];
        }
        if self.editing.is_some() {
            return self.edit_key(key);
        }
        if self.command {
            if matches!(
                key.code,
                KeyCode::Char(':' | 'q') | KeyCode::Esc | KeyCode::Enter
            ) {
                self.command = false;
            }
            return vec![];
        }
        self.main_key(key, asked)
    }

    /// The screen is below the smallest the panes fit in: only q (and Ctrl-C) act.
    pub fn too_small(&self) -> bool {
        self.size.0 < super::layout::MIN_WIDTH || self.size.1 < super::layout::MIN_HEIGHT
    }

    /// `+` `-` `<` `>`: the window of the record the efforts and residual panes plot, zoomed
    /// or moved as on the axis's signals screen (elsewhere nothing moves unseen).
    fn move_time_window(&mut self, key: char) {
        if !matches!(self.pane, LowerPane::Signals | LowerPane::Residual) {
            self.say(
                "zoom (+ -) and pan (< >) act on the efforts and residual panes: v shows them",
                false,
            );
            return;
        }
        use crate::tui::mode::WindowMove;
        let step = match key {
            '+' | '=' => WindowMove::In,
            '-' => WindowMove::Out,
            '<' => WindowMove::Earlier,
            _ => WindowMove::Later,
        };
        let (window, unmoved) = self.time_window.moved(step);
        self.time_window = window;
        if let Some(why) = unmoved {
            self.say(why, false);
        }
    }

    /// `p`: the table of the methods that stopped, and the tuning, kept to compare with.
    fn pin(&mut self) {
        let Some(snapshot) = &self.snapshot else {
            self.say("nothing to pin yet: LS is computing".to_string(), false);
            return;
        };
        let estimates: Vec<_> = snapshot
            .methods
            .iter()
            .filter(|m| m.stopped())
            .map(|m| (m.method, m.estimate.clone()))
            .collect();
        let names: Vec<&str> = estimates.iter().map(|(m, _)| m.title()).collect();
        self.say(
            format!(
                "pinned {}: turn knobs, then P shows what moved",
                names.join(", ")
            ),
            false,
        );
        self.pinned = Some((self.tuning.clone(), estimates));
    }

    /// The warnings the window lists: the data's, then each stopped method's.
    pub fn warning_list(&self) -> &[crate::robot::warnings::RobotWarning] {
        self.snapshot.as_ref().map_or(&[], |s| &s.warnings)
    }

    /// A key on the main screen; `asked`: the key before was a `q` that asked.
    fn main_key(&mut self, key: KeyEvent, asked: bool) -> Vec<RobotCommand> {
        // A message answers the key before, as on the axis: the next key clears it (or
        // replaces it). "recomputing" stays until its answer clears it.
        if self.status != self.recompute_status {
            self.status = None;
        }
        if let Some(commands) = self.computing_key(key.code) {
            return commands;
        }
        self.view_key(key.code, asked);
        vec![]
    }

    /// The main screen's keys that can start work: a knob turned or reset, another joint or
    /// method, the table scrolled, the iterations stepped, run or reset. None for another key.
    fn computing_key(&mut self, code: KeyCode) -> Option<Vec<RobotCommand>> {
        Some(match code {
            KeyCode::Left | KeyCode::Char('h') => self.turn(-1),
            KeyCode::Right | KeyCode::Char('l') => self.turn(1),
            KeyCode::Char('R') => self.reset_tuning(),
            KeyCode::Char(']') => self.select_joint(1),
            KeyCode::Char('[') => self.select_joint(-1),
            KeyCode::PageDown | KeyCode::Char('}') => self.scroll_table(1),
            KeyCode::PageUp | KeyCode::Char('{') => self.scroll_table(-1),
            KeyCode::Char('m') => self.next_method(),
            KeyCode::Char('s') => self.iterate(RobotCommand::Step),
            KeyCode::Char('S') => self.iterate(RobotCommand::Run),
            KeyCode::Char('x') => self.iterate(RobotCommand::Reset),
            _ => return None,
        })
    }

    /// The main screen's keys that change only what is shown: quit, the overlays, the pin,
    /// the command line, writing the tuning, the knob selected or typed, the panes and the
    /// time window.
    fn view_key(&mut self, code: KeyCode, asked: bool) {
        match code {
            KeyCode::Char('q') => self.quit_or_ask(asked),
            KeyCode::Char('?') => self.help = Some(0),
            KeyCode::Char('!') => self.warnings = Some(0),
            KeyCode::Char('p') => self.pin(),
            KeyCode::Char('P') => self.changes = Some(0),
            KeyCode::Char(':') => self.command = true,
            KeyCode::Char(c @ ('c' | 'X' | 'e')) => self.say(moved_key(c), false),
            KeyCode::Char('w') => self.write_tuned(),
            KeyCode::Up | KeyCode::Char('k') => {
                self.knob = (self.knob + RobotKnob::ALL.len() - 1) % RobotKnob::ALL.len();
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.knob = (self.knob + 1) % RobotKnob::ALL.len();
            }
            KeyCode::Enter => {
                let knob = RobotKnob::ALL[self.knob];
                self.editing = Some(self.knob_raw(knob));
                self.say(
                    format!(
                        "{}: type a value, Enter applies, Esc cancels",
                        self.knob_label(knob)
                    ),
                    false,
                );
            }
            KeyCode::Char('f') => {
                self.filter = !self.filter;
                self.scroll = 0;
            }
            KeyCode::Char('v') => self.pane = self.pane.next(),
            KeyCode::Char(c @ ('+' | '=' | '-' | '<' | '>')) => self.move_time_window(c),
            _ => {}
        }
    }

    /// A paste (bracketed: one event, however long): while a knob's value is typed, the
    /// characters a number has are added as one edit, up to the field's length; otherwise
    /// it is ignored, so that pasted text never acts as keys.
    pub fn paste(&mut self, pasted: &str) {
        let Some(text) = self.editing.as_mut() else {
            self.say(
                "paste ignored: press Enter on a knob to type its value, then paste",
                false,
            );
            return;
        };
        for c in pasted.chars().filter(|&c| typed_number_char(c)) {
            if text.len() >= MAX_TYPED_NUMBER {
                break;
            }
            text.push(c);
        }
    }

    fn edit_key(&mut self, key: KeyEvent) -> Vec<RobotCommand> {
        let text = self.editing.get_or_insert_with(String::new);
        match key.code {
            KeyCode::Char(c) if typed_number_char(c) => {
                if text.len() < MAX_TYPED_NUMBER {
                    text.push(c);
                }
                vec![]
            }
            KeyCode::Backspace => {
                text.pop();
                vec![]
            }
            KeyCode::Esc => {
                self.editing = None;
                self.say("edit cancelled", false);
                vec![]
            }
            KeyCode::Enter => {
                let text = self.editing.take().unwrap_or_default();
                self.apply_typed(RobotKnob::ALL[self.knob], &text)
            }
            _ => vec![],
        }
    }

    /// The typed `text` as the knob's value, or a message saying what was expected.
    fn apply_typed(&mut self, knob: RobotKnob, text: &str) -> Vec<RobotCommand> {
        let label = self.knob_label(knob);
        let before = self.tuning.clone();
        if matches!(knob, RobotKnob::JointFq | RobotKnob::JointFp) && text.trim().is_empty() {
            let shared = match knob {
                RobotKnob::JointFq => &mut self.tuning.joint_fq[self.joint],
                _ => &mut self.tuning.joint_fp[self.joint],
            };
            *shared = None;
            let name = knob.name();
            if self.tuning == before {
                self.say(format!("{label} is the shared {name} already"), false);
                return vec![];
            }
            self.say(
                format!("{label}: the shared {name} again, recomputing"),
                false,
            );
            return self.recompute();
        }
        match typed_value(knob, text, self.nyquist) {
            Ok(value) => {
                self.set_knob(knob, value);
                if self.tuning == before {
                    self.say(format!("{label} is {text} already"), false);
                    return vec![];
                }
                self.say(
                    format!("{label} {}: recomputing", self.knob_value(knob)),
                    false,
                );
                self.recompute()
            }
            Err(expected) => {
                self.say(format!("{label}: `{text}` is not {expected}"), true);
                vec![]
            }
        }
    }

    fn select_joint(&mut self, by: isize) -> Vec<RobotCommand> {
        let n = self.info.joints.len() as isize;
        self.joint = (self.joint as isize + by).rem_euclid(n) as usize;
        self.scroll = 0;
        vec![]
    }

    /// Rows of the table a page moves: the rows shown, as the view last drew them.
    fn scroll_table(&mut self, by: isize) -> Vec<RobotCommand> {
        let page = super::layout::table_page(self.size).max(1);
        let rows = self.table_rows().len();
        let last = rows.saturating_sub(page);
        let next = self.scroll as isize + by * page as isize;
        self.scroll = next.clamp(0, last as isize) as usize;
        vec![]
    }

    fn next_method(&mut self) -> Vec<RobotCommand> {
        let k = self
            .methods
            .iter()
            .position(|m| *m == self.method)
            .unwrap_or(0);
        self.method = self.methods[(k + 1) % self.methods.len()];
        vec![]
    }

    /// Step, run or reset the selected method; LS has no iterations.
    fn iterate(&mut self, command: fn(Method) -> RobotCommand) -> Vec<RobotCommand> {
        if self.method == Method::Ls {
            self.say("LS has no iterations: m selects IV, AIV or DIDIM", true);
            return vec![];
        }
        if self.snapshot.is_none() {
            let why = match (&self.status, self.recomputing) {
                (Some((message, true)), false) => format!("no results to iterate on: {message}"),
                _ => "no results yet: wait for the first recompute".into(),
            };
            self.say(why, true);
            return vec![];
        }
        self.status = None;
        let c = command(self.method);
        if matches!(c, RobotCommand::Run(_)) && !self.running.contains(&self.method) {
            self.running.push(self.method);
        }
        vec![c]
    }

    fn reset_tuning(&mut self) -> Vec<RobotCommand> {
        if self.tuning == self.start_tuning {
            self.say("the knobs are at their start already", false);
            return vec![];
        }
        self.tuning = self.start_tuning.clone();
        self.say("every knob back at its start: recomputing", false);
        self.recompute()
    }

    /// The selected knob turned one step down (−1) or up (+1).
    fn turn(&mut self, by: i32) -> Vec<RobotCommand> {
        let knob = RobotKnob::ALL[self.knob];
        let before = self.tuning.clone();
        // A joint's own cut-off starts from the shared one.
        let shared = match knob {
            RobotKnob::JointFp => self.shared_fp(),
            _ => self.tuning.fq,
        };
        let from = self.knob_number(knob).unwrap_or(shared);
        let up = by > 0;
        let next = match knob {
            RobotKnob::Fq | RobotKnob::JointFq => stepped_hz(from, up, self.nyquist),
            RobotKnob::Fp | RobotKnob::JointFp => stepped_hz(from, up, 0.8 * self.nyquist),
            RobotKnob::LowSpeed => {
                (((from + 0.05 * f64::from(by)) * 100.0).round() / 100.0).clamp(0.0, 0.9)
            }
            RobotKnob::Nd => (from + f64::from(by)).clamp(1.0, MAX_ND),
            RobotKnob::MaxIter => (from + f64::from(by)).clamp(1.0, 200.0),
            RobotKnob::MaxAr => (from + f64::from(by)).clamp(1.0, 40.0),
            RobotKnob::Kp | RobotKnob::Kv => stepped_gain(from, up),
        };
        self.set_knob(knob, next);
        if self.tuning == before {
            self.say(format!("{} is at its limit", self.knob_label(knob)), false);
            return vec![];
        }
        self.say(
            format!(
                "{} {}: recomputing",
                self.knob_label(knob),
                self.knob_value(knob)
            ),
            false,
        );
        self.recompute()
    }

    /// The shared decimate cut-off in force: fp, or the one a given nd makes, 0.8·(fs/2)/nd.
    fn shared_fp(&self) -> f64 {
        match self.tuning.nd {
            Some(nd) => crate::signal::DECIMATE_EDGE * self.nyquist / nd as f64,
            None => self.tuning.fp,
        }
    }

    /// The shared decimation factor: as given, else found from fp (as the batch finds it).
    pub fn decimation(&self) -> usize {
        let t = &self.tuning;
        t.nd.unwrap_or_else(|| crate::settings::factor_for_cutoff(t.fp, self.nyquist).unwrap_or(1))
    }

    /// A knob's label: the per-joint gains name their joint.
    pub fn knob_label(&self, knob: RobotKnob) -> String {
        match knob {
            RobotKnob::Kp | RobotKnob::Kv | RobotKnob::JointFq | RobotKnob::JointFp => {
                format!("{}.{}", knob.name(), self.info.joints[self.joint])
            }
            _ => knob.name().to_string(),
        }
    }

    /// The batch command that computes what the screen shows, and the description's lines
    /// for the joints whose gains or cut-off were tuned (the command line has no per-joint
    /// flags).
    pub fn command_lines(&self) -> Vec<String> {
        let t = &self.tuning;
        let methods: Vec<&str> = self.methods.iter().map(|m| m.key()).collect();
        let decimation = match t.nd {
            // With nd given, fp decides nothing (a given fp was checked against it at start).
            Some(nd) => format!("--nd {nd}"),
            None => format!("--fp {}", t.fp),
        };
        let mut command = format!(
            "idim identify {} --robot {} --method {} --fq {} {decimation} --low-speed {} --max-iter {} --max-ar {}",
            shell_word(&self.info.data_path),
            shell_word(&self.info.robot_path),
            methods.join(","),
            t.fq,
            t.low_speed,
            t.max_iter,
            t.max_ar
        );
        // The shared settings no knob turns, when they are not the defaults.
        if !crate::choice::is_default(&t.alignment) {
            command += &format!(" --alignment {}", t.alignment.name());
        }
        if t.covariance != crate::robot::identify::ROBOT_COVARIANCE {
            command += &format!(" --covariance {}", t.covariance.name());
        }
        let mut lines = vec![command];
        let tuned = self.tuned_joints();
        if !tuned.is_empty() {
            lines.push(format!("with, in {}:", self.info.robot_path));
        }
        for j in tuned {
            let fq = j.fq.map_or(String::new(), |f| format!(", fq = {f}"));
            let fp = j.fp.map_or(String::new(), |f| format!(", fp = {f}"));
            lines.push(format!(
                "[joints.{}] kp = {}, kv = {}{fq}{fp}",
                j.joint, j.kp, j.kv
            ));
        }
        lines
    }

    /// The joints whose gains or own cut-offs differ from the start, with their values.
    fn tuned_joints(&self) -> Vec<crate::robot::tuned_description::JointTuning> {
        let (t, start) = (&self.tuning, &self.start_tuning);
        (0..self.info.joints.len())
            .filter(|&j| {
                t.gains[j] != start.gains[j]
                    || t.joint_fq[j] != start.joint_fq[j]
                    || t.joint_fp[j] != start.joint_fp[j]
            })
            .map(|j| crate::robot::tuned_description::JointTuning {
                joint: self.info.joints[j].clone(),
                kp: t.gains[j].0,
                kv: t.gains[j].1,
                fq: t.joint_fq[j],
                fp: t.joint_fp[j],
            })
            .collect()
    }

    /// Quits, unless the tuning turned in the live interface is neither written nor the
    /// start's and this `q` is not the second in a row: then it says so, and how to keep it.
    fn quit_or_ask(&mut self, asked: bool) {
        let kept = self.written_tuning.as_ref().unwrap_or(&self.start_tuning);
        if asked || !self.ask_before_quit || *kept == self.tuning {
            self.quit = true;
            return;
        }
        self.quit_asked = true;
        self.say(
            "the tuning is not written: q again quits without it; w writes the joints' gains and cut-offs, c shows the command line",
            false,
        );
    }

    /// `w`: the tuned joints' gains and cut-offs written into `NAME.tuned.toml` beside the
    /// description (never the description itself, nor a file of that name idim did not
    /// write), with the command that gives this screen from it as a note.
    fn write_tuned(&mut self) {
        use crate::robot::tuned_description::{tuned_path, write_tuned_description};
        let joints = self.tuned_joints();
        if joints.is_empty() {
            let why = "no joint's gains or cut-offs are tuned: nothing to write (c shows the command of the shared settings)";
            self.not_written = Some(why.into());
            self.say(why, false);
            return;
        }
        let source = std::path::Path::new(&self.info.robot_path);
        let target = tuned_path(source);
        let command = self.command_lines()[0].replacen(
            &format!("--robot {}", shell_word(&self.info.robot_path)),
            &format!("--robot {}", shell_word(&target.display().to_string())),
            1,
        );
        let written = write_tuned_description(
            source,
            std::path::Path::new(&self.info.data_path),
            &joints,
            &[format!("this screen: {command}")],
        );
        if written.is_ok() {
            self.written_tuning = Some(self.tuning.clone());
        }
        match written {
            Ok(target) => self.say(
                format!(
                    "wrote {} ({} tuned joint{}): give it as --robot",
                    target.display(),
                    joints.len(),
                    if joints.len() == 1 { "" } else { "s" }
                ),
                false,
            ),
            Err(why) => {
                let message = format!("not written: {why}");
                self.not_written = Some(message.clone());
                self.say(message, true);
            }
        }
    }

    /// A knob's value as typed: every digit, so that Enter on it changes nothing.
    pub fn knob_raw(&self, knob: RobotKnob) -> String {
        self.knob_number(knob)
            .map_or(String::new(), |v| v.to_string())
    }

    /// A knob's value (None for a joint's own cut-off it does not have: the shared fq).
    fn knob_number(&self, knob: RobotKnob) -> Option<f64> {
        let t = &self.tuning;
        let (kp, kv) = t.gains[self.joint];
        Some(match knob {
            RobotKnob::Fq => t.fq,
            RobotKnob::Fp => self.shared_fp(),
            RobotKnob::Nd => self.decimation() as f64,
            RobotKnob::LowSpeed => t.low_speed,
            RobotKnob::MaxIter => t.max_iter as f64,
            RobotKnob::MaxAr => t.max_ar as f64,
            RobotKnob::Kp => kp,
            RobotKnob::Kv => kv,
            RobotKnob::JointFq => return t.joint_fq[self.joint],
            RobotKnob::JointFp => return t.joint_fp[self.joint],
        })
    }

    /// Sets a knob (the caps take whole numbers: the callers give them).
    fn set_knob(&mut self, knob: RobotKnob, value: f64) {
        let (t, j) = (&mut self.tuning, self.joint);
        match knob {
            RobotKnob::Fq => t.fq = value,
            RobotKnob::Fp => {
                t.fp = value;
                t.nd = None;
            }
            RobotKnob::Nd => t.nd = Some(value as usize),
            RobotKnob::LowSpeed => t.low_speed = value,
            RobotKnob::MaxIter => t.max_iter = value as usize,
            RobotKnob::MaxAr => t.max_ar = value as usize,
            RobotKnob::Kp => t.gains[j].0 = value,
            RobotKnob::Kv => t.gains[j].1 = value,
            RobotKnob::JointFq => t.joint_fq[j] = Some(value),
            RobotKnob::JointFp => t.joint_fp[j] = Some(value),
        }
    }

    /// A knob's value as shown, with its unit (what is being typed, while it is).
    pub fn knob_value(&self, knob: RobotKnob) -> String {
        if let Some(text) = &self.editing
            && RobotKnob::ALL[self.knob] == knob
        {
            return format!("[{text}_]");
        }
        let t = &self.tuning;
        let (kp, kv) = t.gains[self.joint];
        match knob {
            RobotKnob::Fq => format!("{} Hz", crate::number_format::number_text(t.fq)),
            RobotKnob::Fp => match t.nd {
                Some(_) => format!(
                    "{} Hz (nd)",
                    crate::number_format::number_text(crate::number_format::round_to_significant(
                        self.shared_fp(),
                        4
                    ))
                ),
                None => format!("{} Hz", crate::number_format::number_text(t.fp)),
            },
            RobotKnob::Nd => match t.nd {
                Some(nd) => nd.to_string(),
                None => format!("{} (fp)", self.decimation()),
            },
            RobotKnob::LowSpeed => crate::number_format::number_text(t.low_speed),
            RobotKnob::MaxIter => t.max_iter.to_string(),
            RobotKnob::MaxAr => t.max_ar.to_string(),
            RobotKnob::Kp => format!("{:.4}", kp),
            RobotKnob::Kv => format!("{:.4}", kv),
            RobotKnob::JointFq => match t.joint_fq[self.joint] {
                Some(fq) => format!("{} Hz", crate::number_format::number_text(fq)),
                None => "= fq".into(),
            },
            RobotKnob::JointFp => match t.joint_fp[self.joint] {
                Some(fp) => format!("{} Hz", crate::number_format::number_text(fp)),
                None => "= fp".into(),
            },
        }
    }
}

/// Where the action of a key that moved to the axis's (issue 32) went.
fn moved_key(key: char) -> &'static str {
    match key {
        'c' => {
            "the batch command is `:` now, as on the axis (c is the axis's Monte Carlo screen; a robot's is idim montecarlo --robot)"
        }
        'X' => "every knob back at its start is `R` now, as on the axis",
        _ => "Enter types the knob's value (e writes the axis's report)",
    }
}

/// A scrolled window's next scroll after `key`: ↑↓ (k j, PgUp PgDn) scroll, `close`, Esc,
/// q or Enter close it (None), anything else leaves it.
fn scrolled(key: KeyEvent, scroll: usize, close: char) -> Option<usize> {
    match key.code {
        KeyCode::Down | KeyCode::Char('j') | KeyCode::PageDown => Some(scroll + 1),
        KeyCode::Up | KeyCode::Char('k') | KeyCode::PageUp => Some(scroll.saturating_sub(1)),
        KeyCode::Esc | KeyCode::Char('q') | KeyCode::Enter => None,
        KeyCode::Char(c) if c == close => None,
        _ => Some(scroll),
    }
}

/// The value typed for `knob`, or what was expected of it.
fn typed_value(knob: RobotKnob, text: &str, nyquist: f64) -> Result<f64, String> {
    let value: f64 = text.trim().parse().map_err(|_| "a number".to_string())?;
    let whole = |lo: f64, hi: f64| {
        if value.fract() == 0.0 && (lo..=hi).contains(&value) {
            Ok(value)
        } else {
            Err(format!("a whole number from {lo} to {hi}"))
        }
    };
    match knob {
        RobotKnob::Fq | RobotKnob::JointFq if value > 0.0 && value < nyquist => Ok(value),
        RobotKnob::Fq | RobotKnob::JointFq => Err(format!(
            "a cut-off between 0 and {nyquist} Hz (the Nyquist frequency)"
        )),
        RobotKnob::Fp | RobotKnob::JointFp if value > 0.0 && value < 0.8 * nyquist => Ok(value),
        RobotKnob::Fp | RobotKnob::JointFp => {
            Err(format!("a cut-off between 0 and {} Hz", 0.8 * nyquist))
        }
        RobotKnob::LowSpeed if (0.0..1.0).contains(&value) => Ok(value),
        RobotKnob::LowSpeed => Err("a fraction of the top speed in [0, 1)".into()),
        RobotKnob::Nd => whole(1.0, MAX_ND),
        RobotKnob::MaxIter => whole(1.0, 200.0),
        RobotKnob::MaxAr => whole(1.0, 40.0),
        RobotKnob::Kp | RobotKnob::Kv
            if (crate::settings::GAIN_RANGE.0..=crate::settings::GAIN_RANGE.1).contains(&value) =>
        {
            Ok(value)
        }
        RobotKnob::Kp | RobotKnob::Kv => Err(format!(
            "a gain from {} to {}",
            crate::number_format::number_text(crate::settings::GAIN_RANGE.0),
            crate::number_format::number_text(crate::settings::GAIN_RANGE.1)
        )),
    }
}

/// A cut-off one step up or down to the next multiple of [`CUTOFF_STEP_HZ`] (a cut-off
/// typed or found from nd, 66.67 Hz, steps to 65 or 70), within (0, `top`).
fn stepped_hz(hz: f64, up: bool, top: f64) -> f64 {
    let steps = hz / CUTOFF_STEP_HZ;
    let steps = if (steps - steps.round()).abs() < 1e-9 {
        steps.round()
    } else {
        steps
    };
    let next = if up {
        (steps.floor() + 1.0) * CUTOFF_STEP_HZ
    } else {
        (steps.ceil() - 1.0) * CUTOFF_STEP_HZ
    };
    if next <= 0.0 || next >= top { hz } else { next }
}

/// A gain one step of [`GAIN_STEP`] up or down, kept where it is at the ends of the
/// gains' range ([`crate::settings::GAIN_RANGE`], which the description is held to).
fn stepped_gain(gain: f64, up: bool) -> f64 {
    // To 12 significant digits: 50 × 1.1 is 55.00000000000001 in binary, and the tuned
    // description and the command line would say so.
    let next = crate::number_format::round_to_significant(
        if up {
            gain * GAIN_STEP
        } else {
            gain / GAIN_STEP
        },
        12,
    );
    let (lo, hi) = crate::settings::GAIN_RANGE;
    if (lo..=hi).contains(&next) {
        next
    } else {
        gain
    }
}

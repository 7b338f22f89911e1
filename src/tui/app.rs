//! The interface's state and its pure state transitions: `update(action) -> commands`.
//!
//! The app holds view state only (selection, focus, cursors, text being typed) and the
//! latest results the engine sent; every number on screen comes from those results.

mod completion;
mod model_edit;

use std::collections::VecDeque;
use std::path::PathBuf;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::action::{Action, action_for_key};
use super::knobs::Knob;
pub use super::mode::{Overlay, Pane, Screen};
pub use super::protocol::{Command, Reply};
use super::theme::Theme;
use crate::dataset::FileScalars;
use crate::estimation::StopReason;
use crate::method::{Method, PerMethod};
use crate::montecarlo::{McConfig, RunRecord};
use crate::result::{EstimateSummary, MethodResult};
use crate::session::Signals;
use crate::settings::{RawSettings, Settings};
use crate::synthetic::NoisePreset;
pub use model_edit::ModelRow;

/// The smallest terminal the interface draws in (columns, rows).
pub const MIN_SIZE: (u16, u16) = (60, 20);

/// Steps one turn of a knob may take to reach a value in force that differs.
const MAX_STEPS_PER_TURN: usize = 50;

/// Runs of the Monte Carlo screen by default.
pub const MC_RUNS: usize = 100;
/// The run counts ←→ step through on the Monte Carlo screen.
pub const MC_RUN_STEPS: [usize; 9] = [5, 10, 20, 50, 100, 200, 500, 1000, 2000];
/// The most runs a Monte Carlo of the interface (or of a script) takes: `idim montecarlo`
/// is the command for more.
pub const MC_RUNS_MAX: usize = 2000;

/// The next (or previous) count of [`MC_RUN_STEPS`] from `runs`, which may lie between two.
pub fn step_runs(runs: usize, up: bool) -> usize {
    if up {
        MC_RUN_STEPS.into_iter().find(|&r| r > runs)
    } else {
        MC_RUN_STEPS.into_iter().rev().find(|&r| r < runs)
    }
    .unwrap_or(runs)
}

/// The Monte Carlo of the interface: what was asked and the runs received so far.
#[derive(Debug, Clone)]
pub struct McView {
    pub id: u64,
    pub config: McConfig,
    pub runs: usize,
    pub records: Vec<RunRecord>,
    pub running: bool,
    pub cancelled: bool,
}

/// Severity of a status-line message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    Info,
    Error,
}

/// What the title and the validation need to know of the data set.
#[derive(Debug, Clone)]
pub struct DataInfo {
    pub name: String,
    /// Where it was read from (a path, or `embedded:…`).
    pub source: String,
    pub samples: usize,
    pub fs: f64,
    pub scalars: FileScalars,
}

/// The longest text a field takes (a path, a model, a value): a paste of a megabyte stops
/// there instead of filling the line.
pub const MAX_TYPED_CHARS: usize = 4096;

/// The state of the interface.
#[derive(Debug, Clone)]
pub struct App {
    /// Name of the data set, samples and rate, for the title.
    pub data_name: String,
    pub samples: usize,
    pub fs: f64,
    pub file_scalars: FileScalars,
    /// Raw settings the user has set, and those a knob reset returns to.
    pub raw: RawSettings,
    base: RawSettings,
    /// The validated settings in force (of the last accepted knob turn).
    pub settings: Settings,
    /// The settings the results on screen were computed with: the views take the shape of
    /// what they draw (parameter names, units, θ⁰) from these, never from `settings`, which
    /// run ahead of the results between a knob turn and its answer.
    pub computed: Settings,
    pub selected_knob: usize,
    /// Text being typed: for the selected knob, or what [`App::entry`] says.
    pub editing: Option<String>,
    /// The text being typed is the last one offered again (the validation file): the first
    /// character typed replaces it instead of being appended; Backspace edits it.
    pub offered: bool,
    /// The files a Tab in the validation field left to choose from (shown after it).
    pub path_matches: Vec<String>,
    /// What the text being typed is for.
    pub entry: Entry,
    /// The last validation on another data file (`V`), and the path it was asked for.
    pub validation: Option<Box<crate::validate::Validation>>,
    validation_path: Option<String>,
    /// The words the help shows only the lines of (empty: every line).
    pub help_search: String,
    /// Knob whose last turn produced the results being computed or shown.
    pub last_knob: Option<Knob>,
    method: Method,
    pub focus: Pane,
    screen: Screen,
    /// The help or the warnings, over the screen.
    overlay: Option<Overlay>,
    all_methods: bool,
    /// The methods the session runs, in table order (LS always first).
    methods: Vec<Method>,
    /// What the signals screen plots the residual against.
    residual_axis: super::mode::ResidualAxis,
    /// The part of the record the signals screen plots.
    time_window: super::mode::TimeWindow,
    /// The selected row of the model editor.
    model_row: usize,
    /// Iteration shown per method (None = the latest).
    cursor: PerMethod<Option<usize>>,
    pub bars_scroll: usize,
    /// Latest results and those before them (to mark what changed).
    results: Option<PerMethod<Option<MethodResult>>>,
    previous: Option<PerMethod<Option<MethodResult>>>,
    signals: Option<Signals>,
    /// Generation of the newest recompute asked for, and of the results shown.
    generation: u64,
    shown_generation: u64,
    /// Engine jobs not yet answered, in the order they were sent (the engine answers in that
    /// order), each with the method it steps, runs or resets, if any.
    pending: VecDeque<Option<Method>>,
    pub status: Option<(String, StatusKind)>,
    pub config_path: PathBuf,
    /// The files the session read (data, theme, script): no file it writes may be one.
    pub inputs: Vec<PathBuf>,
    pub ascii: bool,
    pub theme: Theme,
    pub quit: bool,
    /// Ask before `q` quits with settings not written (the live interface; a script's `q`
    /// quits at once, as every script and test ending in `q` expects).
    pub ask_before_quit: bool,
    /// The settings of the `w` not yet answered, and of the last one written.
    writing: Option<RawSettings>,
    written: Option<RawSettings>,
    /// The key before was a `q` that asked.
    quit_asked: bool,
    /// Estimates pinned with `p`: the table shows the change against them.
    baseline: Option<PerMethod<Option<MethodResult>>>,
    /// Raw settings before each accepted change, for undo.
    undo: Vec<RawSettings>,
    /// The Monte Carlo screen's run, if one was started.
    pub mc: Option<McView>,
    /// Runs of a Monte Carlo started from the interface.
    pub mc_runs: usize,
    /// The terminal's size at the last draw, if known.
    terminal_size: Option<(u16, u16)>,
    /// Settings the last knob change carried along, to put back when it is undone.
    coupled: Option<Coupled>,
    /// The last messages of the status row, newest first (the warnings window lists them
    /// whole: the row cuts a long one).
    pub messages: VecDeque<(String, StatusKind)>,
}

/// What text being typed is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Entry {
    /// A value of the selected knob.
    #[default]
    Knob,
    /// The path of a data file to validate on.
    ValidationFile,
    /// Words the help is filtered by (`/` in the help).
    HelpSearch,
    /// The text of the model editor's row (a term, or the controller's law).
    ModelRow(usize),
}

/// Messages the warnings window keeps.
const MESSAGES_KEPT: usize = 5;

/// Settings a knob change carried along with it (the table's `couple`): the knob, its raw
/// value before the change, and each other setting's values before and after.
#[derive(Debug, Clone)]
struct Coupled {
    knob: Knob,
    /// The knob's value as shown before the change.
    cause: String,
    others: Vec<(
        &'static crate::settings::Spec,
        Option<crate::settings::Value>,
        Option<crate::settings::Value>,
    )>,
}

impl Coupled {
    /// What changed besides `knob` between `before` and `after` (θ⁰, which every model
    /// change resets, is not counted), if anything.
    fn between(
        knob: Knob,
        (before, cause): (RawSettings, String),
        after: &RawSettings,
    ) -> Option<Coupled> {
        let before = &before;
        let own = knob.spec();
        let others: Vec<_> = crate::settings::SETTINGS
            .iter()
            .filter(|s| s.key != own.key && !own.reset_with.contains(&s.key))
            .filter_map(|s| {
                let (b, a) = ((s.get)(before), (s.get)(after));
                (b != a).then_some((s, b, a))
            })
            .collect();
        (!others.is_empty()).then_some(Coupled {
            knob,
            cause,
            others,
        })
    }

    /// `raw` (the knob back at its value before the change) with the carried settings put
    /// back, those the user has not set since.
    fn restored(&self, mut raw: RawSettings) -> RawSettings {
        for (spec, before, after) in &self.others {
            if (spec.get)(&raw) == *after {
                (spec.set)(&mut raw, before.clone());
            }
        }
        raw
    }

    /// The carried settings whose shown value moved from `from` to `to` when they were put
    /// back, said; None if none moved.
    fn described_back(
        &self,
        from: (&Settings, &RawSettings),
        to: (&Settings, &RawSettings),
    ) -> Option<String> {
        let shown = |key: &str, (s, r): (&Settings, &RawSettings)| {
            Knob::all()
                .iter()
                .find(|k| k.spec().key == key)
                .map(|k| k.value(s, r))
        };
        let moved: Vec<String> = self
            .others
            .iter()
            .filter_map(|(spec, _, _)| {
                let now = shown(spec.key, to)?;
                (shown(spec.key, from)? != now).then(|| format!("{} {now}", spec.key))
            })
            .collect();
        (!moved.is_empty()).then(|| {
            format!(
                "{} back as before {} changed it",
                moved.join(", "),
                self.knob.name()
            )
        })
    }

    fn describe(&self) -> String {
        let what: Vec<String> = self
            .others
            .iter()
            .map(|(s, _, a)| {
                let value = a.as_ref().map_or("default".into(), |v| v.text());
                format!("{} {value}", s.key)
            })
            .collect();
        format!(
            "{} turned {} with it; turning {} back restores it",
            self.knob.name(),
            what.join(", "),
            self.knob.name()
        )
    }
}

impl App {
    /// A new app for a data set; the first recompute command comes from [`App::start`].
    pub fn new(
        data: DataInfo,
        raw: RawSettings,
        settings: Settings,
        config_path: PathBuf,
        theme: Theme,
        ascii: bool,
    ) -> Self {
        let data_source = data.source.clone();
        App {
            data_name: data.name,
            samples: data.samples,
            fs: data.fs,
            file_scalars: data.scalars,
            base: raw.clone(),
            writing: None,
            written: None,
            quit_asked: false,
            ask_before_quit: false,
            raw,
            computed: settings.clone(),
            settings,
            selected_knob: 0,
            editing: None,
            offered: false,
            path_matches: Vec::new(),
            entry: Entry::Knob,
            validation: None,
            validation_path: None,
            help_search: String::new(),
            last_knob: None,
            method: Method::Aiv,
            focus: Pane::Knobs,
            screen: Screen::Main,
            overlay: None,
            all_methods: false,
            methods: Method::ALL.to_vec(),
            residual_axis: super::mode::ResidualAxis::Time,
            time_window: super::mode::TimeWindow::default(),
            model_row: 0,
            cursor: PerMethod::default(),
            bars_scroll: 0,
            results: None,
            previous: None,
            signals: None,
            generation: 0,
            shown_generation: 0,
            pending: VecDeque::new(),
            status: None,
            config_path,
            inputs: vec![PathBuf::from(&data_source)],
            ascii,
            theme,
            quit: false,
            baseline: None,
            undo: Vec::new(),
            mc: None,
            mc_runs: MC_RUNS,
            terminal_size: None,
            coupled: None,
            messages: VecDeque::new(),
        }
    }

    /// The selected method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The screen shown.
    pub fn screen(&self) -> Screen {
        self.screen
    }

    /// The window over the screen, if any.
    pub fn overlay(&self) -> Option<Overlay> {
        self.overlay
    }

    /// True when the bars show every method (`a`).
    pub fn all_methods(&self) -> bool {
        self.all_methods
    }

    /// What the signals screen plots the residual against.
    pub fn residual_axis(&self) -> super::mode::ResidualAxis {
        self.residual_axis
    }

    /// The part of the record the signals screen plots.
    pub fn time_window(&self) -> super::mode::TimeWindow {
        self.time_window
    }

    /// The methods the session runs, in table order (LS always first).
    pub fn methods(&self) -> &[Method] {
        &self.methods
    }

    /// Sets the methods to run (before the first command; [`Action::ToggleDidim`] after).
    pub fn set_methods(&mut self, methods: &[Method]) {
        self.methods = crate::session::Session::methods_for(methods);
        if !self.methods.contains(&self.method) {
            self.method = Method::Ls;
        }
    }

    /// The iteration browsed for `method` (None: the latest).
    pub fn cursor(&self, method: Method) -> Option<usize> {
        self.cursor[method]
    }

    /// True once the first results have come.
    pub fn has_results(&self) -> bool {
        self.results.is_some()
    }

    /// The signals of the signals screen, once computed.
    pub fn signals(&self) -> Option<&Signals> {
        self.signals.as_ref()
    }

    /// Recomputes asked for so far (each knob change is one).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The pinned result of `method`, while estimates are pinned (`p`).
    pub fn pinned(&self, method: Method) -> Option<&MethodResult> {
        self.baseline.as_ref()?[method].as_ref()
    }

    /// True while estimates are pinned.
    pub fn is_pinned(&self) -> bool {
        self.baseline.is_some()
    }

    /// The first command: compute everything for the initial settings.
    pub fn start(&mut self) -> Vec<Command> {
        self.generation = 1;
        self.pending.push_back(None);
        vec![Command::Recompute {
            generation: self.generation,
            settings: self.settings.clone(),
            methods: self.methods.clone(),
        }]
    }

    /// The terminal's size, as the last draw saw it (the interactive loop and headless runs
    /// tell it before each key).
    pub fn set_terminal_size(&mut self, width: u16, height: u16) {
        self.terminal_size = Some((width, height));
    }

    /// True when the terminal is too small to show the interface: then only quitting acts.
    pub fn too_small(&self) -> bool {
        self.terminal_size
            .is_some_and(|(w, h)| w < MIN_SIZE.0 || h < MIN_SIZE.1)
    }

    /// True while the engine has unanswered work.
    pub fn computing(&self) -> bool {
        !self.pending.is_empty()
    }

    /// The selected knob.
    pub fn knob(&self) -> Knob {
        Knob::all()[self.selected_knob]
    }

    /// Result of a method, if present.
    pub fn result(&self, method: Method) -> Option<&MethodResult> {
        self.results.as_ref()?[method].as_ref()
    }

    /// Result of a method before the last change.
    pub fn previous_result(&self, method: Method) -> Option<&MethodResult> {
        self.previous.as_ref()?[method].as_ref()
    }

    /// The iteration shown for `method` (1-based), None for LS or before the first.
    pub fn shown_iteration(&self, method: Method) -> Option<usize> {
        let r = self.result(method)?;
        let last = r.history.len();
        if last == 0 {
            return None;
        }
        Some(self.cursor[method].map_or(last, |c| c.clamp(1, last)))
    }

    /// The estimate shown for `method`: the browsed iteration's, or the final one.
    pub fn shown_estimate(&self, method: Method) -> Option<&EstimateSummary> {
        let r = self.result(method)?;
        match self.cursor[method] {
            Some(i) if i >= 1 && i <= r.history.len() && i < r.history.len() => {
                Some(&r.history[i - 1].estimate)
            }
            _ => Some(&r.estimate),
        }
    }

    /// The estimate of `method` before the last change, for the same view.
    pub fn previous_estimate(&self, method: Method) -> Option<&EstimateSummary> {
        let r = self.previous_result(method)?;
        Some(&r.estimate)
    }

    /// A paste (the terminal's bracketed paste: one event, however long). While typing, its
    /// text is added to the field as one edit, control characters (a pasted line end among
    /// them) left out and the field kept to [`MAX_TYPED_CHARS`]; otherwise it is ignored,
    /// so that pasted text never acts as keys.
    pub fn paste(&mut self, pasted: &str) {
        let Some(text) = self.editing.as_mut() else {
            self.info(
                "paste ignored: nothing is being typed (Enter on a knob, or V, opens a field)",
            );
            return;
        };
        if std::mem::take(&mut self.offered) {
            text.clear();
        }
        let room = MAX_TYPED_CHARS.saturating_sub(text.chars().count());
        let kept: String = pasted.chars().filter(|c| !c.is_control()).collect();
        text.extend(kept.chars().take(room));
        if kept.chars().count() > room {
            self.info(format!(
                "paste cut to the field's {MAX_TYPED_CHARS} characters"
            ));
        }
    }

    /// A key press: text entry while typing, else the mapped action.
    pub fn key(&mut self, key: KeyEvent) -> Vec<Command> {
        let offered = std::mem::take(&mut self.offered);
        self.path_matches.clear();
        if let Some(text) = self.editing.as_mut() {
            if offered
                && matches!(key.code, KeyCode::Char(_))
                && !key.modifiers.contains(KeyModifiers::CONTROL)
            {
                text.clear();
            }
            match key.code {
                KeyCode::Enter => {
                    let text = std::mem::take(text);
                    self.editing = None;
                    return match std::mem::take(&mut self.entry) {
                        Entry::Knob => self.apply_text(&text),
                        Entry::ValidationFile => self.validate_on(&text),
                        Entry::ModelRow(row) => self.apply_model_row(row, &text),
                        Entry::HelpSearch => {
                            self.help_search = text.trim().to_string();
                            self.overlay = Some(Overlay::Help { scroll: 0 });
                            vec![]
                        }
                    };
                }
                KeyCode::Esc => {
                    self.editing = None;
                    if std::mem::take(&mut self.entry) == Entry::HelpSearch {
                        self.help_search.clear();
                    } else {
                        self.info("typing cancelled");
                    }
                }
                KeyCode::Backspace => {
                    text.pop();
                }
                KeyCode::Tab if self.entry == Entry::ValidationFile => {
                    let (done, matches) =
                        completion::completed(text, &completion::entries_of(text));
                    *text = done;
                    self.path_matches = matches;
                }
                KeyCode::Char('u') if key.modifiers.contains(KeyModifiers::CONTROL) => {
                    text.clear();
                }
                KeyCode::Char(_) if key.modifiers.contains(KeyModifiers::CONTROL) => {}
                KeyCode::Char(c) if text.chars().count() < MAX_TYPED_CHARS => text.push(c),
                _ => {}
            }
            return vec![];
        }
        if key == KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL) {
            // Ctrl-C quits at once, settings written or not.
            self.quit = true;
            return vec![];
        }
        let plain = !key.modifiers.contains(KeyModifiers::CONTROL);
        if matches!(self.overlay, Some(Overlay::Help { .. })) && plain {
            match key.code {
                // In the help, `q` closes it (Ctrl-C still quits), `/` searches it.
                KeyCode::Char('q') => {
                    self.close_overlay();
                    return vec![];
                }
                KeyCode::Char('/') => {
                    self.status = None;
                    self.entry = Entry::HelpSearch;
                    self.editing = Some(self.help_search.clone());
                    return vec![];
                }
                _ => {}
            }
        }
        match action_for_key(key) {
            Some(a) => self.update(a),
            None => vec![],
        }
    }

    /// What the screen or pane shown does with an action before the general dispatch (the
    /// θ table's arrows, the model editor, arrows where no knob list is shown); None: it
    /// does nothing of its own.
    fn update_on_screen(&mut self, action: Action) -> Option<Vec<Command>> {
        if matches!(action, Action::Up | Action::Down) && self.screen == Screen::History {
            // The θ table runs down the screen: ↑↓ browse it, as ←→ do.
            return Some(self.browse(if action == Action::Down {
                Action::NextIteration
            } else {
                Action::PrevIteration
            }));
        }
        if self.screen == Screen::Model
            && let Some(commands) = self.update_model_editor(action)
        {
            return Some(commands);
        }
        if matches!(action, Action::Up | Action::Down)
            && matches!(self.screen, Screen::Signals | Screen::MonteCarlo)
        {
            // The knob list is not on screen: its selection does not move unseen.
            return Some(vec![]);
        }
        if matches!(action, Action::Up | Action::Down)
            && matches!(self.focus, Pane::Iterations | Pane::Estimates)
            && self.screen == Screen::Main
        {
            let arrow = if action == Action::Up {
                Action::Decrease
            } else {
                Action::Increase
            };
            return Some(
                self.arrows_elsewhere(arrow == Action::Increase)
                    .expect("the iterations and estimates panes take the arrows"),
            );
        }
        None
    }

    /// The state transition of one action.
    pub fn update(&mut self, action: Action) -> Vec<Command> {
        // A message answers the key before; the next key replaces it or clears it.
        self.status = None;
        let asked = std::mem::take(&mut self.quit_asked);
        if action == Action::Quit {
            self.quit_or_ask(asked);
            return vec![];
        }
        if self.too_small() {
            // Nothing the screen cannot show may change behind it.
            return vec![];
        }
        if let Some(overlay) = self.overlay
            && self.update_overlay(overlay, action)
        {
            return vec![];
        }
        if let Some(commands) = self.update_on_screen(action) {
            return commands;
        }
        match action {
            Action::Quit
            | Action::Cancel
            | Action::ToggleHelp
            | Action::ToggleWarnings
            | Action::NextPane
            | Action::PrevPane
            | Action::Up
            | Action::Down
            | Action::ScrollUp
            | Action::ScrollDown
            | Action::ToggleAllMethods => self.update_view(action),
            Action::Decrease
            | Action::Increase
            | Action::Edit
            | Action::ResetKnob
            | Action::SelectKnob(_)
            | Action::SaveConfig => return self.update_knobs(action),
            Action::PinBaseline | Action::Undo | Action::ResetAll | Action::Export => {
                return self.update_compare(action);
            }
            Action::ShowCommandLine => self.toggle_overlay(Overlay::CommandLine {
                scroll: 0,
                plain: false,
            }),
            Action::Validate => {
                self.entry = Entry::ValidationFile;
                self.editing = Some(self.validation_path.clone().unwrap_or_default());
                self.offered = self.validation_path.is_some();
            }
            Action::ToggleDidim => return self.toggle_didim(),
            Action::NextMethod
            | Action::SelectMethod(_)
            | Action::Step
            | Action::Run
            | Action::ResetIterations
            | Action::PrevIteration
            | Action::NextIteration => return self.update_iterations(action),
            Action::ToggleSignals
            | Action::ToggleModel
            | Action::CycleResidualAxis
            | Action::ZoomIn
            | Action::ZoomOut
            | Action::PanEarlier
            | Action::PanLater
            | Action::ToggleHistory
            | Action::ToggleMonteCarlo
            | Action::StartMonteCarlo
            | Action::CancelMonteCarlo
            | Action::SetMonteCarloRuns(_) => return self.update_screens(action),
        }
        vec![]
    }

    /// What an action does while an overlay is shown; false if it acts as without one.
    /// Only quitting and switching to the other window pass through: a key never turns a
    /// knob, steps or moves a selection hidden behind the window.
    fn update_overlay(&mut self, overlay: Overlay, action: Action) -> bool {
        let window_of = |action: Action| match action {
            Action::ToggleHelp => Some(Overlay::Help { scroll: 0 }),
            Action::ToggleWarnings => Some(Overlay::Warnings { scroll: 0 }),
            Action::ShowCommandLine => Some(Overlay::CommandLine {
                scroll: 0,
                plain: false,
            }),
            _ => None,
        };
        match (overlay, action) {
            // Quitting, another window, and typing a file to validate on act as without it.
            (_, Action::Quit | Action::Validate) => return false,
            (_, a) if window_of(a).is_some_and(|w| !w.same_window(overlay)) => return false,
            (_, Action::Cancel) => self.close_overlay(),
            (Overlay::CommandLine { scroll, plain }, Action::PinBaseline) => {
                self.overlay = Some(Overlay::CommandLine {
                    scroll,
                    plain: !plain,
                });
            }
            (_, a) if window_of(a).is_some() => self.close_overlay(),
            (_, Action::Up) => self.overlay = Some(overlay.scrolled(-1)),
            (_, Action::Down) => self.overlay = Some(overlay.scrolled(1)),
            (_, Action::ScrollUp) => self.overlay = Some(overlay.scrolled(-10)),
            (_, Action::ScrollDown) => self.overlay = Some(overlay.scrolled(10)),
            _ => self.info("Esc closes this window first (q quits)"),
        }
        true
    }

    /// Quits, unless settings turned in the live interface are not written and this `q`
    /// is not the second in a row: then it says which, and how to keep them.
    fn quit_or_ask(&mut self, asked: bool) {
        let unwritten = self.unwritten_settings();
        if asked || !self.ask_before_quit || unwritten.is_empty() {
            self.quit = true;
            return;
        }
        self.quit_asked = true;
        self.info(format!(
            "{} not written: q again quits without {}, w writes {}",
            unwritten.join(", "),
            if unwritten.len() == 1 { "it" } else { "them" },
            self.config_path.display()
        ));
    }

    /// The settings whose value differs from the last one written (or, before any, from
    /// the session's start).
    fn unwritten_settings(&self) -> Vec<&'static str> {
        let saved = self.written.as_ref().unwrap_or(&self.base);
        crate::settings::SETTINGS
            .iter()
            .filter(|s| (s.get)(&self.raw) != (s.get)(saved))
            .map(|s| s.key)
            .collect()
    }

    /// Overlays, focus and scrolling.
    fn update_view(&mut self, action: Action) {
        match action {
            Action::Cancel if self.screen != Screen::Main => self.screen = Screen::Main,
            // Esc never quits: one stray Esc (or the first byte of an arrow key's sequence,
            // split by a slow link) would lose the session.
            Action::Cancel => self.info("Esc goes back from screens and windows; q quits"),
            Action::ToggleHelp => self.toggle_overlay(Overlay::Help { scroll: 0 }),
            Action::ToggleWarnings => self.toggle_overlay(Overlay::Warnings { scroll: 0 }),
            Action::NextPane => self.focus = self.focus.next(true),
            Action::PrevPane => self.focus = self.focus.next(false),
            Action::Up => self.scroll_or_select(false),
            Action::Down => self.scroll_or_select(true),
            Action::ScrollUp => self.bars_scroll = self.bars_scroll.saturating_sub(10),
            Action::ScrollDown => self.bars_scroll += 10,
            Action::ToggleAllMethods => self.all_methods = !self.all_methods,
            _ => {}
        }
    }

    /// Shows `screen`, or the main screen if it is shown already.
    fn toggle_screen(&mut self, screen: Screen) {
        self.screen = if self.screen == screen {
            Screen::Main
        } else {
            screen
        };
    }

    fn close_overlay(&mut self) {
        self.overlay = None;
        self.help_search.clear();
    }

    /// Opens `overlay`, or closes it if it is open; whatever window was open closes
    /// through [`App::close_overlay`] (so a help search ends with its window).
    fn toggle_overlay(&mut self, overlay: Overlay) {
        let same = self.overlay.is_some_and(|o| o.same_window(overlay));
        self.close_overlay();
        if !same {
            self.overlay = Some(overlay);
        }
    }

    /// Asks for the results to be validated on the data file `path`.
    fn validate_on(&mut self, path: &str) -> Vec<Command> {
        let path = path.trim();
        if path.is_empty() {
            self.info("no file given: nothing validated");
            return vec![];
        }
        self.validation_path = Some(path.to_string());
        self.pending.push_back(None);
        self.info(format!("validating on {path}…"));
        vec![Command::Validate { path: path.into() }]
    }

    /// Turning, typing, resetting and selecting knobs; saving the settings. Knobs turn on
    /// the main screen with their pane focused; the other panes take the arrows for
    /// themselves (iterations: browse; estimates: the method).
    fn update_knobs(&mut self, action: Action) -> Vec<Command> {
        let turns = matches!(
            action,
            Action::Decrease | Action::Increase | Action::Edit | Action::ResetKnob
        );
        if matches!(action, Action::Decrease | Action::Increase)
            && let Some(commands) = self.arrows_elsewhere(action == Action::Increase)
        {
            return commands;
        }
        if turns && self.screen != Screen::Main {
            self.info(
                "knobs turn on the main screen (Esc goes back): these results stay as they are",
            );
            return vec![];
        }
        if turns && self.focus != Pane::Knobs {
            self.info("Tab to the knobs pane to turn or type a knob");
            return vec![];
        }
        match action {
            Action::Decrease => self.turn(false),
            Action::Increase => self.turn(true),
            Action::Edit => {
                // From the value in force, in full: Enter alone keeps it.
                self.editing = Some(self.knob().exact_value(&self.settings, &self.raw));
                vec![]
            }
            Action::ResetKnob => {
                // The program's default (the preset's, or the data file's gains), not the
                // value given at start: `R` puts every knob back to that.
                let knob = self.knob();
                let raw = knob.reset(&self.raw, &RawSettings::default());
                if raw == self.raw {
                    self.info(format!("{} is at its default already", knob.name()));
                    return vec![];
                }
                let commands = self.accept(raw, knob);
                if !commands.is_empty() {
                    self.info(format!("{} back to its default", knob.name()));
                }
                commands
            }
            Action::SelectKnob(knob) => {
                self.selected_knob = Knob::all().iter().position(|k| *k == knob).unwrap_or(0);
                vec![]
            }
            Action::SaveConfig => {
                self.writing = Some(self.raw.clone());
                self.pending.push_back(None);
                vec![Command::Save {
                    path: self.config_path.clone(),
                    raw: self.raw.clone(),
                    inputs: self.inputs.clone(),
                }]
            }
            _ => vec![],
        }
    }

    /// Pin a baseline, undo, reset every knob, export the results.
    fn update_compare(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::PinBaseline if self.baseline.is_some() => {
                self.baseline = None;
                self.info("unpinned: Δ marks show what the last change moved");
                vec![]
            }
            Action::PinBaseline => {
                self.baseline = self.results.clone();
                self.info("pinned: the table shows each estimate's change against these, in %");
                vec![]
            }
            Action::Undo => match self.undo.pop() {
                Some(raw) => {
                    // Undoing is not itself a change to undo.
                    let depth = self.undo.len();
                    let commands = self.accept_said(raw, "undone");
                    self.undo.truncate(depth);
                    commands
                }
                None => {
                    self.info("nothing to undo");
                    vec![]
                }
            },
            Action::ResetAll => {
                if self.raw == self.base {
                    self.info("every knob is at its start already");
                    return vec![];
                }
                self.accept_said(self.base.clone(), "every knob back to its start")
            }
            Action::Export => {
                let dir = self
                    .config_path
                    .parent()
                    .filter(|d| !d.as_os_str().is_empty());
                let stem =
                    dir.map_or_else(|| PathBuf::from("idim-report"), |d| d.join("idim-report"));
                self.pending.push_back(None);
                let mut inputs = self.inputs.clone();
                inputs.push(self.config_path.clone());
                vec![Command::Export { stem, inputs }]
            }
            _ => vec![],
        }
    }

    /// ←/→ (`forward`: →) where they do not turn the selected knob: the θ-per-iteration
    /// screen and the iterations pane browse the iterations, the estimates pane selects the
    /// method, the Monte Carlo screen sets its run count. None where they turn a knob, or
    /// where they do nothing.
    fn arrows_elsewhere(&mut self, forward: bool) -> Option<Vec<Command>> {
        let browse = if forward {
            Action::NextIteration
        } else {
            Action::PrevIteration
        };
        Some(match (self.screen, self.focus) {
            (Screen::History, _) | (Screen::Main, Pane::Iterations) => self.browse(browse),
            (Screen::Main, Pane::Estimates) => {
                let next = self.neighbour_method(forward);
                self.select_method(next)
            }
            (Screen::MonteCarlo, _) => {
                self.mc_runs = step_runs(self.mc_runs, forward);
                self.info(format!(
                    "the next Monte Carlo runs {} experiments (g starts it)",
                    self.mc_runs
                ));
                vec![]
            }
            _ => return None,
        })
    }

    /// Selecting a method, stepping it and browsing its iterations.
    fn update_iterations(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::NextMethod => {
                let next = self.neighbour_method(true);
                self.select_method(next)
            }
            Action::SelectMethod(m) => self.select_method(m),
            Action::PrevIteration | Action::NextIteration => self.browse(action),
            _ => self.iterate(action),
        }
    }

    /// Step, run or reset the selected method.
    fn iterate(&mut self, action: Action) -> Vec<Command> {
        if self.method == Method::Ls {
            self.info("LS has no iterations: select IV or AIV with m");
            return vec![];
        }
        // With a step, run or reset of this method still on its way, the result shown is
        // not the state the engine will act on: the engine decides (a step of a stopped
        // method leaves it as it is).
        let queued = self.pending.contains(&Some(self.method));
        if action != Action::ResetIterations
            && !queued
            && let Some(r) = self.result(self.method)
        {
            let reason = &r.estimate.stop.stop_reason;
            if *reason != StopReason::InProgress {
                self.info(format!(
                    "{} has stopped ({}) after {} iterations; x restarts it from θ⁰",
                    self.method.title(),
                    reason.name(),
                    r.history.len()
                ));
                return vec![];
            }
        }
        self.cursor[self.method] = None;
        self.pending.push_back(Some(self.method));
        vec![match action {
            Action::Step => Command::Step(self.method),
            Action::Run => Command::Run(self.method),
            _ => Command::Reset(self.method),
        }]
    }

    /// Shows the previous or next iteration of the selected method.
    fn browse(&mut self, action: Action) -> Vec<Command> {
        let Some(shown) = self.shown_iteration(self.method) else {
            self.info("no iterations to browse for this method");
            return vec![];
        };
        let last = self.result(self.method).map_or(0, |r| r.history.len());
        let next = if action == Action::PrevIteration {
            shown.saturating_sub(1).max(1)
        } else {
            (shown + 1).min(last)
        };
        self.cursor[self.method] = (next < last).then_some(next);
        self.signals_command()
    }

    /// `+` `-` `<` `>`: the signals screen's window zoomed or moved (elsewhere the plots are
    /// not shown, and nothing moves unseen).
    fn move_time_window(&mut self, action: Action) {
        if self.screen != Screen::Signals {
            self.info("zoom (+ -) and pan (< >) act on the signals screen: v shows it");
            return;
        }
        use super::mode::WindowMove;
        let step = match action {
            Action::ZoomIn => WindowMove::In,
            Action::ZoomOut => WindowMove::Out,
            Action::PanEarlier => WindowMove::Earlier,
            _ => WindowMove::Later,
        };
        let (window, unmoved) = self.time_window.moved(step);
        self.time_window = window;
        if let Some(why) = unmoved {
            self.info(why);
        }
    }

    /// The signals and Monte Carlo screens.
    fn update_screens(&mut self, action: Action) -> Vec<Command> {
        match action {
            Action::ToggleSignals => {
                self.toggle_screen(Screen::Signals);
                self.signals_command()
            }
            Action::CycleResidualAxis => {
                self.residual_axis = self.residual_axis.next();
                let on = if self.screen == Screen::Signals {
                    ""
                } else {
                    " (v shows the signals)"
                };
                self.info(format!(
                    "the residual against {}{on}",
                    self.residual_axis.name()
                ));
                vec![]
            }
            Action::ZoomIn | Action::ZoomOut | Action::PanEarlier | Action::PanLater => {
                self.move_time_window(action);
                vec![]
            }
            Action::ToggleHistory => {
                self.toggle_screen(Screen::History);
                vec![]
            }
            Action::ToggleModel => {
                self.toggle_screen(Screen::Model);
                vec![]
            }
            Action::ToggleMonteCarlo => {
                self.toggle_screen(Screen::MonteCarlo);
                vec![]
            }
            Action::StartMonteCarlo => self.start_monte_carlo(),
            Action::CancelMonteCarlo => {
                if self.mc.as_ref().is_some_and(|m| m.running) {
                    return vec![Command::CancelMonteCarlo];
                }
                self.info("no Monte Carlo is running (g starts one)");
                vec![]
            }
            Action::SetMonteCarloRuns(runs) => {
                self.mc_runs = runs.clamp(1, MC_RUNS_MAX);
                vec![]
            }
            _ => vec![],
        }
    }

    fn start_monte_carlo(&mut self) -> Vec<Command> {
        let config = McConfig::for_settings(&self.raw, &self.settings, NoisePreset::Paper.into());
        let id = self.mc.as_ref().map_or(1, |m| m.id + 1);
        let runs = self.mc_runs;
        self.mc = Some(McView {
            id,
            config: config.clone(),
            runs,
            records: vec![],
            running: true,
            cancelled: false,
        });
        self.screen = Screen::MonteCarlo;
        self.info(format!(
            "Monte Carlo started: {runs} runs of the current settings, paper noise (G stops it)"
        ));
        vec![Command::StartMonteCarlo {
            id,
            config: Box::new(config),
            runs,
        }]
    }

    /// Applies a reply of the engine.
    pub fn receive(&mut self, reply: Reply) -> Vec<Command> {
        // Monte Carlo runs come from their own worker, not as answers to engine jobs.
        if !matches!(reply, Reply::McRun { .. } | Reply::McEnded { .. }) {
            self.pending.pop_front();
        }
        match reply {
            Reply::Results {
                generation,
                settings,
                results,
            } => return self.take_results(generation, *settings, *results),
            Reply::Signals {
                generation,
                signals,
            } => {
                if generation >= self.generation {
                    self.signals = *signals;
                }
            }
            Reply::Saved(path) => {
                if path == self.config_path && self.writing.is_some() {
                    self.written = self.writing.take();
                }
                self.info(format!("written: {}", path.display()));
            }
            Reply::NotWritten(message) => {
                self.writing = None;
                self.error(message);
            }
            Reply::Validated(Ok(v)) => {
                self.info(format!("validated on {} (Esc closes)", v.test.path));
                self.validation = Some(v);
                self.overlay = Some(Overlay::Validation { scroll: 0 });
            }
            Reply::Validated(Err(message)) => self.error(message),
            Reply::Superseded => {}
            Reply::McRun { id, record } => {
                if let Some(mc) = self.mc.as_mut().filter(|m| m.id == id) {
                    mc.records.push(*record);
                }
            }
            Reply::McEnded { id, cancelled } => self.monte_carlo_ended(id, cancelled),
            Reply::Failed {
                generation,
                message,
            } => {
                if generation >= self.generation {
                    self.error(message);
                }
            }
        }
        vec![]
    }

    /// A recompute's results: shown unless a newer knob turn superseded them, the ones
    /// before kept for the marks of what moved; then the signals of the shown method.
    fn take_results(
        &mut self,
        generation: u64,
        settings: Settings,
        results: PerMethod<Option<MethodResult>>,
    ) -> Vec<Command> {
        if generation < self.generation {
            return vec![]; // superseded by a newer knob turn
        }
        // Marks show what the last change moved: keep the results before it.
        if self
            .results
            .as_ref()
            .is_some_and(|old| results_differ(old, &results))
        {
            self.previous = self.results.take();
        }
        self.shown_generation = generation;
        self.settings = settings.clone();
        self.computed = settings;
        self.results = Some(results);
        self.bars_scroll = 0;
        self.signals_command()
    }

    /// The Monte Carlo `id` ended, all its runs done or `cancelled`.
    fn monte_carlo_ended(&mut self, id: u64, cancelled: bool) {
        if let Some(mc) = self.mc.as_mut().filter(|m| m.id == id) {
            mc.running = false;
            mc.cancelled = cancelled;
            let done = mc.records.len();
            self.info(if cancelled {
                format!("Monte Carlo stopped after {done} runs")
            } else {
                format!("Monte Carlo done: {done} runs")
            });
        }
    }

    fn scroll_or_select(&mut self, down: bool) {
        match self.focus {
            Pane::Bars => {
                self.bars_scroll = if down {
                    self.bars_scroll + 1
                } else {
                    self.bars_scroll.saturating_sub(1)
                };
            }
            Pane::Iterations | Pane::Estimates => {}
            Pane::Knobs => {
                let n = Knob::all().len();
                self.selected_knob = if down {
                    (self.selected_knob + 1) % n
                } else {
                    (self.selected_knob + n - 1) % n
                };
            }
        }
    }

    /// One turn: steps until the value in force changes (fp with nd following it has
    /// only the values 0.8·fs/2/nd), or refuses with the reason.
    fn turn(&mut self, up: bool) -> Vec<Command> {
        let knob = self.knob();
        let shown = knob.value(&self.settings, &self.raw);
        let (mut raw, mut settings) = (self.raw.clone(), self.settings.clone());
        for _ in 0..MAX_STEPS_PER_TURN {
            raw = knob.step(&raw, &settings, up);
            match raw.validate(self.fs, &self.file_scalars) {
                Ok(next) if knob.value(&next, &raw) != shown => {
                    return self.knob_change(raw, knob).unwrap_or_else(|e| {
                        self.error(e);
                        vec![]
                    });
                }
                Ok(next) => settings = next,
                Err(e) => {
                    self.error(format!("refused: {e}"));
                    return vec![];
                }
            }
        }
        self.info(format!("{}: no other value in this direction", knob.name()));
        vec![]
    }

    fn apply_text(&mut self, text: &str) -> Vec<Command> {
        let knob = self.knob();
        let shown = knob.value(&self.settings, &self.raw);
        let exact = knob.exact_value(&self.settings, &self.raw);
        if text.trim() == shown && shown != exact {
            // The value as the panel rounds it, typed back: meant as the value in force.
            self.info(format!(
                "{} stays {exact} ({shown} is how the panel shows it)",
                knob.name()
            ));
            return vec![];
        }
        match knob.parse(&self.raw, &self.settings, text) {
            Ok(raw) => {
                let commands = self.knob_change(raw, knob).unwrap_or_else(|e| {
                    self.error(e);
                    vec![]
                });
                self.say_if_adjusted(knob, text);
                commands
            }
            Err(message) => {
                self.error(message);
                vec![]
            }
        }
    }

    /// A typed number that the settings put elsewhere (fp follows the integer nd) is said.
    fn say_if_adjusted(&mut self, knob: Knob, text: &str) {
        if knob.name() != "fp" || self.raw.nd.is_some() {
            return;
        }
        let (Ok(typed), Ok(now)) = (
            text.trim().parse::<f64>(),
            knob.value(&self.settings, &self.raw).parse::<f64>(),
        ) else {
            return;
        };
        if self
            .status
            .as_ref()
            .is_none_or(|s| s.1 != StatusKind::Error)
            && (typed - now).abs() > 1e-9 * typed.abs().max(1.0)
        {
            self.info(format!(
                "{} {typed} is not reachable: {now} is in force (fp = 0.8·fs/2/nd with nd {}; set nd too to keep {typed})",
                knob.name(),
                self.settings.nd()
            ));
        }
    }

    /// [`App::accept`] of settings that may move several knobs at once (undo, reset all),
    /// saying `what` was done and which knobs it moved.
    fn accept_said(&mut self, raw: RawSettings, what: &str) -> Vec<Command> {
        let before = (self.settings.clone(), self.raw.clone());
        let commands = self.accept(raw, self.knob());
        if !commands.is_empty() {
            let moved = knob_moves((&before.0, &before.1), (&self.settings, &self.raw));
            self.info(if moved.is_empty() {
                format!("{what}: no value in force changed")
            } else {
                format!("{what}: {}", moved.join(", "))
            });
        }
        commands
    }

    /// Validates new raw settings; on success asks for a recompute, else keeps the old ones.
    fn accept(&mut self, raw: RawSettings, knob: Knob) -> Vec<Command> {
        match raw.validate(self.fs, &self.file_scalars) {
            Ok(settings) => self.apply(raw, settings, knob),
            Err(e) => {
                self.error(format!("refused: {e}"));
                vec![]
            }
        }
    }

    /// Takes validated settings and asks for a recompute (nothing if they did not change).
    fn apply(&mut self, raw: RawSettings, settings: Settings, knob: Knob) -> Vec<Command> {
        if settings == self.settings && raw == self.raw {
            self.info(format!("{} unchanged", knob.name()));
            return vec![];
        }
        self.undo.push(self.raw.clone());
        self.raw = raw;
        self.settings = settings.clone();
        self.last_knob = Some(knob);
        self.status = None;
        self.cursor = PerMethod::default();
        self.recompute_command(settings)
    }

    /// A recompute for `settings` and the methods run (the next generation).
    fn recompute_command(&mut self, settings: Settings) -> Vec<Command> {
        self.generation += 1;
        self.pending.push_back(None);
        vec![Command::Recompute {
            generation: self.generation,
            settings,
            methods: self.methods.clone(),
        }]
    }

    fn signals_command(&mut self) -> Vec<Command> {
        if self.screen != Screen::Signals || self.results.is_none() {
            return vec![];
        }
        self.pending.push_back(None);
        vec![Command::Signals(self.method, self.cursor[self.method])]
    }

    /// Selects a method (what `m` cycles through), refreshing the signals if shown.
    /// The method after (`forward`) or before the selected one among those run, cycling.
    fn neighbour_method(&self, forward: bool) -> Method {
        let n = self.methods.len();
        let i = self
            .methods
            .iter()
            .position(|&m| m == self.method)
            .unwrap_or(0);
        self.methods[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }]
    }

    /// Adds DIDIM to the methods run, or removes it: the engine runs it on the problem it
    /// has (or drops it), keeping the others as they are.
    fn toggle_didim(&mut self) -> Vec<Command> {
        let mut methods = self.methods.clone();
        if methods.contains(&Method::Didim) {
            methods.retain(|&m| m != Method::Didim);
        } else {
            methods.push(Method::Didim);
        }
        self.set_methods(&methods);
        self.info(if self.methods.contains(&Method::Didim) {
            "DIDIM added: it runs on the next result (d removes it)".to_string()
        } else {
            "DIDIM removed (d adds it back)".to_string()
        });
        self.recompute_command(self.settings.clone())
    }

    pub fn select_method(&mut self, method: Method) -> Vec<Command> {
        self.method = method;
        self.signals_command()
    }

    /// Sets a script knob by name.
    pub fn set_knob(&mut self, name: &str, value: &str) -> Result<Vec<Command>, String> {
        let knob = Knob::by_name(name).ok_or_else(|| {
            let names: Vec<&str> = Knob::all().iter().map(|k| k.name()).collect();
            format!("unknown knob `{name}`; knobs: {}", names.join(", "))
        })?;
        self.update(Action::SelectKnob(knob));
        let raw = knob.parse(&self.raw, &self.settings, value)?;
        self.knob_change(raw, knob)
    }

    /// A change of `knob` to `raw` (a turn, a typed value, a script's `set`): validated and
    /// applied, with the settings it carried along said, and those it carried along before
    /// put back when the knob returns to the value it then left (friction back to symmetric
    /// turns the offset that asymmetric friction turned off on again).
    fn knob_change(&mut self, raw: RawSettings, knob: Knob) -> Result<Vec<Command>, String> {
        let validate = |raw: &RawSettings| {
            raw.validate(self.fs, &self.file_scalars)
                .map_err(|e| in_knob_words(&format!("refused: {e}")))
        };
        let (mut raw, mut settings) = (raw.clone(), validate(&raw));
        let mut restored = None;
        if let Some(c) = self.coupled.take() {
            let back = settings
                .as_ref()
                .is_ok_and(|s| c.knob == knob && knob.value(s, &raw) == c.cause);
            if let (true, Ok(unrestored)) = (back, &settings) {
                let unrestored = (unrestored.clone(), raw.clone());
                raw = c.restored(raw);
                settings = validate(&raw);
                restored = Some((c, unrestored));
            } else {
                self.coupled = Some(c);
            }
        }
        let settings = settings?;
        let before = (self.raw.clone(), knob.value(&self.settings, &self.raw));
        let commands = self.apply(raw, settings, knob);
        if commands.is_empty() {
            return Ok(commands);
        }
        let said = match restored {
            // Said only where the value in force moved (an offset off by default stays off).
            Some((c, (s, r))) => c.described_back((&s, &r), (&self.settings, &self.raw)),
            None => {
                let carried = Coupled::between(knob, before, &self.raw);
                let said = carried.as_ref().map(Coupled::describe);
                self.coupled = carried;
                said
            }
        };
        if let Some(text) = said {
            self.info(text);
        }
        Ok(commands)
    }

    fn info(&mut self, message: impl Into<String>) {
        self.say(message.into(), StatusKind::Info);
    }

    fn error(&mut self, message: impl Into<String>) {
        self.say(in_knob_words(&message.into()), StatusKind::Error);
    }

    /// Shows a message in the status row until the next key, and keeps it for the warnings
    /// window.
    pub fn say(&mut self, message: String, kind: StatusKind) {
        if self.messages.front().is_none_or(|(m, _)| *m != message) {
            self.messages.push_front((message.clone(), kind));
            self.messages.truncate(MESSAGES_KEPT);
        }
        self.status = Some((message, kind));
    }
}

/// A message of the core in the interface's words: each command-line flag of a setting
/// that has a knob (`--offset`, `--no-offset`, `--friction`) becomes the knob's name, and
/// `--model` and `--controller`, which the model screen sets, name that screen and its key.
pub fn in_knob_words(message: &str) -> String {
    let mut text = message.to_string();
    let all = Knob::all();
    // A list setting (θ⁰) has a knob per element, so its flag names no one knob.
    let sole = |k: &Knob| all.iter().filter(|o| o.spec().key == k.spec().key).count() == 1;
    // Longest flag first: `--low-speed` is the start of `--low-speed-margin`.
    let mut knobs: Vec<&Knob> = all.iter().filter(|k| sole(k)).collect();
    knobs.sort_by_key(|k| std::cmp::Reverse(k.spec().flag.len()));
    for knob in knobs {
        let flag = knob.spec().flag;
        for form in [format!("--no-{flag}"), format!("--{flag}")] {
            text = text.replace(&form, knob.name());
        }
    }
    let screen = Action::ToggleModel.info().keys;
    text.replace("--model ", &format!("the model screen ({screen}): "))
        .replace(
            "--controller ",
            &format!("the controller on the model screen ({screen}): "),
        )
}

/// The knobs whose shown value differs between two settings, each said `name old → new`.
fn knob_moves(before: (&Settings, &RawSettings), after: (&Settings, &RawSettings)) -> Vec<String> {
    let mut moves: Vec<String> = Knob::all()
        .iter()
        .filter_map(|k| {
            let (old, new) = (k.value(before.0, before.1), k.value(after.0, after.1));
            (old != new).then(|| format!("{} {old} → {new}", k.name()))
        })
        .collect();
    // The model editor's terms and law are no knobs, and move too (undo said "no value in
    // force changed" while the ripple came back).
    let (old, new) = (before.0.model().text(), after.0.model().text());
    if old != new {
        moves.push(format!("model `{old}` → `{new}`"));
    }
    let law = |s: &Settings| crate::simulation::law_text(&s.controller().law);
    let (old, new) = (law(before.0), law(after.0));
    if old != new {
        moves.push(format!("controller `{old}` → `{new}`"));
    }
    moves
}

/// True if any estimate or iteration count differs between two result sets.
fn results_differ(
    a: &PerMethod<Option<MethodResult>>,
    b: &PerMethod<Option<MethodResult>>,
) -> bool {
    Method::EVERY.iter().any(|&m| match (&a[m], &b[m]) {
        (Some(x), Some(y)) => {
            x.estimate.theta != y.estimate.theta || x.history.len() != y.history.len()
        }
        (None, None) => false,
        _ => true,
    })
}

//! The excitation screen's view state: the design knobs, the joint plotted, the lower pane,
//! and the last study the worker sent. Keys change the knobs and ask for a new design; a
//! study of an older request is dropped.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use crate::robot::excitation_design::DesignCriterion;
use crate::robot::excitation_study::ExcitationStudy;
use crate::tui::theme::Theme;

/// A knob of the excitation screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExciteKnob {
    Harmonics,
    Frequency,
    Duration,
    Criterion,
}

impl ExciteKnob {
    pub const ALL: [ExciteKnob; 4] = [
        ExciteKnob::Harmonics,
        ExciteKnob::Frequency,
        ExciteKnob::Duration,
        ExciteKnob::Criterion,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ExciteKnob::Harmonics => "harmonics",
            ExciteKnob::Frequency => "frequency",
            ExciteKnob::Duration => "duration",
            ExciteKnob::Criterion => "criterion",
        }
    }
}

/// The base frequencies and record lengths the knobs step through.
pub const FREQUENCIES: [f64; 11] = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0, 2.0];
pub const DURATIONS: [f64; 8] = [10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1800.0];
const CRITERIA: [DesignCriterion; 3] = [
    DesignCriterion::Condition,
    DesignCriterion::DOptimal,
    DesignCriterion::WorstSigma,
];

/// What a design is asked with: the knobs' values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExciteKnobs {
    pub harmonics: usize,
    pub frequency: f64,
    /// The record's length asked, s (rounded to whole periods when designed).
    pub duration: f64,
    pub criterion: DesignCriterion,
}

/// What the lower pane shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitePane {
    Limits,
    Sigma,
}

/// The excitation screen's state.
pub struct ExciteApp {
    pub robot: String,
    pub joints: Vec<String>,
    pub position_units: Vec<&'static str>,
    /// Each joint's position limits (lower, upper).
    pub ranges: Vec<(f64, f64)>,
    pub knobs: ExciteKnobs,
    pub start_knobs: ExciteKnobs,
    pub knob: usize,
    pub joint: usize,
    pub pane: ExcitePane,
    pub scroll: usize,
    /// The request the shown study answers, and the last one asked.
    pub shown: Option<u64>,
    pub asked: u64,
    pub study: Option<ExcitationStudy>,
    /// What the rows' noise was taken from, and the filters (for the σ pane's title).
    pub noise: String,
    pub filters: String,
    pub status: Option<(String, bool)>,
    pub help: bool,
    pub quit: bool,
    pub theme: Theme,
    pub ascii: bool,
    /// Where `w` writes the trajectory.
    pub out: String,
}

impl ExciteApp {
    pub fn new(robot: String, joints: Vec<String>, knobs: ExciteKnobs, theme: Theme) -> Self {
        ExciteApp {
            position_units: vec!["rad"; joints.len()],
            ranges: vec![(-std::f64::consts::PI, std::f64::consts::PI); joints.len()],
            robot,
            joints,
            knobs,
            start_knobs: knobs,
            knob: 0,
            joint: 0,
            pane: ExcitePane::Limits,
            scroll: 0,
            shown: None,
            asked: 0,
            study: None,
            noise: String::new(),
            filters: String::new(),
            status: None,
            help: false,
            quit: false,
            theme,
            ascii: false,
            out: "excite.csv".into(),
        }
    }

    /// Whether a design asked for has not come back yet.
    pub fn designing(&self) -> bool {
        self.shown != Some(self.asked)
    }

    /// The first request: the knobs as started.
    pub fn start(&mut self) -> (u64, ExciteKnobs) {
        self.asked = 1;
        (self.asked, self.knobs)
    }

    /// A study, or a failed design, of request `generation`: kept when it answers the
    /// last request (an older one is dropped).
    pub fn receive(&mut self, generation: u64, result: Result<ExcitationStudy, String>) {
        if generation != self.asked {
            return;
        }
        self.shown = Some(generation);
        match result {
            Ok(study) => {
                self.study = Some(study);
                self.status = None;
            }
            Err(message) => self.status = Some((message, true)),
        }
    }

    /// What `key` does; a new request when the knobs changed, `Write` when `w` was pressed.
    pub fn key(&mut self, key: KeyEvent) -> KeyOutcome {
        // Ctrl or Alt with a letter is never the plain key (shell habits over SSH).
        if key
            .modifiers
            .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT)
        {
            if key.code == KeyCode::Char('c') && key.modifiers.contains(KeyModifiers::CONTROL) {
                self.quit = true;
            }
            return KeyOutcome::Nothing;
        }
        if self.help {
            if matches!(
                key.code,
                KeyCode::Char('?' | 'q') | KeyCode::Esc | KeyCode::Enter
            ) {
                self.help = false;
            }
            return KeyOutcome::Nothing;
        }
        self.status = None;
        match key.code {
            KeyCode::Char('q') => self.quit = true,
            KeyCode::Char('?') => self.help = true,
            KeyCode::Up | KeyCode::Char('k') => self.knob = self.knob.saturating_sub(1),
            KeyCode::Down | KeyCode::Char('j') => {
                self.knob = (self.knob + 1).min(ExciteKnob::ALL.len() - 1)
            }
            KeyCode::Left | KeyCode::Char('h') => return self.turn(-1),
            KeyCode::Right | KeyCode::Char('l') => return self.turn(1),
            KeyCode::Char('R') => return self.reset(),
            KeyCode::Char(']') => self.joint = (self.joint + 1) % self.joints.len().max(1),
            KeyCode::Char('[') => {
                self.joint = (self.joint + self.joints.len().max(1) - 1) % self.joints.len().max(1)
            }
            KeyCode::Char('v') => {
                self.pane = match self.pane {
                    ExcitePane::Limits => ExcitePane::Sigma,
                    ExcitePane::Sigma => ExcitePane::Limits,
                }
            }
            KeyCode::PageDown | KeyCode::Char('}') => self.scroll += 1,
            KeyCode::PageUp | KeyCode::Char('{') => self.scroll = self.scroll.saturating_sub(1),
            KeyCode::Char('w') => return self.write(),
            KeyCode::Esc => self.say("Esc does not quit here: q quits".into(), false),
            _ => {}
        }
        KeyOutcome::Nothing
    }

    /// The selected knob one step up or down; a new request when its value moved.
    fn turn(&mut self, step: i32) -> KeyOutcome {
        let before = self.knobs;
        let k = &mut self.knobs;
        match ExciteKnob::ALL[self.knob] {
            ExciteKnob::Harmonics => {
                k.harmonics = (k.harmonics as i32 + step).clamp(2, 20) as usize;
            }
            ExciteKnob::Frequency => k.frequency = stepped(&FREQUENCIES, k.frequency, step),
            ExciteKnob::Duration => k.duration = stepped(&DURATIONS, k.duration, step),
            ExciteKnob::Criterion => {
                let at = CRITERIA.iter().position(|c| *c == k.criterion).unwrap_or(0);
                k.criterion = CRITERIA[(at as i32 + step).rem_euclid(3) as usize];
            }
        }
        if self.knobs == before {
            self.say(
                format!(
                    "{} is at the end of its range",
                    ExciteKnob::ALL[self.knob].name()
                ),
                false,
            );
            return KeyOutcome::Nothing;
        }
        self.ask()
    }

    fn reset(&mut self) -> KeyOutcome {
        if self.knobs == self.start_knobs {
            self.say("every knob is at its start".into(), false);
            return KeyOutcome::Nothing;
        }
        self.knobs = self.start_knobs;
        self.say(
            "R: harmonics, frequency, duration and criterion back to the start".into(),
            false,
        );
        self.ask()
    }

    fn ask(&mut self) -> KeyOutcome {
        self.asked += 1;
        KeyOutcome::Design(self.asked, self.knobs)
    }

    fn write(&mut self) -> KeyOutcome {
        if self.designing() || self.study.is_none() {
            self.say(
                "no design to write yet: w writes the design shown once it is done".into(),
                true,
            );
            return KeyOutcome::Nothing;
        }
        KeyOutcome::Write
    }

    pub fn say(&mut self, message: String, warning: bool) {
        self.status = Some((message, warning));
    }

    /// The knob's value as the panel shows it.
    pub fn knob_text(&self, knob: ExciteKnob) -> String {
        match knob {
            ExciteKnob::Harmonics => self.knobs.harmonics.to_string(),
            ExciteKnob::Frequency => format!("{} Hz", self.knobs.frequency),
            ExciteKnob::Duration => format!("{} s", self.knobs.duration),
            ExciteKnob::Criterion => self.knobs.criterion.name().to_string(),
        }
    }
}

/// What a key asks of the loop around the app.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyOutcome {
    Nothing,
    /// Design with these knobs, as request `u64`.
    Design(u64, ExciteKnobs),
    /// Write the design shown.
    Write,
}

/// The value of `values` `step` places from the one nearest `now`, held at the ends.
fn stepped(values: &[f64], now: f64, step: i32) -> f64 {
    let at = values
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - now).abs().total_cmp(&(b.1 - now).abs()))
        .map_or(0, |(i, _)| i);
    values[(at as i32 + step).clamp(0, values.len() as i32 - 1) as usize]
}

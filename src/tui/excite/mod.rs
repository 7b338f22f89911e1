//! The excitation screen (`idim robot excite --robot R.toml --tui`): the design of
//! [`crate::robot::excitation_study`] with its knobs — harmonics, base frequency, record
//! length, criterion — each turn redesigning on a worker thread while the last design stays
//! on screen; the selected joint's motion between its limits, each joint's use of its
//! limits, the predicted σ table; `w` writes the trajectory shown.
//!
//! It needs no record: it is what a user runs before the first one, so it stands beside the
//! robot interface (which opens a record) rather than inside it, with the same keys where
//! both have the action (↑↓ knob, ←→ turn, [ ] joint, v pane, w write, R reset, ? help,
//! q quit; Ctrl or Alt with a letter is never the letter).

pub mod app;
pub mod view;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Duration;

use crossterm::event::{self, Event, KeyEventKind};

use super::TuiError;
use crate::robot::RobotDescription;
use crate::robot::base_parameters::BaseParameters;
use crate::robot::excitation_design::DesignSpec;
use crate::robot::excitation_prediction::RowNoise;
use crate::robot::excitation_study::{
    ExcitationStudy, StudyAsk, study_excitation, whole_period_samples,
};
use crate::robot::identify::RobotSettings;
use crate::robot::simulate::Stepping;
use app::{ExciteApp, ExciteKnobs, KeyOutcome};

/// What every design of one screen shares.
#[derive(Clone)]
pub struct ExciteInputs {
    pub robot: Arc<RobotDescription>,
    pub base: Arc<BaseParameters>,
    pub settings: RobotSettings,
    pub noise: RowNoise,
    /// The spec's other numbers (starts, seed, iterations, margin); the knobs set the rest.
    pub spec: DesignSpec,
    pub stepping: Stepping,
    /// The filters the prediction's rows are made with, as a person reads them.
    pub filters: String,
}

impl ExciteInputs {
    /// The study the knobs ask for.
    pub fn study(&self, knobs: &ExciteKnobs) -> Result<ExcitationStudy, String> {
        self.study_unless(knobs, &|| false)
    }

    /// [`ExciteInputs::study`], given up as soon as `superseded` says so.
    pub fn study_unless(
        &self,
        knobs: &ExciteKnobs,
        superseded: &(dyn Fn() -> bool + Sync),
    ) -> Result<ExcitationStudy, String> {
        let spec = DesignSpec {
            frequency: knobs.frequency,
            harmonics: knobs.harmonics,
            criterion: knobs.criterion,
            ..self.spec.clone()
        };
        let samples = whole_period_samples(knobs.duration, knobs.frequency, self.stepping.ts);
        let ask = StudyAsk {
            spec,
            samples,
            stepping: self.stepping,
        };
        study_excitation(
            &self.robot,
            &self.base,
            &self.settings,
            &self.noise,
            &ask,
            superseded,
        )
        .map_err(|e| e.to_string())
    }
}

/// The screen's app for `inputs`, its knobs at `knobs`.
pub fn app_for(inputs: &ExciteInputs, knobs: ExciteKnobs, theme: super::theme::Theme) -> ExciteApp {
    let chain = &inputs.robot.model.chain;
    let mut app = ExciteApp::new(chain.name.clone(), chain.joint_names(), knobs, theme);
    app.position_units = chain
        .joints
        .iter()
        .map(|j| j.kind.position_unit())
        .collect();
    app.ranges = inputs
        .robot
        .limits
        .iter()
        .map(|l| (l.lower, l.upper))
        .collect();
    app.noise = inputs.noise.source.clone();
    app.filters = inputs.filters.clone();
    app
}

/// A worker that designs on its own thread, always the newest request it holds; a design
/// a newer request supersedes is given up at once (its answer would be dropped).
struct DesignWorker {
    requests: Sender<(u64, ExciteKnobs)>,
    replies: Receiver<(u64, Result<ExcitationStudy, String>)>,
    /// The newest request sent.
    newest: Arc<AtomicU64>,
}

impl DesignWorker {
    fn start(inputs: ExciteInputs) -> Self {
        let (requests, asked) = channel::<(u64, ExciteKnobs)>();
        let (answer, replies) = channel();
        let newest = Arc::new(AtomicU64::new(0));
        let seen = newest.clone();
        std::thread::spawn(move || {
            while let Ok(mut request) = asked.recv() {
                // Requests superseded while the last design ran are never designed.
                while let Ok(newer) = asked.try_recv() {
                    request = newer;
                }
                let (generation, knobs) = request;
                let superseded = || seen.load(Ordering::Relaxed) != generation;
                let study = inputs.study_unless(&knobs, &superseded);
                if answer.send((generation, study)).is_err() {
                    return;
                }
            }
        });
        DesignWorker {
            requests,
            replies,
            newest,
        }
    }

    fn send(&self, (generation, knobs): (u64, ExciteKnobs)) {
        self.newest.store(generation, Ordering::Relaxed);
        let _ = self.requests.send((generation, knobs));
    }
}

/// Writes the trajectory shown to `app.out`, and says so.
fn write_shown(app: &mut ExciteApp, inputs: &ExciteInputs, protected: &[PathBuf]) {
    let Some(study) = &app.study else {
        return;
    };
    let joints = inputs.robot.model.chain.joint_names();
    let samples = study.reference.first().map_or(0, Vec::len);
    let header = vec![
        format!(
            "written by the excitation screen of idim for {}",
            inputs.robot.path.display()
        ),
        format!(
            "criterion {} = {}, condition number of the base regressor {:.1}, seed {}",
            study.design.criterion.name(),
            study.design.value,
            study.condition,
            inputs.spec.seed
        ),
    ];
    let text = crate::robot::excitation_file::trajectory_csv(
        &study.design.trajectory,
        &joints,
        inputs.stepping.ts,
        samples,
        &header,
    );
    let out = PathBuf::from(&app.out);
    let inputs: Vec<&std::path::Path> = protected.iter().map(PathBuf::as_path).collect();
    match crate::output::write_output(&out, text.as_bytes(), &inputs) {
        Ok(()) => app.say(
            format!("wrote {samples} samples to {}", out.display()),
            false,
        ),
        Err(e) => app.say(format!("{}: not written: {e}", out.display()), true),
    }
}

/// The interactive screen; the files `protected` are never written over by `w`.
pub fn run(
    mut app: ExciteApp,
    inputs: ExciteInputs,
    protected: Vec<PathBuf>,
) -> Result<(), TuiError> {
    let (mut terminal, _guard) = super::open_terminal(false)?;
    let worker = DesignWorker::start(inputs.clone());
    worker.send(app.start());
    let mut split_escape = super::action::SplitEscape::default();
    let mut redraw = super::redraw::Redraw::default();
    while !app.quit {
        let size = terminal.size()?;
        if redraw.due((size.width, size.height), None) {
            terminal.draw(|f| view::render(&app, f))?;
        }
        if event::poll(Duration::from_millis(25))? {
            redraw.changed();
            match event::read()? {
                Event::Key(key) if key.kind == KeyEventKind::Press => {
                    if let Some(key) = split_escape.filter(key, std::time::Instant::now()) {
                        match app.key(key) {
                            KeyOutcome::Design(generation, knobs) => {
                                worker.send((generation, knobs))
                            }
                            KeyOutcome::Write => write_shown(&mut app, &inputs, &protected),
                            KeyOutcome::Nothing => {}
                        }
                    }
                }
                Event::Paste(_) => app.say("a paste does nothing here".into(), false),
                _ => {}
            }
        }
        while let Ok((generation, result)) = worker.replies.try_recv() {
            app.receive(generation, result);
            redraw.changed();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::app::{ExciteKnob, ExcitePane};
    use super::*;
    use crate::robot::excitation_design::DesignCriterion;
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

    fn planar_inputs() -> ExciteInputs {
        let robot = RobotDescription::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/robots/planar_2r.toml"
        )))
        .unwrap();
        let base = BaseParameters::of_model(&robot.model, 60, 1);
        let settings = crate::robot::options::RobotOptions::default()
            .settings_for(&robot, 1e-3)
            .unwrap();
        ExciteInputs {
            robot: Arc::new(robot),
            base: Arc::new(base),
            filters: crate::report::excitation::filters_text(&settings),
            settings,
            noise: RowNoise::white(&[0.5, 0.5]),
            spec: DesignSpec {
                frequency: 0.1,
                harmonics: 5,
                criterion: DesignCriterion::Condition,
                starts: 2,
                seed: 1,
                iterations: 20,
                noise_sd: vec![0.5, 0.5],
                margin: 0.95,
            },
            stepping: Stepping::default(),
        }
    }

    fn knobs() -> ExciteKnobs {
        ExciteKnobs {
            harmonics: 5,
            frequency: 0.1,
            duration: 20.0,
            criterion: DesignCriterion::Condition,
        }
    }

    fn press(app: &mut ExciteApp, code: KeyCode, modifiers: KeyModifiers) -> KeyOutcome {
        app.key(KeyEvent::new(code, modifiers))
    }

    fn screen(app: &ExciteApp, width: u16, height: u16) -> String {
        let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
        terminal.draw(|f| view::render(app, f)).unwrap();
        let buffer = terminal.backend().buffer();
        (0..height)
            .map(|y| {
                (0..width)
                    .map(|x| buffer[(x, y)].symbol().to_string())
                    .collect::<String>()
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// A burst of turns asks for one design per turn, and only the last one's answer is
    /// shown: an older answer arriving after it is dropped.
    #[test]
    fn a_burst_of_turns_shows_only_the_last_design() {
        let inputs = planar_inputs();
        let mut app = app_for(&inputs, knobs(), crate::tui::theme::Theme::default_theme());
        let (first, start) = app.start();
        press(&mut app, KeyCode::Down, KeyModifiers::NONE);
        let mut last = None;
        for _ in 0..30 {
            if let KeyOutcome::Design(g, k) = press(&mut app, KeyCode::Right, KeyModifiers::NONE) {
                last = Some((g, k));
            }
        }
        let (generation, asked) = last.unwrap();
        assert_eq!(asked.frequency, 2.0, "held at the top of its range");
        assert!(app.designing());
        app.receive(generation, inputs.study(&asked));
        app.receive(first, inputs.study(&start));
        assert!(!app.designing());
        let shown = app.study.as_ref().unwrap();
        assert_eq!(shown.design.trajectory.frequency, 2.0);
        assert_eq!(app.knob_text(ExciteKnob::Frequency), "2 Hz");
    }

    /// A design a newer request supersedes gives up at once, saying so.
    #[test]
    fn a_superseded_design_gives_up() {
        let inputs = planar_inputs();
        let started = std::time::Instant::now();
        let error = inputs.study_unless(&knobs(), &|| true).unwrap_err();
        assert!(error.contains("superseded"), "{error}");
        assert!(started.elapsed().as_secs_f64() < 0.5);
    }

    /// Ctrl or Alt with a letter is never the letter: Ctrl-W writes nothing, Ctrl-R resets
    /// nothing; Ctrl-C quits.
    #[test]
    fn control_keys_do_not_act_as_letters() {
        let inputs = planar_inputs();
        let mut app = app_for(&inputs, knobs(), crate::tui::theme::Theme::default_theme());
        let (g, k) = app.start();
        app.receive(g, inputs.study(&k));
        press(&mut app, KeyCode::Right, KeyModifiers::NONE);
        for c in ['w', 'r', 'R', 'v', 'q', 'l'] {
            for m in [KeyModifiers::CONTROL, KeyModifiers::ALT] {
                assert_eq!(
                    press(&mut app, KeyCode::Char(c), m),
                    KeyOutcome::Nothing,
                    "{m:?}-{c}"
                );
            }
        }
        assert!(!app.quit);
        assert_eq!(app.pane, ExcitePane::Limits);
        assert_eq!(app.knobs.harmonics, 6);
        press(&mut app, KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert!(app.quit);
    }

    /// The screen draws at every size a user has, from 60×20 to 160×48, and says when it
    /// is too small; a design shows its conditioning, its motion and both lower panes.
    #[test]
    fn the_screen_draws_at_every_size() {
        let inputs = planar_inputs();
        let mut app = app_for(&inputs, knobs(), crate::tui::theme::Theme::default_theme());
        let (g, k) = app.start();
        assert!(screen(&app, 60, 20).contains("no design yet"));
        app.receive(g, inputs.study(&k));
        for (w, h) in [(60, 20), (80, 24), (100, 30), (160, 48)] {
            let text = screen(&app, w, h);
            assert!(text.contains("condition"), "{w}x{h}:\n{text}");
            assert!(
                text.contains("shoulder over one period"),
                "{w}x{h}:\n{text}"
            );
            assert!(
                text.contains("2.500") && text.contains("-2.500"),
                "{w}x{h}:\n{text}"
            );
            assert!(text.contains("elbow"), "{w}x{h}:\n{text}");
        }
        press(&mut app, KeyCode::Char('v'), KeyModifiers::NONE);
        let text = screen(&app, 100, 30);
        assert!(
            text.contains("predicted σ of LS") && text.contains("mxR.shoulder"),
            "{text}"
        );
        press(&mut app, KeyCode::Char('?'), KeyModifiers::NONE);
        assert!(screen(&app, 60, 20).contains("quit (Esc does not)"));
        assert!(screen(&app, 59, 20).contains("terminal too small: 59x20"));
    }
}

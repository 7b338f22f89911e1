//! The model editor (`M`): one row per term of the vocabulary, present in the model or
//! not, and one row for the controller's law. Enter types a row's text, starting from the
//! term as the model has it (or its example, to add it); an empty text removes the term.
//! What is typed is read by the same grammar as `--model` and `--controller`, checked as
//! every setting is, and recomputed like a knob turn.

use super::{Action, App, Command, Entry};
use crate::model::{Model, TERM_NAMES, Terms, parse_terms, term_example, term_text};
use crate::settings::RawSettings;
use crate::simulation::{law_text, parse_law};

/// One row of the editor, as the view shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRow {
    /// The term's name, or `controller`.
    pub name: &'static str,
    /// The term's text in the model (its example when absent), or the law's text.
    pub text: String,
    /// True where the model has the term (always for the controller).
    pub present: bool,
}

impl App {
    /// The editor's rows: the vocabulary in grammar order, then the controller.
    pub fn model_rows(&self) -> Vec<ModelRow> {
        let terms = self.settings.model().terms();
        let mut rows: Vec<ModelRow> = TERM_NAMES
            .iter()
            .map(|&name| {
                let term = terms.iter().find(|t| t.name() == name);
                ModelRow {
                    name,
                    text: term.map_or_else(|| term_example(name), term_text),
                    present: term.is_some(),
                }
            })
            .collect();
        rows.push(ModelRow {
            name: "controller",
            text: law_text(&self.settings.controller().law),
            present: true,
        });
        rows
    }

    /// The selected row of the editor.
    pub fn model_row(&self) -> usize {
        self.model_row
    }

    /// What an action does on the editor's screen; None where it acts as elsewhere.
    pub(super) fn update_model_editor(&mut self, action: Action) -> Option<Vec<Command>> {
        let rows = self.model_rows().len();
        match action {
            Action::Up | Action::Down => {
                self.model_row = if action == Action::Down {
                    (self.model_row + 1) % rows
                } else {
                    (self.model_row + rows - 1) % rows
                };
                Some(vec![])
            }
            Action::Edit => {
                let row = &self.model_rows()[self.model_row.min(rows - 1)];
                self.editing = Some(if row.present || row.name == "controller" {
                    row.text.clone()
                } else {
                    term_example(row.name)
                });
                self.entry = Entry::ModelRow(self.model_row);
                Some(vec![])
            }
            // What acts on this screen, or on none: quitting, the windows, undo, saving
            // and going back.
            Action::Quit
            | Action::Cancel
            | Action::ToggleModel
            | Action::ToggleHelp
            | Action::ToggleWarnings
            | Action::ShowCommandLine
            | Action::Undo
            | Action::SaveConfig => None,
            // The knobs, the methods and the results are not on screen: nothing changes
            // unseen behind it.
            _ => {
                self.info("on the model editor: ↑↓ select, Enter edits, M goes back");
                Some(vec![])
            }
        }
    }

    /// Applies the text typed on row `row`: the term replaced, added or (empty) removed,
    /// or the controller's law set.
    pub(super) fn apply_model_row(&mut self, row: usize, text: &str) -> Vec<Command> {
        let Some(name) = self.model_rows().get(row).map(|r| r.name) else {
            return vec![];
        };
        let raw = if name == "controller" {
            self.with_law(text)
        } else {
            self.with_term(name, text)
        };
        match raw.and_then(|raw| self.apply_raw(raw)) {
            Ok(commands) => commands,
            Err(message) => {
                self.error(message);
                vec![]
            }
        }
    }

    /// The raw settings with `name`'s term replaced by `text` (added if the model has none,
    /// removed if `text` is empty). The shorthands are folded into the declared model.
    fn with_term(&self, name: &str, text: &str) -> Result<RawSettings, String> {
        let mut terms = self.settings.model().terms().to_vec();
        let typed = text.trim();
        let at = terms.iter().position(|t| t.name() == name);
        let new = if typed.is_empty() {
            vec![]
        } else {
            parse_terms(typed).map_err(|e| format!("{name}: {e}"))?
        };
        if let Some(term) = new.first()
            && (new.len() != 1 || term.name() != name)
        {
            return Err(format!(
                "{name}: expected one {name} term, e.g. {}",
                term_example(name)
            ));
        }
        match (at, new.first()) {
            (Some(i), Some(term)) => terms[i] = *term,
            (Some(i), None) => {
                terms.remove(i);
            }
            (None, Some(term)) => terms.push(*term),
            (None, None) => return Err(format!("the model has no {name} term to remove")),
        }
        Model::new(terms.clone()).map_err(|e| format!("model: {e}"))?;
        Ok(RawSettings {
            model: Some(Terms(terms)),
            friction: None,
            offset: None,
            theta0: None,
            ..self.raw.clone()
        })
    }

    /// The raw settings with the controller's law `text`.
    fn with_law(&self, text: &str) -> Result<RawSettings, String> {
        let law = parse_law(text).map_err(|e| format!("controller: {e}"))?;
        Ok(RawSettings {
            controller: Some(law),
            ..self.raw.clone()
        })
    }

    /// Checks `raw` as every setting is and recomputes with it (undo puts it back).
    fn apply_raw(&mut self, raw: RawSettings) -> Result<Vec<Command>, String> {
        let settings = raw
            .validate(self.fs, &self.file_scalars)
            .map_err(|e| super::in_knob_words(&format!("refused: {e}")))?;
        if settings == self.settings {
            self.info("the model and the controller are unchanged");
            return Ok(vec![]);
        }
        self.undo.push(self.raw.clone());
        self.raw = raw;
        self.settings = settings.clone();
        self.last_knob = None;
        self.cursor = crate::method::PerMethod::default();
        self.info(format!(
            "model: {}; controller: {}",
            self.settings.model().text(),
            law_text(&self.settings.controller().law)
        ));
        Ok(self.recompute_command(settings))
    }
}

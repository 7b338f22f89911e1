//! Named actions and the key map. The help screen, the key hints and the script language
//! all read the same table, so a key and its description cannot drift apart.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Everything the user can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    Quit,
    ToggleHelp,
    NextPane,
    PrevPane,
    Up,
    Down,
    Decrease,
    Increase,
    Edit,
    Cancel,
    ResetKnob,
    Step,
    Run,
    PrevIteration,
    NextIteration,
    ResetIterations,
    NextMethod,
    ToggleAllMethods,
    ToggleSignals,
    SaveConfig,
    ScrollUp,
    ScrollDown,
    ToggleMonteCarlo,
    StartMonteCarlo,
    CancelMonteCarlo,
    ToggleWarnings,
    /// Select a knob (scripts: `select knob NAME`; the mouse).
    SelectKnob(super::knobs::Knob),
    /// Select a method (scripts: `select method NAME`).
    SelectMethod(crate::method::Method),
    /// Runs of the next Monte Carlo (scripts: `mc_runs N`).
    SetMonteCarloRuns(usize),
}

/// One row of the action table: name (scripts), keys (as shown), description (help).
pub struct ActionInfo {
    pub action: Action,
    pub name: &'static str,
    pub keys: &'static str,
    pub description: &'static str,
}

/// The action table.
pub const ACTIONS: &[ActionInfo] = &[
    ActionInfo {
        action: Action::Up,
        name: "up",
        keys: "↑ k",
        description: "select the previous knob (or scroll the focused pane)",
    },
    ActionInfo {
        action: Action::Down,
        name: "down",
        keys: "↓ j",
        description: "select the next knob (or scroll the focused pane)",
    },
    ActionInfo {
        action: Action::Decrease,
        name: "decrease",
        keys: "← h",
        description: "turn the selected knob down / previous choice",
    },
    ActionInfo {
        action: Action::Increase,
        name: "increase",
        keys: "→ l",
        description: "turn the selected knob up / next choice",
    },
    ActionInfo {
        action: Action::Edit,
        name: "edit",
        keys: "Enter",
        description: "type a value for the selected knob (Enter applies, Esc cancels)",
    },
    ActionInfo {
        action: Action::ResetKnob,
        name: "reset_knob",
        keys: "r",
        description: "put the selected knob back to its default",
    },
    ActionInfo {
        action: Action::NextMethod,
        name: "next_method",
        keys: "m",
        description: "select the next method (LS, IV, AIV) for the bars and iterations",
    },
    ActionInfo {
        action: Action::Step,
        name: "step",
        keys: "s",
        description: "take one more iteration of the selected method",
    },
    ActionInfo {
        action: Action::Run,
        name: "run",
        keys: "S",
        description: "run the selected method to its stop",
    },
    ActionInfo {
        action: Action::PrevIteration,
        name: "prev_iteration",
        keys: "[",
        description: "show the previous iteration of the selected method",
    },
    ActionInfo {
        action: Action::NextIteration,
        name: "next_iteration",
        keys: "]",
        description: "show the next iteration of the selected method",
    },
    ActionInfo {
        action: Action::ResetIterations,
        name: "reset_iterations",
        keys: "x",
        description: "restart the selected method from θ⁰ (then step with s)",
    },
    ActionInfo {
        action: Action::ToggleAllMethods,
        name: "toggle_all_methods",
        keys: "a",
        description: "bars of all three methods side by side, or of the selected one",
    },
    ActionInfo {
        action: Action::ToggleSignals,
        name: "toggle_signals",
        keys: "v",
        description: "switch between the main screen and the signals",
    },
    ActionInfo {
        action: Action::ToggleWarnings,
        name: "warnings",
        keys: "!",
        description: "show or hide every warning of the results, in full",
    },
    ActionInfo {
        action: Action::ToggleMonteCarlo,
        name: "toggle_monte_carlo",
        keys: "c",
        description: "switch to the Monte Carlo screen (and back)",
    },
    ActionInfo {
        action: Action::StartMonteCarlo,
        name: "start_monte_carlo",
        keys: "g",
        description: "start a Monte Carlo of the current settings (paper noise)",
    },
    ActionInfo {
        action: Action::CancelMonteCarlo,
        name: "cancel_monte_carlo",
        keys: "G",
        description: "stop the running Monte Carlo (the runs done stay)",
    },
    ActionInfo {
        action: Action::NextPane,
        name: "next_pane",
        keys: "Tab",
        description: "focus the next pane",
    },
    ActionInfo {
        action: Action::PrevPane,
        name: "prev_pane",
        keys: "S-Tab",
        description: "focus the previous pane",
    },
    ActionInfo {
        action: Action::ScrollUp,
        name: "scroll_up",
        keys: "PgUp",
        description: "scroll the autocorrelation bars up",
    },
    ActionInfo {
        action: Action::ScrollDown,
        name: "scroll_down",
        keys: "PgDn",
        description: "scroll the autocorrelation bars down",
    },
    ActionInfo {
        action: Action::SaveConfig,
        name: "save",
        keys: "w",
        description: "write the settings to the --config file (default idim.toml)",
    },
    ActionInfo {
        action: Action::ToggleHelp,
        name: "help",
        keys: "?",
        description: "show or hide this help",
    },
    ActionInfo {
        action: Action::Cancel,
        name: "cancel",
        keys: "Esc",
        description: "cancel typing, close help, or quit",
    },
    ActionInfo {
        action: Action::Quit,
        name: "quit",
        keys: "q C-c",
        description: "quit (the terminal is restored)",
    },
];

impl Action {
    /// Looks an action up by its script name.
    pub fn by_name(name: &str) -> Option<Action> {
        ACTIONS.iter().find(|a| a.name == name).map(|a| a.action)
    }

    /// The table row of this action.
    pub fn info(self) -> &'static ActionInfo {
        ACTIONS
            .iter()
            .find(|a| a.action == self)
            .expect("every action is in the table")
    }
}

/// The action a key press stands for, outside text entry.
pub fn action_for_key(key: KeyEvent) -> Option<Action> {
    if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
        return Some(Action::Quit);
    }
    Some(match key.code {
        KeyCode::Up | KeyCode::Char('k') => Action::Up,
        KeyCode::Down | KeyCode::Char('j') => Action::Down,
        KeyCode::Left | KeyCode::Char('h') => Action::Decrease,
        KeyCode::Right | KeyCode::Char('l') => Action::Increase,
        KeyCode::Enter => Action::Edit,
        KeyCode::Char('r') => Action::ResetKnob,
        KeyCode::Char('m') => Action::NextMethod,
        KeyCode::Char('s') => Action::Step,
        KeyCode::Char('S') => Action::Run,
        KeyCode::Char('[') => Action::PrevIteration,
        KeyCode::Char(']') => Action::NextIteration,
        KeyCode::Char('x') => Action::ResetIterations,
        KeyCode::Char('a') => Action::ToggleAllMethods,
        KeyCode::Char('v') => Action::ToggleSignals,
        KeyCode::Char('c') => Action::ToggleMonteCarlo,
        KeyCode::Char('g') => Action::StartMonteCarlo,
        KeyCode::Char('G') => Action::CancelMonteCarlo,
        KeyCode::Tab => Action::NextPane,
        KeyCode::BackTab => Action::PrevPane,
        KeyCode::PageUp => Action::ScrollUp,
        KeyCode::PageDown => Action::ScrollDown,
        KeyCode::Char('w') => Action::SaveConfig,
        KeyCode::Char('?') => Action::ToggleHelp,
        KeyCode::Char('!') => Action::ToggleWarnings,
        KeyCode::Esc => Action::Cancel,
        KeyCode::Char('q') => Action::Quit,
        _ => return None,
    })
}

/// Parses a key name of a script (`j`, `Enter`, `Esc`, `Tab`, `Up`, `C-c`, …).
pub fn parse_key(name: &str) -> Option<KeyEvent> {
    let code = match name {
        "Enter" => KeyCode::Enter,
        "Esc" => KeyCode::Esc,
        "Tab" => KeyCode::Tab,
        "BackTab" | "S-Tab" => KeyCode::BackTab,
        "Up" => KeyCode::Up,
        "Down" => KeyCode::Down,
        "Left" => KeyCode::Left,
        "Right" => KeyCode::Right,
        "PgUp" => KeyCode::PageUp,
        "PgDn" => KeyCode::PageDown,
        "Backspace" => KeyCode::Backspace,
        "Space" => KeyCode::Char(' '),
        "C-c" => return Some(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
        s if s.chars().count() == 1 => KeyCode::Char(s.chars().next().expect("one char")),
        _ => return None,
    };
    Some(KeyEvent::new(code, KeyModifiers::NONE))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_in_the_table_maps_back_to_its_action() {
        for info in ACTIONS {
            for key in info.keys.split(' ') {
                let name = match key {
                    "↑" => "Up",
                    "↓" => "Down",
                    "←" => "Left",
                    "→" => "Right",
                    other => other,
                };
                let event = parse_key(name)
                    .unwrap_or_else(|| panic!("key `{key}` of {} does not parse", info.name));
                assert_eq!(action_for_key(event), Some(info.action), "key `{key}`");
            }
        }
    }

    #[test]
    fn names_are_unique() {
        for (i, a) in ACTIONS.iter().enumerate() {
            assert!(
                ACTIONS[i + 1..].iter().all(|b| b.name != a.name),
                "{}",
                a.name
            );
        }
    }
}

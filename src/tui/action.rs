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
    ToggleDidim,
    ToggleAllMethods,
    ToggleSignals,
    ToggleModel,
    CycleResidualAxis,
    ZoomIn,
    ZoomOut,
    PanEarlier,
    PanLater,
    ToggleHistory,
    SaveConfig,
    ScrollUp,
    ScrollDown,
    ToggleMonteCarlo,
    StartMonteCarlo,
    CancelMonteCarlo,
    ToggleWarnings,
    PinBaseline,
    Undo,
    ResetAll,
    Export,
    ShowCommandLine,
    Validate,
    /// Select a knob (scripts: `select knob NAME`; the mouse).
    SelectKnob(super::knobs::Knob),
    /// Select a method (scripts: `select method NAME`).
    SelectMethod(crate::method::Method),
    /// Runs of the next Monte Carlo (scripts: `mc_runs N`).
    SetMonteCarloRuns(usize),
}

/// One row of the action table: name (scripts), keys (as shown, and as the key map reads
/// them), description (help), and its place in the key hints of the bottom line.
pub struct ActionInfo {
    pub action: Action,
    pub name: &'static str,
    pub keys: &'static str,
    pub description: &'static str,
    pub hint: Option<Hint>,
}

/// An action's entry in the bottom line's key hints.
pub struct Hint {
    /// Position in the line (ascending).
    pub rank: u8,
    /// The keys as shown, and in ASCII.
    pub keys: &'static str,
    pub ascii: &'static str,
    /// One word for what it does.
    pub word: &'static str,
}

/// The bottom line's key hints of the main screen, from the table: as many whole hints as
/// fit `width`, in rank order (the help lists every key).
pub fn key_hints(ascii: bool, width: usize) -> String {
    let mut hints: Vec<&Hint> = ACTIONS.iter().filter_map(|a| a.hint.as_ref()).collect();
    hints.sort_by_key(|h| h.rank);
    let texts = hints
        .iter()
        .map(|h| format!("{} {}", if ascii { h.ascii } else { h.keys }, h.word));
    fitted(texts, width)
}

/// One hint of a screen: the keys as shown, in ASCII, and what they do there.
pub type ScreenHint = (&'static str, &'static str, &'static str);

/// The key hints of the other screens. Each key is one of the key map's (a test reads them
/// back through it).
pub const SCREEN_HINTS: &[(super::mode::Screen, &[ScreenHint])] = {
    use super::mode::Screen;
    &[
        (
            Screen::History,
            &[
                ("←→", "<-/->", "browse"),
                ("m", "m", "method"),
                ("s", "s", "step"),
                ("S", "S", "run"),
                ("x", "x", "restart"),
                ("t", "t", "back"),
                ("?", "?", "help"),
            ],
        ),
        (
            Screen::MonteCarlo,
            &[
                ("←→", "<-/->", "run count"),
                ("g", "g", "start"),
                ("G", "G", "stop"),
                ("Esc", "Esc", "back"),
                ("?", "?", "help"),
            ],
        ),
        (
            Screen::Model,
            &[
                ("↑↓", "up/dn", "select"),
                ("Enter", "Enter", "edit (empty removes)"),
                ("M", "M", "back"),
                ("?", "?", "help"),
            ],
        ),
        (
            Screen::Signals,
            &[
                ("[ ]", "[ ]", "iteration"),
                ("m", "m", "method"),
                ("f", "f", "against"),
                ("+ -", "+ -", "zoom"),
                ("< >", "< >", "pan"),
                ("v", "v", "back"),
                ("?", "?", "help"),
            ],
        ),
    ]
};

/// The bottom line's key hints on `screen`.
pub fn screen_hints(screen: super::mode::Screen, ascii: bool, width: usize) -> String {
    match SCREEN_HINTS.iter().find(|(s, _)| *s == screen) {
        Some((_, hints)) => fitted(
            hints.iter().map(|(keys, keys_ascii, word)| {
                format!("{} {word}", if ascii { keys_ascii } else { keys })
            }),
            width,
        ),
        None => key_hints(ascii, width),
    }
}

/// As many of `hints` as fit `width`, whole, two spaces apart.
fn fitted(hints: impl Iterator<Item = String>, width: usize) -> String {
    let mut line = String::new();
    for hint in hints {
        let sep = if line.is_empty() { "" } else { "  " };
        if line.chars().count() + sep.len() + hint.chars().count() > width {
            break;
        }
        line.push_str(sep);
        line.push_str(&hint);
    }
    line
}

/// The action table.
pub const ACTIONS: &[ActionInfo] = &[
    ActionInfo {
        action: Action::Up,
        name: "up",
        keys: "↑ k",
        description: "select the previous knob (or scroll the focused pane)",
        hint: Some(Hint {
            rank: 1,
            keys: "↑↓",
            ascii: "up/dn",
            word: "select",
        }),
    },
    ActionInfo {
        action: Action::Down,
        name: "down",
        keys: "↓ j",
        description: "select the next knob (or scroll the focused pane)",
        hint: None,
    },
    ActionInfo {
        action: Action::Decrease,
        name: "decrease",
        keys: "← h",
        description: "turn the selected knob down (Monte Carlo screen: fewer runs)",
        hint: Some(Hint {
            rank: 2,
            keys: "←→",
            ascii: "<-/->",
            word: "change",
        }),
    },
    ActionInfo {
        action: Action::Increase,
        name: "increase",
        keys: "→ l",
        description: "turn the selected knob up (Monte Carlo screen: more runs)",
        hint: None,
    },
    ActionInfo {
        action: Action::Edit,
        name: "edit",
        keys: "Enter",
        description: "type a value for the selected knob (Enter applies, Esc cancels)",
        hint: Some(Hint {
            rank: 3,
            keys: "Enter",
            ascii: "Enter",
            word: "type",
        }),
    },
    ActionInfo {
        action: Action::ResetKnob,
        name: "reset_knob",
        keys: "r",
        description: "put the selected knob back to its default",
        hint: Some(Hint {
            rank: 4,
            keys: "r",
            ascii: "r",
            word: "reset",
        }),
    },
    ActionInfo {
        action: Action::NextMethod,
        name: "next_method",
        keys: "m",
        description: "select the next method (LS, IV, AIV) for the bars and iterations",
        hint: Some(Hint {
            rank: 8,
            keys: "m",
            ascii: "m",
            word: "method",
        }),
    },
    ActionInfo {
        action: Action::Step,
        name: "step",
        keys: "s",
        description: "take one more iteration of the selected method",
        hint: Some(Hint {
            rank: 5,
            keys: "s",
            ascii: "s",
            word: "step",
        }),
    },
    ActionInfo {
        action: Action::Run,
        name: "run",
        keys: "S",
        description: "run the selected method to its stop",
        hint: Some(Hint {
            rank: 6,
            keys: "S",
            ascii: "S",
            word: "run",
        }),
    },
    ActionInfo {
        action: Action::PrevIteration,
        name: "prev_iteration",
        keys: "[",
        description: "show the previous iteration of the selected method",
        hint: Some(Hint {
            rank: 7,
            keys: "[ ]",
            ascii: "[ ]",
            word: "iteration",
        }),
    },
    ActionInfo {
        action: Action::NextIteration,
        name: "next_iteration",
        keys: "]",
        description: "show the next iteration of the selected method",
        hint: None,
    },
    ActionInfo {
        action: Action::ResetIterations,
        name: "reset_iterations",
        keys: "x",
        description: "restart the selected method from θ⁰ (then step with s)",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleDidim,
        name: "toggle_didim",
        keys: "d",
        description: "add DIDIM (closed-loop output error) to the methods, or remove it",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleAllMethods,
        name: "toggle_all_methods",
        keys: "a",
        description: "bars of all the methods side by side, or of the selected one",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleModel,
        name: "model",
        keys: "M",
        description: "the model's terms and the controller: add, remove, set their numbers",
        hint: None,
    },
    ActionInfo {
        action: Action::CycleResidualAxis,
        name: "residual_against",
        keys: "f",
        description: "signals: the residual against time, position or velocity (binned means)",
        hint: None,
    },
    ActionInfo {
        action: Action::ZoomIn,
        name: "zoom_in",
        keys: "+ =",
        description: "signals: zoom into the record, twice as deep (the samples of the window, not a smear)",
        hint: None,
    },
    ActionInfo {
        action: Action::ZoomOut,
        name: "zoom_out",
        keys: "-",
        description: "signals: zoom out, back to the whole record",
        hint: None,
    },
    ActionInfo {
        action: Action::PanEarlier,
        name: "pan_earlier",
        keys: "<",
        description: "signals: move the zoomed window earlier by half its width",
        hint: None,
    },
    ActionInfo {
        action: Action::PanLater,
        name: "pan_later",
        keys: ">",
        description: "signals: move the zoomed window later by half its width",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleHistory,
        name: "toggle_history",
        keys: "t",
        description: "θ per iteration of the selected method, as a table (and back)",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleSignals,
        name: "toggle_signals",
        keys: "v",
        description: "switch between the main screen and the signals",
        hint: Some(Hint {
            rank: 9,
            keys: "v",
            ascii: "v",
            word: "signals",
        }),
    },
    ActionInfo {
        action: Action::ToggleWarnings,
        name: "warnings",
        keys: "!",
        description: "show or hide every warning of the results, in full",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleMonteCarlo,
        name: "toggle_monte_carlo",
        keys: "c",
        description: "switch to the Monte Carlo screen (and back)",
        hint: None,
    },
    ActionInfo {
        action: Action::StartMonteCarlo,
        name: "start_monte_carlo",
        keys: "g",
        description: "start a Monte Carlo of the current settings (paper noise)",
        hint: None,
    },
    ActionInfo {
        action: Action::CancelMonteCarlo,
        name: "cancel_monte_carlo",
        keys: "G",
        description: "stop the running Monte Carlo (the runs done stay)",
        hint: None,
    },
    ActionInfo {
        action: Action::PinBaseline,
        name: "pin",
        keys: "p",
        description: "pin the current estimates: the table then shows every change against them (p again unpins)",
        hint: None,
    },
    ActionInfo {
        action: Action::Undo,
        name: "undo",
        keys: "u",
        description: "undo the last change of the settings",
        hint: None,
    },
    ActionInfo {
        action: Action::ResetAll,
        name: "reset_all",
        keys: "R",
        description: "put every knob back to its start value",
        hint: None,
    },
    ActionInfo {
        action: Action::Export,
        name: "export",
        keys: "e",
        description: "write the current results as idim-report.json (identify's report) and idim-report.csv",
        hint: None,
    },
    ActionInfo {
        action: Action::NextPane,
        name: "next_pane",
        keys: "Tab",
        description: "focus the next pane",
        hint: None,
    },
    ActionInfo {
        action: Action::PrevPane,
        name: "prev_pane",
        keys: "S-Tab",
        description: "focus the previous pane",
        hint: None,
    },
    ActionInfo {
        action: Action::ScrollUp,
        name: "scroll_up",
        keys: "PgUp",
        description: "scroll the autocorrelation bars up",
        hint: None,
    },
    ActionInfo {
        action: Action::ScrollDown,
        name: "scroll_down",
        keys: "PgDn",
        description: "scroll the autocorrelation bars down",
        hint: None,
    },
    ActionInfo {
        action: Action::ShowCommandLine,
        name: "command_line",
        keys: ":",
        description: "show the command lines that give these numbers in batch (identify, \
                      validate, the interface), to copy into a script",
        hint: None,
    },
    ActionInfo {
        action: Action::Validate,
        name: "validate",
        keys: "V",
        description: "validate the estimates on another data file of the same rate (type \
                      its path, Tab completes it): the errors idim validate reports",
        hint: None,
    },
    ActionInfo {
        action: Action::SaveConfig,
        name: "save",
        keys: "w",
        description: "write the settings to the --config file (default idim.toml)",
        hint: None,
    },
    ActionInfo {
        action: Action::ToggleHelp,
        name: "help",
        keys: "?",
        description: "show or hide this help",
        hint: Some(Hint {
            rank: 10,
            keys: "?",
            ascii: "?",
            word: "help",
        }),
    },
    ActionInfo {
        action: Action::Cancel,
        name: "cancel",
        keys: "Esc",
        description: "cancel typing, close a window, or go back to the main screen",
        hint: None,
    },
    ActionInfo {
        action: Action::Quit,
        name: "quit",
        keys: "q C-c",
        description: "quit (the terminal is restored); with settings turned and not written, q asks once more (C-c quits at once)",
        hint: Some(Hint {
            rank: 11,
            keys: "q",
            ascii: "q",
            word: "quit",
        }),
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

/// The action a key press stands for, outside text entry: the key map is the table's
/// `keys` column. A key held with Ctrl or Alt is its own key, never the plain one: over
/// SSH, shell and editor habits (Ctrl-W, Ctrl-S, Ctrl-U, Alt-B) must not write files or
/// change state. Shift is not told apart (a terminal sends `R` with or without it).
pub fn action_for_key(key: KeyEvent) -> Option<Action> {
    let held = key.modifiers & (KeyModifiers::CONTROL | KeyModifiers::ALT);
    ACTIONS.iter().map(|a| a.action).find(|&action| {
        action
            .info()
            .keys
            .split(' ')
            .any(|name| match parse_key(key_name(name)) {
                Some(k) => k.code == key.code && k.modifiers == held,
                None => false,
            })
    })
}

/// The keys of an action as the help shows them (arrows named in ASCII).
pub fn keys_shown(info: &ActionInfo, ascii: bool) -> String {
    if !ascii {
        return info.keys.to_string();
    }
    info.keys
        .split(' ')
        .map(key_name)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The script name of a key as the table shows it (arrows are drawn as arrows).
fn key_name(shown: &str) -> &str {
    match shown {
        "↑" => "Up",
        "↓" => "Down",
        "←" => "Left",
        "→" => "Right",
        other => other,
    }
}

/// Parses a key name of a script (`j`, `Enter`, `Esc`, `Tab`, `Up`, `C-c`, `C-u`, …).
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
        s if s.len() == 3 && s.starts_with("C-") && s.as_bytes()[2].is_ascii_lowercase() => {
            let c = char::from(s.as_bytes()[2]);
            return Some(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL));
        }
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
                let event = parse_key(key_name(key))
                    .unwrap_or_else(|| panic!("key `{key}` of {} does not parse", info.name));
                assert_eq!(action_for_key(event), Some(info.action), "key `{key}`");
            }
        }
    }

    #[test]
    fn a_key_held_with_ctrl_or_alt_is_never_the_plain_key() {
        for info in ACTIONS {
            for key in info.keys.split(' ') {
                let Some(plain) = parse_key(key_name(key)) else {
                    continue;
                };
                if plain.modifiers != KeyModifiers::NONE {
                    continue;
                }
                for held in [KeyModifiers::CONTROL, KeyModifiers::ALT] {
                    let event = KeyEvent::new(plain.code, held);
                    let expected = (event
                        == KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL))
                    .then_some(Action::Quit);
                    assert_eq!(action_for_key(event), expected, "{held:?} + `{key}`");
                }
                let shifted = KeyEvent::new(plain.code, KeyModifiers::SHIFT);
                assert_eq!(
                    action_for_key(shifted),
                    Some(info.action),
                    "Shift + `{key}`"
                );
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

/// Over a slow link an arrow key's escape sequence (`Esc [ A`) can arrive split, and the
/// terminal library then reads an Esc followed by the keys `[` and `A`. This joiner drops
/// what follows an Esc within [`SplitEscape::WINDOW`] when it starts a control sequence
/// (`[` or `O`), up to the sequence's final letter or `~`, so that the pieces act as
/// nothing instead of as `[` (previous iteration) and a letter.
#[derive(Debug, Default)]
pub struct SplitEscape {
    esc_at: Option<std::time::Instant>,
    in_sequence: bool,
}

impl SplitEscape {
    /// How soon after an Esc a `[` or `O` is taken as the rest of its sequence.
    pub const WINDOW: std::time::Duration = std::time::Duration::from_millis(50);

    /// The key to act on, or None when `key` (read at `now`) is a piece of a split sequence.
    pub fn filter(&mut self, key: KeyEvent, now: std::time::Instant) -> Option<KeyEvent> {
        if self.in_sequence {
            let end = matches!(key.code, KeyCode::Char(c) if c.is_ascii_alphabetic() || c == '~');
            let piece =
                matches!(key.code, KeyCode::Char(c) if c.is_ascii() && !c.is_ascii_whitespace());
            self.in_sequence = piece && !end;
            if piece {
                return None;
            }
        }
        let after_esc = self
            .esc_at
            .take()
            .is_some_and(|t| now.saturating_duration_since(t) <= Self::WINDOW);
        match key.code {
            KeyCode::Esc => self.esc_at = Some(now),
            KeyCode::Char('[' | 'O') if after_esc && key.modifiers.is_empty() => {
                self.in_sequence = true;
                return None;
            }
            _ => {}
        }
        Some(key)
    }
}

//! The batch side of the interface's numbers: the command lines that give them (so that a
//! session tuned by hand becomes a line in a script or CI), and the validation of the
//! estimates on another data file, as `idim validate` prints it.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};

use super::help::scrolled_window;
use super::text::{in_charset, wrap_words};
use crate::tui::app::App;
use crate::tui::theme::Role;

/// The path a command line names for the data: the embedded set is the repository's file.
fn data_path(app: &App) -> String {
    match app.inputs.first().map(|p| p.display().to_string()) {
        Some(p) if p == crate::embedded::NAME => "data/emps_synthetic.csv".into(),
        Some(p) => p,
        None => "DATA".into(),
    }
}

/// `word` as one shell word: as it is when it has no character a shell reads, else quoted
/// (the axis's and the robot's command lines alike).
pub(crate) fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-./,+=:@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// One command broken into lines of at most `width` at its words, each line but the last
/// ending in ` \` so that the lines paste into a shell as one command.
fn shell_lines(words: &[String], width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![String::new()];
    for word in words {
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() + 2 > width {
            line.push_str(" \\");
            lines.push(format!("  {word}"));
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The words of `idim COMMAND DATA [extra] FLAGS…` for the settings in force.
fn command_words(app: &App, command: &str, extra: &[&str]) -> Vec<String> {
    let mut words = vec!["idim".to_string(), command.to_string()];
    words.push(shell_word(&data_path(app)));
    words.extend(extra.iter().map(|w| w.to_string()));
    for flag in crate::settings::file::to_flags(&app.raw) {
        match flag.split_once(' ') {
            Some((name, value)) => words.push(format!("{name} {}", shell_word(value))),
            None => words.push(flag),
        }
    }
    words
}

/// The window of command lines (`:`), or the same lines plain, for copying.
pub(super) fn render_command_line(
    app: &App,
    frame: &mut Frame,
    body: Rect,
    (scroll, plain): (usize, bool),
) {
    let width = body.width.saturating_sub(4).min(110);
    let height = body.height.saturating_sub(2);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    let room = match plain {
        true => body.width as usize,
        false => area.width.saturating_sub(2) as usize,
    };
    let lead = if plain { "# " } else { "" };
    let mut lines = command_lines(app, room, lead);
    if plain {
        render_plain(frame, body, lines, scroll);
        return;
    }
    say(
        app,
        &mut lines,
        (room, lead),
        "p shows these lines plain, without this frame, to copy them with the mouse",
    );
    let area = Rect {
        height: area.height.min(lines.len() as u16 + 2),
        ..area
    };
    scrolled_window(app, frame, area, "Command lines", ":", lines, scroll);
}

/// The window's lines, `room` columns wide, each explanation led by `lead`: the commands
/// that give these numbers in batch, validate them and open this session again, then how
/// to keep the settings.
fn command_lines(app: &App, room: usize, lead: &str) -> Vec<Line<'static>> {
    let mut lines: Vec<Line<'static>> = Vec::new();
    let commands = [
        (
            "these numbers in batch (the table; --format json for the report):",
            "identify",
            &[][..],
        ),
        (
            "validated on another file of the same rate:",
            "validate",
            &["--with", "OTHER"][..],
        ),
        ("this session again:", "tui", &[][..]),
    ];
    for (i, (what, command, extra)) in commands.into_iter().enumerate() {
        if i > 0 {
            lines.push(Line::from(""));
        }
        say(app, &mut lines, (room, lead), what);
        for l in shell_lines(&command_words(app, command, extra), room) {
            lines.push(Line::from(Span::styled(l, app.theme.fg(Role::Accent))));
        }
    }
    lines.push(Line::from(""));
    let config = app.config_path.display().to_string();
    say(
        app,
        &mut lines,
        (room, lead),
        &format!(
            "or write the settings with w and give every command --config {}; a stepped IV or \
             AIV is not in a command line: batch runs each method to its stop",
            shell_word(&config)
        ),
    );
    if app
        .inputs
        .first()
        .is_some_and(|p| p.as_os_str() == crate::embedded::NAME)
    {
        say(
            app,
            &mut lines,
            (room, lead),
            "the embedded data set is data/emps_synthetic.csv of the repository",
        );
    }
    lines
}

/// `text` wrapped to `room` columns less the `lead` that begins each line, dimmed.
fn say(app: &App, lines: &mut Vec<Line<'static>>, (room, lead): (usize, &str), text: &str) {
    let dim = app.theme.fg(Role::Dim);
    lines.extend(
        wrap_words(
            &in_charset(text, app.ascii),
            room.saturating_sub(lead.len()),
            0,
        )
        .into_iter()
        .map(|l| Line::from(Span::styled(format!("{lead}{l}"), dim))),
    );
}

/// `lines` over the whole of `body` from its left edge, nothing else drawn there: a mouse
/// selection copies them and no frame.
fn render_plain(frame: &mut Frame, body: Rect, lines: Vec<Line<'static>>, scroll: usize) {
    frame.render_widget(ratatui::widgets::Clear, body);
    let rows = body.height as usize;
    let first = scroll.min(lines.len().saturating_sub(rows));
    let shown: Vec<Line<'static>> = lines.into_iter().skip(first).take(rows).collect();
    frame.render_widget(ratatui::widgets::Paragraph::new(shown), body);
}

/// The window of the last validation (`V`): the table `idim validate` prints.
pub(super) fn render_validation(app: &App, frame: &mut Frame, body: Rect, scroll: usize) {
    let width = body.width.saturating_sub(4).min(100);
    let height = body.height.saturating_sub(2);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    let room = area.width.saturating_sub(2) as usize;
    let mut lines: Vec<Line<'static>> = Vec::new();
    if let Some(v) = &app.validation {
        for l in crate::report::validate::table(v).lines() {
            // A row wider than the window wraps at its spaces (never cut).
            lines.extend(
                wrap_words(&in_charset(l, app.ascii), room, 2)
                    .into_iter()
                    .map(Line::from),
            );
        }
        lines.push(Line::from(""));
        lines.extend(
            wrap_words(
                "the estimates as computed here (a stepped method as far as it has gone), \
                 with these settings; errors in % of the other file's signals",
                room,
                0,
            )
            .into_iter()
            .map(|l| Line::from(Span::styled(l, app.theme.fg(Role::Dim)))),
        );
    }
    let area = Rect {
        height: area.height.min(lines.len() as u16 + 2),
        ..area
    };
    scrolled_window(app, frame, area, "Validation", "Esc", lines, scroll);
}

#[cfg(test)]
mod tests {
    use super::{shell_lines, shell_word};

    #[test]
    fn words_are_quoted_only_where_a_shell_would_read_them() {
        assert_eq!(shell_word("data/a.csv"), "data/a.csv");
        assert_eq!(shell_word("my data.csv"), "'my data.csv'");
        assert_eq!(shell_word("it's.csv"), r"'it'\''s.csv'");
    }

    #[test]
    fn a_long_command_breaks_at_words_with_continuations() {
        let words: Vec<String> = ["idim", "identify", "data.csv", "--fq 60", "--nd 6"]
            .map(String::from)
            .to_vec();
        assert_eq!(
            shell_lines(&words, 26),
            ["idim identify data.csv \\", "  --fq 60 --nd 6"]
        );
    }
}

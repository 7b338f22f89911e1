//! The help screen, generated from the action table the key map uses, and the list of every
//! warning in full. Both wrap their text to the window and scroll (↑↓) when it does not fit.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph};

use super::text::{in_charset, wrap_words};
use crate::tui::action::ACTIONS;
use crate::tui::app::App;
use crate::tui::knobs::Knob;
use crate::tui::theme::Role;

/// Width of the keys column, and of the action-name column where there is room for it.
const KEYS: usize = 8;
const NAME: usize = 20;
/// Narrowest description column beside the name column.
const DESCRIPTION_MIN: usize = 40;

/// One action's lines: keys, name (if `with_name`) and its description wrapped to `room`.
fn action_lines(
    app: &App,
    a: &crate::tui::action::ActionInfo,
    room: usize,
    with_name: bool,
) -> Vec<Line<'static>> {
    let lead = KEYS + if with_name { NAME } else { 0 };
    wrap_words(
        &in_charset(a.description, app.ascii),
        room.saturating_sub(lead),
        0,
    )
    .into_iter()
    .enumerate()
    .map(|(i, d)| {
        let (keys, name) = if i == 0 {
            (crate::tui::action::keys_shown(a, app.ascii), a.name)
        } else {
            (String::new(), "")
        };
        let mut spans = vec![Span::styled(
            format!("{keys:<KEYS$}"),
            app.theme.fg(Role::Accent),
        )];
        if with_name {
            spans.push(Span::styled(
                format!("{name:<NAME$}"),
                app.theme.fg(Role::Dim),
            ));
        }
        spans.push(Span::raw(d));
        Line::from(spans)
    })
    .collect()
}

/// A window over the body with `lines`, scrolled to `scroll` when they do not fit; the title
/// says which lines are shown.
pub(super) fn scrolled_window(
    app: &App,
    frame: &mut Frame,
    area: Rect,
    name: &str,
    closes: &str,
    lines: Vec<Line<'static>>,
    scroll: usize,
) {
    frame.render_widget(Clear, area);
    let rows = area.height.saturating_sub(2) as usize;
    let first = scroll.min(lines.len().saturating_sub(rows));
    let last = (first + rows).min(lines.len());
    let closing = if closes == "Esc" {
        "Esc".to_string()
    } else {
        format!("Esc or {closes}")
    };
    let title = if lines.len() > rows {
        format!(
            " {name} — lines {}-{last} of {} (↑↓ scroll, {closing} closes) ",
            first + 1,
            lines.len()
        )
    } else {
        format!(" {name} ({closing} closes) ")
    };
    let title = if title.chars().count() + 2 > area.width as usize {
        format!(" {name} {}-{last}/{} ", first + 1, lines.len())
    } else {
        title
    };
    let block = app.block(title, None);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let shown: Vec<Line> = lines.into_iter().skip(first).take(rows).collect();
    frame.render_widget(Paragraph::new(shown), inner);
}

/// The legend of the marks the screens use, in the glyphs in force (Unicode or ASCII).
fn symbol_lines(app: &App, room: usize) -> Vec<Line<'static>> {
    let g = app.glyphs();
    let (ellipsis, limit) = if app.ascii {
        (".", "+-2/sqrt(N)")
    } else {
        ("…", "±2/√N")
    };
    let outside = format!("an autocorrelation outside the {limit} bound");
    let bound = format!("the {limit} bound of the autocorrelation bars");
    let symbols = [
        (
            g.changed,
            "moved by the last change (a value, and the knob turned last)",
        ),
        (g.warning, "a method with warnings (! lists them in full)"),
        (
            g.selected,
            "the selected knob; the browsed iteration (table, sparklines)",
        ),
        (g.outside, outside.as_str()),
        (g.bound, bound.as_str()),
        (
            ellipsis,
            "text cut by the pane (! or the help shows it whole)",
        ),
        (
            "θ⁰",
            "the starting estimate of IV and AIV (a method reset, before its first step)",
        ),
        (
            "–",
            "no value (LS has no iterations; a statistic with no run)",
        ),
    ];
    let mut lines = vec![Line::from(Span::styled(
        "symbols:",
        app.theme.fg(Role::Dim),
    ))];
    for (mark, meaning) in symbols {
        for (i, l) in wrap_words(meaning, room.saturating_sub(KEYS), 0)
            .into_iter()
            .enumerate()
        {
            let lead = if i == 0 { mark } else { "" };
            lines.push(Line::from(vec![
                Span::styled(format!("{lead:<KEYS$}"), app.theme.fg(Role::Accent)),
                Span::raw(l),
            ]));
        }
    }
    lines
}

/// The words the help is searched for: those being typed, else those kept (lower case).
fn search_words(app: &App) -> String {
    match (&app.editing, app.entry) {
        (Some(t), crate::tui::app::Entry::HelpSearch) => t.trim().to_lowercase(),
        _ => app.help_search.to_lowercase(),
    }
}

/// Words a user searches for that the help says otherwise: each also finds its
/// equivalents (`/plot` found nothing though `v` plots the signals).
const EQUIVALENTS: &[(&str, &[&str])] = &[
    ("plot", &["signals", "bars", "sparkline"]),
    ("graph", &["signals", "bars"]),
    ("chart", &["signals", "bars"]),
    (
        "compare",
        &["pin", "against", "side by side", "command lines"],
    ),
    ("diff", &["pin", "change"]),
    ("baseline", &["pin"]),
    ("save", &["write"]),
    ("export", &["write"]),
    ("exit", &["quit"]),
    ("close", &["cancel", "hide"]),
    ("iterate", &["iteration", "step"]),
    ("converge", &["iteration", "stop"]),
    ("filter", &["cut-off", "fq", "fp", "nd"]),
    ("batch", &["command lines"]),
    ("reset", &["back to", "restart"]),
];

/// True if `texts` hold every word of `words`, or one of its equivalents (empty words:
/// everything matches).
fn matches(words: &str, texts: &[&str]) -> bool {
    let texts: Vec<String> = texts.iter().map(|t| t.to_lowercase()).collect();
    let holds = |word: &str| texts.iter().any(|t| t.contains(word));
    words.split_whitespace().all(|word| {
        holds(word)
            || EQUIVALENTS
                .iter()
                .filter(|(w, _)| *w == word)
                .any(|(_, others)| others.iter().any(|o| holds(o)))
    })
}

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let width = body.width.saturating_sub(4).min(100);
    let height = body.height.saturating_sub(1);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    let room = area.width.saturating_sub(2) as usize;
    let with_name = room >= KEYS + NAME + DESCRIPTION_MIN;
    let words = search_words(app);
    let mut lines: Vec<Line> = ACTIONS
        .iter()
        .filter(|a| matches(&words, &[a.keys, a.name, a.description]))
        .flat_map(|a| action_lines(app, a, room, with_name))
        .collect();
    if words.is_empty() {
        lines.push(Line::from(""));
        lines.extend(symbol_lines(app, room));
        lines.push(Line::from(""));
    }
    // Knob names for scripts, as many per line as fit.
    let mut text = String::from("knobs (scripts: set NAME VALUE):");
    let knobs = Knob::all()
        .iter()
        .map(|k| k.name())
        .filter(|name| matches(&words, &[name]));
    let mut any_knob = false;
    for name in knobs {
        any_knob = true;
        if text.chars().count() + 1 + name.len() > room {
            lines.push(Line::from(std::mem::take(&mut text)));
            text.push(' ');
        }
        text.push(' ');
        text.push_str(name);
    }
    if any_knob {
        lines.push(Line::from(text));
    }
    if lines.is_empty() {
        lines.push(Line::from(format!("nothing in the help matches `{words}`")));
    }
    let scroll = match app.overlay() {
        Some(crate::tui::app::Overlay::Help { scroll }) => scroll,
        _ => 0,
    };
    // Never taller than its lines.
    let area = Rect {
        height: area.height.min(lines.len() as u16 + 2),
        ..area
    };
    let name = if words.is_empty() {
        "Help (/ searches)".to_string()
    } else {
        format!("Help: /{words}")
    };
    scrolled_window(app, frame, area, &name, "?", lines, scroll);
}

/// Every warning of the results shown, in full and wrapped.
pub(super) fn render_warnings(app: &App, frame: &mut Frame, body: Rect, scroll: usize) {
    let width = body.width.saturating_sub(4).min(96);
    let height = body.height.saturating_sub(2);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    let room = area.width.saturating_sub(2) as usize;
    let mut lines = message_lines(app, room);
    let before_warnings = lines.len();
    for r in app.methods().iter().filter_map(|m| app.result(*m)) {
        for w in &r.warnings {
            let head = format!("{} {} ", app.glyphs().warning, r.method.title());
            let text = in_charset(
                &format!(
                    "{head}[{}] {}",
                    w.code,
                    crate::tui::app::in_knob_words(&w.message)
                ),
                app.ascii,
            );
            for (i, l) in wrap_words(&text, room, 2).into_iter().enumerate() {
                lines.push(if i == 0 {
                    // The mark and the method in the warning colour, the code dimmed.
                    let cut = l
                        .char_indices()
                        .nth(head.chars().count())
                        .map_or(l.len(), |(i, _)| i);
                    let (head_part, rest) = l.split_at(cut);
                    Line::from(vec![
                        Span::styled(head_part.to_string(), app.theme.fg(Role::Warning)),
                        Span::raw(rest.to_string()),
                    ])
                } else {
                    Line::from(l)
                });
            }
        }
    }
    if lines.len() == before_warnings {
        lines.extend(
            wrap_words(
                "no warnings: every result converged and no diagnostic fired",
                room,
                0,
            )
            .into_iter()
            .map(Line::from),
        );
    }
    scrolled_window(app, frame, area, "Warnings", "!", lines, scroll);
}

/// The last messages of the status row, whole and newest first (the row cuts a long one),
/// then the heading of the warnings; nothing before the first message.
fn message_lines(app: &App, room: usize) -> Vec<Line<'static>> {
    if app.messages.is_empty() {
        return vec![];
    }
    let mut lines = vec![Line::from(Span::styled(
        "messages, newest first:",
        app.theme.fg(Role::Dim),
    ))];
    for (message, kind) in &app.messages {
        let mark = match kind {
            crate::tui::app::StatusKind::Error => app.glyphs().warning,
            crate::tui::app::StatusKind::Info => "-",
        };
        let text = in_charset(&format!("{mark} {message}"), app.ascii);
        lines.extend(wrap_words(&text, room, 2).into_iter().map(Line::from));
    }
    lines.push(Line::from(Span::styled(
        "warnings:",
        app.theme.fg(Role::Dim),
    )));
    lines
}

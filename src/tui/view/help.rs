//! The help screen, generated from the action table the key map uses.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

use crate::tui::action::ACTIONS;
use crate::tui::app::App;
use crate::tui::knobs::Knob;
use crate::tui::theme::Role;

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let width = body.width.saturating_sub(4).min(100);
    let height = body.height.saturating_sub(1).min(ACTIONS.len() as u16 + 6);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    frame.render_widget(Clear, area);
    let mut lines: Vec<Line> = ACTIONS
        .iter()
        .map(|a| {
            Line::from(vec![
                Span::styled(
                    format!("{:<8}", crate::tui::action::keys_shown(a, app.ascii)),
                    app.theme.fg(Role::Accent),
                ),
                Span::styled(format!("{:<20}", a.name), app.theme.fg(Role::Dim)),
                Span::raw(a.description),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    // Knob names for scripts, as many per line as fit.
    let room = area.width.saturating_sub(2) as usize;
    let mut text = String::from("knobs (scripts: set NAME VALUE):");
    for name in Knob::all().iter().map(|k| k.name()) {
        if text.chars().count() + 1 + name.len() > room {
            lines.push(Line::from(std::mem::take(&mut text)));
            text.push(' ');
        }
        text.push(' ');
        text.push_str(name);
    }
    lines.push(Line::from(text));
    // Scrolls (↑↓) when it does not fit; the title says which lines are shown.
    let rows = area.height.saturating_sub(2) as usize;
    let scroll = match app.overlay {
        Some(crate::tui::app::Overlay::Help { scroll }) => scroll,
        _ => 0,
    };
    let first = scroll.min(lines.len().saturating_sub(rows));
    let last = (first + rows).min(lines.len());
    let title = if lines.len() > rows {
        format!(
            " Help — lines {}-{last} of {} (↑↓ scroll, Esc or ? closes) ",
            first + 1,
            lines.len()
        )
    } else {
        " Help — keys (Esc or ? closes) ".to_string()
    };
    let block = app.block(title, None);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let shown: Vec<Line> = lines.into_iter().skip(first).take(rows).collect();
    frame.render_widget(Paragraph::new(shown), inner);
}

/// Every warning of the results shown, in full and wrapped.
pub(super) fn render_warnings(app: &App, frame: &mut Frame, body: Rect) {
    let width = body.width.saturating_sub(4).min(96);
    let height = body.height.saturating_sub(2);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    frame.render_widget(Clear, area);
    let block = app.block(" Warnings (Esc or ! closes) ", None);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let mut lines: Vec<Line> = Vec::new();
    for r in crate::result::Method::ALL
        .iter()
        .filter_map(|m| app.result(*m))
    {
        for w in &r.warnings {
            lines.push(Line::from(vec![
                Span::styled(
                    format!("{} {} ", app.glyphs().warning, r.method.title()),
                    app.theme.fg(Role::Warning),
                ),
                Span::styled(format!("[{}] ", w.code), app.theme.fg(Role::Dim)),
                Span::raw(w.message.clone()),
            ]));
        }
    }
    if lines.is_empty() {
        lines.push(Line::from(
            "no warnings: every result converged and no diagnostic fired",
        ));
    }
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
}

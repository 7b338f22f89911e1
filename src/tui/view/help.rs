//! The help screen, generated from the action table the key map uses.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

use crate::tui::action::ACTIONS;
use crate::tui::app::App;
use crate::tui::knobs::Knob;

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let width = body.width.saturating_sub(4).min(96);
    let height = body.height.saturating_sub(2).min(ACTIONS.len() as u16 + 6);
    let area = Rect::new(body.x + (body.width - width) / 2, body.y + 1, width, height);
    frame.render_widget(Clear, area);
    let block = app.block(" Help — keys (Esc or ? closes) ", None);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let mut lines: Vec<Line> = ACTIONS
        .iter()
        .map(|a| {
            Line::from(vec![
                Span::styled(format!("{:<8}", a.keys), app.theme.fg("accent")),
                Span::styled(format!("{:<20}", a.name), app.theme.fg("dim")),
                Span::raw(a.description),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    let names: Vec<&str> = Knob::ALL.iter().map(|k| k.name()).collect();
    lines.push(Line::from(format!(
        "knobs (for scripts: set NAME VALUE): {}",
        names.join(" ")
    )));
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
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
                    app.theme.fg("warning"),
                ),
                Span::styled(format!("[{}] ", w.code), app.theme.fg("dim")),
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

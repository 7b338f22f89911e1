//! The knobs pane: every setting with its current value; the selected one marked.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use crate::tui::app::{App, Pane};
use crate::tui::knobs::Knob;
use crate::tui::theme::Role;

/// The first knob shown in `rows` rows: the list scrolls to keep the selected one in view.
pub(super) fn first_shown(app: &App, rows: usize) -> usize {
    app.selected_knob.saturating_sub(rows.saturating_sub(1))
}

/// The pane's title: with the knobs shown and marks for those above and below when the
/// list does not fit (nothing is hidden without a mark).
fn title(app: &App, first: usize, rows: usize) -> String {
    let n = Knob::all().len();
    if rows >= n {
        return " Knobs ".into();
    }
    let shown = first..(first + rows).min(n);
    let more = super::text::more_marks(&shown, n);
    let title = format!(" Knobs {}-{} of {n} {more} ", shown.start + 1, shown.end);
    super::text::in_charset(&title, app.ascii)
}

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    let rows = area.height.saturating_sub(2) as usize;
    let first = first_shown(app, rows);
    let block = app.block(title(app, first, rows), Some(Pane::Knobs));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let g = app.glyphs();
    let lines: Vec<Line> = Knob::all()
        .iter()
        .enumerate()
        .skip(first)
        .take(rows)
        .map(|(i, knob)| {
            let selected = i == app.selected_knob;
            let value = match (&app.editing, selected, app.entry) {
                (Some(text), true, crate::tui::app::Entry::Knob) => format!("[{text}_]"),
                _ => knob.value(&app.settings, &app.raw),
            };
            let mark = if app.last_knob == Some(*knob) {
                g.changed
            } else {
                " "
            };
            let marker = if selected { g.selected } else { " " };
            let width = inner.width as usize;
            let label_width = width.saturating_sub(value.chars().count() + 3);
            let label: String = knob.label().chars().take(label_width).collect();
            let text = format!("{marker}{label:<label_width$} {value}{mark}");
            let style = if selected {
                app.theme.selection()
            } else {
                app.theme.fg(Role::Foreground)
            };
            let mut spans = vec![Span::styled(text, style)];
            if app.last_knob == Some(*knob) {
                spans[0].style = spans[0].style.add_modifier(Modifier::BOLD);
            }
            Line::from(spans)
        })
        .collect();
    frame.render_widget(Paragraph::new(lines), inner);
}

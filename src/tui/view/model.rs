//! The model editor's screen: every term of the vocabulary, marked where the model has it
//! with its numbers, then the controller's law; the model as `--model` would say it, and
//! its parameters. The selected row is the one Enter edits.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use super::text::{cut, first_fitting, in_charset, wrap_words};
use crate::tui::app::App;
use crate::tui::theme::Role;

/// Width of the name column.
const NAME: usize = 18;

pub(super) fn render(app: &App, frame: &mut Frame, area: Rect) {
    // The longest title that fits the border.
    let title = first_fitting(
        [
            " Model and controller — Enter edits a row (empty removes a term), M back ",
            " Model and controller — Enter edits, M back ",
            " Model ",
        ]
        .map(|t| in_charset(t, app.ascii))
        .to_vec(),
        (area.width as usize).saturating_sub(2),
    );
    let block = app.block(title, None);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let width = inner.width as usize;
    let g = app.glyphs();
    let mut lines: Vec<Line> = app
        .model_rows()
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let selected = i == app.model_row();
            let mark = match (row.name, row.present) {
                ("controller", _) => "   ",
                (_, true) => "[x]",
                (_, false) => "[ ]",
            };
            let pointer = if selected { g.selected } else { " " };
            // The numbers where the term has any (its text is more than its name).
            let text = if row.present && row.text != row.name {
                row.text.as_str()
            } else {
                ""
            };
            let line = cut(&format!("{pointer}{mark} {:<NAME$}{text}", row.name), width);
            let style = match (selected, row.present) {
                (true, _) => app.theme.fg(Role::Accent).add_modifier(Modifier::BOLD),
                (false, true) => app.theme.fg(Role::Foreground),
                (false, false) => app.theme.fg(Role::Dim),
            };
            Line::from(Span::styled(in_charset(&line, app.ascii), style))
        })
        .collect();
    lines.push(Line::from(""));
    let model = app.settings.model();
    let summary = [
        format!("--model \"{}\"", model.text()),
        format!("parameters: {}", model.names().join(", ")),
    ];
    for text in summary {
        for l in wrap_words(&in_charset(&text, app.ascii), width, 2) {
            lines.push(Line::from(Span::styled(l, app.theme.fg(Role::Dim))));
        }
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

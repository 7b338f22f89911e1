//! Drawing the excitation screen: the knobs, the design's conditioning against the default
//! excitation's, the selected joint's designed motion over one period between its position
//! limits, and below either each joint's use of its limits or the predicted σ table.
//! Everything shown is formatted from the last study.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

use super::app::{ExciteApp, ExciteKnob, ExcitePane};
use crate::report::format::significant;
use crate::tui::theme::Role;
use crate::tui::view::text::{cut, in_charset};
use crate::tui::view::{ASCII, UNICODE};

/// The smallest screen the excitation screen draws on.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 20;

fn block<'a>(app: &ExciteApp, title: String) -> Block<'a> {
    let glyphs = if app.ascii { &ASCII } else { &UNICODE };
    Block::bordered()
        .border_set(glyphs.border)
        .border_style(app.theme.fg(Role::Border))
        .title(Line::from(in_charset(&title, app.ascii)).style(app.theme.fg(Role::Title)))
}

fn text_lines(app: &ExciteApp, lines: Vec<String>, width: u16) -> Vec<Line<'static>> {
    lines
        .into_iter()
        .map(|l| Line::from(cut(&in_charset(&l, app.ascii), width as usize)))
        .collect()
}

/// Draws the whole screen.
pub fn render(app: &ExciteApp, frame: &mut Frame) {
    let area = frame.area();
    frame.render_widget(
        Block::default().style(Style::default().bg(app.theme.color(Role::Background))),
        area,
    );
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let text = format!(
            "terminal too small: {}x{}, the excitation screen needs {MIN_WIDTH}x{MIN_HEIGHT}. Enlarge it, or q to quit.",
            area.width, area.height
        );
        let lines = crate::tui::view::text::wrap_words(&text, area.width as usize, 0)
            .into_iter()
            .map(Line::from)
            .collect::<Vec<_>>();
        frame.render_widget(
            Paragraph::new(lines).style(app.theme.fg(Role::Warning)),
            area,
        );
        return;
    }
    let [title, top, plot, lower, status, keys] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(6),
        Constraint::Percentage(35),
        Constraint::Min(5),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    line(app, frame, title, title_text(app), Role::Title);
    let [knobs, summary] =
        Layout::horizontal([Constraint::Length(26), Constraint::Min(10)]).areas(top);
    render_knobs(app, frame, knobs);
    render_summary(app, frame, summary);
    render_motion(app, frame, plot);
    match app.pane {
        ExcitePane::Limits => render_limits(app, frame, lower),
        ExcitePane::Sigma => render_sigma(app, frame, lower),
    }
    let (mut text, warning) = app.status.clone().unwrap_or_default();
    if app.designing() {
        text = if text.is_empty() {
            "designing… (the design shown is the last one done)".into()
        } else {
            format!("{text} · designing…")
        };
    }
    line(
        app,
        frame,
        status,
        text,
        if warning { Role::Warning } else { Role::Dim },
    );
    line(
        app,
        frame,
        keys,
        "? help  q quit  ↑↓ knob  ←→ turn  [ ] joint  v limits/σ  PgUp PgDn scroll  w write  R reset".into(),
        Role::Dim,
    );
    if app.help {
        render_help(app, frame, area);
    }
}

fn line(app: &ExciteApp, frame: &mut Frame, area: Rect, text: String, role: Role) {
    let text = cut(&in_charset(&text, app.ascii), area.width as usize);
    frame.render_widget(
        Paragraph::new(Line::from(text)).style(app.theme.fg(role)),
        area,
    );
}

fn title_text(app: &ExciteApp) -> String {
    format!(
        "idim excite · {} · {} joints{}",
        app.robot,
        app.joints.len(),
        match &app.study {
            Some(s) => format!(" · {} base parameters", s.prediction.names.len()),
            None => String::new(),
        }
    )
}

fn render_knobs(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let lines: Vec<Line> = ExciteKnob::ALL
        .iter()
        .enumerate()
        .map(|(i, knob)| {
            let text = format!(
                "{} {:<10} {}",
                if i == app.knob { ">" } else { " " },
                knob.name(),
                app.knob_text(*knob)
            );
            let style = if i == app.knob {
                Style::default()
                    .fg(app.theme.color(Role::SelectionFg))
                    .bg(app.theme.color(Role::SelectionBg))
            } else {
                app.theme.fg(Role::Foreground)
            };
            Line::from(cut(&text, area.width.saturating_sub(2) as usize)).style(style)
        })
        .collect();
    let block = block(app, "design".into());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}

fn render_summary(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let lines = match &app.study {
        None => vec!["no design yet".to_string()],
        Some(s) => {
            let d = &s.design;
            let starts: Vec<String> = d.start_values.iter().map(|v| significant(*v, 4)).collect();
            let above = s
                .prediction
                .relative()
                .iter()
                .filter(|r| r.is_some_and(|r| r > 0.05))
                .count();
            let n = s.prediction.names.len();
            vec![
                format!(
                    "condition {} (default {})",
                    significant(s.condition, 4),
                    significant(s.default_condition, 4)
                ),
                format!("starts {} → {}", starts.join(" "), d.best_start + 1),
                format!(
                    "{above} of {n} above 5 % at {} s",
                    significant(s.prediction.duration, 4)
                ),
                if d.effort_shrink < 1.0 {
                    format!("shrunk to {:.1} % for the efforts", 100.0 * d.effort_shrink)
                } else {
                    format!(
                        "all below after ~{} s",
                        significant(s.prediction.duration_for(0.05), 2)
                    )
                },
            ]
        }
    };
    let block = block(app, "what it achieves".into());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(text_lines(app, lines, inner.width)), inner);
}

/// The selected joint's position over one period on a character grid whose top and bottom
/// rows are its position limits.
fn render_motion(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let joint = app.joint.min(app.joints.len().saturating_sub(1));
    let name = app.joints.get(joint).cloned().unwrap_or_default();
    let unit = app.position_units.get(joint).copied().unwrap_or("");
    let block = block(
        app,
        format!("{name} over one period, between its limits ({unit}) · [ ] another joint"),
    );
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let Some(study) = &app.study else {
        return;
    };
    let Some(series) = study.reference.get(joint) else {
        return;
    };
    let period = (study.design.trajectory.period() / 1e-3).round() as usize;
    let q = &series[..period.min(series.len())];
    let range = app.ranges.get(joint).copied().unwrap_or((-1.0, 1.0));
    let lines = grid_plot(q, range, inner, if app.ascii { "*" } else { "•" });
    frame.render_widget(
        Paragraph::new(lines).style(app.theme.fg(Role::Position)),
        inner,
    );
}

/// `values` on a grid of `area`'s cells, the rows from `hi` (top) to `lo` (bottom), each
/// column the mean of its samples, the two bounds labelled.
fn grid_plot(values: &[f64], (lo, hi): (f64, f64), area: Rect, glyph: &str) -> Vec<Line<'static>> {
    let (width, height) = (area.width as usize, area.height as usize);
    let label = 9;
    if width <= label + 2 || height < 2 || values.is_empty() || !(hi > lo) {
        return Vec::new();
    }
    let columns = width - label;
    let mut grid = vec![vec![' '; columns]; height];
    let rows = crate::tui::view::grid::column_rows(values, columns, height, (lo, hi));
    for (column, row) in rows.into_iter().enumerate() {
        if let Some(row) = row {
            grid[row][column] = '#';
        }
    }
    grid.into_iter()
        .enumerate()
        .map(|(row, cells)| {
            let tag = match row {
                0 => significant(hi, 4),
                r if r == height - 1 => significant(lo, 4),
                _ => String::new(),
            };
            let cells: String = cells
                .into_iter()
                .map(|c| {
                    if c == '#' {
                        glyph.to_string()
                    } else {
                        " ".into()
                    }
                })
                .collect();
            Line::from(format!("{tag:>8} {cells}"))
        })
        .collect()
}

fn render_limits(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let block = block(app, "limits at 1 kHz: share used · v σ table".into());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let Some(study) = &app.study else {
        return;
    };
    let share = |v: Option<f64>| v.map_or("—".to_string(), |s| format!("{:.0} %", 100.0 * s));
    let mut lines = vec![format!(
        "{:<16} {:>10} {:>7} {:>7} {:>7}",
        "joint", "closest", "speed", "accel", "effort"
    )];
    for (j, u) in study.design.limit_use.iter().enumerate() {
        lines.push(format!(
            "{:<16} {:>10} {:>7} {:>7} {:>7}",
            cut(&app.joints[j], 16),
            significant(u.position_margin, 3),
            share(u.speed),
            share(u.acceleration),
            share(u.effort)
        ));
    }
    let lines = scrolled(lines, 1, app.scroll, inner.height as usize);
    frame.render_widget(Paragraph::new(text_lines(app, lines, inner.width)), inner);
}

fn render_sigma(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let title = match &app.study {
        Some(s) => format!(
            "predicted σ of LS, {} s record · v limits",
            significant(s.prediction.duration, 4),
        ),
        None => "predicted σ · v limits".into(),
    };
    let block = block(app, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let Some(study) = &app.study else {
        return;
    };
    let p = &study.prediction;
    let sd: Vec<String> = p.joint_sd.iter().map(|s| significant(*s, 3)).collect();
    let w = (inner.width as usize).saturating_sub(34).clamp(10, 26);
    let mut lines = vec![
        format!("{}; {}; rows' σ {}", app.filters, app.noise, sd.join(", ")),
        format!(
            "{:<w$} {:>11} {:>9} {:>10}",
            "parameter", "value", "σ", "σ/|value|"
        ),
    ];
    for ((name, value), (std, relative)) in p
        .names
        .iter()
        .zip(&p.nominal)
        .zip(p.std.iter().zip(p.relative()))
    {
        let relative = relative.map_or("— (0)".to_string(), |r| {
            format!(
                "{} %{}",
                significant(100.0 * r, 3),
                if r > 0.05 { " !" } else { "" }
            )
        });
        lines.push(format!(
            "{:<w$} {:>11} {:>9} {:>10}",
            cut(name, w),
            significant(*value, 5),
            significant(*std, 3),
            relative
        ));
    }
    let lines = scrolled(lines, 2, app.scroll, inner.height as usize);
    frame.render_widget(Paragraph::new(text_lines(app, lines, inner.width)), inner);
}

/// The `head` first lines and the rows from `scroll` that fit `height` lines.
fn scrolled(mut lines: Vec<String>, head: usize, scroll: usize, height: usize) -> Vec<String> {
    let rows_of = lines.split_off(head.min(lines.len()));
    let rows = height.saturating_sub(lines.len());
    let start = scroll.min(rows_of.len().saturating_sub(rows));
    lines.extend(rows_of.into_iter().skip(start).take(rows));
    lines
}

const HELP: &[&str] = &[
    "The motion to record: a Fourier series per joint within its limits, and the σ it gives.",
    "↑ ↓  (k j)   choose a knob",
    "← →  (h l)   turn it: it redesigns (the last turn is the one shown)",
    "[ ]          the joint plotted",
    "v            the limits' use, or the predicted σ",
    "PgUp PgDn    scroll the lower pane",
    "w            write the trajectory shown",
    "R            every knob back to its start",
    "?            this help;  q  quit (Esc does not)",
];

fn render_help(app: &ExciteApp, frame: &mut Frame, area: Rect) {
    let width = (area.width.saturating_sub(4)).min(84);
    let height = area.height.saturating_sub(2).min(14);
    let popup = Rect::new(
        area.x + (area.width - width) / 2,
        area.y + (area.height - height) / 2,
        width,
        height,
    );
    frame.render_widget(Clear, popup);
    let block = block(app, "help · ? or q closes".into());
    let inner = block.inner(popup);
    frame.render_widget(block, popup);
    let lines: Vec<Line> = HELP
        .iter()
        .flat_map(|l| {
            let indent = if l.starts_with(char::is_uppercase) {
                0
            } else {
                13
            };
            crate::tui::view::text::wrap_words(
                &in_charset(l, app.ascii),
                inner.width as usize,
                indent,
            )
        })
        .map(Line::from)
        .collect();
    frame.render_widget(
        Paragraph::new(lines).style(app.theme.fg(Role::Foreground)),
        inner,
    );
}

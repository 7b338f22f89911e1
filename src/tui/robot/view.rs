//! Drawing the robot interface: the knobs, the base parameters' table, the selected
//! joint's lower pane (residual autocorrelation, efforts, iterations or the residual over time), the verdict, the
//! status and the keys. Everything shown is formatted from the engine's last snapshot.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph};

use super::app::{LowerPane, RobotApp, RobotKnob};
use super::layout::{MIN_HEIGHT, MIN_WIDTH, areas};
use crate::estimation::StopReason;
use crate::method::Method;
use crate::robot::session::MethodSnapshot;
use crate::robot::stepper::StepperState;
use crate::tui::theme::Role;
use crate::tui::view::text::cut;
use crate::tui::view::{ASCII, Glyphs, UNICODE};

/// The width of one method's cell in the table: value and relative σ.
const CELL: usize = 18;

fn glyphs(app: &RobotApp) -> &'static Glyphs {
    if app.ascii { &ASCII } else { &UNICODE }
}

fn block<'a>(app: &RobotApp, title: String) -> Block<'a> {
    let title = crate::tui::view::text::in_charset(&title, app.ascii);
    Block::bordered()
        .border_set(glyphs(app).border)
        .border_style(app.theme.fg(Role::Border))
        .title(Line::from(title).style(app.theme.fg(Role::Title)))
}

/// Draws the whole screen.
pub fn render(app: &RobotApp, frame: &mut Frame) {
    let area = frame.area();
    frame.render_widget(
        Block::default().style(Style::default().bg(app.theme.color(Role::Background))),
        area,
    );
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        render_too_small(app, frame, area);
    } else {
        let a = areas(area);
        render_title(app, frame, a.title);
        render_knobs(app, frame, a.knobs);
        render_table(app, frame, a.table);
        match app.pane {
            LowerPane::Autocorrelation => render_autocorrelation(app, frame, a.lower),
            LowerPane::Signals => render_signals(app, frame, a.lower),
            LowerPane::Residual => render_residual(app, frame, a.lower),
            LowerPane::Iterations => render_iterations(app, frame, a.lower),
        }
        render_line(app, frame, a.verdict, verdict_text(app), Role::Accent);
        let (status, warning) = status_text(app);
        let role = if warning { Role::Warning } else { Role::Dim };
        render_line(app, frame, a.status, status, role);
        render_line(
            app,
            frame,
            a.keys,
            key_hints(app, area.width as usize),
            Role::Dim,
        );
        if let Some(scroll) = app.help {
            render_help(app, frame, area, scroll);
        } else if let Some(scroll) = app.warnings {
            render_warnings(app, frame, area, scroll);
        } else if let Some(scroll) = app.changes {
            render_changes(app, frame, area, scroll);
        } else if app.command {
            render_command(app, frame, area);
        }
    }
    if app.ascii {
        crate::tui::view::to_ascii(frame.buffer_mut());
    }
}

fn render_line(app: &RobotApp, frame: &mut Frame, area: Rect, text: String, role: Role) {
    let text = cut(
        &crate::tui::view::text::in_charset(&text, app.ascii),
        area.width as usize,
    );
    frame.render_widget(
        Paragraph::new(Line::from(text)).style(app.theme.fg(role)),
        area,
    );
}

fn render_too_small(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let text = format!(
        "terminal too small: {}x{}, the robot interface needs {MIN_WIDTH}x{MIN_HEIGHT}. \
         Enlarge it, or q to quit.",
        area.width, area.height
    );
    let lines: Vec<Line> = crate::tui::view::text::wrap_words(&text, area.width as usize, 0)
        .into_iter()
        .map(Line::from)
        .collect();
    frame.render_widget(
        Paragraph::new(lines).style(app.theme.fg(Role::Warning)),
        area,
    );
}

fn render_title(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let i = &app.info;
    let joint = &i.joints[app.joint];
    let busy = if app.computing() { "  computing" } else { "" };
    let candidates = vec![
        format!(
            "idim · robot {} · {} · {} samples at {} Hz · joint {}/{} {}{busy}",
            i.robot,
            i.data,
            i.samples,
            crate::number_format::number_text(i.fs),
            app.joint + 1,
            i.joints.len(),
            joint
        ),
        format!(
            "idim · {} · {} · joint {}/{} {joint}{busy}",
            i.robot,
            i.data,
            app.joint + 1,
            i.joints.len()
        ),
        format!(
            "{} · joint {}/{} {joint}{busy}",
            i.robot,
            app.joint + 1,
            i.joints.len()
        ),
    ];
    let text = crate::tui::view::text::first_fitting(candidates, area.width as usize);
    frame.render_widget(
        Paragraph::new(Line::from(text))
            .style(app.theme.fg(Role::Title).add_modifier(Modifier::BOLD)),
        area,
    );
}

fn render_knobs(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let block = block(app, "knobs".into());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let g = glyphs(app);
    let width = inner.width as usize;
    // On a short screen the list scrolls so that the selected knob is in it.
    let rows = (inner.height as usize).max(1);
    let first = app.knob.saturating_sub(rows - 1);
    let lines: Vec<Line> = RobotKnob::ALL
        .iter()
        .enumerate()
        .skip(first)
        .map(|(k, &knob)| {
            let selected = k == app.knob;
            let value = app.knob_value(knob);
            let label_width = width.saturating_sub(value.chars().count() + 2);
            let label = cut(&app.knob_label(knob), label_width);
            let marker = if selected { g.selected } else { " " };
            let style = if selected {
                app.theme.selection()
            } else {
                app.theme.fg(Role::Foreground)
            };
            Line::from(Span::styled(
                format!("{marker}{label:<label_width$} {value}"),
                style,
            ))
        })
        .collect();
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The decimation factor, or each joint's when they differ.
fn decimation_text(nd: &[usize]) -> String {
    match nd.split_first() {
        Some((first, rest)) if rest.iter().all(|n| n == first) => first.to_string(),
        _ => nd
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join("/"),
    }
}

/// A number in at most ten characters.
fn value_text(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v != 0.0 && !(1e-3..1e5).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let digits = (4 - v.abs().log10().floor().max(0.0) as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// An estimate and its relative σ as the axis's screen writes them, `value (σ%)` (five
/// digits: a robot's table has more columns), shortened as its column needs with two
/// spaces before the next (the value's digits first, then the σ's); the value alone where
/// its σ has no relative form (a value of zero) or does not fit.
fn estimate_cell(value: f64, std: f64) -> String {
    let pct = 100.0 * std / value.abs();
    (pct.is_finite())
        .then(|| crate::report::format::fitted_cell(value, pct, 5, CELL - 1))
        .flatten()
        .unwrap_or_else(|| value_text(value))
}

/// The methods the table has room for: the selected one first, then the one the verdict
/// reports (UR5 at 100×30 hid it behind "+1 methods"), then the others in order; shown
/// in order.
fn shown_methods(app: &RobotApp, room: usize) -> Vec<Method> {
    let fit = (room / CELL).max(1);
    let mut chosen = vec![app.method];
    let reported = app
        .snapshot
        .as_ref()
        .and_then(|s| s.verdict.as_ref())
        .map(|v| v.method)
        .filter(|m| *m != app.method && app.methods.contains(m));
    chosen.extend(reported);
    chosen.extend(
        app.methods
            .iter()
            .copied()
            .filter(|m| *m != app.method && Some(*m) != reported),
    );
    chosen.truncate(fit);
    app.methods
        .iter()
        .copied()
        .filter(|m| chosen.contains(m))
        .collect()
}

/// A method's column heading: its name and where its iterations are.
fn method_heading(app: &RobotApp, m: &MethodSnapshot) -> String {
    let state = match &m.state {
        None => String::new(),
        Some(StepperState::Stopped(reason)) => {
            let short = match reason {
                StopReason::Converged => "ok",
                StopReason::Cycling { .. } => "cyc",
                StopReason::Diverged { .. } => "div",
                _ => "cap",
            };
            format!(" {short} {}", m.history.len() - 1)
        }
        Some(StepperState::Running { .. }) if app.running.contains(&m.method) => {
            format!(" run {}", m.history.len() - 1)
        }
        Some(StepperState::Running { .. }) => format!(" it {}", m.history.len() - 1),
    };
    format!("{}{state}", m.method.key().to_uppercase())
}

fn render_table(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let rows = app.table_rows();
    let page = area.height.saturating_sub(3) as usize;
    let first = app.scroll.min(rows.len().saturating_sub(page));
    let shown_rows = first..(first + page).min(rows.len());
    let inner_width = area.width.saturating_sub(2) as usize;
    let name_width = app
        .info
        .names
        .iter()
        .map(|n| n.chars().count())
        .max()
        .unwrap_or(4)
        .clamp(8, 26)
        // The name, its space and one method's cell fit (the cell lost its `%` at 60×20).
        .min(inner_width.saturating_sub(CELL + 1));
    let methods = shown_methods(app, inner_width.saturating_sub(name_width + 1));
    let urdf = inner_width >= name_width + 1 + methods.len() * CELL + 11;
    let block = block(
        app,
        table_title(
            app,
            &shown_rows,
            rows.len(),
            methods.len(),
            inner_width.saturating_sub(1),
        ),
    );
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let mut lines = vec![table_header(app, &methods, name_width, urdf)];
    lines.extend(
        rows[shown_rows]
            .iter()
            .map(|&k| table_row(app, k, &methods, name_width, urdf)),
    );
    if rows.is_empty() {
        lines.push(Line::from(
            "no base parameter leads with this joint's: f shows them all",
        ));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

fn table_title(
    app: &RobotApp,
    shown: &std::ops::Range<usize>,
    total: usize,
    methods: usize,
    width: usize,
) -> String {
    let joint = &app.info.joints[app.joint];
    let range = if total == 0 {
        "none".into()
    } else {
        format!("{}-{} of {total}", shown.start + 1, shown.end)
    };
    let more = crate::tui::view::text::more_marks(shown, total);
    let hidden = app.methods.len() - methods;
    let hidden = if hidden > 0 {
        format!(" · +{hidden} methods (m)")
    } else {
        String::new()
    };
    let stale = if app.recomputing && app.snapshot.is_some() {
        " · last tuning's"
    } else {
        ""
    };
    let (scope, short) = if app.filter {
        (format!("joint {joint}"), joint.to_string())
    } else {
        ("all joints".to_string(), "all".to_string())
    };
    crate::tui::view::text::first_fitting(
        vec![
            format!("base parameters · {scope} · {range}{more}{hidden}{stale}"),
            format!("base params · {short} · {range}{more}{hidden}{stale}"),
            format!("{short} · {range}{more}{hidden}{stale}"),
            format!("{range}{more}{hidden}{stale}"),
        ],
        width,
    )
}

fn table_header(
    app: &RobotApp,
    methods: &[Method],
    name_width: usize,
    urdf: bool,
) -> Line<'static> {
    let mut spans = vec![Span::styled(
        format!("{:<name_width$} ", "parameter"),
        app.theme.fg(Role::Dim),
    )];
    for &m in methods {
        let heading = app.method_snapshot(m).map_or_else(
            || match app.running.contains(&m) {
                true => format!("{} starting", m.key().to_uppercase()),
                false => m.key().to_uppercase(),
            },
            |s| method_heading(app, s),
        );
        let style = if m == app.method {
            app.theme.fg(Role::Accent).add_modifier(Modifier::BOLD)
        } else {
            app.theme.fg(Role::Dim)
        };
        spans.push(Span::styled(
            format!("{:>w$}", cut(&heading, CELL - 1), w = CELL),
            style,
        ));
    }
    if urdf {
        spans.push(Span::styled(
            format!("{:>11}", "URDF"),
            app.theme.fg(Role::Dim),
        ));
    }
    Line::from(spans)
}

fn table_row(
    app: &RobotApp,
    k: usize,
    methods: &[Method],
    name_width: usize,
    urdf: bool,
) -> Line<'static> {
    let name = cut(&app.info.names[k], name_width);
    let in_joint = app.info.parameter_joint[k] == Some(app.joint);
    let name_style = if in_joint {
        app.theme.fg(Role::Foreground).add_modifier(Modifier::BOLD)
    } else {
        app.theme.fg(Role::Foreground)
    };
    let mut spans = vec![Span::styled(format!("{name:<name_width$} "), name_style)];
    for &m in methods {
        let cell = app.method_snapshot(m).map_or_else(String::new, |s| {
            estimate_cell(s.estimate.theta[k], s.estimate.std[k])
        });
        let settled = app.method_snapshot(m).is_some_and(|s| s.stopped());
        let role = if settled && !app.recomputing {
            Role::Foreground
        } else {
            Role::Dim
        };
        spans.push(Span::styled(format!("{cell:>CELL$}"), app.theme.fg(role)));
    }
    if urdf {
        spans.push(Span::styled(
            format!("{:>11}", value_text(app.info.urdf_values[k])),
            app.theme.fg(Role::Dim),
        ));
    }
    Line::from(spans)
}

/// The selected method's snapshot, or a line saying why there is none.
fn selected(app: &RobotApp) -> Result<&MethodSnapshot, String> {
    app.method_snapshot(app.method).ok_or_else(|| {
        if app.computing() {
            "computing the first results".into()
        } else {
            format!("no results for {}", app.method.key().to_uppercase())
        }
    })
}

fn render_autocorrelation(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let joint = &app.info.joints[app.joint];
    let (title, lines) = match selected(app) {
        Err(why) => (
            format!("residual autocorrelation · {joint}"),
            vec![Line::from(why)],
        ),
        Ok(s) => autocorrelation_lines(app, s, area),
    };
    let block = block(app, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}

/// Which residual a method's snapshot shows: AIV's is whitened in its second stage, DIDIM's
/// is the output error.
fn residual_kind(s: &MethodSnapshot) -> &'static str {
    match (s.method, &s.state) {
        (Method::Aiv, Some(StepperState::Running { whitened: false })) => " (IV stage)",
        (Method::Aiv, _) => " (whitened)",
        (Method::Didim, _) => " (output error)",
        _ => "",
    }
}

/// The title and bars of the selected joint's residual autocorrelation: a column per lag,
/// up from the middle row for positive values and down for negative ones, the 95 % bound
/// ±1.96/√N marked, bars beyond it in the warning colour.
fn autocorrelation_lines(
    app: &RobotApp,
    s: &MethodSnapshot,
    area: Rect,
) -> (String, Vec<Line<'static>>) {
    let joint = &app.info.joints[app.joint];
    let g = glyphs(app);
    let Some((r, n)) = s.autocorrelation.get(app.joint) else {
        return (format!("residual autocorrelation · {joint}"), vec![]);
    };
    let bound = 1.96 / (*n as f64).sqrt();
    // A scale at the left (+top, 0, −top) and a zero line between the positive and the
    // negative bars, so that the pane reads without its title.
    const GUTTER: usize = 6;
    let width = (area.width.saturating_sub(2) as usize).saturating_sub(GUTTER);
    let lags = (r.len() - 1).min(width / 2).max(1);
    let outside = r[1..].iter().filter(|v| v.abs() > bound).count();
    let p = s
        .estimate
        .joint_whiteness_p
        .get(app.joint)
        .copied()
        .flatten();
    let which = residual_kind(s);
    let title = format!(
        "residual autocorrelation · {joint} · {}{which} · Ljung-Box p {} · {outside}/{} lags outside ±{bound:.3} · lags 1-{lags}",
        s.method.key().to_uppercase(),
        crate::number_format::p_value_text(p),
        r.len() - 1
    );
    let half = (area.height.saturating_sub(3) as usize / 2).max(1);
    let top = r[1..=lags].iter().fold(bound * 1.5, |m, v| m.max(v.abs()));
    let level = |v: f64| ((v.abs() / top) * half as f64).round() as usize;
    let bound_level = level(bound).max(1);
    let scale = |text: String| Span::styled(format!("{text:<GUTTER$}"), app.theme.fg(Role::Dim));
    let mut lines = Vec::new();
    for row in 0..=2 * half {
        if row == half {
            let axis = if app.ascii { "-" } else { "─" };
            lines.push(Line::from(vec![
                scale(" 0".into()),
                Span::styled(axis.repeat(2 * lags), app.theme.fg(Role::Dim)),
            ]));
            continue;
        }
        // Rows above the zero line count down from `half`, below it up from 1.
        let (positive, depth) = if row < half {
            (true, half - row)
        } else {
            (false, row - half)
        };
        let label = match row {
            0 => format!("+{top:.2}"),
            r if r == 2 * half => format!("-{top:.2}"),
            _ => String::new(),
        };
        let mut spans = vec![scale(label)];
        spans.extend(r[1..=lags].iter().map(|&v| {
            let on = (v >= 0.0) == positive && level(v) >= depth;
            let beyond = v.abs() > bound;
            let (glyph, role) = match (on, beyond) {
                (true, true) => (g.outside, Role::BarOutside),
                (true, false) => (g.full, Role::Bar),
                (false, _) if depth == bound_level => (g.bound, Role::Bound),
                _ => (" ", Role::Foreground),
            };
            Span::styled(format!("{glyph} "), app.theme.fg(role))
        }));
        lines.push(Line::from(spans));
    }
    (title, lines)
}

fn render_signals(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let joint = &app.info.joints[app.joint];
    let unit = app.info.effort_units[app.joint];
    let block_title;
    let mut lines = Vec::new();
    match selected(app) {
        Err(why) => {
            block_title = format!("efforts · {joint}");
            lines.push(Line::from(why));
        }
        Ok(s) => match s.efforts.get(app.joint) {
            Some((measured, model)) => {
                let (measured, zoomed) = windowed(app, measured);
                let (model, _) = windowed(app, model);
                let (measured, model) = (&measured.to_vec(), &model.to_vec());
                let rms = (measured
                    .iter()
                    .zip(model)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    / measured.len().max(1) as f64)
                    .sqrt();
                let (m, f) = if app.ascii { (".", "o") } else { ("·", "•") };
                block_title = format!(
                    "efforts · {joint}{zoomed} · {}{} · measured {m} model {f} · {unit} · rms misfit {} · {} decimated rows",
                    s.method.key().to_uppercase(),
                    match s.method {
                        Method::Aiv if s.ar_orders.is_some() => " (whitened)",
                        Method::Didim => " (simulated)",
                        _ => "",
                    },
                    value_text(rms),
                    measured.len()
                );
                let inner = Rect::new(
                    0,
                    0,
                    area.width.saturating_sub(2),
                    area.height.saturating_sub(2),
                );
                lines = plot_lines(
                    app,
                    &[(measured, m, Role::Position), (model, f, Role::Model)],
                    inner,
                );
            }
            None => {
                block_title = format!("efforts · {joint}");
            }
        },
    }
    let block = block(app, block_title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The selected joint's residual, measured minus model effort on the decimated rows, over
/// the record: where in time the model misses (a lap, a reversal, a transient), which the
/// autocorrelation and the rms misfit do not say.
fn render_residual(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let joint = &app.info.joints[app.joint];
    let unit = app.info.effort_units[app.joint];
    let (title, lines) = match selected(app) {
        Err(why) => (format!("residual · {joint}"), vec![Line::from(why)]),
        Ok(s) => match s.efforts.get(app.joint) {
            Some((measured, model)) => {
                let all: Vec<f64> = measured.iter().zip(model).map(|(a, b)| a - b).collect();
                let (residual, zoomed) = windowed(app, &all);
                let residual = residual.to_vec();
                let zero = vec![0.0; residual.len()];
                let (z, e) = if app.ascii {
                    ("-", "o")
                } else {
                    ("─", "•")
                };
                let inner = Rect::new(
                    0,
                    0,
                    area.width.saturating_sub(2),
                    area.height.saturating_sub(2),
                );
                (
                    format!(
                        "residual · {joint}{zoomed} · {} · measured − model {e} · zero {z} · {unit} · {} decimated rows",
                        s.method.key().to_uppercase(),
                        residual.len(),
                    ),
                    plot_lines(
                        app,
                        &[(&zero, z, Role::Dim), (&residual, e, Role::Residual)],
                        inner,
                    ),
                )
            }
            None => (format!("residual · {joint}"), vec![]),
        },
    };
    let block = block(app, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The rows of `values` (decimated rows over the whole record) in the app's time window,
/// and the window's words for a title (none for the whole record).
fn windowed<'a>(app: &RobotApp, values: &'a [f64]) -> (&'a [f64], String) {
    let window = app.time_window;
    if window.magnification() == 1 {
        return (values, String::new());
    }
    let (lo, hi) = window.range();
    let n = values.len();
    let (from, to) = (
        (lo * n as f64) as usize,
        ((hi * n as f64).ceil() as usize).min(n),
    );
    let seconds = app.info.samples as f64 / app.info.fs;
    let text = format!(
        " · t {}–{} s (×{})",
        value_text(lo * seconds).trim(),
        value_text(hi * seconds).trim(),
        window.magnification()
    );
    (&values[from..to.max(from)], text)
}

/// Series drawn as glyphs on a grid of `area`'s size: each column the mean of its samples,
/// the later series over the earlier, the range of values labelled at the left.
fn plot_lines(
    app: &RobotApp,
    series: &[(&Vec<f64>, &str, Role)],
    area: Rect,
) -> Vec<Line<'static>> {
    let (width, height) = (area.width as usize, area.height as usize);
    let label = 9;
    if width <= label + 2 || height == 0 {
        return vec![];
    }
    let columns = width - label;
    let all = series.iter().flat_map(|(s, _, _)| s.iter().copied());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(hi > lo) {
        return vec![Line::from("a constant effort: nothing to draw")];
    }
    let mut grid: Vec<Vec<Option<(&str, Role)>>> = vec![vec![None; columns]; height];
    for (values, glyph, role) in series {
        let rows = crate::tui::view::grid::column_rows(values, columns, height, (lo, hi));
        for (column, row) in rows.into_iter().enumerate() {
            if let Some(row) = row {
                grid[row][column] = Some((*glyph, *role));
            }
        }
    }
    grid.into_iter()
        .enumerate()
        .map(|(row, cells)| {
            let tag = match row {
                0 => value_text(hi),
                r if r == height - 1 => value_text(lo),
                _ => String::new(),
            };
            let mut spans = vec![Span::styled(
                format!("{:>w$} ", cut(&tag, label - 1), w = label - 1),
                app.theme.fg(Role::Dim),
            )];
            spans.extend(cells.into_iter().map(|cell| match cell {
                Some((glyph, role)) => Span::styled(glyph.to_string(), app.theme.fg(role)),
                None => Span::raw(" "),
            }));
            Line::from(spans)
        })
        .collect()
}

fn render_iterations(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let rows = area.height.saturating_sub(3) as usize;
    let (title, lines) = match selected(app) {
        Err(why) => ("iterations".to_string(), vec![Line::from(why)]),
        Ok(s) if s.state.is_none() => (
            "iterations · LS".to_string(),
            vec![Line::from(
                "LS has no iterations: m selects IV, AIV or DIDIM",
            )],
        ),
        Ok(s) => iteration_lines(app, s, rows),
    };
    let block = block(app, title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    frame.render_widget(Paragraph::new(lines), inner);
}

/// One line per iteration, the latest last: its stage, the largest relative change of a
/// base parameter and which one, and the selected joint's parameter that moved most.
fn iteration_lines(
    app: &RobotApp,
    s: &MethodSnapshot,
    rows: usize,
) -> (String, Vec<Line<'static>>) {
    let done = s.history.len() - 1;
    let state = match &s.state {
        Some(StepperState::Stopped(StopReason::Converged)) => "converged".to_string(),
        Some(StepperState::Stopped(StopReason::Cycling { period })) => {
            format!("cycling with period {period}")
        }
        Some(StepperState::Stopped(StopReason::Diverged { iteration, why })) => {
            format!("diverged at iteration {iteration}: {why}")
        }
        Some(StepperState::Stopped(_)) => "stopped at the cap (max_iter)".into(),
        _ if app.running.contains(&s.method) => "running".into(),
        _ if s.starts_physical => {
            "paused: s steps, S runs, x restarts from the physical robot nearest LS".into()
        }
        _ => "paused: s steps, S runs, x restarts from LS".into(),
    };
    let title = format!(
        "iterations · {} · {done} taken · {state}",
        s.method.key().to_uppercase()
    );
    let mut lines = vec![Line::styled(
        format!(
            "{:>4}  {:<10} {:>12}  {}",
            "it", "stage", "max change", "in"
        ),
        app.theme.fg(Role::Dim),
    )];
    let first = done.saturating_sub(rows.max(1)) + 1;
    for k in first..=done {
        let (before, after) = (&s.history[k - 1], &s.history[k]);
        let (change, at) = largest_change(before, after);
        let stage = match s.iv_stage_iterations {
            Some(first_stage) if k > first_stage => "whitened",
            _ if s.method == Method::Aiv => "IV stage",
            _ => "",
        };
        lines.push(Line::from(format!(
            "{k:>4}  {stage:<10} {change:>12.3e}  {}",
            app.info.names.get(at).map_or("", String::as_str)
        )));
    }
    if done == 0 && s.starts_physical {
        lines.push(Line::from(
            "no iteration yet: the physical robot nearest LS's estimate (LS's is none along the record); s steps one",
        ));
    } else if done == 0 {
        lines.push(Line::from("no iteration yet: LS's estimate; s steps one"));
    }
    (title, lines)
}

/// The largest relative change |Δθᵢ|/max(|θᵢ|, 1e-12) between two iterates, and where.
fn largest_change(before: &[f64], after: &[f64]) -> (f64, usize) {
    before
        .iter()
        .zip(after)
        .map(|(b, a)| (a - b).abs() / a.abs().max(1e-12))
        .enumerate()
        .fold(
            (0.0, 0),
            |(m, at), (k, c)| if c > m { (c, k) } else { (m, at) },
        )
}

/// ` · 5 iterations · 1.2 s, about 0.8 s left`: the run's progress (times with the clock on).
fn progress_text(app: &RobotApp) -> String {
    let progress = app.progress();
    let mut text = match progress.iterations {
        1 => " · 1 iteration".to_string(),
        n => format!(" · {n} iterations"),
    };
    if let Some(elapsed) = progress.elapsed {
        text.push_str(&format!(" · {elapsed:.1} s"));
    }
    if let Some(left) = progress.left {
        text.push_str(&format!(", about {left:.1} s left"));
    }
    text
}

fn verdict_text(app: &RobotApp) -> String {
    if app.computing() {
        let running: Vec<String> = app.running.iter().map(|m| m.key().to_uppercase()).collect();
        return if running.is_empty() {
            "no verdict while the recompute runs".into()
        } else {
            format!(
                "no verdict while {} run{}",
                running.join(", "),
                progress_text(app)
            )
        };
    }
    match app.snapshot.as_ref().and_then(|s| s.verdict.as_ref()) {
        Some(v) => format!("report {}: {}", v.method.key().to_uppercase(), v.why),
        None if app.snapshot.is_some() => {
            "no verdict: no method stopped at an estimate to recommend (S runs the selected one)"
                .into()
        }
        None => String::new(),
    }
}

fn status_text(app: &RobotApp) -> (String, bool) {
    if let Some((text, warning)) = &app.status {
        return (text.clone(), *warning);
    }
    match &app.snapshot {
        Some(s) => (
            format!(
                "decimation by {} · LS σ per joint: {}",
                decimation_text(&s.nd),
                s.methods[0]
                    .estimate
                    .joint_sigma
                    .iter()
                    .map(|v| value_text(*v))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            false,
        ),
        None => ("computing LS".into(), false),
    }
}

/// The keys, as many as fit.
const HINTS: [(&str, &str, &str); 11] = [
    ("q", "q", "quit"),
    ("?", "?", "help"),
    ("↑↓", "up/dn", "knob"),
    ("←→", "<-/->", "turn"),
    ("[ ]", "[ ]", "joint"),
    ("m", "m", "method"),
    ("s", "s", "step"),
    ("S", "S", "run"),
    ("x", "x", "restart"),
    ("v", "v", "pane"),
    ("f", "f", "filter"),
];

fn key_hints(app: &RobotApp, width: usize) -> String {
    let mut text = String::new();
    // The warnings' key, with their count, comes right after the help's when there are any.
    let count = app.warning_list().len();
    let warnings = format!("{count} warning{}", if count == 1 { "" } else { "s" });
    let mut hints: Vec<(&str, &str, &str)> = HINTS.to_vec();
    if count > 0 {
        hints.insert(2, ("!", "!", &warnings));
    }
    for (keys, ascii, word) in hints {
        let hint = format!("{} {word}", if app.ascii { ascii } else { keys });
        let sep = if text.is_empty() { "" } else { "  " };
        if text.chars().count() + sep.len() + hint.chars().count() > width {
            break;
        }
        text = format!("{text}{sep}{hint}");
    }
    text
}

/// Every key and what it does, for the help.
pub const HELP: [(&str, &str); 25] = [
    (
        "q, Ctrl-C",
        "quit (Esc only closes this help); with a tuning not written, q asks once more (Ctrl-C quits at once)",
    ),
    ("?", "this help; ↑↓ scroll it, ? or Esc close it"),
    (
        "!",
        "the warnings: the data's (on LS's estimate) and each stopped method's; ↑↓ scroll, ! or Esc close",
    ),
    ("↑ ↓ (k j)", "select a knob"),
    (
        "← → (h l)",
        "turn the knob: cut-offs by 5 Hz, gains by 10 %, caps by 1; every method recomputes",
    ),
    (
        "Enter",
        "type the knob's value (every digit is kept); Enter applies, Esc cancels",
    ),
    ("R", "every knob back at its start (was X)"),
    (
        "p",
        "pin the table: the stopped methods' estimates and the knobs, to compare with",
    ),
    (
        "P",
        "what moved since the pin: the knobs, then each method's base parameters by their change in the pinned σ",
    ),
    (
        ":",
        "the batch command that computes this screen, and the description lines of tuned joints (was c)",
    ),
    (
        "w",
        "write the tuned joints into NAME.tuned.toml beside the description (never the description itself)",
    ),
    (
        "[ ]",
        "previous / next joint: its gains on the knobs, its lower pane, its rows in bold",
    ),
    (
        "f",
        "the table: only the base parameters the selected joint leads, or all",
    ),
    ("PgUp PgDn ({ })", "scroll the table a page"),
    ("m", "the method the lower pane shows and s, S, x act on"),
    (
        "+ - < >",
        "the efforts and residual panes: zoom into the record (+ or =), out (-), move the window (< >)",
    ),
    (
        "s",
        "one iteration of that method (it then stops running on by itself)",
    ),
    ("S", "run that method to its stop"),
    ("x", "restart that method from LS's estimate"),
    (
        "v",
        "the lower pane: residual autocorrelation, efforts, iterations, residual over time",
    ),
    (
        "kp, kv",
        "the selected joint's gains in the instruments' simulation (the description's keys)",
    ),
    (
        "fq, fp",
        "the position filter's and the decimate filter's cut-offs (the decimation follows fp)",
    ),
    (
        "fq.JOINT",
        "the selected joint's own position cut-off (= fq: the shared one; typed empty, back to it)",
    ),
    (
        "low_speed",
        "rows slower than this share of the joint's top speed are left out",
    ),
    (
        "max_iter, max_ar",
        "the iteration cap, and the largest AR order of AIV's noise models",
    ),
];

/// The command line and description lines of the tuning shown, wrapped (a shell reads the
/// wrapped command whole when pasted with the breaks removed).
fn render_command(app: &RobotApp, frame: &mut Frame, area: Rect) {
    let width = area.width.saturating_sub(4);
    let height = area.height.saturating_sub(2);
    let popup = Rect::new(area.x + 2, area.y + 1, width, height);
    let room = (width as usize).saturating_sub(2);
    let lines: Vec<Line> = app
        .command_lines()
        .iter()
        .flat_map(|l| crate::tui::view::text::wrap_words(l, room, 4))
        .map(Line::from)
        .collect();
    let block = block(app, "the batch command of this screen · : closes".into());
    frame.render_widget(Clear, popup);
    let inner = block.inner(popup);
    frame.render_widget(block, popup);
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The changes window's lines: the knobs moved since the pin, then per method pinned and
/// stopped now, its base parameters by their change in the pin's σ.
pub fn change_lines(app: &RobotApp) -> Vec<String> {
    let Some((tuning, pinned)) = &app.pinned else {
        return vec!["nothing pinned: p pins the table".into()];
    };
    let moves = app.tuning.moves_from(tuning, &app.info.joints);
    let mut lines = vec![if moves.is_empty() {
        "since the pin: no knob moved".to_string()
    } else {
        format!("since the pin: {}", moves.join(", "))
    }];
    for (method, before) in pinned {
        let now = app.snapshot.as_ref().and_then(|s| {
            s.methods
                .iter()
                .find(|m| m.method == *method && m.stopped())
        });
        let Some(now) = now else {
            lines.push(format!("{}: not stopped yet", method.title()));
            continue;
        };
        let changes = crate::robot::compare::parameter_changes(before, &now.estimate);
        lines.push(format!(
            "{} (pinned → now, change in the pinned σ):",
            method.title()
        ));
        for c in changes {
            let sigmas = c.sigmas.map_or("–".to_string(), |z| format!("{z:+.2} σ"));
            lines.push(format!(
                "  {:<24} {} → {}  {sigmas}",
                c.name,
                value_text(c.before),
                value_text(c.after)
            ));
        }
    }
    lines
}

/// The widest the help is drawn, and the warnings and changes windows.
const HELP_WIDTH: u16 = 100;
const WINDOW_WIDTH: u16 = 110;

/// The warnings window: each warning wrapped, its code first.
fn render_warnings(app: &RobotApp, frame: &mut Frame, area: Rect, scroll: usize) {
    let room = (area.width.saturating_sub(4).min(WINDOW_WIDTH) as usize).saturating_sub(2);
    let mut lines: Vec<Line> = Vec::new();
    if let Some(nearness) = nearness_text(app) {
        for part in crate::tui::view::text::wrap_words(&nearness, room, 2) {
            lines.push(Line::from(Span::styled(part, app.theme.fg(Role::Dim))));
        }
    }
    for w in app.warning_list() {
        let text = format!("{}: {}", w.code, w.message);
        for (i, part) in crate::tui::view::text::wrap_words(&text, room, 2)
            .into_iter()
            .enumerate()
        {
            let role = if i == 0 {
                Role::Warning
            } else {
                Role::Foreground
            };
            lines.push(Line::from(Span::styled(part, app.theme.fg(role))));
        }
    }
    if lines.is_empty() {
        lines.push(Line::from(
            "no warnings: the data's and every stopped method's are clear",
        ));
    }
    let title = format!("{} warnings", app.warning_list().len());
    render_scrolled(
        app,
        frame,
        area,
        (lines, scroll),
        (title, '!', WINDOW_WIDTH),
    );
}

/// The chance bound below which the warnings window gives a distance's p beside it (above,
/// the bound says nothing).
const NEARNESS_P_SHOWN: f64 = 0.05;

/// `nearest physical robot: LS 8.90 σ (p ≤ 4.5e-4) · IV 1.74 σ`: each stopped method's
/// distance, the `inconsistent` warning's measure shown whatever it is.
fn nearness_text(app: &RobotApp) -> Option<String> {
    let snapshot = app.snapshot.as_ref()?;
    let parts: Vec<String> = snapshot
        .methods
        .iter()
        .filter_map(|m| {
            let near = m.physical?;
            let p = match near.p_value {
                p if p < NEARNESS_P_SHOWN => {
                    format!(" (p ≤ {})", crate::number_format::p_value_text(Some(p)))
                }
                _ => String::new(),
            };
            Some(format!(
                "{} {:.2} σ{p}",
                m.method.key().to_uppercase(),
                near.sigmas
            ))
        })
        .collect();
    (!parts.is_empty()).then(|| format!("nearest physical robot: {}", parts.join(" · ")))
}

/// The changes since the pin (`P`), one line each, wrapped.
fn render_changes(app: &RobotApp, frame: &mut Frame, area: Rect, scroll: usize) {
    let room = (area.width.saturating_sub(4).min(WINDOW_WIDTH) as usize).saturating_sub(2);
    let lines: Vec<Line> = change_lines(app)
        .iter()
        .flat_map(|l| crate::tui::view::text::wrap_words(l, room, 4))
        .map(Line::from)
        .collect();
    render_scrolled(
        app,
        frame,
        area,
        (lines, scroll),
        ("since the pin".into(), 'P', WINDOW_WIDTH),
    );
}

/// A window over the screen, at most `max_width` wide, showing `lines` from `scroll` on, its title
/// saying which lines and with marks for those hidden, and the key that closes it.
fn render_scrolled(
    app: &RobotApp,
    frame: &mut Frame,
    area: Rect,
    (lines, scroll): (Vec<Line>, usize),
    (title, close, max_width): (String, char, u16),
) {
    let width = area.width.saturating_sub(4).min(max_width);
    let height = area.height.saturating_sub(2);
    let popup = Rect::new(area.x + (area.width - width) / 2, area.y + 1, width, height);
    let room = height.saturating_sub(2) as usize;
    let first = scroll.min(lines.len().saturating_sub(room));
    let shown = first..(first + room).min(lines.len());
    let more = crate::tui::view::text::more_marks(&shown, lines.len());
    let block = block(
        app,
        format!(
            "{title} · lines {}-{} of {}{more} · {close} closes",
            shown.start + 1,
            shown.end,
            lines.len()
        ),
    );
    frame.render_widget(Clear, popup);
    let inner = block.inner(popup);
    frame.render_widget(block, popup);
    frame.render_widget(Paragraph::new(lines[shown].to_vec()), inner);
}

fn render_help(app: &RobotApp, frame: &mut Frame, area: Rect, scroll: usize) {
    let width = area.width.saturating_sub(4).min(HELP_WIDTH);
    let key_width = 18usize;
    let text_width = (width as usize).saturating_sub(key_width + 3);
    let mut lines: Vec<Line> = Vec::new();
    for (keys, what) in HELP {
        for (i, part) in crate::tui::view::text::wrap_words(what, text_width, 0)
            .into_iter()
            .enumerate()
        {
            let k = if i == 0 { keys } else { "" };
            lines.push(Line::from(vec![
                Span::styled(format!("{k:<key_width$} "), app.theme.fg(Role::Accent)),
                Span::raw(part),
            ]));
        }
    }
    render_scrolled(
        app,
        frame,
        area,
        (lines, scroll),
        ("help".into(), '?', HELP_WIDTH),
    );
}

#[cfg(test)]
mod tests {
    use super::estimate_cell;

    /// The axis's cell, `value (σ%)` to five digits, fitted to the robot table's column with
    /// two spaces before the next: never a σ of zero, a σ of thousands of percent with
    /// fewer digits, a value of zero alone.
    #[test]
    fn cells_read_as_the_axis_screens() {
        assert_eq!(estimate_cell(2.097, 0.0002097), "2.0970 (0.01%)");
        assert_eq!(estimate_cell(100.0, 0.045), "100.00 (0.04%)");
        assert_eq!(estimate_cell(100.0, 0.000_045), "100.00 (5e-5%)");
        assert_eq!(estimate_cell(-0.0132057, 0.0126475), "-0.013206(96%)");
        assert_eq!(estimate_cell(0.00104717, 0.00926641), "0.0010472(885%)");
        // Where not even four digits and a σ fit (an exponent, a σ of 21,111 %): the value.
        assert_eq!(estimate_cell(-5.92996e-5, 0.0125188), "-5.930e-5");
        assert_eq!(estimate_cell(0.0, 1.0), "0.0000");
        for (v, sd) in [(9.34145e-4, 0.0211), (-0.0840, 0.00004), (1.84083, 0.021)] {
            assert!(
                estimate_cell(v, sd).chars().count() < super::CELL - 1,
                "{v} {sd}"
            );
        }
    }
}

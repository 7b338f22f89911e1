//! The Monte Carlo screen: progress, and empirical against predicted standard deviation per
//! method and parameter, from the core's summary of the runs received so far.
//!
//! The table keeps the columns that fit the screen, most telling first (method, parameter,
//! bias, ratio; then its interval and the failures; then the two σ; then the mean and the
//! truth), so that a number is left out whole rather than cut.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Gauge, Paragraph};

use super::text::{first_fitting, in_charset, wrap_words};
use crate::montecarlo::{MethodSummary, ParameterSummary, summarise};
use crate::report::format::significant;
use crate::tui::app::App;
use crate::tui::theme::Role;

/// One column of the table: header, width, and the cell of a row.
struct Column {
    header: &'static str,
    width: usize,
    /// Columns of one group are shown together or not at all; lower groups first.
    group: u8,
    /// Text, left-aligned (numbers are right-aligned).
    text: bool,
    cell: fn(&MethodSummary, &str, &ParameterSummary) -> String,
}

/// The columns in display order.
const COLUMNS: &[Column] = &[
    Column {
        header: "method",
        text: true,
        width: 6,
        group: 0,
        cell: |m, _, _| m.method.key().to_uppercase(),
    },
    Column {
        header: "param",
        text: true,
        width: 5,
        group: 0,
        cell: |_, name, _| name.to_string(),
    },
    Column {
        header: "truth",
        text: false,
        width: 8,
        group: 4,
        cell: |_, _, p| significant(p.truth, 6),
    },
    Column {
        header: "mean",
        text: false,
        width: 8,
        group: 3,
        cell: |_, _, p| shown(p.mean, |v| significant(v, 6)),
    },
    Column {
        header: "bias %",
        text: false,
        width: 7,
        group: 0,
        cell: |_, _, p| shown(p.bias_pct, |v| format!("{v:.2}")),
    },
    Column {
        header: "emp σ",
        text: false,
        width: 8,
        group: 2,
        cell: |_, _, p| shown(p.emp_std, |v| significant(v, 4)),
    },
    Column {
        header: "pred σ",
        text: false,
        width: 8,
        group: 2,
        cell: |_, _, p| shown(p.pred_std, |v| significant(v, 4)),
    },
    Column {
        header: "ratio",
        text: false,
        width: 5,
        group: 0,
        cell: |_, _, p| shown(p.ratio, |v| format!("{v:.2}")),
    },
    Column {
        header: "95% CI",
        text: false,
        width: 11,
        group: 1,
        cell: |_, _, p| {
            if p.ratio_ci.iter().all(|v| v.is_finite()) {
                format!("[{:.2},{:.2}]", p.ratio_ci[0], p.ratio_ci[1])
            } else {
                "–".into()
            }
        },
    },
    Column {
        header: "failed",
        text: false,
        width: 6,
        group: 1,
        cell: |m, _, _| m.failed.count.to_string(),
    },
];

/// A statistic as text, `–` where there is none (no converged run, or one run only).
fn shown(v: f64, text: impl Fn(f64) -> String) -> String {
    if v.is_finite() { text(v) } else { "–".into() }
}

/// The columns that fit `width` (one space between columns, one for the `!` mark).
fn columns_that_fit(width: usize) -> Vec<&'static Column> {
    let used = |group: u8| -> usize {
        COLUMNS
            .iter()
            .filter(|c| c.group <= group)
            .map(|c| c.width + 1)
            .sum::<usize>()
            + 1
    };
    let last = (0..=4).rev().find(|&g| used(g) <= width).unwrap_or(0);
    COLUMNS.iter().filter(|c| c.group <= last).collect()
}

fn table_line(columns: &[&Column], cells: impl Fn(&Column) -> String) -> String {
    columns
        .iter()
        .map(|c| {
            if c.text {
                format!("{:<w$}", cells(c), w = c.width)
            } else {
                format!("{:>w$}", cells(c), w = c.width)
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let block = app.block(
        " Monte Carlo — empirical vs predicted standard deviation ",
        None,
    );
    let inner = block.inner(body);
    frame.render_widget(block, body);
    let width = inner.width as usize;
    let runs_line = format!(
        "next run count {} (←→ change, g starts, G stops, Esc back)",
        app.mc_runs
    );
    let Some(mc) = &app.mc else {
        let text = [
            "g starts a Monte Carlo of the current knob settings: simulated EMPS experiments \
             (paper noise: 5e-6 m encoder, AR(1) force disturbance), identified by LS, IV and AIV.",
            "ratio = mean predicted σ / empirical σ; near 1 when the reported σ are right.",
            &runs_line,
        ];
        let lines: Vec<Line> = text
            .iter()
            .flat_map(|t| wrap_words(t, width, 0))
            .map(Line::from)
            .collect();
        frame.render_widget(Paragraph::new(lines), inner);
        return;
    };
    let done = mc.records.len();
    let head_text = head_lines(app, mc, runs_line, width);
    let [head, gauge, table] = Layout::vertical([
        Constraint::Length(head_text.len() as u16),
        Constraint::Length(1),
        Constraint::Min(0),
    ])
    .areas(inner);
    frame.render_widget(
        Paragraph::new(head_text.into_iter().map(Line::from).collect::<Vec<_>>()),
        head,
    );
    let ratio = if mc.runs == 0 {
        0.0
    } else {
        done as f64 / mc.runs as f64
    };
    let gauge_widget = Gauge::default()
        .ratio(ratio.clamp(0.0, 1.0))
        .label(format!("{done}/{}", mc.runs))
        .gauge_style(app.theme.fg(Role::Bar))
        .use_unicode(!app.ascii);
    frame.render_widget(gauge_widget, gauge);
    let Ok(summary) = summarise(&mc.config, &mc.records) else {
        frame.render_widget(
            Paragraph::new("the runs received cannot be summarised"),
            table,
        );
        return;
    };
    frame.render_widget(
        Paragraph::new(table_lines(
            app,
            &mc.config.model.names(),
            &summary.results,
            width,
        )),
        table,
    );
}

/// Progress, seeds and noise; the truth; the run count; and whether the knobs have moved
/// since these runs (said, with the knobs that moved): wrapped to `width`.
fn head_lines(
    app: &App,
    mc: &crate::tui::app::McView,
    runs_line: String,
    width: usize,
) -> Vec<String> {
    let state = if mc.running {
        "running"
    } else if mc.cancelled {
        "stopped"
    } else {
        "done"
    };
    let truth: Vec<String> = mc
        .config
        .model
        .names()
        .iter()
        .zip(&mc.config.truth)
        .map(|(n, t)| format!("{n} {}", significant(*t, 6)))
        .collect();
    let moved: Vec<&str> = mc.config.settings.first().map_or(vec![], |(_, raw)| {
        crate::settings::SETTINGS
            .iter()
            .filter(|s| (s.get)(raw) != (s.get)(&app.raw))
            .map(|s| s.key)
            .collect()
    });
    let stale = (!moved.is_empty()).then(|| {
        format!(
            "{} these runs are of earlier settings ({} changed since): g runs the current ones",
            app.glyphs().warning,
            moved.join(", ")
        )
    });
    [
        format!(
            "{}/{} runs {state} · seeds 1..{} · noise {}",
            mc.records.len(),
            mc.runs,
            mc.runs,
            mc.config.noise
        ),
        format!("truth {}", truth.join(" ")),
        runs_line,
    ]
    .iter()
    .chain(stale.iter())
    .flat_map(|t| wrap_words(t, width, 2))
    .collect()
}

/// The header, a row per method and parameter, and the legend of `!`.
fn table_lines(
    app: &App,
    names: &[String],
    results: &[MethodSummary],
    width: usize,
) -> Vec<Line<'static>> {
    let columns = columns_that_fit(width);
    let mut lines = vec![Line::from(Span::styled(
        table_line(&columns, |c| in_charset(c.header, app.ascii)),
        app.theme.fg(Role::Dim),
    ))];
    for m in results {
        for (name, p) in names
            .iter()
            .filter_map(|n| m.parameters.get(n).map(|p| (n.as_str(), p)))
        {
            let off = m.runs_used > 2 && (p.ratio_ci[0] > 1.0 || p.ratio_ci[1] < 1.0);
            let (mark, style) = if off {
                (app.glyphs().warning, app.theme.fg(Role::Warning))
            } else {
                (" ", app.theme.fg(Role::Foreground))
            };
            let row = table_line(&columns, |c| (c.cell)(m, name, p));
            lines.push(Line::from(Span::styled(format!("{row} {mark}"), style)));
        }
    }
    let legend = first_fitting(
        vec![
            "! marks a ratio whose 95 % interval excludes 1: that method's reported σ is wrong \
             here"
                .into(),
            "! the ratio's 95 % CI excludes 1: σ wrong".into(),
        ],
        width,
    );
    lines.extend(
        wrap_words(&in_charset(&legend, app.ascii), width, 2)
            .into_iter()
            .map(|l| Line::from(Span::styled(l, app.theme.fg(Role::Dim)))),
    );
    lines
}

//! The Monte Carlo screen: progress, and empirical against predicted standard deviation per
//! method and parameter, from the core's summary of the runs received so far.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Gauge, Paragraph};

use crate::montecarlo::summarise;
use crate::report::montecarlo::{header as mc_header, row as mc_row};
use crate::tui::app::App;
use crate::tui::theme::Role;

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let block = app.block(
        " Monte Carlo — empirical vs predicted standard deviation ",
        None,
    );
    let inner = block.inner(body);
    frame.render_widget(block, body);
    let Some(mc) = &app.mc else {
        frame.render_widget(
            Paragraph::new(vec![
                Line::from("g starts a Monte Carlo of the current knob settings: 100 simulated EMPS experiments"),
                Line::from("(paper noise: 5e-6 m encoder, AR(1) force disturbance), identified by LS, IV and AIV."),
                Line::from("ratio = mean predicted σ / empirical σ; near 1 when the reported σ are right."),
            ]),
            inner,
        );
        return;
    };
    let [head, gauge, table] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Min(0),
    ])
    .areas(inner);
    let done = mc.records.len();
    let state = if mc.running {
        "running"
    } else if mc.cancelled {
        "stopped"
    } else {
        "done"
    };
    frame.render_widget(
        Paragraph::new(format!(
            "{done}/{} runs {state} · noise {:?} · truth {:?} · seeds 1..{}",
            mc.runs, mc.config.noise, mc.config.truth, mc.runs
        )),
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
    let mut lines = vec![Line::from(Span::styled(
        mc_header(),
        app.theme.fg(Role::Dim),
    ))];
    for m in &summary.results {
        for name in mc.config.model.names() {
            let Some(p) = m.parameters.get(*name) else {
                continue;
            };
            let off = m.runs_used > 2 && (p.ratio_ci[0] > 1.0 || p.ratio_ci[1] < 1.0);
            let (mark, style) = if off {
                (app.glyphs().warning, app.theme.fg(Role::Warning))
            } else {
                (" ", app.theme.fg(Role::Foreground))
            };
            lines.push(Line::from(Span::styled(
                format!("{}{mark}", mc_row(m, name, p)),
                style,
            )));
        }
    }
    lines.push(Line::from(Span::styled(
        "! marks a ratio whose 95 % interval excludes 1: that method's reported σ is wrong here",
        app.theme.fg(Role::Dim),
    )));
    frame.render_widget(Paragraph::new(lines), table);
}

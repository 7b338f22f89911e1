//! The signals screen: measured against simulated position, measured against model force,
//! and the residual, for the selected method (at the browsed iteration), so a bad fit is
//! seen. The residual is plotted against time, position or velocity (`f`): against the
//! motion, with its binned means and the spatial periodogram's peak, it shows the shape of
//! the force the model lacks. Braille charts, or a plain character plot in ASCII mode.

use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, LegendPosition, Paragraph};

use super::text::first_fitting;
use crate::report::format::significant;
use crate::residual_map::{Bin, ResidualMap};
use crate::synthetic::relative_error_pct;
use crate::tui::app::App;
use crate::tui::mode::ResidualAxis;
use crate::tui::theme::Role;

/// One series of a panel: legend name, points, theme colour role.
type Series<'a> = (&'a str, &'a [(f64, f64)], Role);

/// A panel's horizontal axis: its label, and whether its first series is a scatter of
/// points (the residual against the motion) rather than a line in time.
#[derive(Clone, Copy)]
struct XAxis {
    label: &'static str,
    scatter: bool,
}

const TIME: XAxis = XAxis {
    label: "t (s)",
    scatter: false,
};

/// At most this many points per series are drawn.
const MAX_POINTS: usize = 2000;

/// The points (x, y) of the samples whose time `t` lies in `window` (seconds), thinned to
/// at most [`MAX_POINTS`] after they are picked (so a zoom shows the window's detail).
fn points(t: &[f64], x: &[f64], y: &[f64], window: (f64, f64)) -> Vec<(f64, f64)> {
    let inside: Vec<usize> = (0..t.len().min(x.len()).min(y.len()))
        .filter(|&k| t[k] >= window.0 && t[k] <= window.1)
        .collect();
    let stride = inside.len().div_ceil(MAX_POINTS).max(1);
    inside
        .iter()
        .step_by(stride)
        .map(|&k| (x[k], y[k]))
        .collect()
}

/// The app's time window in seconds of the record `t`, and its words for a title (none
/// for the whole record).
fn seconds_window(app: &App, t: &[f64]) -> ((f64, f64), String) {
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
        return ((f64::NEG_INFINITY, f64::INFINITY), String::new());
    };
    let window = app.time_window();
    if window.magnification() == 1 {
        return ((f64::NEG_INFINITY, f64::INFINITY), String::new());
    }
    let (lo, hi) = window.range();
    let span = last - first;
    let (a, b) = (first + lo * span, first + hi * span);
    let text = format!(
        " · t {}–{} s (×{})",
        significant(a, 4),
        significant(b, 4),
        window.magnification()
    );
    ((a, b), text)
}

fn bounds(series: &[&[(f64, f64)]]) -> ([f64; 2], [f64; 2]) {
    let mut xb = [f64::INFINITY, f64::NEG_INFINITY];
    let mut yb = [f64::INFINITY, f64::NEG_INFINITY];
    for s in series {
        for (x, y) in s.iter() {
            xb = [xb[0].min(*x), xb[1].max(*x)];
            yb = [yb[0].min(*y), yb[1].max(*y)];
        }
    }
    if !(yb[1] > yb[0]) {
        yb = [yb[0] - 1.0, yb[0] + 1.0];
    }
    (xb, yb)
}

pub(super) fn render(app: &App, frame: &mut Frame, body: Rect) {
    let Some(s) = app.signals() else {
        let block = app.block(" Signals ", None);
        let inner = block.inner(body);
        frame.render_widget(block, body);
        frame.render_widget(
            Paragraph::new("computing the signals of the selected method…"),
            inner,
        );
        return;
    };
    let (which, short) = match s.iteration {
        Some(i) => (
            format!("{}, iteration {i}", s.method.title()),
            format!("{} it {i}", s.method.key().to_uppercase()),
        ),
        None => (s.method.title().to_string(), s.method.key().to_uppercase()),
    };
    // The long title where it fits the panel, else the short one.
    let fit = |long: String, short: String| {
        first_fitting(vec![long, short], (body.width as usize).saturating_sub(2))
    };
    let areas = Layout::vertical([Constraint::Ratio(1, 3); 3]).split(body);
    let pos_err = relative_error_pct(&s.qm, &s.q_sim);
    let force_err = relative_error_pct(&s.force, &s.force_model);
    let (window, zoomed) = seconds_window(app, &s.t);
    let which = format!("{which}{zoomed}");
    let short = format!("{short}{zoomed}");
    let z = zoomed.as_str();
    let qm = points(&s.t, &s.t, &s.qm, window);
    let qs = points(&s.t, &s.t, &s.q_sim, window);
    let y = points(&s.t_decimated, &s.t_decimated, &s.force, window);
    let ym = points(&s.t_decimated, &s.t_decimated, &s.force_model, window);
    let residual = residual_panel(app.residual_axis(), s, &which, (window, z));
    let panels: [(String, XAxis, Vec<Series>); 3] = [
        (
            fit(
                format!(
                    " Position (m) — {which}: measured vs simulated, rel. error {pos_err:.4} % "
                ),
                format!(" q (m) — {short}, error {pos_err:.4} % "),
            ),
            TIME,
            vec![
                ("measured", &qm, Role::Foreground),
                ("simulated", &qs, Role::Position),
            ],
        ),
        (
            fit(
                format!(" Force (N){z}: measured vs model Wθ, rel. error {force_err:.3} % "),
                format!(" Force (N){z} vs Wθ, error {force_err:.3} % "),
            ),
            TIME,
            vec![
                ("measured", &y, Role::Foreground),
                ("model", &ym, Role::Model),
            ],
        ),
        (
            fit(residual.title.clone(), residual.short.clone()),
            residual.axis,
            residual.series(),
        ),
    ];
    for ((title, axis, series), area) in panels.into_iter().zip(areas.iter()) {
        let block = app.block(super::text::in_charset(&title, app.ascii), None);
        let inner = block.inner(*area);
        frame.render_widget(block, *area);
        if app.ascii {
            ascii_plot(app, frame.buffer_mut(), inner, &series, axis);
        } else {
            chart_plot(app, frame, inner, &series, axis);
        }
    }
}

/// The residual panel's titles, axis and points.
struct ResidualPanel {
    title: String,
    short: String,
    axis: XAxis,
    points: Vec<(f64, f64)>,
    /// The binned means (empty against time).
    means: Vec<(f64, f64)>,
}

impl ResidualPanel {
    fn series(&self) -> Vec<Series<'_>> {
        let mut out: Vec<Series> = vec![("residual", &self.points, Role::Residual)];
        if !self.means.is_empty() {
            out.push(("binned mean", &self.means, Role::Model));
        }
        out
    }
}

/// The residual against `axis`: in time as decimated; against position or velocity as a
/// scatter of the decimated rows with the binned means of the core's residual map.
fn residual_panel(
    axis: ResidualAxis,
    s: &crate::session::Signals,
    which: &str,
    (window, zoomed): ((f64, f64), &str),
) -> ResidualPanel {
    let td = &s.t_decimated;
    let map = s
        .residual_map
        .as_ref()
        .filter(|_| !s.q_decimated.is_empty());
    // The binned means are the whole record's: zoomed into a window, they are left out
    // rather than drawn over another part's points.
    let whole = !window.0.is_finite();
    let means = |bins: &[Bin]| match whole {
        true => bins.iter().map(|b| (b.centre, b.mean)).collect(),
        false => vec![],
    };
    match (axis, map) {
        (ResidualAxis::Position, Some(map)) => ResidualPanel {
            title: format!(
                " Residual (N) against position (m) — {which}: {} ",
                peak_text(map)
            ),
            short: format!(" Residual vs q: {} ", peak_text(map)),
            axis: XAxis {
                label: "q (m)",
                scatter: true,
            },
            points: points(td, &s.q_decimated, &s.residual, window),
            means: means(&map.by_position),
        },
        (ResidualAxis::Velocity, Some(map)) => ResidualPanel {
            title: format!(
                " Residual (N) against velocity (m/s) — {which}: friction the model lacks "
            ),
            short: " Residual vs velocity (m/s) ".into(),
            axis: XAxis {
                label: "q̇ (m/s)",
                scatter: true,
            },
            points: points(td, &s.qd_decimated, &s.residual, window),
            means: means(&map.by_velocity),
        },
        _ => ResidualPanel {
            title: format!(" Residual y − Wθ (N){zoomed} "),
            short: format!(" Residual y − Wθ (N){zoomed} "),
            axis: TIME,
            points: points(td, td, &s.residual, window),
            means: vec![],
        },
    }
}

/// The spatial periodogram's peak in words.
fn peak_text(map: &ResidualMap) -> String {
    match map.spatial_peak {
        Some(p) => format!(
            "peak {:.3} mm, {:.2} N, F {:.0}",
            p.period_m * 1e3,
            p.amplitude_n,
            p.f_statistic
        ),
        None => "no periodic peak".into(),
    }
}

/// A Braille chart of `series` with a legend and labelled axes.
fn chart_plot(app: &App, frame: &mut Frame, inner: Rect, series: &[Series], axis: XAxis) {
    let refs: Vec<&[(f64, f64)]> = series.iter().map(|(_, p, _)| *p).collect();
    let (xb, yb) = bounds(&refs);
    // The second curve is drawn with other marks, so the two differ without colour.
    let datasets: Vec<Dataset> = series
        .iter()
        .enumerate()
        .map(|(k, (name, p, role))| {
            Dataset::default()
                .name(*name)
                .marker(if k == 0 { Marker::Braille } else { Marker::Dot })
                .graph_type(if k == 0 && axis.scatter {
                    GraphType::Scatter
                } else {
                    GraphType::Line
                })
                .style(app.theme.fg(*role))
                .data(p)
        })
        .collect();
    // Four significant digits: a bound near zero reads as such, not as -0.000.
    let label = |v: f64| Span::raw(significant(v, 4));
    let mid = |b: [f64; 2]| (b[0] + b[1]) / 2.0;
    let chart = Chart::new(datasets)
        .legend_position(Some(LegendPosition::TopRight))
        .hidden_legend_constraints((Constraint::Percentage(60), Constraint::Percentage(80)))
        .x_axis(
            Axis::default()
                .title(axis.label)
                .bounds(xb)
                .labels([label(xb[0]), label(mid(xb)), label(xb[1])])
                .style(app.theme.fg(Role::Dim)),
        )
        .y_axis(
            Axis::default()
                .bounds(yb)
                .labels([label(yb[0]), label(yb[1])])
                .style(app.theme.fg(Role::Dim)),
        );
    frame.render_widget(chart, inner);
}

/// A character plot: one mark per column and series, with the y range written at the left.
fn ascii_plot(app: &App, buf: &mut Buffer, area: Rect, series: &[Series], axis: XAxis) {
    if area.width < 12 || area.height < 3 {
        return;
    }
    let refs: Vec<&[(f64, f64)]> = series.iter().map(|(_, p, _)| *p).collect();
    let (xb, yb) = bounds(&refs);
    let label_w = 10u16;
    let plot = Rect::new(
        area.x + label_w,
        area.y,
        area.width - label_w,
        area.height - 1,
    );
    buf.set_string(
        area.x,
        area.y,
        format!("{:>9.3}", yb[1]),
        app.theme.fg(Role::Dim),
    );
    buf.set_string(
        area.x,
        area.y + plot.height.saturating_sub(1),
        format!("{:>9.3}", yb[0]),
        app.theme.fg(Role::Dim),
    );
    let marks = ["*", "+", "o"];
    for (k, (_, pts, role)) in series.iter().enumerate() {
        for (x, y) in pts.iter() {
            let cx = ((x - xb[0]) / (xb[1] - xb[0]).max(1e-300) * (plot.width - 1) as f64).round()
                as u16;
            let cy = ((yb[1] - y) / (yb[1] - yb[0]) * (plot.height - 1) as f64).round() as u16;
            buf.set_string(
                plot.x + cx.min(plot.width - 1),
                plot.y + cy.min(plot.height - 1),
                marks[k % 3],
                app.theme.fg(*role),
            );
        }
    }
    let legend: Vec<String> = series
        .iter()
        .enumerate()
        .map(|(k, (n, _, _))| format!("{} {n}", marks[k % 3]))
        .collect();
    let range = if axis.scatter {
        format!(
            "{} {}..{}",
            super::text::in_charset(axis.label, true),
            significant(xb[0], 3),
            significant(xb[1], 3)
        )
    } else {
        format!("t {:.1}..{:.1} s", xb[0], xb[1])
    };
    let line = Line::from(format!("{range}   {}", legend.join("  ")));
    buf.set_line(
        area.x + label_w,
        area.y + area.height - 1,
        &line,
        area.width - label_w,
    );
}

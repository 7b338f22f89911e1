//! Where the robot interface's panes go at a screen size: the view draws in these areas,
//! and the app pages the table by the rows they leave it.

use ratatui::layout::{Constraint, Layout, Rect};

/// The smallest screen the panes fit in; below it a notice says so.
pub const MIN_WIDTH: u16 = 56;
pub const MIN_HEIGHT: u16 = 16;

/// Rows of the knobs' pane (nine knobs and the border).
const KNOB_ROWS: u16 = 11;

/// The areas of the screen: title, knobs, table, lower pane, verdict, status, keys.
pub struct Areas {
    pub title: Rect,
    pub knobs: Rect,
    pub table: Rect,
    pub lower: Rect,
    pub verdict: Rect,
    pub status: Rect,
    pub keys: Rect,
}

pub fn areas(area: Rect) -> Areas {
    let body = area.height.saturating_sub(4);
    let top = KNOB_ROWS.max(body * 55 / 100).min(body);
    let [title, upper, lower, verdict, status, keys] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(top),
        Constraint::Length(body - top),
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    let knob_width = if area.width >= 80 { 28 } else { 24 };
    let [knobs, table] =
        Layout::horizontal([Constraint::Length(knob_width), Constraint::Min(10)]).areas(upper);
    Areas {
        title,
        knobs,
        table,
        lower,
        verdict,
        status,
        keys,
    }
}

/// Rows of base parameters the table shows on a screen of `size`.
pub fn table_page(size: (u16, u16)) -> usize {
    let area = Rect::new(0, 0, size.0, size.1);
    areas(area).table.height.saturating_sub(3) as usize
}

//! When a live screen is drawn: when something changed (a key, an answer, a resize) and,
//! while a screen with a clock waits on work, at the clock's pace. Drawing at every poll
//! rebuilt the whole screen 200–500 times a second while the methods computed, taking a
//! share of the two cores they run on for a picture that had not changed.

use std::time::{Duration, Instant};

/// The redraw rule of one live screen.
#[derive(Debug)]
pub struct Redraw {
    /// When the screen was last drawn, and at which size.
    drawn: Option<(Instant, (u16, u16))>,
    changed: bool,
}

impl Default for Redraw {
    fn default() -> Self {
        Redraw {
            drawn: None,
            changed: true,
        }
    }
}

impl Redraw {
    /// Something the screen shows changed: draw at the next look.
    pub fn changed(&mut self) {
        self.changed = true;
    }

    /// Whether to draw now, at terminal size `size`; `clock`: the period of a clock the
    /// screen shows while work goes on (None: nothing on it moves by itself). True also the
    /// first time and after a resize; a true answer counts as drawn.
    pub fn due(&mut self, size: (u16, u16), clock: Option<Duration>) -> bool {
        let clock_due =
            clock.is_some_and(|period| self.drawn.is_some_and(|(at, _)| at.elapsed() >= period));
        let due = self.changed || clock_due || self.drawn.is_none_or(|(_, s)| s != size);
        if due {
            self.drawn = Some((Instant::now(), size));
            self.changed = false;
        }
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_first_on_a_change_and_on_a_resize_only() {
        let mut r = Redraw::default();
        assert!(r.due((80, 24), None), "the first look draws");
        assert!(!r.due((80, 24), None), "nothing changed");
        r.changed();
        assert!(r.due((80, 24), None));
        assert!(!r.due((80, 24), None));
        assert!(r.due((100, 30), None), "a resize draws");
        assert!(!r.due((100, 30), None));
    }

    #[test]
    fn a_clock_draws_at_its_pace() {
        let mut r = Redraw::default();
        assert!(r.due((80, 24), Some(Duration::from_millis(20))));
        assert!(!r.due((80, 24), Some(Duration::from_millis(20))));
        std::thread::sleep(Duration::from_millis(25));
        assert!(!r.due((80, 24), None), "no clock: no redraw by time");
        assert!(r.due((80, 24), Some(Duration::from_millis(20))));
    }
}

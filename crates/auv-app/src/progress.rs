//! Progress of long commands (a sweep, a robust plan over an ensemble) as front ends show it:
//! the core reports each unit of work done ([`auv_core::plan::Progress`]), from any thread;
//! [`Tenths`] turns those reports into one event per tenth of the work, for a front end that
//! is not drawing a bar (a log file, a batch job's stderr, a web page's event stream).

use std::sync::atomic::{AtomicUsize, Ordering};

/// Which tenths of a piece of work have been reported.
#[derive(Debug, Default)]
pub struct Tenths {
    reported: AtomicUsize,
}

impl Tenths {
    /// A new piece of work, nothing reported yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// For `done` units of `total`: the percentage (10, 20, ... 100) to report now, when a
    /// tenth not reported before has been reached, once each whatever the order and thread of
    /// the calls.
    ///
    /// ```
    /// let t = auv_app::progress::Tenths::new();
    /// let reported: Vec<u32> = (1..=25).filter_map(|d| t.crossed(d, 25)).collect();
    /// assert_eq!(reported, [10, 20, 30, 40, 50, 60, 70, 80, 90, 100]);
    /// assert_eq!(t.crossed(7, 25), None);
    /// ```
    pub fn crossed(&self, done: usize, total: usize) -> Option<u32> {
        if total == 0 {
            return None;
        }
        let tenth = (done.min(total) * 10 / total).min(10);
        let before = self.reported.fetch_max(tenth, Ordering::Relaxed);
        (tenth > before).then_some(10 * tenth as u32)
    }
}

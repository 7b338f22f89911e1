//! The interface's Monte Carlo on its own thread: one run at a time (each run uses the
//! cores for its methods), a reply per finished run, stopped by a flag between runs.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::thread::JoinHandle;

use super::app::Reply;
use crate::montecarlo::McConfig;

/// A running Monte Carlo.
pub struct McWorker {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl McWorker {
    /// Starts runs with seeds 1..=runs, sending a reply per run to `replies`.
    pub fn start(id: u64, config: McConfig, runs: usize, replies: Sender<Reply>) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let handle = std::thread::spawn(move || {
            for seed in 1..=runs as u64 {
                if flag.load(Ordering::Relaxed) {
                    let _ = replies.send(Reply::McEnded {
                        id,
                        cancelled: true,
                    });
                    return;
                }
                let record = config.run_one(seed);
                if replies
                    .send(Reply::McRun {
                        id,
                        record: Box::new(record),
                    })
                    .is_err()
                {
                    return;
                }
            }
            let _ = replies.send(Reply::McEnded {
                id,
                cancelled: false,
            });
        });
        McWorker {
            stop,
            handle: Some(handle),
        }
    }

    /// Asks the worker to stop after the run in progress.
    pub fn cancel(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

impl Drop for McWorker {
    fn drop(&mut self) {
        self.cancel();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

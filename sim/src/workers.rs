//! Persistent worker threads for the simulator's parallel per-tick work (the laser fans).
//! Starting threads for every tick cost about 40 us each on the development VM, a tenth of
//! a tick's casting at 8 robots; parked workers are woken instead.

use std::sync::mpsc;
use std::sync::Arc;
use std::thread::JoinHandle;

type Job = Arc<dyn Fn() + Send + Sync>;

/// `n` parked threads that each run a job when [`Workers::run`] hands them one.
pub(crate) struct Workers {
    senders: Vec<mpsc::Sender<Job>>,
    handles: Vec<JoinHandle<()>>,
}

impl Workers {
    /// `n` worker threads (0 is allowed: every job then runs on the caller alone).
    pub fn new(n: usize) -> Workers {
        let mut senders = Vec::new();
        let mut handles = Vec::new();
        for k in 0..n {
            let (tx, rx) = mpsc::channel::<Job>();
            let spawned = std::thread::Builder::new()
                .name(format!("sim-worker-{k}"))
                .spawn(move || {
                    while let Ok(job) = rx.recv() {
                        job();
                    }
                });
            match spawned {
                Ok(h) => {
                    senders.push(tx);
                    handles.push(h);
                }
                Err(e) => {
                    log::warn!("simulator: could not start worker thread {k}: {e}; using fewer");
                    break;
                }
            }
        }
        Workers { senders, handles }
    }

    /// Worker threads (the caller comes on top).
    pub fn len(&self) -> usize {
        self.senders.len()
    }

    /// Runs `job` on every worker and on the caller. It returns when the caller's run
    /// returns; the job itself must tell the caller when the workers' share is done (the
    /// simulator's jobs send their results over a channel the caller drains).
    pub fn run(&self, job: Job) {
        for tx in &self.senders {
            // A worker that died (a panic inside a job) just does not help.
            let _ = tx.send(job.clone());
        }
        job();
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        self.senders.clear();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

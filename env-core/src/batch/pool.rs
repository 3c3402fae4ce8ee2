//! [`WorkerPool`]: the batch's threads, the calling thread plus a dedicated rayon pool.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use super::BatchError;
use crate::error::ParamError;

/// The batch's threads: the calling thread plus a dedicated rayon pool of `num_threads - 1`
/// workers, built on first use.
///
/// A parallel call shares its items (sub-envs) through one iterator behind a mutex: the
/// calling thread starts on them at once and each worker joins as soon as it is awake, taking
/// the next item until none is left. The caller's own work hides the workers' wake-up, and a
/// sub-env that resets during the step (a FigureEight reset flies the take-off, as long as many
/// steps) keeps one thread while the others take the rest (docs/performance.md, "Threads"). Each item's result depends on its own data only, so the scheduling never shows in
/// the results.
///
/// Forking a process copies the pool's bookkeeping but not its threads: a parallel call in the
/// child would wait forever for workers that do not exist. The pool therefore remembers the
/// process that built it; in another process (a forked child) the stale pool is leaked, not
/// dropped (its drop would signal threads of the parent's image), and a fresh one is built.
#[derive(Debug)]
pub struct WorkerPool {
    num_threads: usize,
    pool: Option<(u32, rayon::ThreadPool)>,
}

/// How long the calling thread spins, once its share of a parallel call is done, for the
/// workers' last items before it sleeps (s): woken from sleep it would take as long as a worker
/// to wake (docs/performance.md, "Threads").
pub const CALLER_SPIN_S: f64 = 2e-4;

impl WorkerPool {
    /// `num_threads` >= 1 requested (the calling thread included); `None` takes the machine's
    /// available parallelism. The pool runs at most `useful` threads (a batch's sub-envs: one
    /// item each) and at most the machine's available parallelism
    /// (`std::thread::available_parallelism`, which honours cgroup CPU quotas): threads beyond
    /// either can never work at once, and each costs a wake-up per call (1000 threads made a
    /// 16-env step take 0.3 s). [`WorkerPool::num_threads`] is the count used; the results do
    /// not depend on it.
    pub fn new(num_threads: Option<usize>, useful: usize) -> Result<Self, ParamError> {
        let available = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let requested = match num_threads {
            Some(0) => {
                return Err(ParamError::new("num_threads", 0, "an integer >= 1"));
            }
            Some(n) => n,
            None => available,
        };
        Ok(Self {
            num_threads: requested.min(available).min(useful.max(1)),
            pool: None,
        })
    }

    pub fn num_threads(&self) -> usize {
        self.num_threads
    }

    /// Runs `job` on every item: on the calling thread alone unless `parallel` (and more than
    /// one thread), else shared with the workers (see the type's docs).
    pub(super) fn for_each<I>(
        &mut self,
        parallel: bool,
        items: I,
        job: impl Fn(I::Item) + Sync,
    ) -> Result<(), BatchError>
    where
        I: Iterator + Send,
    {
        let workers = self.num_threads - 1;
        if !parallel || workers == 0 {
            items.for_each(job);
            return Ok(());
        }
        let pool = self.pool()?;
        let queue = Mutex::new(items);
        let drain = || {
            loop {
                // A panicking job poisons nothing that matters: the iterator only hands out.
                let next = queue.lock().unwrap_or_else(PoisonError::into_inner).next();
                match next {
                    Some(item) => job(item),
                    None => break,
                }
            }
        };
        let finished = AtomicUsize::new(0);
        pool.in_place_scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|_| {
                    drain();
                    finished.fetch_add(1, Ordering::AcqRel);
                });
            }
            drain();
            // Spin for the workers' last items: waiting asleep, the caller would take as long
            // to wake as a worker does.
            let start = Instant::now();
            while finished.load(Ordering::Acquire) < workers
                && start.elapsed().as_secs_f64() < CALLER_SPIN_S
            {
                std::hint::spin_loop();
            }
        });
        Ok(())
    }

    /// The workers of this process, built if needed.
    fn pool(&mut self) -> Result<&rayon::ThreadPool, BatchError> {
        let pid = std::process::id();
        if self.pool.as_ref().is_some_and(|(p, _)| *p != pid)
            && let Some(stale) = self.pool.take()
        {
            std::mem::forget(stale);
        }
        if self.pool.is_none() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.num_threads - 1)
                .thread_name(|i| format!("tetherfly-batch-{i}"))
                .build()
                .map_err(|e| BatchError::ThreadPool(e.to_string()))?;
            self.pool = Some((pid, pool));
        }
        match &self.pool {
            Some((_, pool)) => Ok(pool),
            None => Err(BatchError::ThreadPool("not built".to_owned())),
        }
    }
}

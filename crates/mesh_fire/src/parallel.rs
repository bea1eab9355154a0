//! Running a step's parallel chunks: on a host's thread pool ([`JobPool`], e.g. a game
//! engine's) or on scoped threads of its own ([`ScopedThreads`]). Results never depend on
//! which, nor on the order the chunks run in.

/// A host's thread pool, for the parallel chunks of the front advance
/// ([`crate::FireSim::set_job_pool`]) and of the particle motion
/// ([`crate::Flames::set_job_pool`]): a game engine hands its own pool, so the chunks run on
/// threads that are already awake instead of new ones. Without one, scoped threads.
///
/// ```
/// use mesh_fire::JobPool;
/// /// Runs the jobs one after another (a pool of one thread).
/// struct InOrder;
/// impl JobPool for InOrder {
///     fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
///         (0..count).for_each(job);
///     }
/// }
/// let ran = std::sync::atomic::AtomicUsize::new(0);
/// InOrder.run(3, &|_| {
///     ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
/// });
/// assert_eq!(ran.into_inner(), 3);
/// ```
pub trait JobPool: Send + Sync {
    /// Calls `job(0)`, …, `job(count - 1)`, each exactly once, in parallel where it can;
    /// returns once every call has returned.
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync));
}

/// The default [`JobPool`]: a scoped thread per job but the first, which runs on the
/// calling thread.
///
/// ```
/// use mesh_fire::{JobPool, ScopedThreads};
/// let sum = std::sync::atomic::AtomicUsize::new(0);
/// ScopedThreads.run(4, &|i| {
///     sum.fetch_add(i, std::sync::atomic::Ordering::Relaxed);
/// });
/// assert_eq!(sum.into_inner(), 0 + 1 + 2 + 3);
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct ScopedThreads;

impl JobPool for ScopedThreads {
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        std::thread::scope(|scope| {
            for i in 1..count {
                scope.spawn(move || job(i));
            }
            if count > 0 {
                job(0);
            }
        });
    }
}

/// A simulation's pool, if the host gave one.
#[derive(Clone, Default)]
pub(crate) struct HostPool(pub(crate) Option<std::sync::Arc<dyn JobPool>>);

impl HostPool {
    /// Runs `job(0..count)` on the host's pool, or on scoped threads; one job runs here.
    pub(crate) fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        match (&self.0, count) {
            (_, 0) => {}
            (_, 1) => job(0),
            (Some(pool), _) => pool.run(count, job),
            (None, _) => ScopedThreads.run(count, job),
        }
    }

    /// Runs each work of `works` once (the leading `Some`s; the first here), in parallel
    /// where it can. Each sits in its own slot, taken out by the job that runs it: what
    /// lets one-shot works with `&mut` borrows go to a pool that only shares `&job`.
    pub(crate) fn run_each<W: FnOnce() + Send, const N: usize>(&self, works: [Option<W>; N]) {
        let count = works.iter().take_while(|w| w.is_some()).count();
        let slots = works.map(std::sync::Mutex::new);
        self.run(count, &|c| {
            let work = slots[c].lock().ok().and_then(|mut w| w.take());
            if let Some(work) = work {
                work();
            }
        });
    }
}

impl std::fmt::Debug for HostPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "HostPool(host)"
        } else {
            "HostPool(scoped threads)"
        })
    }
}

//! Bevy's task pools as the core's [`mesh_fire::JobPool`]: where the fires' and flames'
//! parallel chunks run.

/// Bevy's compute pool as the fires' and flames' [`mesh_fire::JobPool`]: their chunks run on its
/// threads rather than on threads spawned per pass (which the scheduler was seen to queue
/// on the busy core, beside the system's own thread, while the other core idled). Scoped
/// threads still serve a pool of one thread.
pub(crate) struct ComputePoolJobs;

impl mesh_fire::JobPool for ComputePoolJobs {
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        match bevy::tasks::ComputeTaskPool::try_get() {
            Some(pool) if pool.thread_num() > 1 => {
                pool.scope(|scope| {
                    for c in 1..count {
                        scope.spawn(async move { job(c) });
                    }
                    // (The first chunk here, while the pool takes the others.)
                    job(0);
                });
            }
            _ => mesh_fire::ScopedThreads.run(count, job),
        }
    }
}

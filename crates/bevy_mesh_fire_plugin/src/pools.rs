//! Bevy's task pools as the core's [`mesh_fire::JobPool`]: where the fires' and flames'
//! parallel chunks run.

use crate::settings::FireSettings;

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

/// [`FireSettings::threads_side_by_side`] for Bevy's compute pool (which runs systems).
pub(crate) fn side_by_side_threads(settings: &FireSettings) -> Option<(usize, usize)> {
    settings.threads_side_by_side(bevy::tasks::ComputeTaskPool::try_get()?.thread_num())
}

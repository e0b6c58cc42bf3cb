//! Jobs side by side: one thread per job in flight, each with a rayon pool of its own (every
//! parallel loop inside a job runs on that pool's threads only), taking the next job as it
//! finishes one. The caller's thread sees every start and end as it happens.

use super::schedule::Plan;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What happened to job `k` of the list.
pub enum Update<R> {
    Started,
    /// Its result (`Err` with the panic's message when it panicked: a bug, caught so that it
    /// fails that job only) and its wall time (s).
    Ended(Result<anyhow::Result<R>, String>, f64),
}

/// Run `work` on every item of `jobs`, `plan.jobs` at a time with `plan.threads_per_job`
/// threads each; `on` gets each item's index and updates, on this thread.
pub fn run_all<J: Sync, R: Send>(
    jobs: &[J],
    plan: Plan,
    work: impl Fn(&J) -> anyhow::Result<R> + Sync,
    mut on: impl FnMut(usize, Update<R>),
) -> anyhow::Result<()> {
    let pools: Vec<rayon::ThreadPool> = (0..plan.jobs)
        .map(|w| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(plan.threads_per_job)
                .thread_name(move |i| format!("batch-{w}-{i}"))
                .build()
        })
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("cannot start the jobs' threads: {e}"))?;
    let next = AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Update<R>)>();
    std::thread::scope(|scope| {
        for pool in &pools {
            let (tx, next, work) = (tx.clone(), &next, &work);
            scope.spawn(move || loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(k) else { break };
                let _ = tx.send((k, Update::Started));
                let t = Instant::now();
                let r = tangent_core::io::guard::catch(|| pool.install(|| work(job)));
                let _ = tx.send((k, Update::Ended(r, t.elapsed().as_secs_f64())));
            });
        }
        drop(tx);
        for (k, update) in rx {
            on(k, update);
        }
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_runs_once_on_its_pool_and_a_panic_fails_only_its_own() {
        tangent_core::io::guard::install_quiet_hook();
        let plan = Plan {
            jobs: 2,
            threads_per_job: 3,
            cores: 6,
        };
        let items: Vec<usize> = (0..7).collect();
        let mut ended = vec![0usize; items.len()];
        let mut threads = Vec::new();
        run_all(
            &items,
            plan,
            |&i| {
                if i == 3 {
                    panic!("job three");
                }
                Ok(rayon::current_num_threads())
            },
            |k, u| {
                if let Update::Ended(r, _) = u {
                    ended[k] += 1;
                    match r {
                        Ok(Ok(n)) => threads.push(n),
                        Err(message) => assert!(k == 3 && message.contains("job three")),
                        Ok(Err(e)) => panic!("{e}"),
                    }
                }
            },
        )
        .unwrap();
        assert_eq!(ended, vec![1; 7]);
        assert_eq!(threads, vec![3; 6]);
    }
}

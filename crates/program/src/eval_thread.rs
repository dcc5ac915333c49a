//! The second thread of the constraint evaluations that two threads share
//! ([`crate::assembly`], "Evaluation on two threads").
//!
//! A job handed to a sleeping thread starts late: on this project's 2-core
//! KVM guest the idle virtual CPU halts, and waking it takes tens of
//! microseconds, sometimes milliseconds, more than many evaluations take
//! (on drone the evaluations handed to rayon's sleeping pool took 51 ms in
//! all against 45 ms on one thread, docs/benchmarks.md). So the shared
//! evaluations have a pool of one thread of their own ([`pool`]) that
//! stays awake between them: each hand-over ([`handing_over`]) starts a
//! *poller* on it unless one runs; the poller runs the jobs handed over
//! (`rayon::yield_now`), yields its core to the operating system between
//! polls, and returns after [`IDLE_LIMIT`] without a hand-over. Within a
//! solve the gaps between evaluations (the factorization, the line
//! search's vector work) are far shorter, so only the first evaluation
//! after a pause waits for the thread to wake up.
//!
//! The poller only decides how soon the thread takes a job: a job handed
//! over while none runs still runs, and the results never depend on which
//! thread computed them.
//!
//! Other work shares the same thread: [`map`] and [`map_after`] (public as
//! `map_on_two_threads` and `map_on_two_threads_after`: the trajectory
//! build's initial queries) and the interior-point method's
//! inertia-correction trials two at a time ([`awake_pool`]). The calling
//! thread waits for the other's job by spinning ([`wait_for`]), not asleep
//! in the scope's latch: waking up from it takes 20-40 us on this machine.

use rayon::{ThreadPool, ThreadPoolBuilder, Yield};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long the poller goes on polling after the last hand-over.
pub const IDLE_LIMIT: Duration = Duration::from_millis(5);

/// The evaluations' pool (`None` if its thread could not be started: the
/// evaluations then stay on the calling thread).
static POOL: OnceLock<Option<ThreadPool>> = OnceLock::new();
/// The origin of [`LAST`].
static EPOCH: OnceLock<Instant> = OnceLock::new();
/// Nanoseconds from [`EPOCH`] to the last hand-over.
static LAST: AtomicU64 = AtomicU64::new(0);
/// True while a poller runs (or is about to).
static POLLING: AtomicBool = AtomicBool::new(false);

/// The one-thread pool of the shared evaluations.
pub(crate) fn pool() -> Option<&'static ThreadPool> {
    POOL.get_or_init(|| {
        ThreadPoolBuilder::new()
            .num_threads(1)
            .thread_name(|_| "mott-eval".to_owned())
            .build()
            .ok()
    })
    .as_ref()
}

/// True when the evaluations may use a second thread: `RAYON_NUM_THREADS`
/// is 2 or more, or it is unset (or 0, rayon's "one per core") and the
/// machine has two cores or more (read once).
pub(crate) fn two_cores() -> bool {
    static TWO: OnceLock<bool> = OnceLock::new();
    *TWO.get_or_init(|| {
        match std::env::var("RAYON_NUM_THREADS").map(|v| v.trim().parse::<usize>()) {
            Ok(Ok(t)) if t > 0 => t >= 2,
            _ => std::thread::available_parallelism().is_ok_and(|p| p.get() >= 2),
        }
    })
}

/// `f` of every item, in order, computed by the calling thread and the
/// pool's thread (when there are two cores and two items or more), each
/// taking the next item nobody has taken. The results do not depend on
/// which thread computed them; a panic of `f` on either thread is the
/// caller's (rayon re-raises it at the end of the scope).
pub(crate) fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    if items.len() < 2 {
        return items.iter().map(f).collect();
    }
    map_after(items, f, || ()).1
}

/// [`map`], the calling thread running `first` before it takes items:
/// the pool's thread starts on them at once. Without a second thread,
/// `first` and then the items on the calling thread.
pub(crate) fn map_after<T: Sync, R: Send, B>(
    items: &[T],
    f: impl Fn(&T) -> R + Sync,
    first: impl FnOnce() -> B,
) -> (B, Vec<R>) {
    let pool = match shareable_pool() {
        Some(pool) if !items.is_empty() && two_cores() => pool,
        _ => {
            let b = first();
            return (b, items.iter().map(f).collect());
        }
    };
    let next = AtomicUsize::new(0);
    // The items one thread took (increasing indices) and their results.
    let work = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = items.get(i) else {
                return done;
            };
            done.push((i, f(item)));
        }
    };
    let (mut mine, mut theirs) = (Vec::new(), Vec::new());
    let done = AtomicBool::new(false);
    handing_over(pool);
    let b = pool.in_place_scope(|scope| {
        scope.spawn(|_| {
            let _done = SetOnDrop(&done);
            theirs = work();
        });
        let b = first();
        mine = work();
        wait_for(&done);
        b
    });
    // Both runs are sorted by index and together hold every item once.
    let mut out = Vec::with_capacity(items.len());
    let (mut mine, mut theirs) = (mine.into_iter().peekable(), theirs.into_iter().peekable());
    loop {
        let take_mine = match (mine.peek(), theirs.peek()) {
            (Some(a), Some(b)) => a.0 < b.0,
            (Some(_), None) => true,
            (None, Some(_)) => false,
            (None, None) => return (b, out),
        };
        out.extend(
            if take_mine {
                mine.next()
            } else {
                theirs.next()
            }
            .map(|(_, r)| r),
        );
    }
}

/// Waits until `flag` is set, spinning: for a job on the pool's thread to
/// finish before the scope that spawned it ends. Asleep in the scope's
/// latch, the calling thread would wake up tens of microseconds after the
/// job ended on this project's machine.
pub(crate) fn wait_for(flag: &AtomicBool) {
    while !flag.load(Ordering::Acquire) {
        std::hint::spin_loop();
    }
}

/// Sets its flag when dropped (also when the job that holds it unwinds:
/// the scope re-raises the panic after [`wait_for`] returns).
pub(crate) struct SetOnDrop<'a>(pub(crate) &'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// The pool, when there are two cores and its thread is polling (a job
/// handed over now starts at once); `None` otherwise.
pub(crate) fn awake_pool() -> Option<&'static ThreadPool> {
    let polling = POLLING.load(Ordering::SeqCst) && recent();
    if polling && two_cores() {
        shareable_pool()
    } else {
        None
    }
}

/// The pool, unless the calling thread is its own thread (work nested in
/// a job of the pool, such as a solve inside [`map`]): a job it handed to
/// itself would never start while it waits for it.
pub(crate) fn shareable_pool() -> Option<&'static ThreadPool> {
    pool().filter(|p| p.current_thread_index().is_none())
}

/// Nanoseconds since [`EPOCH`].
fn now() -> u64 {
    let epoch = *EPOCH.get_or_init(Instant::now);
    u64::try_from(epoch.elapsed().as_nanos()).unwrap_or(u64::MAX)
}

/// To be called before a job is handed to `pool`: keeps (or starts) the
/// poller.
pub(crate) fn handing_over(pool: &ThreadPool) {
    LAST.store(now(), Ordering::SeqCst);
    if !POLLING.swap(true, Ordering::SeqCst) {
        pool.spawn(poll);
    }
}

/// True while the last hand-over is more recent than [`IDLE_LIMIT`].
fn recent() -> bool {
    let limit = u64::try_from(IDLE_LIMIT.as_nanos()).unwrap_or(u64::MAX);
    now().saturating_sub(LAST.load(Ordering::SeqCst)) < limit
}

/// The poller. A hand-over that comes while it stops (after its last
/// check, before it clears [`POLLING`]) found the flag set and started no
/// other, so it checks once more after clearing it.
fn poll() {
    loop {
        while recent() {
            if rayon::yield_now() != Some(Yield::Executed) {
                std::thread::yield_now();
            }
        }
        POLLING.store(false, Ordering::SeqCst);
        if !recent() || POLLING.swap(true, Ordering::SeqCst) {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared map returns every result in the items' order, for any
    /// number of items, and re-raises a panic of either thread.
    #[test]
    fn map_keeps_the_order() {
        for len in [0, 1, 2, 3, 17, 200] {
            let items: Vec<usize> = (0..len).collect();
            let squares = map(&items, |&i| {
                // Uneven work, so both threads take items.
                let spin: usize = (0..(i % 7) * 500).sum();
                (i * i, spin)
            });
            let want: Vec<usize> = items.iter().map(|&i| i * i).collect();
            assert_eq!(squares.iter().map(|s| s.0).collect::<Vec<_>>(), want);
        }
        let items: Vec<usize> = (0..64).collect();
        let panicked = std::panic::catch_unwind(|| {
            map(&items, |&i| {
                assert!(i != 40, "item 40");
                i
            })
        });
        assert!(panicked.is_err());
        // With work first on the calling thread: the other thread takes
        // items meanwhile, and the order is kept.
        let items: Vec<usize> = (0..40).collect();
        let (first, doubled) = map_after(
            &items,
            |&i| 2 * i,
            || (0..200_000u64).fold(0u64, |a, k| a.wrapping_add(k * k)),
        );
        assert_eq!(
            first,
            (0..200_000u64).fold(0u64, |a, k| a.wrapping_add(k * k))
        );
        assert_eq!(doubled, items.iter().map(|&i| 2 * i).collect::<Vec<_>>());
    }

    /// A map inside a map's item (on either thread, the pool's own one
    /// included) runs that item's map on its thread alone instead of
    /// waiting for itself, and the pair factorizations are not offered
    /// there.
    #[test]
    fn nested_maps_finish() {
        let outer: Vec<usize> = (0..8).collect();
        let sums = map(&outer, |&i| {
            if pool().is_some_and(|p| p.current_thread_index().is_some()) {
                assert!(awake_pool().is_none());
            }
            let inner: Vec<usize> = (0..50).map(|k| k + i).collect();
            map(&inner, |&k| k * 2).iter().sum::<usize>()
        });
        let want: Vec<usize> = outer
            .iter()
            .map(|&i| (0..50).map(|k| 2 * (k + i)).sum())
            .collect();
        assert_eq!(sums, want);
    }

    /// A job handed over runs, whether a poller runs or not, and the poller
    /// stops once idle.
    #[test]
    fn jobs_run_and_the_poller_stops() {
        let pool = pool().expect("a thread");
        let run = |hand_over: bool| {
            let mut hit = false;
            if hand_over {
                handing_over(pool);
            }
            pool.in_place_scope(|s| s.spawn(|_| hit = true));
            hit
        };
        assert!(run(false));
        assert!(run(true));
        assert!(run(true));
        let stopped = (0..200).any(|_| {
            std::thread::sleep(IDLE_LIMIT);
            !POLLING.load(Ordering::SeqCst)
        });
        assert!(stopped, "the poller still runs 200 idle limits later");
        assert!(run(true));
    }
}

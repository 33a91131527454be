//! Where parallel work runs, and how it is stopped: evaluating a function of one point over
//! many points, in parallel, in chunks.
//!
//! Each output depends only on its own index, so results do not depend on the thread count.
//! Every [`Executor`] carries a [`Control`]: its parallel loops skip the remaining points once a
//! stop is asked for and return [`Error::Interrupted`], and chunked loops record their progress
//! in it.

use crate::base::control::Control;
use crate::base::error::Error;
use rayon::prelude::*;
use std::sync::{Arc, Mutex, OnceLock};

/// The most threads a pool may have. Far above any machine's cores, low enough that a pool is
/// built in milliseconds and its stacks fit in memory.
pub const MAX_THREADS: usize = 1024;

/// Pools kept for reuse (the most recently used first) hold at most this many threads in all;
/// older ones are dropped, and their threads end once no running call holds them. A loop over
/// thread counts thus leaves a bounded number of idle threads behind.
const CACHED_THREADS: usize = 256;

/// Below this many points `fill` stays on the calling thread: cheap points are not worth a
/// trip through the pool.
const SMALL: usize = 256;

#[derive(Clone)]
enum Threads {
    /// rayon's global pool (one thread per core).
    Global,
    /// A pool of a given size.
    Pool(Arc<rayon::ThreadPool>),
    /// The calling thread alone: for work that must stay on it (laws that call into Python).
    Inline,
}

/// Where parallel work runs (rayon's global pool, a pool of a given size, or the calling thread)
/// and the [`Control`] that can stop it.
#[derive(Clone)]
pub struct Executor {
    threads: Threads,
    control: Arc<Control>,
    /// Whether [`record`](Self::record) writes the progress (off for work nested in another's).
    records: bool,
}

impl Default for Executor {
    fn default() -> Self {
        Self {
            threads: Threads::Global,
            control: Arc::default(),
            records: true,
        }
    }
}

impl std::fmt::Debug for Executor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Executor")
            .field("threads", &self.threads())
            .field("inline", &matches!(self.threads, Threads::Inline))
            .field("stopped", &self.stopped())
            .finish()
    }
}

/// Pools by thread count, the most recently used first.
type Pools = Vec<(usize, Arc<rayon::ThreadPool>)>;

fn pools() -> &'static Mutex<Pools> {
    static POOLS: OnceLock<Mutex<Pools>> = OnceLock::new();
    POOLS.get_or_init(|| Mutex::new(Vec::new()))
}

/// A pool of `n` threads: a cached one, or a new one that replaces the least recently used.
fn pool(n: usize) -> Result<Arc<rayon::ThreadPool>, Error> {
    let mut cache = pools().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = cache.iter().position(|(k, _)| *k == n) {
        let hit = cache.remove(i);
        let pool = hit.1.clone();
        cache.insert(0, hit);
        return Ok(pool);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("slipfast-{i}"))
        .build()
        .map_err(|_| Error::ThreadPool(n))?;
    let pool = Arc::new(pool);
    cache.insert(0, (n, pool.clone()));
    let mut kept = 0;
    cache.retain(|(k, _)| {
        kept += k;
        kept <= CACHED_THREADS
    });
    Ok(pool)
}

impl Executor {
    /// `None`: rayon's global pool; `Some(n)`: a pool of `n` threads, 1 ≤ n ≤ [`MAX_THREADS`]
    /// (the last few sizes asked for are kept for reuse).
    pub fn new(threads: Option<usize>) -> Result<Self, Error> {
        let Some(n) = threads else {
            return Ok(Self::default());
        };
        if !(1..=MAX_THREADS).contains(&n) {
            return Err(Error::InvalidParameter {
                name: "n_threads",
                value: n as f64,
                range: "an integer in [1, 1024] or None",
            });
        }
        Ok(Self {
            threads: Threads::Pool(pool(n)?),
            ..Self::default()
        })
    }

    /// Everything on the calling thread, in order.
    pub fn inline() -> Self {
        Self {
            threads: Threads::Inline,
            ..Self::default()
        }
    }

    /// The same threads and stop, without progress records: for work nested inside a larger
    /// computation that records its own.
    pub fn quiet(&self) -> Self {
        Self {
            records: false,
            ..self.clone()
        }
    }

    /// The same stop on the calling thread alone, without progress records: for the inside of
    /// one item of a parallel loop.
    pub fn serial(&self) -> Self {
        Self {
            threads: Threads::Inline,
            control: self.control.clone(),
            records: false,
        }
    }

    /// Records `done` units of work as complete (unless [`quiet`](Self::quiet)).
    pub fn record(&self, done: usize) {
        if self.records {
            self.control.set_done(done);
        }
    }

    /// This executor, stopped and counted by `control`.
    pub fn with_control(mut self, control: Arc<Control>) -> Self {
        self.control = control;
        self
    }

    /// The control that stops this executor's work and records its progress.
    pub fn control(&self) -> &Control {
        &self.control
    }

    /// `Err(Error::Interrupted)` once a stop was asked for.
    #[inline]
    pub fn check(&self) -> Result<(), Error> {
        self.control.check()
    }

    /// Whether a stop was asked for.
    #[inline]
    pub fn stopped(&self) -> bool {
        self.control.stopped()
    }

    /// The number of threads work runs on.
    pub fn threads(&self) -> usize {
        match &self.threads {
            Threads::Pool(p) => p.current_num_threads(),
            Threads::Global => rayon::current_num_threads(),
            Threads::Inline => 1,
        }
    }

    /// Runs `f` in this executor's pool, so that rayon's parallel iterators inside it use the
    /// pool's threads. Analyses use [`map`](Self::map), [`for_each_mut`](Self::for_each_mut)
    /// and [`fill`](Self::fill) instead, which keep an inline executor's work on the calling
    /// thread and stop when asked.
    fn install<R: Send, F: FnOnce() -> R + Send>(&self, f: F) -> R {
        match &self.threads {
            Threads::Pool(p) => p.install(f),
            Threads::Global | Threads::Inline => f(),
        }
    }

    /// Runs `job` on a thread of this executor's pool (rayon's global pool for an inline one)
    /// while `watch` runs on the calling thread, and returns the job's result once both are
    /// done: `watch` should wait for the job (polling whatever the caller must, and asking the
    /// control to stop), then return. The job's thread is one the pool keeps, so this costs a
    /// hand-over, not a thread's creation. The job is given back (`Err`) when the calling thread
    /// is itself one of rayon's workers: waiting there could hold up the pool the job needs (a
    /// pool of one thread would never start it), so the caller must run it some other way.
    pub fn beside<R: Send, J: FnOnce() -> R + Send>(
        &self,
        job: J,
        watch: impl FnOnce(),
    ) -> Result<R, J> {
        if rayon::current_thread_index().is_some() {
            return Err(job);
        }
        let mut out = None;
        let slot = &mut out;
        match &self.threads {
            Threads::Pool(p) => p.in_place_scope(|s| {
                s.spawn(move |_| *slot = Some(job()));
                watch();
            }),
            Threads::Global | Threads::Inline => rayon::in_place_scope(|s| {
                s.spawn(move |_| *slot = Some(job()));
                watch();
            }),
        }
        // The scope ends only once the job has run.
        Ok(out.expect("the scope waits for its job"))
    }

    /// `f` of every item, in parallel, in order; `Err(Error::Interrupted)` (with the remaining
    /// items skipped) once a stop is asked for.
    pub fn map<T: Sync, R: Send, F: Fn(&T) -> R + Sync>(
        &self,
        items: &[T],
        f: &F,
    ) -> Result<Vec<R>, Error> {
        let one = |x: &T| (!self.stopped()).then(|| f(x));
        let out: Option<Vec<R>> = if items.len() < 2 || self.threads() == 1 {
            items.iter().map(one).collect()
        } else {
            self.install(|| items.par_iter().map(one).collect())
        };
        self.check()?;
        out.ok_or(Error::Interrupted)
    }

    /// `f(i, &mut items[i])` for every i, in parallel; `Err(Error::Interrupted)` (with the
    /// remaining items untouched) once a stop is asked for.
    pub fn for_each_mut<T: Send, F: Fn(usize, &mut T) + Sync>(
        &self,
        items: &mut [T],
        f: &F,
    ) -> Result<(), Error> {
        let one = |i: usize, x: &mut T| {
            if !self.stopped() {
                f(i, x);
            }
        };
        if items.len() < 2 || self.threads() == 1 {
            for (i, x) in items.iter_mut().enumerate() {
                one(i, x);
            }
        } else {
            self.install(|| {
                items
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(i, x)| one(i, x))
            });
        }
        self.check()
    }

    /// `out[i] = f(offset + i)` for every i, in parallel; once a stop is asked for, the
    /// remaining outputs are left as they were.
    pub fn fill<R: Send, F: Fn(usize) -> R + Sync>(&self, out: &mut [R], offset: usize, f: &F) {
        let one = |i: usize, o: &mut R| {
            if !self.stopped() {
                *o = f(offset + i);
            }
        };
        // Small inputs are not worth a trip through the pool, nor is a pool of one thread.
        if out.len() < SMALL || self.threads() == 1 {
            for (i, o) in out.iter_mut().enumerate() {
                one(i, o);
            }
            return;
        }
        // Pieces of at most 512 points, but at least four per thread: a chunk of expensive
        // points (the exact maps take 512 per chunk) is still shared by the pool.
        let min_len = (out.len() / (4 * self.threads())).clamp(16, 512);
        self.install(|| {
            out.par_iter_mut()
                .with_min_len(min_len)
                .enumerate()
                .for_each(|(i, o)| one(i, o));
        });
    }

    /// `out[i] = f(offset + i)` for every i, each point a task of its own on the pool, however
    /// few: for dear points (a whole orbit each), where [`Executor::fill`] would keep a small
    /// input on one thread.
    fn fill_spread<R: Send, F: Fn(usize) -> R + Sync>(&self, out: &mut [R], offset: usize, f: &F) {
        let one = |i: usize, o: &mut R| {
            if !self.stopped() {
                *o = f(offset + i);
            }
        };
        if out.len() < 2 || self.threads() == 1 {
            for (i, o) in out.iter_mut().enumerate() {
                one(i, o);
            }
            return;
        }
        self.install(|| {
            out.par_iter_mut()
                .with_max_len(1)
                .enumerate()
                .for_each(|(i, o)| one(i, o));
        });
    }

    /// Evaluates `f` at 0..n in chunks of `chunk` points. Each chunk is computed in parallel into a
    /// reusable buffer and handed to `write(start, values)` (in order, on the calling thread), so
    /// memory beyond the caller's outputs stays bounded. After each chunk the points done are
    /// recorded in the control; a stop ends the work with `Err(Error::Interrupted)`.
    pub fn map_chunked<R, F, W>(
        &self,
        n: usize,
        chunk: usize,
        f: &F,
        mut write: W,
    ) -> Result<(), Error>
    where
        R: Send + Copy + Default,
        F: Fn(usize) -> R + Sync,
        W: FnMut(usize, &[R]),
    {
        // A chunk below `fill`'s threshold is the caller's sign of dear points (orbits of
        // thousands of strides, 1 to 64 between progress records): it is widened to four
        // points per thread and spread over the pool, which `fill` would not do for so few.
        let dear = chunk < SMALL;
        let chunk = if dear {
            chunk.max(4 * self.threads()).max(1)
        } else {
            chunk
        };
        let mut buf = crate::base::memory::filled(chunk.min(n), R::default())?;
        let mut start = 0;
        while start < n {
            self.check()?;
            let len = chunk.min(n - start);
            let part = &mut buf[..len];
            if dear {
                self.fill_spread(part, start, f);
            } else {
                self.fill(part, start, f);
            }
            self.check()?;
            write(start, part);
            start += len;
            self.record(start);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let f = |i: usize| ((i as f64) * 0.37).sin().powi(3);
        let mut one = vec![0.0; 10_000];
        let mut two = vec![0.0; 10_000];
        Executor::new(Some(1)).unwrap().fill(&mut one, 0, &f);
        Executor::new(Some(2)).unwrap().fill(&mut two, 0, &f);
        assert_eq!(one, two);
        let items: Vec<usize> = (0..10_000).collect();
        let g = |&i: &usize| f(i);
        let inline = Executor::inline().map(&items, &g).unwrap();
        assert_eq!(
            inline,
            Executor::new(Some(2)).unwrap().map(&items, &g).unwrap()
        );
        assert_eq!(inline, one);
    }

    #[test]
    fn chunks_cover_everything_in_order_and_stop_when_asked() {
        let exec = Executor::new(None).unwrap();
        let mut out = vec![0usize; 1000];
        let write = |out: &mut Vec<usize>, start: usize, vals: &[usize]| {
            out[start..start + vals.len()].copy_from_slice(vals)
        };
        exec.map_chunked(1000, 128, &|i| i + 1, |s, v: &[usize]| {
            write(&mut out, s, v)
        })
        .unwrap();
        assert!(out.iter().enumerate().all(|(i, &x)| i + 1 == x));
        assert_eq!(exec.control().done(), 1000);
        // A stop asked for while the third chunk runs: it is not written, nothing after it runs.
        let exec = Executor::new(Some(2)).unwrap();
        let mut out = vec![0usize; 1000];
        let f = |i: usize| {
            if i == 300 {
                exec.control().stop();
            }
            i + 1
        };
        let r = exec.map_chunked(1000, 128, &f, |s, v: &[usize]| write(&mut out, s, v));
        assert_eq!(r, Err(Error::Interrupted));
        assert_eq!((out[255], out[256], out[999]), (256, 0, 0));
        assert_eq!(exec.control().done(), 256);
    }

    /// Dear points (a chunk of one, as an orbit with gravity in stance per point) still run on
    /// every thread of the pool, in the order they are written.
    #[test]
    fn dear_points_in_small_chunks_are_spread_over_the_pool() {
        let exec = Executor::new(Some(2)).unwrap();
        let seen = Mutex::new(std::collections::HashSet::new());
        let f = |i: usize| {
            seen.lock().unwrap().insert(std::thread::current().id());
            std::thread::sleep(std::time::Duration::from_millis(5));
            i * 3
        };
        let mut out = vec![0usize; 40];
        exec.map_chunked(40, 1, &f, |s, v: &[usize]| {
            out[s..s + v.len()].copy_from_slice(v)
        })
        .unwrap();
        assert!(out.iter().enumerate().all(|(i, &x)| x == 3 * i));
        assert_eq!(seen.lock().unwrap().len(), 2);
        assert_eq!(exec.control().done(), 40);
    }

    #[test]
    fn a_stopped_map_is_interrupted() {
        let exec = Executor::new(Some(2)).unwrap();
        let items: Vec<usize> = (0..100).collect();
        exec.control().stop();
        assert_eq!(exec.map(&items, &|&i| i), Err(Error::Interrupted));
    }

    #[test]
    fn thread_counts_are_bounded_and_pools_are_reused() {
        assert!(Executor::new(Some(0)).is_err());
        assert!(Executor::new(Some(MAX_THREADS + 1)).is_err());
        assert!(Executor::new(Some(usize::MAX)).is_err());
        for n in (1..=64).chain([MAX_THREADS]) {
            assert_eq!(Executor::new(Some(n)).unwrap().threads(), n);
        }
        let kept: usize = pools().lock().unwrap().iter().map(|(k, _)| k).sum();
        assert!(kept <= CACHED_THREADS, "{kept} threads kept");
        assert_eq!(Executor::inline().threads(), 1);
    }
}

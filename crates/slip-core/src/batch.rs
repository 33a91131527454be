//! Evaluating a function of one point over many points, in parallel, in chunks.
//!
//! Each output depends only on its own index, so results do not depend on the thread count.
//! Work is done in chunks so that a caller can check for interruption (Ctrl-C) and report
//! progress between them.

use crate::error::Error;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Where parallel work runs: rayon's global pool, or a pool with a given number of threads.
#[derive(Clone, Default)]
pub struct Executor {
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl std::fmt::Debug for Executor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Executor")
            .field("threads", &self.threads())
            .finish()
    }
}

fn pools() -> &'static Mutex<HashMap<usize, Arc<rayon::ThreadPool>>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    POOLS.get_or_init(|| Mutex::new(HashMap::new()))
}

impl Executor {
    /// `None`: rayon's global pool; `Some(n)`: a pool of `n` ≥ 1 threads (built once, reused).
    pub fn new(threads: Option<usize>) -> Result<Self, Error> {
        let Some(n) = threads else {
            return Ok(Self { pool: None });
        };
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "n_threads",
                value: 0.0,
                range: "a positive integer or None",
            });
        }
        let mut map = pools().lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = map.get(&n) {
            return Ok(Self {
                pool: Some(p.clone()),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .thread_name(|i| format!("slipfast-{i}"))
            .build()
            .map_err(|_| Error::ThreadPool(n))?;
        let pool = Arc::new(pool);
        map.insert(n, pool.clone());
        Ok(Self { pool: Some(pool) })
    }

    /// The number of threads work runs on.
    pub fn threads(&self) -> usize {
        match &self.pool {
            Some(p) => p.current_num_threads(),
            None => rayon::current_num_threads(),
        }
    }

    /// Runs `f` in this executor's pool, so that rayon's parallel iterators inside it use the
    /// pool's threads.
    pub fn install<R: Send, F: FnOnce() -> R + Send>(&self, f: F) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }

    /// `out[i] = f(offset + i)` for every i, in parallel.
    pub fn fill<R: Send, F: Fn(usize) -> R + Sync>(&self, out: &mut [R], offset: usize, f: &F) {
        // Small inputs are not worth a trip through the pool, nor is a pool of one thread.
        if out.len() < 256 || self.threads() == 1 {
            for (i, o) in out.iter_mut().enumerate() {
                *o = f(offset + i);
            }
            return;
        }
        // Pieces of at most 512 points, but at least four per thread: a chunk of expensive
        // points (the exact maps take 512 per chunk) is still shared by the pool.
        let min_len = (out.len() / (4 * self.threads())).clamp(16, 512);
        let mut run = || {
            out.par_iter_mut()
                .with_min_len(min_len)
                .enumerate()
                .for_each(|(i, o)| *o = f(offset + i));
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    /// Evaluates `f` at 0..n in chunks of `chunk` points. Each chunk is computed in parallel into a
    /// reusable buffer and handed to `write(start, values)` (in order, on the calling thread), so
    /// memory beyond the caller's outputs stays bounded. For each chunk, `between(work, done)` is
    /// called with the chunk's work and the number of points done once it has run; `between`
    /// must run `work`, and an error from it (an interrupt) stops the work and is returned.
    pub fn map_chunked<R, F, W, B>(
        &self,
        n: usize,
        chunk: usize,
        f: &F,
        mut write: W,
        mut between: B,
    ) -> Result<(), Error>
    where
        R: Send + Copy + Default,
        F: Fn(usize) -> R + Sync,
        W: FnMut(usize, &[R]) + Send,
        B: FnMut(&mut (dyn FnMut() + Send), usize) -> Result<(), Error>,
    {
        let chunk = chunk.max(1);
        let mut buf = vec![R::default(); chunk.min(n)];
        let mut start = 0;
        while start < n {
            let len = chunk.min(n - start);
            let part = &mut buf[..len];
            let write = &mut write;
            let mut work = || {
                self.fill(part, start, f);
                write(start, part);
            };
            between(&mut work, start + len)?;
            start += len;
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
    }

    #[test]
    fn chunks_cover_everything_in_order_and_stop_on_error() {
        let exec = Executor::new(None).unwrap();
        let mut out = vec![0usize; 1000];
        let run = |out: &mut Vec<usize>, stop_after: usize| {
            exec.map_chunked(
                1000,
                128,
                &|i| i + 1,
                |start, vals: &[usize]| out[start..start + vals.len()].copy_from_slice(vals),
                |work, done| {
                    if done > stop_after {
                        return Err(Error::Interrupted);
                    }
                    work();
                    Ok(())
                },
            )
        };
        run(&mut out, usize::MAX).unwrap();
        assert!(out.iter().enumerate().all(|(i, &x)| i + 1 == x));
        let mut out = vec![0usize; 1000];
        assert_eq!(run(&mut out, 256), Err(Error::Interrupted));
        assert_eq!(out[255], 256);
        assert_eq!(out[256], 0);
    }

    #[test]
    fn zero_threads_is_an_error() {
        assert!(Executor::new(Some(0)).is_err());
    }
}

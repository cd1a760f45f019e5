//! The CPU time of the calling thread, the time axis of benchmarks whose
//! work runs on one thread each (a replicate of `bench accuracy`).
//!
//! Wall time counts whatever else the machine runs: a replicate preempted by
//! another job looks slower although it did the same work. The thread's own
//! CPU clock (`CLOCK_THREAD_CPUTIME_ID`) counts only the time the kernel ran
//! this thread, so a busy machine moves it far less (it still pays for the
//! caches and memory bandwidth the other jobs take).

use std::time::Instant;

/// A stopwatch on the calling thread's CPU clock; read it on the thread
/// that started it.
pub(crate) struct ThreadClock {
    start: Option<f64>,
    wall: Instant,
}

/// The calling thread's CPU time (s), or `None` where the platform has no
/// per-thread CPU clock.
fn thread_cpu_seconds() -> Option<f64> {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec for the whole call.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

impl ThreadClock {
    /// Start the stopwatch.
    pub(crate) fn start() -> Self {
        ThreadClock {
            start: thread_cpu_seconds(),
            wall: Instant::now(),
        }
    }

    /// Seconds of this thread's CPU time since [`ThreadClock::start`]
    /// (wall time where the platform has no thread clock).
    pub(crate) fn seconds(&self) -> f64 {
        match (self.start, thread_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => self.wall.elapsed().as_secs_f64(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ThreadClock;
    use std::time::{Duration, Instant};

    #[test]
    fn a_sleeping_thread_spends_no_cpu_and_a_busy_one_does() {
        // Sleeping 200 ms costs microseconds of CPU; 1 ms is a margin of
        // three orders of magnitude above that, and 50× below the sleep,
        // so a wall clock in disguise fails.
        let c = ThreadClock::start();
        std::thread::sleep(Duration::from_millis(200));
        assert!(c.seconds() < 0.001, "sleep counted {} s of CPU", c.seconds());
        // Spinning: the clock moves, and never faster than the wall clock
        // (one thread cannot run more than all the time). Spin until it
        // counts 20 ms; on a loaded machine that may take many times as much
        // wall time, so only a clock that never moves hits the 60 s limit.
        let c = ThreadClock::start();
        let t = Instant::now();
        let mut x = 0u64;
        while c.seconds() < 0.020 && t.elapsed() < Duration::from_secs(60) {
            for _ in 0..10_000 {
                x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
            }
        }
        let (cpu, wall) = (c.seconds(), t.elapsed().as_secs_f64());
        assert!(cpu >= 0.020, "60 s of spinning counted {cpu} s");
        // 1 ms: the two clocks are read one after the other, not at once.
        assert!(cpu <= wall + 0.001, "{cpu} s of CPU in {wall} s of wall time");
    }
}

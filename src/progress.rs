//! Progress on stderr: indicatif bars on a terminal; without one (a batch
//! job's log, a pipe), a plain line about every 30 s ([`LineClock`]) —
//! acceptances, hours, energy, rate and ETA for one run ([`RunProgress`]),
//! runs and acceptances for a campaign.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tessera_core::run::Sample;

/// The template of a bar counting runs.
pub const RUNS: &str = "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta}) {msg}";

/// Whether stderr is a terminal (bars) or not (plain lines).
pub fn on_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// A progress bar of `len` steps on stderr (hidden when stderr is not a
/// terminal), drawn with the indicatif `template`.
pub fn progress_bar(len: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if on_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// When the next plain progress line is due: every 30 s (the environment
/// variable `TESSERA_PROGRESS_SECONDS` changes the interval), and never on a
/// terminal, where the bar shows it.
pub struct LineClock {
    started: Instant,
    interval: Option<Duration>,
    next: Mutex<Duration>,
}

impl LineClock {
    /// A clock started now.
    pub fn new() -> LineClock {
        let seconds = std::env::var("TESSERA_PROGRESS_SECONDS")
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|s| *s > 0.0 && s.is_finite())
            .unwrap_or(30.0);
        let interval = (!on_terminal()).then(|| Duration::from_secs_f64(seconds));
        LineClock {
            started: Instant::now(),
            interval,
            next: Mutex::new(interval.unwrap_or_default()),
        }
    }
    /// Time since the start.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
    /// Whether a line is due now (then the next one is an interval later).
    pub fn due(&self) -> bool {
        let Some(interval) = self.interval else {
            return false;
        };
        let now = self.started.elapsed();
        let Ok(mut next) = self.next.lock() else {
            return false;
        };
        if now < *next {
            return false;
        }
        while *next <= now {
            *next += interval;
        }
        true
    }
    /// `[   30 s] ` with the time since the start.
    pub fn stamp(&self) -> String {
        format!("[{:>7.0} s]", self.elapsed().as_secs_f64())
    }
}

/// "1 h 02 min", "3 min 05 s", "12 s".
pub fn duration(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

/// The progress of one run: a bar on a terminal, a plain line about every
/// 30 s otherwise.
pub struct RunProgress {
    bar: ProgressBar,
    clock: LineClock,
    max_iterations: u64,
    max_acceptances: Option<u64>,
    first: Option<(Duration, u64, u64)>,
}

impl RunProgress {
    /// For a run of at most `max_iterations` iterations and, if given,
    /// `max_acceptances` acceptances.
    pub fn new(max_iterations: u64, max_acceptances: Option<u64>) -> RunProgress {
        RunProgress {
            bar: progress_bar(
                max_iterations,
                "{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} it (eta {eta}) {msg}",
            ),
            clock: LineClock::new(),
            max_iterations,
            max_acceptances,
            first: None,
        }
    }

    /// Show one sample.
    pub fn sample(&mut self, s: &Sample) {
        self.bar.set_position(s.iteration);
        self.bar
            .set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        let now = self.clock.elapsed();
        // Rates count from the first sample this process saw (a resumed run
        // starts from its checkpoint's counters).
        let (t0, it0, acc0) = *self.first.get_or_insert((now, s.iteration, s.acceptances));
        if !self.clock.due() {
            return;
        }
        let dt = (now - t0).as_secs_f64().max(1e-9);
        let acc_rate = (s.acceptances - acc0) as f64 / dt;
        let it_rate = (s.iteration - it0) as f64 / dt;
        // The fraction done of whichever cap binds first (the run stops at
        // the first it reaches; a convergence test may stop it earlier).
        let by_iterations = (s.iteration, self.max_iterations, "iterations", it_rate);
        let (done, of, what, rate) = match self.max_acceptances {
            Some(m)
                if (s.acceptances as f64 / m.max(1) as f64)
                    > (s.iteration as f64 / self.max_iterations.max(1) as f64) =>
            {
                (s.acceptances, m, "acceptances", acc_rate)
            }
            _ => by_iterations,
        };
        let eta = if rate > 0.0 && of > done {
            format!(
                "ETA {}",
                duration(Duration::from_secs_f64((of - done) as f64 / rate))
            )
        } else {
            "ETA unknown".to_string()
        };
        eprintln!(
            "{} {} acceptances, {} iterations ({:.1} % of {of} {what}), {:.1} h, E {:.6e} ε, {:.0} acceptances/s, {eta}",
            self.clock.stamp(),
            s.acceptances,
            s.iteration,
            100.0 * done as f64 / of.max(1) as f64,
            s.hours,
            s.energy,
            acc_rate,
        );
    }

    /// Remove the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// The progress of a campaign's runs: a bar on a terminal; otherwise a
/// plain line per finished run (`[   42 s] 3/10 runs done`) and, while runs
/// go on, one about every 30 s ([`RunsProgress::around`]), so that a long
/// campaign in a batch log is never silent.
pub struct RunsProgress {
    /// The bar (hidden without a terminal).
    pub bar: ProgressBar,
    clock: LineClock,
    logged: AtomicUsize,
    done: AtomicUsize,
    total: AtomicUsize,
    message: Mutex<String>,
}

impl RunsProgress {
    /// A bar of runs drawn with the indicatif `template`.
    pub fn new(template: &str) -> RunsProgress {
        RunsProgress {
            bar: progress_bar(0, template),
            clock: LineClock::new(),
            logged: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            total: AtomicUsize::new(0),
            message: Mutex::new(String::new()),
        }
    }
    /// `done` of `total` runs have finished (callable from any thread); a
    /// line when that is news and stderr is not a terminal.
    pub fn set(&self, done: usize, total: usize) {
        self.update(done, total);
        if !on_terminal() && self.logged.fetch_max(done, Ordering::Relaxed) < done {
            eprintln!("{}", self.line());
        }
    }
    /// [`RunsProgress::set`] without its line (the caller prints its own).
    pub fn update(&self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
        self.done.store(done, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }
    /// What is running, shown after the counts (`running: homeostasis 2/5`).
    pub fn set_message(&self, message: String) {
        self.bar.set_message(message.clone());
        if let Ok(mut m) = self.message.lock() {
            *m = message;
        }
    }
    /// `[   42 s] 3/10 runs done; running: …`.
    fn line(&self) -> String {
        let message = self.message.lock().map(|m| m.clone()).unwrap_or_default();
        format!(
            "{} {}/{} runs done{}",
            self.clock.stamp(),
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
            if message.is_empty() {
                String::new()
            } else {
                format!("; running: {message}")
            }
        )
    }
    /// Run `f` (the campaign), with a line about every 30 s from a second
    /// thread when stderr is not a terminal; then remove the bar.
    pub fn around<T>(&self, f: impl FnOnce() -> T) -> T {
        let stop = std::sync::atomic::AtomicBool::new(false);
        let result = std::thread::scope(|s| {
            s.spawn(|| {
                while !stop.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(200));
                    if self.clock.due() {
                        eprintln!("{}", self.line());
                    }
                }
            });
            let result = f();
            stop.store(true, Ordering::Relaxed);
            result
        });
        self.bar.finish_and_clear();
        result
    }
}

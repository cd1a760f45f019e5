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

/// What a run's relaxation stage counts (the scenario's `relaxation`), when
/// the run relaxes before its protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relaxing {
    /// `Acceptances(n)`.
    Acceptances(u64),
    /// `Proposals(n)`.
    Proposals(u64),
}

impl Relaxing {
    /// The stage of `relaxation`, if it has one.
    pub fn of(relaxation: &tessera_scenario::Relaxation) -> Option<Relaxing> {
        match *relaxation {
            tessera_scenario::Relaxation::None => None,
            tessera_scenario::Relaxation::Acceptances(n) => Some(Relaxing::Acceptances(n)),
            tessera_scenario::Relaxation::Proposals(n) => Some(Relaxing::Proposals(n)),
        }
    }
}

/// The bar of a run's protocol; `label` names the phase when there are two.
fn run_template(label: &str) -> String {
    format!("{{spinner}} [{{elapsed_precise}}] {label}{{wide_bar}} {{human_pos}}/{{human_len}} it (eta {{eta}}) {{msg}}")
}

/// The progress of one run: a bar on a terminal, a plain line about every
/// 30 s otherwise. A run with a relaxation stage shows two phases, each
/// labelled: "relaxing" (the stage's acceptances or proposals, of its
/// count), then "running" (the protocol, from 0: its counters start there).
/// Two phases rather than one bar over both: the stage and the protocol count
/// different things at different rates, so one bar would mix units and give
/// a wrong ETA. Without a terminal, the start of each phase is a line too.
pub struct RunProgress {
    bar: ProgressBar,
    clock: LineClock,
    max_iterations: u64,
    max_acceptances: Option<u64>,
    first: Option<(Duration, u64, u64)>,
    /// The run has a relaxation stage (the phases are labelled).
    phases: bool,
    /// `Some` while the relaxation stage runs.
    relaxing: Option<Relaxing>,
    /// The last sample's iteration and acceptances: the protocol's first
    /// sample counts from 0 again, which is how its start is seen.
    last: Option<(u64, u64)>,
}

impl RunProgress {
    /// For a run of at most `max_iterations` iterations and, if given,
    /// `max_acceptances` acceptances, after the relaxation stage `relaxing`
    /// if it still has one to run.
    pub fn new(max_iterations: u64, max_acceptances: Option<u64>, relaxing: Option<Relaxing>) -> RunProgress {
        let (len, template) = match relaxing {
            Some(Relaxing::Acceptances(n)) => (
                n,
                "{spinner} [{elapsed_precise}] relaxing {wide_bar} {human_pos}/{human_len} acc (eta {eta}) {msg}"
                    .to_string(),
            ),
            Some(Relaxing::Proposals(n)) => (
                n,
                "{spinner} [{elapsed_precise}] relaxing {wide_bar} {human_pos}/{human_len} proposals (eta {eta}) {msg}"
                    .to_string(),
            ),
            None => (max_iterations, run_template("")),
        };
        RunProgress {
            bar: progress_bar(len, &template),
            clock: LineClock::new(),
            max_iterations,
            max_acceptances,
            first: None,
            phases: relaxing.is_some(),
            relaxing,
            last: None,
        }
    }

    /// A line of its own when stderr is not a terminal (the bar's label says it otherwise).
    fn announce(&self, what: &str) {
        if !on_terminal() {
            eprintln!("{} {what}", self.clock.stamp());
        }
    }

    /// The protocol starts: the bar counts its iterations from 0, its rates
    /// from now.
    fn start_protocol(&mut self) {
        self.relaxing = None;
        self.first = None;
        // A new bar rather than the old one restyled: no frame mixes the two.
        self.bar.finish_and_clear();
        self.bar = progress_bar(self.max_iterations, &run_template("running "));
        self.announce(&format!(
            "relaxed; running the protocol (at most {} iterations)",
            self.max_iterations
        ));
    }

    /// Show one sample.
    pub fn sample(&mut self, s: &Sample) {
        match (self.relaxing, self.last) {
            (Some(r), None) => self.announce(&match r {
                Relaxing::Acceptances(n) => format!("relaxing: {n} acceptances before the protocol"),
                Relaxing::Proposals(n) => format!("relaxing: {n} proposals before the protocol"),
            }),
            (Some(_), Some((it, acc))) if s.iteration < it || s.acceptances < acc => self.start_protocol(),
            _ => {}
        }
        self.last = Some((s.iteration, s.acceptances));
        self.bar.set_position(match self.relaxing {
            Some(Relaxing::Acceptances(_)) => s.acceptances,
            _ => s.iteration,
        });
        self.bar
            .set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        let now = self.clock.elapsed();
        // Rates count from the first sample of the phase this process saw (a
        // resumed run starts from its checkpoint's counters).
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
        let (done, of, what, rate) = match (self.relaxing, self.max_acceptances) {
            (Some(Relaxing::Acceptances(n)), _) => (s.acceptances, n, "acceptances", acc_rate),
            (Some(Relaxing::Proposals(n)), _) => (s.iteration, n, "proposals", it_rate),
            (None, Some(m))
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
        let phase = match (self.phases, self.relaxing) {
            (false, _) => "",
            (true, Some(_)) => "relaxing: ",
            (true, None) => "running: ",
        };
        eprintln!(
            "{} {phase}{} acceptances, {} iterations ({:.1} % of {of} {what}), {:.1} h, E {:.6e} ε, {:.0} acceptances/s, {eta}",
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

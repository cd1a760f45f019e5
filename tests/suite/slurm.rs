//! The Slurm executor (`tessera_campaign::slurm`) against a real one-node
//! Slurm cluster that the test starts itself with `scripts/slurm-local.sh up`
//! (which installs Slurm and munge with apt-get when they are missing). A
//! machine where that cannot be done FAILS this test with the script's
//! reason; it never skips.
//!
//! One test, in order (the cluster is one shared thing):
//! 1. five runs as a job array, two at a time (two CPUs): a running task is
//!    cancelled (SIGTERM: it checkpoints, marker `interrupted`), a running
//!    task is killed (SIGKILL: no marker), a pending task is cancelled (it
//!    vanishes: no marker), two finish;
//! 2. the unfinished tasks — exactly those three — are resubmitted and finish;
//!    the two finished ones do not run again;
//! 3. every run directory is byte-identical to the same command run locally;
//! 4. a task killed by its time limit (a job of its own with a one-minute
//!    limit, Slurm's smallest: SIGTERM, then SIGKILL after `KillWait`)
//!    checkpoints (state `TIMEOUT`, marker `interrupted`); resubmitted, it
//!    finishes byte-identical to the same run made here uninterrupted;
//! 5. `tessera sweep --executor slurm` (six points) equals the local executor;
//! 6. `tessera rheology sweep` and `tessera reproduce` through Slurm give the
//!    local executor's `sweep.csv`, `report.json` and run directories (5 and
//!    6 run while the timed task of 4 waits for its limit);
//! 7. with `slurmctld` stopped while `tessera sweep --executor slurm` follows
//!    its array, the sweep exits 1 with a clear error; with the controller
//!    back, `--resume` finishes it with the local `results.csv`;
//! 8. with `slurmctld` stopped, asking `squeue` is an error, not "done".

use crate::run_dirs;
use run_dirs::files_of;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use tessera_campaign::slurm::{self, SlurmOptions, Task, TaskState};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm-local.sh");
const TESSERA: &str = env!("CARGO_BIN_EXE_tessera");

fn cluster(command: &str) {
    let out = Command::new("bash").arg(SCRIPT).arg(command).output().unwrap();
    assert!(
        out.status.success(),
        "scripts/slurm-local.sh {command} failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A 36-cell box with fate events; `iterations` long.
fn scenario(iterations: u64) -> String {
    format!(
        r#"Scenario(
    name: "slurm_box", seed: 3,
    boundary: (name: "box_walls", params: (width: 60.0, height: 60.0)),
    cell_types: {{ "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) }},
    initial: Random(count: 36, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: (name: "area", params: (p: 0.3)),
    fate_cycle: (cycle: 150, transition: 15),
    observers: [(name: "population"), (name: "msd")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: {iterations}),
    output: (sample_every: 100),
)"#
    )
}

fn wait_until(what: &str, limit: Duration, mut ok: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !ok() {
        assert!(t0.elapsed() < limit, "{what}: not after {limit:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn scancel(args: &[&str]) {
    let st = Command::new("scancel").args(args).status().unwrap();
    assert!(st.success(), "scancel {args:?}");
}

/// The state squeue gives a task (`R`, `PD`, …), or "" when it lists none.
fn task_state(job: &str, index: u32) -> String {
    let out = Command::new("squeue")
        .args([
            "--noheader",
            "--array",
            "--format=%t",
            &format!("--jobs={job}_{index}"),
        ])
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

/// The pid of the `tessera run … --out DIR` process (started by Slurm for this test).
fn pid_of(dir: &Path) -> u32 {
    let want = format!("--out\0{}\0", dir.display());
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd);
        if cmd.starts_with(TESSERA) && cmd.contains(&want) {
            return pid;
        }
    }
    panic!("no tessera process writes {}", dir.display());
}

#[test]
fn a_job_array_survives_cancellation_and_kills_and_resubmission_finishes_it_identically() {
    cluster("up");
    // Slurm's commands (ours and the library's) find the cluster through SLURM_CONF.
    let conf = std::env::var("TESSERA_SLURM_DIR").unwrap_or_else(|_| "/tmp/tessera-slurm".into());
    std::env::set_var("SLURM_CONF", Path::new(&conf).join("slurm.conf"));

    let root = std::env::temp_dir().join(format!("tessera-slurm-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    // Long runs are there to be cancelled and killed while running; short
    // ones finish at once.
    std::fs::write(root.join("long.ron"), scenario(250_000)).unwrap();
    std::fs::write(root.join("short.ron"), scenario(3_000)).unwrap();
    // Measured before anything runs on the cluster.
    let speed = pilot_speed(&root);
    let campaign = root.join("sweep");
    let kinds = ["long", "long", "short", "short", "short"];
    let task = |index: u32, base: &Path| Task {
        index,
        dir: base.join(format!("run{index}")),
        command: vec![
            TESSERA.to_string(),
            "run".to_string(),
            root.join(format!("{}.ron", kinds[index as usize]))
                .display()
                .to_string(),
            "--seed".to_string(),
            (index + 1).to_string(),
            "--out".to_string(),
            base.join(format!("run{index}")).display().to_string(),
        ],
    };
    let tasks: Vec<Task> = (0..5).map(|i| task(i, &campaign.join("runs"))).collect();
    let mut options = SlurmOptions::new("tessera-test", PathBuf::from(TESSERA));
    options.cpus_per_task = 1;
    options.throttle = Some(2);
    options.time = Some(Duration::from_secs(600));
    options.poll = Duration::from_millis(500);

    slurm::write(&campaign, &tasks, &options).unwrap();
    // The book shows this script (book/src/slurm.md), with readable paths.
    let script = std::fs::read_to_string(campaign.join("sweep.sbatch"))
        .unwrap()
        .replace(&root.display().to_string(), "/home/me/project")
        .replace(TESSERA, "/home/me/.cargo/bin/tessera");
    let book = Path::new(env!("CARGO_MANIFEST_DIR")).join("book/src/slurm.sbatch");
    if std::env::var_os("TESSERA_WRITE_BOOK").is_some() {
        std::fs::write(&book, &script).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(&book).unwrap_or_default(),
        script,
        "book/src/slurm.sbatch is not the script the executor writes (TESSERA_WRITE_BOOK=1 rewrites it)"
    );
    assert!(campaign.join("tasks.tsv").is_file());
    let job = slurm::submit(&campaign, &tasks, &options, None).unwrap();
    assert_eq!(job.indices, vec![0, 1, 2, 3, 4]);
    let id = job.job_id.clone();
    // Task 4 is cancelled while it waits (the throttle holds it back).
    scancel(&[&format!("{id}_4")]);
    // Tasks 0 and 1 run first; once both have started their runs, 0 is
    // cancelled (SIGTERM, then SIGKILL after KillWait) and 1 killed.
    let started = |i: u32| campaign.join(format!("runs/run{i}/resume.json")).is_file();
    wait_until("tasks 0 and 1 start their runs", Duration::from_secs(120), || {
        started(0) && started(1)
    });
    assert_eq!(task_state(&id, 0), "R");
    scancel(&[&format!("{id}_0")]);
    // `scancel --signal=KILL` cancels (SIGTERM first); a kill outright is
    // SIGKILL to the task's process (the shell exec'd tessera).
    let pid = pid_of(&tasks[1].dir);
    let st = Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .status()
        .unwrap();
    assert!(st.success(), "kill -KILL {pid}");
    let timed = TimedTask::submit(&root, speed);
    slurm::follow(&job, &campaign, &options, |_| true).unwrap();
    let states = slurm::collect(&campaign, &tasks).unwrap();
    assert_eq!(
        states,
        vec![
            (0, TaskState::Interrupted),
            (1, TaskState::Missing),
            (2, TaskState::Finished),
            (3, TaskState::Finished),
            (4, TaskState::Missing),
        ],
        "see {}/slurm/",
        campaign.display()
    );
    assert!(
        campaign.join("runs/run0/checkpoint.bin").is_file(),
        "SIGTERM wrote a checkpoint"
    );

    // Resubmission: only what is missing.
    let missing = slurm::unfinished(&campaign, &tasks).unwrap();
    assert_eq!(missing, vec![0, 1, 4]);
    let again = slurm::submit(&campaign, &tasks, &options, Some(&missing)).unwrap();
    slurm::follow(&again, &campaign, &options, |_| true).unwrap();
    let states = slurm::collect(&campaign, &tasks).unwrap();
    assert!(
        states.iter().all(|(_, s)| *s == TaskState::Finished),
        "{states:?}; see {}/slurm/",
        campaign.display()
    );
    for i in 0..5u32 {
        let log = campaign.join(format!("slurm/{}_{i}.out", again.job_id));
        assert_eq!(
            log.is_file(),
            missing.contains(&i),
            "task {i} ran again: {}",
            log.display()
        );
    }
    let resumed = std::fs::read_to_string(campaign.join(format!("slurm/{}_0.out", again.job_id))).unwrap();
    // Task 0 continued from its checkpoint (task 1, killed, may have one too).
    assert!(resumed.contains("resuming the unfinished run"), "{resumed}");

    // The same commands run here, uninterrupted.
    let local = root.join("local");
    for i in 0..5 {
        let t = task(i, &local);
        let st = Command::new(&t.command[0])
            .args(&t.command[1..])
            .output()
            .unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        let (a, b) = (files_of(&t.dir), files_of(&tasks[i as usize].dir));
        let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(names(&a), names(&b), "task {i}");
        for ((n, x), (_, y)) in a.iter().zip(&b) {
            assert!(x == y, "task {i}: {n} differs between the local run and Slurm");
        }
    }

    // The sweep and the campaigns run while the timed task waits for its limit.
    sweep_through_slurm_equals_local(&root);
    campaigns_through_slurm_equal_local(&root);
    timed.finish_identically(&root);
    controller_lost_during_a_sweep(&root, Path::new(&conf));

    // The controller gone: squeue fails, and that is an error, not "done".
    let pid = std::fs::read_to_string(Path::new(&conf).join("slurmctld.pid")).unwrap();
    let st = Command::new("kill").arg(pid.trim()).status().unwrap();
    assert!(st.success());
    wait_until("slurmctld stops", Duration::from_secs(30), || {
        !Command::new("kill")
            .args(["-0", pid.trim()])
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap()
            .success()
    });
    let e = slurm::queued(&again, &campaign).unwrap_err();
    assert!(matches!(e, slurm::SlurmError::Command { .. }), "{e}");
    assert!(e.to_string().contains("squeue"), "{e}");
    cluster("down");
    let _ = std::fs::remove_dir_all(&root);
}

/// Slurm's smallest time limit is a minute, and the controller looks for
/// jobs over their limit every 30 s, so SIGTERM comes 60–90 s after a task
/// starts. The timed task first sleeps [`TIMED_SLEEP`] seconds (time the
/// limit counts, at no cost), then runs [`TIMED_RUN`] seconds of CPU at the
/// speed a pilot measures here first. The pilot's speed is per second of
/// its CPU time, not of wall time: a pilot slowed by other tests would make
/// the timed run short, and then it could finish as its limit comes (seen
/// once at a load average of 8). But the CPU time per proposal varies with
/// the load too: in a fresh-clone CI run (2026-12-18) the pilot ran at
/// 81 000 proposals per CPU second among the other tests and the timed run,
/// alone by then, at 151 000 a second, so 60 pilot seconds lasted 32 s and
/// ended before the limit came. The run is sized for [`TIMED_RUN`] pilot
/// seconds, so that even at twice the pilot's speed it lasts 60 s after its
/// sleep, past the 90 s.
const TIMED_SLEEP: u64 = 50;
/// See [`TIMED_SLEEP`].
const TIMED_RUN: f64 = 120.0;

/// The timed run's scenario, `iterations` long, with few rows.
fn timed_scenario(iterations: u64) -> String {
    scenario(iterations).replace("sample_every: 100", "sample_every: 5000")
}

/// Proposals per second of CPU time of the timed scenario on this machine
/// (bash's `time` gives the run's user time).
fn pilot_speed(root: &Path) -> f64 {
    const PROPOSALS: u64 = 300_000;
    std::fs::write(root.join("pilot.ron"), timed_scenario(PROPOSALS)).unwrap();
    let o = Command::new("bash")
        .arg("-c")
        .arg(r#"TIMEFORMAT=%U; time "$0" run "$1" --out "$2" > /dev/null"#)
        .arg(TESSERA)
        .arg(root.join("pilot.ron"))
        .arg(root.join("pilot"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let summary = std::fs::read_to_string(root.join("pilot/summary.json")).unwrap();
    assert!(
        summary.contains(&format!("\"proposals\": {PROPOSALS}")),
        "the pilot stopped early:\n{summary}"
    );
    let user: f64 = err
        .lines()
        .last()
        .and_then(|l| l.trim().parse().ok())
        .unwrap_or_else(|| panic!("no user time from bash's time in\n{err}"));
    PROPOSALS as f64 / user.max(1e-3)
}

/// A run killed by its time limit, and the same run made here without one.
struct TimedTask {
    campaign: PathBuf,
    tasks: Vec<Task>,
    options: SlurmOptions,
    job: slurm::Submitted,
    local: std::process::Child,
}

impl TimedTask {
    /// Submit the run with a one-minute limit, and start the reference run here.
    fn submit(root: &Path, speed: f64) -> TimedTask {
        let iterations = (speed * TIMED_RUN) as u64;
        std::fs::write(root.join("timed.ron"), timed_scenario(iterations)).unwrap();
        let campaign = root.join("timed");
        let command = |out: &Path| {
            vec![
                TESSERA.to_string(),
                "run".to_string(),
                root.join("timed.ron").display().to_string(),
                "--out".to_string(),
                out.display().to_string(),
            ]
        };
        let dir = campaign.join("runs/run0");
        // `sleep` first, then the shell becomes tessera (SIGTERM reaches it).
        let run = command(&dir).join(" ");
        let tasks = vec![Task {
            index: 0,
            dir: dir.clone(),
            command: vec![
                "sh".to_string(),
                "-c".to_string(),
                format!("sleep {TIMED_SLEEP} && exec {run}"),
            ],
        }];
        let mut options = SlurmOptions::new("tessera-timed", PathBuf::from(TESSERA));
        options.time = Some(Duration::from_secs(60));
        options.poll = Duration::from_millis(500);
        slurm::write(&campaign, &tasks, &options).unwrap();
        let script = std::fs::read_to_string(campaign.join("sweep.sbatch")).unwrap();
        assert!(script.contains("#SBATCH --time=0-00:01:00\n"), "{script}");
        let job = slurm::submit(&campaign, &tasks, &options, None).unwrap();
        let reference = command(&root.join("timed-local"));
        let local = Command::new(&reference[0])
            .args(&reference[1..])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        TimedTask {
            campaign,
            tasks,
            options,
            job,
            local,
        }
    }

    /// Wait for the time limit to stop it, resubmit it without one, and
    /// compare it with the reference run.
    fn finish_identically(mut self, root: &Path) {
        slurm::follow(&self.job, &self.campaign, &self.options, |_| true).unwrap();
        let show = Command::new("scontrol")
            .args(["show", "job", &format!("{}_0", self.job.job_id)])
            .output()
            .unwrap();
        let show = String::from_utf8_lossy(&show.stdout).into_owned();
        let log = std::fs::read_to_string(self.campaign.join(format!("slurm/{}_0.out", self.job.job_id)))
            .unwrap_or_default();
        assert!(
            show.contains("JobState=TIMEOUT"),
            "the time limit stopped the task:\n{show}\n{log}"
        );
        assert_eq!(
            slurm::collect(&self.campaign, &self.tasks).unwrap(),
            vec![(0, TaskState::Interrupted)],
            "SIGTERM at the time limit: a checkpoint and the marker `interrupted`\n{log}"
        );
        assert!(log.contains("interrupted"), "{log}");
        let dir = &self.tasks[0].dir;
        assert!(dir.join("checkpoint.bin").is_file() && !dir.join("summary.json").exists());
        // Resubmitted with room to finish.
        self.options.time = Some(Duration::from_secs(1800));
        slurm::write(&self.campaign, &self.tasks, &self.options).unwrap();
        let again = slurm::submit(&self.campaign, &self.tasks, &self.options, None).unwrap();
        slurm::follow(&again, &self.campaign, &self.options, |_| true).unwrap();
        let log = std::fs::read_to_string(self.campaign.join(format!("slurm/{}_0.out", again.job_id)))
            .unwrap_or_default();
        assert_eq!(
            slurm::collect(&self.campaign, &self.tasks).unwrap(),
            vec![(0, TaskState::Finished)],
            "{log}"
        );
        assert!(log.contains("resuming the unfinished run"), "{log}");
        assert!(self.local.wait().unwrap().success(), "the reference run");
        let (a, b) = (files_of(&root.join("timed-local")), files_of(dir));
        let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(names(&a), names(&b));
        for ((n, x), (_, y)) in a.iter().zip(&b) {
            assert!(
                x == y,
                "{n} differs between the uninterrupted run and the one its time limit stopped"
            );
        }
    }
}

/// The six-point sweep file of [`sweep_through_slurm_equals_local`] (a 3 × 2
/// grid of short runs of `tests/data/tiny.ron`).
fn grid_file(root: &Path) -> PathBuf {
    root.join("grid.ron")
}

/// `tessera sweep ARGS`: its exit code and everything it printed.
fn tessera(args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(TESSERA).args(args).output().unwrap();
    let text = format!(
        "{:?}\n{}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.code(), text)
}

/// `tessera sweep --executor slurm` gives the local executor's results.csv
/// and run directories byte for byte, done markers included; a
/// resume of a finished sweep submits nothing; `--dry-run` writes only the
/// script and the task table; without `sbatch` on PATH nothing is created.
fn sweep_through_slurm_equals_local(root: &Path) {
    let tiny = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny.ron");
    // An unnamed struct: the sweep file's own name (`Sweep(`) is the
    // planner's business.
    let file = grid_file(root);
    std::fs::write(
        &file,
        format!(
            r#"(
    name: "grid",
    base: "{}",
    set: {{ "stop.max_iterations": 600 }},
    vary: [
        (path: "cell_types.epithelial.adhesion", values: List([10.0, 20.0, 30.0])),
        (path: "monte_carlo.temperature", values: Log(from: 0.5, to: 2.0, count: 2)),
    ],
    replicates: 1,
    collect: ["final_energy", "acceptances"],
)"#,
            tiny.display()
        ),
    )
    .unwrap();
    let sweep = |args: &[&str]| tessera(&[&["sweep"], args].concat());
    let f = file.display().to_string();
    let (local, slurm) = (root.join("grid-local"), root.join("grid-slurm"));
    let (code, text) = sweep(&[&f, "--out", &local.display().to_string(), "--jobs", "2"]);
    assert_eq!(code, Some(0), "{text}");
    let s = slurm.display().to_string();
    let (code, text) = sweep(&[
        &f,
        "--out",
        &s,
        "--executor",
        "slurm",
        "--throttle",
        "2",
        "--poll",
        "0.5",
    ]);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("submitted job"), "{text}");
    let csv = |d: &Path| std::fs::read_to_string(d.join("results.csv")).unwrap();
    assert_eq!(csv(&local), csv(&slurm), "results.csv: local and Slurm differ");
    assert_eq!(csv(&local).lines().count(), 7, "a header and six runs");
    for e in std::fs::read_dir(local.join("runs")).unwrap().flatten() {
        let other = slurm.join("runs").join(e.file_name());
        // The done marker too: the local executor writes the one `tessera
        // run` writes under Slurm.
        assert!(
            files_of(&e.path()) == files_of(&other),
            "{} differs between the executors",
            e.path().display()
        );
        assert!(e.path().join("done.json").is_file());
    }
    // Finished: a resume submits nothing and rewrites the same results.
    let (code, text) = sweep(&["--resume", &s, "--executor", "slurm", "--poll", "0.5"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(!text.contains("submitted job"), "{text}");
    assert_eq!(csv(&local), csv(&slurm));
    // A dry run writes the script and the table, and runs nothing.
    let dry = root.join("grid-dry");
    let (code, text) = sweep(&[
        &f,
        "--out",
        &dry.display().to_string(),
        "--executor",
        "slurm",
        "--dry-run",
    ]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        dry.join("sweep.sbatch").is_file() && dry.join("tasks.tsv").is_file(),
        "{text}"
    );
    assert!(
        !dry.join("results.csv").exists() && !dry.join("runs").exists(),
        "{text}"
    );
    // No sbatch on PATH: exit 2 before anything is written.
    let none = root.join("grid-nosbatch");
    let o = Command::new(TESSERA)
        .args([
            "sweep",
            &f,
            "--out",
            &none.display().to_string(),
            "--executor",
            "slurm",
        ])
        .env("PATH", root)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sbatch") && err.contains("PATH"), "{err}");
    assert!(!none.exists(), "no directory is created");
}

/// Every file under `dir` (recursively; relative name, bytes), sorted.
fn tree_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                out.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Every run directory under `runs` of the local campaign equals the Slurm
/// campaign's, file for file (done markers included).
fn same_runs(local: &Path, slurm: &Path, what: &str) {
    let (a, b) = (tree_of(local), tree_of(slurm));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&a),
        names(&b),
        "{what}: the run directories hold other files"
    );
    for ((n, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{what}: {n} differs between the local executor and Slurm");
    }
    assert!(!a.is_empty(), "{what}: no runs in {}", local.display());
}

/// `tessera rheology sweep` and `tessera reproduce` with `--executor slurm`:
/// every run a task (`tessera run` of its resolved scenario), the fits and
/// the report made here from them, with the local executor's bytes —
/// `sweep.csv`, `report.json` and every run directory. A dry run writes the
/// script, the table and the tasks' scenarios and runs nothing; a
/// `--resume` of the finished campaign submits nothing.
fn campaigns_through_slurm_equal_local(root: &Path) {
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let sc = scenarios.display().to_string();
    // The smallest rheology sweep: one rate, one replicate, the five rules
    // (5 runs of 250 acceptances).
    let rheology = |out: &Path, slurm: bool| {
        let o = out.display().to_string();
        let mut args = vec![
            "rheology",
            "sweep",
            "--quick",
            "--rates",
            "40",
            "--scenarios",
            &sc,
            "--out",
            &o,
        ];
        if slurm {
            args.extend(["--executor", "slurm", "--time", "5", "--poll", "0.5"]);
        } else {
            args.extend(["--jobs", "2"]);
        }
        tessera(&args)
    };
    let (local, slurm) = (root.join("rheology-local"), root.join("rheology-slurm"));
    let (code, text) = rheology(&local, false);
    assert_eq!(code, Some(0), "{text}");
    let (code, text) = rheology(&slurm, true);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("submitted job") && text.contains("all 5 runs finished on the cluster"),
        "{text}"
    );
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(
        read(&local, "sweep.csv"),
        read(&slurm, "sweep.csv"),
        "sweep.csv: local and Slurm differ"
    );
    assert_eq!(
        read(&local, "sweep.csv").lines().count(),
        6,
        "a header and five rules"
    );
    same_runs(&local.join("runs"), &slurm.join("runs"), "rheology sweep");
    for i in 0..5 {
        assert!(
            slurm.join(format!("tasks/{i}.ron")).is_file(),
            "task {i}: its resolved scenario"
        );
    }

    // The tiny reproduction (two rules, every stage: 15 runs).
    // Each planning of the set logged: the Slurm path plans once too.
    let reproduce = |out: &Path, extra: &[&str]| {
        let o = out.display().to_string();
        let args = [&["reproduce", "--tiny", "--scenarios", &sc, "--out", &o], extra].concat();
        let out = Command::new(TESSERA)
            .args(args)
            .env("RUST_LOG", crate::reproduce::PLAN_LOG)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(crate::reproduce::plannings(&err), 1, "{err}");
        (
            out.status.code(),
            format!(
                "{:?}\n{}\n{err}",
                out.status.code(),
                String::from_utf8_lossy(&out.stdout)
            ),
        )
    };
    let (local, slurm) = (root.join("reproduce-local"), root.join("reproduce-slurm"));
    let (code, text) = reproduce(&local, &["--jobs", "2"]);
    assert_eq!(code, Some(0), "{text}");
    // A dry run: the script, the table and the scenarios; no run, no report.
    let dry = root.join("reproduce-dry");
    let (code, text) = reproduce(&dry, &["--executor", "slurm", "--dry-run"]);
    assert_eq!(code, Some(0), "{text}");
    let script = read(&dry, "sweep.sbatch");
    assert!(
        script.contains("#SBATCH --array=0-14\n")
            && script.contains("acceptances (the budget of its costliest run"),
        "15 tasks and a time limit from a pilot of the costliest run:\n{script}"
    );
    assert_eq!(
        read(&dry, "tasks.tsv").lines().count(),
        16,
        "a header and 15 tasks"
    );
    assert!(
        !dry.join("report.json").exists() && !dry.join("initial").exists(),
        "{text}"
    );
    let slurm_args = ["--executor", "slurm", "--time", "5", "--poll", "0.5"];
    let (code, text) = reproduce(&slurm, &slurm_args);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("all 15 runs finished on the cluster"), "{text}");
    assert_eq!(
        read(&local, "report.json"),
        read(&slurm, "report.json"),
        "report.json: local and Slurm differ"
    );
    for stage in [
        "initial",
        "homeostasis",
        "table3",
        "sweep",
        "channel",
        "demixing",
        "mixing",
    ] {
        same_runs(&local.join(stage), &slurm.join(stage), stage);
    }
    // Finished: a resume submits nothing and writes the same report.
    let (code, text) = reproduce(&slurm, &[&slurm_args[..], &["--resume"]].concat());
    assert_eq!(code, Some(0), "{text}");
    assert!(!text.contains("submitted job"), "{text}");
    assert_eq!(read(&local, "report.json"), read(&slurm, "report.json"));
}

/// With `slurmctld` stopped while `tessera sweep --executor slurm` follows
/// its array, the sweep stops with exit code 1 and says what happened and
/// how to go on; its runs are not lost: with the controller back, `--resume`
/// follows the array it submitted (not submitting its tasks twice) and
/// writes the local executor's `results.csv`, byte for byte.
fn controller_lost_during_a_sweep(root: &Path, conf: &Path) {
    use std::io::{BufRead, BufReader};
    let dir = root.join("grid-lost");
    let d = dir.display().to_string();
    let f = grid_file(root).display().to_string();
    // One task at a time: the array lasts several seconds (a dispatch each).
    let mut child = Command::new(TESSERA)
        .args([
            "sweep",
            &f,
            "--out",
            &d,
            "--executor",
            "slurm",
            "--throttle",
            "1",
            "--poll",
            "0.5",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut text = String::new();
    while !text.contains("submitted job") {
        let mut line = String::new();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "the sweep ended first:\n{text}"
        );
        text.push_str(&line);
    }
    let pid_file = conf.join("slurmctld.pid");
    let pid = std::fs::read_to_string(&pid_file).unwrap();
    let st = Command::new("kill").arg(pid.trim()).status().unwrap();
    assert!(st.success(), "kill slurmctld");
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    text.push_str(&rest);
    let code = child.wait().unwrap().code();
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("error: `squeue") && text.contains("the runs go on on the cluster"),
        "a clear error:\n{text}"
    );
    assert!(
        text.contains(&format!("`tessera sweep --resume {d} --executor slurm`")),
        "how to go on:\n{text}"
    );
    assert!(
        !dir.join("results.csv").exists(),
        "no results from an unfinished array"
    );
    // The controller back, with the state it saved (no -c).
    wait_until("slurmctld stops", Duration::from_secs(30), || {
        !Command::new("kill")
            .args(["-0", pid.trim()])
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap()
            .success()
    });
    let st = Command::new("slurmctld").status().unwrap();
    assert!(st.success(), "slurmctld restarts");
    wait_until("squeue answers again", Duration::from_secs(30), || {
        Command::new("squeue")
            .arg("--noheader")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap()
            .success()
    });
    let (code, text) = tessera(&["sweep", "--resume", &d, "--executor", "slurm", "--poll", "0.5"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("(submitted earlier) still has"),
        "it follows the array:\n{text}"
    );
    let csv = |d: &Path| std::fs::read_to_string(d.join("results.csv")).unwrap();
    assert_eq!(
        csv(&root.join("grid-local")),
        csv(&dir),
        "results.csv after the controller came back and --resume"
    );
    same_runs(
        &root.join("grid-local/runs"),
        &dir.join("runs"),
        "the sweep resumed",
    );
}

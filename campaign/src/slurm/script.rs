//! The batch script `sweep.sbatch` and the task table `tasks.tsv`.

use super::{SlurmError, SlurmOptions, Task};
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tessera_report::out_dir::{create_dir, write_atomic};

/// The batch script's name in the campaign directory.
pub const SBATCH: &str = "sweep.sbatch";
/// The task table's name: `index<TAB>run directory<TAB>command`, a header line first.
pub const TASKS: &str = "tasks.tsv";
/// Where the tasks' logs go (`%A_%a.out`: array job id, task index).
pub const LOGS: &str = "slurm";

/// The time limit of one task: [`SlurmOptions::time`] if given, else twice
/// the estimate plus a minute (a run on a busy node is slower than on the
/// machine that estimated it; a task that still times out keeps its
/// checkpoint and is finished by a resubmission), else an hour; rounded up
/// to whole minutes, as Slurm counts them, in its `D-HH:MM:SS` form.
pub fn time_limit(options: &SlurmOptions) -> String {
    let limit = options
        .time
        .or_else(|| {
            options
                .estimate
                .as_ref()
                .map(|e| e.time * 2 + Duration::from_secs(60))
        })
        .unwrap_or(Duration::from_secs(3600));
    let minutes = limit.as_secs().div_ceil(60).max(1);
    format!(
        "{}-{:02}:{:02}:00",
        minutes / 1440,
        (minutes % 1440) / 60,
        minutes % 60
    )
}

/// Where [`time_limit`] comes from, in words (the batch script's comment).
pub fn time_limit_reason(options: &SlurmOptions) -> String {
    match (&options.time, &options.estimate) {
        (Some(_), _) => "as given (--time)".to_string(),
        (None, Some(e)) => format!(
            "twice the estimated run time plus a minute, rounded up to minutes; the estimate: {}",
            e.how
        ),
        (None, None) => "an hour (no --time and no estimate)".to_string(),
    }
}

/// `'word'`, for a POSIX shell.
fn quote(word: &str) -> String {
    format!("'{}'", word.replace('\'', r"'\''"))
}

/// `0-3,7,9-10`: the indices as Slurm's `--array` list.
pub(crate) fn array_list(indices: &BTreeSet<u32>) -> String {
    let mut out = String::new();
    let mut it = indices.iter().copied().peekable();
    while let Some(first) = it.next() {
        let mut last = first;
        while it.peek() == Some(&(last + 1)) {
            last = it.next().unwrap_or(last);
        }
        if !out.is_empty() {
            out.push(',');
        }
        if last == first {
            let _ = write!(out, "{first}");
        } else {
            let _ = write!(out, "{first}-{last}");
        }
    }
    out
}

/// `--array=LIST` with the throttle.
pub(crate) fn array_option(indices: &BTreeSet<u32>, throttle: Option<u32>) -> String {
    match throttle {
        Some(k) => format!("--array={}%{k}", array_list(indices)),
        None => format!("--array={}", array_list(indices)),
    }
}

/// A task's run directory, absolute.
pub(crate) fn task_dir(campaign: &Path, task: &Task) -> PathBuf {
    if task.dir.is_absolute() {
        task.dir.clone()
    } else {
        campaign.join(&task.dir)
    }
}

/// Every problem with the table and the options, at once.
fn check(campaign: &Path, tasks: &[Task], options: &SlurmOptions) -> Result<(), SlurmError> {
    let mut problems = Vec::new();
    if tasks.is_empty() {
        problems.push("no tasks to submit".to_string());
    }
    let mut seen = BTreeSet::new();
    for t in tasks {
        if !seen.insert(t.index) {
            problems.push(format!("task index {} appears twice", t.index));
        }
        let dir = t.dir.to_string_lossy();
        if dir.contains(['\t', '\n']) || t.command.iter().any(|w| w.contains(['\t', '\n'])) {
            problems.push(format!(
                "task {}: a tab or a line break in its directory or command",
                t.index
            ));
        }
        if t.command.is_empty() {
            problems.push(format!("task {}: an empty command", t.index));
        }
    }
    if options.cpus_per_task == 0 {
        problems.push("--cpus-per-task must be at least 1".to_string());
    }
    if options.throttle == Some(0) {
        problems.push("the throttle (%K) must be at least 1".to_string());
    }
    // `#SBATCH` lines are split at whitespace, so the paths on them cannot hold any.
    let c = campaign.to_string_lossy();
    if c.contains(char::is_whitespace) {
        problems.push(format!(
            "the campaign directory {c} holds whitespace, which #SBATCH lines cannot carry"
        ));
    }
    let single_words = [
        Some(&options.job_name),
        options.partition.as_ref(),
        options.account.as_ref(),
    ];
    for w in single_words.into_iter().flatten().chain(&options.extra) {
        if w.is_empty() || w.contains(['\n', '\r']) || (!w.starts_with('-') && w.contains(' ')) {
            problems.push(format!("{w:?} cannot go on an #SBATCH line"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(SlurmError::BadInput(problems.join("\n")))
    }
}

/// The task table's text.
fn table(campaign: &Path, tasks: &[Task]) -> String {
    let mut out = String::from("index\tdir\tcommand\n");
    let mut sorted: Vec<&Task> = tasks.iter().collect();
    sorted.sort_by_key(|t| t.index);
    for t in sorted {
        let command: Vec<String> = t.command.iter().map(|w| quote(w)).collect();
        let _ = writeln!(
            out,
            "{}\t{}\t{}",
            t.index,
            task_dir(campaign, t).display(),
            command.join(" ")
        );
    }
    out
}

/// The batch script's text.
fn script(campaign: &Path, tasks: &[Task], options: &SlurmOptions) -> String {
    let indices: BTreeSet<u32> = tasks.iter().map(|t| t.index).collect();
    let c = campaign.display();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "#!/bin/bash\n\
         # Written by tessera: {n} run(s) of {name}, one per task of a Slurm job array.\n\
         # Each task runs the command of its line in {TASKS} (or `tessera resume` when its\n\
         # run directory holds an unfinished run) and leaves done.json there when it ends.\n\
         # Submit them all with `sbatch {SBATCH}`, or some: `sbatch --array=3,5 {SBATCH}`.\n\
         # The time limit of each task: {why}.",
        n = tasks.len(),
        name = options.job_name,
        why = time_limit_reason(options),
    );
    let mut sbatch = vec![
        format!("--job-name={}", options.job_name),
        array_option(&indices, options.throttle),
        format!("--cpus-per-task={}", options.cpus_per_task),
        format!("--time={}", time_limit(options)),
        "--requeue".to_string(),
        "--open-mode=append".to_string(),
        format!("--output={c}/{LOGS}/%A_%a.out"),
        format!("--chdir={c}"),
    ];
    if let Some(p) = &options.partition {
        sbatch.push(format!("--partition={p}"));
    }
    if let Some(a) = &options.account {
        sbatch.push(format!("--account={a}"));
    }
    sbatch.extend(options.extra.iter().cloned());
    for o in sbatch {
        let _ = writeln!(s, "#SBATCH {o}");
    }
    let _ = write!(
        s,
        r#"
set -u
tasks={tasks}
tessera={tessera}
task=${{SLURM_ARRAY_TASK_ID:?this script runs as a task of a job array}}
line=$(awk -F '\t' -v i="$task" '$1 == i {{ print; exit }}' "$tasks")
if [ -z "$line" ]; then
    echo "tessera-slurm: no task $task in $tasks" >&2
    exit 2
fi
dir=$(printf '%s\n' "$line" | cut -f 2)
command=$(printf '%s\n' "$line" | cut -f 3)
export RAYON_NUM_THREADS=${{SLURM_CPUS_PER_TASK:-1}}
echo "tessera-slurm: task $task (job ${{SLURM_JOB_ID:-?}}, restart ${{SLURM_RESTART_COUNT:-0}}) on $(hostname): $dir" >&2
if grep -qs '"status": "finished"' "$dir/done.json"; then
    echo "tessera-slurm: $dir is finished already" >&2
    exit 0
fi
# The shell becomes tessera (exec): SIGTERM (the time limit, preemption,
# scancel) reaches it directly; it writes a checkpoint, exits with 75 and
# leaves done.json, and the task ends with it.
if [ -f "$dir/resume.json" ]; then
    echo "tessera-slurm: resuming the unfinished run in $dir" >&2
    exec "$tessera" resume "$dir"
fi
eval "exec $command"
"#,
        tasks = quote(&format!("{c}/{TASKS}")),
        tessera = quote(&options.tessera.to_string_lossy()),
    );
    s
}

/// Write `sweep.sbatch`, `tasks.tsv` and the log directory into
/// `campaign` (created if missing; an absolute path, where the tasks find
/// them); the script's path. Every problem with the table and the options is
/// reported at once, before anything is written.
pub fn write(campaign: &Path, tasks: &[Task], options: &SlurmOptions) -> Result<PathBuf, SlurmError> {
    check(campaign, tasks, options)?;
    create_dir(&campaign.join(LOGS))?;
    write_atomic(&campaign.join(TASKS), table(campaign, tasks).as_bytes())?;
    let path = campaign.join(SBATCH);
    write_atomic(&path, script(campaign, tasks, options).as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slurm::RunEstimate;

    fn options() -> SlurmOptions {
        SlurmOptions::new("demo", PathBuf::from("/opt/bin/tessera"))
    }

    #[test]
    fn time_limits_round_up_to_minutes_with_a_margin() {
        let mut o = options();
        assert_eq!(time_limit(&o), "0-01:00:00", "an hour without time or estimate");
        let estimate = |s| RunEstimate {
            time: Duration::from_secs(s),
            how: "a guess".to_string(),
        };
        o.estimate = Some(estimate(90));
        // 2 × 90 s + 60 s = 240 s = 4 min.
        assert_eq!(time_limit(&o), "0-00:04:00");
        assert!(time_limit_reason(&o).ends_with("the estimate: a guess"));
        o.estimate = Some(estimate(91));
        assert_eq!(time_limit(&o), "0-00:05:00", "242 s round up");
        o.time = Some(Duration::from_secs(26 * 3600 + 61));
        assert_eq!(time_limit(&o), "1-02:02:00", "a given time wins");
        assert_eq!(time_limit_reason(&o), "as given (--time)");
        o.time = Some(Duration::from_secs(1));
        assert_eq!(time_limit(&o), "0-00:01:00", "never below a minute");
    }

    #[test]
    fn array_lists_compress_runs() {
        let s = |v: &[u32]| array_list(&v.iter().copied().collect());
        assert_eq!(s(&[0, 1, 2, 3]), "0-3");
        assert_eq!(s(&[1, 3, 4, 5, 9]), "1,3-5,9");
        assert_eq!(s(&[7]), "7");
        assert_eq!(
            array_option(&[0, 1].into_iter().collect(), Some(2)),
            "--array=0-1%2"
        );
    }

    #[test]
    fn the_table_quotes_commands_and_the_script_carries_the_options() {
        let campaign = Path::new("/data/sweep");
        let tasks = vec![
            Task {
                index: 1,
                dir: PathBuf::from("runs/b"),
                command: vec!["tessera".into(), "run".into(), "it's.ron".into()],
            },
            Task {
                index: 0,
                dir: PathBuf::from("/abs/a"),
                command: vec!["tessera".into(), "run".into(), "a b.ron".into()],
            },
        ];
        assert_eq!(
            table(campaign, &tasks),
            "index\tdir\tcommand\n\
             0\t/abs/a\t'tessera' 'run' 'a b.ron'\n\
             1\t/data/sweep/runs/b\t'tessera' 'run' 'it'\\''s.ron'\n"
        );
        let mut o = options();
        o.throttle = Some(3);
        o.cpus_per_task = 2;
        o.partition = Some("short".into());
        o.account = Some("lab".into());
        o.time = Some(Duration::from_secs(600));
        let s = script(campaign, &tasks, &o);
        for line in [
            "#SBATCH --array=0-1%3\n",
            "#SBATCH --cpus-per-task=2\n",
            "#SBATCH --time=0-00:10:00\n",
            "#SBATCH --requeue\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --account=lab\n",
            "#SBATCH --output=/data/sweep/slurm/%A_%a.out\n",
            "tessera='/opt/bin/tessera'\n",
        ] {
            assert!(s.contains(line), "{line} missing from\n{s}");
        }
    }

    #[test]
    fn every_problem_is_reported_together() {
        let mut o = options();
        o.cpus_per_task = 0;
        o.throttle = Some(0);
        let t = Task {
            index: 4,
            dir: PathBuf::from("a\tb"),
            command: vec![],
        };
        let e = check(Path::new("/x y"), &[t.clone(), t], &o).unwrap_err();
        let m = e.to_string();
        for part in [
            "twice",
            "tab",
            "empty command",
            "cpus-per-task",
            "throttle",
            "whitespace",
        ] {
            assert!(m.contains(part), "{part}: {m}");
        }
        assert!(e.is_bad_input());
        assert!(check(Path::new("/x"), &[], &options()).is_err(), "an empty table");
    }
}

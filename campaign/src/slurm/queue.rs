//! Talking to Slurm (`sbatch`, `squeue`) and reading the tasks' done markers.

use super::script::{array_list, array_option, task_dir, LOGS, SBATCH};
use super::{SlurmError, SlurmOptions, Task};
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use tessera_report::done::{self, DoneStatus};

/// A submitted array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submitted {
    /// The array's job id (`sbatch --parsable`).
    pub job_id: String,
    /// The indices submitted.
    pub indices: Vec<u32>,
}

/// What a task's run directory says about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskState {
    /// Its run finished (done marker `finished`).
    Finished,
    /// SIGTERM stopped it after a checkpoint (a time limit, preemption,
    /// `scancel`): a resubmission continues it.
    Interrupted,
    /// It ended with an error (its exit code; its log says why).
    Failed(u8),
    /// No marker: killed outright (SIGKILL, the node lost), cancelled before
    /// it started, or never ran.
    Missing,
}

impl TaskState {
    /// Whether the task needs to run (again).
    pub fn is_unfinished(&self) -> bool {
        *self != TaskState::Finished
    }
}

/// Run `program args` in `dir`; its stdout, or the error with its stderr.
fn run(program: &str, args: &[String], dir: &Path) -> Result<String, SlurmError> {
    let line = || format!("{program} {}", args.join(" "));
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .output()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => SlurmError::NotFound(program.to_string()),
            _ => SlurmError::Command {
                command: line(),
                status: "not started".to_string(),
                stderr: e.to_string(),
            },
        })?;
    if !out.status.success() {
        return Err(SlurmError::Command {
            command: line(),
            status: out.status.to_string(),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Submit `sweep.sbatch` of `campaign` (written by [`super::write`]): all
/// its tasks, or only `only` (for example [`unfinished`]).
pub fn submit(
    campaign: &Path,
    tasks: &[Task],
    options: &SlurmOptions,
    only: Option<&[u32]>,
) -> Result<Submitted, SlurmError> {
    let indices: BTreeSet<u32> = match only {
        Some(only) => only.iter().copied().collect(),
        None => tasks.iter().map(|t| t.index).collect(),
    };
    if indices.is_empty() {
        return Err(SlurmError::BadInput("no tasks to submit".to_string()));
    }
    let args = vec![
        "--parsable".to_string(),
        array_option(&indices, options.throttle),
        SBATCH.to_string(),
    ];
    let out = run("sbatch", &args, campaign)?;
    // `--parsable`: `jobid` or `jobid;cluster`.
    let job_id = out.trim().split(';').next().unwrap_or("").to_string();
    if job_id.is_empty() || !job_id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(SlurmError::Command {
            command: format!("sbatch {}", args.join(" ")),
            status: "unexpected output".to_string(),
            stderr: out,
        });
    }
    tracing::info!(job_id, tasks = indices.len(), "submitted");
    Ok(Submitted {
        job_id,
        indices: indices.into_iter().collect(),
    })
}

/// The array's tasks that `squeue` still lists (pending, running,
/// completing, suspended, requeued). An error when `squeue` fails — the
/// controller cannot be reached, for one: it then prints an error, exits 1
/// and lists nothing, which must not pass for "all done". A job the
/// controller no longer knows (purged after `MinJobAge`) has no tasks left.
pub fn queued(job: &Submitted, campaign: &Path) -> Result<usize, SlurmError> {
    let args = vec![
        "--noheader".to_string(),
        "--array".to_string(),
        format!("--jobs={}", job.job_id),
        "--format=%i %t".to_string(),
    ];
    match run("squeue", &args, campaign) {
        Ok(out) => Ok(out.lines().filter(|l| !l.trim().is_empty()).count()),
        Err(SlurmError::Command { stderr, .. }) if stderr.contains("Invalid job id") => Ok(0),
        Err(e) => Err(e),
    }
}

/// Wait until none of the array's tasks is queued or running, asking
/// `squeue` every [`SlurmOptions::poll`]; `progress` gets the number still
/// listed after each answer and may stop the wait (`false`: the tasks keep
/// running; collect later).
pub fn follow(
    job: &Submitted,
    campaign: &Path,
    options: &SlurmOptions,
    mut progress: impl FnMut(usize) -> bool,
) -> Result<(), SlurmError> {
    loop {
        let left = queued(job, campaign)?;
        if left == 0 || !progress(left) {
            return Ok(());
        }
        std::thread::sleep(options.poll);
    }
}

/// Each task's state, from its run directory's done marker, in index order.
pub fn collect(campaign: &Path, tasks: &[Task]) -> Result<Vec<(u32, TaskState)>, SlurmError> {
    let mut out = Vec::with_capacity(tasks.len());
    for t in tasks {
        let state = match done::read(&task_dir(campaign, t))? {
            None => TaskState::Missing,
            Some(d) => match d.status {
                DoneStatus::Finished => TaskState::Finished,
                DoneStatus::Interrupted => TaskState::Interrupted,
                _ => TaskState::Failed(d.exit_code),
            },
        };
        out.push((t.index, state));
    }
    out.sort_by_key(|(i, _)| *i);
    Ok(out)
}

/// The file in the campaign directory that names the array submitted last
/// (`<job id> <indices>`, for example `41 0-3,5`), so that a `--resume` while
/// it is still queued or running follows it instead of submitting its tasks
/// a second time.
pub const JOB_FILE: &str = "slurm/job";

/// Remember `job` as the campaign's last submission ([`JOB_FILE`]).
pub fn record_job(campaign: &Path, job: &Submitted) -> Result<(), SlurmError> {
    let indices: BTreeSet<u32> = job.indices.iter().copied().collect();
    let text = format!("{} {}\n", job.job_id, array_list(&indices));
    tessera_report::out_dir::create_dir(&campaign.join(LOGS))?;
    tessera_report::out_dir::write_atomic(&campaign.join(JOB_FILE), text.as_bytes())?;
    Ok(())
}

/// The campaign's last submission ([`record_job`]), if it left a readable record.
pub fn earlier_job(campaign: &Path) -> Option<Submitted> {
    let text = std::fs::read_to_string(campaign.join(JOB_FILE)).ok()?;
    let mut words = text.split_whitespace();
    let job_id = words.next()?.to_string();
    if job_id.is_empty() || !job_id.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let mut indices = Vec::new();
    for part in words.next().unwrap_or("").split(',').filter(|p| !p.is_empty()) {
        match part.split_once('-') {
            Some((a, b)) => indices.extend(a.parse::<u32>().ok()?..=b.parse::<u32>().ok()?),
            None => indices.push(part.parse().ok()?),
        }
    }
    Some(Submitted { job_id, indices })
}

/// The indices of the tasks that have not finished (what `--resume` submits).
pub fn unfinished(campaign: &Path, tasks: &[Task]) -> Result<Vec<u32>, SlurmError> {
    Ok(collect(campaign, tasks)?
        .into_iter()
        .filter(|(_, s)| s.is_unfinished())
        .map(|(i, _)| i)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_submission_is_read_back() {
        let dir = std::env::temp_dir().join(format!("tessera-slurm-job-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(earlier_job(&dir), None, "none recorded");
        let job = Submitted {
            job_id: "41".to_string(),
            indices: vec![0, 1, 2, 3, 5, 9],
        };
        record_job(&dir, &job).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join(JOB_FILE)).unwrap(),
            "41 0-3,5,9\n"
        );
        assert_eq!(earlier_job(&dir), Some(job));
        std::fs::write(dir.join(JOB_FILE), "x 0-3\n").unwrap();
        assert_eq!(earlier_job(&dir), None, "not a job id");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

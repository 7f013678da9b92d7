//! `granular slurm`: a study as Slurm batch scripts, one shard per array task plus a
//! dependent merge job (docs/cluster.md describes the files).

use crate::failure::input;
use crate::flags::StudyArgs;
use granular_api::status::ARRAY_SCRIPT;
use granular_ensemble::rundir::Shard;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Number of array tasks, one shard each (at most the realizations per case).
    #[arg(long, value_name = "N")]
    pub tasks: u64,
    /// Study directory for the scripts, shards, logs and the merge (must not exist;
    /// on a file system every node sees); default: runs/{name}-slurm-{UTC time}.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Slurm partition (default: the cluster's default partition).
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// Time limit per task, HH:MM:SS or D-HH:MM:SS (default: the partition's).
    #[arg(long, value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// CPUs per task, used as worker threads.
    #[arg(long, value_name = "C", default_value_t = 1)]
    pub cpus_per_task: u64,
    /// The granular binary the jobs run (default: this one); must be visible on the nodes.
    #[arg(long, value_name = "PATH")]
    pub binary: Option<PathBuf>,
    /// Seconds between checkpoints in each task.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    pub checkpoint_seconds: f64,
}

/// A checked `--time`: `[D-]HH:MM:SS`, in seconds.
fn parse_time(s: &str) -> anyhow::Result<u64> {
    let bad = || {
        input(format!(
            "--time {s}: expected HH:MM:SS or D-HH:MM:SS, e.g. 04:00:00"
        ))
    };
    let (days, hms) = match s.split_once('-') {
        Some((d, rest)) => (d.parse::<u64>().map_err(|_| bad())?, rest),
        None => (0, s),
    };
    let parts: Vec<&str> = hms.split(':').collect();
    let [h, m, sec] = parts.as_slice() else {
        return Err(bad());
    };
    let num = |x: &str| -> anyhow::Result<u64> {
        if x.is_empty() || x.len() > 6 || !x.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        x.parse().map_err(|_| bad())
    };
    let (h, m, sec) = (num(h)?, num(m)?, num(sec)?);
    if m >= 60 || sec >= 60 || days > 365 {
        return Err(bad());
    }
    let total = ((days * 24 + h) * 60 + m) * 60 + sec;
    if total == 0 {
        return Err(input(format!("--time {s}: must be longer than zero")));
    }
    Ok(total)
}

fn format_time(secs: u64) -> String {
    format!(
        "{:02}:{:02}:{:02}",
        secs / 3600,
        (secs / 60) % 60,
        secs % 60
    )
}

/// `'text'` for bash, whatever the text.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// An absolute form of `p` (relative to the current directory), without `.` parts.
fn absolute(p: &Path) -> anyhow::Result<PathBuf> {
    let p = std::path::absolute(p)
        .map_err(|e| input(format!("{}: cannot make absolute: {e}", p.display())))?;
    Ok(p.components().collect())
}

/// The files of the study directory, by name, with whether they are executable.
struct Scripts {
    array: String,
    merge: String,
    submit: String,
}

struct Plan<'a> {
    name: &'a str,
    study_dir: &'a str,
    binary: &'a str,
    tasks: u64,
    partition: Option<&'a str>,
    time: Option<u64>,
    cpus: u64,
    checkpoint: f64,
    version: &'a str,
}

fn scripts(p: &Plan<'_>) -> Scripts {
    let common = |s: &mut String, what: &str, cpus: u64, time: Option<u64>, log: &str| {
        let _ = writeln!(s, "#SBATCH --job-name=granular-{}{what}", p.name);
        let _ = writeln!(s, "#SBATCH --ntasks=1");
        let _ = writeln!(s, "#SBATCH --cpus-per-task={cpus}");
        if let Some(t) = time {
            let _ = writeln!(s, "#SBATCH --time={}", format_time(t));
        }
        if let Some(part) = p.partition {
            let _ = writeln!(s, "#SBATCH --partition={part}");
        }
        let _ = writeln!(s, "#SBATCH --output={}/logs/{log}", p.study_dir);
        let _ = writeln!(s, "#SBATCH --open-mode=append");
    };
    // `granular status` reads the number of tasks from this TASKS= line
    // (granular_api::status::TASKS_VARIABLE)
    let vars = format!(
        "STUDY={}\nGRANULAR={}\nTASKS={}\n",
        quote(p.study_dir),
        quote(p.binary),
        p.tasks
    );

    let mut array = String::from("#!/bin/bash\n");
    let _ = writeln!(
        array,
        "# Study '{}' as a Slurm job array: task i runs shard i/{} into shards/i.",
        p.name, p.tasks
    );
    array.push_str(
        "# A task that is requeued (preemption, node failure) or submitted again\n\
         # (sbatch --array=i array.sbatch) continues its shard from its last checkpoint.\n",
    );
    let _ = writeln!(
        array,
        "# Written by `granular slurm` (granular {}); see docs/cluster.md.",
        p.version
    );
    let _ = writeln!(array, "#SBATCH --array=0-{}", p.tasks - 1);
    common(&mut array, "", p.cpus, p.time, "shard-%a.out");
    array.push_str("#SBATCH --requeue\n");
    array.push_str("set -euo pipefail\n");
    array.push_str(&vars);
    array.push_str(
        "i=${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit this with sbatch (see submit.sh)}\n\
         echo \"granular: task $i of $TASKS, job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}, on $(hostname), $(date -u +%FT%TZ)\" >&2\n",
    );
    let _ = writeln!(
        array,
        "exec \"$GRANULAR\" run \"$STUDY/config.toml\" --shard \"$i/$TASKS\" --out \"$STUDY/shards/$i\" --resume \\\n    --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\" --checkpoint-seconds {}",
        p.cpus, p.checkpoint
    );

    let mut merge = String::from("#!/bin/bash\n");
    let _ = writeln!(
        merge,
        "# Merges the {} shards of study '{}' into merged/ (a run directory identical to one",
        p.tasks, p.name
    );
    merge.push_str(
        "# run of the whole study). submit.sh submits it with --dependency=afterok:<array job>.\n",
    );
    let _ = writeln!(
        merge,
        "# Written by `granular slurm` (granular {}); see docs/cluster.md.",
        p.version
    );
    common(
        &mut merge,
        "-merge",
        1,
        Some(p.time.map_or(3600, |t| t.min(3600))),
        "merge.out",
    );
    merge.push_str("set -euo pipefail\n");
    merge.push_str(&vars);
    merge.push_str(
        "shards=()\n\
         for ((i = 0; i < TASKS; i++)); do shards+=(\"$STUDY/shards/$i\"); done\n\
         exec \"$GRANULAR\" merge \"${shards[@]}\" --out \"$STUDY/merged\"\n",
    );

    let mut submit = String::from("#!/bin/bash\n");
    let _ = writeln!(
        submit,
        "# Submits study '{}': the array of {} shard tasks, then the merge, which starts",
        p.name, p.tasks
    );
    submit.push_str(
        "# once every task has succeeded (and is cancelled if one fails). Arguments go to\n\
         # both sbatch calls, e.g. ./submit.sh --account=NAME --qos=NAME.\n\
         # Prints array_job=ID and merge_job=ID, and appends them to jobs.txt.\n",
    );
    submit.push_str("set -euo pipefail\n");
    let _ = writeln!(submit, "STUDY={}", quote(p.study_dir));
    let _ = writeln!(submit, "GRANULAR={}", quote(p.binary));
    submit.push_str(
        "array=$(sbatch --parsable \"$@\" \"$STUDY/array.sbatch\")\n\
         array=${array%%;*}\n\
         merge=$(sbatch --parsable \"$@\" --dependency=afterok:\"$array\" --kill-on-invalid-dep=yes \"$STUDY/merge.sbatch\")\n\
         merge=${merge%%;*}\n\
         printf 'array_job=%s\\nmerge_job=%s\\n' \"$array\" \"$merge\" | tee -a \"$STUDY/jobs.txt\"\n\
         echo \"monitor: squeue -j $array,$merge; $GRANULAR status $STUDY\" >&2\n",
    );
    Scripts {
        array,
        merge,
        submit,
    }
}

/// Characters an `#SBATCH --output=` path can carry.
fn sbatch_safe(path: &str) -> bool {
    !path.is_empty()
        && path
            .chars()
            .all(|c| !c.is_whitespace() && !c.is_control() && !"%'\"\\$`".contains(c))
}

fn write_file(path: &Path, text: &str, executable: bool) -> anyhow::Result<()> {
    std::fs::write(path, text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    #[cfg(unix)]
    if executable {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    #[cfg(not(unix))]
    let _ = executable;
    Ok(())
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let study = a.study.source()?.unwrap_or_default().load()?;
    if a.tasks == 0 {
        return Err(input("--tasks 0: need at least 1"));
    }
    Shard {
        index: 0,
        count: a.tasks,
    }
    .check(study.realizations())
    .map_err(|_| {
        input(format!(
            "--tasks {}: more tasks than realizations ({}): use at most {}",
            a.tasks,
            study.realizations(),
            study.realizations()
        ))
    })?;
    if !(1..=4096).contains(&a.cpus_per_task) {
        return Err(input(format!(
            "--cpus-per-task {}: must be between 1 and 4096",
            a.cpus_per_task
        )));
    }
    let time = a.time.as_deref().map(parse_time).transpose()?;
    if let Some(p) = &a.partition {
        let ok = !p.is_empty()
            && p.chars()
                .all(|c| c.is_ascii_alphanumeric() || "._-,".contains(c));
        if !ok {
            return Err(input(format!(
                "--partition {p}: expected a partition name from [A-Za-z0-9._-] (or a comma list)"
            )));
        }
    }
    // the tasks run `granular run --checkpoint-seconds S`: checked as a run checks it
    granular_api::run::checkpoint_interval(a.checkpoint_seconds)?;
    let binary = match &a.binary {
        Some(b) => {
            if !b.is_file() {
                return Err(input(format!("--binary {}: no such file", b.display())));
            }
            absolute(b)?
        }
        None => std::env::current_exe()
            .map_err(|e| anyhow::anyhow!("cannot find this program's path: {e}; give --binary"))?,
    };
    let out = match &a.out {
        Some(o) => o.clone(),
        None => granular_api::study::default_out(&format!("{}-slurm", study.name())),
    };
    let dir = absolute(&out)?;
    let dir_text = dir.to_string_lossy().into_owned();
    if !sbatch_safe(&dir_text) {
        return Err(input(format!(
            "--out {}: a Slurm #SBATCH line cannot carry this path (no spaces, quotes, % $ ` \\)",
            out.display()
        )));
    }
    if dir.exists() {
        return Err(input(format!(
            "{} exists: the study needs a new directory (choose another --out)",
            out.display()
        )));
    }
    let plan = Plan {
        name: study.name(),
        study_dir: &dir_text,
        binary: &binary.to_string_lossy(),
        tasks: a.tasks,
        partition: a.partition.as_deref(),
        time,
        cpus: a.cpus_per_task,
        checkpoint: a.checkpoint_seconds,
        version: &study.program.version,
    };
    let s = scripts(&plan);

    // everything under a hidden name first, then one rename: whole or absent
    let parent = dir.parent().unwrap_or(Path::new("/"));
    std::fs::create_dir_all(parent).map_err(|e| anyhow::anyhow!("{}: {e}", parent.display()))?;
    let file_name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = parent.join(format!(".{file_name}.creating-{}", std::process::id()));
    let build = || -> anyhow::Result<()> {
        for sub in ["", "logs", "shards"] {
            let p = tmp.join(sub);
            std::fs::create_dir_all(&p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
        }
        write_file(&tmp.join("config.toml"), &study.config.to_toml(), false)?;
        write_file(&tmp.join(ARRAY_SCRIPT), &s.array, true)?;
        write_file(&tmp.join("merge.sbatch"), &s.merge, true)?;
        write_file(&tmp.join("submit.sh"), &s.submit, true)?;
        Ok(())
    };
    if let Err(e) = build().and_then(|()| {
        std::fs::rename(&tmp, &dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))
    }) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }

    let d = dir.display();
    let per_task = study.realizations() / a.tasks;
    outln!(
        "wrote Slurm scripts for study '{}' ({} case(s) x {} realizations) in {d}:",
        study.name(),
        study.cases.len(),
        study.realizations()
    );
    outln!(
        "  array.sbatch  job array 0-{}: task i runs shard i/{} (about {per_task} realizations per case) into shards/i",
        a.tasks - 1,
        a.tasks
    );
    outln!("  merge.sbatch  merges the shards into merged/ once every task has succeeded");
    outln!("  submit.sh     submits both; config.toml is the study, logs/ gets the job output");
    outln!("submit:  {d}/submit.sh");
    outln!("or:      sbatch --parsable {d}/array.sbatch     # prints the array job id, JOB");
    outln!("         sbatch --dependency=afterok:JOB --kill-on-invalid-dep=yes {d}/merge.sbatch");
    outln!("monitor: squeue --me; granular status {d}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_checked() {
        assert_eq!(parse_time("04:00:00").ok(), Some(4 * 3600));
        assert_eq!(parse_time("1-00:00:30").ok(), Some(86400 + 30));
        for bad in [
            "4h",
            "00:60:00",
            "00:00:00",
            "1:2",
            "-1:00:00",
            "a-01:00:00",
            "",
        ] {
            assert!(parse_time(bad).is_err(), "{bad}");
        }
        assert_eq!(format_time(90061), "25:01:01");
    }

    #[test]
    fn quoting_survives_quotes() {
        assert_eq!(quote("a'b"), r"'a'\''b'");
        assert!(sbatch_safe("/scratch/me/study-1"));
        assert!(!sbatch_safe("/scratch/my study"));
        assert!(!sbatch_safe("/scratch/100%"));
    }
}

//! `colorsmooth tiles plan | run | merge`: the core's jobs
//! (`colorsmooth::plan_jobs`, `run_job`, `merge_jobs`) as commands, each
//! file written atomically.

use std::path::PathBuf;

use colorsmooth::{Folder, JobSize, Plan, Result, job_file_bytes, job_file_name};

use crate::args::{OptionArgs, parse_bytes, parse_name};
use crate::files::{
    create_scratch, folder_of, keep_scratch, move_scratch, remove_dead_leftovers, remove_scratch,
    run_tag, write_atomically, write_atomically_then, write_file_atomically,
};
use crate::progress::{pass_progress, progress_bar};

#[derive(clap::Subcommand)]
pub(crate) enum TilesCommand {
    /// Plan the jobs: the tiles of side T over IN, as JSON.
    Plan(PlanArgs),
    /// Smooth job K of a plan; its points' new colors into DIR/tile-K.bin.
    Run(RunArgs),
    /// Write the output from every job's colors (the single run's bytes).
    Merge(MergeArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct PlanArgs {
    /// Input cloud: PLY, LAS/LAZ/COPC or PCD.
    input: PathBuf,
    /// The plan to write (JSON).
    plan: PathBuf,
    /// Side of the square tiles in x and y, in the file's unit.
    #[arg(long, required_unless_present = "memory", conflicts_with = "memory")]
    tile_size: Option<f64>,
    /// Instead of a side: the largest tiles a job smooths within this much
    /// memory (e.g. 2GiB), as `smooth --memory` chooses them (inputs that
    /// stream).
    #[arg(long, value_parser = parse_bytes)]
    memory: Option<u64>,
    /// Where the buckets of an input that streams go (LAS/LAZ/COPC, binary
    /// PLY or PCD; one per job, read by `run`) [default: PLAN.buckets
    /// beside the plan]; every machine must see it at the same path.
    #[arg(long)]
    buckets: Option<PathBuf>,
    #[command(flatten)]
    options: OptionArgs,
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// The plan (JSON).
    plan: PathBuf,
    /// The job, 0 ≤ K < the plan's job count.
    job: usize,
    /// Where the job writes tile-K.bin (shared by every job).
    dir: PathBuf,
}

#[derive(clap::Args)]
pub(crate) struct MergeArgs {
    /// The plan (JSON).
    plan: PathBuf,
    /// The jobs' folder.
    dir: PathBuf,
    /// Output cloud, in the input's format.
    output: PathBuf,
    /// Output encoding within the input's format [default: the input's].
    #[arg(long, value_parser = parse_name::<colorsmooth::Encoding>)]
    format: Option<colorsmooth::Encoding>,
}

pub(crate) fn tiles(command: &TilesCommand) -> Result<()> {
    match command {
        TilesCommand::Plan(a) => plan(a),
        TilesCommand::Run(a) => run(a),
        TilesCommand::Merge(a) => merge(a),
    }
}

/// `tiles plan`: the buckets are written into a temporary folder beside
/// their folder, renamed into place (over an older plan's) once all are
/// written; an error or a signal removes them.
fn plan(a: &PlanArgs) -> Result<()> {
    let options = a.options.options()?;
    let io = colorsmooth::Error::io;
    let input = std::path::absolute(&a.input).map_err(io(&a.input))?;
    let buckets = (a.buckets.clone()).unwrap_or_else(|| a.plan.with_extension("buckets"));
    let buckets = std::path::absolute(&buckets).map_err(io(&buckets))?;
    let size = (a.tile_size.map(JobSize::Side))
        .or(a.memory.map(JobSize::Memory))
        .ok_or_else(|| colorsmooth::Error::OverBudget {
            message: "give --tile-size or --memory".into(),
        })?;
    let parent = folder_of(&buckets);
    remove_dead_leftovers(&parent);
    let name = buckets.file_name().unwrap_or_default().to_string_lossy();
    let staging = parent.join(format!(".{name}.partial-{}", run_tag()));
    let bar = progress_bar(0, "scanning");
    let planned = create_scratch(&staging)
        .and_then(|()| {
            colorsmooth::plan_jobs(&input, &options, size, &staging, &pass_progress(&bar, None))
        })
        .and_then(|mut plan| {
            match plan.is_bucketed() {
                true => {
                    move_scratch(&buckets)?;
                    plan.move_buckets(&buckets);
                }
                false => remove_scratch(),
            }
            // The buckets are the plan's once the plan is in place.
            write_atomically_then(&a.plan, plan.to_json().as_bytes(), keep_scratch)?;
            Ok(plan)
        });
    bar.finish_and_clear();
    remove_scratch();
    let plan = planned?;
    let where_buckets = (plan.buckets.as_ref())
        .map(|b| format!(", buckets in {}", b.display()))
        .unwrap_or_default();
    println!(
        "{}: {} jobs of side {} (halo {}){where_buckets} -> {}",
        a.input.display(),
        plan.jobs.len(),
        plan.tile_size,
        plan.halo,
        a.plan.display()
    );
    Ok(())
}

fn run(a: &RunArgs) -> Result<()> {
    let plan = Plan::read(&a.plan)?;
    let tile = colorsmooth::run_job(&plan, a.job)?;
    std::fs::create_dir_all(&a.dir).map_err(colorsmooth::Error::io(&a.dir))?;
    write_atomically(
        &a.dir.join(job_file_name(a.job)),
        &job_file_bytes(&plan, a.job, &tile),
    )?;
    let job = &plan.jobs[a.job];
    println!(
        "job {} of {}: tile {:?}, {} points ({} with the halo), {} smoothed",
        a.job,
        plan.jobs.len(),
        job.key,
        tile.indices.len(),
        job.members,
        tile.smoothed.iter().filter(|&&s| s).count()
    );
    Ok(())
}

fn merge(a: &MergeArgs) -> Result<()> {
    let plan = Plan::read(&a.plan)?;
    let bar = progress_bar(0, "writing");
    let progress = pass_progress(&bar, None);
    // A bucketed plan's colors are gathered in a folder beside the output.
    let scratch = folder_of(&a.output).join(format!(".colorsmooth-merge-{}", run_tag()));
    let mut merged = None;
    let written = write_file_atomically(&a.output, |out| {
        create_scratch(&scratch)?;
        let folder = Folder(scratch.clone());
        merged = Some(colorsmooth::merge_jobs(
            &plan, &a.dir, out, a.format, &folder, &progress,
        )?);
        Ok(())
    });
    remove_scratch();
    bar.finish_and_clear();
    written?;
    if let Some(merged) = merged {
        println!(
            "{} jobs merged: {} of {} points smoothed -> {}",
            plan.jobs.len(),
            merged.smoothed,
            plan.points,
            a.output.display()
        );
    }
    Ok(())
}

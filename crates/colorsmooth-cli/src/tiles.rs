//! `colorsmooth tiles plan | run | merge`: the core's jobs
//! (`colorsmooth::plan_jobs`, `run_job`, `merge_jobs`) as commands, each
//! file written atomically.

use std::path::{Path, PathBuf};

use colorsmooth::{JobSize, Plan, Result, SurveyPlan, job_file_bytes, job_file_name};

use crate::args::{OptionArgs, parse_bytes, parse_name};
use crate::files::{
    create_scratch, folder_of, keep_scratch, move_scratch, remove_dead_leftovers, remove_scratch,
    run_tag, write_atomically, write_atomically_then, write_with_merge_scratch,
};
use crate::progress::{pass_progress, progress_bar};

#[derive(clap::Subcommand)]
pub(crate) enum TilesCommand {
    /// Plan the jobs: the tiles of side T over IN, as JSON; over several
    /// LAS-family files, a survey's jobs (SPEC §11: one cloud), from their
    /// headers alone.
    Plan(PlanArgs),
    /// A survey's job per file: its scan and its points into its tiles'
    /// buckets (WORK/file-K.json, the bucket parts).
    Bucket(BucketArgs),
    /// Smooth job K of a plan; its points' new colors into DIR/tile-K.bin
    /// (a survey's tile K, after its files' bucket jobs: into its work folder).
    Run(RunArgs),
    /// Write the output from every job's colors (the single run's bytes).
    Merge(MergeArgs),
    /// A survey's job per file, after the tiles that own its points:
    /// file K written to OUT with their colors (a whole-file run's bytes).
    Write(WriteArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct PlanArgs {
    /// IN… PLAN: the input cloud (PLY, LAS/LAZ/COPC or PCD), or several
    /// LAS/LAZ/COPC files (a survey), and the plan to write (JSON).
    #[arg(required = true, num_args = 2.., value_name = "IN… PLAN")]
    paths: Vec<PathBuf>,
    /// Side of the square tiles in x and y, in the file's unit.
    #[arg(long, required_unless_present = "memory", conflicts_with = "memory")]
    tile_size: Option<f64>,
    /// Instead of a side: the largest tiles a job smooths within this much
    /// memory (e.g. 2GiB), as `smooth --memory` chooses them (inputs that
    /// stream).
    #[arg(long, value_parser = parse_bytes)]
    memory: Option<u64>,
    /// Where the buckets of an input that streams go (LAS/LAZ/COPC, binary
    /// PLY or PCD; one per job, read by `run`), and a survey's jobs' files
    /// [default: PLAN.buckets beside the plan]; every machine must see it
    /// at the same path.
    #[arg(long)]
    buckets: Option<PathBuf>,
    /// A survey: take files whose coordinate systems differ as they are.
    #[arg(long)]
    any_crs: bool,
    /// Plan a survey's jobs even for one file (more than one input always is).
    #[arg(long)]
    survey: bool,
    /// A survey: leave files without colors out (listed in the plan to be
    /// copied unchanged) instead of refusing them.
    #[arg(long)]
    skip_colorless: bool,
    #[command(flatten)]
    options: OptionArgs,
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// The plan (JSON).
    plan: PathBuf,
    /// The job, 0 ≤ K < the plan's job count (a survey's: its tiles').
    job: usize,
    /// Where the job writes tile-K.bin (shared by every job) [a survey:
    /// its work folder, and no other].
    dir: Option<PathBuf>,
}

#[derive(clap::Args)]
pub(crate) struct BucketArgs {
    /// The survey's plan (JSON).
    plan: PathBuf,
    /// The file, 0 ≤ K < the plan's file count.
    file: usize,
}

#[derive(clap::Args)]
pub(crate) struct WriteArgs {
    /// The survey's plan (JSON).
    plan: PathBuf,
    /// The file, 0 ≤ K < the plan's file count.
    file: usize,
    /// The smoothed file, in the input's format.
    output: PathBuf,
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
        TilesCommand::Plan(a) if a.paths.len() > 2 || a.survey => plan_survey(a),
        TilesCommand::Plan(a) => plan(a),
        TilesCommand::Bucket(a) => bucket(a),
        TilesCommand::Run(a) => run_any(a),
        TilesCommand::Merge(a) => merge(a),
        TilesCommand::Write(a) => write_survey_file(a),
    }
}

/// `tiles plan`: the buckets are written into a temporary folder beside
/// their folder, renamed into place (over an older plan's) once all are
/// written; an error or a signal removes them.
fn plan(a: &PlanArgs) -> Result<()> {
    let options = a.options.options()?;
    let io = colorsmooth::Error::io;
    let (input, plan_path) = (&a.paths[0], &a.paths[1]);
    let input = std::path::absolute(input).map_err(io(input))?;
    let buckets = work_folder(a, plan_path)?;
    let size = job_size(a)?;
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
            write_atomically_then(plan_path, plan.to_json().as_bytes(), keep_scratch)?;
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
        a.paths[0].display(),
        plan.jobs.len(),
        plan.tile_size,
        plan.halo,
        plan_path.display()
    );
    Ok(())
}

/// The folder of a plan's buckets (`--buckets`, or PLAN.buckets), absolute.
fn work_folder(a: &PlanArgs, plan: &Path) -> Result<PathBuf> {
    let folder = (a.buckets.clone()).unwrap_or_else(|| plan.with_extension("buckets"));
    std::path::absolute(&folder).map_err(colorsmooth::Error::io(&folder))
}

fn job_size(a: &PlanArgs) -> Result<JobSize> {
    (a.tile_size.map(JobSize::Side))
        .or(a.memory.map(JobSize::Memory))
        .ok_or_else(|| colorsmooth::Error::OverBudget {
            message: "give --tile-size or --memory".into(),
        })
}

/// `tiles run`: a survey's tile job or a single file's job, as the plan
/// (read once) says.
fn run_any(a: &RunArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.plan).map_err(colorsmooth::Error::io(&a.plan))?;
    let at = a.plan.display().to_string();
    let value: Option<serde_json::Value> = serde_json::from_str(&text).ok();
    match value.is_some_and(|v| v["format"] == colorsmooth::SURVEY_FORMAT) {
        true => run_survey_tile(a, SurveyPlan::parse(&text, &at)?),
        false => run(a, Plan::parse(&text, &at)?),
    }
}

/// `tiles plan IN… PLAN`: a survey's plan, from the files' headers; its
/// work folder made (its old files left: each job's are bound to its plan).
fn plan_survey(a: &PlanArgs) -> Result<()> {
    let options = a.options.options()?;
    let io = colorsmooth::Error::io;
    let (inputs, plan_path) = a.paths.split_at(a.paths.len() - 1);
    let plan_path = &plan_path[0];
    let inputs = (inputs.iter())
        .map(|p| std::path::absolute(p).map_err(io(p)))
        .collect::<Result<Vec<_>>>()?;
    let work = work_folder(a, plan_path)?;
    let plan = colorsmooth::plan_survey(
        &inputs,
        &options,
        job_size(a)?,
        &work,
        a.any_crs,
        a.skip_colorless,
    )?;
    std::fs::create_dir_all(&work).map_err(io(&work))?;
    write_atomically(plan_path, plan.to_json().as_bytes())?;
    println!(
        "{} files, {} points: {} tile jobs of side {} (halo {}), work in {} -> {}",
        plan.files.len(),
        plan.points,
        plan.tiles.len(),
        plan.tile_size,
        plan.halo,
        work.display(),
        plan_path.display()
    );
    Ok(())
}

fn bucket(a: &BucketArgs) -> Result<()> {
    let plan = SurveyPlan::read(&a.plan)?;
    let bar = progress_bar(0, "bucketing");
    let done = colorsmooth::bucket_survey_file(&plan, a.file, &pass_progress(&bar, None));
    bar.finish_and_clear();
    let done = done?;
    let text = serde_json::to_string(&done).unwrap_or_default();
    write_atomically(
        &plan.work.join(SurveyPlan::bucketed_name(a.file)),
        text.as_bytes(),
    )?;
    println!(
        "file {} of {}: {} valid points into {} tiles' buckets, colors {}",
        a.file,
        plan.files.len(),
        done.counts.valid(),
        plan.files[a.file].buckets.len(),
        done.color_levels
    );
    Ok(())
}

fn run_survey_tile(a: &RunArgs, plan: SurveyPlan) -> Result<()> {
    if let Some(dir) = a
        .dir
        .as_ref()
        .filter(|d| d.canonicalize().ok() != plan.work.canonicalize().ok())
    {
        return Err(colorsmooth::Error::Io {
            path: dir.display().to_string(),
            message: format!(
                "a survey's tiles write into its work folder {}, not elsewhere",
                plan.work.display()
            ),
        });
    }
    let tile = colorsmooth::run_survey_tile(&plan, a.job)?;
    write_atomically(
        &plan.work.join(SurveyPlan::tile_name(a.job)),
        &colorsmooth::survey_tile_bytes(&plan, a.job, &tile),
    )?;
    println!(
        "tile {} of {}: {:?}, {} own points, {} smoothed",
        a.job,
        plan.tiles.len(),
        plan.tiles[a.job].key,
        tile.indices.len(),
        tile.smoothed.iter().filter(|&&s| s).count()
    );
    Ok(())
}

fn write_survey_file(a: &WriteArgs) -> Result<()> {
    let plan = SurveyPlan::read(&a.plan)?;
    let bar = progress_bar(0, "writing");
    let progress = pass_progress(&bar, None);
    let merged = write_with_merge_scratch(&a.output, |out, scratch| {
        colorsmooth::write_survey_file(&plan, a.file, out, scratch, &progress)
    });
    bar.finish_and_clear();
    println!(
        "file {} of {}: {} points smoothed -> {}",
        a.file,
        plan.files.len(),
        merged?.smoothed,
        a.output.display()
    );
    Ok(())
}

fn run(a: &RunArgs, plan: Plan) -> Result<()> {
    let dir = (a.dir.as_ref()).ok_or_else(|| colorsmooth::Error::Io {
        path: a.plan.display().to_string(),
        message: "give DIR, where the job writes its colors".into(),
    })?;
    let tile = colorsmooth::run_job(&plan, a.job)?;
    std::fs::create_dir_all(dir).map_err(colorsmooth::Error::io(dir))?;
    write_atomically(
        &dir.join(job_file_name(a.job)),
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
    let merged = write_with_merge_scratch(&a.output, |out, scratch| {
        colorsmooth::merge_jobs(&plan, &a.dir, out, a.format, scratch, &progress)
    });
    bar.finish_and_clear();
    println!(
        "{} jobs merged: {} of {} points smoothed -> {}",
        plan.jobs.len(),
        merged?.smoothed,
        plan.points,
        a.output.display()
    );
    Ok(())
}

//! `colorsmooth smooth`: the whole run, in tiles, or within a memory
//! budget (streamed, never holding the file).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

use colorsmooth::{
    CloudFile, Encoding, Folder, IndexKind, Means, MemoryBudget, Region, RegionFile, Result,
    SmoothOptions, Smoother, WideLevels,
};
use serde_json::json;

use crate::args::{OptionArgs, RunArgs, parse_bytes, parse_index, parse_name};
use crate::commands::finite_or_null;
use crate::files::{
    allow_open_files, create_scratch, folder_of, remove_scratch, tiles_scratch, write_atomically,
    write_file_atomically, write_files_atomically,
};
use crate::progress::{PassClock, pass_progress, progress_bar};
use crate::report::{Finished, Invocation, ms, note_few_neighbours, report_smoothing};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct SmoothArgs {
    /// INPUT OUTPUT: the input cloud (PLY, LAS/LAZ/COPC or PCD, recognised
    /// from its first bytes) and the output, in the input's format with
    /// everything else it held. With --out-dir, every path is an input.
    #[arg(required = true, num_args = 1.., value_name = "INPUT… [OUTPUT]")]
    pub(crate) paths: Vec<PathBuf>,
    /// Smooth every input as one cloud (SPEC §11: the tiles of one survey,
    /// halos across their borders) and write each into this folder under
    /// its own name, in its own format, with a VPC (index.vpc) of the
    /// LAS-family outputs; made if missing. Streamed in tiles within
    /// --memory [default: 4GiB].
    #[arg(long, conflicts_with_all = ["region", "format", "reference"])]
    pub(crate) out_dir: Option<PathBuf>,
    /// With --out-dir: take files whose coordinate systems differ (or that
    /// name none beside others that do) as they are, instead of refusing them.
    #[arg(long, requires = "out_dir")]
    pub(crate) any_crs: bool,
    /// With --out-dir: copy files without colors into the folder unchanged
    /// and smooth the others, instead of refusing them.
    #[arg(long, requires = "out_dir")]
    pub(crate) skip_colorless: bool,
    #[command(flatten)]
    pub(crate) options: OptionArgs,
    #[command(flatten)]
    pub(crate) run: RunArgs,
    /// Output encoding within the input's format [default: the input's]: PLY ascii |
    /// binary_little_endian | binary_big_endian; PCD ascii | binary | binary_compressed; LAS las; LAZ laz.
    #[arg(long, value_parser = parse_name::<Encoding>)]
    pub(crate) format: Option<Encoding>,
    /// Neighbourhood index: grid | kdtree.
    #[arg(long, default_value = "grid", value_parser = parse_index)]
    pub(crate) index: IndexKind,
    /// Smooth tile by tile, square tiles of this side in x and y (the file's
    /// unit) with a halo (SPEC §10): the same output for every method but
    /// batch, whose answer depends on the side.
    #[arg(long)]
    pub(crate) tile_size: Option<f64>,
    /// Stream a LAS/LAZ/COPC, binary PLY or binary PCD file in tiles within
    /// this much memory (e.g. 2GiB, 512MB): four passes over the input,
    /// never holding it (SPEC §10).
    /// With --tile-size, tiles of that side.
    #[arg(long, value_parser = parse_bytes, conflicts_with = "format")]
    pub(crate) memory: Option<u64>,
    /// Where a run within --memory (or over a set of files) keeps its tile
    /// buckets [default: the output's folder].
    #[arg(long)]
    pub(crate) temp_dir: Option<PathBuf>,
    /// With --memory: score the input and the output against this file of
    /// the same points (UQI, MSE, PSNR over every point valid in both).
    #[arg(long, requires = "memory")]
    pub(crate) reference: Option<PathBuf>,
    /// Smooth and write only the points in this box of the file's
    /// coordinates, minx,miny,minz,maxx,maxy,maxz (its faces included;
    /// SPEC §11), each with the whole run's colors: a LAS, LAZ or COPC input
    /// (a COPC reads only the nodes near the box), written as a plain LAS
    /// or LAZ with every other dimension and VLR. batch is refused.
    #[arg(long, value_parser = parse_region, allow_hyphen_values = true, conflicts_with_all = ["memory", "tile_size", "format"])]
    pub(crate) region: Option<Region>,
    /// With --region: how the input's 16-bit colors hold levels (8-bit,
    /// x256 or x257), e.g. as a run over the whole file decided it
    /// [default: a COPC's from the points read, region and halo; any other
    /// file's from all of its points, as the whole run decides].
    #[arg(long, requires = "region", value_parser = parse_name::<WideLevels>)]
    pub(crate) color_convention: Option<WideLevels>,
}

fn parse_region(text: &str) -> std::result::Result<Region, String> {
    Region::parse(text).map_err(|e| e.to_string())
}

/// The memory a set of files is smoothed within when --memory is not given.
const SET_MEMORY: u64 = 4 << 30;

impl SmoothArgs {
    /// The input of a run over one file.
    fn input(&self) -> &Path {
        &self.paths[0]
    }

    /// The output of a run over one file.
    fn output(&self) -> &Path {
        &self.paths[self.paths.len() - 1]
    }

    fn invocation(&self) -> Invocation<'_> {
        Invocation {
            input: self.input(),
            output: self.output(),
            json: self.run.json,
            tile_size: self.tile_size,
            index: self.index,
        }
    }
}

pub(crate) fn smooth(a: &SmoothArgs) -> Result<()> {
    let started = Instant::now();
    let options = a.options.options()?; // before reading: bad parameters never wait on I/O
    if let Some(dir) = &a.out_dir {
        return smooth_set(a, &options, dir, started);
    }
    if a.temp_dir.is_some() && a.memory.is_none() {
        return Err(colorsmooth::Error::InvalidParameter {
            name: "temp-dir",
            value: format!("{:?}", a.temp_dir),
            reason: "is where a run within --memory or over a set of files (--out-dir) keeps its buckets: give --memory",
        });
    }
    if a.paths.len() != 2 {
        return Err(colorsmooth::Error::InvalidParameter {
            name: "paths",
            value: format!("{} paths", a.paths.len()),
            reason: "give INPUT OUTPUT, or INPUT… --out-dir DIR for a set of files",
        });
    }
    if let Some(budget) = a.memory {
        return smooth_within(a, &options, budget, started);
    }
    if let Some(region) = &a.region {
        return smooth_region(a, &options, region, started);
    }
    let mut file = CloudFile::read(a.input())?;
    let read_ms = ms(started);
    let cloud = file.cloud();
    let bar = progress_bar(cloud.len(), "smoothing");
    let done = |n: usize| bar.inc(n as u64);
    let out = match a.tile_size {
        Some(side) => colorsmooth::smooth_in_tiles(cloud, &options, side, &done)?,
        None => {
            let smoother =
                Smoother::with_index(&cloud.positions, &cloud.colors, options.clone(), a.index)?;
            smoother.run(0..cloud.len(), &done)
        }
    };
    bar.finish_and_clear();
    let write_started = Instant::now();
    file.set_colors(&out.colors, &out.smoothed)?;
    let format = a.format.unwrap_or(file.encoding());
    write_atomically(a.output(), &file.to_bytes(Some(format))?)?;
    let mut means = Means::default();
    means.add(&out.smoothed, &out.radius, &out.entropy);
    report_smoothing(
        &options,
        &Finished {
            asked: a.invocation(),
            stats: &out.stats,
            mean_radius: means.radius(),
            mean_entropy: means.entropy(),
            read_ms: Some(read_ms),
            write_ms: Some(ms(write_started)),
            format,
            started,
            budget: None,
            positions: Some(&file.cloud().positions),
            proposed_radius: None,
        },
    );
    Ok(())
}

/// `smooth --memory SIZE`: the run within a budget, its temporary folder
/// and output kept safe — both removed on an error or Ctrl-C, the output
/// renamed into place only once it is complete.
fn smooth_within(
    a: &SmoothArgs,
    options: &SmoothOptions,
    bytes: u64,
    started: Instant,
) -> Result<()> {
    let scratch = tiles_scratch(&(a.temp_dir.clone()).unwrap_or_else(|| folder_of(a.output())));
    let bar = progress_bar(0, "scanning");
    let clock = PassClock::new();
    let progress = pass_progress(&bar, Some(&clock));
    let mut report = None;
    let budget = MemoryBudget::new(bytes, a.tile_size);
    // The output is opened first: a missing folder is refused as the
    // whole run refuses it, not made by the scratch folder's creation.
    let written = write_file_atomically(a.output(), |out| {
        create_scratch(&scratch)?;
        let reference = (a.reference.as_deref())
            .map(colorsmooth::io::Input::open)
            .transpose()?;
        report = Some(colorsmooth::smooth_within_budget(
            colorsmooth::io::Input::open(a.input())?,
            out,
            options,
            &budget,
            &Folder(scratch.clone()),
            reference,
            &progress,
        )?);
        Ok(())
    });
    bar.finish_and_clear();
    remove_scratch();
    written?;
    let Some(report) = report else {
        return Ok(());
    };
    let quality = |q: &colorsmooth::Quality| json!({"uqi": q.uqi, "bands": q.bands, "mse": q.mse, "psnr": finite_or_null(q.psnr), "n": q.n});
    if let (Some(path), Some(scores), false) = (&a.reference, &report.against_reference, a.run.json)
    {
        for (what, q) in [("input", scores.input), ("output", scores.output)] {
            println!(
                "{what} against {}: UQI {:.6}  MSE {:.4}  PSNR {:.3} dB  over {} points",
                path.display(),
                q.uqi,
                q.mse,
                q.psnr,
                q.n
            );
        }
    }
    report_smoothing(
        options,
        &Finished {
            asked: a.invocation(),
            stats: &report.stats,
            mean_radius: report.mean_radius,
            mean_entropy: report.mean_entropy,
            read_ms: None,
            write_ms: None,
            format: report.encoding,
            started,
            budget: Some(json!({
                "budget_bytes": bytes,
                "tile_size": report.tile_size,
                "tiles": report.tiles,
                "bucketing_passes": report.groups,
                "largest_tile_points": report.largest_tile,
                "planned_peak_bytes": report.planned_bytes,
                "temp_disk_bytes": report.temp_bytes,
                "planned_temp_disk_bytes": report.planned_temp_bytes,
                "estimated_neighbours": report.estimated_neighbours,
                "proposed_radius": report.proposed_radius,
                "against_input": report.quality.as_ref().map(quality),
                "against_reference": report.against_reference.as_ref().map(|r| json!({"input": quality(&r.input), "output": quality(&r.output)})),
                "passes_ms": clock.durations_ms(),
                "total_ms": ms(started),
            })),
            positions: None,
            proposed_radius: report.proposed_radius,
        },
    );
    Ok(())
}

/// `smooth IN… --out-dir DIR`: the files smoothed as one cloud (SPEC §11),
/// each written into `dir` under its own name — all renamed into place
/// together once every one is written — with a VPC of them.
fn smooth_set(a: &SmoothArgs, options: &SmoothOptions, dir: &Path, started: Instant) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(colorsmooth::Error::io(dir))?;
    let every_output = set_outputs(&a.paths, dir)?;
    // Which files are smoothed (the rest copied unchanged), in order.
    let (mut paths, mut outputs, mut copied) = (Vec::new(), Vec::new(), Vec::new());
    let mut smoothed_here = Vec::new();
    for (input, output) in a.paths.iter().zip(&every_output) {
        let colored = colorsmooth::io::stream::PointStream::has_colors(
            &colorsmooth::io::Input::open(input)?,
        )?;
        smoothed_here.push(colored);
        match (colored, a.skip_colorless) {
            (true, _) => {
                paths.push(input.clone());
                outputs.push(output.clone());
            }
            (false, true) => copied.push((input, output)),
            (false, false) => {
                return Err(colorsmooth::Error::NotOneSet {
                    message: format!(
                        "{} has no colors to smooth: leave it out, or copy it unchanged beside the others with --skip-colorless",
                        input.display()
                    ),
                });
            }
        }
    }
    if paths.is_empty() {
        return Err(colorsmooth::Error::NotOneSet {
            message: "none of the files has colors to smooth".into(),
        });
    }
    // Every input and output open at once, beside the buckets and the rest.
    allow_open_files(2 * a.paths.len() as u64 + colorsmooth::OPEN_BUCKETS as u64 + 64);
    let scratch = tiles_scratch(&(a.temp_dir.clone()).unwrap_or_else(|| dir.to_path_buf()));
    let bar = progress_bar(0, "scanning");
    let clock = PassClock::new();
    let progress = pass_progress(&bar, Some(&clock));
    let bytes = a.memory.unwrap_or(SET_MEMORY);
    let budget = MemoryBudget::new(bytes, a.tile_size);
    let mut report = None;
    // The copies are renamed into place with the smoothed files, or none is.
    let written = write_files_atomically(&every_output, |files| {
        create_scratch(&scratch)?;
        let inputs = (paths.iter())
            .map(|p| colorsmooth::io::Input::open(p))
            .collect::<Result<Vec<_>>>()?;
        let mut sinks: Vec<&mut dyn colorsmooth::io::Sink> = Vec::new();
        for ((file, input), &smoothed) in files.iter_mut().zip(&a.paths).zip(&smoothed_here) {
            if smoothed {
                sinks.push(file);
                continue;
            }
            let mut source = std::fs::File::open(input).map_err(colorsmooth::Error::io(input))?;
            std::io::copy(&mut source, file).map_err(colorsmooth::Error::io(input))?;
        }
        report = Some(colorsmooth::smooth_set_within_budget(
            inputs,
            &mut sinks,
            a.any_crs,
            options,
            &budget,
            &Folder(scratch.clone()),
            &progress,
        )?);
        Ok(())
    });
    bar.finish_and_clear();
    remove_scratch();
    written?;
    let Some(report) = report else {
        return Ok(());
    };
    let index = dir.join("index.vpc");
    let vpc = write_vpc(&index, &every_output)?.then_some(index);
    note_few_neighbours(options, &report.stats, None, report.proposed_radius);
    let smoothed = report.stats.smoothed;
    let files: Vec<_> = (paths.iter().zip(&outputs).zip(&report.color_conventions))
        .map(|((input, output), convention)| {
            json!({"input": input.display().to_string(), "output": output.display().to_string(), "color_convention": convention.name()})
        })
        .collect();
    if a.run.json {
        let line = json!({
            "files": files,
            "copied_without_colors": copied.iter().map(|(i, _)| i.display().to_string()).collect::<Vec<_>>(),
            "out_dir": dir.display().to_string(),
            "vpc": vpc.as_ref().map(|p| p.display().to_string()),
            "parameters": options.to_json(),
            "points": report.stats.points,
            "valid": report.stats.valid,
            "smoothed": smoothed,
            "budget_bytes": bytes,
            "tile_size": report.tile_size,
            "tiles": report.tiles,
            "largest_tile_points": report.largest_tile,
            "planned_peak_bytes": report.planned_bytes,
            "temp_disk_bytes": report.temp_bytes,
            "mean_radius": report.mean_radius.map(finite_or_null),
            "estimated_neighbours": report.estimated_neighbours,
            "proposed_radius": report.proposed_radius,
            "passes_ms": clock.durations_ms(),
            "total_ms": ms(started),
        });
        println!("{line}");
    } else {
        println!(
            "{} files smoothed as one cloud: {} points, {smoothed} smoothed, in {} tile{} of side {}; wrote them to {}{}{} in {:.1} s",
            outputs.len(),
            report.stats.points,
            report.tiles,
            if report.tiles == 1 { "" } else { "s" },
            report.tile_size,
            dir.display(),
            vpc.map(|p| format!(" with {}", p.display()))
                .unwrap_or_default(),
            match copied.len() {
                0 => String::new(),
                n => format!(" ({n} without colors copied unchanged)"),
            },
            ms(started) / 1e3
        );
    }
    Ok(())
}

/// Where each of `inputs` is written in `dir`: under its own name, two
/// inputs of one name and an output over its own input refused.
fn set_outputs(inputs: &[PathBuf], dir: &Path) -> Result<Vec<PathBuf>> {
    let mut outputs: Vec<PathBuf> = Vec::new();
    for input in inputs {
        let name = input.file_name().ok_or_else(|| {
            colorsmooth::Error::io(input)(std::io::Error::other("not a file name"))
        })?;
        let output = dir.join(name);
        if let Some(k) = outputs.iter().position(|o| o == &output) {
            return Err(colorsmooth::Error::NotOneSet {
                message: format!(
                    "{} and {} would both be written to {}: give files of different names",
                    inputs[k].display(),
                    input.display(),
                    output.display()
                ),
            });
        }
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same(input, &output) {
            return Err(colorsmooth::Error::NotOneSet {
                message: format!(
                    "{} would be written over itself: give an --out-dir other than its folder",
                    input.display()
                ),
            });
        }
        outputs.push(output);
    }
    Ok(outputs)
}

/// `colorsmooth vpc OUT.vpc FILE…`: a virtual point cloud of LAS-family
/// files, from their headers (what a survey's driver writes beside its
/// outputs).
#[derive(clap::Args)]
pub(crate) struct VpcArgs {
    /// The VPC to write (JSON: a STAC ItemCollection, as PDAL wrench and QGIS read it).
    vpc: PathBuf,
    /// The LAS, LAZ or COPC files it indexes (named relative to it when beside it).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub(crate) fn vpc(a: &VpcArgs) -> Result<()> {
    if !write_vpc(&a.vpc, &a.files)? {
        return Err(colorsmooth::Error::NotOneSet {
            message: "a VPC indexes LAS, LAZ and COPC files; some of the files are not".into(),
        });
    }
    println!("{} files -> {}", a.files.len(), a.vpc.display());
    Ok(())
}

/// Writes the VPC `vpc` over `files` when every one is a LAS-family file
/// (a VPC indexes those): whether it did. A file beside the VPC is named
/// `./NAME`, another by its absolute path.
fn write_vpc(vpc: &Path, files: &[PathBuf]) -> Result<bool> {
    let las = |path: &PathBuf| {
        let mut magic = [0u8; 4];
        let read = std::fs::File::open(path).and_then(|mut f| f.read_exact(&mut magic));
        read.is_ok() && &magic == b"LASF"
    };
    if !files.iter().all(las) {
        return Ok(false);
    }
    let inputs = (files.iter())
        .map(|p| colorsmooth::io::Input::open(p))
        .collect::<Result<Vec<_>>>()?;
    let here = std::path::absolute(folder_of(vpc)).map_err(colorsmooth::Error::io(vpc))?;
    let mut named = Vec::new();
    for (path, input) in files.iter().zip(&inputs) {
        let path = std::path::absolute(path).map_err(colorsmooth::Error::io(path))?;
        let href = match (path.parent(), path.file_name()) {
            (Some(parent), Some(name)) if parent == here => format!("./{}", name.to_string_lossy()),
            _ => path.display().to_string(),
        };
        named.push((href, input));
    }
    let text = colorsmooth::io::las::virtual_point_cloud(&named)?;
    write_atomically(vpc, text.as_bytes())?;
    Ok(true)
}

/// `smooth --region BOX`: the region's points with the whole run's colors
/// (SPEC §11), written as a file of their own.
fn smooth_region(
    a: &SmoothArgs,
    options: &SmoothOptions,
    region: &Region,
    started: Instant,
) -> Result<()> {
    let file = RegionFile::open(colorsmooth::io::Input::open(a.input())?)?;
    let points = file.smooth(region, options, a.color_convention)?;
    if points.indices.is_empty() {
        let bounds = file.bounds();
        return Err(colorsmooth::Error::InvalidParameter {
            name: "region",
            value: format!(
                "from {:?} to {:?} (the header's bounds are {:?} to {:?})",
                region.min, region.max, bounds.min, bounds.max
            ),
            reason: "holds none of the file's points",
        });
    }
    write_file_atomically(a.output(), |out| file.write(&points, out))?;
    let smoothed = points.smoothed.iter().filter(|&&s| s).count();
    let nodes = points.read.copc_nodes;
    if a.run.json {
        let report = json!({
            "input": a.input().display().to_string(),
            "output": a.output().display().to_string(),
            "parameters": options.to_json(),
            "region": {"min": region.min, "max": region.max},
            "points": points.indices.len(),
            "halo_points": points.halo_points,
            "smoothed": smoothed,
            "color_convention": points.convention.name(),
            "copc_nodes_read": nodes.map(|n| n.0),
            "copc_nodes": nodes.map(|n| n.1),
            "point_bytes_read": points.read.point_bytes,
            "total_ms": ms(started),
        });
        println!("{report}");
    } else {
        let read = match nodes {
            Some((read, all)) => format!("{read} of {all} COPC nodes read"),
            None => "the whole file read".to_string(),
        };
        println!(
            "region: {} points smoothed with {} halo points ({smoothed} smoothed); {read} ({} bytes of point data); colors {}; wrote {} in {:.0} ms",
            points.indices.len(),
            points.halo_points,
            points.read.point_bytes,
            points.convention.name(),
            a.output().display(),
            ms(started)
        );
    }
    Ok(())
}

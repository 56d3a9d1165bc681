#![cfg(not(target_arch = "wasm32"))]
//! The command-line tool end to end: exit codes, JSON keys, atomic outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_colorsmooth"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("colorsmooth-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn scene_noise_smooth_uqi_pipeline() {
    let (clean, noisy, smoothed) = (tmp("clean.ply"), tmp("noisy.ply"), tmp("smooth.ply"));
    assert!(
        run(&[
            "scene",
            s(&clean),
            "--name",
            "office",
            "--width",
            "160",
            "--height",
            "120"
        ])
        .status
        .success()
    );
    let noise = json(&run(&[
        "noise",
        s(&clean),
        s(&noisy),
        "--kind",
        "gaussian",
        "--sigma",
        "10",
        "--json",
    ]));
    assert!(noise["changed"].as_u64().unwrap() > 18000);
    let report = json(&run(&[
        "smooth",
        s(&noisy),
        s(&smoothed),
        "--filter",
        "gaussian",
        "--method",
        "original",
        "--radius",
        "0.03",
        "--json",
    ]));
    assert_eq!(report["parameters"]["filter"], "gaussian");
    assert_eq!(report["parameters"]["sigma_s"], serde_json::Value::Null);
    assert_eq!(report["counts"]["points"], 19200);
    assert_eq!(report["counts"]["smoothed"], report["counts"]["valid"]);
    assert!(report["timings_ms"]["filter"].as_f64().unwrap() >= 0.0);
    let before = json(&run(&["uqi", s(&clean), s(&noisy), "--json"]));
    let after = json(&run(&["uqi", s(&clean), s(&smoothed), "--json"]));
    assert_eq!(before["bands"].as_array().unwrap().len(), 3);
    assert!(
        after["uqi"].as_f64().unwrap() > before["uqi"].as_f64().unwrap(),
        "{before} {after}"
    );
    assert!(after["psnr"].as_f64().unwrap() > before["psnr"].as_f64().unwrap());
    let same = json(&run(&["uqi", s(&clean), s(&clean), "--json"]));
    assert_eq!(
        (same["uqi"].as_f64(), same["psnr"].is_null()),
        (Some(1.0), true)
    );
    // Streamed, scored against the clean file over every point: uqi's figures.
    let streamed = tmp("streamed.ply");
    let report = json(&run(&[
        "smooth",
        s(&noisy),
        s(&streamed),
        "--filter",
        "gaussian",
        "--radius",
        "0.03",
        "--memory",
        "64MiB",
        "--reference",
        s(&clean),
        "--json",
    ]));
    let scored = &report["memory"]["against_reference"];
    for (which, file) in [("input", &noisy), ("output", &streamed)] {
        let whole = json(&run(&["uqi", s(&clean), s(file), "--json"]));
        assert_eq!(scored[which]["n"], whole["n"], "{which}");
        assert_eq!(scored[which]["mse"], whole["mse"], "{which}");
        let gap = scored[which]["uqi"].as_f64().unwrap() - whole["uqi"].as_f64().unwrap();
        assert!(gap.abs() < 1e-12, "{which}: {scored} against {whole}");
    }
    let text = run(&[
        "smooth",
        s(&noisy),
        s(&streamed),
        "--memory",
        "64MiB",
        "--reference",
        s(&clean),
    ]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains(&format!("output against {}: UQI ", clean.display())),
        "{text}"
    );
    let windowed = |other: &Path| json(&run(&["uqi", s(&clean), s(other), "--windowed", "--json"]));
    let (before, after, same) = (windowed(&noisy), windowed(&smoothed), windowed(&clean));
    assert_eq!(same["uqi_windowed"].as_f64(), Some(1.0));
    // The windows that miss the desk's IR shadow, of the 153 × 113 on the grid.
    let windows = same["windows"].as_u64().unwrap();
    assert!((15_000..153 * 113).contains(&windows), "{same}");
    assert!(
        after["uqi_windowed"].as_f64().unwrap() > before["uqi_windowed"].as_f64().unwrap(),
        "{before} {after}"
    );
    assert!(
        before["uqi_windowed"].as_f64().unwrap() < before["uqi"].as_f64().unwrap(),
        "uniform walls score near 0 in a window: {before}"
    );
    let entropy = json(&run(&["entropy", s(&noisy), "--radius", "0.05", "--json"]));
    assert_eq!(entropy["below"].as_array().unwrap().len(), 8);
    assert!(entropy["median"].as_f64().unwrap() > 0.0);
}

#[test]
fn threads_do_not_change_the_output_file() {
    let (clean, noisy, one, two) = (
        tmp("t-clean.ply"),
        tmp("t-noisy.ply"),
        tmp("t1.ply"),
        tmp("t2.ply"),
    );
    assert!(
        run(&["scene", s(&clean), "--width", "120", "--height", "90"])
            .status
            .success()
    );
    assert!(
        run(&[
            "noise",
            s(&clean),
            s(&noisy),
            "--kind",
            "salt-pepper",
            "--rho",
            "0.1"
        ])
        .status
        .success()
    );
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let o = run(&[
            "smooth",
            s(&noisy),
            s(out),
            "--filter",
            "bilateral",
            "--method",
            "batch",
            "--radius",
            "0.05",
            "--threads",
            threads,
        ]);
        assert!(o.status.success());
    }
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
}

#[test]
fn bad_input_exits_2_naming_the_problem_and_writes_nothing() {
    let (clean, out) = (tmp("e-clean.ply"), tmp("e-out.ply"));
    assert!(
        run(&["scene", s(&clean), "--width", "16", "--height", "12"])
            .status
            .success()
    );
    let cases: &[(&[&str], &str)] = &[
        (&["--radius", "-1"], "invalid parameter --radius = -1"),
        (&["--sigma-c", "0"], "invalid parameter --sigma-c = 0"),
        (&["--threshold", "9"], "invalid parameter --threshold = 9"),
        (&["--filter", "box"], "filter"),
        (&["--threads", "0"], "threads"),
    ];
    for (extra, word) in cases {
        let mut args = vec!["smooth", s(&clean), s(&out)];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(word),
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let broken = tmp("broken.ply");
    std::fs::write(
        &broken,
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
    )
    .unwrap();
    let o = run(&["smooth", s(&broken), s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("`y`"));
    assert!(!out.exists(), "no output after a failure");
    let unorganized = tmp("unorganized.ply");
    std::fs::write(
        &unorganized,
        b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n0 0 1 1 2 3\n0 1 1 4 5 6\n",
    )
    .unwrap();
    let o = run(&["uqi", s(&unorganized), s(&unorganized), "--windowed"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("organized"));
    let o = run(&["uqi", s(&clean), s(&tmp("missing.ply"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.ply"));
    let o = run(&[
        "noise",
        s(&clean),
        s(&out),
        "--kind",
        "salt-pepper",
        "--rho",
        "1.5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("rho"));
    let o = run(&["scene", s(&out), "--name", "moon"]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("kinect"),
        "lists the scenes"
    );
}

#[test]
fn format_conversion_keeps_the_cloud() {
    let (clean, ascii, back) = (tmp("f-clean.ply"), tmp("f-ascii.ply"), tmp("f-back.ply"));
    assert!(
        run(&[
            "scene",
            s(&clean),
            "--name",
            "room",
            "--width",
            "32",
            "--height",
            "24"
        ])
        .status
        .success()
    );
    let o = run(&[
        "smooth",
        s(&clean),
        s(&ascii),
        "--filter",
        "median",
        "--format",
        "ascii",
    ]);
    assert!(o.status.success());
    assert!(
        std::fs::read(&ascii)
            .unwrap()
            .starts_with(b"ply\nformat ascii 1.0\n")
    );
    let o = run(&["smooth", s(&clean), s(&back), "--filter", "median"]);
    assert!(o.status.success());
    let a = colorsmooth::ply::PlyFile::read(&ascii).unwrap();
    let b = colorsmooth::ply::PlyFile::read(&back).unwrap();
    assert_eq!(a.cloud().colors, b.cloud().colors);
    assert_eq!(a.cloud().grid.map(|g| (g.width, g.height)), Some((32, 24)));
}

#[test]
fn the_quick_experiment_writes_a_report_and_resumes() {
    let out = tmp("experiment");
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&["experiment", "--out", s(&out), "--quick"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let field = |line: &str, k: usize| line.split(',').nth(k).unwrap().to_string();
    let seed = |line: &str| field(line, 2);
    // The sweep at seed 1: 4 noises × (mean, gaussian, bilateral at σc 5, 1, 10, 20, median)
    // × 3 radii × (original + 3 methods × 6 thresholds).
    let sweep = lines.iter().filter(|l| seed(l) == "1").count();
    assert_eq!(sweep, 4 * 7 * 3 * (1 + 3 * 6));
    // Draws 2 and 3 re-run the same reported configurations, at least the
    // original with each paper filter at each radius per noise.
    let (two, three) = (
        lines.iter().filter(|l| seed(l) == "2").count(),
        lines.iter().filter(|l| seed(l) == "3").count(),
    );
    assert!(two >= 4 * 3 * 3 && two == three, "{two} {three}");
    // A robust fact: with Gaussian noise σ = 20 every filter at σc = 5 raises UQI over the noisy input at r = 0.03.
    let mut checked = 0;
    for line in lines.iter().filter(|l| {
        l.contains(",1,gaussian σ=20,")
            && field(l, 5) == "5"
            && field(l, 6) == "original"
            && field(l, 7) == "0.03"
    }) {
        let (uqi, noisy): (f64, f64) = (
            field(line, 9).parse().unwrap(),
            field(line, 13).parse().unwrap(),
        );
        assert!(uqi > noisy, "{line}");
        // The windowed UQI is there (an organized scene) and below the global one.
        let windowed: f64 = field(line, 10).parse().unwrap();
        assert!(windowed < uqi, "{line}");
        checked += 1;
    }
    assert_eq!(checked, 4);
    // Thresholds 0 smooth nothing for discrimination; t = 8 smooths every point.
    for line in lines.iter().filter(|l| field(l, 6) == "discrimination") {
        let smoothed: f64 = field(line, 12).parse().unwrap();
        match field(line, 8).as_str() {
            "0" => assert_eq!(smoothed, 0.0, "{line}"),
            "8" => assert!(smoothed > 0.99, "{line}"),
            _ => {}
        }
    }
    // Timings: five runs of each, the naive variation among them, each beside its original.
    let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
    let timed: Vec<&str> = timings.lines().skip(1).collect();
    assert!(timed.iter().any(|l| l.contains(",naive,4,")), "{timings}");
    assert!(
        timed
            .iter()
            .all(|l| field(l, 12).parse::<f64>().unwrap() > 0.0)
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Table 1 at the paper's settings"));
    let table_rows = report
        .lines()
        .filter(|l| {
            ["| gaussian σ", "| salt", "| vignetting"]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .count();
    // Table 1 and the per-scene table: 4 noises × 4 methods × 2 metrics
    // each; beyond the paper as many; the windowed UQI against the paper's,
    // one row per noise.
    assert_eq!(table_rows, 3 * 32 + 4, "{report}");
    assert!(report.contains(" ± "), "draws give a spread");
    assert!(
        report.contains("| UQI_w |"),
        "selected by the windowed UQI too"
    );
    assert!(report.contains("## Beyond the paper"));
    assert!(report.contains("UQI_w"));
    let verdicts = report
        .lines()
        .filter(|l| {
            l.starts_with("- *")
                && ["**confirmed**", "**partly**", "**not confirmed**"]
                    .iter()
                    .any(|v| l.contains(v))
        })
        .count();
    // One verdict per claim and metric: 12 claims, discrimination's time at
    // t = 5 judged once (it has no UQI_w).
    assert_eq!(verdicts, 11 * 2 + 1, "one verdict per claim:\n{report}");
    let plots: Vec<_> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(plots.len() >= 9, "{} plots", plots.len());
    for p in &plots {
        let svg = std::fs::read_to_string(p).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline") && !svg.contains("plot failed"),
            "{}",
            p.display()
        );
    }
    // Resumed: nothing is run again, the rows stay the same.
    let again = run(&["experiment", "--out", s(&out), "--quick"]);
    assert!(again.status.success());
    assert!(
        String::from_utf8_lossy(&again.stdout).contains("(336 sweep groups resumed)"),
        "{}",
        String::from_utf8_lossy(&again.stdout)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        csv
    );
    assert_eq!(
        std::fs::read_to_string(out.join("timings.csv")).unwrap(),
        timings
    );
}

#[test]
fn bench_prints_the_table_and_writes_json() {
    let (scene, report) = (tmp("bench-scene.ply"), tmp("bench.json"));
    assert!(
        run(&["scene", s(&scene), "--width", "80", "--height", "60"])
            .status
            .success()
    );
    let o = run(&[
        "bench",
        "--input",
        s(&scene),
        "--filters",
        "mean,bilateral",
        "--methods",
        "original,batch",
        "--radii",
        "0.05",
        "--threads",
        "1,2",
        "--reps",
        "2",
        "--json",
        s(&report),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| mean") || l.starts_with("| bilateral"))
            .count(),
        2 * 2 * 2
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    for r in rows {
        assert_eq!(r["times_ms"].as_array().unwrap().len(), 2);
        assert!(
            r["median_ms"].as_f64().unwrap() > 0.0 && r["neighbors_visited"].as_u64().unwrap() > 0
        );
    }
    // The same work at 1 and 2 threads visits the same neighbours.
    assert_eq!(rows[0]["neighbors_visited"], rows[1]["neighbors_visited"]);
}

#[test]
fn bench_sizes_keeps_the_neighbourhoods_as_the_frames_grow() {
    let report = tmp("bench-sizes.json");
    let o = run(&[
        "bench",
        "--sizes",
        "1200,4800",
        "--filters",
        "mean",
        "--methods",
        "original",
        "--radii",
        "0.05",
        "--threads",
        "1",
        "--reps",
        "1",
        "--json",
        s(&report),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    let points: Vec<u64> = rows.iter().map(|r| r["points"].as_u64().unwrap()).collect();
    assert_eq!(points, [1200, 4800]);
    // Four times the points, half the radius: about the same |S| per point.
    let size = |r: &serde_json::Value| {
        r["neighbors_visited"].as_f64().unwrap() / r["valid"].as_f64().unwrap()
    };
    let (small, large) = (size(&rows[0]), size(&rows[1]));
    assert!(
        (rows[0]["radius"].as_f64().unwrap() / rows[1]["radius"].as_f64().unwrap() - 2.0).abs()
            < 1e-9
    );
    assert!(
        large / small > 0.7 && large / small < 1.5,
        "{small} vs {large}"
    );
}

#[test]
fn a_huge_radius_is_refused_before_any_work_naming_the_estimate_and_the_option() {
    let (frame, out) = (tmp("budget-frame.ply"), tmp("budget-out.ply"));
    assert!(run(&["scene", s(&frame)]).status.success()); // 640×480
    let refused = run(&["smooth", s(&frame), s(&out), "--radius", "3"]);
    assert_eq!(refused.status.code(), Some(2));
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("neighbour pairs (radius 3 m over 305590 valid points), above the work budget --max-pairs = 4.00e9: use a smaller radius, or raise --max-pairs"), "{message}");
    assert!(message.contains("--max-pairs"), "{message}");
    assert!(!out.exists(), "nothing written");
    // The paper's largest case fits the default budget, and its estimate is
    // within twice the members found (the grid tests ~1.6 candidates each).
    let report = json(&run(&[
        "smooth",
        s(&frame),
        s(&out),
        "--radius",
        "0.11",
        "--filter",
        "mean",
        "--json",
    ]));
    let (estimate, visited) = (
        report["metrics"]["estimated_pairs"].as_f64().unwrap(),
        report["metrics"]["neighbors_visited"].as_f64().unwrap(),
    );
    assert!(
        visited < estimate && estimate < 2.0 * visited,
        "{estimate} vs {visited}"
    );
    // A smaller budget refuses that one too.
    let tight = run(&[
        "smooth",
        s(&frame),
        s(&out),
        "--radius",
        "0.11",
        "--max-pairs",
        "100000000",
    ]);
    assert_eq!(tight.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&tight.stderr).contains("--max-pairs = 1.00e8"));
    // What the message prints as the budget, the flag takes back.
    for budget in ["4.00e9", "1e10"] {
        let taken = run(&[
            "smooth",
            s(&frame),
            s(&out),
            "--radius",
            "0.02",
            "--max-pairs",
            budget,
            "--json",
        ]);
        assert_eq!(
            json(&taken)["parameters"]["max_pairs"],
            budget.parse::<f64>().unwrap() as u64
        );
    }
}

/// Sends SIGINT to `child`; its exit code and stderr.
fn interrupt(child: std::process::Child) -> (Option<i32>, String) {
    signal(child, "INT")
}

/// Sends `child` the signal `name` (INT, TERM, …); its exit code and stderr.
fn signal(child: std::process::Child, name: &str) -> (Option<i32>, String) {
    let sent = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr).into_owned();
    (done.status.code(), stderr)
}

/// The temporary files beside `out` that a write to it leaves.
fn partial_files(out: &Path) -> Vec<PathBuf> {
    let prefix = format!(".{}.partial", out.file_name().unwrap().to_string_lossy());
    std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&prefix)
        })
        .collect()
}

#[test]
fn ctrl_c_stops_a_long_run_and_leaves_no_output() {
    let (frame, out) = (tmp("interrupt-frame.ply"), tmp("interrupt-out.ply"));
    assert!(run(&["scene", s(&frame)]).status.success());
    // Several seconds of work: median variation at r = 0.11 on 640×480.
    let child = bin()
        .args([
            "smooth",
            s(&frame),
            s(&out),
            "--filter",
            "median",
            "--method",
            "variation",
            "--radius",
            "0.11",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(800));
    let (code, stderr) = interrupt(child);
    assert_eq!(code, Some(130), "{stderr}");
    assert!(stderr.contains("interrupted; no output written"));
    assert!(!out.exists());
    assert!(partial_files(&out).is_empty(), "no partial file left");
}

#[test]
fn ctrl_c_during_the_write_removes_the_partial_file() {
    let (frame, out) = (
        tmp("interrupt-write-frame.ply"),
        tmp("interrupt-write-out.ply"),
    );
    assert!(
        run(&["scene", s(&frame), "--width", "64", "--height", "48"])
            .status
            .success()
    );
    // The write is held between the temporary file and the rename, so the
    // signal comes while the partial file exists.
    let child = bin()
        .args(["smooth", s(&frame), s(&out), "--radius", "0.05"])
        .env("COLORSMOOTH_HOLD_OUTPUT_MS", "30000")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while partial_files(&out).is_empty() {
        assert!(started.elapsed().as_secs() < 60, "no partial file appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (code, stderr) = interrupt(child);
    assert_eq!(code, Some(130), "{stderr}");
    assert!(!out.exists(), "no output");
    assert!(
        partial_files(&out).is_empty(),
        "the partial file is removed"
    );
}

#[test]
fn real_scores_each_method_against_the_input_with_verdicts_and_a_colour_bar() {
    let (scan, out) = (tmp("real-scan.ply"), tmp("real"));
    let _ = std::fs::remove_dir_all(&out);
    let scene = [
        "scene",
        s(&scan),
        "--name",
        "office-natural",
        "--width",
        "80",
        "--height",
        "60",
    ];
    assert!(run(&scene).status.success());
    let o = run(&["real", "--out", s(&out), s(&scan), "--runs", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("real.md")).unwrap();
    // 4 filters × 4 methods; the original against itself scores 1.
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| filter"))
        .collect();
    assert_eq!(rows.len(), 16, "{md}");
    // The scene is organized, so it has a windowed UQI too; the original
    // scores 1 against itself.
    assert!(
        rows.iter()
            .filter(|l| l.contains("| original |"))
            .all(|l| l.ends_with("| 1.0000 | 1.0000 |")),
        "{md}"
    );
    let verdicts = md.lines().filter(|l| l.starts_with("- *")).count();
    assert_eq!(verdicts, 8, "{md}");
    // Every run in the CSV: 16 configurations × 2 rounds, the windowed
    // columns filled.
    let csv = std::fs::read_to_string(out.join("real.csv")).unwrap();
    let lines: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(lines.len(), 32, "{csv}");
    assert!(
        lines.iter().all(|f| f.len() == 17 && !f.contains(&"")),
        "{csv}"
    );
    // Bracketed rounds: original, discrimination, original, variation,
    // original, batch, original — each method's original after is the next
    // one's original before, and the original's own run is the first.
    let run = |filter: &str, method: &str, round: &str| {
        (lines.iter())
            .find(|f| f[6] == filter && f[7] == method && f[8] == round)
            .unwrap_or_else(|| panic!("{filter} {method} {round}:\n{csv}"))
    };
    for filter in ["gaussian", "mean", "bilateral", "median"] {
        for round in ["0", "1"] {
            let [o, d, v, b] =
                ["original", "discrimination", "variation", "batch"].map(|m| run(filter, m, round));
            assert_eq!(o[9], o[10], "{csv}");
            assert_eq!(d[10], o[10], "{csv}");
            assert_eq!(d[11], v[10], "{csv}");
            assert_eq!(v[11], b[10], "{csv}");
            assert_eq!(b[11], o[11], "{csv}");
        }
    }
    let bar = std::fs::read_to_string(out.join("entropy_colorbar.svg")).unwrap();
    assert!(bar.contains("<rect") && bar.contains("entropy (bits)"));
    assert!(md.contains("](entropy_colorbar.svg)"));
}

#[test]
fn the_speed_figure_pairs_every_run_with_its_repeat_s_original_and_resumes() {
    let out = tmp("speed");
    let _ = std::fs::remove_dir_all(&out);
    let args = [
        "speed-figure",
        "--out",
        s(&out),
        "--size",
        "96x72",
        "--radii",
        "0.07,0.11",
        "--filters",
        "mean,bilateral",
        "--runs",
        "2",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("speed.csv")).unwrap();
    let rows: Vec<Vec<String>> = (csv.lines().skip(1))
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    // 2 radii × 2 filters × 2 repeats × (the original + 4 runs per threshold × 2 + half).
    assert_eq!(rows.len(), 2 * 2 * 2 * (1 + 4 * 2 + 1), "{csv}");
    // Within a repeat every run has the same original time, the original's own among them.
    let mut repeats = std::collections::BTreeMap::<String, Vec<&Vec<String>>>::new();
    for r in &rows {
        repeats
            .entry(format!("{}|{}|{}", r[2], r[3], r[8]))
            .or_default()
            .push(r);
    }
    assert_eq!(repeats.len(), 8);
    for runs in repeats.values() {
        assert!(runs.iter().all(|r| r[10] == runs[0][10]));
        assert_eq!(runs.iter().filter(|r| r[4] == "original").count(), 1);
        assert_eq!(runs.iter().filter(|r| r[5] == "naive").count(), 2);
        // The half threshold smooths about half of the points.
        let half = runs.iter().find(|r| r[7] == "half").unwrap();
        let smoothed: f64 = half[11].parse().unwrap();
        assert!((0.3..=0.9).contains(&smoothed), "{half:?}");
    }
    let md = std::fs::read_to_string(out.join("speed.md")).unwrap();
    assert_eq!(
        md.lines().filter(|l| l.starts_with("- *")).count(),
        5,
        "{md}"
    );
    assert!(md.contains("median of those paired ratios"), "{md}");
    for f in ["time_mean.svg", "ratio_bilateral.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(
            svg.contains("<polyline") && !svg.contains("plot failed"),
            "{f}"
        );
    }
    // Resumed: complete repeats are not run again.
    assert!(run(&args).status.success());
    assert_eq!(std::fs::read_to_string(out.join("speed.csv")).unwrap(), csv);
}

/// A 96×72 scene with depth noise, written by the CLI.
fn small_frame(name: &str) -> PathBuf {
    let frame = tmp(name);
    let args = [
        "scene",
        s(&frame),
        "--width",
        "96",
        "--height",
        "72",
        "--depth-noise",
    ];
    assert!(run(&args).status.success());
    frame
}

#[test]
fn tiles_give_the_whole_run_s_file_byte_for_byte() {
    let frame = small_frame("tiles-frame.ply");
    assert_ok(&run(&["noise", s(&frame), s(&frame), "--kind", "gaussian"]));
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    let laz = fixtures.join("lidar/pdal-laszip-generated.laz");
    let real_ply = fixtures.join("real/motorcycle_crop.ply");
    for (input, side, args) in [
        (
            frame.clone(),
            "0.2",
            vec![
                "--filter",
                "bilateral",
                "--method",
                "variation",
                "--radius",
                "0.05",
            ],
        ),
        (
            frame.clone(),
            "0.2",
            vec!["--filter", "lattice", "--radius", "0.08"],
        ),
        (laz, "400", vec!["--filter", "gaussian", "--radius", "150"]),
        (
            real_ply,
            "0.04",
            vec![
                "--method",
                "discrimination",
                "--radius",
                "0.01",
                "--threshold",
                "4",
            ],
        ),
    ] {
        let (whole, tiled) = (tmp("tiles-whole"), tmp("tiles-tiled"));
        let smooth = |out: &Path, extra: &[&str]| {
            let mut all = vec!["smooth", s(&input), s(out)];
            all.extend(&args);
            all.extend(extra);
            let done = run(&all);
            assert!(
                done.status.success(),
                "{}",
                String::from_utf8_lossy(&done.stderr)
            );
        };
        smooth(&whole, &[]);
        smooth(&tiled, &["--tile-size", side]);
        let whole = std::fs::read(&whole).unwrap();
        assert!(whole == std::fs::read(&tiled).unwrap(), "{args:?}");
        assert!(
            whole != std::fs::read(&input).unwrap(),
            "{args:?}: colors changed"
        );
    }
    let batch = run(&[
        "smooth",
        s(&frame),
        s(&tmp("tiles-batch.ply")),
        "--method",
        "batch",
        "--tile-size",
        "0.3",
        "--json",
    ]);
    assert_eq!(json(&batch)["parameters"]["tile_size"], 0.3);
    let bad = run(&[
        "smooth",
        s(&frame),
        s(&tmp("tiles-bad.ply")),
        "--tile-size",
        "0",
    ]);
    assert_refused(&bad, "tile_size = 0: must be a finite number > 0");
}

#[test]
fn tiles_plan_run_and_merge_give_the_single_run_s_file() {
    let frame = small_frame("jobs-frame.ply");
    for method in ["discrimination", "batch"] {
        let (plan, dir, merged, single) = (
            tmp(&format!("jobs-{method}.json")),
            tmp(&format!("jobs-{method}")),
            tmp("jobs-merged.ply"),
            tmp("jobs-single.ply"),
        );
        let options = ["--method", method, "--radius", "0.05", "--threshold", "5"];
        let mut args = vec!["tiles", "plan", s(&frame), s(&plan), "--tile-size", "0.4"];
        args.extend(options);
        assert!(run(&args).status.success());
        let jobs =
            serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&plan).unwrap())
                .unwrap()["jobs"]
                .as_array()
                .unwrap()
                .len();
        assert!(jobs > 3, "{jobs} jobs");
        // Merging before every job has run names the missing one.
        assert!(
            run(&["tiles", "run", s(&plan), "0", s(&dir)])
                .status
                .success()
        );
        let early = run(&["tiles", "merge", s(&plan), s(&dir), s(&merged)]);
        assert_eq!(early.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&early.stderr).contains("job 1's colors"),
            "{}",
            String::from_utf8_lossy(&early.stderr)
        );
        for k in (1..jobs).rev() {
            assert!(
                run(&["tiles", "run", s(&plan), &k.to_string(), s(&dir)])
                    .status
                    .success()
            );
        }
        assert!(
            run(&["tiles", "merge", s(&plan), s(&dir), s(&merged)])
                .status
                .success()
        );
        let mut args = vec!["smooth", s(&frame), s(&single)];
        args.extend(options);
        if method == "batch" {
            args.extend(["--tile-size", "0.4"]);
        }
        assert!(run(&args).status.success());
        assert!(
            std::fs::read(&merged).unwrap() == std::fs::read(&single).unwrap(),
            "{method}"
        );
        let past = run(&["tiles", "run", s(&plan), &jobs.to_string(), s(&dir)]);
        assert!(
            String::from_utf8_lossy(&past.stderr)
                .contains(&format!("job {jobs} is not one of its {jobs} jobs"))
        );
    }
}

/// The LAS/LAZ/COPC fixtures with colors: the field's own test files and ours.
fn las_fixtures() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    let mut files: Vec<PathBuf> = ["lidar", "las", "potree"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("las" | "laz")))
        .filter(|p| !p.ends_with("las-rs-autzen.las")) // point format 1: no colors
        .collect();
    files.sort();
    files
}

/// The larger side of a cloud's x-y bounds (its valid points).
fn cloud_extent(path: &Path) -> f64 {
    let cloud = colorsmooth::io::read_cloud(path).unwrap();
    let valid = || {
        cloud
            .positions
            .iter()
            .filter(|p| p.iter().all(|v| v.is_finite()))
    };
    let side = |k: usize| {
        let (lo, hi) = valid().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
            (lo.min(p[k]), hi.max(p[k]))
        });
        (hi - lo) as f64
    };
    side(0).max(side(1))
}

/// Smooths `input` whole and within a budget in several tiles, for four
/// methods (the lattice and batch among them): the same bytes.
fn assert_budget_run_is_the_whole_run(input: &Path) {
    let extent = cloud_extent(input);
    let (radius, side) = (format!("{}", extent / 15.0), format!("{}", extent / 4.0));
    let name = input.file_name().unwrap().to_string_lossy().into_owned();
    for method in [
        vec!["--filter", "bilateral"],
        vec![
            "--filter",
            "gaussian",
            "--method",
            "variation",
            "--threshold",
            "5",
        ],
        vec!["--filter", "lattice"],
        vec!["--method", "batch", "--tile-size", side.as_str()],
    ] {
        let (whole, budget) = (
            tmp(&format!("whole-{name}")),
            tmp(&format!("budget-{name}")),
        );
        let smooth = |out: &Path, extra: &[&str]| {
            let mut all = vec!["smooth", s(input), s(out), "--radius", &radius, "--json"];
            all.extend(&method);
            all.extend(extra);
            json(&run(&all))
        };
        let expected = smooth(&whole, &[]);
        // Batch's side is among its options (its whole run is in tiles).
        let tiled = match method.contains(&"--tile-size") {
            true => smooth(&budget, &["--memory", "64MiB"]),
            false => smooth(&budget, &["--memory", "64MiB", "--tile-size", &side]),
        };
        assert!(
            std::fs::read(&whole).unwrap() == std::fs::read(&budget).unwrap(),
            "{input:?} {method:?}"
        );
        assert_eq!(expected["counts"], tiled["counts"], "{input:?} {method:?}");
        assert!(
            tiled["counts"]["smoothed"].as_u64().unwrap() > 0,
            "{input:?} {method:?}"
        );
        assert!(tiled["memory"]["tiles"].as_u64().unwrap() > 1, "{input:?}");
    }
}

#[test]
fn a_run_within_a_memory_budget_writes_the_whole_run_s_file_for_every_las_fixture() {
    let files = las_fixtures();
    assert!(files.len() >= 14, "{files:?}");
    for input in &files {
        assert_budget_run_is_the_whole_run(input);
    }
}

/// A PLY mesh around the points of `source`, as mesh writers lay it out:
/// an element of lists before the vertices (materials), vertices with a
/// normal, an alpha and colors of `color_type` (`uchar`, `ushort` or
/// `float`), and faces of lists after them, in either endianness.
fn write_mesh_ply(path: &Path, source: &Path, big_endian: bool, color_type: &str) {
    let cloud = colorsmooth::io::read_cloud(source).unwrap();
    let n = cloud.len();
    let format = if big_endian {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment a mesh writer's layout\nelement material 2\nproperty list uchar uchar name\nproperty float shininess\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nproperty float nz\nproperty {color_type} red\nproperty {color_type} green\nproperty {color_type} blue\nproperty uchar alpha\nelement face {}\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n",
        n / 3
    )
    .into_bytes();
    let put = |out: &mut Vec<u8>, mut bytes: Vec<u8>| {
        if big_endian {
            bytes.reverse();
        }
        out.extend(bytes);
    };
    for (k, name) in ["wood", "stone"].iter().enumerate() {
        out.push(name.len() as u8);
        out.extend(name.as_bytes());
        put(&mut out, (0.25 * k as f32).to_le_bytes().to_vec());
    }
    for (p, c) in cloud.positions.iter().zip(&cloud.colors) {
        for v in p.iter().chain([&0.5]) {
            put(&mut out, v.to_le_bytes().to_vec());
        }
        for &v in c {
            match color_type {
                "uchar" => out.push(v),
                "ushort" => put(&mut out, (v as u16 * 257).to_le_bytes().to_vec()),
                _ => put(&mut out, (v as f32 / 255.0).to_le_bytes().to_vec()),
            }
        }
        out.push(200);
    }
    for f in 0..n / 3 {
        out.push(3);
        for v in 0..3 {
            put(&mut out, ((3 * f + v) as i32).to_le_bytes().to_vec());
        }
        out.push(f as u8);
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn a_run_within_a_memory_budget_writes_the_whole_run_s_file_for_binary_ply_and_pcd() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    let dir = tmp("budget-ply-pcd");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = vec![
        root.join("real/motorcycle_crop.ply"),
        root.join("pcl/source.ply"),
        root.join("pcl/frame_binary.pcd"),
        root.join("lidar/pdal-autzen-utm.pcd"),
    ];
    // The LAS fixtures' points as an ascii PLY of doubles and 16-bit
    // colors, written back as binary of both endiannesses.
    let scan = colorsmooth::CloudFile::read(root.join("las/scan.ply")).unwrap();
    for encoding in [
        colorsmooth::Encoding::BinaryBigEndian,
        colorsmooth::Encoding::BinaryLittleEndian,
    ] {
        let path = dir.join(format!("scan-{}.ply", encoding.name()));
        std::fs::write(&path, scan.to_bytes(Some(encoding)).unwrap()).unwrap();
        files.push(path);
    }
    for (big_endian, color_type) in [(true, "uchar"), (false, "float"), (true, "ushort")] {
        let path = dir.join(format!("mesh-{big_endian}-{color_type}.ply"));
        write_mesh_ply(&path, &root.join("las/scan.ply"), big_endian, color_type);
        files.push(path);
    }
    for input in &files {
        assert_budget_run_is_the_whole_run(input);
    }
}

#[test]
fn a_broken_binary_ply_or_pcd_is_refused_under_a_budget_naming_what_is_wrong() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    let ply = std::fs::read(root.join("pcl/source.ply")).unwrap();
    let pcd = std::fs::read(root.join("pcl/frame_binary.pcd")).unwrap();
    let mut nan = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float red\nproperty float green\nproperty float blue\nend_header\n".to_vec();
    for i in 0..3 {
        let green = if i == 2 { f32::NAN } else { 0.5 };
        for v in [i as f32, i as f32, 0.0, 0.5, green, 0.5] {
            nan.extend(v.to_le_bytes());
        }
    }
    let cases: [(&str, Vec<u8>, &str); 4] = [
        (
            "truncated.ply",
            ply[..ply.len() - 7].to_vec(),
            "PLY body truncated at byte offset 11827",
        ),
        (
            "trailing.ply",
            [&ply[..], b"xx"].concat(),
            "PLY file has trailing data at byte offset 11834",
        ),
        ("nan.ply", nan, "PLY vertex 2: color `green` is NaN"),
        (
            "trailing.pcd",
            [&pcd[..], &[0, 0, 1]].concat(),
            "PCD byte offset 16386: trailing data after the last point",
        ),
    ];
    for (name, bytes, message) in cases {
        let input = tmp(&format!("broken-{name}"));
        std::fs::write(&input, bytes).unwrap();
        let out = tmp(&format!("broken-out-{name}"));
        for extra in [&[][..], &["--memory", "1GiB"]] {
            let mut args = vec!["smooth", s(&input), s(&out), "--radius", "0.05"];
            args.extend(extra);
            assert_refused(&run(&args), message);
            assert!(!out.exists(), "{name}: no output");
        }
    }
}

#[test]
fn a_memory_budget_chooses_tiles_that_fit_it_and_refuses_one_too_small() {
    let input = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/lidar/pdal-sample_c_thin.las");
    let dir = tmp("choose");
    std::fs::create_dir_all(&dir).unwrap();
    let (whole, budget) = (dir.join("whole.las"), dir.join("budget.las"));
    let common = ["--radius", "2", "--filter", "gaussian"];
    let smooth = |out: &Path, extra: &[&str]| {
        let mut all = vec!["smooth", s(&input), s(out)];
        all.extend(common);
        all.extend(extra);
        run(&all)
    };
    json(&smooth(&whole, &["--json"]));
    let roomy = json(&smooth(&budget, &["--memory", "1GiB", "--json"]));
    assert_eq!(roomy["memory"]["tiles"], 1, "a roomy budget takes one tile");
    // A budget just above the fixed parts leaves room for a few hundred
    // points a tile: the side halves until the tiles fit.
    let per_point = colorsmooth::BYTES_PER_TILE_POINT;
    let r = &roomy["memory"];
    let fixed = r["planned_peak_bytes"].as_u64().unwrap()
        - r["largest_tile_points"].as_u64().unwrap() * per_point;
    let tight_bytes = fixed + 400 * per_point;
    let tight = json(&smooth(
        &budget,
        &["--memory", &tight_bytes.to_string(), "--json"],
    ));
    let m = &tight["memory"];
    assert!(m["tiles"].as_u64().unwrap() > 2, "{m}");
    assert!(m["largest_tile_points"].as_u64().unwrap() <= 400, "{m}");
    assert!(
        m["planned_peak_bytes"].as_u64().unwrap() <= tight_bytes,
        "{m}"
    );
    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&budget).unwrap());
    let scratch_left = std::fs::read_dir(&dir).unwrap().any(|e| {
        e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".colorsmooth-tiles")
    });
    assert!(!scratch_left, "the buckets' folder is removed");
    for (args, message) in [
        (
            vec!["--memory", "1MB"],
            "memory budget: 1000000 bytes cannot hold the run's fixed parts",
        ),
        (vec!["--memory", "2XB"], "unknown unit \"XB\""),
        (vec!["--memory", "0GiB"], "is not a positive size"),
    ] {
        assert_refused(&smooth(&tmp("choose-refused.las"), &args), message);
    }
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    for (name, container, format) in [
        ("las/scan.ply", "ascii PLY", "binary_little_endian"),
        ("pcl/frame_ascii.pcd", "ascii PCD", "binary"),
        (
            "pcl/frame_binary_compressed.pcd",
            "binary_compressed PCD",
            "binary",
        ),
    ] {
        let out = tmp(&format!("refused-{}", name.replace('/', "-")));
        let refused = run(&[
            "smooth",
            s(&fixtures.join(name)),
            s(&out),
            "--memory",
            "1GiB",
        ]);
        assert_refused(
            &refused,
            &format!("{container} files are read whole, not streamed within a memory budget"),
        );
        assert_refused(
            &refused,
            &format!("write it as binary first (format {format})"),
        );
    }
}

#[test]
fn ctrl_c_during_a_run_within_a_budget_leaves_no_output_and_no_buckets() {
    // SIGINT from a terminal, SIGTERM from a scheduler or `kill`.
    for name in ["INT", "TERM"] {
        interrupted_budget_run_leaves_nothing(name);
    }
}

fn interrupted_budget_run_leaves_nothing(name: &str) {
    let input = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/lidar/pdal-sample_c_thin.las");
    let dir = tmp(&format!("interrupt-budget-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out.las");
    let child = bin()
        .args([
            "smooth",
            s(&input),
            s(&out),
            "--radius",
            "2",
            "--memory",
            "1GiB",
        ])
        .env("COLORSMOOTH_HOLD_OUTPUT_MS", "30000")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let scratch = || {
        std::fs::read_dir(&dir).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".colorsmooth-tiles")
        })
    };
    let started = std::time::Instant::now();
    while partial_files(&out).is_empty() || !scratch() {
        assert!(started.elapsed().as_secs() < 60, "no partial file appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (code, stderr) = signal(child, name);
    assert_eq!(code, Some(130), "{name}: {stderr}");
    assert!(!out.exists(), "no output");
    assert!(
        partial_files(&out).is_empty(),
        "the partial file is removed"
    );
    assert!(!scratch(), "the buckets' folder is removed");
}

#[test]
fn a_las_plan_s_jobs_read_only_their_buckets_and_the_merge_gives_the_single_run_s_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/lidar");
    for (name, method) in [
        ("pdal-1.2-with-color.copc.laz", "variation"),
        ("pdal-sample_c_thin.las", "batch"),
    ] {
        let dir = tmp(&format!("las-jobs-{method}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A copy that the jobs cannot see: they read their buckets only.
        let input = dir.join(name);
        std::fs::copy(root.join(name), &input).unwrap();
        let extent = cloud_extent(&input);
        let (radius, side) = (format!("{}", extent / 15.0), format!("{}", extent / 4.0));
        let options = ["--method", method, "--radius", &radius, "--threshold", "5"];
        let plan = dir.join("plan.json");
        let mut args = vec!["tiles", "plan", s(&input), s(&plan), "--tile-size", &side];
        args.extend(options);
        assert_ok(&run(&args));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
        let jobs = v["jobs"].as_array().unwrap();
        assert!(jobs.len() > 3, "{} jobs", jobs.len());
        let own: u64 = jobs.iter().map(|j| j["own"].as_u64().unwrap()).sum();
        assert_eq!(own, v["points"].as_u64().unwrap(), "every point owned once");
        let hidden = dir.join("hidden");
        std::fs::rename(&input, &hidden).unwrap();
        let colors = dir.join("colors");
        for k in 0..jobs.len() {
            assert_ok(&run(&[
                "tiles",
                "run",
                s(&plan),
                &k.to_string(),
                s(&colors),
            ]));
        }
        std::fs::rename(&hidden, &input).unwrap();
        let (merged, single) = (dir.join("merged"), dir.join("single"));
        assert_ok(&run(&["tiles", "merge", s(&plan), s(&colors), s(&merged)]));
        let mut args = vec!["smooth", s(&input), s(&single)];
        args.extend(options);
        if method == "batch" {
            args.extend(["--tile-size", &side]);
        }
        assert_ok(&run(&args));
        assert!(
            std::fs::read(&merged).unwrap() == std::fs::read(&single).unwrap(),
            "{name} {method}"
        );
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        // An input changed after planning is refused by the merge.
        std::thread::sleep(std::time::Duration::from_millis(20));
        let mut bytes = std::fs::read(&input).unwrap();
        bytes.push(0);
        std::fs::write(&input, bytes).unwrap();
        let stale = run(&["tiles", "merge", s(&plan), s(&colors), s(&merged)]);
        assert_refused(&stale, "changed since it was planned");
    }
}

/// Asserts a command exited 2 with `message` in its stderr.
fn assert_refused(out: &Output, message: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(message), "{stderr}");
}

/// Asserts a command succeeded, showing its stderr if not.
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// SPEC §9: a failed allocation is an error, not an abort — a PLY with a
/// 20 MB header (comments) under a 200 MiB address-space limit, as batch
/// schedulers set, ends in exit 0 or a named error, run after run.
#[test]
fn a_20_mb_header_under_an_address_space_limit_ends_in_success_or_a_named_error() {
    let input = tmp("twenty-mb-header.ply");
    let comment = format!("comment {}\n", "x".repeat(990));
    let mut bytes = b"ply\nformat binary_little_endian 1.0\n".to_vec();
    for _ in 0..20_000 {
        bytes.extend_from_slice(comment.as_bytes());
    }
    bytes.extend_from_slice(b"element vertex 400\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n");
    for i in 0..400u32 {
        for v in [(i % 20) as f32 * 0.01, (i / 20) as f32 * 0.01, 1.0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&[(i * 7) as u8, (i * 13) as u8, (i * 29) as u8]);
    }
    std::fs::write(&input, &bytes).unwrap();
    let output = tmp("twenty-mb-header-out.ply");
    for _ in 0..5 {
        let run = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v 204800 && exec \"{}\" smooth \"{}\" \"{}\" --radius 0.03",
                env!("CARGO_BIN_EXE_colorsmooth"),
                s(&input),
                s(&output)
            ))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        match run.status.code() {
            Some(0) => assert_eq!(std::fs::read(&output).unwrap().len(), bytes.len()),
            Some(2) => assert!(stderr.contains("out of memory"), "{stderr}"),
            other => panic!("exit {other:?}: {stderr}"),
        }
    }
}

/// A plan and its job files are bound to what made them (issue 40): an
/// edited plan (its point count, its radius), job files of another plan in
/// the folder, a job file copied over another's and an input changed
/// between jobs are refused by name, never merged into a wrong output; a
/// plan whose paths alone were edited (moved with its input) still runs.
#[test]
fn plans_and_job_files_are_refused_when_they_are_not_what_was_planned() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    for (name, bucketed) in [
        ("lidar/pdal-sample_c_thin.las", true),
        ("pcl/frame_ascii.pcd", false),
    ] {
        let dir = tmp(&format!("bound-{bucketed}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join(Path::new(name).file_name().unwrap());
        std::fs::copy(fixtures.join(name), &input).unwrap();
        let extent = cloud_extent(&input);
        let (radius, side) = (format!("{}", extent / 30.0), format!("{}", extent / 3.0));
        let plan_with = |plan: &Path, sigma: &str| {
            assert_ok(&run(&[
                "tiles",
                "plan",
                s(&input),
                s(plan),
                "--tile-size",
                &side,
                "--method",
                "variation",
                "--filter",
                "bilateral",
                "--radius",
                &radius,
                "--sigma-c",
                sigma,
            ]));
            serde_json::from_slice::<serde_json::Value>(&std::fs::read(plan).unwrap()).unwrap()
        };
        let (plan, other_plan) = (dir.join("plan.json"), dir.join("other.json"));
        let planned = plan_with(&plan, "30");
        plan_with(&other_plan, "12");
        let jobs = planned["jobs"].as_array().unwrap().len();
        assert!(jobs >= 3, "{jobs} jobs");
        let (colors, other_colors) = (dir.join("colors"), dir.join("other-colors"));
        for k in 0..jobs {
            let k = k.to_string();
            assert_ok(&run(&["tiles", "run", s(&plan), &k, s(&colors)]));
            assert_ok(&run(&[
                "tiles",
                "run",
                s(&other_plan),
                &k,
                s(&other_colors),
            ]));
        }
        let merged = dir.join("merged");
        let merge =
            |plan: &Path, colors: &Path| run(&["tiles", "merge", s(plan), s(colors), s(&merged)]);
        assert_ok(&merge(&plan, &colors));
        let expected = std::fs::read(&merged).unwrap();

        // Edited options and counts: refused by the jobs and the merge.
        let edited = dir.join("edited.json");
        for (field, value) in [
            ("points", serde_json::json!(10)),
            ("points", serde_json::json!(10_000_000_000_000u64)),
            ("radius", serde_json::json!(extent / 15.0)),
            ("radius", serde_json::json!(1e300)),
            ("tile_size", serde_json::json!(extent)),
        ] {
            let mut json = planned.clone();
            match json.get_mut(field) {
                Some(v) => *v = value.clone(),
                None => json["options"][field] = value.clone(),
            }
            std::fs::write(&edited, json.to_string()).unwrap();
            for out in [
                run(&["tiles", "run", s(&edited), "0", s(&dir.join("unused"))]),
                merge(&edited, &colors),
            ] {
                assert_refused(&out, "edited since it was planned");
            }
        }
        // Job files of another plan, and a job's file copied over another's.
        assert_refused(&merge(&plan, &other_colors), "written for another plan");
        let copied = dir.join("copied");
        std::fs::create_dir_all(&copied).unwrap();
        for k in 0..jobs {
            let from = if k == 2 { 1 } else { k };
            std::fs::copy(
                colors.join(format!("tile-{from}.bin")),
                copied.join(format!("tile-{k}.bin")),
            )
            .unwrap();
        }
        assert_refused(&merge(&plan, &copied), "it holds job 1's colors");

        // Moved with its input, its paths edited: the same output.
        let moved = dir.join("moved");
        std::fs::create_dir_all(&moved).unwrap();
        let moved_input = moved.join(input.file_name().unwrap());
        std::fs::rename(&input, &moved_input).unwrap();
        let mut json = planned.clone();
        json["input"] = s(&moved_input).into();
        std::fs::write(&edited, json.to_string()).unwrap();
        assert_ok(&run(&["tiles", "run", s(&edited), "0", s(&colors)]));
        assert_ok(&merge(&edited, &colors));
        assert!(
            std::fs::read(&merged).unwrap() == expected,
            "{name}: a moved plan's output"
        );
        std::fs::rename(&moved_input, &input).unwrap();

        // An input changed between jobs (its bytes, same size).
        std::thread::sleep(std::time::Duration::from_millis(20));
        let mut bytes = std::fs::read(&input).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 1;
        std::fs::write(&input, &bytes).unwrap();
        if !bucketed {
            assert_refused(
                &run(&["tiles", "run", s(&plan), "0", s(&colors)]),
                "changed since it was planned",
            );
        }
        assert_refused(&merge(&plan, &colors), "changed since it was planned");
    }
}

/// This host's name as the tool writes it into temporary names.
fn host_tag() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let host = host.trim();
    let host = if host.is_empty() { "host" } else { host };
    host.chars()
        .map(
            |c| match c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                true => c,
                false => '_',
            },
        )
        .collect()
}

/// A run removes the temporary files and folders that runs of its host
/// left when they were killed, and keeps those of a live run and of
/// another host (a shared job folder).
#[test]
fn a_run_removes_the_leftovers_of_dead_runs_of_its_host_only() {
    let dir = tmp("leftovers");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut ended = Command::new("true").spawn().unwrap();
    let dead = ended.id();
    ended.wait().unwrap();
    let host = host_tag();
    let live = std::process::id();
    let dead_file = dir.join(format!(".out.ply.partial-{host}-{dead}"));
    let dead_folder = dir.join(format!(".colorsmooth-tiles-{host}-{dead}"));
    let kept = [
        dir.join(format!(".out.ply.partial-{host}-{live}")),
        dir.join(format!(".colorsmooth-merge-{host}-{live}")),
        dir.join(format!(".out.ply.partial-another_host-{dead}")),
        dir.join(format!(".tile-3.bin.partial-another_host-{dead}")),
    ];
    let (scene, out) = (dir.join("scene.ply"), dir.join("out.ply"));
    make_scene(&scene, 20, 15);
    std::fs::write(&dead_file, b"half").unwrap();
    std::fs::create_dir_all(&dead_folder).unwrap();
    std::fs::write(dead_folder.join("bucket_0_0.bin"), b"points").unwrap();
    for k in &kept {
        std::fs::write(k, b"someone else's").unwrap();
    }
    let smoothed = run(&["smooth", s(&scene), s(&out), "--radius", "0.05"]);
    assert_ok(&smoothed);
    assert!(
        !dead_file.exists() && !dead_folder.exists(),
        "a dead run's leftovers are removed"
    );
    assert!(
        kept.iter().all(|k| k.exists()),
        "a live run's and another host's are kept"
    );
    assert!(String::from_utf8_lossy(&smoothed.stderr).contains(&format!("left by run {dead}")));
}

/// A small xorshift: the signal trials' delays, the same on every run.
fn xorshift(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

/// Every entry under `dir` (relative paths), sorted.
fn tree(dir: &Path) -> Vec<String> {
    let mut all = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            all.push(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    all.sort();
    all
}

/// SIGINT and SIGTERM at random moments (a fixed seed) of each command —
/// the whole run, the run within a budget, `tiles plan`, `tiles run` and
/// `tiles merge` — leave either the finished output (the uninterrupted
/// run's bytes) or nothing: no partial file, no bucket, no scratch folder,
/// in 100 trials of each.
#[test]
fn signals_at_random_moments_leave_a_finished_output_or_nothing() {
    let dir = tmp("signals");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // 76,800 points in binary PLY, which streams: every pass takes a while.
    let input = dir.join("in.ply");
    make_scene(&input, 320, 240);
    let (plan, jobs) = (dir.join("plan.json"), dir.join("jobs"));
    let tiling = ["--tile-size", "0.3", "--radius", "0.03"];
    let mut args = vec!["tiles", "plan", s(&input), s(&plan)];
    args.extend(tiling);
    assert_ok(&run(&args));
    let job_count = serde_json::from_slice::<serde_json::Value>(&std::fs::read(&plan).unwrap())
        .unwrap()["jobs"]
        .as_array()
        .unwrap()
        .len();
    for k in 0..job_count {
        assert_ok(&run(&["tiles", "run", s(&plan), &k.to_string(), s(&jobs)]));
    }
    let base = tree(&dir);
    let trial_out = |name: &str| dir.join(name);
    let commands: Vec<(Vec<String>, Vec<&str>)> = [
        (
            vec!["smooth", s(&input), "OUT/whole.ply", "--radius", "0.03"],
            vec!["whole.ply"],
        ),
        (
            vec![
                "smooth",
                s(&input),
                "OUT/budget.ply",
                "--radius",
                "0.03",
                "--memory",
                "1GiB",
                "--tile-size",
                "0.3",
            ],
            vec!["budget.ply"],
        ),
        (
            [
                vec!["tiles", "plan", s(&input), "OUT/trial.json"],
                tiling.to_vec(),
            ]
            .concat(),
            vec!["trial.json", "trial.buckets"],
        ),
        (
            vec!["tiles", "run", s(&plan), "0", "OUT/trial-jobs"],
            vec!["trial-jobs"],
        ),
        (
            vec!["tiles", "merge", s(&plan), s(&jobs), "OUT/merged.ply"],
            vec!["merged.ply"],
        ),
    ]
    .into_iter()
    .map(|(args, outputs)| {
        let args = args.iter().map(|a| a.replace("OUT", s(&dir))).collect();
        (args, outputs)
    })
    .collect();
    let mut seed = 0x40_4040_u64;
    for (args, outputs) in commands {
        let clear = || {
            for o in &outputs {
                let p = trial_out(o);
                let _ = std::fs::remove_dir_all(&p);
                let _ = std::fs::remove_file(&p);
            }
        };
        // The uninterrupted run: its time and its outputs' bytes.
        clear();
        let started = std::time::Instant::now();
        assert_ok(&bin().args(&args).output().unwrap());
        let took = started.elapsed();
        let finished: Vec<(String, Vec<u8>)> = tree(&dir)
            .into_iter()
            .filter(|p| !base.contains(p))
            .map(|p| {
                let bytes = std::fs::read(dir.join(&p)).unwrap_or_default();
                (p, bytes)
            })
            .collect();
        let (mut stopped, mut completed) = (0, 0);
        for trial in 0..100 {
            clear();
            let delay = took.mul_f64((xorshift(&mut seed) % 1200) as f64 / 1000.0);
            let child = bin()
                .args(&args)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            std::thread::sleep(delay);
            let (code, stderr) = signal(child, if trial % 2 == 0 { "INT" } else { "TERM" });
            let left: Vec<String> = tree(&dir)
                .into_iter()
                .filter(|p| !base.contains(p))
                .collect();
            let name = &args[..2].join(" ");
            match code {
                Some(0) => {
                    completed += 1;
                    let now: Vec<(String, Vec<u8>)> = (left.iter())
                        .map(|p| (p.clone(), std::fs::read(dir.join(p)).unwrap_or_default()))
                        .collect();
                    assert!(
                        now == finished,
                        "{name}, trial {trial}: exit 0 but {left:?}"
                    );
                }
                Some(130) | None => {
                    stopped += 1;
                    // Nothing, or (a signal after the last rename) the
                    // finished output; `tiles run` may have made the shared
                    // job folder, empty.
                    let now: Vec<(String, Vec<u8>)> = (left.iter())
                        .map(|p| (p.clone(), std::fs::read(dir.join(p)).unwrap_or_default()))
                        .collect();
                    assert!(
                        left.iter().all(|p| p == "trial-jobs") || now == finished,
                        "{name}, trial {trial} ({delay:?}): left {left:?}; {stderr}"
                    );
                }
                other => panic!("{name}, trial {trial}: exit {other:?}: {stderr}"),
            }
        }
        eprintln!(
            "{}: {stopped} stopped, {completed} completed (a run takes {took:?})",
            args[..2].join(" ")
        );
        clear();
    }
}

/// An output in a folder that does not exist is refused by the run within
/// a budget as by the whole run (the same message, naming the output), and
/// the folder is not made.
#[test]
fn a_missing_output_folder_is_refused_with_and_without_a_budget() {
    let dir = tmp("missing-folder");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.ply");
    make_scene(&scene, 20, 15);
    let out = dir.join("nowhere/out.ply");
    let whole = run(&["smooth", s(&scene), s(&out), "--radius", "0.05"]);
    let budget = run(&[
        "smooth",
        s(&scene),
        s(&out),
        "--radius",
        "0.05",
        "--memory",
        "1GiB",
    ]);
    let message = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();
    assert_refused(&whole, s(&out));
    assert_eq!(message(&whole), message(&budget));
    assert!(!dir.join("nowhere").exists(), "the folder is not made");
}

/// Writes the kinect scene of `width`×`height` as a binary PLY at `path`.
fn make_scene(path: &Path, width: u32, height: u32) {
    let (w, h) = (width.to_string(), height.to_string());
    assert_ok(&run(&["scene", s(path), "--width", &w, "--height", &h]));
}

/// A radius below the cloud's spacing (PDAL's COPC at the default
/// Kinect-scale 3 cm) leaves each point alone in its neighbourhood: the
/// run says so on its error stream, whole or within a budget, and a whole
/// run proposes a radius (at 215.85 the COPC's points have 11.2
/// neighbourhood members on average, itself included); a radius that finds neighbours, or a
/// Kinect frame at the default, says nothing.
#[test]
fn a_radius_that_finds_no_neighbours_is_named() {
    let copc = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/lidar/pdal-1.2-with-color.copc.laz");
    let (frame, out) = (tmp("neighbours-frame.ply"), tmp("neighbours-out"));
    make_scene(&frame, 64, 48);
    let note = "a point's neighbourhood holds 1.00 points on average, itself included";
    for (input, extra, noted) in [
        (copc.as_path(), vec![], true),
        (copc.as_path(), vec!["--memory", "64MiB"], true),
        (copc.as_path(), vec!["--radius", "300"], false),
        (frame.as_path(), vec![], false),
    ] {
        let mut args = vec!["smooth", s(input), s(&out)];
        args.extend(extra.iter().copied());
        let done = run(&args);
        assert_ok(&done);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(stderr.contains(note), noted, "{args:?}: {stderr}");
        // A whole run proposes a radius from the cloud's extent.
        let proposed = noted && extra.is_empty();
        assert_eq!(
            stderr.contains("about --radius 215.85 gives a point ten neighbours"),
            proposed,
            "{args:?}: {stderr}"
        );
    }
}

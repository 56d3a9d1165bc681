//! Tile plans edited by hand (issue 40): a plan is sealed, so an edit of
//! anything but its paths is refused by name; and behind the seal every
//! field is validated, so no edit — sealed again or not — makes a job or
//! the merge panic (a property test over random edits, fixed seed).

use std::io::Cursor;
use std::path::{Path, PathBuf};

use colorsmooth::{
    Filter, Folder, JobSize, Method, Noise, Plan, SmoothOptions, add_noise, job_file_bytes,
    job_file_name, make_scene, merge_jobs, plan_jobs, ply, run_job,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A folder of its own for each case of the test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("colorsmooth-plans-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A noisy scene written as `format` into `dir`, planned in tiles for
/// `method`, and every job run into `dir/jobs`: the plan as JSON.
fn planned(dir: &Path, format: ply::Format, method: Method) -> serde_json::Value {
    let cloud = make_scene("kinect", 40, 30, false, 0).unwrap();
    let noisy = add_noise(&cloud, Noise::Gaussian { sigma: 12.0 }, 1).unwrap();
    let mut file = ply::PlyFile::from_cloud(&cloud, "scene");
    file.set_colors(&noisy, &vec![true; noisy.len()]).unwrap();
    let input = dir.join("scene.ply");
    std::fs::write(&input, file.to_bytes(format)).unwrap();
    let options = SmoothOptions::new(Filter::Gaussian, method).with_radius(0.05);
    let buckets = dir.join("buckets");
    std::fs::create_dir_all(&buckets).unwrap();
    let plan = plan_jobs(
        &input,
        &options,
        JobSize::Side(0.3),
        &buckets,
        &|_, _, _| {},
    )
    .unwrap();
    assert!(plan.jobs.len() > 3, "{} jobs", plan.jobs.len());
    std::fs::create_dir_all(dir.join("jobs")).unwrap();
    for job in 0..plan.jobs.len() {
        let tile = run_job(&plan, job).unwrap();
        std::fs::write(
            dir.join("jobs").join(job_file_name(job)),
            job_file_bytes(&plan, job, &tile),
        )
        .unwrap();
    }
    serde_json::from_str(&plan.to_json()).unwrap()
}

/// The JSON pointers of every leaf (and every array and object) in `value`.
fn pointers(value: &serde_json::Value, at: String, all: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                pointers(v, format!("{at}/{key}"), all);
            }
        }
        serde_json::Value::Array(items) => {
            for (k, v) in items.iter().enumerate() {
                pointers(v, format!("{at}/{k}"), all);
            }
        }
        _ => {}
    }
    all.push(at);
}

/// Values an edit puts in a field.
fn replacements() -> Vec<serde_json::Value> {
    use serde_json::json;
    vec![
        json!(0),
        json!(1),
        json!(-1),
        json!(3),
        json!(0.5),
        json!(-0.25),
        json!(1e300),
        json!(-1e300),
        json!(9_007_199_254_740_993u64),
        json!(u64::MAX),
        json!(i64::MIN),
        json!("x"),
        json!(""),
        json!(null),
        json!(true),
        json!([]),
        json!([0, 0]),
        json!({}),
    ]
}

/// Runs every job and the merge of `plan`: each may refuse, none may panic.
fn run_everything(plan: &Plan, dir: &Path) -> Vec<String> {
    let mut outcomes = Vec::new();
    for job in [
        0,
        1,
        plan.jobs.len().saturating_sub(1),
        plan.jobs.len(),
        usize::MAX,
    ] {
        outcomes.push(format!("{:?}", run_job(plan, job).map(|t| t.indices.len())));
    }
    let scratch = dir.join("scratch");
    std::fs::create_dir_all(&scratch).unwrap();
    let mut out = Cursor::new(Vec::new());
    let merged = merge_jobs(
        plan,
        &dir.join("jobs"),
        &mut out,
        None,
        &Folder(scratch),
        &|_, _, _| {},
    );
    outcomes.push(format!("{merged:?}"));
    outcomes
}

#[test]
fn an_edited_plan_is_refused_unless_only_its_paths_changed() {
    let dir = folder("refused");
    let json = planned(&dir, ply::Format::BinaryLittleEndian, Method::Batch);
    let text = json.to_string();
    assert!(Plan::parse(&text, "plan").is_ok());
    let mut edited = json.clone();
    edited["options"]["radius"] = 0.1.into();
    let e = Plan::parse(&edited.to_string(), "plan").unwrap_err();
    assert!(e.to_string().contains("edited since it was planned"), "{e}");
    let mut moved = json.clone();
    moved["input"] = "/somewhere/else/scene.ply".into();
    moved["jobs"][0]["bucket"] = "/somewhere/else/bucket.bin".into();
    assert!(Plan::parse(&moved.to_string(), "plan").is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn no_edit_of_a_plan_makes_a_job_or_the_merge_panic() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 240,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[40; 32]),
    );
    let cases: Vec<(PathBuf, serde_json::Value, Vec<String>)> = [
        ("bucketed", ply::Format::BinaryLittleEndian, Method::Batch),
        ("whole", ply::Format::Ascii, Method::Variation),
    ]
    .into_iter()
    .map(|(name, format, method)| {
        let dir = folder(name);
        let json = planned(&dir, format, method);
        let mut all = Vec::new();
        pointers(&json, String::new(), &mut all);
        // Every field but the jobs', and the fields of three of the jobs.
        let last = json["jobs"].as_array().unwrap().len() - 1;
        let kept = |p: &String| match p.strip_prefix("/jobs/") {
            Some(rest) => [0, 1, last]
                .iter()
                .any(|k| rest.split('/').next() == Some(&k.to_string())),
            None => true,
        };
        all.retain(kept);
        (dir, json, all)
    })
    .collect();
    let values = replacements();
    runner
        .run(
            &(
                0..cases.len(),
                any::<prop::sample::Index>(),
                0..values.len() + 1,
                any::<bool>(),
            ),
            |(case, field, value, seal)| {
                let (dir, json, fields) = &cases[case];
                let pointer = &fields[field.index(fields.len())];
                let mut edited = json.clone();
                let (parent, key) = pointer.rsplit_once('/').unwrap_or(("", pointer));
                match (values.get(value), edited.pointer_mut(parent)) {
                    (Some(v), _) if !pointer.is_empty() => {
                        *edited.pointer_mut(pointer).unwrap() = v.clone()
                    }
                    (None, Some(serde_json::Value::Object(map))) => {
                        map.remove(key);
                    }
                    (None, Some(serde_json::Value::Array(items))) => {
                        items.remove(key.parse::<usize>().unwrap());
                    }
                    _ => edited = serde_json::Value::Null,
                }
                let Ok(mut plan) = serde_json::from_value::<Plan>(edited.clone()) else {
                    return Ok(()); // not a plan at all: `Plan::parse` names it
                };
                plan.at = "edited".into();
                if seal {
                    plan.digest = plan.content_digest();
                }
                let outcome =
                    std::panic::catch_unwind(|| (plan.check().err(), run_everything(&plan, dir)));
                let Ok((refused, _)) = outcome else {
                    panic!(
                        "{pointer} = {:?} (sealed again: {seal}) panicked",
                        values.get(value)
                    );
                };
                let path_only = pointer == "/input"
                    || pointer.starts_with("/buckets")
                    || pointer.ends_with("/bucket");
                if !seal && !path_only && edited != *json {
                    let refused = refused.map(|e| e.to_string()).unwrap_or_default();
                    prop_assert!(
                        refused.contains("edited since it was planned"),
                        "{pointer}: {refused}"
                    );
                }
                Ok(())
            },
        )
        .unwrap();
    for (dir, ..) in cases {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

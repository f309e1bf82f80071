//! Whole runs of the `vdamp` binary (one integration test binary for the CLI).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::{Command, Output};

fn vdamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vdamp")).args(args).output().expect("vdamp runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vdamp-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn simulate_writes_a_vdamp_log() {
    let out = tmp("sim.csv");
    let run = vdamp(&["simulate", "--condition", "front_degraded", "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("# format: vdamp-log-1"));
    assert!(text.contains("# wheelbase_m: 2.791\n"));
    assert!(text.contains("# condition: front_degraded\n"));
    assert!(text.contains("\nt,ax,ay,az,wx,wy,wz\n"));
    // 8 s at 100 Hz plus the first sample.
    let rows = text.lines().filter(|l| !l.starts_with('#')).count() - 1;
    assert_eq!(rows, 801);
}

#[test]
fn simulate_is_deterministic_with_a_seed() {
    let a = vdamp(&["simulate", "--noise", "--seed", "7", "--out", "-"]);
    let b = vdamp(&["simulate", "--noise", "--seed", "7", "--out", "-"]);
    let c = vdamp(&["simulate", "--noise", "--seed", "8", "--out", "-"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
}

#[test]
fn simulate_refuses_invalid_parameters() {
    for (args, needle) in [
        (vec!["simulate", "--speed-kmh", "0", "--out", "-"], "speed_kmh"),
        (vec!["simulate", "--speed-kmh", "NaN", "--out", "-"], "speed_kmh"),
        (vec!["simulate", "--damper", "1,1,1", "--out", "-"], "four values"),
        (vec!["simulate", "--damper", "1,1,1,-1", "--out", "-"], "damper_state[RR]"),
        (vec!["simulate", "--bump-height-mm", "-5", "--out", "-"], "bump.height_m"),
    ] {
        let run = vdamp(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(run.stdout.is_empty());
    }
}

#[test]
fn simulate_refuses_a_bad_vehicle_file_with_position() {
    let path = tmp("bad_vehicle.json");
    let dump = vdamp(&["simulate", "--print-vehicle"]);
    assert!(dump.status.success());
    let json = String::from_utf8(dump.stdout).unwrap().replace("\"mass_kg\": 1639.0", "\"mass_kg\": -1639.0");
    std::fs::write(&path, &json).unwrap();
    let run = vdamp(&["simulate", "--vehicle", path.to_str().unwrap(), "--out", "-"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("mass_kg"));
    std::fs::write(&path, "{ \"mass_kg\": 1500,\n  \"wheelbase_m\": oops }").unwrap();
    let run = vdamp(&["simulate", "--vehicle", path.to_str().unwrap(), "--out", "-"]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("bad_vehicle.json:2:"), "{err}");
}

/// Runs from the workspace root so paths in golden files are stable.
fn vdamp_at_root(args: &[&str]) -> Output {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    Command::new(env!("CARGO_BIN_EXE_vdamp")).args(args).current_dir(root).output().expect("vdamp runs")
}

/// Compares with `tests/golden/NAME`; `VDAMP_BLESS=1` rewrites the golden file instead.
fn golden(name: &str, actual: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name);
    if std::env::var_os("VDAMP_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(actual, expected, "golden file {name} differs (VDAMP_BLESS=1 to accept)");
}

fn fixture_logs() -> Vec<String> {
    ["intact", "front_degraded", "rear_degraded"].iter().map(|n| format!("fixtures/logs/{n}.csv")).collect()
}

#[test]
fn check_text_golden_and_exit_codes() {
    let logs = fixture_logs();
    let all: Vec<&str> = std::iter::once("check").chain(logs.iter().map(String::as_str)).collect();
    let run = vdamp_at_root(&all);
    assert_eq!(run.status.code(), Some(1), "a degraded axle fails");
    golden("check_logs.txt", &String::from_utf8(run.stdout).unwrap());
    let intact = vdamp_at_root(&["check", &logs[0]]);
    assert_eq!(intact.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&intact.stdout).contains(": intact\n"));
}

#[test]
fn check_json_golden_and_schema() {
    let logs = fixture_logs();
    let args: Vec<&str> = ["check", "--format", "json"]
        .into_iter()
        .chain(logs.iter().map(String::as_str))
        .chain(["fixtures/bad/gap.csv"])
        .collect();
    let run = vdamp_at_root(&args);
    assert_eq!(run.status.code(), Some(2), "a refused log makes the run exit 2");
    let text = String::from_utf8(run.stdout).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["schema"], "vdamp-check-2");
    let verdicts: Vec<&str> =
        json["results"].as_array().unwrap().iter().map(|r| r["verdict"].as_str().unwrap()).collect();
    assert_eq!(verdicts, ["intact", "front_degraded", "rear_degraded", "refused"]);
    assert!(json["results"][3]["reason"].as_str().unwrap().contains("row 11, column 1"));
    assert!(
        json["results"][1]["front"]["k"].as_f64().unwrap() > json["results"][1]["front"]["limit"].as_f64().unwrap()
    );
    golden("check_logs.json", &text);
}

#[test]
fn check_refuses_every_bad_fixture() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let mut names: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| std::path::Path::new(n).extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")))
        .collect();
    names.sort();
    assert!(names.len() >= 25, "{} bad fixtures", names.len());
    let mut report = String::new();
    for name in &names {
        let path = format!("fixtures/bad/{name}");
        let run = vdamp_at_root(&["check", &path]);
        assert_eq!(run.status.code(), Some(2), "{name} must be refused");
        let stdout = String::from_utf8(run.stdout).unwrap();
        assert!(stdout.starts_with(&format!("{path}: refused\n")), "{name}: {stdout}");
        let stderr = String::from_utf8(run.stderr).unwrap();
        assert!(stderr.starts_with(&format!("error: {path}: ")), "{name}: {stderr}");
        report.push_str(&stdout);
    }
    golden("bad.txt", &report);
}

#[test]
fn check_quiet_and_usage_errors() {
    let run = vdamp_at_root(&["check", "--quiet", "fixtures/bad/gap.csv"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(run.stderr.is_empty(), "--quiet keeps stderr empty");
    let run = vdamp_at_root(&["check", "--wheelbase", "9", "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(2));
    let run = vdamp_at_root(&["check", "--limits", "fixtures/logs/intact.csv", "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("invalid limits file"));
    let run = vdamp_at_root(&["check"]);
    assert_eq!(run.status.code(), Some(2));
}

#[test]
fn check_plots_svg_and_png() {
    let out = tmp("crossing.svg");
    let run = vdamp_at_root(&["check", "--plot", out.to_str().unwrap(), "fixtures/logs/front_degraded.csv"]);
    assert_eq!(run.status.code(), Some(1));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("front oscillation") && svg.contains("<polyline"));
    let png = tmp("crossing.png");
    let run = vdamp_at_root(&["check", "--plot", png.to_str().unwrap(), "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000);
    let run = vdamp_at_root(&["check", "--plot", "out.pdf", "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(2));
}

#[test]
fn check_reads_other_loggers() {
    // Another logger's layout: renamed columns, deg/s and g, no metadata.
    let src = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/logs/intact.csv"))
        .unwrap();
    let mut out = String::from("time,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n");
    for line in src.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let g = 9.806_65;
        let d = 180.0 / std::f64::consts::PI;
        writeln!(out, "{},{},{},{},{},{},{}", v[0], v[1] / g, v[2] / g, v[3] / g, v[4] * d, v[5] * d, v[6] * d)
            .unwrap();
    }
    let path = tmp("other_logger.csv");
    std::fs::write(&path, out).unwrap();
    let p = path.to_str().unwrap();
    let no_wheelbase =
        vdamp(&["check", p, "--columns", "t=time,ax=acc_x,ay=acc_y,az=acc_z,wx=gyro_x,wy=gyro_y,wz=gyro_z"]);
    assert_eq!(no_wheelbase.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&no_wheelbase.stderr).contains("--wheelbase"));
    let run = vdamp(&[
        "check",
        p,
        "--wheelbase",
        "2.791",
        "--gyro-unit",
        "deg/s",
        "--accel-unit",
        "g",
        "--columns",
        "t=time,ax=acc_x,ay=acc_y,az=acc_z,wx=gyro_x,wy=gyro_y,wz=gyro_z",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8(run.stdout).unwrap();
    let direct = String::from_utf8(vdamp_at_root(&["check", "fixtures/logs/intact.csv"]).stdout).unwrap();
    // Same verdict and the same K to the printed precision.
    assert_eq!(text.lines().nth(3), direct.lines().nth(3));
}

#[test]
fn fleet_table_json_and_bad_registry() {
    let run = vdamp(&["fleet", "--top", "5"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let table = String::from_utf8(run.stdout).unwrap();
    let ranked: Vec<&str> =
        table.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).collect();
    assert!(ranked.len() >= 5, "{table}");
    let run = vdamp(&["fleet", "--top", "3", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(json["distributions"][0]["vehicles"].as_array().unwrap().len(), 20);
    // A registry with a broken tire size is refused with file:row:column.
    let src =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fleet/registry.csv"))
            .unwrap();
    let broken: String =
        src.lines().take(4).collect::<Vec<_>>().join("\n").replacen("205/55 R16", "205/55 X16", 1) + "\n";
    let path = tmp("broken_registry.csv");
    std::fs::write(&path, broken).unwrap();
    let run = vdamp(&["fleet", "--registry", path.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("broken_registry.csv:3:11"), "{err}");
}

#[test]
fn fleet_plot_takes_an_image_file_or_a_directory() {
    // An *.svg or *.png name: the three plots on one page in that file.
    for (name, magic) in [("fleet_plot.png", &b"\x89PNG"[..]), ("fleet_plot.svg", &b"<svg"[..])] {
        let out = tmp(name);
        let _ = std::fs::remove_file(&out);
        let run = vdamp(&["fleet", "--top", "3", "--plot", out.to_str().unwrap()]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.windows(magic.len()).take(200).any(|w| w == magic), "{name} is not its kind of image");
    }
    // A directory: one SVG per plot.
    let dir = tmp("fleet_plots");
    let run = vdamp(&["fleet", "--top", "3", "--plot", dir.to_str().unwrap()]);
    assert!(run.status.success());
    for file in ["distributions.svg", "axle_concepts.svg", "mass_wheelbase.svg"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    // Another image's name is refused, and no directory of that name is made.
    let out = tmp("fleet_plot.jpg");
    let run = vdamp(&["fleet", "--top", "3", "--plot", out.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("takes an *.svg or *.png file") && err.contains("fleet_plot.jpg"), "{err}");
    assert!(!out.exists(), "no directory named after the file is made");
}

#[test]
fn inputs_are_read_no_further_than_the_size_limit_even_from_a_device() {
    for args in [
        &["check", "/dev/zero"][..],
        &["check", "--limits", "/dev/zero", "fixtures/logs/intact.csv"],
        &["fleet", "--registry", "/dev/zero"],
        &["simulate", "--vehicle", "/dev/zero", "--out", "-"],
    ] {
        let run = vdamp_at_root(args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("/dev/zero") && err.contains("67108864"), "{args:?}: {err}");
    }
}

#[test]
fn sweep_threads_are_bounded() {
    let run = vdamp_at_root(&["sweep", "--top", "1", "--threads", "100000", "--out", "-"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--threads"));
}

#[test]
fn a_column_mapping_that_makes_two_columns_collide_is_refused() {
    let run = vdamp_at_root(&["check", "--columns", "az=wy", "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("`az=wy`"));
}

#[test]
fn validate_help_names_its_own_schema() {
    let run = vdamp(&["validate", "--help"]);
    let help = String::from_utf8_lossy(&run.stdout);
    assert!(help.contains("vdamp-validate-1") && !help.contains("vdamp-check-2"), "{help}");
}

/// Every file of a directory, sorted by name, with its bytes.
fn dir_files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().into_string().unwrap(), std::fs::read(e.path()).unwrap())
        })
        .collect();
    files.sort();
    files
}

fn simulate_random(n: &str, seed: &str, mix: &str, dir: &std::path::Path) {
    let _ = std::fs::remove_dir_all(dir);
    let out = dir.to_str().unwrap();
    let run = vdamp(&["simulate", "--quiet", "--random", n, "--seed", seed, "--mix", mix, "--out", out]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.stderr.is_empty(), "--quiet");
}

#[test]
fn simulate_random_is_deterministic_labelled_and_a_prefix() {
    let (a, b, short) = (tmp("random-a"), tmp("random-b"), tmp("random-short"));
    simulate_random("8", "7", "axle_pairs", &a);
    simulate_random("8", "7", "axle_pairs", &b);
    simulate_random("3", "7", "axle_pairs", &short);
    let files = dir_files(&a);
    assert_eq!(files.len(), 9, "8 logs and labels.csv");
    assert_eq!(files, dir_files(&b), "same N and seed: byte-identical files");
    // A smaller set is a prefix of a larger one: same logs, same first label rows.
    for (name, bytes) in dir_files(&short) {
        let other = &files.iter().find(|f| f.0 == name).unwrap().1;
        if name == "labels.csv" {
            assert!(other.starts_with(&bytes), "labels of 3 are a prefix of labels of 8");
        } else {
            assert_eq!(&bytes, other, "{name}");
        }
    }
    let labels = std::fs::read_to_string(a.join("labels.csv")).unwrap();
    let lines: Vec<&str> = labels.lines().collect();
    assert_eq!(lines.len(), 9);
    let header: Vec<&str> = lines[0].split(',').collect();
    for column in [
        "file",
        "condition",
        "damper_fl",
        "damper_fr",
        "damper_rl",
        "damper_rr",
        "mass_kg",
        "wheelbase_m",
        "speed_kmh",
        "angle_deg",
        "bump_shape",
        "bump_height_mm",
        "bump_length_mm",
        "friction_front_n",
        "gyro_noise_rad_s",
        "misalignment_pitch_deg",
        "case_seed",
    ] {
        assert!(header.contains(&column), "labels.csv has no {column}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (i, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        assert_eq!(cells[col("file")], format!("log-{i:04}.csv"));
        let condition = ["intact", "front_degraded", "rear_degraded", "both_degraded"][i % 4];
        assert_eq!(cells[col("condition")], condition);
        let front: f64 = cells[col("damper_fl")].parse().unwrap();
        assert_eq!(front == 0.0, condition.starts_with("front") || condition.starts_with("both"));
        let mass: f64 = cells[col("mass_kg")].parse().unwrap();
        assert!((900.0..=2600.0).contains(&mass));
        // Sorted by name: labels.csv first, then the logs.
        let log = std::str::from_utf8(&files[i + 1].1).unwrap();
        assert!(log.starts_with("# format: vdamp-log-1\n"));
        assert!(log.contains(&format!("# condition: {condition}\n")));
    }
    // The default mix is the service one: the same cars, crossings and boxes with other dampers.
    let service = tmp("random-service");
    let _ = std::fs::remove_dir_all(&service);
    let run = vdamp(&["simulate", "--quiet", "--random", "8", "--seed", "7", "--out", service.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let service_labels = std::fs::read_to_string(service.join("labels.csv")).unwrap();
    let conditions: Vec<&str> =
        service_labels.lines().skip(1).map(|l| l.split(',').nth(col("condition")).unwrap()).collect();
    assert_eq!(
        conditions,
        [
            "intact",
            "fl_degraded",
            "front_degraded",
            "rl_degraded",
            "intact",
            "front_partial",
            "rear_degraded",
            "both_degraded"
        ]
    );
    for (pair, other) in lines[1..].iter().zip(service_labels.lines().skip(1)) {
        let (pair, other): (Vec<&str>, Vec<&str>) = (pair.split(',').collect(), other.split(',').collect());
        assert_eq!(pair[col("mass_kg")..], other[col("mass_kg")..], "only the dampers differ");
    }
    let bad = vdamp(&["simulate", "--mix", "service", "--out", a.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2), "--mix needs --random");
    let bad = vdamp(&["simulate", "--random", "2", "--speed-kmh", "9", "--out", a.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2), "--random draws its own speeds");
    let bad = vdamp(&["simulate", "--random", "2", "--out", "-"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn validate_counts_every_log_of_a_random_set() {
    let dir = tmp("random-validate");
    simulate_random("8", "7", "axle_pairs", &dir);
    let run = vdamp(&["validate", dir.to_str().unwrap(), "--format", "json"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stderr).contains("validate: 8/8 logs"), "progress on stderr");
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(json["schema"], "vdamp-validate-1");
    assert_eq!(json["method"], "combined");
    assert_eq!(json["logs"], 8);
    let rows = json["confusion"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let mut sum = 0;
    for (row, truth) in rows.iter().zip(["intact", "front_degraded", "rear_degraded", "both_degraded"]) {
        assert_eq!(row["truth"], truth);
        let counts = row["counts"].as_object().unwrap();
        assert_eq!(counts.len(), 5);
        let total: u64 = counts.values().map(|v| v.as_u64().unwrap()).sum();
        assert_eq!(row["total"].as_u64().unwrap(), total);
        assert_eq!(total, 2, "two logs of each condition in a set of 8");
        sum += total;
    }
    assert_eq!(sum, 8);
    let (judged, refused) = (json["judged"].as_u64().unwrap(), json["refused"].as_u64().unwrap());
    assert_eq!(judged + refused, 8);
    assert_eq!(json["refusals"]["logs"].as_array().unwrap().len() as u64, refused);
    let by_condition = json["refusals"]["by_condition"].as_array().unwrap();
    assert_eq!(by_condition.iter().map(|r| r["logs"].as_u64().unwrap()).collect::<Vec<_>>(), [2, 2, 2, 2]);
    assert_eq!(by_condition.iter().map(|r| r["refused"].as_u64().unwrap()).sum::<u64>(), refused);
    // Each axle is intact in half the judged logs' truths and degraded in the other half.
    for axle in ["front", "rear"] {
        let a = &json["axles"][axle];
        let totals = a["specificity"]["total"].as_u64().unwrap() + a["sensitivity"]["total"].as_u64().unwrap();
        assert_eq!(totals, judged);
        // Each rate with its exact 95 % interval around it.
        for rate in [&a["specificity"], &a["sensitivity"]] {
            let [lo, hi] = [0, 1].map(|i| rate["interval_95"][i].as_f64().unwrap());
            let share = rate["rate"].as_f64().unwrap();
            assert!(0.0 <= lo && lo < share && share <= hi && hi <= 1.0, "{rate}");
        }
    }
    assert_eq!(json["accuracy"]["total"].as_u64().unwrap(), judged);
    let results = json["results"].as_array().unwrap();
    assert_eq!(results.len(), 8);
    assert_eq!(results[5]["file"], "log-0005.csv");
    assert_eq!(results[5]["truth"], "front_degraded");
    assert_eq!(results.iter().filter(|r| r["k"].is_array()).count() as u64, judged);
    // --quiet: no progress.
    let quiet = vdamp(&["validate", "--quiet", dir.to_str().unwrap()]);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(quiet.stderr.is_empty());
}

#[test]
fn validate_text_golden_on_the_committed_set() {
    let run = vdamp_at_root(&["validate", "--quiet", "fixtures/validation"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    golden("validate.txt", &String::from_utf8(run.stdout).unwrap());
}

#[test]
fn validate_breaks_the_judged_logs_down_by_a_labels_column() {
    // Speeds 7.079, 7.247, 7.947 and 10.814 km/h in two bins; two bump shapes.
    let run = vdamp_at_root(&["validate", "--quiet", "fixtures/validation", "--by", "speed_kmh", "--bins", "2"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(text.contains("by speed_kmh (bins of equal counts, judged logs):"), "{text}");
    assert!(text.contains("  7.079–7.247 ") && text.contains("  7.947–10.814 "), "{text}");
    let run = vdamp_at_root(&["validate", "--quiet", "--format", "json", "fixtures/validation", "--by", "bump_shape"]);
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let by = &json["by"];
    assert_eq!((by["column"].as_str(), by["numeric"].as_bool()), (Some("bump_shape"), Some(false)));
    let groups = by["groups"].as_array().unwrap();
    assert_eq!(groups.iter().map(|g| g["label"].as_str().unwrap()).collect::<Vec<_>>(), ["cosine", "trapezoid"]);
    // The groups split the judged logs and each axle's counts.
    let judged: u64 = groups.iter().map(|g| g["judged"].as_u64().unwrap()).sum();
    assert_eq!(judged, json["judged"].as_u64().unwrap());
    for axle in ["front", "rear"] {
        for rate in ["specificity", "sensitivity"] {
            let total: u64 = groups.iter().map(|g| g["axles"][axle][rate]["total"].as_u64().unwrap()).sum();
            assert_eq!(total, json["axles"][axle][rate]["total"].as_u64().unwrap(), "{axle} {rate}");
        }
    }
    assert!(groups[0]["range"].is_null());
    let plain = vdamp_at_root(&["validate", "--quiet", "--format", "json", "fixtures/validation"]);
    assert!(serde_json::from_slice::<serde_json::Value>(&plain.stdout).unwrap().get("by").is_none());
    // A column the labels do not have: exit 2, naming the file, row and column; --bins needs --by.
    let run = vdamp_at_root(&["validate", "fixtures/validation", "--by", "colour"]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("fixtures/validation/labels.csv:1:1: the header has no `colour` column"), "{err}");
    assert!(run.stdout.is_empty());
    assert_eq!(vdamp_at_root(&["validate", "fixtures/validation", "--bins", "3"]).status.code(), Some(2));
}

#[test]
fn validate_refuses_bad_labels_with_row_and_column_and_counts_unjudgeable_logs() {
    let dir = tmp("validate-labels");
    std::fs::create_dir_all(&dir).unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    std::fs::copy(root.join("logs/intact.csv"), dir.join("intact.csv")).unwrap();
    std::fs::copy(root.join("bad/gap.csv"), dir.join("gap.csv")).unwrap();
    let labels = dir.join("labels.csv");
    let d = dir.to_str().unwrap();
    for (text, needle) in [
        ("file,condition\nintact.csv,intact\ngap.csv,worn\n", "labels.csv:3:2: unknown condition \"worn\""),
        ("condition,file\nintact,intact.csv\nintact,missing.csv\n", "labels.csv:3:2: "),
        ("file,condition\nintact.csv\n", "labels.csv:2:2: 1 cells"),
        ("file,speed\nintact.csv,8\n", "labels.csv:1:1: the header has no `condition` column"),
    ] {
        std::fs::write(&labels, text).unwrap();
        let run = vdamp(&["validate", d]);
        assert_eq!(run.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(needle), "{text}: {err}");
        assert!(run.stdout.is_empty());
    }
    let run = vdamp(&["validate", d, "--labels", "/nonexistent/labels.csv"]);
    assert_eq!(run.status.code(), Some(2));
    // A log that is there but cannot be judged is data: refused and counted, exit 0.
    std::fs::write(&labels, "file,condition\nintact.csv,intact\ngap.csv,rear_degraded\n").unwrap();
    let run = vdamp(&["validate", "--quiet", d]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(text.contains("judged 1 of 2 logs, refused 1"), "{text}");
    assert!(text.contains("  gap.csv (rear_degraded): row 11, column 1"), "{text}");
}

/// Runs `vdamp sweep` with `args` into a fresh directory `name` and returns it.
fn sweep(name: &str, args: &[&str]) -> PathBuf {
    let dir = tmp(name);
    let _ = std::fs::remove_dir_all(&dir);
    let mut all = vec!["sweep", "--quiet", "--out", dir.to_str().unwrap()];
    all.extend_from_slice(args);
    let run = vdamp(&all);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    dir
}

fn read(dir: &std::path::Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

/// Runs the sweep of `args` and checks that it writes the committed `fixtures/limits/FIXTURE` byte for byte;
/// returns the sweep's directory.
fn assert_sweep_writes(name: &str, args: &[&str], fixture: &str) -> PathBuf {
    let dir = sweep(name, args);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/limits").join(fixture);
    let committed = std::fs::read_to_string(path).unwrap();
    let command = ["vdamp sweep"].into_iter().chain(args.iter().copied()).collect::<Vec<_>>().join(" ");
    assert!(
        read(&dir, "limits.json") == committed,
        "regenerate with `{command} --out DIR` and copy DIR/limits.json to fixtures/limits/{fixture}"
    );
    dir
}

#[test]
fn default_sweep_reproduces_the_compiled_in_limits() {
    let dir = assert_sweep_writes("sweep-default", &[], "default.json");
    let csv = read(&dir, "crossings.csv");
    // 178 parameter sets x 3 angles x 3 draws x 3 levels x 4 cases x 4 speeds, plus the header.
    assert_eq!(csv.lines().count(), 178 * 3 * 3 * 3 * 4 * 4 + 1);
    assert!(read(&dir, "summary.txt").contains("front limit"));
}

#[test]
fn service_sweep_reproduces_the_compiled_in_service_limits() {
    let args = ["--single", "--partial", "0.4", "--draws", "2", "--false-fail-weight", "100"];
    let dir = assert_sweep_writes("sweep-service", &args, "service.json");
    // 178 sets x 3 angles x 2 draws x 3 levels x 11 cases (the paper's 3, front / rear / all at 40 %, both
    // oil-empty, 4 single absorbers) x 4 speeds, plus the header.
    assert_eq!(read(&dir, "crossings.csv").lines().count(), 178 * 3 * 2 * 3 * 11 * 4 + 1);
}

#[test]
fn the_service_calibration_fails_single_worn_absorbers_the_default_passes() {
    let logs = ["fixtures/corners/fl_degraded.csv", "fixtures/corners/rr_degraded.csv"];
    let default = vdamp_at_root(&[&["check"][..], &logs[..]].concat());
    assert_eq!(default.status.code(), Some(0), "the paper's calibration passes both");
    let service = vdamp_at_root(&[&["check", "--limits", "builtin:service"][..], &logs[..]].concat());
    assert_eq!(service.status.code(), Some(1), "{}", String::from_utf8_lossy(&service.stderr));
    golden("check_service.txt", &String::from_utf8(service.stdout).unwrap());
    let json = vdamp_at_root(&[&["check", "--format", "json", "--limits", "builtin:service"][..], &logs[..]].concat());
    let json: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(json["limits_source"], "built-in service calibration (fixtures/limits/service.json)");
    let verdicts: Vec<&str> =
        json["results"].as_array().unwrap().iter().map(|r| r["verdict"].as_str().unwrap()).collect();
    assert_eq!(verdicts, ["front_degraded", "rear_degraded"]);
    let unknown = vdamp_at_root(&["check", "--limits", "builtin:nope", logs[0]]);
    assert_eq!(unknown.status.code(), Some(2));
    let err = String::from_utf8_lossy(&unknown.stderr);
    assert!(
        err.contains("unknown built-in limits \"builtin:nope\" (known: builtin:axle_pairs, builtin:service)"),
        "{err}"
    );
}

#[test]
fn sweep_output_does_not_depend_on_threads_or_shards() {
    let args = [
        "--top",
        "4",
        "--speeds-kmh",
        "7,9.5",
        "--angles-deg",
        "85,90",
        "--partial",
        "0.5",
        "--single",
        "--draws",
        "2",
    ];
    let one = sweep("sweep-1-thread", &[&args[..], &["--threads", "1"]].concat());
    let two = sweep("sweep-2-threads", &[&args[..], &["--threads", "2"]].concat());
    assert_eq!(read(&one, "crossings.csv"), read(&two, "crossings.csv"));
    assert_eq!(read(&one, "limits.json"), read(&two, "limits.json"));
    // 4 sets x 2 angles x 2 draws x 3 levels x (3 + 3 partial + both + 4 single cases) x 2 speeds.
    assert_eq!(read(&one, "crossings.csv").lines().count(), 4 * 2 * 2 * 3 * 11 * 2 + 1);
    let mut union = String::new();
    for shard in ["0/3", "1/3", "2/3"] {
        let part = read(
            &sweep(&format!("sweep-shard-{}", &shard[..1]), &[&args[..], &["--shard", shard]].concat()),
            "crossings.csv",
        );
        let mut lines = part.lines();
        let header = lines.next().unwrap();
        if union.is_empty() {
            union.push_str(header);
            union.push('\n');
        }
        for l in lines {
            union.push_str(l);
            union.push('\n');
        }
    }
    assert_eq!(union, read(&one, "crossings.csv"));
}

#[test]
fn a_paper_esd_sweep_writes_the_papers_limits_without_the_combined_model() {
    let args = [
        "--top",
        "3",
        "--speeds-kmh",
        "8.73",
        "--angles-deg",
        "90",
        "--no-both",
        "--ideal-box",
        "--nominal-conditions",
    ];
    let combined = sweep("sweep-method-combined", &args);
    let paper = sweep("sweep-method-paper", &[&args[..], &["--method", "paper_esd"]].concat());
    assert_eq!(read(&paper, "crossings.csv"), read(&combined, "crossings.csv"), "the method changes no crossing");
    let json = |dir: &PathBuf| -> serde_json::Value { serde_json::from_str(&read(dir, "limits.json")).unwrap() };
    let (p, c) = (json(&paper), json(&combined));
    assert_eq!(p["method"], "paper_esd");
    assert_eq!(c["method"], "combined");
    assert!(p.get("combined").is_none() && c.get("combined").is_some());
    assert!(p["selection"].get("combined_front").is_none() && c["selection"].get("combined_front").is_some());
    for key in ["front", "rear"] {
        assert_eq!(p[key], c[key], "the paper's limits do not depend on the fit");
        assert_eq!(p["selection"][key], c["selection"][key]);
    }
    assert!(read(&paper, "summary.txt").contains("front limit"));
    assert!(!read(&paper, "summary.txt").contains("combined"), "{}", read(&paper, "summary.txt"));
    assert!(read(&combined, "summary.txt").contains("front combined"));
    // `vdamp check` reads the file and judges by the paper's criterion; the combined method needs a model.
    let limits = paper.join("limits.json");
    let limits = limits.to_str().unwrap();
    let run = vdamp_at_root(&["check", "--format", "json", "--limits", limits, "fixtures/logs/front_degraded.csv"]);
    assert!(matches!(run.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&run.stderr));
    let out: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(out["method"], "paper_esd", "{out}");
    assert!(out["results"][0]["front"]["score"].is_null(), "{out}");
    let run = vdamp_at_root(&["check", "--method", "combined", "--limits", limits, "fixtures/logs/intact.csv"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--method paper_esd"));
}

#[test]
fn sweep_refuses_bad_options() {
    for (args, needle) in [
        (vec!["--top", "0"], "--top must be at least 1"),
        (vec!["--partial", "1.5"], "--partial 1.5"),
        (vec!["--speeds-kmh", "-3"], "speed_kmh"),
        (vec!["--shard", "3/3"], "needs 0 <= I < N"),
        (vec!["--bump", "cosine"], "--nominal-conditions"),
        (vec!["--nominal-conditions", "--bump-height-mm", "-5"], "height"),
    ] {
        let mut all = vec!["sweep", "--out", "/nonexistent-never-written"];
        all.extend(args);
        let run = vdamp(&all);
        assert_eq!(run.status.code(), Some(2), "{all:?}");
        assert!(
            String::from_utf8_lossy(&run.stderr).contains(needle),
            "{all:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
}

#[test]
fn sensitivity_csv_shape_plot_and_table_golden() {
    let svg = tmp("sensitivity.svg");
    let run = vdamp(&["sensitivity", "--quiet", "--format", "csv", "--plot", svg.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.stderr.is_empty(), "--quiet keeps stderr empty");
    let csv = String::from_utf8(run.stdout).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("condition,parameter,unit,base_value,metric,base,low,high,effect,error"));
    // Fields may be quoted (an error message with a comma).
    let split = |l: &str| -> Vec<String> {
        let (mut fields, mut cur, mut quoted) = (Vec::new(), String::new(), false);
        for c in l.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => fields.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        fields.push(cur);
        fields
    };
    let owned: Vec<Vec<String>> = lines.map(split).collect();
    let rows: Vec<Vec<&str>> = owned.iter().map(|r| r.iter().map(String::as_str).collect()).collect();
    let parameters: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[1]).collect();
    assert!(parameters.len() >= 40, "{} parameters", parameters.len());
    assert_eq!(rows.len(), 6 * parameters.len(), "six metrics per parameter");
    for r in &rows {
        assert_eq!(r.len(), 10, "{r:?}");
        assert_eq!(r[0], "intact");
        // A refused perturbed crossing has no effect, and says why in the error column.
        assert!(r[8].parse::<f64>().is_ok_and(f64::is_finite) || r[9].contains("refused"), "{r:?}");
    }
    // Rows come sorted by the largest |effect| of their parameter, parameters with a refused crossing first.
    let largest = |name: &str| {
        let mut rows = rows.iter().filter(|r| r[1] == name);
        if rows.clone().any(|r| r[8].parse::<f64>().is_err()) {
            return f64::INFINITY;
        }
        rows.try_fold(0.0_f64, |m, r| r[8].parse::<f64>().ok().map(|e| m.max(e.abs()))).unwrap_or(f64::INFINITY)
    };
    let order: Vec<&str> = rows.iter().step_by(6).map(|r| r[1]).collect();
    assert!(order.windows(2).all(|w| largest(w[0]) >= largest(w[1])), "{order:?}");
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("k_front") && svg.contains("<rect"));

    let run = vdamp(&["sensitivity"]);
    assert_eq!(run.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&run.stderr).contains("intact: "), "progress on stderr");
    golden("sensitivity.txt", &String::from_utf8(run.stdout).unwrap());

    for bad in [
        ["sensitivity", "--step-percent", "0"],
        ["sensitivity", "--plot", "out.pdf"],
        ["sensitivity", "--speed-kmh", "0.1"],
    ] {
        let run = vdamp(&bad);
        assert_eq!(run.status.code(), Some(2), "{bad:?}");
        assert!(run.stdout.is_empty(), "{bad:?}");
    }
}

/// The log a mirrored car records: lateral axes and the rates about x and z change sign.
fn mirrored(log: &str) -> String {
    let mut out = String::new();
    let mut header: Vec<String> = Vec::new();
    for line in log.lines() {
        if line.starts_with('#') {
            out.push_str(line);
        } else if header.is_empty() {
            header = line.split(',').map(str::to_string).collect();
            out.push_str(line);
        } else {
            let cells: Vec<String> = line
                .split(',')
                .zip(&header)
                .map(|(cell, name)| match name.as_str() {
                    "ay" | "wx" | "wz" => {
                        let v: f64 = cell.parse().unwrap();
                        format!("{}", -v)
                    }
                    _ => cell.to_string(),
                })
                .collect();
            out.push_str(&cells.join(","));
        }
        out.push('\n');
    }
    out
}

#[test]
fn a_box_on_the_right_judges_the_mirrored_car_like_the_car() {
    let original = tmp("oblique.csv");
    let run = vdamp(&[
        "simulate",
        "--condition",
        "rear_degraded",
        "--angle-deg",
        "82",
        "--noise",
        "--seed",
        "4",
        "--out",
        original.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let mirror = tmp("oblique-mirrored.csv");
    std::fs::write(&mirror, mirrored(&std::fs::read_to_string(&original).unwrap())).unwrap();
    let judge = |path: &PathBuf, side: &str| {
        let run = vdamp(&["check", path.to_str().unwrap(), "--box-side", side, "--format", "json"]);
        assert!(run.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&run.stderr));
        let mut doc: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        doc["results"][0]["file"] = serde_json::Value::Null;
        doc["results"][0].clone()
    };
    // The roll's sign is the side's: the mirror's signed roll values are the original's negated, all else the
    // same.
    let signed = ["roll_peak_rad_s", "roll_coupling", "roll_heave_coupling", "roll_climb_rad", "roll_climb_peak_rad_s"];
    let without_roll_sign = |mut doc: serde_json::Value| {
        let mut values = Vec::new();
        for a in ["front", "rear"] {
            for name in signed {
                values.push(doc[a][name].as_f64().expect("a roll value"));
                doc[a][name] = serde_json::Value::Null;
            }
        }
        (doc, values)
    };
    let (left, left_values) = without_roll_sign(judge(&original, "left"));
    let (mirrored_right, mirrored_values) = without_roll_sign(judge(&mirror, "right"));
    assert_eq!(mirrored_right, left);
    assert_eq!(mirrored_values, left_values.iter().map(|p| -p).collect::<Vec<_>>());
    // The side matters: judged as if on the left, the mirrored car's end evidence is another one.
    let (wrong, _) = without_roll_sign(judge(&mirror, "left"));
    assert_ne!(wrong["rear"]["end_late_ratio"], left["rear"]["end_late_ratio"]);
}

#[test]
fn a_log_without_az_is_judged_by_k_with_a_warning() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    // (The pitch-only detection refuses the intact example log as one axle only: it is the weaker one.)
    let text = std::fs::read_to_string(root.join("fixtures/logs/front_degraded.csv")).unwrap();
    let mut pitch_only = String::new();
    let mut columns = None;
    for line in text.lines() {
        if line.starts_with('#') {
            pitch_only.push_str(line);
        } else {
            let cells: Vec<&str> = line.split(',').collect();
            let (t, wy) = *columns.get_or_insert_with(|| {
                (cells.iter().position(|c| *c == "t").unwrap(), cells.iter().position(|c| *c == "wy").unwrap())
            });
            let _ = write!(pitch_only, "{},{}", cells[t], cells[wy]);
        }
        pitch_only.push('\n');
    }
    let path = tmp("pitch_only.csv");
    std::fs::write(&path, pitch_only).unwrap();
    let run = vdamp(&["check", path.to_str().unwrap(), "--format", "json"]);
    let doc: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let result = &doc["results"][0];
    let warnings = result["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("judged by the paper's criterion")), "{warnings:?}");
    for axle in ["front", "rear"] {
        assert!(result[axle]["score"].is_null());
        let (k, limit) = (result[axle]["k"].as_f64().unwrap(), result[axle]["limit"].as_f64().unwrap());
        assert_eq!(result[axle]["pass"].as_bool().unwrap(), k <= limit);
    }
}

#[test]
fn check_writes_an_inspection_report_per_log() {
    let dir = tmp("reports");
    let _ = std::fs::remove_dir_all(&dir);
    let one = tmp("front_degraded-report.html");
    let run =
        vdamp_at_root(&["check", "--quiet", "fixtures/logs/front_degraded.csv", "--report", one.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1), "{}", String::from_utf8_lossy(&run.stderr));
    let page = std::fs::read_to_string(&one).unwrap();
    for needle in [
        "<!DOCTYPE html>",
        "class=\"verdict fail\"",
        "The front axle's dampers are worn",
        "verdict <code>front_degraded</code>",
        "Score <b>11.05</b> against the threshold <b>0</b>",
        "intact cars of the sweep",
        "oil-empty cars of the sweep",
        "this car: 11.1",
        "front excitation",
    ] {
        assert!(page.contains(needle), "no {needle:?} in the report");
    }
    assert!(!page.contains("<script") && !page.contains("src=") && !page.contains("href="), "self-contained");
    // Several logs: one report each in the directory, a refusal's with what to do.
    let run = vdamp_at_root(&[
        "check",
        "--quiet",
        "fixtures/logs/intact.csv",
        "fixtures/bad/too_fast.csv",
        "--report",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2));
    let intact = std::fs::read_to_string(dir.join("intact.html")).unwrap();
    assert!(intact.contains("class=\"verdict pass\"") && intact.contains(">PASS<"));
    let refused = std::fs::read_to_string(dir.join("too_fast.html")).unwrap();
    assert!(refused.contains(">NO VERDICT<") && refused.contains("Too fast: 16.0 km/h"), "{refused}");
    assert!(refused.contains("What to do: drive over the bump again, square on and steadily at 7–9 km/h."));
    // The paper's method puts K against its limit on the scale.
    let paper = tmp("paper-report.html");
    let run = vdamp_at_root(&[
        "check",
        "--quiet",
        "--method",
        "paper_esd",
        "fixtures/logs/intact.csv",
        "--report",
        paper.to_str().unwrap(),
    ]);
    assert!(run.status.code().is_some());
    let page = std::fs::read_to_string(&paper).unwrap();
    assert!(page.contains("The paper's criterion K <b>212.6</b> against its limit <b>150.2</b>"), "{page}");
}

#[test]
fn check_report_names_that_cannot_work() {
    let file = tmp("taken.html");
    std::fs::write(&file, "x").unwrap();
    let twins = tmp("report-twins");
    for (args, needle) in [
        (
            vec![
                "check",
                "fixtures/logs/intact.csv",
                "fixtures/logs/rear_degraded.csv",
                "--report",
                file.to_str().unwrap(),
            ],
            "several logs need a directory",
        ),
        (
            vec![
                "check",
                "fixtures/logs/intact.csv",
                "./fixtures/logs/intact.csv",
                "--report",
                twins.to_str().unwrap(),
            ],
            "two logs are named intact",
        ),
    ] {
        let run = vdamp_at_root(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(needle), "{err}");
    }
}

/// The committed exports of `fixtures/logs/front_degraded.csv` in other loggers' layouts, each with the options
/// that read it (`fixtures/foreign/README.md`).
const FOREIGN: [(&str, &[&str]); 5] = [
    ("time_ms.csv", &["--time-unit", "ms"]),
    ("time_us.csv", &["--time-unit", "us"]),
    ("semicolon.csv", &["--delimiter", ";"]),
    ("tab.tsv", &["--delimiter", "tab"]),
    (
        "station_logger.csv",
        &[
            "--delimiter",
            ";",
            "--time-unit",
            "ms",
            "--gyro-unit",
            "deg/s",
            "--accel-unit",
            "g",
            "--wheelbase",
            "2.791",
            "--columns",
            "t=time_ms,ax=acc_x,ay=acc_y,az=acc_z,wx=gyro_x,wy=gyro_y,wz=gyro_z",
        ],
    ),
];

/// The report of `vdamp check` without its first line (which names the file).
fn without_file_line(stdout: &[u8]) -> String {
    String::from_utf8_lossy(stdout).lines().skip(1).fold(String::new(), |mut s, l| {
        let _ = writeln!(s, "{l}");
        s
    })
}

#[test]
fn other_loggers_are_refused_naming_the_option_and_read_with_it_as_the_vdamp_log() {
    let direct = vdamp_at_root(&["check", "fixtures/logs/front_degraded.csv"]);
    let mut report = String::new();
    for (name, options) in FOREIGN {
        let path = format!("fixtures/foreign/{name}");
        let run = vdamp_at_root(&["check", &path]);
        assert_eq!(run.status.code(), Some(2), "{name} without its options");
        let stderr = String::from_utf8(run.stderr).unwrap();
        assert!(stderr.starts_with(&format!("error: {path}: row ")), "{name}: {stderr}");
        assert!(stderr.contains(&format!("pass {} ", options[0])), "{name}: names its first option: {stderr}");
        report.push_str(&String::from_utf8(run.stdout).unwrap());
        let args: Vec<&str> = ["check", path.as_str()].into_iter().chain(options.iter().copied()).collect();
        let run = vdamp_at_root(&args);
        assert_eq!(run.status.code(), Some(1), "{name}: {}", String::from_utf8_lossy(&run.stderr));
        assert!(String::from_utf8_lossy(&run.stdout).starts_with(&format!("{path}: front_degraded\n")));
        // The same numbers as the vdamp log to the printed precision (the station logger's g and deg/s are
        // rounded to 7 digits).
        assert_eq!(without_file_line(&run.stdout), without_file_line(&direct.stdout), "{name}");
    }
    // Each further step of the station logger's options names the next one.
    let station = "fixtures/foreign/station_logger.csv";
    let steps = [
        (&["--delimiter", ";"][..], "map the file's column with --columns t=<name>"),
        (&["--delimiter", ";", "--columns", "t=time_ms,wy=gyro_y"], "`t` looks like milliseconds: pass --time-unit ms"),
        (&["--delimiter", ";", "--columns", "t=time_ms,wy=gyro_y", "--time-unit", "ms"], "pass --wheelbase"),
        (
            &[
                "--delimiter",
                ";",
                "--columns",
                "t=time_ms,wy=gyro_y,az=acc_z",
                "--time-unit",
                "ms",
                "--wheelbase",
                "2.791",
            ],
            "pass --gyro-unit deg/s",
        ),
        (
            &[
                "--delimiter",
                ";",
                "--columns",
                "t=time_ms,wy=gyro_y,az=acc_z",
                "--time-unit",
                "ms",
                "--wheelbase",
                "2.791",
                "--gyro-unit",
                "deg/s",
            ],
            "pass --accel-unit g",
        ),
    ];
    for (options, needle) in steps {
        let args: Vec<&str> = ["check", station].into_iter().chain(options.iter().copied()).collect();
        let run = vdamp_at_root(&args);
        assert_eq!(run.status.code(), Some(2), "{options:?}");
        let stdout = String::from_utf8(run.stdout).unwrap();
        assert!(stdout.contains(needle), "{options:?}: {stdout}");
        let _ = write!(report, "with {}:\n{stdout}", options.join(" "));
    }
    golden("foreign.txt", &report);
    for (option, value) in [("--time-unit", "min"), ("--delimiter", "."), ("--delimiter", ";;")] {
        let run = vdamp_at_root(&["check", option, value, "fixtures/logs/intact.csv"]);
        assert_eq!(run.status.code(), Some(2), "{option} {value}");
        assert!(String::from_utf8_lossy(&run.stderr).contains(&format!("error: {option}: invalid")), "{option}");
        assert!(run.stdout.is_empty());
    }
}

/// Runs `vdamp` from the workspace root with `stdin` as its standard input.
fn vdamp_with_stdin(args: &[&str], stdin: std::process::Stdio) -> Output {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    Command::new(env!("CARGO_BIN_EXE_vdamp")).args(args).current_dir(root).stdin(stdin).output().expect("vdamp runs")
}

#[test]
fn check_reads_a_log_from_stdin_with_the_size_limit() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let log = std::fs::File::open(root.join("fixtures/logs/front_degraded.csv")).unwrap();
    let run = vdamp_with_stdin(&["check", "-", "--format", "json"], log.into());
    assert_eq!(run.status.code(), Some(1), "{}", String::from_utf8_lossy(&run.stderr));
    let mut piped: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(piped["results"][0]["file"], "<stdin>");
    let file = vdamp_at_root(&["check", "fixtures/logs/front_degraded.csv", "--format", "json"]);
    let mut direct: serde_json::Value = serde_json::from_slice(&file.stdout).unwrap();
    piped["results"][0]["file"] = serde_json::Value::Null;
    direct["results"][0]["file"] = serde_json::Value::Null;
    assert_eq!(piped, direct);
    // Other options apply to stdin too; refusals name it.
    let tab = std::fs::File::open(root.join("fixtures/foreign/tab.tsv")).unwrap();
    let run = vdamp_with_stdin(&["check", "-"], tab.into());
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).starts_with("error: <stdin>: row 11: "));
    assert!(String::from_utf8_lossy(&run.stdout).starts_with("<stdin>: refused\n"));
    // An endless stdin is read no further than a file would be.
    let zero = std::fs::File::open("/dev/zero").unwrap();
    let run = vdamp_with_stdin(&["check", "-"], zero.into());
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("<stdin>") && err.contains("67108864"), "{err}");
    // Stdin can be read once.
    let run = vdamp_with_stdin(&["check", "-", "-"], std::process::Stdio::null());
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("more than once"));
    // Empty stdin is an empty log.
    let run = vdamp_with_stdin(&["check", "-"], std::process::Stdio::null());
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stdout).contains("row 1: empty file: no header line"));
}

/// A simulated crossing (`vdamp simulate --noise --seed SEED --condition CONDITION`) as text.
fn simulated(condition: &str, seed: &str) -> String {
    let run = vdamp(&["simulate", "--quiet", "--noise", "--seed", seed, "--condition", condition, "--out", "-"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    String::from_utf8(run.stdout).unwrap()
}

/// Spawns `vdamp ARGS` with piped stdin and stdout.
fn spawn_piped(args: &[&str]) -> std::process::Child {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    Command::new(env!("CARGO_BIN_EXE_vdamp"))
        .args(args)
        .current_dir(root)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("vdamp runs")
}

#[test]
fn watch_gives_each_cars_verdict_while_the_stream_goes_on() {
    use std::io::{BufRead as _, Write as _};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let first = simulated("front_degraded", "1");
    let second = simulated("rear_degraded", "1");
    let lines: Vec<String> = first.lines().chain(second.lines()).map(|l| format!("{l}\n")).collect();
    let first_len = first.lines().count();
    let mut child = spawn_piped(&["watch", "-"]);
    let mut stdin = child.stdin.take().unwrap();
    let written = Arc::new(AtomicUsize::new(0));
    let counter = Arc::clone(&written);
    let total = lines.len();
    // Ten times real time: ten 100 Hz samples every 10 ms.
    let writer = std::thread::spawn(move || {
        for chunk in lines.chunks(10) {
            stdin.write_all(chunk.concat().as_bytes()).unwrap();
            stdin.flush().unwrap();
            counter.fetch_add(chunk.len(), Ordering::SeqCst);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    });
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    let at_first_verdict = written.load(Ordering::SeqCst);
    assert_eq!(line, "<stdin> car 1: front_degraded\n");
    assert!(
        at_first_verdict < total,
        "the first verdict came before the second log was written ({at_first_verdict} lines of {first_len} + {})",
        total - first_len
    );
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut rest).unwrap();
    writer.join().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(1), "a degraded axle fails");
    assert!(rest.contains("<stdin> car 2: rear_degraded\n"), "{rest}");
    // Each car's report is `check`'s of its log.
    for (log, report) in [(&first, format!("{line}{rest}")), (&second, rest.clone())] {
        let path = tmp("watched.csv");
        std::fs::write(&path, log).unwrap();
        let checked = vdamp(&["check", path.to_str().unwrap()]);
        let body = without_file_line(&checked.stdout);
        assert!(report.contains(&body), "{report}\n---\n{body}");
    }
}

#[test]
fn watch_jsonl_holds_checks_numbers_for_each_car_of_a_concatenation() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let logs = fixture_logs();
    let stream = tmp("three_cars.csv");
    let text: String = logs.iter().map(|l| std::fs::read_to_string(root.join(l)).unwrap()).collect();
    std::fs::write(&stream, &text).unwrap();
    let run = vdamp(&["watch", stream.to_str().unwrap(), "--format", "jsonl"]);
    assert_eq!(run.status.code(), Some(1), "{}", String::from_utf8_lossy(&run.stderr));
    let cars: Vec<serde_json::Value> =
        String::from_utf8(run.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(cars.len(), 3);
    let mut args = vec!["check", "--format", "json"];
    args.extend(logs.iter().map(String::as_str));
    let checked: serde_json::Value = serde_json::from_slice(&vdamp_at_root(&args).stdout).unwrap();
    let mut first_row = 1;
    for (i, car) in cars.iter().enumerate() {
        assert_eq!(car["schema"], "vdamp-watch-1");
        assert_eq!(car["car"], i + 1);
        assert_eq!(car["row"], first_row);
        let decided = car["decided_row"].as_u64().unwrap();
        let end = std::fs::read_to_string(root.join(&logs[i])).unwrap().lines().count();
        assert!(decided < (first_row + end - 1) as u64, "car {} decided before its log's end", i + 1);
        first_row += end;
        let mut car = car.clone();
        for key in ["schema", "car", "row", "decided_row"] {
            car.as_object_mut().unwrap().remove(key);
        }
        car["file"] = checked["results"][i]["file"].clone();
        assert_eq!(car, checked["results"][i], "car {}", i + 1);
    }
}

#[test]
fn watch_writes_each_cars_report_as_check_does() {
    let dir = tmp("watch-reports");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut stream = String::new();
    for log in ["fixtures/logs/intact.csv", "fixtures/corners/fl_degraded.csv", "fixtures/bad/gap.csv"] {
        stream.push_str(&std::fs::read_to_string(root.join(log)).unwrap());
    }
    let stream_file = tmp("watch-reports-stream.csv");
    std::fs::write(&stream_file, &stream).unwrap();
    let run = vdamp_at_root(&[
        "watch",
        "--quiet",
        "--limits",
        "builtin:service",
        "--report",
        out,
        stream_file.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2), "the third car is refused");
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "watch-reports-stream-car-0001.html",
            "watch-reports-stream-car-0002.html",
            "watch-reports-stream-car-0003.html"
        ]
    );
    let page = |n: &str| std::fs::read_to_string(dir.join(n)).unwrap();
    assert!(page(&names[1]).contains("<svg"), "a judged car's report has its charts");
    // A one-car stream's report is the page `vdamp check --report` writes for the same file.
    let one = tmp("watch-report-one");
    let _ = std::fs::remove_dir_all(&one);
    let log = "fixtures/corners/fl_degraded.csv";
    let run =
        vdamp_at_root(&["watch", "--quiet", "--limits", "builtin:service", "--report", one.to_str().unwrap(), log]);
    assert_eq!(run.status.code(), Some(1));
    let checked = tmp("watch-report-check.html");
    let run =
        vdamp_at_root(&["check", "--quiet", "--limits", "builtin:service", "--report", checked.to_str().unwrap(), log]);
    assert_eq!(run.status.code(), Some(1));
    assert_eq!(
        std::fs::read_to_string(one.join("fl_degraded-car-0001.html")).unwrap(),
        std::fs::read_to_string(&checked).unwrap()
    );
    // A file where the directory should be.
    let run = vdamp_at_root(&["watch", "--report", checked.to_str().unwrap(), log]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("a stream needs a directory"));
}

#[test]
fn watch_refuses_a_bad_car_and_goes_on_with_the_next() {
    use std::io::Write as _;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let intact = std::fs::read_to_string(root.join("fixtures/logs/intact.csv")).unwrap();
    let broken = intact.replacen("\n0.500000,", "\n0.500000,abc", 1);
    assert_ne!(broken, intact);
    let ms = std::fs::read_to_string(root.join("fixtures/foreign/time_ms.csv")).unwrap();
    let stream = format!("{broken}{ms}{intact}# trailing comment\n");
    let mut child = spawn_piped(&["watch"]);
    child.stdin.take().unwrap().write_all(stream.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2), "refused cars make the run exit 2");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let row = intact.lines().position(|l| l.starts_with("0.500000,")).unwrap() + 1;
    assert!(
        stdout.starts_with(&format!("<stdin> car 1: refused\n  row {row}, column 2 (`ax`): not a number: ")),
        "{stdout}"
    );
    assert!(stderr.contains("error: <stdin> car 1: row"), "{stderr}");
    let second = intact.lines().count() + ms.lines().position(|l| l.starts_with("10,")).unwrap() + 1;
    assert!(
        stdout.contains(&format!(
            "<stdin> car 2: refused\n  row {second}, column 1 (`t`): the first interval is 10 s, where a stream at 100 \
             Hz has 0.01 s ± 10 %; `t` looks like milliseconds: pass --time-unit ms\n"
        )),
        "{stdout}"
    );
    assert!(stdout.contains("<stdin> car 3: intact\n"), "{stdout}");
    let last = intact.lines().count() * 2 + ms.lines().count() + 1;
    assert!(stdout.contains(&format!("<stdin> car 4: refused\n  row {last}: empty file: no header line")), "{stdout}");
    golden("watch_refusals.txt", &stdout);
    // With the time unit the second car is judged, in the stream as in a file.
    let mut child = spawn_piped(&["watch", "--time-unit", "ms", "--quiet"]);
    child.stdin.take().unwrap().write_all(ms.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stdout));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("<stdin> car 1: front_degraded\n"));
    assert!(out.stderr.is_empty());
    // A stream of ms read as s names the unit; an empty stream is an empty log; --follow needs a file.
    let mut child = spawn_piped(&["watch", "--wheelbase", "2.7"]);
    child.stdin.take().unwrap().write_all(b"t,wy\n0,0\n10,0\n20,0\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("pass --time-unit ms"));
    // An error after the verdict, in the car's last row, is warned of; the verdict stands.
    let last_row = intact.lines().last().unwrap();
    let tail_broken = intact.replace(last_row, &last_row.replacen(',', ",x", 1));
    let mut child = spawn_piped(&["watch"]);
    child.stdin.take().unwrap().write_all(tail_broken.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("<stdin> car 1: intact\n"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("warning: <stdin> car 1: row ") && stderr.contains("after its verdict"), "{stderr}");
    let run = vdamp_with_stdin(&["watch", "-"], std::process::Stdio::null());
    assert_eq!(run.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&run.stdout), "<stdin> car 1: refused\n  row 1: empty file: no header line\n");
    let run = vdamp_with_stdin(&["watch", "--follow", "-"], std::process::Stdio::null());
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--follow needs a file"));
    let run = vdamp(&["watch", "/nonexistent/stream.csv"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("/nonexistent/stream.csv: cannot read"));
}

#[test]
fn watch_follow_reads_a_file_as_it_grows() {
    use std::io::{BufRead as _, Write as _};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let log = std::fs::read_to_string(root.join("fixtures/logs/rear_degraded.csv")).unwrap();
    let path = tmp("growing.csv");
    let (head, tail) = log.split_at(log.len() / 3);
    std::fs::write(&path, head).unwrap();
    let mut child = spawn_piped(&["watch", "--follow", path.to_str().unwrap()]);
    std::thread::sleep(std::time::Duration::from_millis(200));
    let mut file = std::fs::OpenOptions::new().append(true).open(&path).unwrap();
    for chunk in tail.as_bytes().chunks(4096) {
        file.write_all(chunk).unwrap();
        file.flush().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    assert_eq!(line, format!("{} car 1: rear_degraded\n", path.display()));
    // Still following: no end of its own.
    std::thread::sleep(std::time::Duration::from_millis(200));
    assert!(child.try_wait().unwrap().is_none(), "--follow keeps reading at the end");
    child.kill().unwrap();
    let _ = child.wait();
    // Without --follow the file is read to its end and watch ends.
    let run = vdamp(&["watch", path.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
}

/// A measurement, not a test: the delay from writing the line whose sample completes a crossing to reading the
/// car's verdict, over ten cars written into `vdamp watch -` one line a millisecond (ten times real time).
/// `cargo test -p vdamp-cli --release --test cli -- --ignored watch_latency --nocapture`
#[test]
#[ignore = "a measurement: run it with --ignored"]
fn watch_latency() {
    use std::io::{BufRead as _, Write as _};
    let conditions = ["intact", "front_degraded", "rear_degraded", "both_degraded"];
    let stream: String = (0..10).map(|i| simulated(conditions[i % 4], &(i + 1).to_string())).collect();
    let lines: Vec<String> = stream.lines().map(|l| format!("{l}\n")).collect();
    let mut child = spawn_piped(&["watch", "-", "--format", "jsonl"]);
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let mut written = Vec::with_capacity(lines.len());
        for line in &lines {
            stdin.write_all(line.as_bytes()).unwrap();
            stdin.flush().unwrap();
            written.push(std::time::Instant::now());
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        written
    });
    let mut verdicts = Vec::new();
    for line in std::io::BufReader::new(child.stdout.take().unwrap()).lines() {
        let line = line.unwrap();
        let at = std::time::Instant::now();
        let json: serde_json::Value = serde_json::from_str(&line).unwrap();
        verdicts.push((json["decided_row"].as_u64().unwrap() as usize, json["verdict"].to_string(), at));
    }
    let written = writer.join().unwrap();
    let _ = child.wait();
    let mut delays: Vec<f64> =
        verdicts.iter().map(|(row, _, at)| at.duration_since(written[row - 1]).as_secs_f64() * 1e3).collect();
    for ((row, verdict, _), delay) in verdicts.iter().zip(&delays) {
        println!("row {row:>5}  {verdict:<16}  {delay:.2} ms");
    }
    delays.sort_by(f64::total_cmp);
    println!(
        "{} cars: delay from the deciding line to the verdict: median {:.2} ms, max {:.2} ms",
        delays.len(),
        delays[delays.len() / 2],
        delays[delays.len() - 1]
    );
    assert_eq!(verdicts.len(), 10);
}

#[test]
fn watch_follow_ends_when_the_file_is_truncated_and_takes_checks_options() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = tmp("truncated-while-followed.csv");
    std::fs::write(&path, std::fs::read(root.join("fixtures/logs/intact.csv")).unwrap()).unwrap();
    let mut child = spawn_piped(&["watch", "--follow", path.to_str().unwrap()]);
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut stdout, &mut line).unwrap();
    assert_eq!(line, format!("{} car 1: intact\n", path.display()));
    std::fs::write(&path, "t,wy\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("it was truncated or replaced"), "{err}");
    // The station logger's export, with check's options, streamed.
    let (_, options) = FOREIGN[4];
    let args: Vec<&str> =
        ["watch", "fixtures/foreign/station_logger.csv"].into_iter().chain(options.iter().copied()).collect();
    let run = vdamp_at_root(&args);
    assert_eq!(run.status.code(), Some(1), "{}", String::from_utf8_lossy(&run.stderr));
    let direct = vdamp_at_root(&["check", "fixtures/logs/front_degraded.csv"]);
    assert_eq!(without_file_line(&run.stdout), without_file_line(&direct.stdout));
    let run = vdamp_at_root(&["watch", "fixtures/foreign/station_logger.csv", "--time-unit", "h"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--time-unit: invalid time unit `h`"));
}

/// Splits a shell command line of words and single-quoted words (all the README's examples use).
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quoted, mut in_word) = (Vec::new(), String::new(), false, false);
    for c in line.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                in_word = true;
            }
            c if c.is_whitespace() && !quoted => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                }
                in_word = false;
            }
            c => {
                word.push(c);
                in_word = true;
            }
        }
    }
    if in_word {
        words.push(word);
    }
    words
}

#[test]
fn the_readmes_other_logger_examples_run_as_written() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let section = &readme[readme.find("## Other loggers").expect("the section")..];
    let block = section.split("```sh\n").nth(1).unwrap().split("```").next().unwrap();
    let commands: Vec<String> = block
        .replace("\\\n", " ")
        .lines()
        .map(|l| l.split(" # ").next().unwrap().trim().to_string())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(commands.len(), 5, "{commands:?}");
    let direct = vdamp_at_root(&["check", "fixtures/logs/front_degraded.csv"]);
    for command in &commands {
        let words = shell_words(command);
        assert_eq!(words[0], "vdamp", "{command}");
        let args: Vec<&str> = words[1..].iter().map(String::as_str).collect();
        let run = vdamp_at_root(&args);
        assert_eq!(run.status.code(), Some(1), "{command}: {}", String::from_utf8_lossy(&run.stderr));
        assert_eq!(without_file_line(&run.stdout), without_file_line(&direct.stdout), "{command}");
    }
}

#[test]
fn same_car_judges_the_car_by_its_crossings_mean_scores() {
    // Two crossings of the example car with its front left absorber oil-empty, at two speeds and boxes.
    let (a, b) = (tmp("same-car-a.csv"), tmp("same-car-b.csv"));
    for (path, speed, seed) in [(&a, "8.7", "1"), (&b, "7.4", "2")] {
        let run = vdamp(&[
            "simulate",
            "--damper",
            "0,1,1,1",
            "--speed-kmh",
            speed,
            "--noise",
            "--seed",
            seed,
            "--out",
            path.to_str().unwrap(),
        ]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    }
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let run = vdamp(&["check", a, b, "--same-car", "--limits", "builtin:service", "--format", "json"]);
    let doc: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let car = &doc["same_car"];
    assert_eq!(car["crossings"], 2);
    let scores: Vec<f64> =
        doc["results"].as_array().unwrap().iter().map(|r| r["front"]["score"].as_f64().unwrap()).collect();
    let mean = car["front"]["score"].as_f64().unwrap();
    assert!((mean - f64::midpoint(scores[0], scores[1])).abs() < 1e-12, "{mean} of {scores:?}");
    assert_eq!(car["verdict"], if mean > 0.0 { "front_degraded" } else { "intact" });
    assert_eq!(run.status.code(), Some(i32::from(mean > 0.0)));
    let range = car["front"]["damping_left"].as_array().expect("the same-car tables");
    assert!(range[0].as_f64() <= range[1].as_f64() && range[1].as_f64() <= range[2].as_f64());
    assert!(car["corners"]["fl"]["state"].is_string());
    // The text: the car after its logs.
    let text = vdamp(&["check", a, b, "--same-car", "--limits", "builtin:service"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("the same car, 2 crossings:"));
    // One log, or the paper's method, cannot be combined.
    let one = vdamp(&["check", a, "--same-car"]);
    assert_eq!(one.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&one.stderr).contains("--same-car needs two or more logs"));
    let paper = vdamp(&["check", a, b, "--same-car", "--method", "paper_esd"]);
    assert_eq!(paper.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&paper.stderr).contains("needs the combined method"));
}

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
    assert_eq!(json["schema"], "vdamp-check-1");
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

#[test]
fn default_sweep_reproduces_the_compiled_in_limits() {
    let dir = sweep("sweep-default", &[]);
    let committed =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/limits/default.json"))
            .unwrap();
    assert_eq!(
        read(&dir, "limits.json"),
        committed,
        "regenerate with `vdamp sweep --out DIR` and copy DIR/limits.json"
    );
    let csv = read(&dir, "crossings.csv");
    // 178 parameter sets x 3 levels x 3 cases, plus the header.
    assert_eq!(csv.lines().count(), 178 * 9 + 1);
    assert!(read(&dir, "summary.txt").contains("front limit"));
}

#[test]
fn sweep_output_does_not_depend_on_threads_or_shards() {
    let args = ["--top", "4", "--speeds-kmh", "7,9.5", "--partial", "0.5", "--single"];
    let one = sweep("sweep-1-thread", &[&args[..], &["--threads", "1"]].concat());
    let two = sweep("sweep-2-threads", &[&args[..], &["--threads", "2"]].concat());
    assert_eq!(read(&one, "crossings.csv"), read(&two, "crossings.csv"));
    assert_eq!(read(&one, "limits.json"), read(&two, "limits.json"));
    // 4 sets x 3 levels x (3 + 2 partial + 4 single cases) x 2 speeds.
    assert_eq!(read(&one, "crossings.csv").lines().count(), 4 * 3 * 9 * 2 + 1);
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
fn sweep_refuses_bad_options() {
    for (args, needle) in [
        (vec!["--top", "0"], "--top must be at least 1"),
        (vec!["--partial", "1.5"], "--partial 1.5"),
        (vec!["--speeds-kmh", "-3"], "speed_kmh"),
        (vec!["--shard", "3/3"], "needs 0 <= I < N"),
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

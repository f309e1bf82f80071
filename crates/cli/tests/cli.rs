//! Whole runs of the `vdamp` binary (one integration test binary for the CLI).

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

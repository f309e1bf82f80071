//! The faults corpus (`fixtures/faults/`): every faulted copy of a clean log is refused naming its cause, or
//! judged exactly as its clean copy. A fault never changes a verdict silently.

use std::path::{Path, PathBuf};

use vdamp_core::criterion::CriterionConfig;
use vdamp_core::judge::{Judge, Rejection, DEFAULT_LIMITS_JSON};
use vdamp_core::log::{read, ReadOptions};
use vdamp_core::sweep::limits::parse_limits;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn judge() -> Judge {
    let limits = parse_limits(DEFAULT_LIMITS_JSON, "built-in").expect("the compiled-in limits parse");
    let method = limits.method(None).expect("the compiled-in method");
    Judge::new(limits.limits(), method, CriterionConfig::default(), None)
}

/// A judged log: its verdict and the front and rear scores.
#[derive(Debug)]
struct Judged {
    verdict: &'static str,
    scores: [f64; 2],
}

impl Judged {
    /// The same verdict, and scores that differ by less than the 7 significant digits of a log's cells move
    /// them.
    fn agrees_with(&self, clean: &Judged) -> bool {
        self.verdict == clean.verdict && self.scores.iter().zip(clean.scores).all(|(a, b)| (a - b).abs() < 1e-4)
    }
}

/// What the judge makes of a file: its verdict and scores, or the refusal's kind (the reader's error kind or
/// the criterion's refusal, as their `Debug` names them).
fn outcome(judge: &mut Judge, path: &Path) -> Result<Judged, String> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let log = read(&bytes, &ReadOptions::default()).map_err(|e| format!("{:?}", e.kind))?;
    match judge.judge(&log) {
        Ok(j) => Ok(Judged {
            verdict: j.evaluation.condition.name(),
            scores: [j.evaluation.front.score, j.evaluation.rear.score].map(|s| s.expect("the combined method scores")),
        }),
        Err(Rejection::Refusal(r)) => Err(format!("{r:?}")),
        Err(Rejection::Log(e)) => Err(format!("{:?}", e.kind)),
    }
}

#[test]
fn each_faulted_copy_is_refused_naming_its_cause_or_judged_as_its_clean_copy() {
    let dir = root().join("faults");
    let manifest = std::fs::read_to_string(dir.join("manifest.csv")).expect("manifest.csv");
    let mut judge = judge();
    let mut listed = Vec::new();
    let (mut refused, mut same) = (0, 0);
    for line in manifest.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let [file, clean, fault, expected] = cells[..] else { panic!("manifest row {line:?}") };
        listed.push(file.to_string());
        let clean = outcome(&mut judge, &root().join("logs").join(clean)).expect("the clean copy is judged");
        let faulted = outcome(&mut judge, &dir.join(file));
        if expected == "same" {
            let agrees = faulted.as_ref().is_ok_and(|f| f.agrees_with(&clean));
            assert!(agrees, "{file} ({fault}) must be judged as its clean copy {clean:?}, is {faulted:?}");
            same += 1;
        } else {
            let kind = expected.strip_prefix("refused:").unwrap_or_else(|| panic!("{file}: expected {expected:?}"));
            match faulted {
                Err(got) => assert!(got.starts_with(kind), "{file} ({fault}): refused as {got}, not {kind}"),
                Ok(got) => panic!("{file} ({fault}) judged ({got:?}), must be refused as {kind}"),
            }
            refused += 1;
        }
    }
    assert!(refused >= 20 && same >= 4, "{refused} refused, {same} same");
    // Every faulted copy in the folder is in the manifest.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if Path::new(&name).extension().is_some_and(|e| e == "csv") && name != "manifest.csv" {
            assert!(listed.contains(&name), "{name} is not in manifest.csv");
        }
    }
}

//! learning_bench --quick: the tables come out as markdown and JSON, every figure finite
//! with its interval, the learning curves start at the random policy (a fresh learner's
//! Gibbs policy is uniform), and in the default arena trials last what the paper reports
//! while learning beats the random start on both sides.

use std::process::Command;

#[test]
fn quick_bench_writes_finite_tables_with_curves() {
    let dir = std::env::temp_dir().join(format!("learning_bench_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_learning_bench"))
        .args(["--quick", "--threads", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("run learning_bench");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("learning.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(dir.join("learning.md")).unwrap();
    assert!(
        md.contains("Table 2") && md.contains("Learning curves"),
        "{md}"
    );
    assert!(!md.contains("NaN"), "{md}");
    let figs = doc["figures"].as_array().unwrap();
    let get = |name: &str| {
        figs.iter()
            .find(|f| f["name"] == name)
            .unwrap_or_else(|| panic!("{name} missing"))
    };
    for f in figs {
        assert_eq!(f["n"], 2, "{f}");
        assert!(f["mean"].as_f64().is_some_and(f64::is_finite), "{f}");
        assert!(f["ci95"].as_f64().is_some_and(f64::is_finite), "{f}");
    }
    // Curve point 0: a fresh learner plays the random policy, in all three rate modes.
    let start = get("curve WoLF L v R at 0")["mean"].as_f64().unwrap();
    for mode in ["WoLF", "Slow", "Fast"] {
        for side in ["L v R", "R v L"] {
            let v = get(&format!("curve {mode} {side} at 0"))["mean"]
                .as_f64()
                .unwrap();
            assert_eq!(v, start, "{mode} {side}");
        }
    }
    assert!(get("curve WoLF R v L at 400").is_object());
    let len = get("R v R mean trial length (s)")["mean"].as_f64().unwrap();
    assert!((2.7..7.2).contains(&len), "R v R trials last {len} s");
    assert!(get("attacker gain L v R - R v R")["mean"].as_f64().unwrap() > 0.0);
    assert!(get("defender gain R v R - R v L")["mean"].as_f64().unwrap() > 0.0);
    assert_eq!(doc["game"]["avoidance"], true);
    let _ = std::fs::remove_dir_all(&dir);
}

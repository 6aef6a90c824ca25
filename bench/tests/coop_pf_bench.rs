//! coop_pf_bench's configurations do what their names say: the paper's swarm filters run
//! their full iterations every update, ours stop early, the ablation without the density
//! step costs exactly one evaluation per particle and iteration, and the tables are written.

use std::process::Command;

#[test]
fn configurations_and_outputs() {
    let dir = std::env::temp_dir().join(format!("coop_pf_bench_test_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_coop_pf_bench"))
        .args(["--seeds", "3", "--steps", "12", "--no-equal-time", "--out"])
        .arg(&dir)
        .output()
        .expect("run coop_pf_bench");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("coop_pf.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(dir.join("coop_pf.md")).unwrap();
    let sections = doc["sections"].as_array().unwrap();
    assert_eq!(sections.len(), 2, "two motions, equal particles only");
    for s in sections {
        let f = |name: &str| {
            s["filters"]
                .as_array()
                .unwrap()
                .iter()
                .find(|x| x["filter"] == name)
                .unwrap_or_else(|| panic!("{name} missing"))
                .clone()
        };
        let num = |x: &serde_json::Value, k: &str| x[k].as_f64().unwrap();
        assert_eq!(num(&f("PF"), "iterations_per_update"), 0.0);
        for name in [
            "PSO-PF (paper)",
            "PDPSO-PF (paper)",
            "PDPSO-PF (paper, no density)",
        ] {
            assert_eq!(num(&f(name), "iterations_per_update"), 10.0, "{name}");
        }
        // N (100) at the start and per iteration: nothing added or removed without the step.
        assert_eq!(
            num(&f("PDPSO-PF (paper, no density)"), "evaluations_per_update"),
            1100.0
        );
        // The density step adds particles (evaluated on arrival) when swarms grow.
        assert!(num(&f("PDPSO-PF (paper)"), "evaluations_per_update") > 1100.0);
        for name in [
            "PSO-PF (ours)",
            "PDPSO-PF (ours)",
            "PSO-PF (eq. 18, stop 0.6)",
        ] {
            let it = num(&f(name), "iterations_per_update");
            assert!(it < 10.0, "{name}: {it}");
        }
        for x in s["filters"].as_array().unwrap() {
            let (m, ci) = (num(x, "mse_mean"), num(x, "mse_ci95"));
            assert!(
                m.is_finite() && m > 0.0 && ci.is_finite() && ci >= 0.0,
                "{x}"
            );
        }
        assert_eq!(s["paired"].as_array().unwrap().len(), 10);
    }
    assert!(
        md.contains("| PDPSO-PF (paper, no density) | 100 |"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

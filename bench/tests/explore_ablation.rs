//! explore_bench --ablations does what its variants say, on one short run each: sigma fixed
//! gives one alpha for every plan, sigma normalised by the A-opt median puts alpha near 2,
//! the shipped A-opt plans at alphas in the hundreds (the issue the ablation measures), and
//! the tables are written without NaN means.

use std::process::Command;

#[test]
fn variants_act_as_named_and_tables_are_written() {
    let dir = std::env::temp_dir().join(format!("explore_ablation_test_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_explore_bench"))
        .args([
            "--ablations",
            "--world",
            "office",
            "--seeds",
            "1",
            "--budget",
            "30",
            "--start",
            "1.5,8,0",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("run explore_bench");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ablation.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(dir.join("ablation.md")).unwrap();
    assert_eq!(
        doc["maps"].as_array().unwrap().len(),
        1,
        "--world office: one map"
    );
    let doc = &doc["maps"][0];
    assert_eq!(doc["map"], "office");
    let variants = doc["variants"].as_array().unwrap();
    let labels: Vec<&str> = variants
        .iter()
        .map(|v| v["label"].as_str().unwrap())
        .collect();
    assert_eq!(
        labels,
        [
            "SH",
            "A-opt",
            "A-opt, p'=0.5",
            "A-opt, sigma fixed",
            "A-opt, sigma/median"
        ]
    );
    let median = doc["median_sigma"].as_f64().unwrap();
    assert!(median > 0.0 && median < 1.0, "{median}");
    let alpha = |i: usize, k: &str| variants[i]["chosen_alpha"][k].as_f64().unwrap();
    assert!(variants[0]["chosen_alpha"].is_null(), "SH has no alpha");
    assert!(alpha(1, "p50") > 20.0, "shipped A-opt: {}", alpha(1, "p50"));
    assert_eq!(alpha(3, "p5"), alpha(3, "p95"), "fixed sigma: one alpha");
    assert!((alpha(3, "p50") - (1.0 + 1.0 / median)).abs() < 1e-9 * alpha(3, "p50"));
    assert!(
        alpha(4, "p50") > 1.2 && alpha(4, "p50") < 5.0,
        "normalised: {}",
        alpha(4, "p50")
    );
    for v in variants {
        assert_eq!(v["runs"], 1, "{v}");
        for k in ["pose_p75", "explored", "free", "occupied", "balanced"] {
            let m = v[k]["mean"].as_f64().unwrap_or(f64::NAN);
            assert!((0.0..=1.0).contains(&m), "{}: {k} = {m}", v["label"]);
        }
        assert_eq!(v["vs_a_opt"].is_null(), v["label"] == "A-opt");
    }
    for l in &labels {
        assert!(
            md.contains(&format!("| {l} |")),
            "{l} missing from the markdown"
        );
    }
    assert!(md.contains("paper: 49.7 % less"));
    std::fs::remove_dir_all(&dir).ok();
}

//! controller_bench --ablations: the variants are what their names say, and the NN tuning's
//! effect is where the paper puts it: with four-times-too-large initial singletons it takes
//! the chattering out (torque variation and sliding-variable flips), at nominal singletons
//! on our integral surface it changes next to nothing.

use std::process::Command;

#[test]
fn tuning_acts_where_the_singletons_are_too_large() {
    let dir = std::env::temp_dir().join(format!("controller_ablation_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_controller_bench"))
        .args(["--ablations", "--ablation-seeds", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("run controller_bench");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("controller_ablation.json")).unwrap(),
    )
    .unwrap();
    let md = std::fs::read_to_string(dir.join("controller_ablation.md")).unwrap();
    let vs = doc["variants"].as_array().unwrap();
    assert_eq!(
        vs.len(),
        9,
        "2 surfaces x 2 scales x tuning on/off, and PID"
    );
    let find = |label: &str| {
        vs.iter()
            .find(|v| v["label"] == label)
            .unwrap_or_else(|| panic!("{label} missing"))
    };
    let num = |v: &serde_json::Value, k: &str| v[k]["mean"].as_f64().unwrap();
    for v in vs {
        assert_eq!(v["runs"], 6, "2 plants x 3 paths");
        assert!(md.contains(&format!("| {} |", v["label"].as_str().unwrap())));
    }
    let (on, off) = (
        find("SFSMNN integral, x4, tuning on"),
        find("SFSMNN integral, x4, tuning off"),
    );
    assert!(
        num(off, "torque_tv_per_s") > 5.0 * num(on, "torque_tv_per_s"),
        "{on} {off}"
    );
    assert!(num(off, "s_phi_flips_per_s") > 5.0 * num(on, "s_phi_flips_per_s"));
    let d = &on["on_minus_off_torque_tv_per_s"];
    assert!(
        d["mean"].as_f64().unwrap() + d["ci95"].as_f64().unwrap() < 0.0,
        "paired: {d}"
    );
    assert!(
        off["on_minus_off_torque_tv_per_s"].is_null(),
        "only on the on rows"
    );
    // Nominal singletons on the integral surface: tuning moves the cross-track error by
    // less than a millimetre.
    let n = find("SFSMNN integral, nominal, tuning on");
    let d = n["on_minus_off_rms_cross_track_m"]["mean"]
        .as_f64()
        .unwrap();
    assert!(d.abs() < 1e-3, "{d}");
    std::fs::remove_dir_all(&dir).ok();
}

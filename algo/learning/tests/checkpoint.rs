//! Checkpoints resume exactly; missing and corrupt files are errors.

use std::path::Path;

use multibot_game::Role;
use multibot_learning::checkpoint::{decode, encode, FORMAT_VERSION};
use multibot_learning::{load_policy, LearningError, Session, SessionConfig, TileConfig};

fn config() -> SessionConfig {
    SessionConfig {
        seed: 42,
        // A smaller table keeps the files small; the code paths are the same.
        tiles: TileConfig {
            table_bits: 14,
            ..TileConfig::default()
        },
        ..SessionConfig::default()
    }
}

fn assert_same(a: &Session, b: &Session) {
    assert_eq!(a.trial(), b.trial());
    for role in [Role::Attacker, Role::Defender] {
        let (x, y) = (a.agent(role), b.agent(role));
        assert_eq!(
            x.rng().get_word_pos(),
            y.rng().get_word_pos(),
            "{role:?} rng"
        );
        let (lx, ly) = (x.brain().learner().unwrap(), y.brain().learner().unwrap());
        assert_eq!(lx.counters(), ly.counters());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(lx.theta()), bits(ly.theta()), "{role:?} theta");
        assert_eq!(
            bits(lx.theta_bar()),
            bits(ly.theta_bar()),
            "{role:?} theta_bar"
        );
        assert_eq!(bits(lx.w()), bits(ly.w()), "{role:?} w");
        assert_eq!(lx.visits(), ly.visits());
    }
}

#[test]
fn train_n_save_resume_m_equals_train_n_plus_m() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("policy.mbgw");
    let (n, m) = (40, 30);
    let mut straight = Session::self_play(config()).unwrap();
    straight.run_quiet(n).unwrap();
    let first = straight.clone();
    let tail_straight = straight.run_quiet(m).unwrap();

    first.save(&path).unwrap();
    // The atomic write leaves only the target (no temporary file).
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("policy.mbgw")]);
    let mut resumed = Session::load(&path).unwrap();
    assert_same(&first, &resumed);
    let tail_resumed = resumed.run_quiet(m).unwrap();
    assert_same(&straight, &resumed);
    assert_eq!(
        tail_straight.attacker_return_sum.to_bits(),
        tail_resumed.attacker_return_sum.to_bits()
    );
    assert_eq!(tail_straight.scored, tail_resumed.scored);
    // Learning happened (the comparison is not of two empty learners).
    let l = resumed.attacker().brain().learner().unwrap();
    assert!(l.counters().actor_updates > 100 && l.used_features() > 100);

    // The policy of one role, frozen, for running it live.
    let (cfg, brain) = load_policy(&path, Role::Defender).unwrap();
    assert_eq!(cfg, config());
    assert_eq!(brain.name(), "fixed");
}

#[test]
fn missing_corrupt_and_foreign_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.mbgw");
    assert!(matches!(
        Session::load(&missing),
        Err(LearningError::Io { .. })
    ));

    let mut s = Session::self_play(config()).unwrap();
    s.run_quiet(3).unwrap();
    let bytes = encode(&s);
    let p = Path::new("mem");
    assert!(decode(&bytes, p).is_ok());

    // One flipped bit in the payload: checksum.
    let mut flipped = bytes.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x10;
    let e = decode(&flipped, p).unwrap_err();
    assert!(matches!(e, LearningError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("checksum"), "{e}");

    // Truncated.
    let e = decode(&bytes[..bytes.len() - 7], p).unwrap_err();
    assert!(matches!(e, LearningError::Corrupt { .. }), "{e}");
    assert!(decode(&bytes[..10], p).is_err());

    // Not a checkpoint.
    let e = decode(b"{\"theta\": [1, 2, 3]} and then some more bytes", p).unwrap_err();
    assert!(e.to_string().contains("magic"), "{e}");

    // A future version.
    let mut future = bytes.clone();
    future[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    assert!(matches!(
        decode(&future, p),
        Err(LearningError::UnsupportedVersion { .. })
    ));

    // On disk: a corrupt file is an error, and a failed load leaves the error's path.
    let path = dir.path().join("bad.mbgw");
    std::fs::write(&path, &flipped).unwrap();
    let e = Session::load(&path).unwrap_err().to_string();
    assert!(e.contains("bad.mbgw") && e.contains("corrupt"), "{e}");

    // A session of random players has no policy to run.
    let r = Session::new(
        config(),
        multibot_learning::Brain::Random,
        multibot_learning::Brain::Random,
    )
    .unwrap();
    let rp = dir.path().join("random.mbgw");
    r.save(&rp).unwrap();
    assert!(matches!(
        load_policy(&rp, Role::Attacker),
        Err(LearningError::NoLearner { .. })
    ));
}

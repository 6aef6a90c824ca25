//! Versioned, checksummed binary checkpoints of a whole session, written atomically.
//!
//! Layout (little endian):
//!
//! | bytes | content                                        |
//! |-------|------------------------------------------------|
//! | 8     | magic `MBGRAWLF`                               |
//! | 4     | format version (u32, [`FORMAT_VERSION`])       |
//! | 8     | payload length (u64)                           |
//! | 4     | CRC-32 (IEEE) of the payload                   |
//! | n     | payload                                        |
//!
//! Payload: the session configuration (every float as its IEEE bits; version 2 appends the
//! arena's obstacle avoidance, which version 1 files lack and load without), the trial counter,
//! then per agent (attacker, defender): brain kind, generator (seed, stream, word
//! position), and for a learner its configuration, counters, and the vectors `theta`,
//! `theta_bar`, visit counts and `w`. Eligibility traces are not stored: checkpoints are
//! taken between trials, where traces are empty. Loading reproduces the session bit for
//! bit, so training resumes exactly. Writes go to a temporary file in the same directory,
//! are synced, then renamed over the target (atomic on POSIX file systems).

use std::fs;
use std::path::Path;

use multibot_game::{GameConfig, Role};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::agent::{AgentConfig, Brain};
use crate::error::{LearningError, Result};
use crate::grawolf::{GraWoLF, GraWoLFConfig, LearnerCounters, RateMode};
use crate::session::{Session, SessionConfig};
use crate::tiles::TileConfig;

/// File magic.
pub const MAGIC: &[u8; 8] = b"MBGRAWLF";
/// The checkpoint format version this build writes (it also reads version 1, from before
/// the arena had obstacle avoidance: such a session plays without it).
pub const FORMAT_VERSION: u32 = 2;
const HEADER: usize = 24;

#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u128(&mut self, x: u128) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
}

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> std::result::Result<&'a [u8], String> {
        if self.data.len() - self.pos < n {
            return Err(format!("truncated payload at byte {}", self.pos));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self) -> std::result::Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> std::result::Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn u64(&mut self) -> std::result::Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn u128(&mut self) -> std::result::Result<u128, String> {
        Ok(u128::from_le_bytes(
            self.take(16)?.try_into().expect("16 bytes"),
        ))
    }
    fn f64(&mut self) -> std::result::Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn bool(&mut self) -> std::result::Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("bad boolean {b}")),
        }
    }
}

fn write_learner_config(w: &mut Writer, c: &GraWoLFConfig) {
    for x in [
        c.gamma,
        c.lambda,
        c.critic_rate,
        c.critic_decay,
        c.win_rate,
        c.lose_rate,
        c.actor_decay,
        c.trace_cutoff,
    ] {
        w.f64(x);
    }
    w.u8(match c.rate_mode {
        RateMode::Wolf => 0,
        RateMode::Slow => 1,
        RateMode::Fast => 2,
    });
}

fn read_learner_config(r: &mut Reader) -> std::result::Result<GraWoLFConfig, String> {
    let mut x = [0.0; 8];
    for v in &mut x {
        *v = r.f64()?;
    }
    let rate_mode = match r.u8()? {
        0 => RateMode::Wolf,
        1 => RateMode::Slow,
        2 => RateMode::Fast,
        m => return Err(format!("bad rate mode {m}")),
    };
    Ok(GraWoLFConfig {
        gamma: x[0],
        lambda: x[1],
        critic_rate: x[2],
        critic_decay: x[3],
        win_rate: x[4],
        lose_rate: x[5],
        actor_decay: x[6],
        trace_cutoff: x[7],
        rate_mode,
    })
}

fn write_config(w: &mut Writer, c: &SessionConfig) {
    let g = &c.game;
    for x in [
        g.goal_center.x,
        g.goal_center.y,
        g.goal_radius,
        g.trial_duration,
        g.attacker_distance,
        g.max_speed,
        g.max_acceleration,
        g.latency,
        g.robot_radius,
        c.frame_dt,
        c.agent.decision_period,
        c.agent.line_factor,
        c.agent.max_distance,
        c.agent.max_speed,
    ] {
        w.f64(x);
    }
    w.u8(c.agent.predict_own_state as u8);
    w.u64(c.tiles.tilings as u64);
    w.f64(c.tiles.distance_tile);
    w.f64(c.tiles.velocity_tile);
    w.u32(c.tiles.table_bits);
    write_learner_config(w, &c.learner);
    w.u64(c.seed);
    w.u8(g.avoidance as u8);
    w.f64(g.avoidance_margin);
}

fn read_config(r: &mut Reader, version: u32) -> std::result::Result<SessionConfig, String> {
    let mut x = [0.0; 14];
    for v in &mut x {
        *v = r.f64()?;
    }
    let predict_own_state = r.bool()?;
    let tilings = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
    let tiles = TileConfig {
        tilings,
        distance_tile: r.f64()?,
        velocity_tile: r.f64()?,
        table_bits: r.u32()?,
    };
    let learner = read_learner_config(r)?;
    let seed = r.u64()?;
    // Version 1 predates avoidance: its sessions played in the open arena.
    let (avoidance, avoidance_margin) = if version >= 2 {
        (r.bool()?, r.f64()?)
    } else {
        (false, GameConfig::open().avoidance_margin)
    };
    Ok(SessionConfig {
        game: GameConfig {
            goal_center: Vector2::new(x[0], x[1]),
            goal_radius: x[2],
            trial_duration: x[3],
            attacker_distance: x[4],
            max_speed: x[5],
            max_acceleration: x[6],
            latency: x[7],
            robot_radius: x[8],
            avoidance,
            avoidance_margin,
        },
        frame_dt: x[9],
        agent: AgentConfig {
            decision_period: x[10],
            line_factor: x[11],
            max_distance: x[12],
            max_speed: x[13],
            predict_own_state,
        },
        tiles,
        learner,
        seed,
    })
}

fn write_agent(w: &mut Writer, brain: &Brain, rng: &ChaCha8Rng) {
    w.u8(match brain {
        Brain::Random => 0,
        Brain::Fixed(_) => 1,
        Brain::Learning(_) => 2,
    });
    w.0.extend_from_slice(&rng.get_seed());
    w.u64(rng.get_stream());
    w.u128(rng.get_word_pos());
    if let Some(l) = brain.learner() {
        write_learner_config(w, l.config());
        let c = l.counters();
        w.u64(c.critic_updates);
        w.u64(c.actor_updates);
        w.u64(c.winning_updates);
        w.u64(l.table_size() as u64);
        for v in [l.theta(), l.theta_bar()] {
            v.iter().for_each(|x| w.f64(*x));
        }
        l.visits().iter().for_each(|x| w.u32(*x));
        l.w().iter().for_each(|x| w.f64(*x));
    }
}

fn read_agent(r: &mut Reader) -> std::result::Result<(u8, ChaCha8Rng, Option<GraWoLF>), String> {
    let kind = r.u8()?;
    if kind > 2 {
        return Err(format!("bad brain kind {kind}"));
    }
    let seed: [u8; 32] = r.take(32)?.try_into().expect("32 bytes");
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(r.u64()?);
    rng.set_word_pos(r.u128()?);
    if kind == 0 {
        return Ok((kind, rng, None));
    }
    let cfg = read_learner_config(r)?;
    let counters = LearnerCounters {
        critic_updates: r.u64()?,
        actor_updates: r.u64()?,
        winning_updates: r.u64()?,
    };
    let n = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
    if n.checked_mul(28).is_none_or(|b| b > r.data.len() - r.pos) {
        return Err(format!("learner table of {n} entries exceeds the payload"));
    }
    let vec_f64 = |r: &mut Reader| {
        (0..n)
            .map(|_| r.f64())
            .collect::<std::result::Result<Vec<_>, _>>()
    };
    let theta = vec_f64(r)?;
    let theta_bar = vec_f64(r)?;
    let visits = (0..n)
        .map(|_| r.u32())
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let w = vec_f64(r)?;
    let l = GraWoLF::from_parts(cfg, theta, theta_bar, visits, w, counters)
        .map_err(|e| e.to_string())?;
    Ok((kind, rng, Some(l)))
}

/// The checkpoint bytes of a session (header included).
pub fn encode(session: &Session) -> Vec<u8> {
    let mut w = Writer::default();
    write_config(&mut w, session.config());
    w.u64(session.trial());
    for role in [Role::Attacker, Role::Defender] {
        let a = session.agent(role);
        write_agent(&mut w, a.brain(), a.rng());
    }
    let payload = w.0;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Decodes checkpoint bytes; `path` only names the source in errors.
pub fn decode(bytes: &[u8], path: &Path) -> Result<Session> {
    let corrupt = |reason: String| LearningError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return Err(corrupt(
            "not a multibot-learning checkpoint (bad magic)".into(),
        ));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !(1..=FORMAT_VERSION).contains(&version) {
        return Err(LearningError::UnsupportedVersion {
            path: path.to_path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(corrupt(format!(
            "payload is {} bytes, header says {len}",
            payload.len()
        )));
    }
    if crc32fast::hash(payload) != crc {
        return Err(corrupt("checksum mismatch".into()));
    }
    let mut r = Reader {
        data: payload,
        pos: 0,
    };
    let parsed = (|| {
        let cfg = read_config(&mut r, version)?;
        let trial = r.u64()?;
        let a = read_agent(&mut r)?;
        let d = read_agent(&mut r)?;
        if r.pos != payload.len() {
            return Err(format!("{} trailing bytes", payload.len() - r.pos));
        }
        Ok((cfg, trial, a, d))
    })()
    .map_err(corrupt)?;
    let (cfg, trial, a, d) = parsed;
    let brain = |(kind, _, l): &(u8, ChaCha8Rng, Option<GraWoLF>)| match (kind, l) {
        (1, Some(l)) => Brain::Fixed(Box::new(l.clone())),
        (2, Some(l)) => Brain::Learning(Box::new(l.clone())),
        _ => Brain::Random,
    };
    Session::from_parts(cfg, trial, (brain(&a), a.1), (brain(&d), d.1))
        .map_err(|e| corrupt(format!("inconsistent contents: {e}")))
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> LearningError + '_ {
    move |source| LearningError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically ([`multibot_files::write_atomic`]: a temporary
/// file beside it, synced, renamed, the directory synced).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    multibot_files::write_atomic(path, bytes).map_err(io(path))
}

impl Session {
    /// Saves the session (both agents, counters, generators) atomically to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        write_atomic(path, &encode(self))
    }

    /// Loads a session saved by [`Session::save`]; a missing, truncated, corrupt or
    /// foreign file is an error.
    pub fn load(path: &Path) -> Result<Session> {
        let bytes = fs::read(path).map_err(io(path))?;
        decode(&bytes, path)
    }
}

/// Loads the policy of `role` from a checkpoint, frozen (for running a learned policy,
/// e.g. in a ROS node), with the session configuration it was trained under.
pub fn load_policy(path: &Path, role: Role) -> Result<(SessionConfig, Brain)> {
    let s = Session::load(path)?;
    let brain = s.agent(role).brain().frozen();
    if brain.learner().is_none() {
        return Err(LearningError::NoLearner { brain: "random" });
    }
    Ok((*s.config(), brain))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_1_files_load_as_the_open_arena_they_were_trained_in() {
        let cfg = SessionConfig {
            game: GameConfig::open(),
            seed: 4,
            ..SessionConfig::default()
        };
        let mut s = Session::self_play(cfg).unwrap();
        s.run_quiet(5).unwrap();
        let bytes = encode(&s);
        // A version-1 file: the same payload without the arena's avoidance fields (the
        // last 9 bytes of the configuration).
        let mut w = Writer::default();
        write_config(&mut w, s.config());
        let cfg_len = w.0.len();
        let mut payload = bytes[HEADER..].to_vec();
        payload.drain(cfg_len - 9..cfg_len);
        let mut v1 = MAGIC.to_vec();
        v1.extend_from_slice(&1u32.to_le_bytes());
        v1.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        v1.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        v1.extend_from_slice(&payload);
        let back = decode(&v1, Path::new("v1.mbgw")).unwrap();
        assert_eq!(back.config(), s.config());
        assert!(!back.config().game.avoidance);
        assert_eq!(encode(&back), bytes, "re-saved as version 2, bit for bit");
        // Version 0 is refused like a future one.
        let mut v0 = v1.clone();
        v0[8..12].copy_from_slice(&0u32.to_le_bytes());
        assert!(matches!(
            decode(&v0, Path::new("v0")),
            Err(LearningError::UnsupportedVersion { .. })
        ));
    }
}

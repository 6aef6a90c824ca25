//! SLAM state files: the pose graph with every key scan, the odometry it was built on, and
//! what the facade needs to go on mapping (slam_toolbox's serialized pose graph).
//!
//! Format (little-endian): the magic `MBSLAM\0` and a version byte, then the graph (nodes
//! with their estimates and fixed flags, edges, priors), the key scans (geometry and raw
//! ranges; the matching points are recomputed from them with the loading configuration),
//! the odometry at each node, the recent odometry, the jump correction, the last raw
//! odometry, the last time, the beam count, and an FNV-1a 64-bit checksum of all of it: a
//! truncated, corrupted or foreign file is refused with the reason, never half-loaded.
//!
//! Resuming ([`Slam::from_state`]): the first odometry after loading decides how the saved
//! session continues. Time at or after the saved state's (less 1 s): the same odometry
//! frame (the node was restarted under a running robot): the motion since is real and is
//! applied. Time earlier (a new session: the simulator or the robot restarted): the robot is
//! taken to be at the first node's pose, slam_toolbox's "start at dock", with a weak
//! odometry prior so that scan matching and loop closure place it; the saved map is kept in
//! both cases.

use std::collections::VecDeque;
use std::path::Path;

use nalgebra::Matrix3;

use crate::error::{Result, SlamError};
use crate::graph::{EdgeKind, PoseGraph};
use crate::scan::{scan_points, thin, KeyScan, ScanGeometry};
use crate::se2::{is_finite, pose, to_vector, Se2};
use crate::slam::{Resume, Slam, SlamConfig};

const MAGIC: &[u8; 7] = b"MBSLAM\0";
const VERSION: u8 = 1;
/// Bound on any count read from a file (nodes, edges, beams), against absurd allocations.
const MAX_COUNT: u64 = 50_000_000;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[derive(Default)]
struct Out(Vec<u8>);

impl Out {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn pose(&mut self, p: &Se2) {
        let v = to_vector(p);
        (0..3).for_each(|k| self.f64(v[k]));
    }
    fn opt_pose(&mut self, p: &Option<Se2>) {
        match p {
            Some(p) => {
                self.u8(1);
                self.pose(p);
            }
            None => self.u8(0),
        }
    }
    fn matrix(&mut self, m: &Matrix3<f64>) {
        m.iter().for_each(|&v| self.f64(v));
    }
}

struct In<'a> {
    bytes: &'a [u8],
    at: usize,
    what: &'a str,
}

impl<'a> In<'a> {
    fn bad(&self, reason: impl Into<String>) -> SlamError {
        SlamError::Parse {
            path: self.what.to_string(),
            line: 0,
            reason: format!("{} (at byte {})", reason.into(), self.at),
        }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.bytes.len() - self.at < n {
            return Err(self.bad("truncated"));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn count(&mut self, what: &str) -> Result<usize> {
        let n = self.u64()?;
        if n > MAX_COUNT {
            return Err(self.bad(format!("{what}: count {n} is absurd")));
        }
        Ok(n as usize)
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn finite(&mut self, what: &str) -> Result<f64> {
        let v = self.f64()?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.bad(format!("{what}: non-finite value")))
        }
    }
    fn pose(&mut self, what: &str) -> Result<Se2> {
        let (x, y, t) = (self.finite(what)?, self.finite(what)?, self.finite(what)?);
        Ok(pose(x, y, t))
    }
    fn opt_pose(&mut self, what: &str) -> Result<Option<Se2>> {
        match self.u8()? {
            0 => Ok(None),
            1 => Ok(Some(self.pose(what)?)),
            b => Err(self.bad(format!("{what}: bad flag {b}"))),
        }
    }
    fn matrix(&mut self, what: &str) -> Result<Matrix3<f64>> {
        let mut v = [0.0; 9];
        for x in &mut v {
            *x = self.finite(what)?;
        }
        Ok(Matrix3::from_column_slice(&v))
    }
    fn flag(&mut self, what: &str) -> Result<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(self.bad(format!("{what}: bad flag {b}"))),
        }
    }
}

impl Slam {
    /// The whole state as bytes (see the module docs).
    pub fn to_state(&self) -> Vec<u8> {
        let mut o = Out::default();
        o.0.extend_from_slice(MAGIC);
        o.u8(VERSION);
        let g = &self.graph;
        o.u64(g.poses.len() as u64);
        for (p, &fixed) in g.poses.iter().zip(&g.fixed) {
            o.pose(p);
            o.u8(fixed as u8);
        }
        o.u64(g.edges.len() as u64);
        for e in &g.edges {
            o.u64(e.from as u64);
            o.u64(e.to as u64);
            o.pose(&e.measurement);
            o.matrix(&e.information);
            o.u8(match e.kind {
                EdgeKind::Odometry => 0,
                EdgeKind::LoopClosure => 1,
            });
            o.u8(e.robust as u8);
        }
        o.u64(g.priors.len() as u64);
        for p in &g.priors {
            o.u64(p.node as u64);
            o.pose(&p.mean);
            o.matrix(&p.information);
        }
        o.u64(self.scans.len() as u64);
        for s in &self.scans {
            let gm = &s.geometry;
            [gm.angle_min, gm.angle_increment, gm.range_max, gm.range_min]
                .iter()
                .for_each(|&v| o.f64(v));
            o.u64(s.ranges.len() as u64);
            for r in &s.ranges {
                o.0.extend_from_slice(&r.to_le_bytes());
            }
        }
        for p in &self.node_odometry {
            o.opt_pose(p);
        }
        o.u64(self.odometry.len() as u64);
        for (t, p) in &self.odometry {
            o.f64(*t);
            o.pose(p);
        }
        o.pose(&self.correction);
        o.opt_pose(&self.last_raw);
        o.f64(self.last_time);
        o.u64(self.beams.map_or(0, |b| b as u64));
        o.u8(self.jump_pending as u8);
        let sum = fnv1a(&o.0);
        o.u64(sum);
        o.0
    }

    /// A SLAM with `config` that goes on from a state written by [`Slam::to_state`]
    /// (`what` names the source in errors). The key scans' matching points are recomputed
    /// with `config`'s laser mount and spacing.
    pub fn from_state(config: SlamConfig, bytes: &[u8], what: &str) -> Result<Slam> {
        let mut s = Slam::new(config)?;
        let mut r = In { bytes, at: 0, what };
        if bytes.len() < MAGIC.len() + 1 + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(r.bad("not a multibot SLAM state file"));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err(r.bad("checksum mismatch (truncated or corrupted)"));
        }
        r.bytes = body;
        r.take(MAGIC.len())?;
        let version = r.u8()?;
        if version != VERSION {
            return Err(r.bad(format!("version {version}, this build reads {VERSION}")));
        }
        let n = r.count("nodes")?;
        let mut g = PoseGraph::new();
        for _ in 0..n {
            let p = r.pose("node pose")?;
            let fixed = r.flag("fixed")?;
            let id = g.add_node(p)?;
            g.set_fixed(id, fixed)?;
        }
        let m = r.count("edges")?;
        for _ in 0..m {
            let (from, to) = (r.count("edge from")?, r.count("edge to")?);
            let meas = r.pose("edge measurement")?;
            let info = r.matrix("edge information")?;
            let kind = match r.u8()? {
                0 => EdgeKind::Odometry,
                1 => EdgeKind::LoopClosure,
                k => return Err(r.bad(format!("edge kind {k}"))),
            };
            let robust = r.flag("robust")?;
            let e = g.add_edge(from, to, meas, info, kind)?;
            g.set_robust(e, robust)?;
        }
        let np = r.count("priors")?;
        for _ in 0..np {
            let node = r.count("prior node")?;
            let mean = r.pose("prior mean")?;
            let info = r.matrix("prior information")?;
            g.add_prior(node, mean, info)?;
        }
        let ns = r.count("scans")?;
        if ns != n {
            return Err(r.bad(format!("{ns} scans for {n} nodes")));
        }
        let mut scans = Vec::with_capacity(ns);
        for _ in 0..ns {
            let geometry = ScanGeometry {
                angle_min: r.f64()?,
                angle_increment: r.f64()?,
                range_max: r.f64()?,
                range_min: r.f64()?,
            };
            geometry
                .validate()
                .map_err(|e| r.bad(format!("scan geometry: {e}")))?;
            let beams = r.count("beams")?;
            let raw = r.take(beams.checked_mul(4).ok_or_else(|| r.bad("beams"))?)?;
            let ranges: Vec<f32> = raw
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect();
            let points = thin(
                &scan_points(&ranges, &geometry, &config.base_from_laser),
                config.point_spacing,
            );
            scans.push(KeyScan {
                ranges,
                geometry,
                points,
            });
        }
        let mut node_odometry = Vec::with_capacity(n);
        for _ in 0..n {
            node_odometry.push(r.opt_pose("node odometry")?);
        }
        let no = r.count("odometry")?;
        let mut odometry = VecDeque::with_capacity(no);
        for _ in 0..no {
            let t = r.finite("odometry time")?;
            odometry.push_back((t, r.pose("odometry")?));
        }
        let correction = r.pose("correction")?;
        let last_raw = r.opt_pose("last odometry")?;
        let last_time = r.f64()?;
        if last_time.is_nan() || last_time == f64::INFINITY {
            return Err(r.bad("last time: not a time"));
        }
        let beams = r.count("beam count")?;
        let jump_pending = r.flag("jump pending")?;
        if r.at != r.bytes.len() {
            return Err(r.bad("trailing bytes"));
        }
        if !is_finite(&correction) {
            return Err(r.bad("correction: non-finite"));
        }
        s.graph = g;
        s.scans = scans;
        s.node_odometry = node_odometry;
        s.odometry = odometry;
        s.correction = correction;
        s.last_raw = last_raw;
        s.last_time = last_time;
        s.beams = (beams > 0).then_some(beams);
        s.jump_pending = jump_pending;
        s.resume = (!s.graph.is_empty() && last_time.is_finite()).then_some(Resume::Pending);
        Ok(s)
    }

    /// Writes [`Slam::to_state`] to `path` atomically (`multibot_files::write_atomic`).
    pub fn save_state(&self, path: &Path) -> Result<()> {
        multibot_files::write_atomic(path, &self.to_state()).map_err(|source| SlamError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// [`Slam::from_state`] from the file `path`.
    pub fn load_state(config: SlamConfig, path: &Path) -> Result<Slam> {
        let bytes = std::fs::read(path).map_err(|source| SlamError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Slam::from_state(config, &bytes, &path.display().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::{Edge, Prior};
    use crate::manhattan::rms_error;
    use crate::scenario::{run, run_restarted, RunResult, Scenario};
    use std::sync::OnceLock;

    /// The office loop, uninterrupted (shared: it takes a few seconds).
    fn whole() -> &'static RunResult {
        static RUN: OnceLock<RunResult> = OnceLock::new();
        RUN.get_or_init(|| run(&Scenario::office_loop(3), SlamConfig::default(), &|| 0.0).unwrap())
    }

    fn same_pose(a: &Se2, b: &Se2) -> bool {
        to_vector(&(a.inverse() * b)).norm() < 1e-12
    }

    fn same_edges(a: &[Edge], b: &[Edge]) -> bool {
        a.len() == b.len()
            && a.iter().zip(b).all(|(x, y)| {
                (x.from, x.to, x.kind, x.robust) == (y.from, y.to, y.kind, y.robust)
                    && same_pose(&x.measurement, &y.measurement)
                    && x.information == y.information
            })
    }

    fn same_priors(a: &[Prior], b: &[Prior]) -> bool {
        a.len() == b.len()
            && a.iter().zip(b).all(|(x, y)| {
                x.node == y.node && same_pose(&x.mean, &y.mean) && x.information == y.information
            })
    }

    #[test]
    fn a_state_round_trips_and_renders_the_same_map() {
        let slam = &whole().final_slam;
        assert!(slam.graph().len() > 50, "{} nodes", slam.graph().len());
        let bytes = slam.to_state();
        let back = Slam::from_state(*slam.config(), &bytes, "mem").unwrap();
        assert_eq!(back.graph().len(), slam.graph().len());
        let poses = back.graph().poses().iter().zip(slam.graph().poses());
        assert!(poses.clone().all(|(a, b)| same_pose(a, b)));
        assert!(back
            .graph()
            .poses()
            .iter()
            .zip(slam.graph().poses())
            .all(|(a, b)| (0..2).all(|k| a.translation.vector[k] == b.translation.vector[k])));
        assert!(same_edges(back.graph().edges(), slam.graph().edges()));
        assert!(same_priors(back.graph().priors(), slam.graph().priors()));
        assert_eq!(back.key_scans(), slam.key_scans());
        let cfg = crate::MapConfig::default();
        let (a, b) = (back.map(&cfg).unwrap(), slam.map(&cfg).unwrap());
        let differ = a
            .to_ros_data()
            .iter()
            .zip(b.to_ros_data())
            .filter(|(x, y)| **x != *y)
            .count();
        assert_eq!((a.width(), a.height()), (b.width(), b.height()));
        assert_eq!(differ, 0, "cells that differ");
        let mut back = back;
        let mut orig = slam.clone();
        let (p, q) = (back.pose().unwrap().unwrap(), orig.pose().unwrap().unwrap());
        assert!(same_pose(&p.map_from_base, &q.map_from_base));
        assert!((p.covariance - q.covariance).norm() < 1e-9 * q.covariance.norm());
    }

    #[test]
    fn damaged_files_are_refused_with_the_reason() {
        let bytes = whole().final_slam.to_state();
        let cfg = *whole().final_slam.config();
        let err = |b: &[u8]| Slam::from_state(cfg, b, "f").unwrap_err().to_string();
        assert!(err(&bytes[..bytes.len() / 2]).contains("checksum"));
        assert!(err(b"hello").contains("not a multibot SLAM state"));
        assert!(err(&[]).contains("not a multibot SLAM state"));
        let mut flipped = bytes.clone();
        flipped[100] ^= 0x40;
        assert!(err(&flipped).contains("checksum"));
        // A consistent checksum over a bad body (a forged count, a future version) is
        // refused too, before any allocation of that size.
        let reseal = |mut body: Vec<u8>| {
            let sum = fnv1a(&body);
            body.extend_from_slice(&sum.to_le_bytes());
            body
        };
        let mut forged = bytes[..bytes.len() - 8].to_vec();
        forged[8..16].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(err(&reseal(forged)).contains("absurd"));
        let mut version = bytes[..bytes.len() - 8].to_vec();
        version[7] = 99;
        assert!(err(&reseal(version)).contains("version 99"));
        let mut nan = bytes[..bytes.len() - 8].to_vec();
        nan[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(err(&reseal(nan)).contains("non-finite"));
        let dir = tempfile::tempdir().unwrap();
        let missing = Slam::load_state(cfg, &dir.path().join("none.slam")).unwrap_err();
        assert!(missing.to_string().contains("none.slam"), "{missing}");
        let path = dir.path().join("s.slam");
        whole().final_slam.save_state(&path).unwrap();
        let back = Slam::load_state(cfg, &path).unwrap();
        assert_eq!(back.graph().len(), whole().final_slam.graph().len());
    }

    #[test]
    fn a_slam_killed_mid_loop_and_restarted_from_its_state_finishes_the_loop() {
        // Killed at 40 s, back 3 s later (the robot drove on meanwhile): every node of
        // before is kept, and the loop ends as well as without the crash.
        let a = whole();
        let b = run_restarted(
            &Scenario::office_loop(3),
            SlamConfig::default(),
            &|| 0.0,
            40.0,
            3.0,
        )
        .unwrap();
        let kept = b.nodes_at_restart.expect("killed");
        assert!(kept > 20, "{kept} nodes at the kill");
        assert_eq!(b.slam.len(), b.truth.len());
        let end = |r: &RunResult| {
            (r.slam.last().unwrap().translation.vector - r.truth.last().unwrap().translation.vector)
                .norm()
        };
        let (ate_a, _) = rms_error(&a.slam, &a.truth);
        let (ate_b, _) = rms_error(&b.slam, &b.truth);
        eprintln!("[restart] kept {kept} nodes, end {:.4} m vs {:.4} m, ATE {ate_b:.4} vs {ate_a:.4}, nodes {} vs {}", end(&b), end(a), b.slam.len(), a.slam.len());
        assert!(b.closures >= 1, "no closure after the restart");
        assert!(
            end(&b) < 0.05,
            "end error {} (uninterrupted {})",
            end(&b),
            end(a)
        );
        assert!(ate_b < 1.5 * ate_a, "ATE {ate_b} vs {ate_a} uninterrupted");
    }

    #[test]
    fn a_new_session_starts_at_the_first_node_and_keeps_the_map() {
        // Resumed under a restarted simulator (time from 0, odometry from identity): the
        // map is kept, and the robot is placed at the first node ("start at dock").
        let slam = &whole().final_slam;
        let mut s = Slam::from_state(*slam.config(), &slam.to_state(), "mem").unwrap();
        let rep = s.add_odometry(0.0, &Se2::identity()).unwrap();
        assert!(!rep.reset && rep.resumed == Some(false), "{rep:?}");
        assert_eq!(s.graph().len(), slam.graph().len());
        let p = s.pose().unwrap().unwrap().map_from_base;
        let first = s.graph().poses()[0];
        assert!(
            (p.translation.vector - first.translation.vector).norm() < 0.3,
            "{p:?} vs {first:?}"
        );
        // Continuing the old time instead: the motion since is applied as it came.
        let mut c = Slam::from_state(*slam.config(), &slam.to_state(), "mem").unwrap();
        let t = slam.last_time + 1.0;
        let raw = slam.last_raw.unwrap() * pose(0.4, 0.0, 0.0);
        let rep = c.add_odometry(t, &raw).unwrap();
        assert!(rep.jump.is_none() && rep.resumed == Some(true), "{rep:?}");
    }
}

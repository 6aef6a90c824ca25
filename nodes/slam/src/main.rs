//! `multibot_slam`: one robot's graph SLAM (`multibot-slam`). Subscribes `scan`
//! (sensor_msgs/LaserScan, best-effort) and `odom`; publishes `map` (nav_msgs/OccupancyGrid,
//! latched, re-rendered from the optimised poses every `map_interval`), `slam/pose`
//! (geometry_msgs/PoseWithCovarianceStamped, marginal covariance), `slam/graph`
//! (visualization_msgs/MarkerArray: nodes, odometry edges, loop closures), `slam/pose_graph`
//! (multibot_msgs/PoseGraph: every node with its marginal, the edges; for planners) and, with
//! `tf_authority`, `map -> <odom frame>`. Service `slam/save_map` (multibot_msgs/SaveMap)
//! writes PGM + YAML (each atomically), under a name relative to `map_dir` (absolute paths
//! and `..` are refused); `map_file` is also written at shutdown. With `state_file`, the whole
//! state (pose graph and key scans) is saved atomically every `autosave_period`, at shutdown
//! and by `slam/save_state`; `slam/load_state` replaces the graph with a saved one, and
//! `resume` goes on from `state_file` at start-up (a killed and restarted node keeps its
//! map; see `multibot_slam` persist for how the session continues). Stamps are checked per
//! input (`multibot_ros::stamps`): one message stamped 0 or an hour ahead is dropped with a
//! warning; the graph restarts only when the clock itself went back. A scan that arrives before the
//! odometry of its stamp waits for it (`odom_wait_scans`, `multibot_slam::OdometryGate`).

mod config;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{Point, Pose, PoseWithCovariance, PoseWithCovarianceStamped};
use multibot_msgs::multibot_msgs::{PoseGraph, SaveMap, SaveMapResponse};
use multibot_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry};
use multibot_msgs::sensor_msgs::LaserScan;
use multibot_msgs::std_msgs::{ColorRGBA, Header};
use multibot_msgs::visualization_msgs::{Marker, MarkerArray};
use multibot_ros::tf::{transform_stamped, TfBroadcaster};
use multibot_ros::{qos, Clock, RosNode, StampGate, Warnings};
use multibot_ros::{PublishOrWarn, RespondOrWarn};
use multibot_slam::{EdgeKind, OdometryGate, Released, Slam};
use nalgebra::{Isometry2, Matrix3};
use ros2_client::Publisher;

use config::Config;

struct Node {
    cfg: Config,
    slam: Slam,
    map_pub: Publisher<OccupancyGrid>,
    pose_pub: Publisher<PoseWithCovarianceStamped>,
    graph_pub: Publisher<MarkerArray>,
    pose_graph_pub: Publisher<PoseGraph>,
    tf: TfBroadcaster,
    odom_frame: String,
    node_stamps: Vec<f64>,
    last_map: f64,
    last_graph: f64,
    dirty: bool,
    stamp: Time,
    warnings: Warnings,
    /// Scans waiting for the odometry of their stamp.
    gate: OdometryGate<LaserScan>,
    /// The node's clock, against which stamps are checked.
    clock: Clock,
    /// Stamp checks per input: one bad stamp is dropped, a reset needs the clock too.
    odom_stamps: StampGate,
    scan_stamps: StampGate,
    /// Both inputs together: odometry that arrives more than 1 s behind the scans (or the
    /// reverse: a burst of history after a restart's late match) is dropped unless the
    /// clock went back, instead of restarting the graph.
    input_stamps: StampGate,
    /// Message time of the last autosave of `state_file`.
    last_autosave: f64,
}

impl Drop for Node {
    /// The map is not lost at shutdown: written to `map_file` when set.
    fn drop(&mut self) {
        let c = self.gate.counts();
        log::info!(
            "scans: {}, waited for odometry: {}, used without odometry up to their stamp: {}, \
             dropped at resets: {}",
            c.scans,
            c.waited,
            c.stale,
            c.dropped
        );
        if !self.cfg.map_file.is_empty() && !self.slam.graph().is_empty() {
            match self.save(&self.cfg.map_file.clone()) {
                Ok(p) => log::info!("map saved to {}", p.display()),
                Err(e) => log::error!("saving the map at shutdown: {e:#}"),
            }
        }
        if !self.cfg.state_file.is_empty() && !self.slam.graph().is_empty() {
            let path = PathBuf::from(&self.cfg.state_file);
            match self.slam.save_state(&path) {
                Ok(()) => log::info!(
                    "state saved to {} ({} nodes)",
                    path.display(),
                    self.slam.graph().len()
                ),
                Err(e) => log::error!("saving the state at shutdown: {e}"),
            }
        }
    }
}

impl Node {
    /// Time went back and the library restarted the graph.
    fn on_reset(&mut self) {
        self.warnings.warn(
            "reset",
            "time went back (a simulator reset?): graph and map restarted",
        );
        self.node_stamps.clear();
        self.last_map = f64::NEG_INFINITY;
        self.last_graph = f64::NEG_INFINITY;
    }

    fn on_odom(&mut self, m: Odometry) {
        let t = m.header.stamp.as_secs_f64();
        if !multibot_ros::frame_ok(
            &m.header.frame_id,
            &self.odom_frame,
            "odometry",
            &mut self.warnings,
        ) {
            return;
        }
        let now = self.clock.reading();
        if !self
            .odom_stamps
            .admit(t, now, "odometry", &mut self.warnings)
            || !self
                .input_stamps
                .admit(t, now, "odometry (against the scans)", &mut self.warnings)
        {
            return;
        }
        let pose: Isometry2<f64> = (&m.pose.pose).into();
        match self.slam.add_odometry(t, &pose) {
            Ok(r) => {
                if r.reset {
                    self.on_reset();
                }
                match r.resumed {
                    Some(true) => log::info!(
                        "the saved session goes on: odometry continues its time, motion since applied"
                    ),
                    Some(false) => log::warn!(
                        "odometry from an earlier time than the saved state's (a new session): \
                         the saved map is kept and the robot placed at its first node"
                    ),
                    None => {}
                }
                if let Some((d, a)) = r.jump {
                    self.warnings.warn(
                        "jump",
                        format!("odometry jumped {d:.2} m / {a:.2} rad: not applied"),
                    );
                }
            }
            Err(e) => {
                self.warnings.warn("odom", format!("odometry ignored: {e}"));
                return;
            }
        }
        let r = self.gate.on_odometry(t);
        self.add_released(r);
    }

    /// A scan message: added once odometry reaches its stamp (see `OdometryGate`).
    fn on_scan(&mut self, m: LaserScan) {
        let t = m.header.stamp.as_secs_f64();
        let now = self.clock.reading();
        if !self.scan_stamps.admit(t, now, "scan", &mut self.warnings)
            || !self
                .input_stamps
                .admit(t, now, "scan (against the odometry)", &mut self.warnings)
        {
            return;
        }
        let r = self.gate.on_scan(t, m);
        self.add_released(r);
    }

    fn add_released(&mut self, r: Released<LaserScan>) {
        if r.stale > 0 {
            self.warnings.warn(
                "stale",
                format!(
                    "{} scan(s) used without odometry up to their stamp (newest odometry at \
                     {:.3} s): is odom published?",
                    r.stale,
                    self.gate.odometry_time()
                ),
            );
        }
        if r.dropped > 0 {
            log::info!(
                "{} waiting scan(s) of the previous run dropped (time went back)",
                r.dropped
            );
        }
        for (_, m) in r.ready {
            self.add_scan(m);
        }
    }

    fn add_scan(&mut self, m: LaserScan) {
        let t = m.header.stamp.as_secs_f64();
        let r = match self.slam.add_scan(
            t,
            &m.ranges,
            m.angle_min as f64,
            m.angle_increment as f64,
            m.range_max as f64,
        ) {
            Ok(r) => r,
            Err(e) => {
                self.warnings.warn("scan", format!("scan ignored: {e}"));
                return;
            }
        };
        if r.reset {
            // The reset may be seen on a scan first (whichever message of the new run
            // comes first): said and handled the same way.
            self.on_reset();
        }
        self.stamp = m.header.stamp.clone();
        if r.node.is_some() {
            self.node_stamps.push(t);
            self.dirty = true;
            self.autosave(t);
        }
        if let Some(c) = &r.closure {
            log::info!("loop closure: {c:?}");
        }
        self.publish_pose();
        if r.node.is_some() {
            self.publish_graph_markers();
        }
        if t - self.last_map >= self.cfg.map_interval || t < self.last_map {
            self.last_map = t;
            self.publish_map();
        }
        if self.dirty && (t - self.last_graph >= self.cfg.graph_interval || t < self.last_graph) {
            self.last_graph = t;
            self.dirty = false;
            self.publish_pose_graph();
        }
    }

    fn header(&self) -> Header {
        Header::new(self.stamp.clone(), self.cfg.map_frame.clone())
    }

    fn publish_pose(&mut self) {
        if let Ok(Some(e)) = self.slam.pose() {
            self.pose_pub.publish_or_warn(
                "slam/pose",
                PoseWithCovarianceStamped {
                    header: self.header(),
                    pose: PoseWithCovariance::planar(&e.map_from_base, &e.covariance),
                },
            );
        }
        if self.cfg.tf_authority {
            if let Ok(Some(map_from_odom)) = self.slam.map_from_odom() {
                self.tf.send(vec![transform_stamped(
                    self.stamp.clone(),
                    &self.cfg.map_frame,
                    &self.odom_frame,
                    &map_from_odom,
                )]);
            }
        }
    }

    fn grid_message(&self) -> Option<OccupancyGrid> {
        let g = match tokio::task::block_in_place(|| self.slam.map(&self.cfg.map())) {
            Ok(g) => g,
            Err(e) => {
                log::warn!("map rendering failed: {e}");
                return None;
            }
        };
        let (ox, oy) = g.origin();
        Some(OccupancyGrid {
            header: self.header(),
            info: MapMetaData {
                map_load_time: self.stamp.clone(),
                resolution: g.resolution() as f32,
                width: g.width() as u32,
                height: g.height() as u32,
                origin: Pose::planar(ox, oy, 0.0),
            },
            data: g.to_ros_data(),
        })
    }

    fn publish_map(&mut self) {
        if self.slam.graph().is_empty() {
            return;
        }
        if let Some(m) = self.grid_message() {
            self.map_pub.publish_or_warn("map", m);
        }
    }

    fn publish_graph_markers(&mut self) {
        let g = self.slam.graph();
        let poses = g.poses();
        let pt = |p: &Isometry2<f64>| Point {
            x: p.translation.x,
            y: p.translation.y,
            z: 0.0,
        };
        let color = |r, g, b| ColorRGBA { r, g, b, a: 1.0 };
        let marker = |id, kind, scale: f64, c: ColorRGBA, points: Vec<Point>| Marker {
            points,
            ..Marker::uniform(self.header(), "slam", id, kind, scale, c)
        };
        let mut odo = Vec::new();
        let mut loops = Vec::new();
        for e in g.edges() {
            let seg = [pt(&poses[e.from]), pt(&poses[e.to])];
            match e.kind {
                EdgeKind::Odometry => odo.extend(seg),
                EdgeKind::LoopClosure => loops.extend(seg),
            }
        }
        let markers = vec![
            marker(
                0,
                Marker::SPHERE_LIST,
                0.08,
                color(0.1, 0.4, 1.0),
                poses.iter().map(pt).collect(),
            ),
            marker(1, Marker::LINE_LIST, 0.02, color(0.2, 0.2, 0.2), odo),
            marker(2, Marker::LINE_LIST, 0.03, color(1.0, 0.1, 0.1), loops),
        ];
        self.graph_pub
            .publish_or_warn("slam/graph", MarkerArray { markers });
    }

    fn publish_pose_graph(&mut self) {
        let n = self.slam.graph().len();
        let ids: Vec<usize> = (0..n).collect();
        let marginals = match tokio::task::block_in_place(|| self.slam.graph_mut().marginals(&ids))
        {
            Ok(m) => m,
            Err(e) => {
                self.warnings
                    .warn("marginals", format!("marginals failed: {e}"));
                vec![Matrix3::identity() * 1e6; n]
            }
        };
        let g = self.slam.graph();
        let msg = PoseGraph {
            header: self.header(),
            nodes: g
                .poses()
                .iter()
                .zip(&marginals)
                .map(|(p, c)| PoseWithCovariance::planar(p, c))
                .collect(),
            node_stamps: self
                .node_stamps
                .iter()
                .copied()
                .chain(std::iter::repeat(0.0))
                .take(n)
                .collect(),
            edge_from: g.edges().iter().map(|e| e.from as u32).collect(),
            edge_to: g.edges().iter().map(|e| e.to as u32).collect(),
            edge_kind: g
                .edges()
                .iter()
                .map(|e| match e.kind {
                    EdgeKind::Odometry => PoseGraph::EDGE_ODOMETRY,
                    EdgeKind::LoopClosure => PoseGraph::EDGE_LOOP_CLOSURE,
                })
                .collect(),
            edge_weight: g.edge_weights().to_vec(),
        };
        self.pose_graph_pub.publish_or_warn("slam/pose_graph", msg);
    }

    /// Writes `state_file` when `autosave_period` has passed since the last time (message
    /// time; time going back saves at once).
    fn autosave(&mut self, t: f64) {
        let period = self.cfg.autosave_period;
        if self.cfg.state_file.is_empty()
            || period <= 0.0
            || (t - self.last_autosave < period && t >= self.last_autosave)
        {
            return;
        }
        self.last_autosave = t;
        let path = PathBuf::from(&self.cfg.state_file);
        match tokio::task::block_in_place(|| self.slam.save_state(&path)) {
            Ok(()) => log::debug!("state autosaved ({} nodes)", self.slam.graph().len()),
            Err(e) => self
                .warnings
                .warn("autosave", format!("autosave failed: {e}")),
        }
    }

    /// The state file a `save_state` / `load_state` request names: empty = `state_file`,
    /// else a name inside `map_dir`.
    fn state_path(&self, name: &str) -> Result<PathBuf, String> {
        if name.is_empty() {
            if self.cfg.state_file.is_empty() {
                return Err("no path given and no state_file parameter set".into());
            }
            return Ok(self.cfg.state_file.clone().into());
        }
        multibot_files::name_inside(&self.cfg.save_dir(), name).map_err(|why| {
            log::warn!("state request for '{name:.80}' refused: {why}");
            format!("refused: {why}")
        })
    }

    fn on_save_state(&mut self, name: String) -> SaveMapResponse {
        let result = self.state_path(&name).and_then(|path| {
            if self.slam.graph().is_empty() {
                return Err("nothing mapped yet".into());
            }
            tokio::task::block_in_place(|| self.slam.save_state(&path))
                .map(|()| path)
                .map_err(|e| e.to_string())
        });
        state_response(result.map(|path| {
            (
                path,
                format!("state saved ({} nodes)", self.slam.graph().len()),
            )
        }))
    }

    /// A `load_state` request: the graph is replaced only by a file that loads entirely.
    fn on_load_state(&mut self, name: String) -> SaveMapResponse {
        let result = self.state_path(&name).and_then(|path| {
            tokio::task::block_in_place(|| Slam::load_state(self.cfg.slam(), &path))
                .map(|s| (s, path))
                .map_err(|e| e.to_string())
        });
        state_response(result.map(|(slam, path)| {
            self.adopt(slam);
            let message = format!("state loaded ({} nodes)", self.slam.graph().len());
            log::info!("{message} from {}", path.display());
            (path, message)
        }))
    }

    /// Goes on from a loaded SLAM: its map is published at once (the team map keeps this
    /// robot's part), stamped with the saved session's last time.
    fn adopt(&mut self, slam: Slam) {
        self.slam = slam;
        self.node_stamps = vec![0.0; self.slam.graph().len()];
        self.gate = OdometryGate::new(self.cfg.odom_wait_scans as usize);
        if let Some(t) = self.slam.time() {
            self.stamp = Time::from_secs_f64(t);
            self.last_autosave = t;
        }
        self.last_map = f64::NEG_INFINITY;
        self.last_graph = f64::NEG_INFINITY;
        self.dirty = true;
        self.publish_map();
    }

    /// `resume` at start-up: the saved state if there is one; a damaged file is set aside
    /// (never overwritten) and a new map started.
    fn resume(&mut self) {
        let path = PathBuf::from(&self.cfg.state_file);
        if !path.exists() {
            log::info!("no saved state at {}: a new map", path.display());
            return;
        }
        match Slam::load_state(self.cfg.slam(), &path) {
            Ok(slam) => {
                self.adopt(slam);
                log::info!(
                    "resumed from {} ({} nodes, saved at {:.1} s)",
                    path.display(),
                    self.slam.graph().len(),
                    self.slam.time().unwrap_or(0.0)
                );
            }
            Err(e) => {
                let aside = path.with_extension("damaged");
                let moved = std::fs::rename(&path, &aside);
                log::error!(
                    "cannot resume: {e}; {}; starting a new map",
                    match moved {
                        Ok(()) => format!("the file was moved to {}", aside.display()),
                        Err(m) => format!("moving it aside failed too ({m})"),
                    }
                );
            }
        }
    }

    fn save(&self, path: &str) -> anyhow::Result<PathBuf> {
        let g = self.slam.map(&self.cfg.map())?;
        Ok(g.save_map_server(std::path::Path::new(path))?)
    }

    /// A `save_map` request: an empty path writes `map_file` (the operator's); any other
    /// names a file inside `map_dir` (a peer's request never writes elsewhere).
    fn on_save(&self, path: String) -> SaveMapResponse {
        let refuse = |message: String| SaveMapResponse {
            success: false,
            message,
            yaml_path: String::new(),
        };
        let path = if path.is_empty() {
            if self.cfg.map_file.is_empty() {
                return refuse("no path given and no map_file parameter set".into());
            }
            self.cfg.map_file.clone()
        } else {
            let dir = self.cfg.save_dir();
            match multibot_files::name_inside(&dir, &path) {
                Ok(p) => p.display().to_string(),
                Err(why) => {
                    log::warn!("save_map request for '{path:.80}' refused: {why}");
                    return refuse(format!("refused: {why}"));
                }
            }
        };
        if self.slam.graph().is_empty() {
            return SaveMapResponse {
                success: false,
                message: "nothing mapped yet".into(),
                yaml_path: String::new(),
            };
        }
        match self.save(&path) {
            Ok(p) => SaveMapResponse {
                success: true,
                message: format!("map saved ({} nodes)", self.slam.graph().len()),
                yaml_path: p.display().to_string(),
            },
            Err(e) => SaveMapResponse {
                success: false,
                message: format!("{e:#}"),
                yaml_path: String::new(),
            },
        }
    }
}

/// The `save_state` / `load_state` answer: the file and what was done, or why not.
fn state_response(result: Result<(PathBuf, String), String>) -> SaveMapResponse {
    match result {
        Ok((path, message)) => SaveMapResponse {
            success: true,
            message,
            yaml_path: path.display().to_string(),
        },
        Err(message) => SaveMapResponse {
            success: false,
            message,
            yaml_path: String::new(),
        },
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let mut scans = ros.subscription::<LaserScan>("scan", qos::best_effort(5))?;
    let mut odom = ros.subscription::<Odometry>("odom", qos::reliable(50))?;
    let save = ros.service::<SaveMap>("slam/save_map")?;
    let save_state = ros.service::<SaveMap>("slam/save_state")?;
    let load_state = ros.service::<SaveMap>("slam/load_state")?;
    let robot = ros.namespace().trim_matches('/').to_string();
    let mut node = Node {
        slam: Slam::new(cfg.slam())?,
        map_pub: ros.publisher("map", qos::latched())?,
        pose_pub: ros.publisher("slam/pose", qos::reliable(10))?,
        graph_pub: ros.publisher("slam/graph", qos::reliable(1))?,
        pose_graph_pub: ros.publisher("slam/pose_graph", qos::latched())?,
        tf: ros.tf_broadcaster()?,
        odom_frame: if robot.is_empty() {
            "odom".into()
        } else {
            format!("{robot}/odom")
        },
        node_stamps: Vec::new(),
        last_map: f64::NEG_INFINITY,
        last_graph: f64::NEG_INFINITY,
        dirty: false,
        stamp: Time::default(),
        warnings: Warnings::default(),
        gate: OdometryGate::new(cfg.odom_wait_scans as usize),
        clock: ros.clock(),
        odom_stamps: StampGate::default(),
        scan_stamps: StampGate::default(),
        input_stamps: StampGate::default(),
        last_autosave: f64::NEG_INFINITY,
        cfg,
    };
    if node.cfg.resume {
        node.resume();
    }
    log::info!(
        "graph SLAM: a node every {} m / {} rad; map at {} m; tf authority: {}",
        node.cfg.node_distance,
        node.cfg.node_angle,
        node.cfg.map_resolution,
        node.cfg.tf_authority
    );
    let mut tick = tokio::time::interval(Duration::from_millis(100));
    loop {
        tokio::select! {
            m = odom.recv() => node.on_odom(m),
            m = scans.recv() => node.on_scan(m),
            _ = tick.tick() => {
                while let Ok(Some((id, req))) = save.receive_request() {
                    let resp = node.on_save(req.path);
                    save.respond_or_warn("slam/save_map", id, resp);
                }
                while let Ok(Some((id, req))) = save_state.receive_request() {
                    let resp = node.on_save_state(req.path);
                    save_state.respond_or_warn("slam/save_state", id, resp);
                }
                while let Ok(Some((id, req))) = load_state.receive_request() {
                    let resp = node.on_load_state(req.path);
                    load_state.respond_or_warn("slam/load_state", id, resp);
                }
            }
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("slam", |node: RosNode<Config>| run(node))
}

//! `multibot_map_merge`: the team map. Subscribes every robot's SLAM map
//! (`/<robot>/<map_topic>`, nav_msgs/OccupancyGrid, latched) and publishes their fusion
//! (`multibot_slam::merge_maps`: log-odds sum over the union of the bounds) on `merged_topic`
//! (latched), at most every `min_interval` seconds of wall time after a new input. All maps
//! must be in `map_frame` and share a resolution (each SLAM starts at its robot's known pose,
//! so their frames coincide). Explorers plan on the merged map (remap their `map`), so every
//! robot benefits from what the others mapped.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use multibot_msgs::geometry_msgs::Pose;
use multibot_msgs::nav_msgs::{MapMetaData, OccupancyGrid};
use multibot_msgs::std_msgs::Header;
use multibot_ros::{
    qos, require, require_namespace_names, ArrayKind, Invalid, NodeConfig, RosNode, Warnings,
};
use multibot_slam::{merge_maps_within, union_extent, MapLayer};
use nalgebra::Isometry2;
use serde::{Deserialize, Serialize};

/// Map-merge node configuration (every field is a ROS parameter).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The robots' namespaces, e.g. `[robot1, robot2, robot3]`.
    pub robots: Vec<String>,
    /// Each robot's map topic, relative to its namespace.
    pub map_topic: String,
    /// The merged map's topic.
    pub merged_topic: String,
    /// The shared frame of every map.
    pub map_frame: String,
    /// Least wall time between two merges (s): a merge of three 400 x 400 maps costs a few
    /// milliseconds, the maps arrive every ~2 s each.
    pub min_interval: f64,
    /// Largest merged map (cells; 64 M, a 400 m x 400 m floor at 5 cm): a robot's map that
    /// would make the union larger (a far-away origin) is ignored with a warning, the
    /// others are merged as before.
    pub max_cells: u64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            robots: vec![],
            map_topic: "map".into(),
            merged_topic: "/map".into(),
            map_frame: "map".into(),
            min_interval: 0.5,
            max_cells: multibot_slam::MAX_MERGED_CELLS as u64,
        }
    }
}

impl NodeConfig for Config {
    fn validate(&self) -> Result<(), Invalid> {
        require(
            !self.robots.is_empty(),
            "robots",
            "name at least one robot namespace",
        )?;
        require_namespace_names(&self.robots, "robots")?;
        require(!self.map_topic.is_empty(), "map_topic", "must not be empty")?;
        require(
            !self.merged_topic.is_empty(),
            "merged_topic",
            "must not be empty",
        )?;
        require(!self.map_frame.is_empty(), "map_frame", "must not be empty")?;
        require(
            self.max_cells >= 1 && self.max_cells <= 1 << 32,
            "max_cells",
            "must be in 1..=4294967296",
        )?;
        require(
            self.min_interval >= 0.0 && self.min_interval.is_finite(),
            "min_interval",
            "must be a finite number >= 0",
        )
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![("robots", ArrayKind::String)]
    }
}

/// The usable maps, by robot.
struct Inputs {
    maps: BTreeMap<String, OccupancyGrid>,
    warnings: Warnings,
    frame: String,
    max_cells: u64,
}

impl Inputs {
    fn accept(&mut self, robot: String, m: OccupancyGrid) -> bool {
        let origin: Isometry2<f64> = (&m.info.origin).into();
        let problem = if m.header.frame_id != self.frame {
            Some((
                "frame",
                format!("frame '{}', expected '{}'", m.header.frame_id, self.frame),
            ))
        } else if origin.rotation.angle().abs() > 1e-6 {
            Some(("origin", "a rotated origin".to_string()))
        } else if let Some((other, o)) = self
            .maps
            .iter()
            .find(|(r, o)| **r != robot && (o.info.resolution - m.info.resolution).abs() > 1e-6)
        {
            Some((
                "resolution",
                format!(
                    "resolution {} differs from {other}'s {}",
                    m.info.resolution, o.info.resolution
                ),
            ))
        } else if let Some(e) = layer(&m).validate().err() {
            Some(("invalid", e.to_string()))
        } else {
            let layers: Vec<MapLayer> = self
                .maps
                .iter()
                .filter(|(r, _)| **r != robot)
                .map(|(_, o)| layer(o))
                .chain(std::iter::once(layer(&m)))
                .collect();
            match union_extent(&layers) {
                Some((_, _, w, h)) if w * h > self.max_cells as f64 => Some((
                    "extent",
                    format!(
                        "with it the team map would be {w:.0} x {h:.0} cells, more than \
                         max_cells ({}): its origin ({:.1}, {:.1}) is far from the others'",
                        self.max_cells, m.info.origin.position.x, m.info.origin.position.y
                    ),
                )),
                _ => None,
            }
        };
        if let Some((kind, p)) = problem {
            // Throttled per robot and kind: a flood of one problem does not hide another.
            self.warnings.warn(
                &format!("{robot} {kind}"),
                format!("{robot}'s map ignored: {p}"),
            );
            return false;
        }
        self.maps.insert(robot, m);
        true
    }

    fn merged(&mut self) -> Option<OccupancyGrid> {
        let layers: Vec<MapLayer> = self.maps.values().map(layer).collect();
        let merged = match merge_maps_within(&layers, self.max_cells as usize) {
            Ok(m) => m,
            Err(e) => {
                self.warnings.warn("merge", format!("maps not merged: {e}"));
                return None;
            }
        };
        let newest = self
            .maps
            .values()
            .map(|m| m.header.stamp.clone())
            .max_by(|a, b| a.as_secs_f64().total_cmp(&b.as_secs_f64()))
            .unwrap_or_default();
        Some(OccupancyGrid {
            header: Header::new(newest.clone(), self.frame.clone()),
            info: MapMetaData {
                map_load_time: newest,
                resolution: merged.resolution as f32,
                width: merged.width as u32,
                height: merged.height as u32,
                origin: Pose::planar(merged.origin.0, merged.origin.1, 0.0),
            },
            data: merged.data,
        })
    }
}

fn layer(m: &OccupancyGrid) -> MapLayer<'_> {
    MapLayer {
        width: m.info.width as usize,
        height: m.info.height as usize,
        resolution: m.info.resolution as f64,
        origin: (m.info.origin.position.x, m.info.origin.position.y),
        data: &m.data,
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let map_topic = cfg.map_topic.trim_start_matches('/').to_string();
    let mut rx = ros.subscribe_each::<OccupancyGrid>(
        &cfg.robots,
        |robot| format!("/{robot}/{map_topic}"),
        qos::latched(),
    )?;
    let publisher = ros.publisher::<OccupancyGrid>(&cfg.merged_topic, qos::latched())?;
    let mut inputs = Inputs {
        maps: BTreeMap::new(),
        warnings: Warnings::default(),
        frame: cfg.map_frame.clone(),
        max_cells: cfg.max_cells,
    };
    log::info!(
        "merging the maps of {:?} into {}",
        cfg.robots,
        ros.resolve(&cfg.merged_topic)?
    );
    let min_interval = Duration::from_secs_f64(cfg.min_interval);
    let mut last = Instant::now() - min_interval;
    let mut pending = false;
    let mut tick = tokio::time::interval(Duration::from_millis(100));
    loop {
        tokio::select! {
            Some((robot, m)) = rx.recv() => pending |= inputs.accept(robot, *m),
            _ = tick.tick() => {}
        }
        if pending && last.elapsed() >= min_interval {
            pending = false;
            last = Instant::now();
            if let Some(m) = tokio::task::block_in_place(|| inputs.merged()) {
                let _ = publisher.publish(m);
            }
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("map_merge", |node: RosNode<Config>| run(node))
}

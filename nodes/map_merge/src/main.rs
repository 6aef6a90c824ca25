//! `multibot_map_merge`: the team map. Subscribes every robot's SLAM map
//! (`/<robot>/<map_topic>`, nav_msgs/OccupancyGrid, latched) and publishes their fusion
//! (`multibot_slam::merge_maps`: log-odds sum over the union of the bounds) on `merged_topic`
//! (latched), at most every `min_interval` seconds of wall time after a new input. All maps
//! must be in `map_frame` (each SLAM starts at its robot's known pose, so their frames
//! coincide); resolutions outside 1 mm..10 m are refused, and when the robots' maps disagree
//! on the resolution the majority's is merged (ties keep the last merged one) and the others
//! are left out with a warning until they agree, so one odd map never locks the team map. Explorers plan on the merged map (remap their `map`), so every
//! robot benefits from what the others mapped.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use multibot_msgs::geometry_msgs::Pose;
use multibot_msgs::nav_msgs::{MapMetaData, OccupancyGrid};
use multibot_msgs::std_msgs::Header;
use multibot_ros::PublishOrWarn;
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

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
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

/// Map resolutions accepted (m per cell): anything outside is a corrupted header.
const RESOLUTIONS: std::ops::RangeInclusive<f64> = 0.001..=10.0;

/// The usable maps, by robot.
struct Inputs {
    maps: BTreeMap<String, OccupancyGrid>,
    warnings: Warnings,
    frame: String,
    max_cells: u64,
    /// Arrival order of each robot's stored map (larger = newer).
    arrived: BTreeMap<String, u64>,
    arrivals: u64,
    /// The resolution of the last merge.
    last_resolution: Option<f32>,
}

fn same_resolution(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs())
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
        } else if !RESOLUTIONS.contains(&(m.info.resolution as f64)) {
            Some((
                "resolution",
                format!(
                    "resolution {} m outside {} to {} m",
                    m.info.resolution,
                    RESOLUTIONS.start(),
                    RESOLUTIONS.end()
                ),
            ))
        } else if let Some(e) = layer(&m).validate().err() {
            Some(("invalid", e.to_string()))
        } else {
            let layers: Vec<MapLayer> = self
                .maps
                .iter()
                .filter(|(r, o)| {
                    **r != robot && same_resolution(o.info.resolution, m.info.resolution)
                })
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
        self.arrivals += 1;
        self.arrived.insert(robot.clone(), self.arrivals);
        self.maps.insert(robot, m);
        true
    }

    /// The resolution merged: the majority's; a tie keeps the last merged one if it is
    /// among them, else takes the newest map's.
    fn reference_resolution(&self) -> Option<f32> {
        let mut groups: Vec<(f32, usize, u64)> = Vec::new(); // (resolution, maps, newest)
        for (r, m) in &self.maps {
            let at = self.arrived.get(r).copied().unwrap_or(0);
            match groups
                .iter_mut()
                .find(|g| same_resolution(g.0, m.info.resolution))
            {
                Some(g) => {
                    g.1 += 1;
                    g.2 = g.2.max(at);
                }
                None => groups.push((m.info.resolution, 1, at)),
            }
        }
        let most = groups.iter().map(|g| g.1).max()?;
        let tied: Vec<&(f32, usize, u64)> = groups.iter().filter(|g| g.1 == most).collect();
        if let Some(last) = self.last_resolution {
            if let Some(g) = tied.iter().find(|g| same_resolution(g.0, last)) {
                return Some(g.0);
            }
        }
        tied.iter().max_by_key(|g| g.2).map(|g| g.0)
    }

    fn merged(&mut self) -> Option<OccupancyGrid> {
        let reference = self.reference_resolution()?;
        self.last_resolution = Some(reference);
        let left_out: Vec<(String, f32)> = self
            .maps
            .iter()
            .filter(|(_, m)| !same_resolution(m.info.resolution, reference))
            .map(|(r, m)| (r.clone(), m.info.resolution))
            .collect();
        for (r, res) in left_out {
            self.warnings.warn(
                &format!("{r} left out"),
                format!(
                    "{r}'s map (resolution {res} m) left out of the team map: the others' is \
                     {reference} m"
                ),
            );
        }
        let layers: Vec<MapLayer> = self
            .maps
            .values()
            .filter(|m| same_resolution(m.info.resolution, reference))
            .map(layer)
            .collect();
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
        arrived: BTreeMap::new(),
        arrivals: 0,
        last_resolution: None,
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
                publisher.publish_or_warn("the team map", m);
            }
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("map_merge", |node: RosNode<Config>| run(node))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(res: f32, x: f64) -> OccupancyGrid {
        OccupancyGrid {
            header: Header::new(Default::default(), "map"),
            info: MapMetaData {
                map_load_time: Default::default(),
                resolution: res,
                width: 4,
                height: 3,
                origin: Pose::planar(x, 0.0, 0.0),
            },
            data: vec![0; 12],
        }
    }

    fn inputs() -> Inputs {
        Inputs {
            maps: BTreeMap::new(),
            warnings: Warnings::default(),
            frame: "map".into(),
            max_cells: 1 << 20,
            arrived: BTreeMap::new(),
            arrivals: 0,
            last_resolution: None,
        }
    }

    #[test]
    fn an_odd_resolution_never_locks_the_team_map() {
        let mut i = inputs();
        assert!(i.accept("r1".into(), map(0.05, 0.0)));
        assert!(i.accept("r2".into(), map(0.05, 1.0)));
        assert_eq!(i.merged().unwrap().info.resolution, 0.05);
        // Absurd resolutions are refused outright.
        for bad in [0.0, -0.1, 1e6, f32::NAN] {
            assert!(!i.accept("r1".into(), map(bad, 0.0)), "{bad}");
        }
        // One robot switches: a tie, the last merged resolution stays, r1 is left out.
        assert!(i.accept("r1".into(), map(0.1, 0.0)));
        let m = i.merged().unwrap();
        assert_eq!((m.info.resolution, m.info.width), (0.05, 4));
        // The other switches too: the team map follows (before, each blocked the other).
        assert!(i.accept("r2".into(), map(0.1, 1.0)));
        let m = i.merged().unwrap();
        assert_eq!(m.info.resolution, 0.1);
        assert_eq!(m.info.width, 14, "both maps: 0.0 to 1.4 m at 0.1 m");
        // Three robots: the majority wins regardless of order.
        assert!(i.accept("r3".into(), map(0.05, 0.0)));
        assert_eq!(i.merged().unwrap().info.resolution, 0.1);
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_map_merge", "/**/map_merge");

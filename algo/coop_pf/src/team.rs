//! The multi-robot API: one filter per low-level robot, fed by time-stamped odometry,
//! high-level robots' pose estimates, and relative observations by id.
//!
//! Input rules (each violation is an error and leaves the team unchanged):
//! - stamps are seconds on one clock; an odometry or pose stamp before the robot's latest
//!   one is stale; an observation is stale when stamped before its low-level robot's latest
//!   observation, or more than `stamp_tolerance` before its latest odometry (the filter's
//!   particles are at the latest odometry time);
//! - a high-level observer needs a pose estimate no older than `max_pose_age` from the
//!   observation's stamp (`NoObserverPose` otherwise);
//! - observations between two high-level or two low-level robots, or of oneself, are
//!   `Unsupported` (the first carry no information for a low-level robot; the second would
//!   need the two filters' correlation, which this library does not track);
//! - every number must be finite; standard deviations positive.

use std::collections::BTreeMap;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, CoopPfError, Result};
use crate::filter::{FilterConfig, Outcome, ParticleFilter, UpdateReport};
use crate::observation::{Geometry, Measurement, Observation};
use crate::pose::{Pose2, PoseEstimate};

/// Team parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeamConfig {
    /// Filter of every low-level robot.
    pub filter: FilterConfig,
    /// Oldest usable high-level pose relative to the observation stamp (s); 1.0 s: at
    /// 0.4 m/s a robot moves 0.4 m in that time, beyond which the pose is no longer "its
    /// pose at the observation" even with its covariance.
    pub max_pose_age: f64,
    /// How far an observation may be stamped before the latest odometry of its low-level
    /// robot (s); 0.1 s: one odometry period at 10 Hz, the usual transport skew.
    pub stamp_tolerance: f64,
}

impl Default for TeamConfig {
    fn default() -> Self {
        TeamConfig {
            filter: FilterConfig::default(),
            max_pose_age: 1.0,
            stamp_tolerance: 0.1,
        }
    }
}

impl TeamConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        for (parameter, v) in [
            ("max_pose_age", self.max_pose_age),
            ("stamp_tolerance", self.stamp_tolerance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CoopPfError::BadParameter {
                    parameter,
                    reason: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        self.filter.validate()
    }
}

/// A relative observation as a high-level (or low-level) robot reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelativeObservation {
    /// Id of the robot that measured.
    pub observer: String,
    /// Id of the robot measured.
    pub target: String,
    /// Measurement time (s).
    pub stamp: f64,
    /// Range (m), bearing in the observer's base frame (rad) and their noise.
    pub measurement: Measurement,
}

/// What [`Team::observe`] did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamUpdate {
    /// The low-level robot whose filter was updated.
    pub robot: String,
    /// The filter's report (`outcome` says whether it was (re)initialised).
    pub report: UpdateReport,
}

#[derive(Debug, Clone)]
struct LowLevel {
    filter: ParticleFilter,
    last_odom: Option<(f64, Pose2)>,
    last_obs: Option<f64>,
    reinitialisations: usize,
}

#[derive(Debug, Clone, Default)]
struct HighLevel {
    pose: Option<(f64, PoseEstimate)>,
}

/// The team: filters of the low-level robots, poses of the high-level ones.
#[derive(Debug, Clone)]
pub struct Team {
    config: TeamConfig,
    low: BTreeMap<String, LowLevel>,
    high: BTreeMap<String, HighLevel>,
    rng: ChaCha8Rng,
}

impl Team {
    /// An empty team; `rng` (seeded) drives every filter.
    pub fn new(config: TeamConfig, rng: ChaCha8Rng) -> Result<Team> {
        config.validate()?;
        Ok(Team {
            config,
            low: BTreeMap::new(),
            high: BTreeMap::new(),
            rng,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TeamConfig {
        &self.config
    }

    fn check_new(&self, id: &str) -> Result<()> {
        if self.low.contains_key(id) || self.high.contains_key(id) {
            Err(CoopPfError::DuplicateRobot(id.into()))
        } else {
            Ok(())
        }
    }

    /// Adds a low-level robot. With a `prior` its particles are drawn from it; without, the
    /// filter initialises on the ring of its first observation.
    pub fn add_low_level(&mut self, id: &str, prior: Option<PoseEstimate>) -> Result<()> {
        self.check_new(id)?;
        let mut filter = ParticleFilter::new(self.config.filter)?;
        if let Some(p) = prior {
            filter.init_gaussian(&p, &mut self.rng)?;
        }
        self.low.insert(
            id.into(),
            LowLevel {
                filter,
                last_odom: None,
                last_obs: None,
                reinitialisations: 0,
            },
        );
        Ok(())
    }

    /// Adds a high-level robot (its pose comes with [`high_level_pose`](Self::high_level_pose)).
    pub fn add_high_level(&mut self, id: &str) -> Result<()> {
        self.check_new(id)?;
        self.high.insert(id.into(), HighLevel::default());
        Ok(())
    }

    /// Removes a robot (it left or vanished).
    pub fn remove(&mut self, id: &str) -> Result<()> {
        if self.low.remove(id).is_some() || self.high.remove(id).is_some() {
            Ok(())
        } else {
            Err(CoopPfError::UnknownRobot(id.into()))
        }
    }

    /// Ids of the low-level robots.
    pub fn low_level_ids(&self) -> impl Iterator<Item = &str> {
        self.low.keys().map(String::as_str)
    }

    /// Ids of the high-level robots.
    pub fn high_level_ids(&self) -> impl Iterator<Item = &str> {
        self.high.keys().map(String::as_str)
    }

    /// A low-level robot's odometry pose (`odom_from_base`) at `stamp`: the filter moves by
    /// the increment since the previous one (the first one only sets the reference).
    pub fn odometry(&mut self, id: &str, stamp: f64, odom_from_base: Pose2) -> Result<()> {
        check_finite(
            "odometry",
            &[
                stamp,
                odom_from_base.x,
                odom_from_base.y,
                odom_from_base.theta,
            ],
        )?;
        let r = self
            .low
            .get_mut(id)
            .ok_or_else(|| CoopPfError::UnknownRobot(id.into()))?;
        if let Some((last, prev)) = r.last_odom {
            if stamp < last {
                return Err(CoopPfError::StaleStamp {
                    what: format!("odometry of '{id}'"),
                    stamp,
                    latest: last,
                });
            }
            let inc = prev.between(&odom_from_base);
            r.filter.predict(&inc, &mut self.rng)?;
        }
        r.last_odom = Some((stamp, odom_from_base));
        Ok(())
    }

    /// A high-level robot's pose estimate (map frame) at `stamp`.
    pub fn high_level_pose(&mut self, id: &str, stamp: f64, estimate: PoseEstimate) -> Result<()> {
        check_finite("pose stamp", &[stamp])?;
        estimate.validate(&format!("pose of '{id}'"))?;
        let r = self
            .high
            .get_mut(id)
            .ok_or_else(|| CoopPfError::UnknownRobot(id.into()))?;
        if let Some((last, _)) = r.pose {
            if stamp < last {
                return Err(CoopPfError::StaleStamp {
                    what: format!("pose of '{id}'"),
                    stamp,
                    latest: last,
                });
            }
        }
        r.pose = Some((stamp, estimate));
        Ok(())
    }

    fn high_pose(&self, id: &str, stamp: f64) -> Result<PoseEstimate> {
        let h = &self.high[id];
        let (t, est) = h.pose.ok_or_else(|| CoopPfError::NoObserverPose {
            observer: id.into(),
            reason: "no pose estimate received yet".into(),
        })?;
        if (stamp - t).abs() > self.config.max_pose_age {
            return Err(CoopPfError::NoObserverPose {
                observer: id.into(),
                reason: format!(
                    "pose stamped {t} s is more than max_pose_age = {} s from the observation at {stamp} s",
                    self.config.max_pose_age
                ),
            });
        }
        Ok(est)
    }

    /// Applies a relative observation to the low-level robot involved: the target when a
    /// high-level robot observed it, the observer when it observed a high-level robot.
    pub fn observe(&mut self, obs: &RelativeObservation) -> Result<TeamUpdate> {
        let m = &obs.measurement;
        check_finite(
            "observation",
            &[
                obs.stamp,
                m.range,
                m.bearing,
                m.range_stddev,
                m.bearing_stddev,
            ],
        )?;
        m.validate()?;
        if obs.observer == obs.target {
            return Err(CoopPfError::Unsupported(format!(
                "'{}' observing itself",
                obs.observer
            )));
        }
        let known = |id: &str| self.low.contains_key(id) || self.high.contains_key(id);
        for id in [&obs.observer, &obs.target] {
            if !known(id) {
                return Err(CoopPfError::UnknownRobot(id.clone()));
            }
        }
        let (robot, geometry) = match (
            self.high.contains_key(&obs.observer),
            self.high.contains_key(&obs.target),
        ) {
            (true, false) => (
                &obs.target,
                Geometry::SeenBy(self.high_pose(&obs.observer, obs.stamp)?),
            ),
            (false, true) => {
                let est = self
                    .high_pose(&obs.target, obs.stamp)
                    .map_err(|e| match e {
                        CoopPfError::NoObserverPose { reason, .. } => CoopPfError::NoObserverPose {
                            observer: obs.target.clone(),
                            reason: format!("(observed high-level robot) {reason}"),
                        },
                        e => e,
                    })?;
                (&obs.observer, Geometry::Saw(est))
            }
            (true, true) => {
                return Err(CoopPfError::Unsupported("two high-level robots".into()));
            }
            (false, false) => {
                return Err(CoopPfError::Unsupported("two low-level robots".into()));
            }
        };
        let tolerance = self.config.stamp_tolerance;
        let r = self.low.get_mut(robot).expect("checked above");
        if let Some(last) = r.last_obs {
            if obs.stamp < last {
                return Err(CoopPfError::StaleStamp {
                    what: format!("observation of '{robot}'"),
                    stamp: obs.stamp,
                    latest: last,
                });
            }
        }
        if let Some((last, _)) = r.last_odom {
            if obs.stamp < last - tolerance {
                return Err(CoopPfError::StaleStamp {
                    what: format!("observation of '{robot}' (behind its odometry)"),
                    stamp: obs.stamp,
                    latest: last,
                });
            }
        }
        let observation = Observation {
            measurement: *m,
            geometry,
        };
        let report = r.filter.update(&observation, &mut self.rng)?;
        r.last_obs = Some(obs.stamp);
        if report.outcome == Outcome::Reinitialised {
            r.reinitialisations += 1;
        }
        Ok(TeamUpdate {
            robot: robot.clone(),
            report,
        })
    }

    /// A low-level robot's estimate (`None` until its filter is initialised).
    pub fn estimate(&self, id: &str) -> Result<Option<PoseEstimate>> {
        self.filter(id).map(ParticleFilter::estimate)
    }

    /// A low-level robot's filter (particles, weights).
    pub fn filter(&self, id: &str) -> Result<&ParticleFilter> {
        self.low
            .get(id)
            .map(|r| &r.filter)
            .ok_or_else(|| CoopPfError::UnknownRobot(id.into()))
    }

    /// How many times a low-level robot's filter was re-initialised after divergence.
    pub fn reinitialisations(&self, id: &str) -> Result<usize> {
        self.low
            .get(id)
            .map(|r| r.reinitialisations)
            .ok_or_else(|| CoopPfError::UnknownRobot(id.into()))
    }
}

//! Which collisions to report on `/sim/collisions`: a contact is reported when it starts,
//! then once per `repeat` seconds of sim time while the robot keeps pushing into the same
//! obstacle (a robot held against a wall is stopped on every step; one message per step
//! would flood the topic). A robot that keeps driving into a wall is stopped, accelerates
//! again for a step or two and is stopped again: contacts with the same obstacle less than
//! `hold` apart are one contact.

use multibot_sim::sim::{Collision, Obstacle};

/// One report: the robot, what it hit, and for how long the contact has lasted (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub robot: usize,
    pub with: Obstacle,
    pub duration: f64,
}

/// Per-robot contact state.
#[derive(Debug, Clone)]
pub struct Contacts {
    /// For each robot, if in contact: the obstacle, contact start, last report, last hit.
    state: Vec<Option<(Obstacle, f64, f64, f64)>>,
    repeat: f64,
    hold: f64,
}

impl Contacts {
    /// Reports every `repeat` s of a lasting contact; gaps shorter than `hold` s continue it.
    pub fn new(robots: usize, repeat: f64, hold: f64) -> Contacts {
        Contacts {
            state: vec![None; robots],
            repeat,
            hold,
        }
    }

    /// Takes the collisions of the step that ended at sim time `t`; returns what to report.
    pub fn update(&mut self, t: f64, collisions: &[Collision]) -> Vec<Report> {
        let mut hit = vec![None; self.state.len()];
        for c in collisions {
            if let Some(h) = hit.get_mut(c.robot) {
                *h = Some(c.with.clone());
            }
        }
        let mut out = Vec::new();
        for (i, (state, with)) in self.state.iter_mut().zip(hit).enumerate() {
            match (state.as_mut(), with) {
                (Some((.., hit)), None) if t - *hit <= self.hold + 1e-9 => {}
                (_, None) => *state = None,
                (Some((prev, start, last, hit)), Some(w)) if *prev == w => {
                    *hit = t;
                    if t - *last >= self.repeat - 1e-9 {
                        *last = t;
                        out.push(Report {
                            robot: i,
                            with: w,
                            duration: t - *start,
                        });
                    }
                }
                (_, Some(w)) => {
                    *state = Some((w.clone(), t, t, t));
                    out.push(Report {
                        robot: i,
                        with: w,
                        duration: 0.0,
                    });
                }
            }
        }
        out
    }

    /// Forgets every contact (after a reset or teleport).
    pub fn clear(&mut self) {
        self.state.iter_mut().for_each(|s| *s = None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(robot: usize) -> Collision {
        Collision {
            robot,
            with: Obstacle::Wall,
        }
    }

    #[test]
    fn onset_then_once_per_period_then_again_after_release() {
        let mut c = Contacts::new(2, 1.0, 0.2);
        let mut reports = Vec::new();
        // Robot 0 pushes into a wall for 2.5 s at 100 Hz, stopped on two steps of three
        // (it creeps on between), is free for 0.3 s, hits again.
        for k in 1..=250 {
            let t = k as f64 * 0.01;
            let hits: &[Collision] = if k % 3 == 0 { &[] } else { &[wall(0)] };
            reports.extend(c.update(t, hits).into_iter().map(|r| (t, r)));
        }
        for k in 251..=280 {
            assert!(c.update(k as f64 * 0.01, &[]).is_empty());
        }
        let again = c.update(2.81, &[wall(0)]);
        let times: Vec<f64> = reports.iter().map(|(t, _)| *t).collect();
        assert_eq!(times.len(), 3, "{times:?}");
        assert!((times[0] - 0.01).abs() < 1e-9 && (times[1] - 1.01).abs() < 1e-9);
        // Step 201 is a free one: the second reminder comes with the next hit.
        assert!((times[2] - 2.02).abs() < 1e-9 && (reports[2].1.duration - 2.01).abs() < 1e-9);
        assert_eq!(reports[0].1.duration, 0.0);
        assert_eq!(again.len(), 1);
        assert_eq!(again[0].duration, 0.0);
    }

    #[test]
    fn a_different_obstacle_is_a_new_contact() {
        let mut c = Contacts::new(3, 1.0, 0.2);
        assert_eq!(c.update(0.01, &[wall(1)]).len(), 1);
        let r = c.update(
            0.02,
            &[Collision {
                robot: 1,
                with: Obstacle::Robot(2),
            }],
        );
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].with, Obstacle::Robot(2));
        assert_eq!(r[0].duration, 0.0);
        // Unknown robot indices are ignored, not a panic.
        assert!(c.update(0.03, &[wall(7)]).is_empty());
    }
}

//! Known situations on the simulator in process (kinematic robots, true poses): each
//! asserts what a user would check: everyone arrives (or waits), no contact ever.

use super::*;
use crate::nav::harness::{box_world, run_team, HarnessRobot, TeamOutcome};

/// Waypoints every 0.2 m along the polyline through `pts`.
fn path(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = vec![pts[0]];
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / 0.2).ceil().max(1.0) as usize;
        for k in 1..=n {
            let f = k as f64 / n as f64;
            out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }
    out
}

fn robot(name: &str, start: (f64, f64, f64), pts: Option<&[(f64, f64)]>) -> HarnessRobot {
    HarnessRobot {
        name: name.into(),
        start,
        path: pts.map(path),
    }
}

fn report(o: &TeamOutcome) -> String {
    let mut s = format!(
        "min separation {:.3} m, {:.1} s\n",
        o.min_separation, o.duration
    );
    for r in &o.robots {
        s += &format!(
            "{}: arrived {:?}, contacts wall {} robot {}, stats {:?}, at ({:.2}, {:.2}), {:?}\n",
            r.name,
            r.arrived_at,
            r.wall_contacts,
            r.robot_contacts,
            r.stats,
            r.pose.x,
            r.pose.y,
            r.state
        );
        for (t, e) in &r.events {
            s += &format!("    {t:6.2} {e}\n");
        }
    }
    s
}

/// An 8 x 4 m room split by a wall at x = 4 with a door `door` m wide centred at y = 2.
fn door_world(door: f64) -> multibot_sim::World {
    let h = door / 2.0;
    box_world(
        "door",
        8.0,
        4.0,
        &[[3.9, 0.0, 4.1, 2.0 - h], [3.9, 2.0 + h, 4.1, 4.0]],
    )
}

#[test]
fn two_robots_head_on_through_a_one_robot_door_both_pass_without_contact() {
    let cfg = NavigatorConfig::default();
    let a = [(1.0, 2.0), (3.5, 2.0), (4.5, 2.0), (7.0, 2.2)];
    let b = [(7.0, 2.0), (4.5, 2.0), (3.5, 2.0), (1.0, 1.8)];
    let o = run_team(
        door_world(0.6),
        &[
            robot("robot1", (1.0, 2.0, 0.0), Some(&a)),
            robot("robot2", (7.0, 2.0, std::f64::consts::PI), Some(&b)),
        ],
        &cfg,
        90.0,
        1,
    )
    .unwrap();
    let r = report(&o);
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots.iter().all(|x| x.arrived_at.is_some()), "{r}");
    assert!(
        o.robots.iter().map(|x| x.stats.yields).sum::<u32>() >= 1,
        "someone yielded: {r}"
    );
    assert!(o.min_separation > 0.0, "{r}");
}

/// The junction ([`crate::nav::harness::junction`]) from the given starts: all three must
/// arrive without contact.
fn junction_run(a: (f64, f64), b: (f64, f64), c: (f64, f64)) {
    let o = crate::nav::harness::junction(a.0, b.0, c.1, &NavigatorConfig::default(), 2).unwrap();
    let r = report(&o);
    println!(
        "junction from {a:?}, {b:?}, {c:?}: arrived at {:?} s",
        o.robots.iter().map(|x| x.arrived_at).collect::<Vec<_>>()
    );
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots.iter().all(|x| x.arrived_at.is_some()), "{r}");
}

#[test]
fn three_robots_meeting_at_a_junction_all_get_through() {
    junction_run((1.0, 5.0), (9.0, 5.0), (5.0, 1.0));
}

/// The junction's deadlock seen over DDS (test_navigation): robot1 in the centre heading
/// east, robot2 nose to nose with it in the east corridor on its way north, robot3 waiting
/// in the south corridor. robot2 yields to robot1 but has no room to make way (the way
/// out, north, passes robot1's nose); robot1 must back off and let it turn.
#[test]
fn a_yielding_robot_that_cannot_make_way_is_given_room() {
    junction_run((5.23, 5.01), (5.86, 5.04), (5.0, 3.9));
}

/// The waiting cycle seen over DDS (test_navigation, 2026-12-24): all three at the centre's
/// mouths, robot1 yielding to robot3, robot3 to robot2, robot2 to robot1. The cycle's
/// smallest name (robot1) went after the cycle's patience, and at once yielded again to
/// robot3 (ranked above it, and the cycle gone once robot1 no longer waited): 31 yields,
/// nobody through in 120 s.
#[test]
fn a_waiting_cycle_at_the_centre_of_a_junction_is_broken_for_good() {
    junction_run((4.08, 5.0), (5.93, 5.0), (5.0, 3.9));
}

/// robot2 starts on robot1's goal, at the dead end of the east arm, and must come out past
/// it: robot1 reached its goal in front of robot2 and stood there for good (robot2 kept
/// yielding to a robot going nowhere). A robot at its goal now stands aside for a teammate
/// blocked by it, and nobody yields to a robot at its goal.
#[test]
fn a_robot_parked_on_its_goal_stands_aside_for_a_teammate_shut_in_behind_it() {
    junction_run((3.6, 5.0), (9.0, 5.0), (5.0, 1.0));
}

/// robot1 and robot3 head on in the west arm, robot2 gone north: robot3 stepped aside to
/// a point the corridor's width did not let it reach, again and again. It now backs out
/// the way it came (into the centre and the south arm) once a step aside has failed.
#[test]
fn a_robot_that_cannot_step_aside_in_a_corridor_backs_out_the_way_it_came() {
    junction_run((1.0, 5.0), (7.0, 5.0), (5.0, 3.0));
}

#[test]
fn a_teammate_standing_in_the_corridor_is_driven_round() {
    // A 2 m corridor; a parked robot 0.3 m off its middle line, on the plan.
    let w = box_world("corridor", 8.0, 2.4, &[]);
    let cfg = NavigatorConfig::default();
    let o = run_team(
        w,
        &[
            robot("robot1", (1.0, 1.2, 0.0), Some(&[(1.0, 1.2), (7.0, 1.2)])),
            robot("robot2", (4.0, 1.1, 0.0), None),
        ],
        &cfg,
        60.0,
        3,
    )
    .unwrap();
    let r = report(&o);
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots[0].arrived_at.is_some(), "{r}");
    assert!(o.min_separation > 0.05, "kept clear: {r}");
}

#[test]
fn a_teammate_parked_in_the_doorway_is_never_pushed() {
    let cfg = NavigatorConfig::default();
    let o = run_team(
        door_world(0.6),
        &[
            robot("robot1", (1.0, 2.0, 0.0), Some(&[(1.0, 2.0), (7.0, 2.0)])),
            robot("robot2", (4.0, 2.0, 0.0), None),
        ],
        &cfg,
        40.0,
        4,
    )
    .unwrap();
    let r = report(&o);
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots[0].arrived_at.is_none(), "the door is shut: {r}");
    assert!(
        o.robots[0].stats.recoveries >= 1,
        "it noticed and tried: {r}"
    );
    assert!(o.min_separation > 0.03, "{r}");
}

#[test]
fn a_robot_stuck_against_a_wall_backs_out_and_goes() {
    // Facing a wall 2 cm away; the plan turns back along the room.
    let w = box_world("wall", 6.0, 3.0, &[[3.0, 0.0, 3.2, 3.0]]);
    let cfg = NavigatorConfig::default();
    let start = (3.0 - 0.2 - 0.025, 1.5, 0.0);
    let o = run_team(
        w,
        &[robot("robot1", start, Some(&[(start.0, 1.5), (1.0, 2.0)]))],
        &cfg,
        60.0,
        5,
    )
    .unwrap();
    let r = report(&o);
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots[0].arrived_at.is_some(), "{r}");
}

#[test]
fn the_safety_layer_stops_a_robot_whose_plan_runs_into_a_wall() {
    // The plan goes through a wall (a stale map); planner and safety layer keep it off.
    let w = box_world("wall", 6.0, 3.0, &[[3.0, 0.0, 3.2, 3.0]]);
    let cfg = NavigatorConfig::default();
    let o = run_team(
        w,
        &[robot(
            "robot1",
            (1.0, 1.5, 0.0),
            Some(&[(1.0, 1.5), (5.0, 1.5)]),
        )],
        &cfg,
        30.0,
        6,
    )
    .unwrap();
    let r = report(&o);
    assert_eq!(o.contacts(), 0, "{r}");
    assert!(o.robots[0].arrived_at.is_none());
    assert!(o.robots[0].pose.x < 3.0 - 0.18, "{r}");
    assert!(o.robots[0].stats.recoveries >= 1, "{r}");
}

/// A robot standing in a doorway facing into the room it must leave turns round slowly
/// (here 0.4 rad/s at most, as the dynamic mode's torque loops did in a main-scenario
/// run): the turn is progress, so it turns and goes, no recovery (it used to back up
/// after `progress_timeout`, into the room, turn, back up, ... and never left).
#[test]
fn a_slow_turn_round_in_a_doorway_is_progress_not_a_reason_to_back_up() {
    let mut cfg = NavigatorConfig::default();
    cfg.planner.max_yaw_rate = 0.4;
    for (x, yaw) in [(4.0, 0.0), (4.2, 0.3)] {
        let o = run_team(
            door_world(0.9),
            &[robot(
                "robot1",
                (x, 2.0, yaw),
                Some(&[(x, 2.0), (3.0, 2.0), (1.0, 2.0)]),
            )],
            &cfg,
            40.0,
            1,
        )
        .unwrap();
        let r = report(&o);
        assert!(o.robots[0].arrived_at.is_some(), "{r}");
        assert_eq!(o.robots[0].stats.recoveries, 0, "{r}");
        assert_eq!(o.contacts(), 0, "{r}");
    }
}

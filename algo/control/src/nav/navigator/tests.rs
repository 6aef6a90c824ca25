//! Known situations on the simulator in process (kinematic robots, true poses): each
//! asserts what a user would check: everyone arrives (or waits), no contact ever.

use super::*;
use crate::nav::harness::{box_world, polyline as path, run_team, HarnessRobot, TeamOutcome};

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

/// A plus-shaped junction of 1.2 m corridors centred at (5, 5) in a 10 x 10 m room:
/// robot1 from `a` to the east end, robot2 from `b` through the centre to the north end,
/// robot3 from `c` through the centre to the west end (headings east, west, north). All
/// three must arrive without contact.
fn junction_run(a: (f64, f64), b: (f64, f64), c: (f64, f64)) {
    use std::f64::consts::{FRAC_PI_2, PI};
    let blocks = [
        [0.0, 0.0, 4.4, 4.4],
        [5.6, 0.0, 10.0, 4.4],
        [0.0, 5.6, 4.4, 10.0],
        [5.6, 5.6, 10.0, 10.0],
    ];
    let o = run_team(
        box_world("junction", 10.0, 10.0, &blocks),
        &[
            robot("robot1", (a.0, a.1, 0.0), Some(&[a, (9.0, 5.0)])),
            robot("robot2", (b.0, b.1, PI), Some(&[b, (5.0, 5.0), (5.0, 9.0)])),
            robot(
                "robot3",
                (c.0, c.1, FRAC_PI_2),
                Some(&[c, (5.0, 5.0), (1.0, 5.0)]),
            ),
        ],
        &NavigatorConfig::default(),
        120.0,
        2,
    )
    .unwrap();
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

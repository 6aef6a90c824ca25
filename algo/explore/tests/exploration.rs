//! In-process exploration: simulator + SLAM + planner in the office.

use multibot_explore::scenario::{run, ExploreScenario};
use multibot_explore::{CovarianceMode, Optimality, PlannerConfig, Utility};
use multibot_sim::World;

#[test]
fn short_office_exploration_grows_the_explored_share() {
    let world = World::embedded("office").unwrap();
    let u = Utility::Renyi {
        criterion: Optimality::A,
        mode: CovarianceMode::Full,
    };
    let sc = ExploreScenario::new(world, (3.0, 8.0, 0.0), u, 40.0, 3);
    let rec = run(&sc, &PlannerConfig::default(), &|| 0.0).unwrap();
    let first = rec.explored.first().unwrap().1;
    let last = rec.explored.last().unwrap().1;
    eprintln!(
        "explored {first:.3} -> {last:.3}, accuracy {:?}, {} cycles, {:.1} m",
        rec.accuracy, rec.cycles, rec.distance
    );
    assert!(rec.distance > 5.0, "the robot moved: {}", rec.distance);
    assert!(last > first + 0.1, "explored share grew: {first} -> {last}");
    assert!(last > 0.3, "explored share above 30 %: {last}");
    // Measured (seed 3): free 0.48, occupied 0.20 (most walls not yet seen), BAC 0.34.
    assert!(
        rec.accuracy.free > 0.3 && rec.accuracy.occupied > 0.1,
        "{:?}",
        rec.accuracy
    );
    assert_eq!(rec.pose_uncertainty.len(), rec.history_uncertainty.len());
    assert!(rec
        .pose_uncertainty
        .iter()
        .all(|u| u.is_finite() && *u > 0.0));
}

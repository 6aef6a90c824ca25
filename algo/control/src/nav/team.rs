//! Right of way between teammates (a priority rule with ageing, after Open-RMF's traffic
//! negotiation reduced to its simplest deterministic form).
//!
//! Every robot publishes its navigation state: pose, the next metres of its global path
//! (`path_ahead`), its priority and what it is doing. Two robots are in **conflict** when
//! they are within `coordination_radius` of each other and their intents (position plus
//! path ahead) come within `2 * radius + conflict_margin` **at about the same time**,
//! unless they go the same way (the one behind just follows: the planner and the safety
//! layer keep its distance). Time is measured along the paths (both robots taken at the
//! same speed): two points closer than `2 * radius + conflict_margin`, `s` metres along
//! one moving robot's intent and `s'` along the other's, are occupied at the same time if
//! `|s - s'| < timing_slack` (the slack covers speeds that differ, turns in place, and
//! the paths' sampling). A robot that waits (yielding, blocked, recovering, or
//! with no plan) may be anywhere on its intent from the time it could first get there
//! until any time later, and so may a robot at the end of its plan (its goal): a robot
//! that would reach a shared place later than such a one conflicts with it, one clearly
//! earlier does not. Robots crossing a junction seconds apart thus pass without stopping,
//! while two meeting in a door, or one heading into a place where another waits, still
//! settle the right of way. The test is symmetric (both robots read the same published
//! states), so both sides agree on the conflict. In a conflict:
//!
//! 1. a teammate already yielding to me, or making way for me, leaves me the way;
//! 2. a robot that yields keeps yielding to the same teammate while the conflict lasts
//!    (no flip-flop when priorities cross), unless that teammate is itself yielding to a
//!    third robot and I rank above it; a longer waiting cycle (I wait for a, a for b, ...,
//!    someone for me: with the hysteresis the ranks need not be transitive) is broken by
//!    its smallest name, which no timing can make two robots read differently;
//! 3. otherwise the lower priority yields. Priority is the time a robot has spent
//!    yielding so far (it ages, so nobody starves), ties broken by name (smaller first).
//!
//! A yielding robot stops where it is, before the conflict (detection reaches
//! `coordination_radius` ahead, so it waits outside a door rather than in it). When the
//! robot with the way reports itself blocked by a yielding robot, that one **makes way**:
//! it drives, along a short path through the free space, to the nearest point off the
//! other's way ([`make_way_goal`]). A robot that cannot make way (no free point, or no closer to it
//! after a few seconds: the way out passes the other's nose) gives up for a while and
//! reports itself blocked by that teammate; two robots each blocked by the other are
//! **nose to nose**: the lower-ranked one makes way at once, the higher-ranked one once
//! the block has lasted [`MUTUAL_BLOCK_PATIENCE`] (the other could not move), so the one
//! with the way backs off and lets the other turn out of it.

use serde::{Deserialize, Serialize};

use crate::error::{positive, ControlError};

/// What a robot's navigation is doing (as `multibot_msgs/NavigationStatus.state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NavState {
    /// No plan.
    Idle,
    /// Following its plan.
    Following,
    /// Waiting for a teammate to pass.
    Yielding,
    /// Moving out of a teammate's way.
    MakingWay,
    /// Running a recovery.
    Recovering,
    /// No admissible motion.
    Blocked,
    /// At the plan's end.
    Arrived,
}

impl NavState {
    /// The message constant.
    pub fn code(self) -> u8 {
        match self {
            NavState::Idle => 0,
            NavState::Following => 1,
            NavState::Yielding => 2,
            NavState::MakingWay => 3,
            NavState::Recovering => 4,
            NavState::Blocked => 5,
            NavState::Arrived => 6,
        }
    }

    /// From the message constant (unknown codes: `None`).
    pub fn from_code(c: u8) -> Option<NavState> {
        Some(match c {
            0 => NavState::Idle,
            1 => NavState::Following,
            2 => NavState::Yielding,
            3 => NavState::MakingWay,
            4 => NavState::Recovering,
            5 => NavState::Blocked,
            6 => NavState::Arrived,
            _ => return None,
        })
    }
}

/// A teammate as its navigation status describes it (map frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Teammate {
    /// Its name (namespace).
    pub name: String,
    /// Stamp of the status (s).
    pub stamp: f64,
    /// Position (m).
    pub x: f64,
    /// Position (m).
    pub y: f64,
    /// Heading (rad).
    pub yaw: f64,
    /// Radius (m).
    pub radius: f64,
    /// Commanded speed (m/s).
    pub speed: f64,
    /// Its priority.
    pub priority: f64,
    /// What it does.
    pub state: NavState,
    /// The teammate its state refers to (yielding to, making way for, blocked by).
    pub other: String,
    /// The next metres of its global path.
    pub path_ahead: Vec<(f64, f64)>,
}

impl Teammate {
    /// Why this teammate's data cannot be used, if it cannot (non-finite values, a
    /// negative radius).
    pub fn invalid(&self) -> Option<&'static str> {
        let finite = [
            self.x,
            self.y,
            self.yaw,
            self.radius,
            self.speed,
            self.priority,
            self.stamp,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite {
            return Some("non-finite pose, radius, speed, priority or stamp");
        }
        if self.radius <= 0.0 || self.radius > 5.0 {
            return Some("radius outside (0, 5] m");
        }
        if self
            .path_ahead
            .iter()
            .any(|p| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Some("non-finite path point");
        }
        None
    }
}

/// Coordination parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeamConfig {
    /// Teammates farther than this are not coordinated with (m); 2.5.
    pub coordination_radius: f64,
    /// Intents closer than `2 * radius + conflict_margin` conflict (m); 0.25.
    pub conflict_margin: f64,
    /// Length of the path ahead that counts (and is published) (m); 2.0.
    pub path_ahead: f64,
    /// Headings within this angle go "the same way" (rad); 1.0 (57 degrees).
    pub same_way_angle: f64,
    /// A teammate's status older than this is ignored (s); 1.0.
    pub stale_after: f64,
    /// How much farther along its path one robot may be than the other and still count as
    /// being there at the same time (m of path); 0.6. More than `path_ahead` makes the
    /// test purely spatial.
    pub timing_slack: f64,
}

impl Default for TeamConfig {
    fn default() -> Self {
        TeamConfig {
            coordination_radius: 2.5,
            conflict_margin: 0.25,
            path_ahead: 2.0,
            same_way_angle: 1.0,
            stale_after: 1.0,
            timing_slack: 0.6,
        }
    }
}

impl TeamConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("coordination_radius", self.coordination_radius)?;
        crate::error::non_negative("conflict_margin", self.conflict_margin)?;
        positive("path_ahead", self.path_ahead)?;
        positive("same_way_angle", self.same_way_angle)?;
        positive("stale_after", self.stale_after)?;
        crate::error::non_negative("timing_slack", self.timing_slack)?;
        Ok(())
    }
}

/// My side of a decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Me<'a> {
    /// My name.
    pub name: &'a str,
    /// Position (m).
    pub x: f64,
    /// Position (m).
    pub y: f64,
    /// Heading (rad).
    pub yaw: f64,
    /// Radius (m).
    pub radius: f64,
    /// Priority.
    pub priority: f64,
    /// The teammate I yield to now, if any.
    pub yielding_to: Option<&'a str>,
    /// Whether I wait (my last published state was yielding, making way, blocked or
    /// recovering): as my teammates see me.
    pub waiting: bool,
    /// My path ahead.
    pub path_ahead: &'a [(f64, f64)],
    /// The teammate my last published state said I am blocked by, if any.
    pub blocked_by: Option<&'a str>,
    /// How long (s) I have been blocked by `blocked_by` without a break.
    pub blocked_for: f64,
    /// The teammate I tried and failed to make way for lately, if any (I do not try again
    /// for it until the failure expires).
    pub gave_up_on: Option<&'a str>,
    /// How long (s) [`waiting_cycle`] has found me in a waiting cycle without a break.
    pub in_cycle_for: f64,
    /// The teammates of a waiting cycle I broke ([`breaks_cycle`]): while they still wait,
    /// they are no conflict (until I am past them: the navigator).
    pub passing: &'a [String],
}

/// The decision.
#[derive(Debug, Clone, PartialEq)]
pub enum RightOfWay {
    /// No conflict, or I have the way.
    Proceed,
    /// Yield to this teammate (wait).
    Yield(String),
    /// Make way for this teammate (it is blocked by me while I yield to it).
    MakeWay(String),
}

/// The direction of travel: along the path's first half metre, else the heading.
fn direction(x: f64, y: f64, yaw: f64, path: &[(f64, f64)]) -> f64 {
    path.iter()
        .find(|p| (p.0 - x).hypot(p.1 - y) > 0.3)
        .map(|p| (p.1 - y).atan2(p.0 - x))
        .unwrap_or(yaw)
}

fn intent(x: f64, y: f64, path: &[(f64, f64)]) -> Vec<(f64, f64)> {
    std::iter::once((x, y))
        .chain(path.iter().copied())
        .collect()
}

/// Smallest distance between two point sequences, treated as polylines sampled at their
/// points (the paths are dense: 0.25 m or less between points).
fn closest(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let mut d = f64::INFINITY;
    for p in a {
        for q in b {
            d = d.min((p.0 - q.0).hypot(p.1 - q.1));
        }
    }
    d
}

/// When a robot may be at the points of its intent, in metres along it (both robots taken
/// at the same speed): `[s - h, s + h]` while it moves, `[s - h, inf)` while it waits or at
/// the end of its plan.
struct Timed {
    points: Vec<((f64, f64), f64)>,
    waiting: bool,
    /// The last point is the plan's end (the robot will stand there).
    ends_there: bool,
}

impl Timed {
    fn new(x: f64, y: f64, path: &[(f64, f64)], waiting: bool, horizon: f64) -> Timed {
        let mut s = 0.0;
        let mut last = (x, y);
        let mut points = vec![(last, 0.0)];
        for &p in path {
            s += (p.0 - last.0).hypot(p.1 - last.1);
            points.push((p, s));
            last = p;
        }
        // The published path ahead is cut at `horizon`: a shorter one ends at the goal.
        let ends_there = path.is_empty() || s < horizon - 0.25;
        Timed {
            points,
            waiting: waiting || path.is_empty(),
            ends_there,
        }
    }

    fn window(&self, k: usize, h: f64) -> (f64, f64) {
        let s = self.points[k].1;
        let open = self.waiting || (self.ends_there && k + 1 == self.points.len());
        (s - h, if open { f64::INFINITY } else { s + h })
    }
}

/// Whether the two intents come within `d` of each other at overlapping times.
fn meet(a: &Timed, b: &Timed, d: f64, h: f64) -> bool {
    for (i, (p, _)) in a.points.iter().enumerate() {
        for (j, (q, _)) in b.points.iter().enumerate() {
            if (p.0 - q.0).hypot(p.1 - q.1) >= d {
                continue;
            }
            let (a0, a1) = a.window(i, h);
            let (b0, b1) = b.window(j, h);
            if a0 < b1 && b0 < a1 {
                return true;
            }
        }
    }
    false
}

/// Whether a teammate waits (may stay where it is for any time), from its state.
pub fn waits(state: NavState) -> bool {
    matches!(
        state,
        NavState::Yielding
            | NavState::MakingWay
            | NavState::Blocked
            | NavState::Recovering
            | NavState::Idle
            | NavState::Arrived
    )
}

/// Whether I and `t` are in conflict (see the module docs).
pub fn in_conflict(cfg: &TeamConfig, me: &Me, t: &Teammate) -> bool {
    if (me.x - t.x).hypot(me.y - t.y) > cfg.coordination_radius {
        return false;
    }
    let d = me.radius + t.radius + cfg.conflict_margin;
    let mine = Timed::new(me.x, me.y, me.path_ahead, me.waiting, cfg.path_ahead);
    let theirs = Timed::new(t.x, t.y, &t.path_ahead, waits(t.state), cfg.path_ahead);
    if !meet(&mine, &theirs, d, 0.5 * cfg.timing_slack) {
        return false;
    }
    // Same way: one follows the other; no right of way to settle. A teammate that stands
    // (no path) has no direction: only a moving one can be followed.
    if !t.path_ahead.is_empty() && !me.path_ahead.is_empty() {
        let a = direction(me.x, me.y, me.yaw, me.path_ahead);
        let b = direction(t.x, t.y, t.yaw, &t.path_ahead);
        if crate::types::wrap_angle(a - b).abs() < cfg.same_way_angle {
            return false;
        }
    }
    true
}

/// Priorities closer than this (s) count as equal, so that two robots reading each
/// other's status a control step late still agree on who ranks first.
pub const PRIORITY_HYSTERESIS: f64 = 0.5;

/// Whether `a` ranks above `b` (priority beyond [`PRIORITY_HYSTERESIS`], then name).
pub fn ranks_above(a_priority: f64, a_name: &str, b_priority: f64, b_name: &str) -> bool {
    if (a_priority - b_priority).abs() <= PRIORITY_HYSTERESIS {
        a_name < b_name
    } else {
        a_priority > b_priority
    }
}

/// How long a robot with the way waits, blocked nose to nose by a teammate that is
/// blocked by it too, before it makes way itself (s): long enough for the lower-ranked
/// one's "making way" to arrive, if it can move.
pub const MUTUAL_BLOCK_PATIENCE: f64 = 1.0;

/// How long a waiting cycle of three or more robots lasts before its smallest name goes (s).
pub const CYCLE_PATIENCE: f64 = 3.0;

/// A waiting cycle's member for [`cycle_goer`]: name, position, radius, intent.
type Member<'a> = (&'a str, (f64, f64), f64, Vec<(f64, f64)>);

/// Who goes in a waiting cycle (`me` and the teammates `cycle` names): among those whose
/// path ahead keeps clear of every other member's body (both radii plus `conflict_margin`),
/// the smallest name; if none does, the smallest name of all. The one that can move goes
/// (in a junction, the robot whose way out does not pass another's nose), and all read the
/// same published states, so all agree.
pub fn cycle_goer(cfg: &TeamConfig, me: &Me, teammates: &[Teammate], cycle: &[String]) -> String {
    let mut members: Vec<Member> = vec![(
        me.name,
        (me.x, me.y),
        me.radius,
        intent(me.x, me.y, me.path_ahead),
    )];
    for t in teammates.iter().filter(|t| cycle.contains(&t.name)) {
        members.push((
            &t.name,
            (t.x, t.y),
            t.radius,
            intent(t.x, t.y, &t.path_ahead),
        ));
    }
    let clear = |i: usize| {
        let (_, _, r, way) = &members[i];
        members
            .iter()
            .enumerate()
            .all(|(j, (_, p, rj, _))| j == i || closest(way, &[*p]) >= r + rj + cfg.conflict_margin)
    };
    let free: Vec<&str> = (0..members.len())
        .filter(|&i| clear(i))
        .map(|i| members[i].0)
        .collect();
    let pool: Vec<&str> = if free.is_empty() {
        members.iter().map(|m| m.0).collect()
    } else {
        free
    };
    pool.into_iter().min().unwrap_or(me.name).to_string()
}

/// Whether I go through the waiting cycle I am in: it has lasted [`CYCLE_PATIENCE`] and
/// [`cycle_goer`] names me.
pub fn breaks_cycle(cfg: &TeamConfig, me: &Me, teammates: &[Teammate]) -> bool {
    let cycle = waiting_cycle(me, teammates);
    cycle.len() >= 2
        && me.in_cycle_for >= CYCLE_PATIENCE
        && cycle_goer(cfg, me, teammates, &cycle) == me.name
}

/// The teammates in a waiting cycle through me: I yield to `a`, `a` yields to (or makes way
/// for) `b`, and so on back to me; empty when my chain of waits ends elsewhere.
pub fn waiting_cycle(me: &Me, teammates: &[Teammate]) -> Vec<String> {
    let mut chain: Vec<String> = Vec::new();
    let mut next = me.yielding_to;
    while let Some(n) = next {
        if n == me.name {
            return chain;
        }
        if chain.iter().any(|c| c == n) {
            return vec![]; // a cycle that does not pass through me
        }
        let Some(t) = teammates.iter().find(|t| t.name == n) else {
            return vec![];
        };
        chain.push(t.name.clone());
        next = matches!(t.state, NavState::Yielding | NavState::MakingWay)
            .then_some(t.other.as_str())
            .filter(|o| !o.is_empty());
    }
    vec![]
}

/// The decision for me against my (fresh, valid) teammates (see the module docs).
pub fn right_of_way(cfg: &TeamConfig, me: &Me, teammates: &[Teammate]) -> RightOfWay {
    let blocked_by_me = |t: &Teammate| t.state == NavState::Blocked && t.other == me.name;
    // A teammate blocked by me while I yield to it: make way first (unless I just
    // failed to: then I stay, blocked, and it is for the other to give me room).
    if let Some(to) = me.yielding_to {
        if let Some(t) = teammates.iter().find(|t| t.name == to) {
            if blocked_by_me(t) && me.gave_up_on != Some(to) {
                return RightOfWay::MakeWay(t.name.clone());
            }
        }
    }
    // Nose to nose: a teammate blocked by me while I am blocked by it. The lower-ranked
    // one makes way at once; the higher-ranked one only once the block has lasted
    // (the other could not move: it gave up making way, see the navigator).
    if let Some(b) = me.blocked_by {
        if let Some(t) = teammates.iter().find(|t| t.name == b) {
            let below = ranks_above(t.priority, &t.name, me.priority, me.name);
            if blocked_by_me(t)
                && me.yielding_to != Some(b)
                && me.gave_up_on != Some(b)
                && (below || me.blocked_for >= MUTUAL_BLOCK_PATIENCE)
            {
                return RightOfWay::MakeWay(t.name.clone());
            }
        }
    }
    let mut conflicts: Vec<&Teammate> = teammates
        .iter()
        .filter(|t| in_conflict(cfg, me, t))
        .collect();
    // Rule 1: those who leave me the way are no conflict. Both yielding to each other
    // (each decided on the other's slightly older status): the smaller name goes, a rule
    // that no timing can make both sides read differently.
    let mut keep_yielding = None;
    conflicts.retain(|t| {
        let leaves_me =
            matches!(t.state, NavState::Yielding | NavState::MakingWay) && t.other == me.name;
        // (One making way for me does so on purpose: I go, whatever the names.)
        if leaves_me
            && t.state == NavState::Yielding
            && me.yielding_to == Some(t.name.as_str())
            && t.name.as_str() < me.name
        {
            keep_yielding = Some(t.name.clone());
        }
        !leaves_me
    });
    if let Some(t) = keep_yielding {
        return RightOfWay::Yield(t);
    }
    // A waiting cycle of three or more through me (I yield to a, a to b, ..., someone to
    // me: every one of them waits, directly or not, for me; two are rule 1) that has lasted
    // CYCLE_PATIENCE (most resolve themselves as robots pass): one of them goes
    // ([`cycle_goer`]). Ranks cannot settle it: with the hysteresis they need not be
    // transitive, and they age alike while all wait.
    if breaks_cycle(cfg, me, teammates) {
        let cycle = waiting_cycle(me, teammates);
        conflicts.retain(|t| !cycle.contains(&t.name));
    }
    // Teammates of a cycle I broke, while they still wait: I keep the way through them
    // (once I no longer waited the cycle was gone, and the ranks made me yield again at
    // once: a junction livelocked so for 120 s over DDS).
    conflicts.retain(|t| !(me.passing.contains(&t.name) && waits(t.state)));
    if conflicts.is_empty() {
        return RightOfWay::Proceed;
    }
    // Rule 2: keep yielding to the same teammate while the conflict lasts.
    if let Some(to) = me.yielding_to {
        if let Some(t) = conflicts.iter().find(|t| t.name == to) {
            let cycle = t.state == NavState::Yielding
                && t.other != me.name
                && ranks_above(me.priority, me.name, t.priority, &t.name);
            if !cycle {
                return RightOfWay::Yield(t.name.clone());
            }
        }
    }
    // Rule 3: the highest-ranked conflicting teammate above me gets the way.
    conflicts
        .iter()
        .filter(|t| ranks_above(t.priority, &t.name, me.priority, me.name))
        .max_by(|a, b| {
            a.priority
                .total_cmp(&b.priority)
                .then_with(|| b.name.cmp(&a.name))
        })
        .map(|t| RightOfWay::Yield(t.name.clone()))
        .unwrap_or(RightOfWay::Proceed)
}

/// How far [`make_way_goal`] searches (m of straight distance from me): inside the local
/// costmap (4 m square around the robot).
pub const MAKE_WAY_REACH: f64 = 1.8;
/// The grid step of that search (m).
const MAKE_WAY_STEP: f64 = 0.1;
/// Where to go to make way for `t`, and how: a shortest path over the free space around me
/// (8-connected grid of 0.1 m within [`MAKE_WAY_REACH`], through the points that
/// `admissible` accepts and not through `t`) to the nearest point off `t`'s way: at least
/// both radii plus `conflict_margin` (no conflict any more) from its position and path
/// ahead, that path taken on straight for another 1.5 m when it reaches the whole
/// `path_ahead` horizon (it goes on beyond: stepping back along it only puts me in its way
/// again). In a corridor the nearest such point may be behind me and round a corner (back
/// out of the corridor into a side arm of a junction), which no point within a metre of me
/// is. With no such point in reach, the reachable point farthest from `t`'s way, if it is at
/// least 5 cm farther than where I stand; else `None`. The path runs from the first step to
/// the goal (its last point).
pub fn make_way_goal(
    cfg: &TeamConfig,
    me: (f64, f64),
    my_radius: f64,
    t: &Teammate,
    admissible: &dyn Fn(f64, f64) -> bool,
) -> Option<Vec<(f64, f64)>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut theirs = intent(t.x, t.y, &t.path_ahead);
    let len: f64 = theirs
        .windows(2)
        .map(|w| (w[0].0 - w[1].0).hypot(w[0].1 - w[1].1))
        .sum();
    if len >= 0.9 * cfg.path_ahead && theirs.len() >= 2 {
        let (a, b) = (theirs[theirs.len() - 2], theirs[theirs.len() - 1]);
        let d = (b.0 - a.0).hypot(b.1 - a.1);
        if d > 1e-6 {
            let u = ((b.0 - a.0) / d, (b.1 - a.1) / d);
            theirs.extend((1..=6).map(|k| {
                let s = 0.25 * k as f64;
                (b.0 + s * u.0, b.1 + s * u.1)
            }));
        }
    }
    let clear = my_radius + t.radius + cfg.conflict_margin;
    let body = my_radius + t.radius;
    let n = (MAKE_WAY_REACH / MAKE_WAY_STEP).round() as i64;
    let side = (2 * n + 1) as usize;
    let at = |i: i64, j: i64| {
        (
            me.0 + i as f64 * MAKE_WAY_STEP,
            me.1 + j as f64 * MAKE_WAY_STEP,
        )
    };
    let index = |i: i64, j: i64| ((j + n) as usize) * side + (i + n) as usize;
    let passable = |i: i64, j: i64| {
        let p = at(i, j);
        i.abs().max(j.abs()) <= n
            && ((i * i + j * j) as f64).sqrt() <= n as f64
            && (p.0 - t.x).hypot(p.1 - t.y) >= body
            && admissible(p.0, p.1)
    };
    // Dijkstra in millimetres (integers: a total order, no float keys).
    let mut dist = vec![u32::MAX; side * side];
    let mut prev = vec![usize::MAX; side * side];
    let mut heap = BinaryHeap::new();
    dist[index(0, 0)] = 0;
    heap.push(Reverse((0u32, 0i64, 0i64)));
    let here = closest(&[me], &theirs);
    let mut fallback: Option<(usize, f64)> = None;
    let mut found = None;
    while let Some(Reverse((d, i, j))) = heap.pop() {
        let k = index(i, j);
        if d > dist[k] {
            continue;
        }
        let p = at(i, j);
        let off = closest(&[p], &theirs);
        if off >= clear {
            found = Some(k);
            break;
        }
        if off > here + 0.05 && fallback.is_none_or(|(_, f)| off > f + 1e-9) {
            fallback = Some((k, off));
        }
        for (di, dj, c) in [
            (1, 0, 100),
            (-1, 0, 100),
            (0, 1, 100),
            (0, -1, 100),
            (1, 1, 141),
            (1, -1, 141),
            (-1, 1, 141),
            (-1, -1, 141),
        ] {
            let (a, b) = (i + di, j + dj);
            if !passable(a, b) {
                continue;
            }
            let kb = index(a, b);
            let nd = d + c;
            if nd < dist[kb] {
                dist[kb] = nd;
                prev[kb] = k;
                heap.push(Reverse((nd, a, b)));
            }
        }
    }
    let goal = found.or(fallback.map(|f| f.0))?;
    let mut path = Vec::new();
    let mut k = goal;
    while k != index(0, 0) {
        let (i, j) = ((k % side) as i64 - n, (k / side) as i64 - n);
        path.push(at(i, j));
        k = prev[k];
    }
    path.reverse();
    if path.is_empty() {
        path.push(me); // already off its way: stay
    }
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mate(name: &str, x: f64, y: f64, path: Vec<(f64, f64)>, priority: f64) -> Teammate {
        Teammate {
            name: name.into(),
            stamp: 0.0,
            x,
            y,
            yaw: 0.0,
            radius: 0.18,
            speed: 0.3,
            priority,
            state: NavState::Following,
            other: String::new(),
            path_ahead: path,
        }
    }

    fn line(from: (f64, f64), to: (f64, f64)) -> Vec<(f64, f64)> {
        (1..=8)
            .map(|k| {
                let f = k as f64 / 8.0;
                (from.0 + f * (to.0 - from.0), from.1 + f * (to.1 - from.1))
            })
            .collect()
    }

    fn me<'a>(name: &'a str, x: f64, y: f64, path: &'a [(f64, f64)], p: f64) -> Me<'a> {
        Me {
            name,
            x,
            y,
            yaw: 0.0,
            radius: 0.18,
            priority: p,
            yielding_to: None,
            waiting: false,
            path_ahead: path,
            blocked_by: None,
            blocked_for: 0.0,
            gave_up_on: None,
            in_cycle_for: 0.0,
            passing: &[],
        }
    }

    #[test]
    fn head_on_the_lower_priority_yields_and_the_other_proceeds() {
        let cfg = TeamConfig::default();
        // Robot a at (0, 0) going +x, robot b at (2, 0) going -x: a head-on conflict.
        let pa = line((0.0, 0.0), (2.0, 0.0));
        let pb = line((2.0, 0.0), (0.0, 0.0));
        let a = me("robot1", 0.0, 0.0, &pa, 0.0);
        let b = mate("robot2", 2.0, 0.0, pb.clone(), 0.0);
        assert!(in_conflict(&cfg, &a, &b));
        // Equal priorities: the name decides (robot1 first).
        assert_eq!(
            right_of_way(&cfg, &a, std::slice::from_ref(&b)),
            RightOfWay::Proceed
        );
        let b_me = me("robot2", 2.0, 0.0, &pb, 0.0);
        let a_mate = mate("robot1", 0.0, 0.0, pa.clone(), 0.0);
        assert_eq!(
            right_of_way(&cfg, &b_me, std::slice::from_ref(&a_mate)),
            RightOfWay::Yield("robot1".into())
        );
        // Ageing: robot2 has waited 5 s: it now ranks first.
        let b_aged = Me {
            priority: 5.0,
            ..b_me.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &b_aged, std::slice::from_ref(&a_mate)),
            RightOfWay::Proceed
        );
        // ...but a robot already yielding keeps yielding while the conflict lasts.
        let b_locked = Me {
            priority: 5.0,
            yielding_to: Some("robot1"),
            ..b_me.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &b_locked, std::slice::from_ref(&a_mate)),
            RightOfWay::Yield("robot1".into())
        );
        // And robot1 keeps the way when robot2 yields to it, whatever the priorities.
        let b_yielding = Teammate {
            state: NavState::Yielding,
            other: "robot1".into(),
            priority: 5.0,
            ..b.clone()
        };
        assert_eq!(right_of_way(&cfg, &a, &[b_yielding]), RightOfWay::Proceed);
    }

    #[test]
    fn same_way_far_apart_and_crossing_cases() {
        let cfg = TeamConfig::default();
        // Following in a corridor: both go +x, b 1 m ahead: no conflict.
        let pa = line((0.0, 0.0), (2.0, 0.0));
        let a = me("robot2", 0.0, 0.0, &pa, 0.0);
        let b = mate("robot1", 1.0, 0.0, line((1.0, 0.0), (3.0, 0.0)), 0.0);
        assert!(!in_conflict(&cfg, &a, &b));
        // Far apart: none.
        let c = mate("robot1", 6.0, 0.0, line((6.0, 0.0), (4.0, 0.0)), 0.0);
        assert!(!in_conflict(&cfg, &a, &c));
        // Crossing at a junction: a goes +x, d comes down -y through (1, 0).
        let d = mate("robot1", 1.0, 1.0, line((1.0, 1.0), (1.0, -1.0)), 0.0);
        assert!(in_conflict(&cfg, &a, &d));
        assert_eq!(
            right_of_way(&cfg, &a, &[d]),
            RightOfWay::Yield("robot1".into())
        );
        // A standing teammate on my path (no path of its own) is a conflict.
        let s = mate("robot1", 1.0, 0.0, vec![], 0.0);
        assert!(in_conflict(&cfg, &a, &s));
    }

    #[test]
    fn conflicts_are_timed_along_the_paths() {
        let cfg = TeamConfig::default();
        // I go +x from (0, 0); the crossing is at (0.4, 0), 0.4 m along my path.
        let pa = line((0.0, 0.0), (2.0, 0.0));
        let a = me("robot2", 0.0, 0.0, &pa, 0.0);
        // A teammate coming down -y through (0.4, 0) from 1.9 m away: it gets there 1.5 m
        // of path after me, when I have cleared the crossing: no conflict, nobody stops.
        let late = mate("robot1", 0.4, 1.9, line((0.4, 1.9), (0.4, -0.1)), 0.0);
        assert!(!in_conflict(&cfg, &a, &late));
        // The same teammate 0.5 m from the crossing meets me there: conflict.
        let near = mate("robot1", 0.4, 0.5, line((0.4, 0.5), (0.4, -1.5)), 0.0);
        assert!(in_conflict(&cfg, &a, &near));
        // Symmetric: it sees the same.
        let late_me = me("robot1", 0.4, 1.9, &late.path_ahead, 0.0);
        let a_mate = mate("robot2", 0.0, 0.0, pa.clone(), 0.0);
        assert!(!in_conflict(&cfg, &late_me, &a_mate));
        // A purely spatial test (a slack beyond the paths' lengths) finds the late one too.
        let spatial = TeamConfig {
            timing_slack: 4.0,
            ..cfg.clone()
        };
        assert!(in_conflict(&spatial, &a, &late));
        // A teammate waiting 1.9 m up its path may start any time: if it waits where my
        // path goes later than it could get there, we conflict...
        let waiting = Teammate {
            state: NavState::Yielding,
            other: "robot3".into(),
            ..mate("robot1", 1.6, 0.3, line((1.6, 0.3), (1.6, -1.7)), 0.0)
        };
        assert!(in_conflict(&cfg, &a, &waiting));
        // ...but not when I am clearly past before it could come (the crossing is 2 m
        // along its path, 0.4 m along mine).
        let waiting_far = Teammate {
            state: NavState::Yielding,
            other: "robot3".into(),
            ..mate("robot1", 0.4, 2.2, line((0.4, 2.2), (0.4, 0.2)), 0.0)
        };
        assert!(!in_conflict(&cfg, &a, &waiting_far));
        // A robot standing on my path, however far along, is a conflict (it stays there).
        let parked = Teammate {
            state: NavState::Arrived,
            ..mate("robot1", 1.8, 0.0, vec![], 0.0)
        };
        assert!(in_conflict(&cfg, &a, &parked));
        // The end of a teammate's plan (a goal 1 m along its path, short of the 2 m
        // horizon) on my path farther along than it: it will stand there: conflict.
        let goal = mate("robot1", 1.5, 1.0, line((1.5, 1.0), (1.5, 0.0)), 0.0);
        assert!(in_conflict(&cfg, &a, &goal));
        // Bad slack refused.
        let bad = TeamConfig {
            timing_slack: -1.0,
            ..cfg
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn a_waiting_cycle_is_broken_by_its_top_robot_and_blocked_teammates_get_way() {
        let cfg = TeamConfig::default();
        let pa = line((0.0, 0.0), (2.0, 0.0));
        // I (priority 3) yield to robot2 (priority 1), which yields to robot3: I go.
        let mut t = mate("robot2", 2.0, 0.0, line((2.0, 0.0), (0.0, 0.0)), 1.0);
        t.state = NavState::Yielding;
        t.other = "robot3".into();
        let m = Me {
            yielding_to: Some("robot2"),
            ..me("robot1", 0.0, 0.0, &pa, 3.0)
        };
        assert_eq!(
            right_of_way(&cfg, &m, std::slice::from_ref(&t)),
            RightOfWay::Proceed
        );
        // The teammate I yield to reports itself blocked by me: make way.
        t.state = NavState::Blocked;
        t.other = "robot1".into();
        assert_eq!(
            right_of_way(&cfg, &m, std::slice::from_ref(&t)),
            RightOfWay::MakeWay("robot2".into())
        );
        // ... unless I just failed to: I stay (yielding, blocked).
        let failed = Me {
            gave_up_on: Some("robot2"),
            ..m.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &failed, std::slice::from_ref(&t)),
            RightOfWay::Yield("robot2".into())
        );
        // The make-way goal is admissible and away from its path (along y here).
        let way = make_way_goal(&cfg, (0.0, 0.0), 0.18, &t, &|_, y| y > -0.5).unwrap();
        let g = *way.last().unwrap();
        assert!(g.1 > 0.5, "{g:?}");
        assert!(make_way_goal(&cfg, (0.0, 0.0), 0.18, &t, &|_, _| false).is_none());
        // Bad teammate data is recognised.
        let mut bad = t.clone();
        bad.x = f64::NAN;
        assert!(bad.invalid().is_some());
        assert!(t.invalid().is_none());
        assert_eq!(
            NavState::from_code(NavState::MakingWay.code()),
            Some(NavState::MakingWay)
        );
        assert_eq!(NavState::from_code(99), None);
    }

    /// The junction deadlock seen over DDS: robot1 yields to robot3, robot3 to robot2,
    /// robot2 to robot1, with priorities such that each ranks below the one it yields to
    /// (robot2 within the hysteresis of robot1, so the name decides there). Once the cycle
    /// has lasted, exactly one robot goes, its smallest name, and the others keep waiting.
    #[test]
    fn a_three_robot_waiting_cycle_with_intransitive_ranks_is_broken_by_one_robot() {
        let cfg = TeamConfig::default();
        // Where they stood, round a junction at (0, 0): robot1 heading east, robot2 west
        // then north, robot3 north then west.
        let p1 = line((0.25, 0.27), (2.0, 0.0));
        let p2 = [
            line((0.81, -0.04), (0.0, 0.0)),
            line((0.0, 0.0), (0.0, 1.0)),
        ]
        .concat();
        let p3 = [
            line((-0.18, -0.26), (0.0, 0.0)),
            line((0.0, 0.0), (-1.0, 0.0)),
        ]
        .concat();
        let status = |name: &str, x, y, path: &[(f64, f64)], pr, other: &str| {
            let mut t = mate(name, x, y, path.to_vec(), pr);
            t.state = NavState::Yielding;
            t.other = other.into();
            t
        };
        let r1 = status("robot1", 0.25, 0.27, &p1, 43.2, "robot3");
        let r2 = status("robot2", 0.81, -0.04, &p2, 43.7, "robot1");
        let r3 = status("robot3", -0.18, -0.26, &p3, 43.8, "robot2");
        // Each ranks below the one it waits for: no pairwise rule breaks the cycle.
        assert!(ranks_above(43.8, "robot3", 43.2, "robot1"));
        assert!(ranks_above(43.7, "robot2", 43.8, "robot3") || 43.8 - 43.7 <= 0.5);
        assert!(ranks_above(43.2, "robot1", 43.7, "robot2"));
        let decide = |t: &Teammate, others: [&Teammate; 2], cycle_for: f64| {
            let m = Me {
                yielding_to: Some(t.other.as_str()),
                in_cycle_for: cycle_for,
                ..me(&t.name, t.x, t.y, &t.path_ahead, t.priority)
            };
            let others: Vec<Teammate> = others.into_iter().cloned().collect();
            assert_eq!(waiting_cycle(&m, &others).len(), 2);
            right_of_way(&cfg, &m, &others)
        };
        // A fresh cycle may resolve itself (a robot passes): everyone keeps waiting.
        assert_eq!(
            decide(&r1, [&r2, &r3], 1.0),
            RightOfWay::Yield("robot3".into())
        );
        // One that lasts: robot1 goes, the others keep waiting.
        let long = CYCLE_PATIENCE;
        assert_eq!(decide(&r1, [&r2, &r3], long), RightOfWay::Proceed);
        assert_eq!(
            decide(&r2, [&r1, &r3], long),
            RightOfWay::Yield("robot1".into())
        );
        assert_eq!(
            decide(&r3, [&r1, &r2], long),
            RightOfWay::Yield("robot2".into())
        );
        // No cycle (robot3 waits for nobody): robot1 keeps yielding to it.
        let mut free = r3.clone();
        free.state = NavState::Following;
        free.other.clear();
        let m = Me {
            yielding_to: Some("robot3"),
            in_cycle_for: long,
            ..me("robot1", r1.x, r1.y, &p1, r1.priority)
        };
        assert!(waiting_cycle(&m, &[r2.clone(), free.clone()]).is_empty());
        assert_eq!(
            right_of_way(&cfg, &m, &[r2.clone(), free]),
            RightOfWay::Yield("robot3".into())
        );
    }

    #[test]
    fn nose_to_nose_the_lower_makes_way_at_once_and_the_higher_once_the_block_lasts() {
        let cfg = TeamConfig::default();
        // robot1 (priority 3) going +x, robot2 (priority 0) 0.6 m ahead going -x, each
        // blocked by the other.
        let pa = line((0.0, 0.0), (2.0, 0.0));
        let pb = line((0.6, 0.0), (-1.4, 0.0));
        let mut high_mate = mate("robot1", 0.0, 0.0, pa.clone(), 3.0);
        high_mate.state = NavState::Blocked;
        high_mate.other = "robot2".into();
        let mut low_mate = mate("robot2", 0.6, 0.0, pb.clone(), 0.0);
        low_mate.state = NavState::Blocked;
        low_mate.other = "robot1".into();
        let low = Me {
            blocked_by: Some("robot1"),
            ..me("robot2", 0.6, 0.0, &pb, 0.0)
        };
        assert_eq!(
            right_of_way(&cfg, &low, std::slice::from_ref(&high_mate)),
            RightOfWay::MakeWay("robot1".into())
        );
        // The higher waits for the lower to move ...
        let high = Me {
            blocked_by: Some("robot2"),
            blocked_for: 0.5,
            ..me("robot1", 0.0, 0.0, &pa, 3.0)
        };
        assert_eq!(
            right_of_way(&cfg, &high, std::slice::from_ref(&low_mate)),
            RightOfWay::Proceed
        );
        // ... and makes way itself once the block has lasted (the lower could not move).
        let high_late = Me {
            blocked_for: MUTUAL_BLOCK_PATIENCE,
            ..high.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &high_late, std::slice::from_ref(&low_mate)),
            RightOfWay::MakeWay("robot2".into())
        );
        // Not when it just failed to, nor when the other is not blocked by it.
        let high_failed = Me {
            gave_up_on: Some("robot2"),
            ..high_late.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &high_failed, std::slice::from_ref(&low_mate)),
            RightOfWay::Proceed
        );
        let mut elsewhere = low_mate.clone();
        elsewhere.other = "robot3".into();
        assert_eq!(
            right_of_way(&cfg, &high_late, std::slice::from_ref(&elsewhere)),
            RightOfWay::Proceed
        );
        // One making way for me leaves me the way, even if I was yielding to it and its
        // name comes first.
        let mut making = high_mate.clone();
        making.state = NavState::MakingWay;
        making.other = "robot2".into();
        let low_yielding = Me {
            yielding_to: Some("robot1"),
            ..me("robot2", 0.6, 0.0, &pb, 0.0)
        };
        assert_eq!(
            right_of_way(&cfg, &low_yielding, std::slice::from_ref(&making)),
            RightOfWay::Proceed
        );
    }

    /// A plus of 1.2 m corridors centred at (5, 5) in a 10 m square (the DDS junction
    /// test's world): admissible where the clearance to the walls is at least 0.24 m.
    fn plus_admissible(x: f64, y: f64) -> bool {
        let blocks = [
            (0.0, 0.0, 4.4, 4.4),
            (5.6, 0.0, 10.0, 4.4),
            (0.0, 5.6, 4.4, 10.0),
            (5.6, 5.6, 10.0, 10.0),
        ];
        let clearance = blocks
            .iter()
            .map(|&(x0, y0, x1, y1)| {
                let dx = (x0 - x).max(x - x1).max(0.0);
                let dy = (y0 - y).max(y - y1).max(0.0);
                if dx == 0.0 && dy == 0.0 {
                    0.0
                } else {
                    dx.hypot(dy)
                }
            })
            .fold(f64::INFINITY, f64::min)
            .min(x.min(y).min(10.0 - x).min(10.0 - y));
        clearance >= 0.24
    }

    #[test]
    fn making_way_in_a_corridor_backs_out_into_a_side_arm() {
        // Where CI's junction run deadlocked: robot1 (going east) at the mouth of the east
        // corridor, robot2 0.6 m ahead of it coming west, then turning north.
        let me_at = (5.58, 4.83);
        let mut path = line((6.11, 5.17), (5.0, 5.0));
        path.extend(line((5.0, 5.0), (5.0, 6.0)));
        let robot2 = mate("robot2", 6.11, 5.17, path.clone(), 0.0);
        let way = make_way_goal(
            &TeamConfig::default(),
            me_at,
            0.18,
            &robot2,
            &plus_admissible,
        )
        .expect("a way out");
        let goal = *way.last().unwrap();
        let theirs = intent(robot2.x, robot2.y, &path);
        // Off robot2's way, in the south or the west arm (the north one is robot2's).
        assert!(closest(&[goal], &theirs) >= 0.61, "{goal:?}");
        assert!(goal.1 < 4.4 || goal.0 < 4.4, "{goal:?}");
        // A connected path of free points that never touches robot2, and a short one.
        let mut prev = me_at;
        let mut len = 0.0;
        for &p in &way {
            let step = (p.0 - prev.0).hypot(p.1 - prev.1);
            assert!(step < 0.15, "{prev:?} -> {p:?}");
            assert!(plus_admissible(p.0, p.1) && (p.0 - 6.11).hypot(p.1 - 5.17) >= 0.36);
            len += step;
            prev = p;
        }
        assert!(len < 2.0, "{len}");
    }

    #[test]
    fn making_way_in_the_open_steps_just_aside() {
        // robot2 comes straight at me along y = 0 in free space: the nearest point off its
        // way is about 0.61 m to a side (both radii and the conflict margin), reached in a
        // straight line.
        let cfg = TeamConfig::default();
        let robot2 = mate("robot2", 1.0, 0.0, line((1.0, 0.0), (-1.0, 0.0)), 0.0);
        let way = make_way_goal(&cfg, (0.0, 0.0), 0.18, &robot2, &|_, _| true).expect("free space");
        let goal = *way.last().unwrap();
        assert!(
            goal.1.abs() >= 0.61 && goal.1.abs() < 0.75 && goal.0.abs() < 0.2,
            "{goal:?}"
        );
        // Already off its way: stay.
        let passing = mate("robot2", 1.0, 1.0, line((1.0, 1.0), (-1.0, 1.0)), 0.0);
        let way = make_way_goal(&cfg, (0.0, 0.0), 0.18, &passing, &|_, _| true).unwrap();
        assert_eq!(way, vec![(0.0, 0.0)]);
        // Walled in (nothing admissible) with robot2 on me: nowhere to go.
        assert_eq!(
            make_way_goal(&cfg, (0.0, 0.0), 0.18, &robot2, &|_, _| false),
            None
        );
    }

    #[test]
    fn the_cycle_member_whose_way_is_clear_goes_and_keeps_the_way_while_the_others_wait() {
        let cfg = TeamConfig::default();
        // The junction's cycle over DDS: robot1 at the west mouth heading east (its way runs
        // through robot2), robot2 at the east mouth heading west then north (clear of both),
        // robot3 at the south mouth heading north then west (its way runs through robot1).
        let p1 = line((4.09, 5.0), (6.09, 5.0));
        let p2 = [line((5.94, 5.0), (5.0, 5.0)), line((5.0, 5.0), (5.0, 6.0))].concat();
        let p3 = [line((5.0, 3.91), (5.0, 5.0)), line((5.0, 5.0), (4.1, 5.0))].concat();
        let status = |name: &str, x, y, path: &[(f64, f64)], pr, other: &str| {
            let mut t = mate(name, x, y, path.to_vec(), pr);
            t.state = NavState::Yielding;
            t.other = other.into();
            t
        };
        let r1 = status("robot1", 4.09, 5.0, &p1, 40.0, "robot3");
        let r2 = status("robot2", 5.94, 5.0, &p2, 40.5, "robot1");
        let r3 = status("robot3", 5.0, 3.91, &p3, 41.0, "robot2");
        fn as_me(t: &Teammate, cycle_for: f64) -> Me<'_> {
            Me {
                yielding_to: Some(t.other.as_str()),
                waiting: true,
                in_cycle_for: cycle_for,
                ..me(&t.name, t.x, t.y, &t.path_ahead, t.priority)
            }
        }
        let m2 = as_me(&r2, CYCLE_PATIENCE);
        let cycle = waiting_cycle(&m2, &[r1.clone(), r3.clone()]);
        assert_eq!(cycle.len(), 2);
        assert_eq!(
            cycle_goer(&cfg, &m2, &[r1.clone(), r3.clone()], &cycle),
            "robot2"
        );
        // Every member names the same one; robot2 goes, the others keep waiting.
        assert!(breaks_cycle(&cfg, &m2, &[r1.clone(), r3.clone()]));
        assert_eq!(
            right_of_way(&cfg, &m2, &[r1.clone(), r3.clone()]),
            RightOfWay::Proceed
        );
        for (t, others) in [(&r1, [&r2, &r3]), (&r3, [&r1, &r2])] {
            let m = as_me(t, CYCLE_PATIENCE);
            let others: Vec<Teammate> = others.into_iter().cloned().collect();
            assert!(!breaks_cycle(&cfg, &m, &others));
            assert!(matches!(
                right_of_way(&cfg, &m, &others),
                RightOfWay::Yield(_)
            ));
        }
        // Going, robot2 no longer waits, so the cycle is gone: without the pass it would
        // yield to robot1 again at once (rule 2); with it, it keeps going while they wait.
        let going = Me {
            waiting: false,
            in_cycle_for: 0.0,
            ..m2.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &going, &[r1.clone(), r3.clone()]),
            RightOfWay::Yield("robot1".into())
        );
        let pass = vec!["robot1".to_string(), "robot3".to_string()];
        let passing = Me {
            passing: &pass,
            ..going.clone()
        };
        assert_eq!(
            right_of_way(&cfg, &passing, &[r1.clone(), r3.clone()]),
            RightOfWay::Proceed
        );
        // A member that moves again is a conflict as before.
        let mut moving = r1.clone();
        moving.state = NavState::Following;
        moving.other.clear();
        moving.priority = 60.0;
        assert_eq!(
            right_of_way(&cfg, &passing, &[moving, r3.clone()]),
            RightOfWay::Yield("robot1".into())
        );
    }
}

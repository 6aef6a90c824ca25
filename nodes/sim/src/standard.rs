//! The standard `simulation_interfaces` services, beside our own `/sim/*` ones, so that tools
//! written for other simulators drive this one: `/sim/reset_simulation`,
//! `/sim/step_simulation`, `/sim/get_simulation_state`, `/sim/set_simulation_state`,
//! `/sim/set_entity_state` (entities are the robots, by name).
//!
//! The simulation is STOPPED (reset and paused), PAUSED or PLAYING. Reset covers time and
//! state together (scope default or all; there are no spawned entities to remove), stepping
//! needs PAUSED, an entity's new state is a pose in the world (`map`) frame at rest.

use multibot_msgs::simulation_interfaces::{
    set_simulation_state, EntityState, GetSimulationState, GetSimulationStateResponse,
    ResetSimulation, ResetSimulationRequest, SetEntityState, SetSimulationState, SimResult,
    SimulationState, StepSimulation,
};
use multibot_ros::{GlueError, RespondOrWarn, RosNode};
use ros2_client::Server;

use crate::config::Config;
use crate::Node;

type ServerOf<S> =
    Server<<S as multibot_msgs::RosService>::Request, <S as multibot_msgs::RosService>::Response>;

/// The five servers.
pub struct Standard {
    reset: ServerOf<ResetSimulation>,
    step: ServerOf<StepSimulation>,
    get_state: ServerOf<GetSimulationState>,
    set_state: ServerOf<SetSimulationState>,
    set_entity: ServerOf<SetEntityState>,
}

/// What a request did to the real-time schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Effect {
    /// Simulated time restarted or the run state changed: restart the wall-clock schedule.
    pub retime: bool,
}

impl Standard {
    pub fn new(ros: &mut RosNode<Config>) -> Result<Self, GlueError> {
        Ok(Self {
            reset: ros.service::<ResetSimulation>("/sim/reset_simulation")?,
            step: ros.service::<StepSimulation>("/sim/step_simulation")?,
            get_state: ros.service::<GetSimulationState>("/sim/get_simulation_state")?,
            set_state: ros.service::<SetSimulationState>("/sim/set_simulation_state")?,
            set_entity: ros.service::<SetEntityState>("/sim/set_entity_state")?,
        })
    }

    /// Answers every pending request.
    pub fn serve(&mut self, node: &mut Node) -> Effect {
        let mut effect = Effect::default();
        while let Ok(Some((id, req))) = self.reset.receive_request() {
            let r = reset(node, req.scope);
            effect.retime |= r.result == SimResult::OK;
            self.reset
                .respond_or_warn("/sim/reset_simulation", id, r.into());
        }
        while let Ok(Some((id, req))) = self.step.receive_request() {
            let resp = step(node, req.steps).into();
            self.step.respond_or_warn("/sim/step_simulation", id, resp);
        }
        while let Ok(Some((id, _))) = self.get_state.receive_request() {
            let resp = GetSimulationStateResponse {
                state: SimulationState {
                    state: node.run_state(),
                },
                result: SimResult::ok(""),
            };
            self.get_state
                .respond_or_warn("/sim/get_simulation_state", id, resp);
        }
        while let Ok(Some((id, req))) = self.set_state.receive_request() {
            let r = set_state(node, req.state.state);
            effect.retime |= r.result == SimResult::OK;
            self.set_state
                .respond_or_warn("/sim/set_simulation_state", id, r.into());
        }
        while let Ok(Some((id, req))) = self.set_entity.receive_request() {
            let r = set_entity(node, &req.name, &req.state);
            self.set_entity
                .respond_or_warn("/sim/set_entity_state", id, r.into());
        }
        effect
    }
}

fn reset(node: &mut Node, scope: u8) -> SimResult {
    use ResetSimulationRequest as R;
    // Time and state reset together; SPAWNED has nothing to remove (robots are not spawned).
    let whole = scope == R::SCOPE_DEFAULT
        || scope == R::SCOPE_ALL
        || scope & (R::SCOPE_TIME | R::SCOPE_STATE) == R::SCOPE_TIME | R::SCOPE_STATE;
    if !whole {
        let msg = format!(
            "scope {scope}: this simulator resets time and state together \
             (SCOPE_DEFAULT, SCOPE_ALL, or SCOPE_TIME | SCOPE_STATE)"
        );
        log::warn!("/sim/reset_simulation refused: {msg}");
        return SimResult::failed(SimResult::FEATURE_UNSUPPORTED, msg);
    }
    match node.reset_world() {
        Ok(()) => SimResult::ok("reset to the start"),
        Err(e) => SimResult::failed(SimResult::OPERATION_FAILED, e.to_string()),
    }
}

fn step(node: &mut Node, steps: u64) -> SimResult {
    if node.run_state() != SimulationState::STATE_PAUSED {
        return SimResult::failed(
            SimResult::OPERATION_FAILED,
            format!(
                "the simulation is {}: stepping needs it paused (set_simulation_state STATE_PAUSED)",
                state_name(node.run_state())
            ),
        );
    }
    match node.step_paused("/sim/step_simulation", steps) {
        Ok(()) => SimResult::ok(format!(
            "advanced {steps} steps to {:.3} s",
            node.sim.time()
        )),
        Err(why) => SimResult::failed(SimResult::OPERATION_FAILED, why),
    }
}

fn set_state(node: &mut Node, target: u8) -> SimResult {
    use set_simulation_state as C;
    use SimulationState as S;
    let now = node.run_state();
    if target == now {
        return SimResult::failed(
            C::ALREADY_IN_TARGET_STATE,
            format!("already {}", state_name(now)),
        );
    }
    match target {
        S::STATE_PLAYING => {
            (node.paused, node.stopped) = (false, false);
            SimResult::ok("playing")
        }
        S::STATE_PAUSED if now == S::STATE_STOPPED => SimResult::failed(
            C::INCORRECT_TRANSITION,
            "stopped: play it first (a stopped simulation is already paused at its start)",
        ),
        S::STATE_PAUSED => {
            node.paused = true;
            SimResult::ok("paused")
        }
        S::STATE_STOPPED => match node.reset_world() {
            Ok(()) => {
                (node.paused, node.stopped) = (true, true);
                SimResult::ok("stopped: reset to the start and paused")
            }
            Err(e) => SimResult::failed(C::STATE_TRANSITION_ERROR, e.to_string()),
        },
        S::STATE_QUITTING | S::STATE_NO_WORLD | S::STATE_LOADING_WORLD => SimResult::failed(
            SimResult::FEATURE_UNSUPPORTED,
            format!(
                "{}: not supported (the launcher starts and stops the simulator; its world is \
                 a start-up parameter)",
                state_name(target)
            ),
        ),
        other => SimResult::failed(
            SimResult::OPERATION_FAILED,
            format!("unknown state {other}"),
        ),
    }
}

fn set_entity(node: &mut Node, name: &str, state: &EntityState) -> SimResult {
    let i = match node.sim.index(name) {
        Ok(i) => i,
        Err(e) => return SimResult::failed(SimResult::NOT_FOUND, e.to_string()),
    };
    let frame = state.header.frame_id.as_str();
    if !matches!(frame, "" | "map" | "world") {
        return SimResult::failed(
            SimResult::OPERATION_FAILED,
            format!("frame '{frame}': poses are set in the world frame ('map', or empty)"),
        );
    }
    let p = &state.pose.position;
    let q = &state.pose.orientation;
    let values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w];
    if values.iter().any(|v| !v.is_finite()) {
        return SimResult::failed(SimResult::OPERATION_FAILED, "the pose is not finite");
    }
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return SimResult::failed(
            SimResult::OPERATION_FAILED,
            format!("the orientation is not a unit quaternion (norm {norm:.4})"),
        );
    }
    if p.z.abs() > 1e-6 || q.x.abs() > 1e-6 || q.y.abs() > 1e-6 {
        return SimResult::failed(
            SimResult::OPERATION_FAILED,
            "the simulation is planar: z, roll and pitch must be 0",
        );
    }
    let t = &state.twist;
    let moving = [
        t.linear.x,
        t.linear.y,
        t.linear.z,
        t.angular.x,
        t.angular.y,
        t.angular.z,
    ]
    .iter()
    .any(|v| *v != 0.0);
    if moving {
        return SimResult::failed(
            SimResult::FEATURE_UNSUPPORTED,
            "a velocity cannot be set: robots move by their wheel commands (set a pose at rest)",
        );
    }
    // (The acceleration, which simulators may ignore, is ignored.)
    let yaw = 2.0 * q.z.atan2(q.w);
    match node.sim.teleport(i, (p.x, p.y, yaw)) {
        Ok(()) => {
            node.contacts.clear();
            SimResult::ok(format!("{name} at ({:.3}, {:.3}, {yaw:.3})", p.x, p.y))
        }
        Err(e) => SimResult::failed(SimResult::OPERATION_FAILED, e.to_string()),
    }
}

fn state_name(state: u8) -> &'static str {
    match state {
        SimulationState::STATE_STOPPED => "STATE_STOPPED",
        SimulationState::STATE_PLAYING => "STATE_PLAYING",
        SimulationState::STATE_PAUSED => "STATE_PAUSED",
        SimulationState::STATE_QUITTING => "STATE_QUITTING",
        SimulationState::STATE_NO_WORLD => "STATE_NO_WORLD",
        SimulationState::STATE_LOADING_WORLD => "STATE_LOADING_WORLD",
        _ => "an unknown state",
    }
}

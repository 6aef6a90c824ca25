//! [`RosNode`]: one ROS 2 node with the multibot conventions, and [`run`], the `main` of
//! every node binary.

use std::collections::BTreeMap;
use std::fmt::Display;
use std::future::Future;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use multibot_msgs::rosgraph_msgs::Clock as ClockMsg;
use multibot_msgs::tf2_msgs::TFMessage;
use multibot_msgs::{RosMessage, RosService};
use ros2_client::{
    Name, Node, NodeName, NodeOptions, Publisher, QosProfile, ServiceMapping, Subscription,
};
use tokio::sync::watch;
use tokio::task::JoinHandle;

use crate::args::{Remap, RosArgs};
use crate::clock::Clock;
use crate::context::DdsSettings;
use crate::error::GlueError;
use crate::names;
use crate::params::{self, NodeConfig, ParamValue, USE_SIM_TIME};
use crate::qos;
use crate::tf::{StaticTfBroadcaster, TfBroadcaster};

/// A running ROS 2 node: DDS context, resolved names, declared parameters, clock.
pub struct RosNode<C: NodeConfig> {
    node: Arc<Mutex<Node>>,
    fqn: String,
    name: String,
    namespace: String,
    remaps: Vec<Remap>,
    app_args: Vec<String>,
    config: watch::Receiver<C>,
    clock: Clock,
    tasks: Vec<JoinHandle<()>>,
    spinner: Option<JoinHandle<()>>,
}

/// The initial parameter values: defaults, then params files (wildcard sections first), then
/// `-p`; unknown names are an error unless they come from a wildcard section.
fn initial_parameters<C: NodeConfig>(
    args: &RosArgs,
    node_name: &str,
    fqn: &str,
) -> Result<BTreeMap<String, ParamValue>, GlueError> {
    let mut values = params::flatten(&C::default());
    if values.contains_key(USE_SIM_TIME) {
        panic!("bug: '{USE_SIM_TIME}' is declared by the glue; remove it from the node config");
    }
    values.insert(USE_SIM_TIME.to_string(), ParamValue::Boolean(false));
    let mut apply =
        |name: &str, value: ParamValue, wildcard: bool, origin: &str| -> Result<(), GlueError> {
            match values.get(name) {
                Some(declared) => {
                    let v = params::coerce(name, declared, value)?;
                    values.insert(name.to_string(), v);
                    Ok(())
                }
                None if wildcard => {
                    log::debug!("{origin}: ignoring '{name}' (not a parameter of this node)");
                    Ok(())
                }
                None => {
                    let known: Vec<&str> = values.keys().map(String::as_str).collect();
                    Err(GlueError::Params(format!(
                        "{origin}: unknown parameter '{name}' for node {fqn} (known: {})",
                        known.join(", ")
                    )))
                }
            }
        };
    for file in &args.params_files {
        for p in params::load_params_file(file, fqn)? {
            apply(&p.name, p.value, p.wildcard, &file.display().to_string())?;
        }
    }
    for (node, name, value) in &args.params {
        if node.as_deref().is_some_and(|n| n != node_name) {
            continue;
        }
        apply(name, value.clone(), false, "-p")?;
    }
    Ok(values)
}

impl<C: NodeConfig> RosNode<C> {
    /// Creates the node from a full argument list (program name first). Must be called
    /// inside a tokio runtime (the node's background tasks are spawned on it).
    pub fn new<I, S>(default_name: &str, argv: I) -> Result<RosNode<C>, GlueError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let args = RosArgs::parse(argv)?;
        let name = args
            .node_name
            .clone()
            .unwrap_or_else(|| default_name.to_string());
        names::check_node_name(&name)?;
        let namespace = names::canonical_namespace(args.namespace.as_deref().unwrap_or("/"))?;
        let fqn = if namespace == "/" {
            format!("/{name}")
        } else {
            format!("{namespace}/{name}")
        };
        crate::logging::init(&fqn, args.log_level, args.stdout_logs);

        let values = initial_parameters::<C>(&args, &name, &fqn)?;
        let config: C = params::unflatten(&values)?;
        let use_sim_time = matches!(values.get(USE_SIM_TIME), Some(ParamValue::Boolean(true)));

        let current = Arc::new(Mutex::new(values.clone()));
        let (config_tx, config_rx) = watch::channel(config);
        let mut options = NodeOptions::new().enable_rosout(args.rosout_logs);
        for (k, v) in &values {
            options = options.declare_parameter(k, v.clone());
        }
        let check_state = Arc::clone(&current);
        // ros2-client runs the set action for every declared value at creation: log only
        // the changes made afterwards, and refuse read-only ones only then.
        let started = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let started_in_check = Arc::clone(&started);
        options = options.parameter_validator(Box::new(move |pname, value| {
            if started_in_check.load(std::sync::atomic::Ordering::SeqCst) {
                params::check_run_time::<C>(pname)?;
            }
            let mut candidate = check_state
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .clone();
            candidate.insert(pname.to_string(), value.clone());
            params::unflatten::<C>(&candidate)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }));
        let describe_state = Arc::clone(&current);
        options = options.parameter_describer(Box::new(move |pname, value| {
            let all = describe_state
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .clone();
            params::describe::<C>(pname, value, &all)
        }));
        let set_state = Arc::clone(&current);
        let started_in_action = Arc::clone(&started);
        options = options.parameter_set_action(Box::new(move |pname, value| {
            let mut all = set_state.lock().unwrap_or_else(|p| p.into_inner());
            all.insert(pname.to_string(), value.clone());
            match params::unflatten::<C>(&all) {
                Ok(c) => {
                    if started_in_action.load(std::sync::atomic::Ordering::SeqCst) {
                        log::info!("parameter '{pname}' set to {value:?}");
                    }
                    config_tx.send_replace(c);
                    Ok(())
                }
                Err(e) => Err(e.to_string()),
            }
        }));

        let dds = DdsSettings::from_env()?;
        if let Some(note) = dds.buffer_limits_note() {
            log::warn!("{note}");
        }
        let context = dds.create_context()?;
        let node_name = NodeName::new(&namespace, &name).map_err(|e| GlueError::Name {
            name: fqn.clone(),
            reason: format!("{e:?}"),
        })?;
        let mut node = context
            .new_node(node_name, options)
            .map_err(|e| GlueError::Dds(format!("cannot create node {fqn}: {e:?}")))?;
        started.store(true, std::sync::atomic::Ordering::SeqCst);
        let spinner = node.spinner()?;
        // Not in `tasks`: it stops by itself when the node is dropped, and must outlive the
        // node's own endpoints (it holds a context, keeping the participant alive for them).
        let spinner = tokio::spawn(async move {
            if let Err(e) = spinner.spin().await {
                log::error!("node spinner stopped: {e:?}");
            }
        });
        let mut tasks = Vec::new();
        // Node info on ros_discovery_info can be lost when participants start together
        // (vendor/README.md): say it again at 1, 2, 4, 8 s, then every 10 s.
        let discovery = context.clone();
        // Each process offset by its own 0-999 ms: nodes started together would otherwise
        // rebroadcast in the same instant, and rmw's one-sample reader drops all but one of
        // a burst.
        let jitter = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            (fqn.as_str(), std::process::id()).hash(&mut h);
            Duration::from_millis(h.finish() % 1000)
        };
        tasks.push(tokio::spawn(async move {
            for wait in [1, 1, 2, 4].into_iter().chain(std::iter::repeat(10)) {
                tokio::time::sleep(Duration::from_secs(wait) + jitter).await;
                discovery.rebroadcast_node_infos();
            }
        }));
        if args.rosout_logs {
            crate::logging::attach_rosout(node.logging_handle());
        }

        let mut this = RosNode {
            node: Arc::new(Mutex::new(node)),
            fqn: fqn.clone(),
            name,
            namespace,
            remaps: args.remaps.clone(),
            app_args: args.app_args.clone(),
            config: config_rx,
            clock: Clock::wall(),
            tasks: Vec::new(),
            spinner: Some(spinner),
        };
        // As rclcpp's TimeSource: follow /clock, and watch our own parameter events so that
        // `use_sim_time` set at run time switches the time base.
        let (clock, feed) = Clock::new(use_sim_time);
        let feed = Arc::new(feed);
        let mut clock_sub = this.subscription::<ClockMsg>("/clock", qos::clock())?;
        let clock_feed = Arc::clone(&feed);
        tasks.push(tokio::spawn(async move {
            loop {
                let m = clock_sub.recv().await;
                clock_feed.set(m.clock);
            }
        }));
        // ros2-client keeps `use_sim_time` itself (our validator never sees it) and RustDDS
        // does not deliver a participant's /parameter_events to itself, so poll the store.
        let weak = Arc::downgrade(&this.node);
        tasks.push(tokio::spawn(async move {
            let mut every = tokio::time::interval(Duration::from_millis(100));
            loop {
                every.tick().await;
                let Some(node) = weak.upgrade() else { return };
                let v = node
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_parameter(USE_SIM_TIME);
                drop(node);
                if let Some(ParamValue::Boolean(on)) = v {
                    feed.set_use_sim_time(on);
                }
            }
        }));
        this.clock = clock;
        this.tasks = tasks;
        log::debug!("node {fqn} started (domain {})", this.lock().domain_id());
        Ok(this)
    }

    /// Node base name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Node namespace (`/` or `/robot1`).
    pub fn namespace(&self) -> &str {
        &self.namespace
    }
    /// The robot this node serves: the namespace's last part (`robot1` for `/robot1` or
    /// `/team/robot1`; empty at the root).
    pub fn robot_name(&self) -> String {
        self.namespace
            .trim_matches('/')
            .rsplit('/')
            .next()
            .unwrap_or("")
            .to_string()
    }
    /// Fully qualified node name.
    pub fn fully_qualified_name(&self) -> String {
        self.fqn.clone()
    }
    /// Non-ROS command-line arguments.
    pub fn app_args(&self) -> &[String] {
        &self.app_args
    }
    /// The current configuration (updated when parameters are set).
    pub fn config(&self) -> C {
        self.config.borrow().clone()
    }
    /// A receiver that sees every accepted parameter change.
    pub fn config_updates(&self) -> watch::Receiver<C> {
        self.config.clone()
    }
    /// The node clock (sim time when `use_sim_time`).
    pub fn clock(&self) -> Clock {
        self.clock.clone()
    }
    /// The underlying ros2-client node (locked; do not hold the guard across an await).
    pub fn lock(&self) -> std::sync::MutexGuard<'_, Node> {
        self.node.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// [`Self::resolve`], also as a ros2-client `Name`.
    fn resolve_name(&self, name: &str) -> Result<(String, Name), GlueError> {
        let full = self.resolve(name)?;
        let n = Name::parse(&full).map_err(|e| GlueError::Name {
            name: full.clone(),
            reason: format!("{e:?}"),
        })?;
        Ok((full, n))
    }

    /// Resolves a topic or service name (namespace, `~`, remapping) to its full name.
    pub fn resolve(&self, name: &str) -> Result<String, GlueError> {
        names::resolve_remapped(name, &self.namespace, &self.name, &self.remaps)
    }

    fn topic<M: RosMessage>(
        &mut self,
        name: &str,
        qos: &QosProfile,
    ) -> Result<(String, rustdds::Topic), GlueError> {
        let (full, n) = self.resolve_name(name)?;
        let topic = self.lock().create_topic(&n, M::type_name(), qos)?;
        Ok((full, topic))
    }

    /// A publisher on `name` (resolved and remapped) with an explicit QoS.
    pub fn publisher<M: RosMessage>(
        &mut self,
        name: &str,
        qos: QosProfile,
    ) -> Result<Publisher<M>, GlueError> {
        let (_, topic) = self.topic::<M>(name, &qos)?;
        Ok(self.lock().create_publisher(&topic, Some(qos))?)
    }

    /// A subscription on `name` with an explicit QoS; undecodable messages are logged and dropped.
    pub fn subscription<M: RosMessage>(
        &mut self,
        name: &str,
        qos: QosProfile,
    ) -> Result<Subscriber<M>, GlueError> {
        let (full, topic) = self.topic::<M>(name, &qos)?;
        let inner = self.lock().create_subscription(&topic, Some(qos))?;
        Ok(Subscriber {
            inner,
            topic: full,
            dropped: 0,
            last_warning: None,
        })
    }

    /// One subscription per robot of `robots` on `topic(robot)`, fanned into one channel of
    /// `(robot, message)` (the team's topics: teammates' goals, maps, navigation statuses).
    pub fn subscribe_each<M: RosMessage>(
        &mut self,
        robots: &[String],
        topic: impl Fn(&str) -> String,
        qos: QosProfile,
    ) -> Result<tokio::sync::mpsc::UnboundedReceiver<(String, Box<M>)>, GlueError> {
        let (tx, rx) = tokio::sync::mpsc::unbounded_channel();
        for robot in robots {
            let mut sub = self.subscription::<M>(&topic(robot), qos.clone())?;
            let (tx, robot) = (tx.clone(), robot.clone());
            self.spawn(async move {
                loop {
                    let m = sub.recv().await;
                    if tx.send((robot.clone(), Box::new(m))).is_err() {
                        return;
                    }
                }
            });
        }
        Ok(rx)
    }

    /// A `/tf` broadcaster.
    pub fn tf_broadcaster(&mut self) -> Result<TfBroadcaster, GlueError> {
        Ok(TfBroadcaster::new(
            self.publisher::<TFMessage>("/tf", qos::tf())?,
        ))
    }

    /// A `/tf_static` broadcaster.
    pub fn static_tf_broadcaster(&mut self) -> Result<StaticTfBroadcaster, GlueError> {
        Ok(StaticTfBroadcaster::new(
            self.publisher::<TFMessage>("/tf_static", qos::tf_static())?,
        ))
    }

    /// A service server on `name`.
    pub fn service<S: RosService>(
        &mut self,
        name: &str,
    ) -> Result<ros2_client::Server<S::Request, S::Response>, GlueError> {
        let (_, n) = self.resolve_name(name)?;
        Ok(self.lock().create_server(
            ServiceMapping::Enhanced,
            &n,
            &S::type_name(),
            qos::services(),
            qos::services(),
        )?)
    }

    /// A service client for `name`.
    pub fn client<S: RosService>(
        &mut self,
        name: &str,
    ) -> Result<ros2_client::Client<S::Request, S::Response>, GlueError> {
        let (_, n) = self.resolve_name(name)?;
        Ok(self.lock().create_client(
            ServiceMapping::Enhanced,
            &n,
            &S::type_name(),
            qos::services(),
            qos::services(),
        )?)
    }

    /// Spawns a background task that is stopped when the node is dropped.
    pub fn spawn<F: Future<Output = ()> + Send + 'static>(&mut self, f: F) {
        self.tasks.push(tokio::spawn(f));
    }
}

impl<C: NodeConfig> Drop for RosNode<C> {
    /// Stops the node's tasks, then drops the DDS node once their readers and writers are gone
    /// (dropping the participant first makes RustDDS log an error for every endpoint).
    fn drop(&mut self) {
        crate::logging::detach_rosout();
        let tasks = std::mem::take(&mut self.tasks);
        for t in &tasks {
            t.abort();
        }
        let node = Arc::clone(&self.node);
        let spinner = self.spinner.take();
        if let Ok(rt) = tokio::runtime::Handle::try_current() {
            rt.spawn(async move {
                for t in tasks {
                    let _ = t.await;
                }
                drop(node); // tells the spinner to stop
                if let Some(s) = spinner {
                    let _ = s.await;
                }
            });
        }
    }
}

/// A subscription that logs and drops undecodable messages (rate-limited) instead of failing.
pub struct Subscriber<M> {
    inner: Subscription<M>,
    topic: String,
    dropped: u64,
    last_warning: Option<Instant>,
}

impl<M: RosMessage> Subscriber<M> {
    fn bad(&mut self, e: impl std::fmt::Debug) {
        self.dropped += 1;
        if self
            .last_warning
            .is_none_or(|t| t.elapsed() > Duration::from_secs(5))
        {
            log::warn!(
                "{}: dropped an undecodable message ({} so far): {e:?}",
                self.topic,
                self.dropped
            );
            self.last_warning = Some(Instant::now());
        }
    }

    /// The next well-formed message.
    pub async fn recv(&mut self) -> M {
        loop {
            match self.inner.async_take().await {
                Ok((m, _info)) => return m,
                Err(e) => self.bad(e),
            }
        }
    }

    /// A message if one is waiting.
    pub fn try_recv(&mut self) -> Option<M> {
        loop {
            match self.inner.take() {
                Ok(Some((m, _))) => return Some(m),
                Ok(None) => return None,
                Err(e) => self.bad(e),
            }
        }
    }

    /// The resolved topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Messages dropped as undecodable so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

/// SIGINT and SIGTERM listeners. Create them before anything slow: a signal that arrives
/// before its listener exists is lost once tokio has installed its handler (a node told to
/// stop during start-up then never stopped).
pub struct ShutdownSignals {
    int: Option<tokio::signal::unix::Signal>,
    term: Option<tokio::signal::unix::Signal>,
}

impl ShutdownSignals {
    /// Installs the listeners (inside a tokio runtime).
    pub fn install() -> Self {
        use tokio::signal::unix::{signal, SignalKind};
        ShutdownSignals {
            int: signal(SignalKind::interrupt()).ok(),
            term: signal(SignalKind::terminate()).ok(),
        }
    }

    /// Resolves on SIGINT or SIGTERM with the signal's name.
    pub async fn recv(&mut self) -> &'static str {
        async fn next(s: &mut Option<tokio::signal::unix::Signal>) {
            match s {
                Some(s) => {
                    s.recv().await;
                }
                None => std::future::pending().await,
            }
        }
        tokio::select! {
            _ = next(&mut self.int) => "SIGINT",
            _ = next(&mut self.term) => "SIGTERM",
        }
    }
}

/// Resolves on SIGINT or SIGTERM with the signal's name (listeners installed now).
pub async fn shutdown_signal() -> &'static str {
    ShutdownSignals::install().recv().await
}

/// The `main` of a node binary: builds the runtime, creates the node from the process
/// arguments, runs `body` until it returns or SIGINT/SIGTERM arrives, then drops the node so
/// that DDS tells the peers. A start-up error (bad argument or parameter) is printed and exits
/// with status 2; an error from `body` exits with status 1.
pub fn run<C, F, Fut, E>(default_name: &str, body: F) -> ExitCode
where
    C: NodeConfig,
    F: FnOnce(RosNode<C>) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: Display,
{
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("[FATAL] [{default_name}]: cannot start the runtime: {e}");
            return ExitCode::from(1);
        }
    };
    let code = rt.block_on(async {
        let mut signals = ShutdownSignals::install();
        let node = match RosNode::<C>::new(default_name, std::env::args()) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("[FATAL] [{default_name}]: {e}");
                return ExitCode::from(2);
            }
        };
        let fqn = node.fully_qualified_name();
        log::info!("started");
        let code = tokio::select! {
            r = body(node) => match r {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => { log::error!("{e:#}"); ExitCode::from(1) }
            },
            sig = signals.recv() => { log::info!("{sig}: shutting down {fqn}"); ExitCode::SUCCESS }
        };
        // The node has been dropped with the body future; let the spinner see it and the
        // participant send its dispose messages.
        tokio::time::sleep(Duration::from_millis(100)).await;
        code
    });
    rt.shutdown_timeout(Duration::from_secs(2));
    code
}

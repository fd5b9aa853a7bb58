//! [`NodeRuntime`]: the fixed start-up order of every folla node binary, and the helpers it
//! uses to create topics and services from remapped names and `folla_msgs` types.
//!
//! Order: parse args → load params (exit 2 on any problem) → logging → tokio runtime →
//! context (`ROS_DOMAIN_ID`, the `ROS_SECURITY_*` variables) → node (parameters declared for `ros2 param`) → spinner →
//! `/clock` → signal handlers → the node's own code → drop (peers see the node leave).

use std::{future::Future, marker::PhantomData, process::ExitCode, sync::Arc, sync::Mutex};

use folla_msgs::{rosgraph_msgs, tf2_msgs::TFMessage, RosMessage, RosService};
use folla_types::NodeParameters;
use futures::{pin_mut, StreamExt};
use ros2_client::{
    qos::QosProfile, Context, ContextOptions, Message, MessageTypeName, Name, Node, NodeName,
    Publisher, RmwRequestId, ServiceMapping, ServiceTypeName, Subscription,
};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use thiserror::Error;

use crate::{
    args::{ArgsError, ParsedArgs},
    clock::Clock,
    logging,
    names::{NameError, NameResolver},
    param_server,
    params::{cli_overrides, load_parameters, LoadedParams, ParamLoadError},
    qos,
    security::{on_failure, resolve_security, SecurityEnv, SecurityError, SecuritySettings},
    shutdown::Shutdown,
    tf::TfBuffer,
};

/// Why a node could not start or a topic/service could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RosError {
    /// Bad command line.
    #[error(transparent)]
    Args(#[from] ArgsError),
    /// Bad node, topic or service name.
    #[error(transparent)]
    Name(#[from] NameError),
    /// Bad parameters (boxed: the error carries several names).
    #[error(transparent)]
    Params(Box<ParamLoadError>),
    /// Security is enabled and enforced, and the enclave is not usable.
    #[error("security: {0}")]
    Security(#[from] SecurityError),
    /// `ROS_DOMAIN_ID` is not a domain id.
    #[error("ROS_DOMAIN_ID=`{0}` is not a valid domain id (an integer 0..=232)")]
    DomainId(String),
    /// DDS refused to create something.
    #[error("DDS: {0}")]
    Dds(String),
    /// Sending or receiving failed.
    #[error("communication: {0}")]
    Comm(String),
    /// The tokio runtime or signal handlers could not be set up.
    #[error("runtime: {0}")]
    Runtime(String),
}

impl RosError {
    /// The process exit code for this error: 2 for configuration errors (args, names,
    /// parameters, domain id, an enforced enclave that is not usable), 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            RosError::Args(_)
            | RosError::Name(_)
            | RosError::Params(_)
            | RosError::DomainId(_)
            | RosError::Security(_) => 2,
            _ => 1,
        }
    }
}

impl From<ParamLoadError> for RosError {
    fn from(e: ParamLoadError) -> Self {
        RosError::Params(Box::new(e))
    }
}

fn dds<E: std::fmt::Display>(e: E) -> RosError {
    RosError::Dds(e.to_string())
}

/// Reads `ROS_DOMAIN_ID` (unset or empty → 0).
pub fn domain_id_from_env() -> Result<u16, RosError> {
    parse_domain_id(std::env::var("ROS_DOMAIN_ID").ok().as_deref())
}

/// Parses a `ROS_DOMAIN_ID` value; ROS 2 allows 0..=232 (port ranges on Linux).
pub fn parse_domain_id(v: Option<&str>) -> Result<u16, RosError> {
    match v.map(str::trim) {
        None | Some("") => Ok(0),
        Some(s) => match s.parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(RosError::DomainId(s.to_string())),
        },
    }
}

/// A DDS context on the domain `ROS_DOMAIN_ID` says, secured as the `ROS_SECURITY_*`
/// variables say for the node `node_fqn` (see [`crate::security`]). Enforce: an enclave
/// that is missing, incomplete or refused by the DDS security plugins is an error; Permissive:
/// the context is unsecured and a warning says why.
pub fn context_from_env(node_fqn: &str) -> Result<Context, RosError> {
    let domain = domain_id_from_env()?;
    let env = SecurityEnv::from_process_env();
    let plain = || Context::with_options(ContextOptions::new().domain_id(domain)).map_err(dds);
    match resolve_security(&env, node_fqn)? {
        SecuritySettings::Off => plain(),
        SecuritySettings::Unsecured { why } => {
            warn_unsecured(&why);
            plain()
        }
        SecuritySettings::Enclave { enclave, dir } => {
            // The keystore's keys are not encrypted (as sros2 writes them).
            let opts = ContextOptions::new()
                .domain_id(domain)
                .enable_security(&dir, String::new());
            match Context::with_options(opts) {
                Ok(c) => {
                    tracing::info!(%enclave, dir = %dir.display(), "DDS security on");
                    Ok(c)
                }
                Err(e) => {
                    let why = SecurityError::Refused {
                        enclave,
                        reason: e.to_string(),
                    };
                    if let SecuritySettings::Unsecured { why } = on_failure(env.strategy(), why)? {
                        warn_unsecured(&why);
                    }
                    plain()
                }
            }
        }
    }
}

fn warn_unsecured(why: &SecurityError) {
    tracing::warn!("{why}; running WITHOUT DDS security (ROS_SECURITY_STRATEGY is not Enforce)");
}

/// Newtype making any serde message a ros2-client [`Message`] (transparent on the wire).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Wire<T>(pub T);

impl<T: Serialize + DeserializeOwned> Message for Wire<T> {}

/// The node-independent part of start-up: arguments, names, parameters. No DDS; the headless
/// runner and tests can use it.
#[derive(Debug, Clone)]
pub struct NodeSetup<P> {
    /// The binary's own arguments (outside `--ros-args`).
    pub user_args: Vec<String>,
    /// The parsed ROS arguments.
    pub args: ParsedArgs,
    /// Name, namespace and remapping.
    pub names: NameResolver,
    /// Typed, validated parameters and `use_sim_time`.
    pub params: LoadedParams<P>,
}

impl<P: NodeParameters> NodeSetup<P> {
    /// Parses `args` (program name excluded) for a node whose default name is `default_name`
    /// (root namespace), and loads its parameters. The binary's own arguments are kept
    /// unparsed in `user_args`.
    pub fn from_args<I, S>(default_name: &str, args: I) -> Result<Self, RosError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        Self::from_parsed(default_name, crate::args::parse_args(args)?)
    }

    /// Names and parameters from an already split command line.
    fn from_parsed(default_name: &str, parsed: ParsedArgs) -> Result<Self, RosError> {
        let names = NameResolver::new(
            default_name,
            "/",
            parsed.ros.namespace.as_deref(),
            parsed.ros.node_name.as_deref(),
            &parsed.ros.remaps,
        )?;
        let fqn = names.fully_qualified_node_name();
        let overrides = cli_overrides(&parsed.ros.params, &fqn, names.node_name());
        let params = load_parameters::<P>(&fqn, &parsed.ros.params_files, &overrides)?;
        Ok(Self {
            user_args: parsed.user.clone(),
            args: parsed,
            names,
            params,
        })
    }

    /// The whole command line `argv` (program name first): the `--ros-args` split, the
    /// binary's own arguments through clap parser `A` (help text: [`crate::cli`]), then
    /// names and parameters. No DDS. On `--help`/`--version` (exit 0) or any problem (exit
    /// 2) it has printed what to print and returns the exit code.
    pub fn from_command_line<A, I, S>(default_name: &str, argv: I) -> Result<(Self, A), ExitCode>
    where
        A: clap::Parser,
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut argv = argv.into_iter().map(Into::into);
        let argv0 = argv.next();
        let refuse = |e: RosError| {
            eprintln!("{default_name}: {e}");
            ExitCode::from(e.exit_code())
        };
        let parsed = crate::args::parse_args(argv).map_err(|e| refuse(e.into()))?;
        // Own arguments before parameters: `--help` works whatever the parameter files say.
        let own = crate::cli::parse_own_args::<A>(default_name, argv0.as_deref(), &parsed.user)
            .map_err(|e| {
                let _ = e.print();
                ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
            })?;
        let setup = Self::from_parsed(default_name, parsed).map_err(refuse)?;
        Ok((setup, own))
    }
}

/// A running node: its parameters, names, clock, shutdown signal and ros2-client node.
///
/// Field order matters: the node is dropped before the context.
pub struct NodeRuntime<P> {
    params: P,
    use_sim_time: bool,
    user_args: Vec<String>,
    names: NameResolver,
    clock: Clock,
    shutdown: Shutdown,
    tf: Option<Arc<Mutex<TfBuffer>>>,
    node: Node,
    context: Context,
}

impl<P: NodeParameters> NodeRuntime<P> {
    /// Creates context, node (parameters declared read-only for `ros2 param`), spinner,
    /// `/clock` subscription (when `use_sim_time`) and SIGINT/SIGTERM handlers. Must be called
    /// inside a tokio runtime.
    pub fn start(setup: NodeSetup<P>) -> Result<Self, RosError> {
        let context = context_from_env(&setup.names.fully_qualified_node_name())?;
        let node_name =
            NodeName::new(setup.names.namespace(), setup.names.node_name()).map_err(|e| {
                RosError::Name(NameError {
                    name: setup.names.fully_qualified_node_name(),
                    reason: if matches!(e, ros2_client::names::NameError::Empty) {
                        "empty"
                    } else {
                        "refused by ros2-client"
                    },
                })
            })?;
        let values = param_server::ros_parameters(&setup.params.params, setup.params.use_sim_time);
        let mut node = context
            .new_node(node_name, param_server::read_only_options(values))
            .map_err(dds)?;
        logging::attach_rosout(node.logging_handle());
        let spinner = node.spinner().map_err(dds)?;
        tokio::spawn(async move {
            if let Err(e) = spinner.spin().await {
                tracing::error!("ros2-client spinner stopped: {e}");
            }
        });
        let shutdown = Shutdown::new();
        shutdown
            .install_signal_handlers()
            .map_err(|e| RosError::Runtime(e.to_string()))?;
        let clock = Clock::new(setup.params.use_sim_time);
        let mut rt = Self {
            params: setup.params.params,
            use_sim_time: setup.params.use_sim_time,
            user_args: setup.user_args,
            names: setup.names,
            clock,
            shutdown,
            tf: None,
            node,
            context,
        };
        if rt.use_sim_time {
            rt.start_clock()?;
        }
        tracing::info!(
            node = %rt.names.fully_qualified_node_name(),
            domain = rt.context.domain_id(),
            use_sim_time = rt.use_sim_time,
            "node started"
        );
        Ok(rt)
    }

    fn start_clock(&mut self) -> Result<(), RosError> {
        let sub = self.subscription::<rosgraph_msgs::Clock>("/clock", qos::clock())?;
        let clock = self.clock.clone();
        let stop = self.shutdown.clone();
        tokio::spawn(async move {
            let stream = sub.async_stream();
            pin_mut!(stream);
            loop {
                tokio::select! {
                    _ = stop.wait() => break,
                    m = stream.next() => match m {
                        Some(Ok((c, _))) => clock.update(c.clock),
                        Some(Err(e)) => tracing::warn!("/clock: {e}"),
                        None => break,
                    },
                }
            }
        });
        Ok(())
    }

    /// The typed, validated parameters.
    pub fn params(&self) -> &P {
        &self.params
    }
}

impl<P> NodeRuntime<P> {
    /// The binary's own arguments (outside `--ros-args`).
    pub fn user_args(&self) -> &[String] {
        &self.user_args
    }

    /// Was `use_sim_time` set?
    pub fn use_sim_time(&self) -> bool {
        self.use_sim_time
    }

    /// Name, namespace and remapping rules.
    pub fn names(&self) -> &NameResolver {
        &self.names
    }

    /// The node clock (sim time from `/clock` when `use_sim_time`).
    pub fn clock(&self) -> Clock {
        self.clock.clone()
    }

    /// The shared shutdown signal (SIGINT/SIGTERM trigger it).
    pub fn shutdown(&self) -> Shutdown {
        self.shutdown.clone()
    }

    /// The ros2-client node, for anything the helpers do not cover.
    pub fn node_mut(&mut self) -> &mut Node {
        &mut self.node
    }

    /// The ros2-client node.
    pub fn node(&self) -> &Node {
        &self.node
    }

    fn topic<M: RosMessage>(
        &mut self,
        name: &str,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic, RosError> {
        let fqn = self.names.resolve(name)?;
        let ros_name = Name::parse(&fqn).map_err(|e| {
            RosError::Dds(format!("topic name `{fqn}` refused by ros2-client: {e}"))
        })?;
        self.node
            .create_topic(&ros_name, MessageTypeName::new(M::PACKAGE, M::NAME), qos)
            .map_err(dds)
    }

    /// A publisher of `M` on `name` (remapped; relative and `~/` names expanded).
    pub fn publisher<M: RosMessage>(
        &mut self,
        name: &str,
        qos: QosProfile,
    ) -> Result<Publisher<M>, RosError> {
        let topic = self.topic::<M>(name, &qos)?;
        self.node.create_publisher(&topic, Some(qos)).map_err(dds)
    }

    /// A subscription to `M` on `name` (remapped; relative and `~/` names expanded).
    pub fn subscription<M: RosMessage + 'static>(
        &mut self,
        name: &str,
        qos: QosProfile,
    ) -> Result<Subscription<M>, RosError> {
        let topic = self.topic::<M>(name, &qos)?;
        self.node
            .create_subscription(&topic, Some(qos))
            .map_err(dds)
    }

    pub(crate) fn service_name(&self, name: &str) -> Result<Name, RosError> {
        let fqn = self.names.resolve(name)?;
        Name::parse(&fqn)
            .map_err(|e| RosError::Dds(format!("service name `{fqn}` refused by ros2-client: {e}")))
    }

    /// A server of service `S` on `name` (Enhanced service mapping, the one ros2-client and
    /// rmw_fastrtps use).
    pub fn service_server<S: RosService>(
        &mut self,
        name: &str,
    ) -> Result<ServiceServer<S>, RosError>
    where
        S::Request: Clone + 'static,
        S::Response: 'static,
    {
        let n = self.service_name(name)?;
        let inner = self
            .node
            .create_server::<Wire<S::Request>, Wire<S::Response>>(
                ServiceMapping::Enhanced,
                &n,
                &ServiceTypeName::new(S::PACKAGE, S::NAME),
                qos::service(),
                qos::service(),
            )
            .map_err(dds)?;
        Ok(ServiceServer {
            inner,
            _s: PhantomData,
        })
    }

    /// A client of service `S` on `name` (Enhanced service mapping).
    pub fn service_client<S: RosService>(
        &mut self,
        name: &str,
    ) -> Result<ServiceClient<S>, RosError>
    where
        S::Request: Clone + 'static,
        S::Response: 'static,
    {
        let n = self.service_name(name)?;
        let inner = self
            .node
            .create_client::<Wire<S::Request>, Wire<S::Response>>(
                ServiceMapping::Enhanced,
                &n,
                &ServiceTypeName::new(S::PACKAGE, S::NAME),
                qos::service(),
                qos::service(),
            )
            .map_err(dds)?;
        Ok(ServiceClient {
            inner,
            _s: PhantomData,
        })
    }

    /// The tf buffer, fed from `/tf` and `/tf_static` by two background tasks (created on the
    /// first call; later calls return the same buffer).
    pub fn tf_listener(&mut self) -> Result<Arc<Mutex<TfBuffer>>, RosError> {
        if let Some(b) = &self.tf {
            return Ok(b.clone());
        }
        let buffer = Arc::new(Mutex::new(TfBuffer::default()));
        for (topic, is_static, q) in [
            ("/tf", false, qos::tf()),
            ("/tf_static", true, qos::tf_static()),
        ] {
            let sub = self.subscription::<TFMessage>(topic, q)?;
            let b = buffer.clone();
            let stop = self.shutdown.clone();
            tokio::spawn(async move {
                let throttle = crate::Throttle::new(std::time::Duration::from_secs(5));
                let stream = sub.async_stream();
                pin_mut!(stream);
                loop {
                    tokio::select! {
                        _ = stop.wait() => break,
                        m = stream.next() => match m {
                            Some(Ok((msg, _))) => {
                                let errors = match b.lock() {
                                    Ok(mut buf) => buf.insert_msgs(&msg.transforms, is_static),
                                    Err(_) => break,
                                };
                                for e in errors {
                                    crate::warn_throttled!(throttle, topic, "{topic}: {e}");
                                }
                            }
                            Some(Err(e)) => crate::warn_throttled!(throttle, topic, "{topic}: {e}"),
                            None => break,
                        },
                    }
                }
            });
        }
        self.tf = Some(buffer.clone());
        Ok(buffer)
    }
}

impl<P> Drop for NodeRuntime<P> {
    fn drop(&mut self) {
        self.shutdown.trigger();
        logging::detach_rosout();
    }
}

/// A service server for `S`.
pub struct ServiceServer<S: RosService> {
    inner: ros2_client::Server<Wire<S::Request>, Wire<S::Response>>,
    _s: PhantomData<S>,
}

impl<S: RosService> ServiceServer<S>
where
    S::Request: Clone + 'static,
    S::Response: 'static,
{
    /// Waits for the next request.
    pub async fn next_request(&self) -> Result<(RmwRequestId, S::Request), RosError> {
        self.inner
            .async_receive_request()
            .await
            .map(|(id, Wire(r))| (id, r))
            .map_err(|e| RosError::Comm(e.to_string()))
    }

    /// Answers the request `id`.
    pub async fn respond(&self, id: RmwRequestId, response: S::Response) -> Result<(), RosError> {
        self.inner
            .async_send_response(id, Wire(response))
            .await
            .map_err(|e| RosError::Comm(e.to_string()))
    }

    /// The ros2-client server.
    pub fn inner(&self) -> &ros2_client::Server<Wire<S::Request>, Wire<S::Response>> {
        &self.inner
    }
}

/// A service client for `S`.
pub struct ServiceClient<S: RosService> {
    inner: ros2_client::Client<Wire<S::Request>, Wire<S::Response>>,
    _s: PhantomData<S>,
}

impl<S: RosService> ServiceClient<S>
where
    S::Request: Clone + 'static,
    S::Response: 'static,
{
    /// Waits until a server is matched.
    pub async fn wait_for_service(&self, node: &Node) {
        self.inner.wait_for_service(node).await;
    }

    /// Sends `request` and waits for its response.
    pub async fn call(&self, request: S::Request) -> Result<S::Response, RosError> {
        self.inner
            .async_call_service(Wire(request))
            .await
            .map(|Wire(r)| r)
            .map_err(|e| RosError::Comm(e.to_string()))
    }
}

/// Runs a node binary whose own arguments (outside `--ros-args`) clap parser `A` reads:
/// [`NodeSetup::from_command_line`] on `std::env::args()` (so `--help` and bad arguments end
/// here, before any DDS), then [`run_setup`] with `body`. Returns the exit code: 0, 2 for
/// configuration errors (printed to stderr naming file, node, parameter and reason), 1 for
/// other errors (including `body`'s).
///
/// ```no_run
/// use folla_ros::{qos, NodeRuntime};
/// use folla_msgs::geometry_msgs::PoseStamped;
/// # #[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
/// # struct MyParams { gain: f64 }
/// # impl folla_types::NodeParameters for MyParams {
/// #     fn validate(&self) -> Result<(), folla_types::ParamError> { Ok(()) }
/// # }
///
/// /// Plans paths to the goals on /goal_pose (the first line is the `--help` summary).
/// #[derive(clap::Parser)]
/// #[command(version)]
/// struct Cli {
///     /// Log every goal.
///     #[arg(long)]
///     verbose: bool,
/// }
///
/// fn main() -> std::process::ExitCode {
///     folla_ros::run_node_with_args::<MyParams, Cli, _, _, anyhow::Error>("global_planner", |mut rt, cli| async move {
///         let goals = rt.subscription::<PoseStamped>("/goal_pose", qos::goal_subscriber())?;
///         let stop = rt.shutdown();
///         let stream = goals.async_stream();
///         futures::pin_mut!(stream);
///         loop {
///             tokio::select! {
///                 _ = stop.wait() => break,
///                 Some(Ok((goal, _))) = futures::StreamExt::next(&mut stream) => {
///                     if cli.verbose {
///                         tracing::info!(x = goal.pose.position.x, "goal");
///                     }
///                 }
///             }
///         }
///         Ok(())
///     })
/// }
/// ```
pub fn run_node_with_args<P, A, F, Fut, E>(default_name: &str, body: F) -> ExitCode
where
    P: NodeParameters + Send + 'static,
    A: clap::Parser,
    F: FnOnce(NodeRuntime<P>, A) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: std::fmt::Display,
{
    match NodeSetup::<P>::from_command_line::<A, _, _>(default_name, std::env::args()) {
        Ok((setup, args)) => run_setup(setup, |rt| body(rt, args)),
        Err(code) => code,
    }
}

/// [`run_node_with_args`] for a binary without arguments of its own: its `--help` names the
/// node and describes the ROS arguments.
pub fn run_node<P, F, Fut, E>(default_name: &str, body: F) -> ExitCode
where
    P: NodeParameters + Send + 'static,
    F: FnOnce(NodeRuntime<P>) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: std::fmt::Display,
{
    run_node_with_args::<P, crate::cli::NoArgs, _, _, E>(default_name, |rt, _| body(rt))
}

/// Runs a node from a finished [`NodeSetup`]: logging, tokio runtime, [`NodeRuntime::start`],
/// `body`, then a clean drop. Exit codes as [`run_node_with_args`].
pub fn run_setup<P, F, Fut, E>(setup: NodeSetup<P>, body: F) -> ExitCode
where
    P: NodeParameters + Send + 'static,
    F: FnOnce(NodeRuntime<P>) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: std::fmt::Display,
{
    let name = setup.names.node_name().to_string();
    logging::init_logging(setup.args.ros.log_level.as_deref());
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("{name}: cannot start tokio: {e}");
            return ExitCode::from(1);
        }
    };
    let fqn = setup.names.fully_qualified_node_name();
    let code = rt.block_on(async move {
        let node = match NodeRuntime::start(setup) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("{fqn}: {e}");
                return ExitCode::from(e.exit_code());
            }
        };
        let code = match body(node).await {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                tracing::error!("{fqn}: {e}");
                ExitCode::from(1)
            }
        };
        // The node is gone: let the spinner and the /clock and tf tasks see it and drop
        // their readers while the DDS participant still runs, so it leaves cleanly.
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        code
    });
    // Give DDS a moment to send the participant's dispose before the process ends.
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domain_ids() {
        assert_eq!(parse_domain_id(None).unwrap(), 0);
        assert_eq!(parse_domain_id(Some("")).unwrap(), 0);
        assert_eq!(parse_domain_id(Some(" 42 ")).unwrap(), 42);
        assert_eq!(parse_domain_id(Some("232")).unwrap(), 232);
        for bad in ["233", "-1", "abc", "1.5", "70000"] {
            let e = parse_domain_id(Some(bad)).unwrap_err();
            assert!(e.to_string().contains(bad), "{e}");
            assert_eq!(e.exit_code(), 2);
        }
    }

    #[test]
    fn wire_is_transparent() {
        let a = serde_yaml_ng::to_string(&Wire(3.5f64)).unwrap();
        assert_eq!(a.trim(), "3.5");
    }
}

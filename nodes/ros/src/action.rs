//! A ROS 2 action server on ros2-client's, in folla_msgs' types.
//!
//! ros2-client's [`ros2_client::action::ActionServer`] speaks the ROS 2 action protocol over
//! DDS (`…/_action/send_goal`, `cancel_goal`, `get_result` with the Enhanced service mapping,
//! `…/_action/feedback`, `…/_action/status`). Its goal ids, statuses and cancel messages are
//! its own types; folla_msgs has the same messages (`action_msgs`,
//! `unique_identifier_msgs`) with public fields. Both are serde types of the same CDR layout,
//! so each value crosses over through its CDR bytes ([`recast`]).
//!
//! The server is polled ([`ActionServer::try_goal`] …): its three services cannot be awaited
//! together through one `&mut` borrow, and a node polls them on its own timer.

use folla_msgs::action_msgs::{CancelGoalRequest, CancelGoalResponse, GoalStatusArray};
use folla_msgs::unique_identifier_msgs::UUID;
use folla_msgs::{cdr, RosAction, Time};
use ros2_client::action::{self, ActionServerQosPolicies};
use ros2_client::{ActionTypeName, Name, RmwRequestId, ServiceMapping};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::runtime::{NodeRuntime, Wire};
use crate::{qos, RosError};

/// `value` as type `B` of the same CDR layout.
pub fn recast<A: Serialize, B: DeserializeOwned>(value: &A) -> Result<B, RosError> {
    let bytes = cdr::to_vec(value).map_err(|e| RosError::Dds(format!("CDR encode: {e}")))?;
    cdr::from_slice(&bytes).map_err(|e| RosError::Dds(format!("CDR layout mismatch: {e}")))
}

#[derive(Serialize, Deserialize)]
struct GoalResponse {
    accepted: bool,
    stamp: Time,
}

#[derive(Serialize)]
struct ResultResponse<'a, R> {
    status: i8,
    result: &'a R,
}

type Inner<A> = action::ActionServer<
    Wire<<A as RosAction>::Goal>,
    Wire<<A as RosAction>::Result>,
    Wire<<A as RosAction>::Feedback>,
>;

/// A server of action `A`; see the module documentation.
pub struct ActionServer<A: RosAction>
where
    A::Goal: Clone,
    A::Result: Clone,
{
    inner: Inner<A>,
}

fn dds<E: std::fmt::Debug>(what: &str) -> impl FnOnce(E) -> RosError + '_ {
    move |e| RosError::Dds(format!("{what}: {e:?}"))
}

impl<A: RosAction> ActionServer<A>
where
    A::Goal: Clone + 'static,
    A::Result: Clone + 'static,
    A::Feedback: 'static,
{
    /// The next goal request, if one is waiting: its request id, goal id and goal.
    pub fn try_goal(&self) -> Result<Option<(RmwRequestId, UUID, A::Goal)>, RosError> {
        let Some((id, req)) = self.inner.receive_goal().map_err(dds("send_goal"))? else {
            return Ok(None);
        };
        Ok(Some((id, recast(&req.goal_id)?, req.goal.0)))
    }

    /// Answers a goal request.
    pub fn respond_goal(
        &self,
        id: RmwRequestId,
        accepted: bool,
        stamp: Time,
    ) -> Result<(), RosError> {
        let response = recast(&GoalResponse { accepted, stamp })?;
        self.inner
            .send_goal_response(id, response)
            .map_err(dds("send_goal response"))
    }

    /// The next cancel request, if one is waiting.
    pub fn try_cancel(&self) -> Result<Option<(RmwRequestId, CancelGoalRequest)>, RosError> {
        let Some((id, req)) = self
            .inner
            .receive_cancel_request()
            .map_err(dds("cancel_goal"))?
        else {
            return Ok(None);
        };
        Ok(Some((id, recast(&req)?)))
    }

    /// Answers a cancel request.
    pub fn respond_cancel(&self, id: RmwRequestId, r: &CancelGoalResponse) -> Result<(), RosError> {
        self.inner
            .send_cancel_response(id, recast(r)?)
            .map_err(dds("cancel_goal response"))
    }

    /// The next get_result request, if one is waiting: its request id and goal id.
    pub fn try_result_request(&self) -> Result<Option<(RmwRequestId, UUID)>, RosError> {
        let Some((id, req)) = self
            .inner
            .receive_result_request()
            .map_err(dds("get_result"))?
        else {
            return Ok(None);
        };
        Ok(Some((id, recast(&req.goal_id)?)))
    }

    /// Answers a get_result request with the goal's final status and its result.
    pub fn respond_result(
        &self,
        id: RmwRequestId,
        status: i8,
        result: &A::Result,
    ) -> Result<(), RosError> {
        let response = recast(&ResultResponse { status, result })?;
        self.inner
            .send_result(id, response)
            .map_err(dds("get_result response"))
    }

    /// Publishes feedback of goal `goal_id`.
    pub fn feedback(&self, goal_id: UUID, feedback: A::Feedback) -> Result<(), RosError> {
        self.inner
            .send_feedback(recast(&goal_id)?, Wire(feedback))
            .map_err(dds("feedback"))
    }

    /// Publishes the goals' statuses.
    pub fn status(&self, statuses: &GoalStatusArray) -> Result<(), RosError> {
        self.inner
            .send_goal_statuses(recast(statuses)?)
            .map_err(dds("status"))
    }
}

impl<P> NodeRuntime<P> {
    /// A server of action `A` on `name` (resolved and remapped like a service name):
    /// services at ROS 2's service QoS, feedback [`qos::action_feedback`], status
    /// [`qos::action_status`].
    pub fn action_server<A: RosAction>(&mut self, name: &str) -> Result<ActionServer<A>, RosError>
    where
        A::Goal: Clone + 'static,
        A::Result: Clone + 'static,
        A::Feedback: 'static,
    {
        let n: Name = self.service_name(name)?;
        let policies = ActionServerQosPolicies {
            goal_service: qos::service(),
            result_service: qos::service(),
            cancel_service: qos::service(),
            feedback_publisher: qos::action_feedback(),
            status_publisher: qos::action_status(),
        };
        let inner = self
            .node_mut()
            .create_action_server::<Wire<A::Goal>, Wire<A::Result>, Wire<A::Feedback>>(
                ServiceMapping::Enhanced,
                &n,
                &ActionTypeName::new(A::PACKAGE, A::NAME),
                policies,
            )
            .map_err(dds("action server"))?;
        Ok(ActionServer { inner })
    }
}

type InnerClient<A> = action::ActionClient<
    Wire<<A as RosAction>::Goal>,
    Wire<<A as RosAction>::Result>,
    Wire<<A as RosAction>::Feedback>,
>;

/// A client of action `A` (the other side of [`ActionServer`]; folla_goal's `--action`).
pub struct ActionClient<A: RosAction>
where
    A::Goal: Clone,
    A::Result: Clone,
{
    inner: InnerClient<A>,
}

impl<A: RosAction> ActionClient<A>
where
    A::Goal: Clone + 'static,
    A::Result: Clone + 'static,
    A::Feedback: 'static,
{
    /// Waits until the server's send_goal service is matched both ways.
    pub async fn wait_for_server(&self, node: &ros2_client::Node) {
        self.inner.goal_client().wait_for_service(node).await
    }

    /// Sends a goal: its id and whether the server accepted it.
    pub async fn send_goal(&self, goal: A::Goal) -> Result<(UUID, bool), RosError> {
        let (id, response) = self
            .inner
            .async_send_goal(Wire(goal))
            .await
            .map_err(dds("send_goal"))?;
        Ok((recast(&id)?, response.accepted))
    }

    /// The feedback of goal `id`, as it comes.
    pub fn feedback(
        &self,
        id: UUID,
    ) -> Result<impl futures::Stream<Item = Result<A::Feedback, RosError>> + '_, RosError> {
        use futures::StreamExt;
        let goal_id = recast(&id)?;
        Ok(self
            .inner
            .feedback_stream(goal_id)
            .map(|r| r.map(|Wire(f)| f).map_err(dds("feedback"))))
    }

    /// Waits for goal `id`'s result: its final status (`action_msgs/GoalStatus` code) and
    /// the result.
    pub async fn result(&self, id: UUID) -> Result<(i8, A::Result), RosError> {
        let (status, Wire(result)) = self
            .inner
            .async_request_result(recast(&id)?)
            .await
            .map_err(dds("get_result"))?;
        Ok((recast(&status)?, result))
    }

    /// Asks the server to cancel goal `id`.
    pub async fn cancel(&self, id: UUID) -> Result<CancelGoalResponse, RosError> {
        let response = self
            .inner
            .async_cancel_goal(recast(&id)?, ros2_client::builtin_interfaces::Time::ZERO)
            .await
            .map_err(dds("cancel_goal"))?;
        recast(&response)
    }
}

impl<P> NodeRuntime<P> {
    /// A client of action `A` on `name`, with the QoS of [`NodeRuntime::action_server`].
    pub fn action_client<A: RosAction>(&mut self, name: &str) -> Result<ActionClient<A>, RosError>
    where
        A::Goal: Clone + 'static,
        A::Result: Clone + 'static,
        A::Feedback: 'static,
    {
        let n: Name = self.service_name(name)?;
        let policies = ros2_client::action::ActionClientQosPolicies {
            goal_service: qos::service(),
            result_service: qos::service(),
            cancel_service: qos::service(),
            feedback_subscription: qos::action_feedback(),
            status_subscription: qos::action_status(),
        };
        let inner = self
            .node_mut()
            .create_action_client::<Wire<A::Goal>, Wire<A::Result>, Wire<A::Feedback>>(
                ServiceMapping::Enhanced,
                &n,
                &ActionTypeName::new(A::PACKAGE, A::NAME),
                policies,
            )
            .map_err(dds("action client"))?;
        Ok(ActionClient { inner })
    }
}

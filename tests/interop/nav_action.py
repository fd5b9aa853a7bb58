"""A Cyclone DDS client of Nav2's navigate_to_pose action (nav2_msgs/action/NavigateToPose,
Jazzy layout), independent of ros2-client, for the action checks.

The ROS 2 action protocol over DDS: three services under `<action>/_action/` (send_goal,
cancel_goal, get_result; request topic `rq/<name>Request`, reply `rr/<name>Reply`) and two
topics (`rt/<action>/_action/feedback`, `rt/<action>/_action/status`). ros2-client's servers
answer a request without a related sample identity with the request's own identity, so a
plain Cyclone writer/reader pair is a client (as tests/dds/planner_dds_check.py calls /replan);
replies carry no goal id, so this client keeps one call of each service in flight at a time.
"""
import os
import sys
import time
import uuid
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_types import PoseStamped, Time  # noqa: E402


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: types.int32
    nanosec: types.uint32


@dataclass
class UUID(IdlStruct, typename="unique_identifier_msgs::msg::dds_::UUID_"):
    uuid: types.array[types.uint8, 16]


@dataclass
class GoalInfo(IdlStruct, typename="action_msgs::msg::dds_::GoalInfo_"):
    goal_id: UUID
    stamp: Time


@dataclass
class GoalStatus(IdlStruct, typename="action_msgs::msg::dds_::GoalStatus_"):
    goal_info: GoalInfo
    status: types.int8


@dataclass
class GoalStatusArray(IdlStruct, typename="action_msgs::msg::dds_::GoalStatusArray_"):
    status_list: types.sequence[GoalStatus]


@dataclass
class CancelGoalRequest(IdlStruct, typename="action_msgs::srv::dds_::CancelGoal_Request_"):
    goal_info: GoalInfo


@dataclass
class CancelGoalResponse(IdlStruct, typename="action_msgs::srv::dds_::CancelGoal_Response_"):
    return_code: types.int8
    goals_canceling: types.sequence[GoalInfo]


@dataclass
class NavGoal(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_Goal_"):
    pose: PoseStamped
    behavior_tree: str


@dataclass
class NavResult(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_Result_"):
    error_code: types.uint16
    error_msg: str


@dataclass
class NavFeedback(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_Feedback_"):
    current_pose: PoseStamped
    navigation_time: Duration
    estimated_time_remaining: Duration
    number_of_recoveries: types.int16
    distance_remaining: types.float32


@dataclass
class SendGoalRequest(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_SendGoal_Request_"):
    goal_id: UUID
    goal: NavGoal


@dataclass
class SendGoalResponse(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_SendGoal_Response_"):
    accepted: bool
    stamp: Time


@dataclass
class GetResultRequest(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_GetResult_Request_"):
    goal_id: UUID


@dataclass
class GetResultResponse(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_GetResult_Response_"):
    status: types.int8
    result: NavResult


@dataclass
class FeedbackMessage(IdlStruct, typename="nav2_msgs::action::dds_::NavigateToPose_FeedbackMessage_"):
    goal_id: UUID
    feedback: NavFeedback


STATUS = {0: "unknown", 1: "accepted", 2: "executing", 3: "canceling", 4: "succeeded",
          5: "canceled", 6: "aborted"}


def seconds(d):
    return d.sec + d.nanosec * 1e-9


class ActionClient:
    """The client side of `/navigate_to_pose` on participant `dp`; `pump()` is called while
    waiting (the caller's publishers keep running)."""

    def __init__(self, dp, pump, name="navigate_to_pose"):
        rel = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
        svc = Qos(rel, Policy.Durability.Volatile, Policy.History.KeepLast(10))
        status_qos = Qos(rel, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
        base = f"{name}/_action"
        self.pump = pump

        def service(srv, req, rep):
            w = DataWriter(dp, Topic(dp, f"rq/{base}/{srv}Request", req), qos=svc)
            r = DataReader(dp, Topic(dp, f"rr/{base}/{srv}Reply", rep), qos=svc)
            return w, r

        self.goal_w, self.goal_r = service("send_goal", SendGoalRequest, SendGoalResponse)
        self.cancel_w, self.cancel_r = service("cancel_goal", CancelGoalRequest, CancelGoalResponse)
        self.result_w, self.result_r = service("get_result", GetResultRequest, GetResultResponse)
        self.feedback_r = DataReader(dp, Topic(dp, f"rt/{base}/feedback", FeedbackMessage), qos=svc)
        self.status_r = DataReader(dp, Topic(dp, f"rt/{base}/status", GoalStatusArray),
                                   qos=status_qos)
        self.feedback = []   # (wall time, goal id bytes, NavFeedback)
        self.statuses = []   # (wall time, {goal id bytes: status})

    def drain(self):
        now = time.time()
        for m in self.feedback_r.take(N=100):
            if isinstance(m, FeedbackMessage):
                self.feedback.append((now, bytes(m.goal_id.uuid), m.feedback))
        for m in self.status_r.take(N=100):
            if isinstance(m, GoalStatusArray):
                self.statuses.append(
                    (now, {bytes(s.goal_info.goal_id.uuid): s.status for s in m.status_list}))

    def _wait(self, timeout, cond):
        end = time.time() + timeout
        while time.time() < end:
            self.drain()
            v = cond()
            if v:
                return v
            self.pump()
            time.sleep(0.01)
        return None

    def matched(self, timeout=20.0):
        """Waits until every request writer and reply reader matches the server."""
        pairs = [(self.goal_w, self.goal_r), (self.cancel_w, self.cancel_r),
                 (self.result_w, self.result_r)]
        return self._wait(timeout, lambda: all(
            w.get_publication_matched_status().current_count >= 1
            and r.get_subscription_matched_status().current_count >= 1 for w, r in pairs))

    def server_gone(self, timeout):
        """Waits until the status topic's writer is gone (the server's process ended)."""
        return self._wait(timeout, lambda:
                          self.status_r.get_subscription_matched_status().current_count == 0)

    def _call(self, writer, reader, request, timeout):
        reader.take(N=100)  # nothing stale
        writer.write(request)
        got = []

        def reply():
            got.extend(x for x in reader.take(N=10) if not isinstance(x, type(None))
                       and hasattr(x, "__dataclass_fields__"))
            return bool(got)
        self._wait(timeout, reply)
        return got[0] if got else None

    def send_goal(self, x, y, frame="map", timeout=10.0):
        """Returns (goal id bytes, SendGoalResponse or None)."""
        gid = uuid.uuid4().bytes
        from ros_types import Header, Point, Pose, Quaternion
        pose = PoseStamped(Header(Time(0, 0), frame),
                           Pose(Point(x, y, 0.0), Quaternion(0.0, 0.0, 0.0, 1.0)))
        req = SendGoalRequest(UUID(list(gid)), NavGoal(pose, ""))
        return gid, self._call(self.goal_w, self.goal_r, req, timeout)

    def request_result(self, gid):
        """Sends get_result for `gid`; `result()` waits for the answer."""
        self.result_r.take(N=100)
        self.result_w.write(GetResultRequest(UUID(list(gid))))

    def result(self, timeout):
        got = []

        def reply():
            got.extend(x for x in self.result_r.take(N=10) if isinstance(x, GetResultResponse))
            return bool(got)
        self._wait(timeout, reply)
        return got[0] if got else None

    def cancel(self, gid, timeout=10.0):
        req = CancelGoalRequest(GoalInfo(UUID(list(gid)), Time(0, 0)))
        return self._call(self.cancel_w, self.cancel_r, req, timeout)

    def status_of(self, gid):
        for _, s in reversed(self.statuses):
            if gid in s:
                return s[gid]
        return None

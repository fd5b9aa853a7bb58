// The subcommands. Each builds its DDS entities as rmw_fastrtps would for the matching ROS 2
// tool, waits for discovery, does its exchange and prints what it saw as `TAG {json}` lines.
#include "commands.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <fastcdr/config.h>
#include <fastrtps/config.h>

#include "json_line.hpp"
#include "ros_endpoints.hpp"
#include "ros_typesPubSubTypes.h"
#include FOLLA_NAV_HEADER

namespace folla_peer {
namespace {

namespace bi = builtin_interfaces::msg::dds_;
namespace gm = geometry_msgs::msg::dds_;
namespace nm = nav_msgs::msg::dds_;
namespace fm = folla_msgs::msg::dds_;
namespace fs = folla_msgs::srv::dds_;
namespace am = action_msgs::msg::dds_;
namespace as = action_msgs::srv::dds_;
namespace nav = nav2_msgs::action::dds_;

double parse_number(const std::string& what, const std::string& s) {
    try {
        size_t used = 0;
        double v = std::stod(s, &used);
        if (used == s.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw std::invalid_argument(what + " `" + s + "` is not a finite number");
}

double arg_or(const std::vector<std::string>& a, size_t i, const std::string& what, double dflt) {
    return i < a.size() ? parse_number(what, a[i]) : dflt;
}

Clock::time_point after(double secs) {
    return Clock::now() + std::chrono::milliseconds(static_cast<long>(secs * 1000.0));
}

double seconds(const bi::Time_& t) { return t.sec() + t.nanosec() * 1e-9; }
double seconds(const bi::Duration_& t) { return t.sec() + t.nanosec() * 1e-9; }

double yaw_of(const gm::Quaternion_& q) {
    return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

std::string guid_text(const GUID_t& g) {
    std::ostringstream s;
    s << g;
    return s.str();
}

std::string xy(double x, double y) { return "[" + JsonObject::number(x) + "," + JsonObject::number(y) + "]"; }

/// A PoseStamped with a yaw about z.
gm::PoseStamped_ pose_stamped(double x, double y, double yaw, const std::string& frame) {
    gm::PoseStamped_ p;
    p.header().frame_id(frame);
    p.pose().position().x(x);
    p.pose().position().y(y);
    p.pose().orientation().z(std::sin(yaw / 2.0));
    p.pose().orientation().w(std::cos(yaw / 2.0));
    return p;
}

/// A path as JSON: its frame, stamp, and every pose as [x, y, yaw, t, frame].
JsonObject path_json(const nm::Path_& path) {
    std::string poses = "[";
    for (size_t i = 0; i < path.poses().size(); ++i) {
        const gm::PoseStamped_& p = path.poses()[i];
        poses += (i ? "," : "") + std::string("[") + JsonObject::number(p.pose().position().x()) + "," +
                 JsonObject::number(p.pose().position().y()) + "," + JsonObject::number(yaw_of(p.pose().orientation())) +
                 "," + JsonObject::number(seconds(p.header().stamp())) + "," + JsonObject::quote(p.header().frame_id()) +
                 "]";
    }
    JsonObject o;
    o.str("frame", path.header().frame_id()).num("stamp", seconds(path.header().stamp())).raw("poses", poses + "]");
    return o;
}

/// An echo's exit code; short of `count`, says how far it got (no writer matched, or one
/// matched and sent too little).
int echo_done(dds::DataReader* r, int n, int count) {
    if (n == count) return 0;
    std::fprintf(stderr, "echo %s: %d of %d messages before the timeout, %d matched writer(s)\n",
                 r->get_topicdescription()->get_name().c_str(), n, count, matched_writers(r));
    return 1;
}

bool wait_matched_reader(dds::DataWriter* w, Clock::time_point deadline) {
    while (!timed_out(deadline)) {
        if (matched_readers(w) > 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

int echo_plan(Participant& p, int count, Clock::time_point deadline) {
    // ros2 topic echo adapts to the publisher's QoS: /plan is reliable and transient local.
    auto r = p.reader(p.topic<nm::Path_PubSubType>("rt/plan"), {true, true, 10});
    int n = 0;
    while (n < count) {
        auto got = take_next<nm::Path_>(r, deadline);
        if (!got) break;
        emit("PLAN", path_json(got->first));
        ++n;
    }
    return echo_done(r, n, count);
}

int echo_cmd_vel(Participant& p, int count, Clock::time_point deadline) {
    auto r = p.reader(p.topic<gm::Twist_PubSubType>("rt/cmd_vel"), qos_default());
    int n = 0;
    while (n < count) {
        auto got = take_next<gm::Twist_>(r, deadline);
        if (!got) break;
        const gm::Twist_& t = got->first;
        JsonObject o;
        o.raw("linear", "[" + JsonObject::number(t.linear().x()) + "," + JsonObject::number(t.linear().y()) + "," +
                            JsonObject::number(t.linear().z()) + "]")
            .raw("angular", "[" + JsonObject::number(t.angular().x()) + "," + JsonObject::number(t.angular().y()) + "," +
                                JsonObject::number(t.angular().z()) + "]");
        emit("CMD_VEL", o);
        ++n;
    }
    return echo_done(r, n, count);
}

int echo_odom(Participant& p, int count, Clock::time_point deadline) {
    auto r = p.reader(p.topic<nm::Odometry_PubSubType>("rt/odom"), qos_default());
    int n = 0;
    while (n < count) {
        auto got = take_next<nm::Odometry_>(r, deadline);
        if (!got) break;
        const nm::Odometry_& o = got->first;
        JsonObject j;
        j.str("frame", o.header().frame_id())
            .str("child_frame", o.child_frame_id())
            .num("stamp", seconds(o.header().stamp()))
            .raw("position", xy(o.pose().pose().position().x(), o.pose().pose().position().y()))
            .num("yaw", yaw_of(o.pose().pose().orientation()))
            .num("v", o.twist().twist().linear().x())
            .num("w", o.twist().twist().angular().z());
        emit("ODOM", j);
        ++n;
    }
    return echo_done(r, n, count);
}

int echo_obstacles(Participant& p, int count, Clock::time_point deadline) {
    auto r = p.reader(p.topic<fm::ObstacleArray_PubSubType>("rt/obstacles"), qos_default());
    int n = 0;
    while (n < count) {
        auto got = take_next<fm::ObstacleArray_>(r, deadline);
        if (!got) break;
        const fm::ObstacleArray_& a = got->first;
        std::string list = "[";
        for (size_t i = 0; i < a.obstacles().size(); ++i) {
            const fm::Obstacle_& ob = a.obstacles()[i];
            JsonObject j;
            j.integer("id", ob.id())
                .raw("position", xy(ob.position().x(), ob.position().y()))
                .num("z", ob.position().z())
                .raw("velocity", xy(ob.velocity().x(), ob.velocity().y()))
                .num("radius", ob.radius());
            list += (i ? "," : "") + j.text();
        }
        JsonObject o;
        o.str("frame", a.header().frame_id()).num("stamp", seconds(a.header().stamp())).raw("obstacles", list + "]");
        emit("OBSTACLES", o);
        ++n;
    }
    return echo_done(r, n, count);
}

std::string uuid_text(const std::array<uint8_t, 16>& u) {
    std::string s;
    char buf[4];
    for (uint8_t b : u) {
        std::snprintf(buf, sizeof buf, "%02x", b);
        s += buf;
    }
    return s;
}

std::array<uint8_t, 16> random_uuid() {
    std::random_device rd;
    std::array<uint8_t, 16> u{};
    for (auto& b : u) b = static_cast<uint8_t>(rd());
    u[6] = static_cast<uint8_t>((u[6] & 0x0f) | 0x40);  // version 4, as rclpy's uuid4
    u[8] = static_cast<uint8_t>((u[8] & 0x3f) | 0x80);
    return u;
}

/// The sample of `r` available now, if any (no waiting).
template <class T> std::optional<T> take_now(dds::DataReader* r) {
    T sample;
    dds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) return sample;
    }
    return std::nullopt;
}

void emit_feedback(const nav::NavigateToPose_Feedback_& f) {
    const gm::PoseStamped_& p = f.current_pose();
    JsonObject o;
    o.str("frame", p.header().frame_id())
        .num("stamp", seconds(p.header().stamp()))
        .raw("position", xy(p.pose().position().x(), p.pose().position().y()))
        .num("navigation_time", seconds(f.navigation_time()))
        .num("estimated_time_remaining", seconds(f.estimated_time_remaining()))
        .integer("number_of_recoveries", f.number_of_recoveries())
        .num("distance_remaining", f.distance_remaining());
    emit("FEEDBACK", o);
}

JsonObject result_json(const nav::NavigateToPose_GetResult_Response_& r) {
    JsonObject o;
    o.integer("status", r.status());
#ifdef FOLLA_HUMBLE
    o.str("layout", "humble");
#else
    o.str("layout", "jazzy").integer("error_code", r.result().error_code()).str("error_msg", r.result().error_msg());
#endif
    return o;
}

}  // namespace

int cmd_version() {
    JsonObject o;
    o.str("fastdds", FASTRTPS_VERSION_STR).str("fastcdr", FASTCDR_VERSION_STR).str("navigate_to_pose", FOLLA_ROS_DISTRO);
    emit("FASTDDS_VERSION", o);
    return 0;
}

int cmd_pub_goal(const std::vector<std::string>& a) {
    if (a.size() < 3) throw std::invalid_argument("pub-goal needs X Y YAW");
    const double x = parse_number("X", a[0]), y = parse_number("Y", a[1]), yaw = parse_number("YAW", a[2]);
    const auto deadline = after(arg_or(a, 3, "TIMEOUT", 30.0));
    Participant p;
    auto w = p.writer(p.topic<gm::PoseStamped_PubSubType>("rt/goal_pose"), qos_default());
    // `ros2 topic pub --once` waits for a matching subscription before it publishes.
    if (!wait_matched_reader(w, deadline)) {
        std::fprintf(stderr, "pub-goal: no subscription on /goal_pose matched\n");
        return 1;
    }
    // The writer sees the match before the reader has matched the writer in turn, and the
    // planner's best-effort reader drops samples of a writer it does not know yet: give its
    // side of endpoint discovery a moment, as `ros2 topic pub`'s first period would.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    gm::PoseStamped_ goal = pose_stamped(x, y, yaw, "map");
    WriteParams wp;
    if (!w->write(&goal, wp)) {
        std::fprintf(stderr, "pub-goal: write failed\n");
        return 1;
    }
    // Stay until reliable readers acknowledged (best-effort ones are served at once).
    w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    JsonObject o;
    o.raw("position", xy(x, y)).num("yaw", yaw).integer("matched", matched_readers(w))
        .integer("seq", static_cast<long long>(wp.sample_identity().sequence_number().to64long()));
    emit("GOAL_SENT", o);
    return 0;
}

int cmd_echo(const std::vector<std::string>& a) {
    if (a.size() < 2) throw std::invalid_argument("echo needs TOPIC COUNT");
    const int count = static_cast<int>(parse_number("COUNT", a[1]));
    const auto deadline = after(arg_or(a, 2, "TIMEOUT", 30.0));
    Participant p;
    if (a[0] == "/plan") return echo_plan(p, count, deadline);
    if (a[0] == "/cmd_vel") return echo_cmd_vel(p, count, deadline);
    if (a[0] == "/obstacles") return echo_obstacles(p, count, deadline);
    if (a[0] == "/odom") return echo_odom(p, count, deadline);
    throw std::invalid_argument("echo: topic `" + a[0] + "` is not one of /plan, /cmd_vel, /obstacles, /odom");
}

int cmd_call_replan(const std::vector<std::string>& a) {
    if (a.size() < 2) throw std::invalid_argument("call-replan needs REASON TRACKING_ERROR");
    const double err = parse_number("TRACKING_ERROR", a[1]);
    const auto deadline = after(arg_or(a, 2, "TIMEOUT", 30.0));
    Participant p;
    Requester<fs::Replan_Request_PubSubType, fs::Replan_Response_PubSubType> client(p, "/replan");
    if (!client.wait_for_service(deadline)) {
        std::fprintf(stderr, "call-replan: service /replan not available\n");
        return 1;
    }
    fs::Replan_Request_ req;
    req.reason(a[0]);
    req.tracking_error(err);
    const auto sent = Clock::now();
    auto reply = client.call(req, deadline);
    if (!reply) {
        std::fprintf(stderr, "call-replan: no reply to our request\n");
        return 1;
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
    JsonObject o = path_json(reply->response.trajectory());
    o.boolean("success", reply->response.success())
        .str("message", reply->response.message())
        .str("request_writer", guid_text(reply->request.writer_guid()))
        .integer("request_seq", static_cast<long long>(reply->request.sequence_number().to64long()))
        .str("reply_reader", guid_text(reply->reply_reader))
        .str("related_guid", guid_text(reply->related.writer_guid()))
        .integer("related_seq", static_cast<long long>(reply->related.sequence_number().to64long()))
        .num("round_trip_ms", ms);
    emit("REPLAN", o);
    return 0;
}

int cmd_navigate(const std::vector<std::string>& a) {
    if (a.size() < 3) throw std::invalid_argument("navigate needs X Y YAW");
    const double x = parse_number("X", a[0]), y = parse_number("Y", a[1]), yaw = parse_number("YAW", a[2]);
    double timeout = 60.0, cancel_after = -1.0;
    for (size_t i = 3; i < a.size(); ++i) {
        if (a[i] == "--cancel-after" && i + 1 < a.size()) {
            cancel_after = parse_number("--cancel-after", a[++i]);
        } else {
            timeout = parse_number("TIMEOUT", a[i]);
        }
    }
    const auto deadline = after(timeout);
    const std::string action = "/navigate_to_pose/_action/";
    Participant p;
    Requester<nav::NavigateToPose_SendGoal_Request_PubSubType, nav::NavigateToPose_SendGoal_Response_PubSubType> send_goal(
        p, action + "send_goal");
    Requester<nav::NavigateToPose_GetResult_Request_PubSubType, nav::NavigateToPose_GetResult_Response_PubSubType>
        get_result(p, action + "get_result");
    Requester<as::CancelGoal_Request_PubSubType, as::CancelGoal_Response_PubSubType> cancel_goal(p, action + "cancel_goal");
    auto feedback = p.reader(p.topic<nav::NavigateToPose_FeedbackMessage_PubSubType>("rt" + action + "feedback"), qos_default());
    auto status = p.reader(p.topic<am::GoalStatusArray_PubSubType>("rt" + action + "status"), qos_action_status());
    // rclpy's ActionClient.wait_for_server: every service and both topics matched.
    bool ready = send_goal.wait_for_service(deadline) && get_result.wait_for_service(deadline) &&
                 cancel_goal.wait_for_service(deadline);
    while (ready && (matched_writers(feedback) == 0 || matched_writers(status) == 0)) {
        if (timed_out(deadline)) ready = false;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!ready) {
        std::fprintf(stderr, "navigate: action server /navigate_to_pose not available\n");
        return 1;
    }
    nav::NavigateToPose_SendGoal_Request_ goal;
    goal.goal_id().uuid(random_uuid());
    goal.goal().pose(pose_stamped(x, y, yaw, "map"));
    auto accepted = send_goal.call(goal, deadline);
    if (!accepted) {
        std::fprintf(stderr, "navigate: no reply to send_goal\n");
        return 1;
    }
    JsonObject g;
    g.str("goal_id", uuid_text(goal.goal_id().uuid()))
        .boolean("accepted", accepted->response.accepted())
        .num("stamp", seconds(accepted->response.stamp()))
        .integer("request_seq", static_cast<long long>(accepted->request.sequence_number().to64long()))
        .integer("related_seq", static_cast<long long>(accepted->related.sequence_number().to64long()));
    emit("GOAL_RESPONSE", g);
    if (!accepted->response.accepted()) return 0;

    nav::NavigateToPose_GetResult_Request_ rq;
    rq.goal_id(goal.goal_id());
    auto result_id = get_result.send(rq);
    if (!result_id) return 1;
    const auto started = Clock::now();
    bool canceled = false;
    int last_status = -1;
    while (!timed_out(deadline)) {
        while (auto f = take_now<nav::NavigateToPose_FeedbackMessage_>(feedback)) {
            if (f->goal_id().uuid() == goal.goal_id().uuid()) emit_feedback(f->feedback());
        }
        while (auto s = take_now<am::GoalStatusArray_>(status)) {
            for (const am::GoalStatus_& st : s->status_list()) {
                if (st.goal_info().goal_id().uuid() == goal.goal_id().uuid() && st.status() != last_status) {
                    last_status = st.status();
                    JsonObject o;
                    o.integer("status", last_status);
                    emit("STATUS", o);
                }
            }
        }
        if (cancel_after >= 0.0 && !canceled &&
            std::chrono::duration<double>(Clock::now() - started).count() >= cancel_after) {
            canceled = true;
            as::CancelGoal_Request_ c;
            c.goal_info().goal_id(goal.goal_id());
            auto reply = cancel_goal.call(c, deadline);
            JsonObject o;
            o.boolean("replied", reply.has_value());
            if (reply) {
                o.integer("return_code", reply->response.return_code())
                    .integer("goals_canceling", static_cast<long long>(reply->response.goals_canceling().size()));
            }
            emit("CANCEL", o);
        }
        if (auto r = get_result.receive(*result_id, after(0.05))) {
            // The feedback written just before the result may still be in the reader.
            while (auto f = take_now<nav::NavigateToPose_FeedbackMessage_>(feedback)) {
                if (f->goal_id().uuid() == goal.goal_id().uuid()) emit_feedback(f->feedback());
            }
            emit("RESULT", result_json(r->response));
            return 0;
        }
    }
    std::fprintf(stderr, "navigate: no result before the timeout\n");
    return 1;
}

}  // namespace folla_peer

// folla_fastdds_peer: a Fast DDS participant that talks to folla's nodes as the ROS 2
// command-line tools do on rmw_fastrtps. Each subcommand prints `TAG {json}` lines.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/log/Log.hpp>

#include "commands.hpp"

namespace {

const char* USAGE =
    "usage: folla_fastdds_peer COMMAND [ARGS]\n"
    "  version                                   Fast DDS / Fast CDR versions\n"
    "  pub-goal X Y YAW [TIMEOUT]                one PoseStamped on /goal_pose (frame map)\n"
    "  echo TOPIC COUNT [TIMEOUT]                COUNT messages of /plan, /cmd_vel, /obstacles or /odom\n"
    "  call-replan REASON TRACKING_ERROR [TIMEOUT]  one call of the /replan service\n"
    "  navigate X Y YAW [TIMEOUT] [--cancel-after S]  a navigate_to_pose action goal\n"
    "Environment: ROS_DOMAIN_ID (default 0); ROS_SECURITY_ENABLE=true, ROS_SECURITY_KEYSTORE,\n"
    "  ROS_SECURITY_ENCLAVE_OVERRIDE (default /fastdds_peer) and ROS_SECURITY_STRATEGY as rcl reads\n"
    "  them: DDS Security from <keystore>/enclaves/<enclave>/; FOLLA_FASTDDS_SECURITY_LOG=FILE logs\n"
    "  the security plugins' events there; FOLLA_FASTDDS_LOG=warning|info: Fast DDS's log beyond\n"
    "  errors. Exit codes: 0 done, 1 failed, 2 bad usage.\n";

/// FOLLA_FASTDDS_LOG=warning|info: Fast DDS's own log (to stdout) beyond its errors.
void set_log_verbosity() {
    using eprosima::fastdds::dds::Log;
    const char* v = std::getenv("FOLLA_FASTDDS_LOG");
    const std::string level = v == nullptr ? "" : v;
    if (level == "warning") Log::SetVerbosity(Log::Kind::Warning);
    if (level == "info") Log::SetVerbosity(Log::Kind::Info);
}

}  // namespace

int main(int argc, char** argv) {
    set_log_verbosity();
    if (argc < 2) {
        std::fputs(USAGE, stderr);
        return 2;
    }
    const std::string cmd = argv[1];
    const std::vector<std::string> args(argv + 2, argv + argc);
    try {
        if (cmd == "version") return folla_peer::cmd_version();
        if (cmd == "pub-goal") return folla_peer::cmd_pub_goal(args);
        if (cmd == "echo") return folla_peer::cmd_echo(args);
        if (cmd == "call-replan") return folla_peer::cmd_call_replan(args);
        if (cmd == "navigate") return folla_peer::cmd_navigate(args);
        if (cmd == "-h" || cmd == "--help") {
            std::fputs(USAGE, stdout);
            return 0;
        }
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "folla_fastdds_peer %s: %s\n%s", cmd.c_str(), e.what(), USAGE);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "folla_fastdds_peer %s: %s\n", cmd.c_str(), e.what());
        return 1;
    }
    std::fprintf(stderr, "folla_fastdds_peer: unknown command `%s`\n%s", cmd.c_str(), USAGE);
    return 2;
}

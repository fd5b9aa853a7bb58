// DDS Security from an SROS2 enclave, as rcl + rmw_fastrtps set it up: the ROS_SECURITY_*
// variables choose the enclave directory, and the participant gets the builtin plugins'
// properties with file: URIs of the enclave's six files.
//
// - ROS_SECURITY_ENABLE: security is on only when it is exactly `true`;
// - ROS_SECURITY_KEYSTORE: the keystore; the files are in <keystore>/enclaves/<enclave>/;
// - ROS_SECURITY_ENCLAVE_OVERRIDE: the enclave (default /fastdds_peer);
// - ROS_SECURITY_STRATEGY: `Enforce` (exactly) refuses to run without the files; anything
//   else runs unsecured with a warning.
// FOLLA_FASTDDS_SECURITY_LOG=FILE also turns on the builtin security logging plugin (every
// event, debug level, into FILE): what each handshake step did.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <fastrtps/rtps/attributes/PropertyPolicy.h>

namespace folla_peer {

/// The enclave the peer runs with when security is on.
struct Enclave {
    std::string name;  // e.g. /fastdds_peer
    std::string dir;   // <keystore>/enclaves/fastdds_peer
};

/// The enclave's files, in the names rmw implementations look for.
inline const std::vector<std::string>& enclave_files() {
    static const std::vector<std::string> files = {"identity_ca.cert.pem", "cert.pem", "key.pem",
                                                   "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"};
    return files;
}

inline std::string env_or(const char* name, const std::string& dflt) {
    const char* v = std::getenv(name);
    return v == nullptr ? dflt : std::string(v);
}

inline bool is_readable_file(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && (st.st_mode & S_IRUSR);
}

/// The enclave to secure the participant with, or none (security off, or Permissive and the
/// files missing). Throws under Enforce when the keystore or a file is missing, naming it.
inline std::optional<Enclave> enclave_from_env() {
    if (env_or("ROS_SECURITY_ENABLE", "") != "true") return std::nullopt;
    const bool enforce = env_or("ROS_SECURITY_STRATEGY", "") == "Enforce";
    Enclave e;
    e.name = env_or("ROS_SECURITY_ENCLAVE_OVERRIDE", "/fastdds_peer");
    std::string problem;
    const std::string keystore = env_or("ROS_SECURITY_KEYSTORE", "");
    if (e.name.empty() || e.name[0] != '/') {
        problem = "enclave `" + e.name + "` is not an absolute name";
    } else if (keystore.empty()) {
        problem = "ROS_SECURITY_KEYSTORE is not set";
    } else {
        // The files are given to Fast DDS as file: URIs, which need an absolute path.
        char* abs = ::realpath(keystore.c_str(), nullptr);
        if (abs == nullptr) {
            problem = "keystore " + keystore + " does not exist";
        } else {
            e.dir = std::string(abs) + "/enclaves" + e.name;
            std::free(abs);
            for (const std::string& f : enclave_files()) {
                if (!is_readable_file(e.dir + "/" + f)) {
                    problem = e.dir + "/" + f + " is missing or unreadable";
                    break;
                }
            }
        }
    }
    if (problem.empty()) return e;
    if (enforce) throw std::runtime_error("DDS security (Enforce): " + problem);
    std::fprintf(stderr, "folla_fastdds_peer: running WITHOUT DDS security (Permissive): %s\n", problem.c_str());
    return std::nullopt;
}

/// The participant properties of the builtin plugins (authentication PKI-DH, access control
/// Access-Permissions, cryptography AES-GCM-GMAC) for `e`.
inline eprosima::fastrtps::rtps::PropertyPolicy security_properties(const Enclave& e) {
    const std::string uri = "file://" + e.dir + "/";
    eprosima::fastrtps::rtps::PropertyPolicy p;
    auto& props = p.properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri + "identity_ca.cert.pem");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri + "cert.pem");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri + "key.pem");
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri + "permissions_ca.cert.pem");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri + "governance.p7s");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri + "permissions.p7s");
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    const std::string log_file = env_or("FOLLA_FASTDDS_SECURITY_LOG", "");
    if (!log_file.empty()) {
        props.emplace_back("dds.sec.log.plugin", "builtin.DDS_LogTopic");
        props.emplace_back("dds.sec.log.builtin.DDS_LogTopic.log_file", log_file);
        props.emplace_back("dds.sec.log.builtin.DDS_LogTopic.logging_level", "DEBUG_LEVEL");
        props.emplace_back("dds.sec.log.builtin.DDS_LogTopic.distribute", "false");
    }
    return p;
}

}  // namespace folla_peer

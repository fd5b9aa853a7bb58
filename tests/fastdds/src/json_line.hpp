// One JSON object per output line (`TAG {...}`), for the Rust tests to parse.
#pragma once

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace folla_peer {

/// Builds `{"k": v, ...}`; non-finite numbers become null, so a test sees them as such.
class JsonObject {
public:
    JsonObject& num(const std::string& k, double v) { return raw(k, number(v)); }
    JsonObject& integer(const std::string& k, long long v) { return raw(k, std::to_string(v)); }
    JsonObject& boolean(const std::string& k, bool v) { return raw(k, v ? "true" : "false"); }
    JsonObject& str(const std::string& k, const std::string& v) { return raw(k, quote(v)); }
    /// `v` is already JSON (an array or object built by the caller).
    JsonObject& raw(const std::string& k, const std::string& v) {
        out_ << (first_ ? "" : ",") << quote(k) << ":" << v;
        first_ = false;
        return *this;
    }
    std::string text() const { return "{" + out_.str() + "}"; }

    static std::string number(double v) {
        if (!std::isfinite(v)) return "null";
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        return buf;
    }
    static std::string quote(const std::string& s) {
        std::string q = "\"";
        for (char c : s) {
            if (c == '"' || c == '\\') {
                q += '\\';
                q += c;
            } else if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                q += buf;
            } else {
                q += c;
            }
        }
        return q + "\"";
    }

private:
    std::ostringstream out_;
    bool first_ = true;
};

/// Prints `TAG {...}` and flushes (the tests read the output of a process that may be killed).
inline void emit(const std::string& tag, const JsonObject& o) {
    std::printf("%s %s\n", tag.c_str(), o.text().c_str());
    std::fflush(stdout);
}

}  // namespace folla_peer

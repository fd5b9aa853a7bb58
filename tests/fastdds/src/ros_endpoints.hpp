// DDS entities as rmw_fastrtps makes them for a ROS 2 node: one participant on
// ROS_DOMAIN_ID, topics `rt/<name>`, services `rq/<name>Request` + `rr/<name>Reply`, and the
// QoS profiles of rclpy / rcl (rmw_qos_profile_default, _services_default, the action status
// profile). Typed writers, readers and a service requester over fastddsgen's type support.
#pragma once

#include <chrono>
#include <cstdlib>
#include <memory>
#include <optional>
#include <thread>
#include <stdexcept>
#include <string>
#include <utility>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "security.hpp"

namespace folla_peer {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::SampleIdentity;
using eprosima::fastrtps::rtps::WriteParams;
using Clock = std::chrono::steady_clock;

/// The QoS of one endpoint, in ROS 2's terms.
struct RosQos {
    bool reliable = true;
    bool transient_local = false;
    int depth = 10;
};

/// rmw_qos_profile_default (rclpy's default for publishers and subscriptions).
inline RosQos qos_default() { return {}; }
/// rmw_qos_profile_services_default: the same on the wire (reliable, volatile, keep last 10).
inline RosQos qos_services() { return {}; }
/// rcl_action_qos_profile_status_default: reliable, transient local, keep last 1.
inline RosQos qos_action_status() { return {true, true, 1}; }

template <class Q> void apply_qos(Q& q, const RosQos& r) {
    q.reliability().kind = r.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = r.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = r.depth;
}

/// ROS_DOMAIN_ID, 0 when unset; throws on a value ROS 2 would refuse.
inline int ros_domain_id() {
    const char* v = std::getenv("ROS_DOMAIN_ID");
    if (v == nullptr || *v == '\0') return 0;
    char* end = nullptr;
    long id = std::strtol(v, &end, 10);
    if (*end != '\0' || id < 0 || id > 232) {
        throw std::runtime_error(std::string("ROS_DOMAIN_ID=`") + v + "`: not an integer in 0..=232");
    }
    return static_cast<int>(id);
}

/// One DDS participant with a publisher and a subscriber, as rmw_fastrtps has per context.
class Participant {
public:
    Participant() {
        dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
        // rmw_fastrtps names the participant after its enclave and announces the enclave in
        // the participant's user data; the transports stay Fast DDS's defaults (UDPv4 and
        // shared memory), as with ROS_AUTOMATIC_DISCOVERY_RANGE unset. With ROS_SECURITY_*
        // set, the enclave's files secure it (security.hpp).
        const std::optional<Enclave> secured = enclave_from_env();
        const std::string name = secured ? secured->name : "/";
        pq.name(name);
        const std::string enclave = "enclave=" + name + ";";
        pq.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(enclave.begin(), enclave.end()));
        if (secured) pq.properties(security_properties(*secured));
        participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(ros_domain_id(), pq);
        if (participant_ == nullptr) {
            throw std::runtime_error(secured ? "cannot create the secured DDS participant (enclave " + secured->dir +
                                                   "): the security plugins refused its files"
                                             : std::string("cannot create the DDS participant"));
        }
        if (secured) std::fprintf(stderr, "folla_fastdds_peer: DDS security on, enclave %s\n", secured->dir.c_str());
        publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
        subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
        if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("cannot create publisher/subscriber");
    }
    ~Participant() {
        participant_->delete_contained_entities();
        dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
    Participant(const Participant&) = delete;
    Participant& operator=(const Participant&) = delete;

    /// The topic `dds_name` of the type `PubSub` (registered on first use).
    template <class PubSub> dds::Topic* topic(const std::string& dds_name) {
        dds::TypeSupport ts(new PubSub());
        ts.register_type(participant_);
        dds::Topic* t = participant_->create_topic(dds_name, ts.get_type_name(), dds::TOPIC_QOS_DEFAULT);
        if (t == nullptr) throw std::runtime_error("cannot create topic " + dds_name);
        return t;
    }

    dds::DataWriter* writer(dds::Topic* t, const RosQos& r) {
        dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
        apply_qos(q, r);
        // As rmw_fastrtps (Humble and Jazzy): reallocating history, no data sharing,
        // synchronous publication (its default unless RMW_FASTRTPS_PUBLICATION_MODE says else).
        q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
        q.data_sharing().off();
        q.publish_mode().kind = eprosima::fastdds::dds::SYNCHRONOUS_PUBLISH_MODE;
        dds::DataWriter* w = publisher_->create_datawriter(t, q);
        if (w == nullptr) throw std::runtime_error("cannot create a writer on " + t->get_name());
        return w;
    }

    dds::DataReader* reader(dds::Topic* t, const RosQos& r) {
        dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
        apply_qos(q, r);
        q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
        q.data_sharing().off();
        dds::DataReader* rd = subscriber_->create_datareader(t, q);
        if (rd == nullptr) throw std::runtime_error("cannot create a reader on " + t->get_name());
        return rd;
    }

private:
    dds::DomainParticipant* participant_ = nullptr;
    dds::Publisher* publisher_ = nullptr;
    dds::Subscriber* subscriber_ = nullptr;
};

inline bool timed_out(Clock::time_point deadline) { return Clock::now() >= deadline; }

inline int matched_readers(dds::DataWriter* w) {
    dds::PublicationMatchedStatus s;
    w->get_publication_matched_status(s);
    return s.current_count;
}

inline int matched_writers(dds::DataReader* r) {
    dds::SubscriptionMatchedStatus s;
    r->get_subscription_matched_status(s);
    return s.current_count;
}

/// The next sample of `r` before `deadline` (invalid samples, e.g. disposals, skipped).
template <class T> std::optional<std::pair<T, dds::SampleInfo>> take_next(dds::DataReader* r, Clock::time_point deadline) {
    while (!timed_out(deadline)) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        eprosima::fastrtps::Duration_t wait(static_cast<double>(std::max<long>(left.count(), 1)) / 1000.0);
        if (!r->wait_for_unread_message(wait)) continue;
        T sample;
        dds::SampleInfo info;
        while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
            if (info.valid_data) return std::make_pair(sample, info);
        }
    }
    return std::nullopt;
}

/// What one service call saw: the request's identity and the reply's related identity.
template <class Resp> struct Reply {
    Resp response;
    SampleIdentity request;   // the request sample's own identity (writer GUID, sequence number)
    SampleIdentity related;   // the reply's related_sample_identity
    GUID_t reply_reader;      // the client's reply reader
};

/// A ROS 2 service client as rmw_fastrtps maps it: requests on `rq/<name>Request`, replies
/// on `rr/<name>Reply`, no request header in the payload; the request carries the reply
/// reader's GUID in its related_sample_identity, and a reply belongs to the request whose
/// sequence number it carries with either the request writer's or that reader's GUID.
template <class ReqPubSub, class RespPubSub> class Requester {
public:
    using Req = typename ReqPubSub::type;
    using Resp = typename RespPubSub::type;

    Requester(Participant& p, const std::string& service) {
        writer_ = p.writer(p.topic<ReqPubSub>("rq" + service + "Request"), qos_services());
        reader_ = p.reader(p.topic<RespPubSub>("rr" + service + "Reply"), qos_services());
    }

    /// Waits until a server's request reader and reply writer both match (service_is_ready).
    bool wait_for_service(Clock::time_point deadline) const {
        while (!timed_out(deadline)) {
            if (matched_readers(writer_) > 0 && matched_writers(reader_) > 0) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }

    /// Sends `req`; its identity (writer GUID, sequence number).
    std::optional<SampleIdentity> send(Req req) {
        WriteParams wp;
        wp.related_sample_identity().writer_guid() = reader_->guid();
        if (!writer_->write(&req, wp)) return std::nullopt;
        return wp.sample_identity();
    }

    /// The reply to `request` before `deadline`; replies to other requests are dropped.
    std::optional<Reply<Resp>> receive(const SampleIdentity& request, Clock::time_point deadline) {
        while (auto got = take_next<Resp>(reader_, deadline)) {
            const SampleIdentity& rel = got->second.related_sample_identity;
            bool ours = rel.writer_guid() == reader_->guid() || rel.writer_guid() == writer_->guid();
            if (ours && rel.sequence_number() == request.sequence_number()) {
                return Reply<Resp>{got->first, request, rel, reader_->guid()};
            }
        }
        return std::nullopt;
    }

    std::optional<Reply<Resp>> call(const Req& req, Clock::time_point deadline) {
        auto id = send(req);
        if (!id) return std::nullopt;
        return receive(*id, deadline);
    }

private:
    dds::DataWriter* writer_ = nullptr;
    dds::DataReader* reader_ = nullptr;
};

}  // namespace folla_peer

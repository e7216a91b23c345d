// An operator of catenary's ROS 2 emulator played by eProsima Fast DDS (Debian's
// libfastrtps 2.9), speaking ROS 2's rmw_fastrtps conventions for a service call:
//
// - topics `rq<ns>/startRequest` / `rr<ns>/startReply` (and `stop`), types
//   `std_srvs::srv::dds_::Trigger_Request_` / `..._Response_`, no header in the payload;
// - the request is written with its related sample identity's writer GUID set to the client's
//   reply reader (as rmw_fastrtps's `__rmw_send_request` does); its own sample identity
//   (writer GUID, sequence number), assigned by Fast DDS, is the request id;
// - a reply belongs to the call when its related sample identity carries that sequence number
//   and the request writer's or the reply reader's GUID (what rmw_fastrtps's client accepts).
//
// It reads the latched state topic `rt<ns>/state` (`catenary_msgs/msg/EmulatorState`), waits
// for `armed`, calls start (again every 0.1 s while it is refused), calls start once more
// (refused while running), waits --run-s, calls stop, and prints one JSON object: every state
// seen, every call's response, and how many replies arrived that were not for the call.
//
// DDS stays on the loopback interface: the built-in transports are off and the one UDPv4
// transport is restricted to 127.0.0.1.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "loopback_participant.hpp"
#include "ros2_typesPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SampleIdentity;
using eprosima::fastrtps::rtps::WriteParams;
using Clock = std::chrono::steady_clock;

namespace {

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Call {
    std::string service;
    bool answered = false;
    bool success = false;
    std::string message;
    double latency_ms = 0.0;

    std::string json() const {
        std::ostringstream o;
        o << "{\"service\": " << json_string(service) << ", \"success\": "
          << (answered ? (success ? "true" : "false") : "null")
          << ", \"message\": " << json_string(answered ? message : "no response")
          << ", \"latency_ms\": ";
        if (answered) {
            o << latency_ms;
        } else {
            o << "null";
        }
        o << "}";
        return o.str();
    }
};

// A std_srvs/srv/Trigger client of one service, rmw_fastrtps style.
struct Service {
    std::string name;
    DataWriter* writer = nullptr;
    DataReader* reader = nullptr;
    int foreign_replies = 0;

    bool matched() const {
        PublicationMatchedStatus pub;
        SubscriptionMatchedStatus sub;
        writer->get_publication_matched_status(pub);
        reader->get_subscription_matched_status(sub);
        return pub.current_count > 0 && sub.current_count > 0;
    }

    Call call(double timeout_s) {
        Call c;
        c.service = name;
        std_srvs::srv::dds_::Trigger_Request_ request;
        request.structure_needs_at_least_one_member(0);
        WriteParams params;
        SampleIdentity related;
        related.writer_guid(reader->guid());
        params.related_sample_identity(related);
        const auto sent = Clock::now();
        if (!writer->write(&request, params)) {
            c.message = "write failed";
            return c;
        }
        const SampleIdentity id = params.sample_identity();
        while (seconds_since(sent) < timeout_s) {
            std_srvs::srv::dds_::Trigger_Response_ reply;
            SampleInfo info;
            while (reader->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) {
                if (!info.valid_data) {
                    continue;
                }
                const auto& rel = info.related_sample_identity;
                const bool ours = rel.sequence_number() == id.sequence_number() &&
                                  (rel.writer_guid() == id.writer_guid() ||
                                   rel.writer_guid() == reader->guid());
                if (!ours) {
                    ++foreign_replies;
                    continue;
                }
                c.answered = true;
                c.success = reply.success();
                c.message = reply.message();
                c.latency_ms = 1e3 * seconds_since(sent);
                return c;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return c;
    }
};

struct State {
    unsigned long long cycle;
    std::string state;
    std::string reason;
};

struct Args {
    std::string ns = "/catenary";
    int domain = 0;
    double run_s = 1.0;
    double timeout_s = 120.0;
};

Args parse(int argc, char** argv) {
    Args a;
    parse_options(argc, argv, [&](const std::string& k, const char* v) {
        if (k == "--namespace") {
            a.ns = v;
        } else if (k == "--domain") {
            a.domain = std::atoi(v);
        } else if (k == "--run-s") {
            a.run_s = std::atof(v);
        } else if (k == "--timeout-s") {
            a.timeout_s = std::atof(v);
        } else {
            return false;
        }
        return true;
    });
    a.ns = trimmed_namespace(a.ns);
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);

    DomainParticipant* dp = loopback_participant(a.domain, "catenary_fastdds_operator");
    TypeSupport request_type(new std_srvs::srv::dds_::Trigger_Request_PubSubType());
    TypeSupport reply_type(new std_srvs::srv::dds_::Trigger_Response_PubSubType());
    TypeSupport state_type(new catenary_msgs::msg::dds_::EmulatorState_PubSubType());
    request_type.register_type(dp);
    reply_type.register_type(dp);
    state_type.register_type(dp);
    Publisher* pub = dp->create_publisher(PUBLISHER_QOS_DEFAULT);
    Subscriber* sub = dp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);

    DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = VOLATILE_DURABILITY_QOS;
    wq.history().kind = KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 10;
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = VOLATILE_DURABILITY_QOS;
    rq.history().kind = KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 10;

    auto service = [&](const std::string& name) {
        Service s;
        s.name = name;
        const std::string base = a.ns + "/" + name;
        Topic* tq = dp->create_topic("rq" + base + "Request", request_type.get_type_name(),
                                     TOPIC_QOS_DEFAULT);
        Topic* tr = dp->create_topic("rr" + base + "Reply", reply_type.get_type_name(),
                                     TOPIC_QOS_DEFAULT);
        s.writer = pub->create_datawriter(tq, wq);
        s.reader = sub->create_datareader(tr, rq);
        return s;
    };
    Service start = service("start");
    Service stop = service("stop");

    DataReaderQos lq = DATAREADER_QOS_DEFAULT;
    lq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    lq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    lq.history().kind = KEEP_LAST_HISTORY_QOS;
    lq.history().depth = 1;
    Topic* ts = dp->create_topic("rt" + a.ns + "/state", state_type.get_type_name(),
                                 TOPIC_QOS_DEFAULT);
    DataReader* states_reader = sub->create_datareader(ts, lq);
    if (start.writer == nullptr || start.reader == nullptr || stop.writer == nullptr ||
        stop.reader == nullptr || states_reader == nullptr) {
        std::fprintf(stderr, "cannot create the endpoints\n");
        return 2;
    }

    std::vector<State> states;
    auto read_states = [&]() {
        catenary_msgs::msg::dds_::EmulatorState_ s;
        SampleInfo info;
        while (states_reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
            if (info.valid_data) {
                states.push_back({static_cast<unsigned long long>(s.cycle()), s.state(),
                                  s.reason()});
            }
        }
    };
    auto print = [&](const std::vector<Call>& calls, int attempts, const char* error) {
        std::ostringstream o;
        o << "{\"peer\": \"fastdds\", \"states\": [";
        for (size_t i = 0; i < states.size(); ++i) {
            o << (i ? ", " : "") << "{\"cycle\": " << states[i].cycle
              << ", \"state\": " << json_string(states[i].state)
              << ", \"reason\": " << json_string(states[i].reason) << "}";
        }
        o << "], \"calls\": [";
        for (size_t i = 0; i < calls.size(); ++i) {
            o << (i ? ", " : "") << calls[i].json();
        }
        o << "], \"start_attempts\": " << attempts
          << ", \"foreign_replies\": " << start.foreign_replies + stop.foreign_replies;
        if (error != nullptr) {
            o << ", \"error\": " << json_string(error);
        }
        o << "}";
        std::printf("%s\n", o.str().c_str());
        std::fflush(stdout);
    };

    const auto t0 = Clock::now();
    std::vector<Call> calls;
    while (!(!states.empty() && states.back().state == "armed" && start.matched() &&
             stop.matched())) {
        if (seconds_since(t0) > a.timeout_s) {
            print(calls, 0,
                  "the emulator was not seen armed (with its services) before the timeout");
            return 2;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        read_states();
    }
    // A start is refused until the arm time has passed and every rig has answered: retry.
    Call first = start.call(5.0);
    int attempts = 1;
    while (first.answered && !first.success && seconds_since(t0) < a.timeout_s) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        first = start.call(5.0);
        ++attempts;
    }
    calls.push_back(first);
    calls.push_back(start.call(5.0));
    const auto run_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(a.run_s));
    while (Clock::now() < run_end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        read_states();
    }
    calls.push_back(stop.call(5.0));
    const auto settle_end = Clock::now() + std::chrono::seconds(1);
    while (Clock::now() < settle_end && !(!states.empty() && states.back().state == "stopped")) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        read_states();
    }
    print(calls, attempts, nullptr);
    dp->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(dp);
    return 0;
}

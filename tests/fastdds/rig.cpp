// A ROS 2 test rig played by eProsima Fast DDS (Debian's libfastrtps 2.9), not by our code:
// the C++ counterpart of tests/python/ros2_rig.py. It speaks catenary's ROS 2 topics as plain
// DDS (`rt<ns>/pantograph_<i>/command` → `.../measurement`, types
// `catenary_msgs::msg::dds_::RigCommand_` / `RigMeasurement_` from ros2_types.idl), with ROS
// 2's sensor-data QoS (best effort, volatile, keep last 5). For every command it answers with
// one measurement of a lumped pantograph head (mass, damper, uplift force) pressed against the
// commanded contact-wire height through a contact spring (the same model as the Python rig).
//
// Prints `{"ready": true, ...}` once its endpoints exist, one JSON object of counters per
// channel when the commands have stopped for --idle-exit-s, and exits 0; exits 2 when no
// command came before --startup-timeout-s.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

#include "loopback_participant.hpp"
#include "ros2_typesPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using catenary_msgs::msg::dds_::RigCommand_;
using catenary_msgs::msg::dds_::RigMeasurement_;
using Clock = std::chrono::steady_clock;

namespace {

constexpr uint32_t VALID = 1;
constexpr uint32_t CW_HEIGHT = 1;
constexpr uint32_t CONTACT_FORCE = 2;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

uint64_t monotonic_ns() {
    return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     Clock::now().time_since_epoch())
                                     .count());
}

// m x'' = F0 - c x' - F_c, F_c = k_c max(0, x - wire); as tests/python/ros2_rig.py.
struct Head {
    static constexpr double MASS_KG = 8.0;
    static constexpr double DAMPING_NS_PER_M = 60.0;
    static constexpr double UPLIFT_N = 120.0;
    static constexpr double CONTACT_N_PER_M = 50000.0;
    bool started = false;
    double x = 0.0, x_static = 0.0, v = 0.0;
    bool have_wire = false;
    double wire = 0.0, wire_v = 0.0;

    // Advances dt_s under the command; fills the measurement's physical fields.
    void step(const RigCommand_& cmd, double dt_s, RigMeasurement_& m) {
        const bool force_mode = cmd.mode() == CONTACT_FORCE;
        double w;
        if (force_mode) {
            if (!started) {
                x = 0.0;
            }
            w = x;
        } else {
            w = cmd.cw_height_m();
            if (!started) {
                x = w + UPLIFT_N / CONTACT_N_PER_M;
            }
        }
        if (!started) {
            x_static = x;
            started = true;
        }
        const double prev = have_wire ? wire : w;
        const int n = std::max(1, static_cast<int>(std::ceil(dt_s / 2e-4)));
        const double h = dt_s / n;
        for (int k = 0; k < n; ++k) {
            const double wk = prev + (w - prev) * (k + 1) / n;
            const double fc =
                force_mode ? cmd.contact_force_n() : CONTACT_N_PER_M * std::max(0.0, x - wk);
            const double acc = (UPLIFT_N - DAMPING_NS_PER_M * v - fc) / MASS_KG;
            v += acc * h;
            x += v * h;
        }
        const double fc =
            force_mode ? cmd.contact_force_n() : CONTACT_N_PER_M * std::max(0.0, x - w);
        const double new_wire_v = have_wire ? (w - prev) / dt_s : 0.0;
        const double wire_acc = have_wire ? (new_wire_v - wire_v) / dt_s : 0.0;
        wire_v = new_wire_v;
        wire = w;
        have_wire = true;
        m.head_displacement_m(x - x_static);
        m.head_velocity_mps(v);
        m.contact_force_n(fc);
        m.actuator_position_m(w);
        m.actuator_acceleration_mps2(wire_acc);
    }
};

struct Channel {
    uint32_t index = 0;
    DataReader* reader = nullptr;
    DataWriter* writer = nullptr;
    Head head;
    uint64_t seq = 0;
    bool have_last = false;
    uint64_t last_cmd_seq = 0;
    uint64_t commands = 0, measurements = 0, gaps = 0, lost = 0, late = 0, bad = 0;
    uint64_t first_seq = 0, last_seq = 0;

    int serve(double dt_s) {
        int served = 0;
        RigCommand_ cmd;
        SampleInfo info;
        while (reader->take_next_sample(&cmd, &info) == ReturnCode_t::RETCODE_OK) {
            if (!info.valid_data) {
                continue;
            }
            ++served;
            if (commands++ == 0) {
                first_seq = cmd.seq();
            }
            if (have_last) {
                if (cmd.seq() <= last_cmd_seq) {
                    ++late;
                    continue;
                }
                if (cmd.seq() > last_cmd_seq + 1) {
                    ++gaps;
                    lost += cmd.seq() - last_cmd_seq - 1;
                }
            }
            have_last = true;
            last_cmd_seq = cmd.seq();
            last_seq = cmd.seq();
            const bool finite = std::isfinite(cmd.cw_height_m()) &&
                                std::isfinite(cmd.cw_velocity_mps()) &&
                                std::isfinite(cmd.contact_force_n());
            if (!finite || (cmd.mode() != CW_HEIGHT && cmd.mode() != CONTACT_FORCE)) {
                ++bad;
                continue;
            }
            RigMeasurement_ m;
            head.step(cmd, dt_s, m);
            m.seq(++seq);
            m.timestamp_ns(monotonic_ns());
            m.status(VALID);
            m.pantograph(index);
            writer->write(&m);
            ++measurements;
        }
        return served;
    }

    void print() const {
        std::printf("{\"channel\": %u, \"commands\": %llu, \"measurements\": %llu, \"gaps\": %llu, "
                    "\"lost\": %llu, \"duplicates_or_late\": %llu, \"bad\": %llu, "
                    "\"first_seq\": %llu, \"last_seq\": %llu}\n",
                    index, (unsigned long long)commands, (unsigned long long)measurements,
                    (unsigned long long)gaps, (unsigned long long)lost,
                    (unsigned long long)late, (unsigned long long)bad,
                    (unsigned long long)first_seq, (unsigned long long)last_seq);
    }
};

struct Args {
    std::string ns = "/catenary";
    int channels = 1;
    int domain = 0;
    double dt_s = 1e-3;
    double startup_timeout_s = 20.0;
    double idle_exit_s = 1.0;
    double max_s = 120.0;
};

Args parse(int argc, char** argv) {
    Args a;
    parse_options(argc, argv, [&](const std::string& k, const char* v) {
        if (k == "--namespace") {
            a.ns = v;
        } else if (k == "--channels") {
            a.channels = std::atoi(v);
        } else if (k == "--domain") {
            a.domain = std::atoi(v);
        } else if (k == "--dt-s") {
            a.dt_s = std::atof(v);
        } else if (k == "--startup-timeout-s") {
            a.startup_timeout_s = std::atof(v);
        } else if (k == "--idle-exit-s") {
            a.idle_exit_s = std::atof(v);
        } else if (k == "--max-s") {
            a.max_s = std::atof(v);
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
    DomainParticipant* dp = loopback_participant(a.domain, "catenary_fastdds_rig");
    TypeSupport command_type(new catenary_msgs::msg::dds_::RigCommand_PubSubType());
    TypeSupport measurement_type(new catenary_msgs::msg::dds_::RigMeasurement_PubSubType());
    command_type.register_type(dp);
    measurement_type.register_type(dp);
    Publisher* pub = dp->create_publisher(PUBLISHER_QOS_DEFAULT);
    Subscriber* sub = dp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    // ROS 2's sensor-data profile.
    DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    wq.durability().kind = VOLATILE_DURABILITY_QOS;
    wq.history().kind = KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 5;
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    rq.durability().kind = VOLATILE_DURABILITY_QOS;
    rq.history().kind = KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 5;

    std::vector<Channel> channels(static_cast<size_t>(std::max(1, a.channels)));
    for (size_t i = 0; i < channels.size(); ++i) {
        const std::string base = "rt" + a.ns + "/pantograph_" + std::to_string(i);
        Topic* tc = dp->create_topic(base + "/command", command_type.get_type_name(),
                                     TOPIC_QOS_DEFAULT);
        Topic* tm = dp->create_topic(base + "/measurement", measurement_type.get_type_name(),
                                     TOPIC_QOS_DEFAULT);
        channels[i].index = static_cast<uint32_t>(i);
        channels[i].reader = sub->create_datareader(tc, rq);
        channels[i].writer = pub->create_datawriter(tm, wq);
        if (channels[i].reader == nullptr || channels[i].writer == nullptr) {
            std::fprintf(stderr, "cannot create the endpoints of channel %zu\n", i);
            return 2;
        }
    }
    std::printf("{\"ready\": true, \"peer\": \"fastdds\"}\n");
    std::fflush(stdout);

    const auto start = Clock::now();
    bool any = false;
    auto last = start;
    while (true) {
        int served = 0;
        for (auto& ch : channels) {
            served += ch.serve(a.dt_s);
        }
        if (served > 0) {
            any = true;
            last = Clock::now();
        } else {
            // Lock-step peers wait for the answer: poll often, without burning a core.
            std::this_thread::sleep_for(std::chrono::microseconds(20));
        }
        if (!any && seconds_since(start) > a.startup_timeout_s) {
            std::printf("{\"error\": \"no command before the startup timeout\"}\n");
            std::fflush(stdout);
            return 2;
        }
        if (any && seconds_since(last) > a.idle_exit_s) {
            break;
        }
        if (seconds_since(start) > a.max_s) {
            break;
        }
    }
    for (const auto& ch : channels) {
        ch.print();
    }
    std::fflush(stdout);
    dp->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(dp);
    return 0;
}

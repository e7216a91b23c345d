// What the Fast DDS peers share: a participant confined to the loopback interface (the
// built-in transports, UDPv4 on every interface and shared memory, are off; the one UDPv4
// transport is restricted to 127.0.0.1, for discovery and data alike), and their command line.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

// The participant, or exit 2 with a message.
inline eprosima::fastdds::dds::DomainParticipant* loopback_participant(int domain,
                                                                       const char* name) {
    using namespace eprosima::fastdds::dds;
    DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
    qos.name(name);
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    DomainParticipant* dp =
        DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (dp == nullptr) {
        std::fprintf(stderr, "%s: cannot create the DDS participant\n", name);
        std::exit(2);
    }
    return dp;
}

// Calls `take(key, value)` for every `--key value` pair of the command line; exits 2 on an
// option `take` does not know (it returns false) or a key without a value.
template <typename Take>
void parse_options(int argc, char** argv, Take take) {
    for (int i = 1; i < argc; i += 2) {
        const std::string key = argv[i];
        if (i + 1 >= argc || !take(key, argv[i + 1])) {
            std::fprintf(stderr, "unknown option or missing value: %s\n", key.c_str());
            std::exit(2);
        }
    }
}

// A ROS namespace without its trailing slashes (`/lab/` → `/lab`).
inline std::string trimmed_namespace(std::string ns) {
    while (!ns.empty() && ns.back() == '/') {
        ns.pop_back();
    }
    return ns;
}

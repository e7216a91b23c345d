// A Fast DDS participant confined to the loopback interface: the built-in transports (UDPv4
// on every interface and shared memory) are off, and the one UDPv4 transport is restricted to
// 127.0.0.1, for discovery and data alike.
#pragma once

#include <memory>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

inline eprosima::fastdds::dds::DomainParticipant* loopback_participant(int domain,
                                                                       const char* name) {
    using namespace eprosima::fastdds::dds;
    DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
    qos.name(name);
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    return DomainParticipantFactory::get_instance()->create_participant(domain, qos);
}

<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS on loopback only, for the tests' plain Cyclone DDS reader (test_robot_node.py),
  which checks that the robot node's traffic is standard ROS 2 on the wire.

  Every packet stays on the interface "lo": no multicast, and discovery asks the unicast
  peer 127.0.0.1 only.  With ParticipantIndex "auto" each participant on this host takes
  its own unicast port, up to MaxAutoParticipantIndex + 1 of them.  A ROS 2 node on the same
  host (Fast DDS with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and this reader find each other.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

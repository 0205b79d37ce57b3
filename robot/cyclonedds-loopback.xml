<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for midca's ROS 2 transport: loopback only.

  midca.robot.transport points CYCLONEDDS_URI at this file (unless CYCLONEDDS_URI is already
  set) before it creates its first DomainParticipant.  Every packet stays on the interface "lo":
  no multicast, and discovery asks the unicast peer 127.0.0.1 only.  With ParticipantIndex
  "auto" each participant on this host takes its own unicast port, so up to
  MaxAutoParticipantIndex + 1 participants find one another.  A ROS 2 Jazzy node on the same
  host reaches these participants with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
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

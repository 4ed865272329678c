<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration: loopback only (docs/ros2-wire.md, "Loopback only").
     Every omav test and tool that starts DDS sets CYCLONEDDS_URI=file://<this file>
     (drivers/dds/dds_loopback.hpp). Only the interface "lo" is used; multicast is off (lo is
     not multicast-capable, and AllowMulticast=false says so explicitly), so discovery is
     unicast SPDP to the peer 127.0.0.1, probing the ports of participant indices 0..
     MaxAutoParticipantIndex. A ROS 2 machine that should see omav over a real network uses
     its own configuration instead (docs/ros2-wire.md). -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
      <MulticastTimeToLive>0</MulticastTimeToLive>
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

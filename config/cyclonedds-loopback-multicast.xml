<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on the loopback interface with multicast: each sample goes out once for every
     reader process instead of once per process (docs/faults.md, "Ten subscribers of every
     topic"). Loopback has no MULTICAST flag by default; as root:
       ip link set lo multicast on && ip route add 239.255.0.0/16 dev lo
       CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback-multicast.xml wbe serve ...
     and `ip link set lo multicast off; ip route del 239.255.0.0/16 dev lo` to undo. The tests
     and the demo use config/cyclonedds-loopback.xml (unicast), which needs no change to the
     machine. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

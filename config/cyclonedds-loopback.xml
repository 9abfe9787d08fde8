<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on the loopback interface only, for tests and the demo (docs/dds.md):
       CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml wbe serve ...
     Loopback has no multicast, so discovery goes by unicast to the participant indices on this
     machine; the default index cap lets only a few processes start, so it is raised here.
     Shared memory is off by default (and must stay off: its broker, iceoryx RouDi, is not
     installed, and participant creation would hang waiting for it). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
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
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

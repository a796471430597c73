<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration for afsd-cyclone-client (CYCLONEDDS_URI=file://.../cyclonedds-loopback.xml):
  the same reach as config/fastdds-profile.xml, this host only, over UDP on the loopback interface.
  Cyclone has no Fast DDS shared-memory transport, so UDP loopback is where the two meet; the
  loopback interface carries no multicast, so discovery is unicast to the RTPS ports of the
  participants on 127.0.0.1 (index 0 up to MaxAutoParticipantIndex).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile for afsd-feederd, afsd-monitor and afsd-cmd (config key dds.profile_file, tools'
  --profile-file). The programs look up the participant profile "afsd_participant"; the domain ID
  always comes from the config or the command line, not from here.

  This host only: shared memory between processes on this host, and UDPv4 on the loopback interface
  alone (interface whitelist 127.0.0.1; Fast DDS's builtin transports, which send and accept UDP on
  every interface, are off). No other host can discover the daemon or reach its command reader, so
  DDS Security is not needed here. To open the daemon to other hosts, use the profile with DDS
  Security instead (docs/dds-security.md). Where /dev/shm is missing or too small (some containers),
  delete the afsd_shm line from <userTransports> to run on loopback UDP alone.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>afsd_shm</transport_id>
        <type>SHM</type>
        <!-- 1 MiB per participant is far above what 50 Hz telemetry needs. -->
        <segment_size>1048576</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>afsd_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="afsd_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>afsd_shm</transport_id>
          <transport_id>afsd_udp_loopback</transport_id>
        </userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>

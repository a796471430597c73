<?xml version="1.0" encoding="UTF-8"?>
<!--
  DDS Security permissions for afsd-feeder (template; sign it with the permissions CA, see README.md).
  Three identities, matched by the subject of their identity certificate:
    afsd-feederd   the daemon: publishes telemetry, health, alarms and replies; reads commands
    afsd-operator  afsd-cmd or a planner allowed to steer the rig: sends commands, reads the rest
    afsd-monitor   a read-only monitor: reads everything, may not send commands
  The subject_name strings are RFC 2253 order (most specific first), as `openssl x509 -subject
  -nameopt RFC2253` prints them; they must match the certificates exactly.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="afsd-feederd">
      <subject_name>CN=afsd-feederd,O=AFSD rig,C=DE</subject_name>
      <validity><not_before>2026-01-01T00:00:00</not_before><not_after>2036-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
            <topic>afsd/drive_state</topic>
            <topic>afsd/setpoint</topic>
            <topic>afsd/prediction</topic>
            <topic>afsd/dem_result</topic>
            <topic>afsd/alarm</topic>
            <topic>afsd/loop_health</topic>
            <topic>afsd/drive_identity</topic>
            <topic>afsd/configuration</topic>
            <topic>afsd/command_reply</topic>
          </topics>
        </publish>
        <subscribe>
          <topics><topic>afsd/command</topic></topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
    <grant name="afsd-operator">
      <subject_name>CN=afsd-operator,O=AFSD rig,C=DE</subject_name>
      <validity><not_before>2026-01-01T00:00:00</not_before><not_after>2036-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics><topic>afsd/command</topic></topics>
        </publish>
        <subscribe>
          <topics><topic>afsd/*</topic></topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
    <grant name="afsd-monitor">
      <subject_name>CN=afsd-monitor,O=AFSD rig,C=DE</subject_name>
      <validity><not_before>2026-01-01T00:00:00</not_before><not_after>2036-01-01T00:00:00</not_after></validity>
      <!-- Read everything except the command channel, which stays between daemon and operators. -->
      <deny_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>afsd/command</topic><topic>afsd/command_reply</topic></topics>
        </subscribe>
      </deny_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>afsd/*</topic></topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>

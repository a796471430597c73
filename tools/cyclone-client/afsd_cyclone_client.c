// afsd-cyclone-client: the daemon seen and steered from Eclipse Cyclone DDS, another DDS
// implementation than the daemon's Fast DDS, on the types Cyclone's idlc generates from idl/ (C).
// It proves the wire types, topic names and QoS are plain DDS (docs/dds-interop.md).
//
//   afsd-cyclone-client --domain-id N [--samples K] [--command enable|disable] [--timeout-s S]
//
// Waits for K samples of afsd/setpoint and of afsd/drive_state (one line each on stdout), then sends
// the command on afsd/command and waits for its afsd/command_reply; after an accepted enable or
// disable it waits for a setpoint that shows it (enabled 1 or 0). Exit 0: all seen and the command
// accepted; 1: the command rejected; 2: bad arguments; 3: a timeout or a DDS error.
// Cyclone finds the daemon only over UDP (it has no Fast DDS shared memory): run it with
// CYCLONEDDS_URI pointing at tools/cyclone-client/cyclonedds-loopback.xml.
#include <dds/dds.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "command.h"
#include "drive.h"
#include "feeder.h"

// The daemon's QoS (dds/topics.cpp): the reader and writer here must be compatible with it.
static const int32_t kTelemetryDepth = 8;  // dds::reader_qos(kTelemetry)
static const int32_t kCommandDepth = 32;   // dds::kCommandHistoryDepth

typedef struct {
  long domain_id;
  int samples;
  const char* command;  // NULL: none
  double timeout_s;
} Options;

static int usage(const char* why) {
  fprintf(stderr,
          "afsd-cyclone-client: %s\n"
          "usage: afsd-cyclone-client --domain-id N [--samples K] [--command enable|disable] [--timeout-s S]\n",
          why);
  return 2;
}

static int parse(int argc, char** argv, Options* o) {
  o->domain_id = -1;
  o->samples = 3;
  o->command = NULL;
  o->timeout_s = 20.0;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 >= argc) return usage("every option takes a value");
    const char* v = argv[++i];
    char* end = NULL;
    if (strcmp(argv[i - 1], "--domain-id") == 0) {
      o->domain_id = strtol(v, &end, 10);
      if (*end != '\0' || o->domain_id < 0 || o->domain_id > 232) return usage("--domain-id: 0..232");
    } else if (strcmp(argv[i - 1], "--samples") == 0) {
      o->samples = (int)strtol(v, &end, 10);
      if (*end != '\0' || o->samples < 1 || o->samples > 1000) return usage("--samples: 1..1000");
    } else if (strcmp(argv[i - 1], "--command") == 0) {
      if (strcmp(v, "enable") != 0 && strcmp(v, "disable") != 0) return usage("--command: enable or disable");
      o->command = v;
    } else if (strcmp(argv[i - 1], "--timeout-s") == 0) {
      o->timeout_s = strtod(v, &end);
      if (*end != '\0' || !(o->timeout_s > 0.0 && o->timeout_s <= 600.0)) return usage("--timeout-s: (0, 600]");
    } else {
      return usage(argv[i - 1]);
    }
  }
  return o->domain_id < 0 ? usage("--domain-id is required") : 0;
}

static dds_qos_t* qos(dds_reliability_kind_t reliability, dds_durability_kind_t durability, int32_t depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliability, DDS_SECS(1));
  dds_qset_durability(q, durability);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

static dds_entity_t reader(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* name,
                           dds_qos_t* q) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "afsd-cyclone-client: topic %s: %s\n", name, dds_strretcode(topic));
    exit(3);
  }
  const dds_entity_t r = dds_create_reader(participant, topic, q, NULL);
  dds_delete_qos(q);
  if (r < 0) {
    fprintf(stderr, "afsd-cyclone-client: reader %s: %s\n", name, dds_strretcode(r));
    exit(3);
  }
  return r;
}

// One sample of `r` into `sample`, if there is one.
static bool take_one(dds_entity_t r, void* sample) {
  void* samples[1] = {sample};
  dds_sample_info_t info;
  return dds_take(r, samples, &info, 1, 1) == 1 && info.valid_data;
}

int main(int argc, char** argv) {
  Options o;
  const int bad = parse(argc, argv, &o);
  if (bad != 0) return bad;
  setvbuf(stdout, NULL, _IOLBF, 0);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)o.domain_id, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "afsd-cyclone-client: participant: %s\n", dds_strretcode(participant));
    return 3;
  }
  const dds_entity_t setpoints = reader(participant, &afsd_msg_FeederSetpoint_desc, "afsd/setpoint",
                                        qos(DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, kTelemetryDepth));
  const dds_entity_t drives = reader(participant, &afsd_msg_DriveState_desc, "afsd/drive_state",
                                     qos(DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, kTelemetryDepth));
  const dds_entity_t replies = reader(participant, &afsd_msg_CommandReply_desc, "afsd/command_reply",
                                      qos(DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, kCommandDepth));
  const dds_entity_t command_topic =
      dds_create_topic(participant, &afsd_msg_FeederCommand_desc, "afsd/command", NULL, NULL);
  dds_qos_t* wq = qos(DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, kCommandDepth);
  const dds_entity_t commands =
      command_topic < 0 ? command_topic : dds_create_writer(participant, command_topic, wq, NULL);
  dds_delete_qos(wq);
  if (commands < 0) {
    fprintf(stderr, "afsd-cyclone-client: command writer: %s\n", dds_strretcode(commands));
    return 3;
  }
  dds_set_status_mask(commands, DDS_PUBLICATION_MATCHED_STATUS);

  const dds_time_t deadline = dds_time() + (dds_duration_t)(o.timeout_s * 1e9);
  int setpoint_count = 0, drive_count = 0;
  afsd_msg_FeederSetpoint sp;
  afsd_msg_DriveState ds;
  afsd_msg_CommandReply reply;
  afsd_msg_FeederCommand cmd;
  memset(&cmd, 0, sizeof cmd);
  bool sent = false, answered = false, accepted = false;
  const bool want_enabled = o.command != NULL && strcmp(o.command, "enable") == 0;
  snprintf(cmd.sender, sizeof cmd.sender, "afsd-cyclone-client:%ld", (long)getpid());
  cmd.command_id = 1;

  while (dds_time() < deadline) {
    while (take_one(setpoints, &sp)) {
      ++setpoint_count;
      printf("setpoint cycle=%llu enabled=%d omega_cmd_rpm=%.3f u_cmd_mm_s=%.3f gap_mm=%.3f clamp_reason=%d\n",
             (unsigned long long)sp.cycle, sp.enabled ? 1 : 0, sp.omega_cmd_rpm, sp.u_cmd_mm_s, sp.gap_mm,
             (int)sp.clamp_reason);
      if (answered && accepted && sp.enabled == want_enabled) {
        printf("state enabled=%d\n", sp.enabled ? 1 : 0);
        dds_delete(participant);
        return 0;
      }
    }
    while (take_one(drives, &ds)) {
      ++drive_count;
      printf("drive_state node_id=%u role=%d cia402_state=%d velocity_rpm=%.3f heartbeat_ok=%d\n", (unsigned)ds.node_id,
             (int)ds.role, (int)ds.cia402_state, ds.velocity_rpm, ds.heartbeat_ok ? 1 : 0);
    }
    const bool seen = setpoint_count >= o.samples && drive_count >= o.samples;
    if (seen && o.command == NULL) {
      dds_delete(participant);
      return 0;
    }
    if (seen && !sent) {
      dds_publication_matched_status_t matched;
      if (dds_get_publication_matched_status(commands, &matched) == DDS_RETCODE_OK && matched.current_count > 0) {
        cmd.kind = want_enabled ? afsd_msg_COMMAND_ENABLE : afsd_msg_COMMAND_DISABLE;
        cmd.target_mode = afsd_msg_TARGET_NONE;
        cmd.time_unix_ns = (uint64_t)dds_time();
        const dds_return_t rc = dds_write(commands, &cmd);
        if (rc != DDS_RETCODE_OK) {
          fprintf(stderr, "afsd-cyclone-client: write: %s\n", dds_strretcode(rc));
          break;
        }
        sent = true;
        printf("command %s id=%llu sender=%s\n", o.command, (unsigned long long)cmd.command_id, cmd.sender);
      }
    }
    while (sent && !answered && take_one(replies, &reply)) {
      if (reply.command_id != cmd.command_id || strcmp(reply.sender, cmd.sender) != 0) continue;  // another's
      answered = true;
      accepted = reply.accepted;
      printf("reply id=%llu accepted=%d field=%s reason=%s\n", (unsigned long long)reply.command_id,
             reply.accepted ? 1 : 0, reply.field, reply.reason);
      if (!accepted) {
        dds_delete(participant);
        return 1;
      }
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  fprintf(stderr, "afsd-cyclone-client: timed out: %d setpoints, %d drive states, command %s, reply %s\n",
          setpoint_count, drive_count, sent ? "sent" : "not sent", answered ? "received" : "not received");
  dds_delete(participant);
  return 3;
}

#!/usr/bin/env bash
# Soak: afsd-feederd on its in-process simulated drives (can.interface: sim, README's first command)
# for DURATION_S under random valid operator commands (afsd-cmd), U profiles with stops, forced jams
# (the operator tells a wider gap than the rig has, as tests/daemon/test_daemon_closed_loop.cpp does),
# drive faults, lost heartbeats both ways (the simulated drives' fault socket) and DEM points
# (dem.mode thread on the reduced case of tests/support/dem_config.hpp), observed over DDS with
# afsd-monitor --json. Every kind of disturbance comes once in the first rounds, then at random.
#
# Checks (exit 1 when one fails; each prints its figures):
#   rss       RSS sampled every RSS_EVERY_S: after a warm-up (the first 20 % of the run, at least 20 s)
#             the median of the last 10 % of the samples is at most 4 MiB above the median of the
#             first 10 % after the warm-up (the least-squares slope is printed too); samples taken
#             while the DEM thread settles a new powder's bed are left out (that bed's working set is
#             in use, not leaked: a finer powder has more particles) and its peak is printed. Settling
#             takes minutes, so a run shorter than 10 minutes changes only among powders whose bed is
#             already in the DEM cache
#   overruns  the host-steal rule of tests/support/deadline_skip.hpp, per 10 s window of
#             loop_health: a miss needs the loop to lose most of a period, so S seconds the hypervisor
#             stole excuse up to S / period overruns. S is /proc/stat's steal plus the time the CPUs
#             were away as probes see it (one per CPU, pinned, SCHED_FIFO one below the loop, waking
#             every PROBE_PERIOD_S, a quarter of the loop's period): a wake later than PROBE_LATE_S by
#             L says the CPU was away for at most L plus one probe period (the probe fell due within
#             the first probe period of the stall); those spans, merged across CPUs so one stall of
#             the whole VM counts once, are S. Some VMs report no steal at all though their vCPUs are
#             taken away for milliseconds, which the probes see as the loop does. The probes sit below
#             the loop, so a loop that computed through its period would delay its CPU's probe as a
#             stall would: the rule judges the host, the loop's own cycle times are loop_health's.
#             Enforced when the loop runs
#             SCHED_FIFO (as root), reported otherwise; a window in which other programs' threads ran
#             at SCHED_FIFO/RR too (sampled from /proc) is reported, not judged
#   alarms    every alarm seen on afsd/alarm is accounted for by what the soak did (its code belongs
#             to a disturbance in progress, a command the daemon rejected, the DEM, or it is the
#             clearing of an alarm raised before), and no alarm_id is missing on DDS
#   jams      every jam detected (0xA001) is cleared (0xA002) or ends in a safe stop (0xA003, 0xA013)
#   omega     the commanded ω never above the boundary the daemon enforced in that cycle
#             (setpoint omega_limit_rpm, and control.omega_max_rpm), outside the clearing manoeuvre
#   exit      SIGTERM at the end stops the daemon in sequence (exit 0)
#   event log (hook) every alarm in the daemon's event log, once that log exists: see check_event_log
#
# Usage: bench/soak.sh [DURATION_S, default 1800] [build dir, default build]
# env: SEED (random), WORK (temp dir; keeps config, logs, monitor.jsonl, rss.csv, actions.jsonl),
#      DEM_CACHE (settled beds; default WORK/dem-cache, starting from a copy of build/test-dem-cache,
#      which ctest's dem_settled_bed fills; a bed missing there the DEM thread settles first, minutes),
#      RSS_EVERY_S=2, PROBE_PERIOD_S=(loop period / 4), PROBE_LATE_S=0.0005 (probe-cpuN.txt in WORK:
#      each late wake, time and lateness)
# Run as root for SCHED_FIFO and locked memory, as under the shipped systemd unit.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DURATION_S=${1:-1800}
BUILD=$(cd "${2:-$ROOT/build}" && pwd)
for tool in afsd-feederd afsd-cmd afsd-monitor afsd-model; do
  [ -x "$BUILD/bin/$tool" ] || { echo "no $BUILD/bin/$tool: build first" >&2; exit 1; }
done
WORK=${WORK:-$(mktemp -d /tmp/afsd-soak.XXXXXX)}
DEM_CACHE=${DEM_CACHE:-}
if [ -z "$DEM_CACHE" ]; then
  # A copy: beds the soak settles for other powders stay out of the tests' cache.
  DEM_CACHE=$WORK/dem-cache
  mkdir -p "$DEM_CACHE"
  [ -d "$BUILD/test-dem-cache" ] && cp -r "$BUILD/test-dem-cache/." "$DEM_CACHE/"
fi
exec python3 - "$ROOT" "$BUILD" "$DURATION_S" "$WORK" "$DEM_CACHE" "${SEED:-$RANDOM}" "${RSS_EVERY_S:-2}" <<'PY'
import atexit, glob, json, os, random, re, shutil, signal, socket, statistics, subprocess, sys, threading, time

root, build, duration_s, work, dem_cache, seed, rss_every_s = sys.argv[1:8]
duration_s, seed, rss_every_s = float(duration_s), int(seed), float(rss_every_s)
bin_dir = os.path.join(build, "bin")
rng = random.Random(seed)
os.makedirs(work, exist_ok=True)

# ---- the config: the shipped one, a domain of its own, the fault socket, the reduced DEM case ----
shutil.copytree(os.path.join(root, "config", "powders"), os.path.join(work, "powders"), dirs_exist_ok=True)
shutil.copy(os.path.join(root, "config", "fastdds-profile.xml"), work)
text = open(os.path.join(root, "config", "afsd-feeder.yaml")).read()
domain = 200 + os.getpid() % 30  # not from the seed: two soaks at once must not hear each other
sim_socket = os.path.join(work, "sim.sock")

def replace(old, new):
    global text
    if old not in text:
        sys.exit(f"soak: the shipped config has no '{old.strip()}'")
    text = text.replace(old, new, 1)

replace("  domain_id: 0 ", f"  domain_id: {domain} ")
replace("simulation:\n", f"simulation:\n  control_socket: {sim_socket}\n")
text = text[: text.index("\ndem:\n") + 1] + (
    "dem:\n  mode: thread\n  blade_turns: 1\n  fill_height_mm: 9\n  duration_s: 0.03\n  transient_s: 0.01\n"
    "  until_steady: false\n  steady_window_s: 0.005\n  screw_bottom_above_outlet_mm: 4\n  threads: 1\n"
    f"  cache_dir: {dem_cache}\n")
config = os.path.join(work, "afsd-feeder.yaml")
open(config, "w").write(text)

def key(name):
    return float(re.search(rf"^\s*{name}:\s*([0-9.]+)", text, re.M).group(1))

omega_max, u_max, real_gap = key("omega_max_rpm"), key("u_max_mm_s"), key("gap_mm")
powders = sorted(p[:-5] for p in os.listdir(os.path.join(work, "powders")) if p.endswith(".yaml"))
powder_now = re.search(r"^powder:\s*(\S+)", text, re.M).group(1)
settled = {m.group(1) for f in os.listdir(dem_cache) if (m := re.match(r"feeder-bed-(.+)-v\d+-[0-9a-f]+\.ckpt$", f))}
powder_choices = powders if duration_s >= 600 else [p for p in powders if p in settled] or [powder_now]

# ---- the daemon, the monitor, the RSS and steal sampler ----
state_dir = os.path.join(work, "state")
os.makedirs(state_dir, exist_ok=True)
env = dict(os.environ, STATE_DIRECTORY=state_dir)
daemon_err = os.path.join(work, "daemon.err")
daemon = subprocess.Popen([f"{bin_dir}/afsd-feederd", "--config", config], env=env,
                          stdout=open(os.path.join(work, "daemon.out"), "w"), stderr=open(daemon_err, "w"))
t_start = time.time()
while "] ready:" not in open(daemon_err).read():
    if daemon.poll() is not None or time.time() - t_start > 60:
        sys.exit("soak: the daemon did not get ready:\n" + open(daemon_err).read())
    time.sleep(0.1)
monitor_path = os.path.join(work, "monitor.jsonl")
monitor = None
# The host's own delays, per CPU: /proc/stat's steal stays 0 on some VMs (this one: 0 all run, while
# a bare SCHED_FIFO thread woke 2-5 ms late a few times a second under load, as the loop did). A
# probe per CPU, pinned there at one priority below the loop, wakes every PROBE_PERIOD_S and notes
# each wake later than PROBE_LATE_S: what it lost is time that CPU was not given to a real-time
# thread, which /proc/stat would show as steal. It wakes four times per loop period, so a stall that
# costs the loop a deadline shows as nearly its whole length, not anything from 0 to it.
probe_code = r"""
import os, sys, time
cpu, priority, period_s, late_s, path = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
os.sched_setaffinity(0, {cpu})
os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
out = open(path, "w", buffering=1)
due = time.monotonic()
while True:
    due += period_s
    wait = due - time.monotonic()
    if wait > 0:
        time.sleep(wait)
    late = time.monotonic() - due
    if late > late_s:
        out.write(f"{time.time():.6f} {late:.6f}\n")
    if late > max(period_s, late_s):
        due = time.monotonic()
"""
loop_priority = int(key("rt_priority"))
period_s = 1.0 / key("loop_rate_hz")
probe_late_s = float(os.environ.get("PROBE_LATE_S", "0.0005"))
probe_period_s = float(os.environ.get("PROBE_PERIOD_S", period_s / 4))
probes = []  # (cpu, process, file)
if os.geteuid() == 0:
    for cpu in sorted(os.sched_getaffinity(0)):
        path = os.path.join(work, f"probe-cpu{cpu}.txt")
        probes.append((cpu, subprocess.Popen([sys.executable, "-c", probe_code, str(cpu), str(loop_priority - 1),
                                              str(probe_period_s), str(probe_late_s), path]), path))
def probe_lost_s(t0, t1):
    """How long the CPUs were away between t0 and t1 at most: each late wake at t, late by L, bounds a
    stall to [t - L - probe period, t]; the spans of all probes merged, so a stall of the whole VM
    that both probes saw counts once."""
    spans = []
    for _, _, path in probes:
        try:
            for line in open(path):
                t, late = map(float, line.split())
                if t0 <= t <= t1:
                    spans.append((t - late - probe_period_s, t))
        except (OSError, ValueError):
            continue
    lost, end = 0.0, float("-inf")
    for begin, stop in sorted(spans):
        begin = max(begin, end)
        if stop > begin:
            lost += stop - begin
            end = stop
    return lost

def kill_children():  # whatever way the soak ends, nothing of it keeps running on the domain
    for p in (monitor, daemon, *(p for _, p, _ in probes)):
        if p is not None and p.poll() is None:
            p.kill()
            p.wait()
atexit.register(kill_children)
monitor = subprocess.Popen([f"{bin_dir}/afsd-monitor", "--config", config, "--json"],
                           stdout=open(monitor_path, "w"), stderr=open(os.path.join(work, "monitor.err"), "w"))

def steal_s():
    fields = open("/proc/stat").readline().split()
    return int(fields[8]) / os.sysconf("SC_CLK_TCK")

def other_realtime_tasks():
    """User-space threads at SCHED_FIFO or SCHED_RR outside the soak's daemon (other programs' loops,
    a test's simulated drives): they compete with the loop for the cores, which steal does not show."""
    found = set()
    own = {daemon.pid, *(p.pid for _, p, _ in probes)}
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) in own:
            continue
        try:
            if not open(f"/proc/{pid}/cmdline", "rb").read():
                continue  # a kernel thread
            for tid in os.listdir(f"/proc/{pid}/task"):
                stat = open(f"/proc/{pid}/task/{tid}/stat").read()
                if int(stat[stat.rindex(")") + 2:].split()[38]) in (1, 2):
                    found.add(f"{stat[stat.index('(') + 1:stat.rindex(')')]}({pid})")
        except (OSError, ValueError, IndexError):
            continue
    return found

rss_samples = []  # (t, rss_kib, steal_s)
realtime_seen = []  # (t, other real-time tasks then)
sampling = threading.Event()
def sample_rss():
    while not sampling.wait(rss_every_s):
        try:
            rss = next(int(l.split()[1]) for l in open(f"/proc/{daemon.pid}/status") if l.startswith("VmRSS:"))
        except (OSError, StopIteration):
            return
        rss_samples.append((time.time(), rss, steal_s()))
        realtime_seen.append((time.time(), other_realtime_tasks()))
steal_at_start = steal_s()
rss_samples.append((time.time(), next(int(l.split()[1]) for l in open(f"/proc/{daemon.pid}/status")
                                      if l.startswith("VmRSS:")), steal_at_start))
sampler = threading.Thread(target=sample_rss, daemon=True)
sampler.start()

# Only what the checks read: a 30-minute run brings some 400,000 samples.
samples, read_bytes = [], 0
kept_topics = {"setpoint", "alarm", "loop_health", "dem_result"}
def monitor_samples():
    global read_bytes
    with open(monitor_path, "rb") as f:
        f.seek(read_bytes)
        chunk = f.read()
    end = chunk.rfind(b"\n") + 1
    for line in chunk[:end].splitlines():
        if line.strip():
            sample = json.loads(line)
            if sample["topic"] in kept_topics:
                samples.append(sample)
    read_bytes += end
    return samples

def wait_for(topic, reached, timeout_s, since):
    until = time.time() + timeout_s
    while time.time() < until:
        s = monitor_samples()
        if any(x["topic"] == topic and reached(x) for x in s[since:]):
            return True
        if daemon.poll() is not None:
            return False
        time.sleep(0.1)
    return False

# ---- what the soak does, and what it expects from each ----
actions_log = open(os.path.join(work, "actions.jsonl"), "w")
counts = {"commands": 0, "accepted": 0, "rejected": 0, "no_reply": 0}
windows = []    # (t_begin, t_end, set of alarm codes this disturbance may raise)
def note(what, **fields):
    actions_log.write(json.dumps(dict(t=round(time.time() - t_start, 3), action=what, **fields)) + "\n")
    actions_log.flush()

def cmd(*args, timeout_s=30):
    counts["commands"] += 1
    r = subprocess.run([f"{bin_dir}/afsd-cmd", "--config", config, "--timeout-s", str(timeout_s), "--sender",
                        "soak", *args], capture_output=True, text=True)
    counts[{0: "accepted", 1: "rejected"}.get(r.returncode, "no_reply")] += 1
    note("cmd", args=list(args), rc=r.returncode, err=r.stderr.strip()[:200])
    if r.returncode not in (0, 1):
        raise SystemExit(f"soak: afsd-cmd {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r

client = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
client.bind(os.path.join(work, "soak.sock"))
client.settimeout(10)
def sim(command):
    client.sendto(command.encode(), sim_socket)
    answer = client.recv(256).decode()
    note("sim", command=command, answer=answer)
    if answer != "ok":
        raise SystemExit(f"soak: the simulated drives refused '{command}': {answer}")

def safe_stopped(s):
    return s["clamp_reason"] == "fault" and not s["enabled"]

def enable(timeout_s=60):
    """Enables as an operator does: again while the fault is still present or the drives still boot,
    clear-jam first after a jam lock-out; then waits until the loop is in control."""
    until = time.time() + timeout_s
    since = len(monitor_samples())
    while True:
        r = cmd("enable")
        if r.returncode == 0:
            break
        if "jam lock-out" in r.stderr:
            cmd("clear-jam")
        elif not ("is still present" in r.stderr or "not ready yet" in r.stderr) or time.time() > until:
            raise SystemExit(f"soak: enable refused: {r.stderr}")
        time.sleep(0.5)
    if not wait_for("setpoint", lambda s: s["enabled"] and s["clamp_reason"] != "fault", 30, since):
        raise SystemExit("soak: the enable was accepted but the loop did not take control")

def disturbance(codes, run):
    t0 = time.time()
    try:
        run()
    finally:
        # Alarms of the disturbance still arriving after it (its clearings, a jam it caused being
        # cleared) are allowed a while.
        windows.append((t0 - 0.5, time.time() + 15.0, set(codes)))

state = {"gap": real_gap, "powder": powder_now}
def feed(omega=None, u=None):
    enable()
    args = ["set"]
    if omega is not None:
        args += ["--omega-rpm", f"{omega:.1f}"]
    if u is not None:
        args += ["--u-mm-s", f"{u:.1f}"]
    cmd(*args)

def act_feed():
    feed(rng.uniform(0, omega_max), rng.uniform(1, u_max))
    time.sleep(rng.uniform(1, 4))

def act_mfr():
    u = rng.uniform(2, u_max)
    window = json.loads(subprocess.run(
        [f"{bin_dir}/afsd-model", "--config", config, "window", "--u-mm-s", f"{u:.1f}", "--powder", state["powder"],
         "--gap-mm", str(state["gap"]), "--json"], capture_output=True, text=True, check=True).stdout)
    mfr = rng.uniform(window["mfr_min_g_s"], window["mfr_max_g_s"]) if window["open"] else 0.0
    enable()
    cmd("set", "--mfr-g-s", f"{mfr:.3f}", "--u-mm-s", f"{u:.1f}")
    time.sleep(rng.uniform(1, 4))
    cmd("set", "--omega-rpm", f"{rng.uniform(0, omega_max):.1f}")  # back to a speed target

def act_u_profile():
    feed(rng.uniform(0.3, 1.0) * omega_max, rng.uniform(5, u_max))
    for u in [rng.uniform(1, u_max) for _ in range(rng.randrange(2, 5))] + [0.0, rng.uniform(5, u_max)]:
        cmd("set", "--u-mm-s", f"{u:.1f}")
        time.sleep(rng.uniform(0.5, 2.5))

def act_steady_for_dem():
    feed(rng.uniform(0.3, 1.0) * omega_max, rng.uniform(5, u_max))
    time.sleep(rng.uniform(5, 12))

def act_gap():
    cmd("disable")
    state["gap"] = round(rng.uniform(real_gap - 1.0, real_gap), 2)  # narrower than the rig: safe
    cmd("gap", "--gap-mm", str(state["gap"]))
    feed(rng.uniform(0, omega_max), rng.uniform(1, u_max))
    time.sleep(rng.uniform(1, 3))

def act_powder():
    def run():
        cmd("disable")
        state["powder"] = rng.choice(powder_choices)
        cmd("powder", state["powder"])
        feed(rng.uniform(0, omega_max), rng.uniform(1, u_max))
        time.sleep(rng.uniform(1, 3))
        cmd("disable")
        state["powder"] = powder_now
        cmd("powder", powder_now)
        feed(rng.uniform(0, omega_max), rng.uniform(1, u_max))
    # The simulated rig keeps the config's powder: another one's boundary may jam it.
    disturbance(jam_codes, run)

def act_ack():
    cmd("ack-alarm")

jams = {"forced": 0, "locked_out": 0}
# A jam's alarms, with the screw drive's own overload (AL006, early warning AL023) and trips.
jam_codes = {0xA001, 0xA002, 0xA003, 0xA013, 0x3230, 0x3231}
def act_forced_jam():
    def run():
        cmd("disable")
        cmd("clear-jam")  # the speed cap an earlier jam left would keep the screw too slow to jam
        cmd("gap", "--gap-mm", "6")  # the rig keeps its real gap: the daemon allows a speed that jams it
        since = len(monitor_samples())
        feed(omega_max, 10.0)
        jams["forced"] += 1
        if not wait_for("alarm", lambda a: a["code"] == 0xA001 and a["active"], 30, since):
            raise SystemExit("soak: the forced jam was not detected")
        if not wait_for("alarm", lambda a: a["code"] in (0xA002, 0xA003), 60, since):
            raise SystemExit("soak: the jam was neither cleared nor ended in a safe stop")
        locked = any(a["topic"] == "alarm" and a["code"] == 0xA003 for a in monitor_samples()[since:])
        time.sleep(rng.uniform(0.5, 2))
        cmd("disable")
        cmd("gap", "--gap-mm", str(state["gap"]))
        jams["locked_out"] += locked
        cmd("clear-jam")  # the gap is right again: leave a lock-out, drop the speed cap
        feed(rng.uniform(0.2, 0.6) * omega_max, 10.0)
    disturbance(jam_codes, run)

faults = {"drive": 0, "heartbeat": 0, "master_heartbeat": 0}
def recover_from(since):
    if not wait_for("setpoint", safe_stopped, 30, since):
        raise SystemExit("soak: no safe stop")

def fault_and_recovery(kind, fault, repair, codes):
    """Feeding, the simulated drives get `fault`; once the daemon has safe-stopped, `repair` (if any)
    after a pause, and the operator enables again."""
    def run():
        feed(rng.uniform(0.2, 0.8) * omega_max, rng.uniform(5, u_max))
        since = len(monitor_samples())
        sim(fault)
        faults[kind] += 1
        recover_from(since)
        if repair:
            time.sleep(rng.uniform(0.5, 3))
            sim(repair)
        enable()
        feed(rng.uniform(0.2, 0.8) * omega_max, rng.uniform(5, u_max))
    # A drive stopped at once while the other still turns can jam the powder: that jam's alarms too.
    disturbance(codes | jam_codes, run)

def act_drive_fault():  # the enable's fault reset clears it
    node, code = rng.choice([1, 2]), rng.choice([0x2310, 0x8400, 0x8611, 0x5441])
    fault_and_recovery("drive", f"alarm {node} {code:#06x}", None, {code, 0xA013})

def act_heartbeat():
    node = rng.choice([1, 2])
    fault_and_recovery("heartbeat", f"heartbeat {node} off", f"heartbeat {node} on", {0xA010, 0xA011, 0xA013})

def act_master_heartbeat():
    # The drive's heartbeat consumer raises EMCY 0x8130 (AL180) and leaves operational (0xA016).
    node = rng.choice([1, 2])
    fault_and_recovery("master_heartbeat", f"master-heartbeat {node} off", f"master-heartbeat {node} on",
                       {0xA016, 0x8130, 0xA013})

actions = [(act_feed, 6), (act_mfr, 2), (act_u_profile, 3), (act_steady_for_dem, 2), (act_gap, 1), (act_powder, 1),
           (act_ack, 1), (act_forced_jam, 1), (act_drive_fault, 1), (act_heartbeat, 1), (act_master_heartbeat, 1)]
# Each kind once first (shuffled), so a short run covers them all; then weighted at random.
first = [a for a, _ in actions]
rng.shuffle(first)
t_end = t_start + duration_s
done_actions = {}
aborted = None  # why the soak stopped early: the checks still run on what it saw
try:
    while time.time() < t_end:
        action = first.pop() if first else rng.choices([a for a, _ in actions], [w for _, w in actions])[0]
        note("begin", name=action.__name__)
        action()
        done_actions[action.__name__] = done_actions.get(action.__name__, 0) + 1
        if daemon.poll() is not None:
            sys.exit(f"soak: the daemon exited ({daemon.returncode})")
    cmd("disable")
except SystemExit as e:
    aborted = str(e.code)
    note("aborted", why=aborted)

# ---- stop in sequence and look at everything ----
time.sleep(2.0)
sampling.set()
sampler.join()
if daemon.poll() is None:
    daemon.send_signal(signal.SIGTERM)
daemon_rc = daemon.wait(timeout=60)
monitor.send_signal(signal.SIGINT)
monitor.wait(timeout=30)
all_samples = monitor_samples()
log = open(daemon_err).read()
t_stop = time.time()
failures = []
def check(name, ok, figures):
    print(f"{'ok  ' if ok else 'FAIL'} {name:10s} {figures}")
    if not ok:
        failures.append(name)

print(f"# soak: {duration_s:.0f} s (ran {t_stop - t_start:.0f} s), seed {seed}, domain {domain}, work {work}")
print(f"# actions: " + ", ".join(f"{k[4:]} {v}" for k, v in sorted(done_actions.items())))
print(f"# commands sent {counts['commands']}: accepted {counts['accepted']}, rejected {counts['rejected']}")
check("run", aborted is None, aborted or "every action did what it waited for")

# rss
with open(os.path.join(work, "rss.csv"), "w") as f:
    f.write("t_s,rss_kib,steal_s\n")
    for t, rss, steal in rss_samples:
        f.write(f"{t - t_start:.1f},{rss},{steal:.2f}\n")
mib = 1024.0
warm_until = t_start + max(20.0, 0.2 * (t_stop - t_start))
# Bed settles, from the daemon's log: "settling it first" up to the DEM thread's next line.
def log_time(line):
    m = re.match(r"\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d)\.(\d{3})\]", line)
    return time.mktime(time.strptime(m.group(1), "%Y-%m-%d %H:%M:%S")) + int(m.group(2)) / 1000.0 if m else None
settles, settle_from = [], None
for line in log.splitlines():
    if "] dem: " not in line:
        continue
    if "settling it first" in line:
        settle_from = log_time(line)
    elif settle_from is not None:
        settles.append((settle_from, log_time(line) or t_stop))
        settle_from = None
if settle_from is not None:
    settles.append((settle_from, t_stop))
settling = lambda t: any(a <= t <= b + rss_every_s for a, b in settles)
for a, b in settles:
    peak = max((r for t, r, _ in rss_samples if a <= t <= b + rss_every_s), default=0)
    print(f"# rss: a bed settled from {a - t_start:.0f} s to {b - t_start:.0f} s, RSS up to {peak / 1024.0:.1f} MiB "
          "meanwhile (left out of the check)")
after = [(t, r) for t, r, _ in rss_samples if t >= warm_until and not settling(t)]
if len(after) >= 10:
    tenth = max(1, len(after) // 10)
    early, late = statistics.median(r for _, r in after[:tenth]), statistics.median(r for _, r in after[-tenth:])
    ts, rs = [t for t, _ in after], [r for _, r in after]
    tm, rm = statistics.fmean(ts), statistics.fmean(rs)
    slope = sum((t - tm) * (r - rm) for t, r in after) / max(1e-9, sum((t - tm) ** 2 for t in ts))
    check("rss", late - early <= 4 * mib,
          f"start {rss_samples[0][1] / mib:.1f} MiB, after warm-up {early / mib:.1f}, end {late / mib:.1f}, "
          f"max {max(r for _, r, _ in rss_samples) / mib:.1f} MiB; slope {slope * 3600 / mib:+.2f} MiB/h "
          f"({len(rss_samples)} samples)")
else:
    check("rss", False, f"only {len(after)} samples after the warm-up: run longer")

# overruns against the host's steal, per 10 s window of loop_health
health = [h for h in all_samples if h["topic"] == "loop_health"]
fifo = bool(health) and health[-1]["sched_policy"] == "SCHED_FIFO"
m = re.search(r"after (\d+) cycles, (\d+) overruns", log)
cycles, overruns = (int(m.group(1)), int(m.group(2))) if m else (0, -1)
bad_windows, excused_windows, window_start = [], [], None
for h in health:
    t = h["time_unix_ns"] / 1e9
    if window_start is None or t - window_start[0] >= 10.0:
        if window_start is not None:
            over = h["overruns"] - window_start[1]
            stolen = [s for tt, _, s in rss_samples if window_start[0] <= tt <= t]
            steal_window = (max(stolen) - min(stolen)) if len(stolen) >= 2 else 0.0
            lost_window = probe_lost_s(window_start[0], t)
            if over > (steal_window + lost_window) / (h["period_us"] * 1e-6):
                why = (f"{over} overruns in {t - window_start[0]:.0f} s at +{window_start[0] - t_start:.0f} s with "
                       f"{steal_window:.2f} s stolen, {lost_window * 1e3:.1f} ms lost by the probes")
                rivals = set().union(*[r for tt, r in realtime_seen if window_start[0] - rss_every_s <= tt <= t + rss_every_s])
                if rivals:  # the rule cannot judge a window the loop shared with other real-time threads
                    excused_windows.append(f"{why}, beside {', '.join(sorted(rivals)[:4])}")
                else:
                    bad_windows.append(why)
        window_start = (t, h["overruns"])
total_steal = rss_samples[-1][2] - steal_at_start
probe_late = sum(1 for _, _, path in probes for _ in open(path)) if probes else 0
figures = (f"{overruns} overruns in {cycles} cycles; {total_steal:.2f} s stolen by the host (/proc/stat); "
           + (f"{probe_lost_s(t_start, t_stop) * 1e3:.1f} ms lost by the probes on CPUs "
              f"{','.join(str(c) for c, _, _ in probes)} ({probe_late} wakes later than {probe_late_s * 1e3:.1f} ms, every {probe_period_s * 1e3:.2f} ms); "
              if probes else "no probes (not root); ") +
           f"{len(bad_windows)} windows beyond the steal rule{': ' + '; '.join(bad_windows[:5]) if bad_windows else ''}; "
           f"{len(excused_windows)} not judged, other real-time threads on the cores"
           f"{': ' + '; '.join(excused_windows[:3]) if excused_windows else ''}")
if fifo:
    check("overruns", overruns >= 0 and not bad_windows, figures)
else:
    print(f"n/a  overruns   not enforced: the loop ran {health[-1]['sched_policy'] if health else '?'}, "
          f"not SCHED_FIFO (run as root); {figures}")

# alarms: every one accounted for, none missing
alarms = [a for a in all_samples if a["topic"] == "alarm"]
ids = sorted({a["alarm_id"] for a in alarms})
missing = sorted(set(range(ids[0], ids[-1] + 1)) - set(ids)) if ids else []
raised = set()
unaccounted = []
rejections = 0
dem_codes = {0xA051, 0xA052, 0xA054}  # the DEM disagreeing with the model at a point, a calibration, a powder refused
for a in sorted(alarms, key=lambda a: a["alarm_id"]):
    t, code = a["time_unix_ns"] / 1e9, a["code"]
    ok = any(b <= t <= e and code in codes for b, e, codes in windows)
    if not a["active"]:
        ok |= (code, a["source"]) in raised  # a clearing or an acknowledgement of one raised before
    elif code == 0xA020:
        rejections += 1
        ok = rejections <= counts["rejected"]  # the soak saw each rejection in its reply
    elif code in dem_codes:
        ok = True
    if a["active"]:
        raised.add((code, a["source"]))
    if not ok:
        unaccounted.append(f"{code:#06x} {a['source']} '{a['message']}' at +{t - t_start:.1f} s")
by_code = {}
for a in alarms:
    if a["active"]:
        by_code[a["code"]] = by_code.get(a["code"], 0) + 1
check("alarms", not unaccounted and not missing,
      f"{len(alarms)} alarm samples (" + ", ".join(f"{c:#06x} x{n}" for c, n in sorted(by_code.items())) + "); "
      f"{len(unaccounted)} unaccounted{': ' + '; '.join(unaccounted[:5]) if unaccounted else ''}; "
      f"alarm_id missing on DDS: {missing[:10] if missing else 'none'}")

# jams: each detected one cleared or ended in a safe stop, none left open at the end
open_jam, detected, cleared, stopped = False, 0, 0, 0
for a in sorted(alarms, key=lambda a: a["alarm_id"]):
    if not a["active"]:
        continue
    if a["code"] == 0xA001:
        detected += 1
        open_jam = True
    elif a["code"] == 0xA002 and open_jam:
        cleared += 1
        open_jam = False
    elif a["code"] in (0xA003, 0xA013) and open_jam:
        stopped += 1
        open_jam = False
check("jams", detected >= jams["forced"] and not open_jam,
      f"{jams['forced']} forced, {detected} detections, {cleared} cleared, {stopped} ended in a safe stop "
      f"({jams['locked_out']} forced ones locked out), open at the end: {open_jam}")

# omega against the enforced boundary
setpoints = [s for s in all_samples if s["topic"] == "setpoint"]
excess, worst, clearing_max = 0, 0.0, 0.0
for s in setpoints:
    if s["clamp_reason"] == "jam_clearing":
        clearing_max = max(clearing_max, s["omega_cmd_rpm"])
        continue
    over = s["omega_cmd_rpm"] - min(max(0.0, s["omega_limit_rpm"]), omega_max)
    if over > 1e-6:
        excess += 1
        worst = max(worst, over)
check("omega", bool(setpoints) and excess == 0,
      f"{len(setpoints)} setpoints, {excess} above the boundary (worst by {worst:.3f} rpm); "
      f"the clearing manoeuvre ran up to {clearing_max:.1f} rpm")

dem_results = sum(1 for s in all_samples if s["topic"] == "dem_result")
print(f"#          DEM points published: {dem_results}")
check("exit", daemon_rc == 0, f"afsd-feederd exit {daemon_rc} after SIGTERM")

# Every alarm seen on DDS is in the daemon's event log as well (docs/recorder.md): the same alarm_id,
# code and active flag, in events.jsonl or a rotated events.N.jsonl of the state directory.
def check_event_log():
    logged = set()
    for path in glob.glob(os.path.join(state_dir, "events*.jsonl")):
        for line in open(path):
            if line.strip():
                e = json.loads(line)
                if e.get("kind") == "alarm":
                    logged.add((e["alarm_id"], e["code"], e["active"]))
    absent = [a for a in alarms if (a["alarm_id"], a["code"], a["active"]) not in logged]
    check("event log", not absent,
          f"{len(alarms)} alarm samples on DDS, {len(absent)} not in {state_dir}/events*.jsonl"
          + (f" (the first: {absent[0]})" if absent else ""))
check_event_log()

print(f"# {'soak passed' if not failures else 'soak FAILED: ' + ', '.join(failures)}")
sys.exit(1 if failures else 0)
PY

#!/usr/bin/env bash
# The guest's load and memory every 2 s (scripts/uml-run.sh starts it in User-Mode Linux and keeps
# its output beside the CAN trace). Shell builtins only but `sleep`: a fork costs a starved guest
# milliseconds, and UML's /proc/stat is too short for vmstat. Every 10th line is followed by the
# processes that used the most CPU so far (their scheduling class and priority too).
for ((line = 0; ; ++line)); do
  read -r load1 load5 load15 tasks _ < /proc/loadavg
  free_kib=0 available_kib=0 cached_kib=0
  while read -r key value _; do
    case $key in
      MemFree:) free_kib=$value ;;
      MemAvailable:) available_kib=$value ;;
      Cached:) cached_kib=$value ;;
    esac
  done < /proc/meminfo
  printf '%(%T)T load %s %s %s tasks %s free %d MiB available %d MiB cached %d MiB\n' -1 "$load1" "$load5" \
    "$load15" "$tasks" $((free_kib / 1024)) $((available_kib / 1024)) $((cached_kib / 1024))
  if ((line % 10 == 9)); then ps -eo pid,cls,rtprio,ni,time,pcpu,comm --sort=-time | head -n 9 | sed 's/^/    /'; fi
  sleep 2
done

# Accounts for every line of the soak's logs (scripts/soak.sh, scripts/soak_cell.sh): each line
# must match one of the
# known formats of the file it is in; anything else (an unknown, truncated or error line) is
# printed with its file and line number and fails the run. Extra patterns for a replacement host
# process (planner_host) come from the file named by -v host_patterns=FILE (one regex a line).
# Output: "file=NAME lines=N" per file, then "lines=TOTAL unknown=U bad=B". Exit 1 if U + B > 0.
# POSIX awk (mawk): no gawk extensions.
BEGIN {
  num = "-?[0-9]+(\\.[0-9]+)?"
  if (host_patterns != "") while ((getline p < host_patterns) > 0) if (p != "") extra[++nextra] = p
}
FNR == 1 { n = split(FILENAME, parts, "/"); name = parts[n] }
{ ++count[name]; ++total }
function known(   i) {
  if (name == "kuka_trace.log")
    return $0 ~ "^# kuka_sim trace" ||
           $0 ~ "^kuka t=" num " requested=[012] stop=[a-z0-9_]+ drives=(on|off) q=[-0-9.,]+ qd=[-0-9.,]+$"
  if (name == "kuka_sim.log")
    return $0 ~ "^kuka_sim t=" num " event=(stop_state|periodic) stop=[a-z0-9_]+ drives=(on|off) watchdog=(ok|tripped) hb=[0-9]+ cmd_hb=[0-9]+ override=[0-9]+ program=[0-9]+ mono_us=[0-9]+ q=[-0-9.,]+$" ||
           $0 ~ "^kuka_sim event=rt_refused priority=[0-9]+ reason=\".*\"$" ||
           $0 ~ "^kuka_sim event=late late_us=[0-9]+ mono_us=[0-9]+$"
  if (name == "kuka_sim.out")
    return $0 ~ "^kuka_sim ready robot=\".*\" modbus_port=[0-9]+ motion_port=[0-9]+ can=.*$"
  if (name == "safety_mcu.out")
    return $0 ~ "^safety_mcu: event=start robot=\".*\" cycle_us=[0-9]+ fieldbus=(modbus|can) udp=[0-9.]+:[0-9]+ time_base=(monotonic|realtime) discarded=[0-9]+ control=[^ ]+$" ||
           $0 ~ "^safety_mcu: event=control reset=[01] start=[01] t_us=[0-9]+$" ||
           $0 ~ "^safety_mcu: event=mode mode=(RUN|SLOW|STOP|FAULT) reasons=0x[0-9a-f]+ faults=0x[0-9a-f]+ gap_m=(" num "|inf|-inf) required_m=" num " rollout=(plan|worst) plan=(used|absent|stale|position|velocity|speed|short|future) horizon_s=" num " nearest=h[0-9]+[.]s[0-9]+[.]link[0-9]+[.]interval[0-9]+ cycle=[0-9]+ t_us=[0-9]+$" ||
           $0 ~ "^safety_mcu: event=overrun late_us=[0-9]+ work_us=[0-9]+ t_us=[0-9]+$" ||
           $0 ~ "^safety_mcu: event=log_dropped lines=[0-9]+ total=[0-9]+$" ||
           $0 ~ "^safety_mcu: event=report cycles=[0-9]+ overruns=[0-9]+ lateness_p99_us=[0-9]+ lateness_max_us=[0-9]+ spheres=[0-9]+ plans=[0-9]+ rejected=[0-9]+ ignored=[0-9]+ link_read_fail=[0-9]+ link_write_fail=[0-9]+ link_tolerated=[0-9]+ link_run_max=[0-9]+ last_link_error=[a-z_]+ rejected_by=\".*\" control_refused=[0-9]+ implausible_bodies=[0-9]+$" ||
           $0 ~ "^\\{\"cycles\": [0-9]+, \"overruns\": [0-9]+, .*\"work_max_us\": [0-9]+\\}$"
  if (name == "safety_mcu.err")
    return $0 ~ "^safety_mcu: notice: " || $0 ~ "^  "
  if (name == "sim_kinects.out")
    return $0 ~ "^sim_kinects: sent [0-9]+ of [0-9]+ frames to [0-9.]+:[0-9]+$"
  if (name == "sim_kinects_calib.out")
    return $0 ~ "^sim_kinects: wrote [0-9]+ frames of [0-9]+ sensors to .*$"
  if (name == "truth.log")
    return $0 ~ "^truth t=" num " person=[0-9]+ capsules=[-0-9.,;]+$"
  if (name == "rss.log") return $0 ~ "^rss t=" num " proc=[a-z_]+ kb=[0-9]+$"
  if (name == "operator.log")
    return $0 ~ "^operator reset t=" num "$" || $0 ~ "^operator reset at [0-9][0-9]:[0-9][0-9]:[0-9][0-9]$"
  if (name == "motion_status.log")
    return $0 ~ "^<Status job=\"[0-9]+\" state=\"(queued|running|done|aborted|rejected)\" gripper=\"(open|closed)\" q=\"[-+0-9.eE ]+\" msg=\".*\"/>$"
  if (name == "verify.out")
    return $0 ~ "^verify_safety (instants|check|result)=" || $0 ~ "^violation check="
  if (name == "host.out") {
    if ($0 ~ "^track_humans: level=(info|warn) " || $0 ~ "^\\{\"bad_datagrams\":[0-9]+,.*\\}$") return 1
    for (i = 1; i <= nextra; ++i) if ($0 ~ extra[i]) return 1
    return 0
  }
  # The whole cell (scripts/demo_full_cell.sh run by soak_cell.sh).
  if (name == "demo.out")
    return $0 ~ "^(== hybridcell: |-- operator display: |cell t= *" num " |-- summary: |   operator resets |-- ground truth |   verify_safety (instants|check|result)=|   violation check=|-- replay of the event log$|   replay: |   the assembly did not complete |   verify_safety found a violation$)"
  if (name == "planner_host.out")
    return $0 ~ "^cell t= *" num " [a-z0-9_]+ +" ||
           $0 ~ "^planner_host: display=http://[0-9.]+:[0-9]+/( \\(headless\\))?$" ||
           $0 ~ "^planner_host: level=(info|warn) (config|cp1_reference|cp1_undecided|robot|scan_verdict|scan|t)=" ||
           $0 ~ "^summary \\{.*\\}$"
  # planner_host's stderr: the display server's one-line events, and the one diagnostic PCL
  # prints itself: RANSAC's degenerate sample while fitting a plane (it draws again).
  if (name == "planner_host.err")
    return $0 ~ "^display level=(info|warn) event=[a-z_]+( |$)" ||
           $0 == "[pcl::SampleConsensusModelPlane::isSampleGood] Sample points too similar or collinear!"
  if (name == "sim_world.out")
    return $0 ~ "^sim_world: scan_port=[0-9]+ skeleton_to=[0-9.]+:[0-9]+ display=ws://.* scenario=[a-z0-9]+ seed=[0-9]+$"
  if (name == "world.log")
    return $0 ~ "^world t=" num " (event=[a-z_]+ |scan cp=cp[12] frames=[0-9]+ points=[0-9]+$|task [a-z_]+ |scenario [0-9]: |display_(connected|disconnected|unreachable) )"
  if (name == "cell.jsonl") return $0 ~ "^\\{.*\"type\":\"(header|input|decision)\"\\}$"
  if (name == "replay.out") return $0 ~ "^replay: (same decisions|DIFFERS after) "
  if (name == "result") return $0 ~ "^host=[0-9]+ verify=[0-9]+ replay=[0-9]+$"
  return 0
}
!known() { ++unknown; if (unknown <= 20) printf "unknown %s:%d: %s\n", name, FNR, substr($0, 1, 200) }
# Known formats that still report something wrong.
name == "host.out" && /level=warn/ { ++warn_host }
name == "verify.out" && /^violation/ { ++bad }
name == "safety_mcu.out" && /event=log_dropped/ { ++bad }
name == "replay.out" && /DIFFERS/ { ++bad }
name == "demo.out" && /^   (the assembly did not complete|verify_safety found a violation)/ { ++bad }
name == "planner_host.out" && /level=warn/ { ++warn_host }
END {
  for (f in count) printf "file=%s lines=%d\n", f, count[f]
  printf "lines=%d unknown=%d bad=%d host_warnings=%d\n", total, unknown + 0, bad + 0, warn_host + 0
  exit (unknown + bad > 0) ? 1 : 0
}

# One peg-in-hole trial split across two hosts, as in the original set-up (two PCs on
# one network): the leader host runs the operator's side, the follower host the
# simulated follower arm and everything next to it. See docs/two_host.md.
#
#   leader host    ./sa launch deployment/sim_two_host.yaml --host leader
#   follower host  ./sa launch deployment/sim_two_host.yaml --host follower
#   either host    ./sa launch deployment/sim_two_host.yaml --check            (pre-flight only)
#                  ./sa launch deployment/sim_two_host.yaml --host leader --print-dds-config
#
# Both hosts must run this same file with the same --set values (the launchers compare
# its content hash over DDS and refuse to start on a mismatch). The addresses below are
# the ones the two-host tests give two network namespaces (198.18.0.0/24, RFC 2544's
# never-routed benchmarking range); for two real PCs use deployment/two_real_pcs.yaml.
name: sim_two_host
description: two hosts - leader (simulated leader arm, operator, leader_control) and follower (ODE follower, follower_control, shared autonomy, trial monitor, camera relay, logger)
executor: realtime
multicast: false           # unicast discovery to the addresses below (works on any switch, veth and VPN)
vars:
  task: C
  method: shared           # unilateral | bilateral | shared
  operator: expert         # novice | intermediate | expert
  participant: "0"
  seed: "1"
  study_seed: "1"
  result_file: ""
  live: "false"
  time_limit_s: "60"
  force_limit_n: "80"      # one contact force limit: the follower's safety stop and the trial's judge
  start_height_mm: "60"    # peg start above the hole (mm); both arms start there
  trace_file: ""
  record: ""               # an .mcap path: the follower host's logger records every topic of both hosts
  camera_width: "320"      # the relayed sim camera (px); 640x480 costs ~2-3 ms per frame to render
  camera_height: "240"
hosts:
  - {name: leader, address: 198.18.0.1}
  - {name: follower, address: 198.18.0.2}
processes:
  # ---- leader host: the operator's side ----------------------------------------------
  - name: leader_arm
    host: leader
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    components:
      - type: leader_sim
        params: {task: "${task}", start: {offset_mm: [-30, 40, "${start_height_mm}"]}, sensing: {seed: "${seed}"}}
      # The simulated operator holds the leader arm; it sees the scene (ground truth from
      # the follower host, with its perception error) and feels the rendered force.
      - type: operator
        params: {task: "${task}", level: "${operator}", participant: "${participant}",
                 seed: "${seed}", study_seed: "${study_seed}"}
      # What the operator's screen gets from the follower host's camera.
      - type: camera_monitor
        params: {cameras: [front]}
  - name: leader_control
    host: leader
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    depends_on: [leader_arm]
    components:
      # Feedback older than feedback_timeout_ms is dropped to zero ("FOLLOWER LOST").
      - type: leader_control
        params: {task: "${task}", mode: "${method}", feedback_timeout_ms: 50}

  # ---- follower host: the arm, its controller and the shared autonomy --------------
  - name: follower_sim
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    components:
      - type: follower_sim
        params: {task: "${task}", start: {offset_mm: [-30, 40, "${start_height_mm}"]}, sensing: {seed: "${seed}"}}
  - name: follower_control
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    heartbeat_timeout_s: 3
    depends_on: [follower_sim]
    components:
      # Stale leader input (none within stale_timeout_ms) makes it hold with damping.
      - type: follower_control
        params: {task: "${task}", mode: "${method}", stale_timeout_ms: 20, force_limit_n: "${force_limit_n}"}
  - name: autonomy
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    components:
      - type: state_understanding
      - type: autonomy_allocator
      - type: skill_library
  - name: trial_monitor
    host: follower
    depends_on: [follower_sim]
    components:
      - type: trial_monitor
        params: {time_limit_s: "${time_limit_s}", contact_force_limit_n: "${force_limit_n}", result_file: "${result_file}",
                 live: "${live}", trace_file: "${trace_file}",
                 task: "${task}", method: "${method}", operator: "${operator}", participant: "${participant}",
                 seed: "${seed}"}
  - name: camera_relay
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 1.0
    components:
      - type: camera_relay
        rate_hz: 15
        params:
          task: "${task}"
          cameras:
            - {name: front, source: sim, width: "${camera_width}", height: "${camera_height}", azimuth_deg: 45}
  # Records every project topic of both hosts into one MCAP file (--set record=PATH);
  # idle without a path. Stamps from both hosts go into one file: keep the clocks in sync.
  - name: logger
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 1.0
    components:
      - type: logger
        params: {out: "${record}", cameras: [front]}

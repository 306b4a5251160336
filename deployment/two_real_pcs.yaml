# TEMPLATE: the two-host deployment for two real PCs on one network (docs/two_host.md).
# Copy it, then edit the three marked places; keep one copy and give both PCs the same
# file (the launchers compare its content hash and refuse to start on a mismatch).
#
#   1. hosts: the PCs' addresses on the network that joins them (a dedicated, switched
#      link is best; `ip -4 addr` shows them). `interface:` is optional: it pins DDS to
#      that NIC when a PC has several (Wi-Fi, docker0, VPN).
#   2. domain: any 0..232 that no one else on that network uses (ports depend on it).
#   3. the arms: `robot: sim` below runs the ODE arms until a real-arm driver exists
#      (components/robot_interface); a driver replaces leader_sim / follower_sim and sets
#      `robot:` in leader_control / follower_control.
#
#   on the leader PC     ./sa launch deployment/two_real_pcs.yaml --check   (pre-flight)
#                        ./sa launch deployment/two_real_pcs.yaml --host leader
#   on the follower PC   ./sa launch deployment/two_real_pcs.yaml --host follower
#   the DDS XML it uses  ./sa launch deployment/two_real_pcs.yaml --host leader --print-dds-config
#
# Before the first run on each PC (docs/two_host.md): real-time permission (rtprio),
# CPU governor performance, clocks synchronised (chrony or PTP; pre-flight warns above
# 1 ms), the firewall passing the UDP ports `--print-dds-config` lists.
name: two_real_pcs
description: two PCs - leader (leader arm, operator side, leader_control) and follower (follower arm, follower_control, shared autonomy, trial monitor, camera relay, logger)
executor: realtime
domain: 42                          # (2) DDS domain: UDP ports 7400 + 250 * domain + ...
multicast: false                    # unicast discovery to the addresses below
realtime: {priority: 80, cpus: []}  # SCHED_FIFO for the 1 kHz loops (needs rtprio; pre-flight checks it)
vars:
  task: C
  method: shared                    # unilateral | bilateral | shared
  operator: expert
  participant: "0"
  seed: "1"
  study_seed: "1"
  result_file: ""
  live: "true"
  time_limit_s: "60"
  trace_file: ""
  record: ""               # an .mcap path: the follower host's logger records every topic of both hosts
hosts:                              # (1) the two PCs
  - {name: leader, address: 192.168.50.1}                    # e.g. add interface: enp3s0
  - {name: follower, address: 192.168.50.2}
processes:
  # ---- leader PC ---------------------------------------------------------------------
  - name: leader_arm
    host: leader
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    components:
      - type: leader_sim            # (3) the real leader arm's driver, when it exists
        params: {task: "${task}", start: {offset_mm: [-30, 40, 60]}, sensing: {seed: "${seed}"}}
      - type: operator              # (3) remove when a person holds the real leader arm
        params: {task: "${task}", level: "${operator}", participant: "${participant}",
                 seed: "${seed}", study_seed: "${study_seed}"}
      - type: camera_monitor        # frame rate and latency of the follower PC's cameras
        params: {cameras: [front]}
  - name: leader_control
    host: leader
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    depends_on: [leader_arm]
    components:
      - type: leader_control
        params: {task: "${task}", mode: "${method}", robot: sim, feedback_timeout_ms: 50}

  # ---- follower PC -------------------------------------------------------------------
  - name: follower_arm
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    components:
      - type: follower_sim          # (3) the real follower arm's driver, when it exists
        params: {task: "${task}", start: {offset_mm: [-30, 40, 60]}, sensing: {seed: "${seed}"}}
  - name: follower_control
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 0.5
    heartbeat_timeout_s: 3
    depends_on: [follower_arm]
    components:
      - type: follower_control
        params: {task: "${task}", mode: "${method}", robot: sim, stale_timeout_ms: 20}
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
    depends_on: [follower_arm]
    components:
      - type: trial_monitor
        params: {time_limit_s: "${time_limit_s}", result_file: "${result_file}", live: "${live}", trace_file: "${trace_file}",
                 task: "${task}", method: "${method}", operator: "${operator}", participant: "${participant}",
                 seed: "${seed}"}
  - name: camera_relay
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 1.0
    components:
      - type: camera_relay
        params:
          task: "${task}"
          cameras:
            - {name: front, source: sim, azimuth_deg: 45}       # or: {name: front, source: v4l2, device: /dev/video0}
  - name: logger
    host: follower
    restart: on-failure
    max_restarts: 5
    restart_backoff_s: 1.0
    components:
      - type: logger
        params: {out: "${record}", cameras: [front]}

# One peg-in-hole trial with a simulated operator: the whole SharedAssembly graph.
# `sa trial` runs it in lockstep; `sa demo` runs it in real time over DDS, laid out as
# the two PCs run it: a leader process and a follower process, each one real-time thread
# stepping its 1 kHz components in tick order (Cyclone's local delivery between them),
# and the rest (operator, trial monitor, cameras, scene, logger) in their own processes
# on the default scheduler. Methods: unilateral | bilateral | shared (by parameter only).
name: sim_trial
description: simulated operator, leader arm and controllers, ODE follower, shared autonomy, trial monitor
executor: ${executor}
# Real-time processes: loops at SCHED_FIFO 80 where permitted (one line says when not),
# memory locked and prefaulted; the leader's loop on CPU 0, the follower's on CPU 1. The
# other processes are not real time (no locking, nothing required); the 1 kHz operator
# and trial monitor and the cameras still run at lower SCHED_FIFO priorities, so that on
# a loaded 2-core machine they keep their rates (docs/realtime.md).
realtime: {priority: 80, lock_memory: true}
vars:
  task: C
  method: shared
  operator: expert
  participant: "0"
  seed: "1"
  study_seed: "1"
  executor: lockstep
  result_file: ""
  live: "false"
  time_limit_s: "60"
  trace_file: ""
  trace_period_ms: "10"     # the trace's sample period (sa trial --trace; --set trace_period_ms=1 for every tick)
  force_limit_n: "80"       # one contact force limit: the follower's safety stop and the trial's judge
  allocator_policy: hysteresis  # threshold (the paper's rule) | hysteresis | jam_aware (docs/shared_autonomy.md)
  contact_substeps: "1"    # follower physics substeps per 1 ms tick in contact (sim/physics/README.md)
  contact_solver: reduced  # reduced (contact LCP in the arm's joint space) | ode (ODE contact joints)
  recording: "false"       # true: add the stereo camera relay and the logger (sa trial/demo --record)
  record: ""               # the .mcap file the logger writes; episodes.h5 comes from `sa export`
  camera_width: "640"
  camera_height: "480"
processes:
  # The leader PC's loop: arm (simulated) -> leader controller.
  - name: leader
    restart: on-failure
    cpus: [0]
    components:
      - type: leader_sim
        params: {task: "${task}", start: {offset_mm: [-30, 40, 60]}, sensing: {seed: "${seed}"}}
      - type: leader_control
        params: {task: "${task}", mode: "${method}"}
  # The follower PC's loop: arm (simulated) -> state understanding -> allocator -> skill
  # -> follower controller.
  - name: follower
    restart: on-failure
    cpus: [1]
    components:
      - type: follower_sim
        params: {task: "${task}", start: {offset_mm: [-30, 40, 60]}, sensing: {seed: "${seed}"},
                 stepper: {contact_substeps: "${contact_substeps}"}, contact_solver: "${contact_solver}"}
      - type: state_understanding
      - type: autonomy_allocator
        params: {policy: "${allocator_policy}"}
      - type: skill_library
      - type: follower_control
        params: {task: "${task}", mode: "${method}", force_limit_n: "${force_limit_n}"}
  # The simulated person: perception and hand, not a real-time part of either PC.
  - name: operator
    realtime: false
    priority: 60
    depends_on: [leader, follower]
    components:
      - type: operator
        params: {task: "${task}", level: "${operator}", participant: "${participant}",
                 seed: "${seed}", study_seed: "${study_seed}"}
  - name: trial_monitor
    realtime: false
    priority: 60
    depends_on: [follower, leader]
    components:
      - type: trial_monitor
        params: {time_limit_s: "${time_limit_s}", contact_force_limit_n: "${force_limit_n}", result_file: "${result_file}",
                 live: "${live}", trace_file: "${trace_file}", trace_period_ms: "${trace_period_ms}",
                 task: "${task}", method: "${method}", operator: "${operator}", participant: "${participant}",
                 seed: "${seed}"}
  # Recording: two simulated cameras viewing the hole from two sides (the stereo pair of
  # the original set-up) at 30 fps, and the logger with every project topic.
  - name: camera_relay
    enabled: ${recording}
    realtime: false
    priority: 40
    depends_on: [follower]
    components:
      - type: camera_relay
        rate_hz: 30
        params:
          task: "${task}"
          cameras:
            - {name: left, source: sim, width: "${camera_width}", height: "${camera_height}", azimuth_deg: 75}
            - {name: right, source: sim, width: "${camera_width}", height: "${camera_height}", azimuth_deg: 15}
  # The 3D view (URDF attachment, sa/tf, sa/scene) in every recording.
  - name: scene
    enabled: ${recording}
    realtime: false
    depends_on: [follower]
    components:
      - type: scene_publisher
  - name: logger
    enabled: ${recording}
    realtime: false
    components:
      - type: logger
        params: {out: "${record}", cameras: [left, right]}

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
multicast: fahse           # unicast discovery to the addresses below (works on any switch, veth and VPN)
vars:
  task: C
  method: sharedç          # unilateral | bilateral | shared
  operator: expert         # novice | intermediate | expert
  participant: "0"
  seed: "1"
  study_seed: "1"
  result_file: ""
  live: "false"
  time_limit_s: "60"
  force_limit_n: "80"      # o# One peg-in-hole trial with a simulated operator: the whole                 stepper: {contact_substeps: "${contact_substeps}` runs it in real time, one process per
# component, over DDS. Methods: unilateral | bilateral | shared (by parne contact force limit: the follower's safety stop and the trial's judge
  start_height_mm: "60"    # peg start above the hole ame
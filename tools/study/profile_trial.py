#!/usr/bin/env python3
"""Where a lockstep trial's CPU time goes (docs/realtime.md, "Lockstep trial profile").

Usage: profile_trial.py SA_BINARY [sa trial arguments...]   e.g. build/tools/sa/sa --seed 1

Runs `SA_BINARY trial ARGS --json` under `perf record` (DWARF call graphs, 2 kHz) and
prints each part's share of the samples. A sample is DDS when any Cyclone frame
(libddsc) is on its stack, whichever component wrote or took; otherwise it belongs to
the innermost component step on its stack (physics: the simulators' steps, the
controllers, the operator, the shared-autonomy components, the trial monitor), the
executor, or start-up (deployment parsing, DDS set-up, loading) when none is.
"""
import collections
import os
import subprocess
import sys
import tempfile

PARTS = [("FollowerSimNode::step", "physics (follower_sim)"), ("LeaderSimNode::step", "physics (leader_sim)"),
         ("FollowerControlNode::step", "controllers"), ("LeaderControlNode::step", "controllers"),
         ("OperatorNode::step", "operator"), ("TrialMonitorNode::step", "trial monitor"),
         ("StateUnderstandingNode::step", "shared autonomy"), ("AutonomyAllocatorNode::step", "shared autonomy"),
         ("SkillLibraryNode::step", "shared autonomy"), ("publish_status", "status"),
         ("LockstepExecutor::run", "executor")]


def classify(frames):
    if any("libddsc" in f for f in frames):
        return "DDS"
    for f in frames:  # leaf first: the innermost component step wins
        for key, name in PARTS:
            if key in f:
                return name
    return "start-up / other"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        subprocess.run(["perf", "record", "-q", "-F", "2000", "--call-graph", "dwarf,16384", "-o", data,
                        sys.argv[1], "trial", *sys.argv[2:], "--json"], check=True, stdout=subprocess.DEVNULL)
        out = subprocess.run(["perf", "script", "-i", data, "-F", "ip,sym,dso"], capture_output=True, text=True,
                             check=True).stdout
    shares = collections.Counter()
    stack = []
    for line in out.splitlines() + [""]:
        if line.strip():
            stack.append(line.strip())
        elif stack:
            shares[classify(stack)] += 1
            stack = []
    total = sum(shares.values())
    for name, n in shares.most_common():
        print(f"{100.0 * n / total:5.1f} %  {name}")
    print(f"{total} samples")


if __name__ == "__main__":
    main()

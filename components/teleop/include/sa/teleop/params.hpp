#pragma once
// Reading the shared teleoperation parameter blocks from a component's params.
#include "sa/common/params.hpp"
#include "sa/teleop/link_fault.hpp"
#include "sa/teleop/tdpa.hpp"

namespace sa::teleop {

// `tdpa: true|false` or `tdpa: {enabled, max_alpha, max_beta, drift_bleed_rate}`.
TdpaConfig read_tdpa(Params& p, bool default_enabled);
// `link: {delay_ms, jitter_ms, loss, seed}` (absent: no fault).
LinkFaultConfig read_link_fault(Params& p);

}  // namespace sa::teleop

#include "sa/teleop/params.hpp"

namespace sa::teleop {

TdpaConfig read_tdpa(Params& p, bool default_enabled) {
  TdpaConfig c;
  c.enabled = default_enabled;
  if (!p.has("tdpa")) {
    p.raw("tdpa");
    return c;
  }
  YAML::Node n = p.raw("tdpa");
  if (n.IsScalar()) {
    c.enabled = p.get_bool("tdpa", default_enabled);
    return c;
  }
  Params t = p.sub("tdpa");
  c.enabled = t.get_bool("enabled", default_enabled);
  c.max_alpha = t.get("max_alpha", c.max_alpha, 0.0);
  c.max_beta = t.get("max_beta", c.max_beta, 0.0);
  c.drift_bleed_rate = t.get("drift_bleed_rate", c.drift_bleed_rate, 0.0, 100.0);
  t.finish();
  return c;
}

LinkFaultConfig read_link_fault(Params& p) {
  LinkFaultConfig c;
  Params l = p.sub("link");
  c.delay_s = l.get("delay_ms", 0.0, 0.0, 1000.0) * 1e-3;
  c.jitter_s = l.get("jitter_ms", 0.0, 0.0, 1000.0) * 1e-3;
  c.loss = l.get("loss", 0.0, 0.0, 1.0);
  c.seed = static_cast<uint64_t>(l.get_int("seed", 1, 0));
  l.finish();
  return c;
}

}  // namespace sa::teleop

// `sa skill`: the skill library from the command line.
//   sa skill list   [--plugin-path DIR ...]                 built-ins + plugins (no DDS)
//   sa skill check  FILE.so                                 load a plugin in a child process: its skills or its crash
//   sa skill select NAME [--set key=value ...] [--domain N] [--timeout S]
//   sa skill show   [--domain N] [--timeout S]              the running skill of a graph
//   sa skill show   NAME [--plugin-path DIR ...]            one skill: parameters, units (no DDS)
// select publishes a SkillCommand and waits for the skill library's skill_switch or
// skill_rejected event with the same request_id; show reads sa/skill/status (state QoS,
// transient local). Exit status: 0 done, 1 rejected, 2 bad arguments, 3 nobody answered.
#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "sa/common/error.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/participant.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/skill_library/builtin_skills.hpp"
#include "sa/skill_library/skill_library.hpp"
#include "sa/tools/command.hpp"

namespace {

namespace sk = sa::skill_library;

constexpr int kExitRejected = 1;
constexpr int kExitNoAnswer = 3;

std::string num(double v) { return fmt::format("{:g}", v); }

// Catalog with the built-ins and every plugin on the search path; load errors to stderr.
sk::SkillCatalog load_catalog(const std::vector<std::string>& plugin_paths, std::vector<std::string>& search,
                              bool quiet = false) {
  sk::SkillCatalog catalog;
  search = sk::skill_search_path(plugin_paths);
  const auto scan = catalog.load_plugins(search);
  if (!quiet) {
    for (const auto& e : scan.errors) std::fprintf(stderr, "warning: %s\n", e.c_str());
  }
  return catalog;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// One skill: name, version, origin, description, axes and a parameter table with units.
std::string describe(const sk::SkillDescriptor& d) {
  std::string out = fmt::format("{} {}{}  [{}]\n", d.name, d.version, d.name == sk::kDefaultSkill ? " (default)" : "",
                                d.origin);
  out += fmt::format("  {}\n", d.description);
  out += fmt::format("  uses axes: {}  (f_ff, EE frame; the follower applies the axes its lambda2 selects)\n",
                     d.uses_axes.empty() ? "none" : d.uses_axes);
  if (d.params.empty()) return out + "  no parameters\n";
  out += fmt::format("  {:<12} {:>10} {:>10} {:>10}  {:<5} {}\n", "parameter", "default", "min", "max", "unit",
                     "description");
  for (const auto& p : d.params) {
    out += fmt::format("  {:<12} {:>10} {:>10} {:>10}  {:<5} {}\n", p.name, num(p.default_value), num(p.min),
                       num(p.max), p.unit, p.description);
  }
  return out;
}

void run_list(const std::vector<std::string>& plugin_paths) {
  std::vector<std::string> search;
  const sk::SkillCatalog catalog = load_catalog(plugin_paths, search);
  size_t plugins = 0;
  for (const auto& d : catalog.skills()) plugins += d.origin != "built-in" ? 1 : 0;
  std::string out = fmt::format("{} skills ({} built-in, {} from plugins); plugin path: {}\n", catalog.size(),
                                catalog.size() - plugins, plugins,
                                search.empty() ? "(none: --plugin-path or SA_SKILL_PATH)" : join(search, ":"));
  for (const auto& d : catalog.skills()) out += "\n" + describe(d);
  std::fputs(out.c_str(), stdout);
  sa::tools::set_exit_code(0);
}

// The plugin is loaded in a child process only: a crash there is a report, not ours.
void run_check(const std::string& file) {
  const auto r = sk::SkillCatalog::check_plugin(file);
  if (!r.ok) {
    std::fprintf(stderr, "error: %s\n", r.error.c_str());
    sa::tools::set_exit_code(1);
    return;
  }
  std::string out = fmt::format("{}: ok, {} skill{}\n", file, r.skills.size(), r.skills.size() == 1 ? "" : "s");
  for (const auto& d : r.skills) out += "\n" + describe(d);
  std::fputs(out.c_str(), stdout);
  sa::tools::set_exit_code(0);
}

// "key=value" -> (key, number); ConfigError (exit 2) when malformed.
std::pair<std::string, double> parse_assignment(const std::string& item) {
  const size_t eq = item.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw sa::ConfigError(fmt::format("--set '{}': expected key=value, e.g. --set angle_rx=0.5", item));
  }
  const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
    throw sa::ConfigError(fmt::format("--set '{}': '{}' is not a finite number", item, text));
  }
  if (key.size() > 31) throw sa::ConfigError(fmt::format("--set '{}': parameter names have at most 31 characters", item));
  return {key, v};
}

struct DdsOptions {
  uint32_t domain = 0;
  double timeout_s = 5.0;
};

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

struct StatusCopy {
  std::string skill, version, source;
  uint64_t hash = 0;
  int64_t stamp_ns = 0;
  std::vector<std::pair<std::string, double>> params;
  std::vector<std::string> available;
};

StatusCopy copy_status(const sa_msg_SkillStatus& s) {
  StatusCopy c;
  c.skill = s.skill;
  c.version = s.version;
  c.source = s.header.source;
  c.hash = s.params_hash;
  c.stamp_ns = s.header.stamp_ns;
  for (uint32_t i = 0; i < s.params._length; ++i) c.params.emplace_back(s.params._buffer[i].key, s.params._buffer[i].value);
  for (uint32_t i = 0; i < s.available._length; ++i) c.available.emplace_back(s.available._buffer[i]);
  return c;
}

std::string format_status(const StatusCopy& s) {
  std::vector<std::string> search;
  const sk::SkillCatalog catalog = load_catalog({}, search, true);  // for units and ranges only
  const sk::SkillDescriptor* d = catalog.find(s.skill);
  std::string out = fmt::format("skill {} {}  params_hash {:016x}  (component {})\n", s.skill, s.version, s.hash,
                                s.source);
  for (const auto& [k, v] : s.params) {
    const sk::ParamSpec* spec = nullptr;
    if (d) {
      for (const auto& p : d->params) {
        if (p.name == k) spec = &p;
      }
    }
    if (spec) {
      out += fmt::format("  {:<12} = {:<12} {:<5} [{}, {}]{}\n", k, fmt::format("{:.10g}", v), spec->unit,
                         num(spec->min), num(spec->max), v == spec->default_value ? "" : "  (default " +
                                                                                              num(spec->default_value) + ")");
    } else {
      out += fmt::format("  {:<12} = {:.10g}\n", k, v);
    }
  }
  if (s.params.empty()) out += "  no parameters\n";
  out += "available: " + join(s.available, ", ") + "\n";
  return out;
}

// Waits for the status with `hash` (or any status when hash is 0).
std::optional<StatusCopy> read_status(sa::dds::Participant& p, double timeout_s, uint64_t hash = 0) {
  sa::dds::Reader<sa_msg_SkillStatus> reader(p, sa::dds::topics::skill_status());
  std::optional<StatusCopy> found;
  wait_until(
      [&] {
        reader.take_each([&](const sa_msg_SkillStatus& s, const dds_sample_info_t&) {
          if (hash == 0 || s.params_hash == hash) found = copy_status(s);
        });
        return found.has_value();
      },
      timeout_s);
  return found;
}

std::string no_answer(const std::string& what, const DdsOptions& o) {
  return fmt::format(
      "{} in DDS domain {} within {:g} s: is a graph with a skill_library running on this domain? "
      "(sa launch deployment/....yaml; pick the domain with --domain or SA_DOMAIN)",
      what, o.domain, o.timeout_s);
}

void run_select(const std::string& skill, const std::vector<std::string>& sets, const DdsOptions& o) {
  std::vector<std::pair<std::string, double>> params;
  for (const auto& s : sets) params.push_back(parse_assignment(s));
  if (params.size() > 64) throw sa::ConfigError("at most 64 --set items");
  if (skill.size() > 31) throw sa::ConfigError("skill names have at most 31 characters");

  sa::dds::Participant participant(sa::dds::default_domain_config(o.domain));
  sa::dds::Writer<sa_msg_SkillCommand> writer(participant, sa::dds::topics::skill_command(), {}, "sa-skill");
  sa::dds::Reader<sa_msg_Event> events(participant, sa::dds::topics::event());
  if (!wait_until([&] { return writer.matched_readers() > 0; }, o.timeout_s)) {
    std::fprintf(stderr, "error: %s\n", no_answer("no skill_library is listening on sa/skill/command", o).c_str());
    sa::tools::set_exit_code(kExitNoAnswer);
    return;
  }
  const uint64_t request_id = (static_cast<uint64_t>(getpid()) << 32) ^ static_cast<uint64_t>(sa::monotonic_now_ns());
  std::vector<sa_msg_Parameter> buffer(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    sa::copy_string(buffer[i].key, params[i].first);
    buffer[i].value = params[i].second;
  }
  sa_msg_SkillCommand cmd{};
  sa::copy_string(cmd.skill, skill);
  cmd.params._buffer = buffer.data();
  cmd.params._length = cmd.params._maximum = static_cast<uint32_t>(buffer.size());
  cmd.params._release = false;
  cmd.request_id = request_id;
  if (!writer.publish(cmd, sa::wall_now_ns())) throw sa::RuntimeError("could not write the skill command");

  const std::string key = "request_id=" + std::to_string(request_id) + " ";
  std::string kind, detail;
  wait_until(
      [&] {
        events.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
          const std::string d = e.detail;
          const std::string k = e.kind;
          if ((k == "skill_switch" || k == "skill_rejected") && d.rfind(key, 0) == 0 && kind.empty()) {
            kind = k;
            detail = d;
          }
        });
        return !kind.empty();
      },
      o.timeout_s);
  if (kind.empty()) {
    std::fprintf(stderr, "error: %s\n", no_answer("the skill_library did not answer request " +
                                                      std::to_string(request_id), o).c_str());
    sa::tools::set_exit_code(kExitNoAnswer);
    return;
  }
  if (kind == "skill_rejected") {
    const size_t r = detail.find(" reason=");
    std::fprintf(stderr, "error: rejected: %s\n(the running skill keeps running)\n",
                 r == std::string::npos ? detail.c_str() : detail.c_str() + r + 8);
    sa::tools::set_exit_code(kExitRejected);
    return;
  }
  const sa::KeyValues kv = sa::parse_key_values(detail);
  auto get = [&](const char* k) {
    auto it = kv.find(k);
    return it == kv.end() ? std::string() : it->second;
  };
  std::printf("%s skill %s %s (params_hash %s)\n", get("switched") == "1" ? "switched to" : "updated",
              get("skill").c_str(), get("version").c_str(), get("params_hash").c_str());
  const uint64_t hash = std::strtoull(get("params_hash").c_str(), nullptr, 16);
  if (auto st = read_status(participant, 1.0, hash)) std::fputs(format_status(*st).c_str(), stdout);
  sa::tools::set_exit_code(0);
}

void run_describe(const std::string& name, const std::vector<std::string>& plugin_paths) {
  std::vector<std::string> search;
  const sk::SkillCatalog catalog = load_catalog(plugin_paths, search);
  const sk::SkillDescriptor* d = catalog.find(name);
  if (d == nullptr) throw sa::ConfigError(fmt::format("unknown skill '{}' (known: {})", name, catalog.names()));
  std::fputs(describe(*d).c_str(), stdout);
  sa::tools::set_exit_code(0);
}

void run_show(const DdsOptions& o) {
  sa::dds::Participant participant(sa::dds::default_domain_config(o.domain));
  const auto st = read_status(participant, o.timeout_s);
  if (!st) {
    std::fprintf(stderr, "error: %s\n", no_answer("no skill status on sa/skill/status", o).c_str());
    sa::tools::set_exit_code(kExitNoAnswer);
    return;
  }
  std::fputs(format_status(*st).c_str(), stdout);
  sa::tools::set_exit_code(0);
}

void add_dds_options(CLI::App* c, DdsOptions& o) {
  c->add_option("--domain", o.domain, "DDS domain of the running graph (default: $SA_DOMAIN or 42)")
      ->capture_default_str();
  c->add_option("--timeout", o.timeout_s, "Seconds to wait for an answer")->capture_default_str()->check(
      CLI::PositiveNumber);
}

void setup(CLI::App& app) {
  auto* skill = app.add_subcommand("skill", "List skills, select the running skill and set its parameters");
  skill->require_subcommand(1);

  auto plugin_paths = std::make_shared<std::vector<std::string>>();
  auto* list = skill->add_subcommand("list", "Built-in skills and plugins on the search path, with their parameters");
  list->add_option("--plugin-path", *plugin_paths,
                   "Directory with libsa_skill_<name>.so plugins (repeatable; $SA_SKILL_PATH is searched too)");
  list->callback([plugin_paths] { run_list(*plugin_paths); });

  auto check_file = std::make_shared<std::string>();
  auto* check = skill->add_subcommand(
      "check", "Load a skill plugin in a child process and print its skills, or how it failed (exit 1)");
  check->add_option("file", *check_file, "Plugin library (libsa_skill_<name>.so)")->required()->check(CLI::ExistingFile);
  check->callback([check_file] { run_check(*check_file); });

  auto name = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto sel_opts = std::make_shared<DdsOptions>();
  sel_opts->domain = sa::runtime::default_domain();
  auto* select = skill->add_subcommand("select", "Select the running skill of a running graph and set parameters");
  select->add_option("name", *name, "Skill name (see sa skill list)")->required();
  select->add_option("--set", *sets, "Parameter: key=value (repeatable), e.g. --set angle_rx=0.5");
  add_dds_options(select, *sel_opts);
  select->callback([name, sets, sel_opts] { run_select(*name, *sets, *sel_opts); });

  auto show_opts = std::make_shared<DdsOptions>();
  show_opts->domain = sa::runtime::default_domain();
  auto show_name = std::make_shared<std::string>();
  auto show_paths = std::make_shared<std::vector<std::string>>();
  auto* show = skill->add_subcommand(
      "show", "The running skill of a running graph and its parameters; with NAME, that skill's parameters and units");
  show->add_option("name", *show_name, "A skill of the library (no running graph needed)");
  show->add_option("--plugin-path", *show_paths, "Directory with libsa_skill_<name>.so plugins (with NAME)");
  add_dds_options(show, *show_opts);
  show->callback([show_opts, show_name, show_paths] {
    if (show_name->empty()) {
      run_show(*show_opts);
    } else {
      run_describe(*show_name, *show_paths);
    }
  });
}

}  // namespace

SA_COMMAND(skill, 60, setup);

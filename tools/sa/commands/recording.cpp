// sa recording info FILE [--json] [--fast] | recover FILE [--out OUT] | play FILE [--rate R] [--topics ...]
//
// Exit codes of info and recover: 0 the data is sound (recover: nothing lost beyond the
// cut tail a crash leaves); 1 info: no usable summary (run recover); 2 usage error;
// 3 info: the data is damaged or disagrees with the summary, recover: data was lost.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sa/common/error.hpp"
#include "sa/dds/participant.hpp"
#include "sa/logger/player.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/logger/recording_recover.hpp"
#include "sa/logger/recording_writer.hpp"
#include "sa/logger/topic_filter.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/tools/command.hpp"

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

// Distinct exit code for damaged data / data lost.
constexpr int kExitDataLoss = 3;

struct InfoArgs {
  std::string file;
  bool json = false;
  bool fast = false;
};

struct RecoverArgs {
  std::string file, out;
  bool no_backup = false;
  bool no_staging = false;
  bool json = false;
};

struct PlayArgs {
  std::string file;
  double rate = 1.0;
  std::string topics, exclude = "sa/command";
  double start_s = 0, duration_s = 0;
  bool loop = false;
  bool allow_commands = false, force = false;
  uint32_t domain = 0;
  double wait_s = 1.0;
  bool quiet = false;
};

int run_info(const InfoArgs& a) {
  const auto s = sa::logger::summarize_recording(a.file, !a.fast);
  if (a.json) {
    std::printf("%s", sa::logger::format_json(s).c_str());
  } else {
    std::printf("%s", sa::logger::format_table(s).c_str());
  }
  if (!s.has_summary) return 1;
  if (!s.problems.empty()) {
    std::fprintf(stderr, "%s: damaged: %zu problems (run `sa recording recover %s`)\n", a.file.c_str(),
                 s.problems.size(), a.file.c_str());
    return kExitDataLoss;
  }
  return 0;
}

nlohmann::ordered_json episode_losses_json(const sa::logger::RecordingRecoverReport& rep) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& e : rep.episode_losses)
    j.push_back({{"index", e.index}, {"recorded", e.recorded}, {"recovered", e.recovered}, {"health", e.health_after}});
  return j;
}

int run_recover(const RecoverArgs& a) {
  const fs::path in = a.file;
  const fs::path out = a.out.empty() ? in : fs::path(a.out);
  if (fs::is_directory(out)) throw sa::ConfigError("--out " + out.string() + " is a directory: give a file name");
  const bool in_place = fs::weakly_canonical(out) == fs::weakly_canonical(in);
  const fs::path staging = sa::logger::staging_path(in);
  const bool had_staging = fs::exists(staging) && !a.no_staging;
  if (in_place && !a.no_backup) {
    const fs::path backup = in.string() + ".bak";
    fs::copy_file(in, backup, fs::copy_options::overwrite_existing);
    std::fprintf(stderr, "original kept as %s\n", backup.c_str());
  }
  sa::logger::RecordingRecoverOptions o;
  o.merge_staging = !a.no_staging;
  const auto rep = sa::logger::recover_recording(in, out, o);
  if (had_staging) {
    // The episode is in the recovered file now; keep the staging file only as a backup.
    std::error_code ec;
    if (a.no_backup) {
      fs::remove(staging, ec);
    } else {
      fs::rename(staging, staging.string() + ".bak", ec);
    }
  }
  if (a.json) {
    const nlohmann::ordered_json j = {{"file", in.string()},
                                      {"out", out.string()},
                                      {"messages", rep.messages},
                                      {"chunks", rep.main.chunks},
                                      {"bad_chunks", rep.main.bad_chunks},
                                      {"truncated_bytes", rep.main.truncated_bytes},
                                      {"staged_messages", rep.staged_messages},
                                      {"dropped_partial", rep.dropped_partial},
                                      {"episodes", rep.episodes},
                                      {"stop_reason", rep.main.stop_reason},
                                      {"data_lost", rep.data_lost()},
                                      {"lost_messages", rep.main.lost_messages()},
                                      {"dropped_chunks", rep.main.bad_chunks},
                                      {"duplicate_chunks", rep.main.duplicate_chunks.size()},
                                      {"duplicate_messages", rep.main.duplicate_messages},
                                      {"episodes_damaged", episode_losses_json(rep)},
                                      {"damage", rep.main.damage_text()}};
    std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
  } else {
    std::printf("recovered %llu messages into %s (%llu complete chunks kept, %llu damaged dropped, %llu bytes cut; %s)\n",
                static_cast<unsigned long long>(rep.messages), out.c_str(),
                static_cast<unsigned long long>(rep.main.chunks), static_cast<unsigned long long>(rep.main.bad_chunks),
                static_cast<unsigned long long>(rep.main.truncated_bytes), rep.main.stop_reason.c_str());
    if (rep.staging) {
      std::printf("merged the interrupted episode from %s: %llu messages (health: bad, logger_crash)\n",
                  staging.c_str(), static_cast<unsigned long long>(rep.staged_messages));
    }
    std::printf("%llu episodes in the recovered file\n", static_cast<unsigned long long>(rep.episodes));
    const std::string damage = rep.main.damage_text();
    if (!damage.empty()) std::printf("%s", damage.c_str());
    for (const auto& e : rep.episode_losses) {
      std::printf("episode %u: %llu of %llu messages recovered; health now: %s\n", e.index,
                  static_cast<unsigned long long>(e.recovered), static_cast<unsigned long long>(e.recorded),
                  e.health_after.c_str());
    }
  }
  if (rep.data_lost()) {
    std::fprintf(stderr,
                 "%s: data lost: %llu messages known lost, %llu damaged chunks dropped, %zu episodes marked bad\n",
                 in.c_str(), static_cast<unsigned long long>(rep.main.lost_messages()),
                 static_cast<unsigned long long>(rep.main.bad_chunks), rep.episode_losses.size());
    return kExitDataLoss;
  }
  return 0;
}

int run_play(const PlayArgs& a) {
  sa::logger::PlayOptions o;
  o.rate = a.rate;
  o.topics = sa::logger::split_list(a.topics);
  o.exclude = sa::logger::split_list(a.exclude);
  // An explicitly requested topic wins over the default exclusion of sa/command.
  for (const auto& t : o.topics) {
    std::erase_if(o.exclude, [&](const std::string& e) { return e == t; });
  }
  o.start_s = a.start_s;
  o.duration_s = a.duration_s;
  o.loop = a.loop;
  o.allow_commands = a.allow_commands;
  o.force = a.force;
  o.discovery_wait_s = a.wait_s;
  o.stop = &g_stop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool tty = isatty(STDERR_FILENO) && !a.quiet;
  if (!a.quiet) {
    o.on_progress = [tty](const sa::logger::PlayProgress& p) {
      std::fprintf(stderr, "%s%7.2f / %.2f s  %llu messages%s", tty ? "\r\033[K" : "", p.t_s, p.total_s,
                   static_cast<unsigned long long>(p.messages), tty ? "" : "\n");
    };
  }
  const uint32_t domain = a.domain != 0 ? a.domain : sa::runtime::default_domain();
  sa::dds::Participant participant(sa::dds::default_domain_config(domain));
  const auto rep = sa::logger::play_recording(a.file, participant, o);
  if (tty) std::fprintf(stderr, "\n");
  if (!a.quiet) {
    std::printf("played %llu messages on %zu topics in %.2f s (domain %u, rate %.2fx, worst lateness %.2f ms, timeline slipped %.1f ms)\n",
                static_cast<unsigned long long>(rep.messages), rep.topics.size(), rep.wall_s, domain, a.rate,
                rep.max_late_ms, rep.slipped_ms);
    if (!rep.skipped_topics.empty()) {
      std::string s;
      for (const auto& t : rep.skipped_topics) s += (s.empty() ? "" : ", ") + t;
      std::printf("not played: %s\n", s.c_str());
    }
    if (!rep.command_topics.empty()) {
      std::printf("command topics left out (they would drive live arms; --allow-commands plays them): %zu\n",
                  rep.command_topics.size());
    }
    if (rep.rejected) std::printf("%llu samples rejected by their type\n", static_cast<unsigned long long>(rep.rejected));
  }
  return rep.rejected ? 1 : 0;
}

void setup(CLI::App& app) {
  auto* rec = app.add_subcommand("recording", "Inspect, repair and replay recordings (MCAP)");
  rec->require_subcommand(1);

  auto i = std::make_shared<InfoArgs>();
  auto* info = rec->add_subcommand(
      "info", "Topics, counts, duration and episodes of a recording, verified against the data (exit 3: damaged)");
  info->add_option("file", i->file, "Recording (.mcap)")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", i->json, "Machine-readable output");
  info->add_flag("--fast", i->fast, "Read only the summary (do not verify CRCs and the summary against the data)");
  info->callback([i] { sa::tools::set_exit_code(run_info(*i)); });

  auto r = std::make_shared<RecoverArgs>();
  auto* recover = rec->add_subcommand(
      "recover",
      "Rewrite a truncated or damaged recording into a valid one; episodes that lost data become bad (exit 3)");
  recover->add_option("file", r->file, "Damaged recording")->required()->check(CLI::ExistingFile);
  recover->add_option("--out", r->out, "Write here instead of replacing FILE");
  recover->add_flag("--no-backup", r->no_backup, "Do not keep FILE.bak when replacing FILE");
  recover->add_flag("--no-staging", r->no_staging, "Ignore an interrupted episode's staging file");
  recover->add_flag("--json", r->json, "Machine-readable output");
  recover->callback([r] { sa::tools::set_exit_code(run_recover(*r)); });

  auto p = std::make_shared<PlayArgs>();
  auto* play = rec->add_subcommand("play", "Republish a recording onto DDS with its original timing");
  play->add_option("file", p->file, "Recording (.mcap)")->required()->check(CLI::ExistingFile);
  play->add_option("--rate", p->rate, "Playback speed factor")->check(CLI::PositiveNumber)->capture_default_str();
  play->add_option("--topics", p->topics, "Comma-separated topics or globs (default: all project topics)");
  play->add_option("--exclude", p->exclude, "Comma-separated globs not to play")->capture_default_str();
  play->add_option("--start", p->start_s, "Skip this many seconds of the recording");
  play->add_option("--duration", p->duration_s, "Play at most this many seconds");
  play->add_flag("--loop", p->loop, "Start over at the end");
  play->add_flag("--allow-commands", p->allow_commands,
                 "Also play command topics (torque commands, setpoints, skill wrench, commands); refused where a "
                 "follower controller runs");
  play->add_flag("--force", p->force, "With --allow-commands: play even where a follower controller runs");
  play->add_option("--domain", p->domain, "DDS domain (default $SA_DOMAIN or 42)");
  play->add_option("--wait", p->wait_s, "Seconds for subscribers to discover the writers first")->capture_default_str();
  play->add_flag("--quiet", p->quiet, "No progress line");
  play->callback([p] { sa::tools::set_exit_code(run_play(*p)); });
}

}  // namespace

SA_COMMAND(recording, 61, setup);

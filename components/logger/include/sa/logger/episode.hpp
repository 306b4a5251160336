#pragma once
// Episodes: how trial events and episode commands open and close them, and the health
// verdict each committed episode gets. Pure logic (no DDS, no clock, no I/O).
//
// Control inputs:
//   sa/event  kind "trial_start"  detail "task=C method=shared operator=expert participant=0 seed=1"
//             kind "trial_end"    detail "... outcome=success t_entire_s=12.3"
//   sa/command Command{target: logger name | "logger" | "*", verb: "episode",
//             args: "start|stop|discard [key=value ...]"}
// Every key=value of a trial_start/trial_end detail or of a command becomes an episode tag.
//
// Health: an episode is "ok" unless, during it, samples were lost (any stream), a
// component counted deadline misses, a stale-input / watchdog / safety / rejected-input
// event came, the logger had to drop samples, or a stream with a nominal rate delivered
// less than `rate_fraction` of it. The verdict text is "ok" or "bad: <reason>; <reason>".
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sa/common/key_values.hpp"

namespace sa::logger {

enum class EpisodeCommand { start, stop, discard };
enum class EpisodeSource { trial, command };
std::string_view to_string(EpisodeCommand c);
std::string_view to_string(EpisodeSource s);

struct EpisodeAction {
  EpisodeCommand command = EpisodeCommand::start;
  EpisodeSource source = EpisodeSource::command;
  KeyValues tags;           // from the event detail or the command arguments
  uint64_t request_id = 0;  // Command.request_id (0 for events)
  int64_t stamp_ns = 0;     // header.stamp_ns of the event/command
};

// Parses Command.args ("start task=C operator=alice"). Returns nullopt and sets `error`
// for an unknown sub-command or none.
std::optional<EpisodeAction> parse_episode_command(std::string_view args, uint64_t request_id, int64_t stamp_ns,
                                                   std::string& error);

// trial_start -> start, trial_end -> stop; nullopt for any other kind.
std::optional<EpisodeAction> episode_action_from_event(std::string_view kind, std::string_view detail,
                                                       int64_t stamp_ns);

// True when a command with this target is meant for a logger called `name`.
bool command_targets_logger(std::string_view target, std::string_view name) noexcept;

// Event kinds that make an episode bad: stale_input, safety_stop, input_rejected,
// feedback_lost and any kind containing "watchdog".
bool is_health_event(std::string_view kind) noexcept;

// One stream's share of an episode.
struct StreamEpisodeStats {
  std::string topic;
  uint64_t messages = 0;     // received during the episode
  uint64_t lost = 0;         // lost during the episode
  double nominal_hz = 0.0;   // 0: no rate check
};

struct HealthInput {
  double duration_s = 0.0;                  // episode length on the deployment clock
  std::vector<StreamEpisodeStats> streams;
  uint64_t deadline_misses = 0;             // sum over components during the episode
  std::map<std::string, uint64_t> events;   // health event kind -> count
  uint64_t logger_dropped = 0;              // samples the logger itself could not keep
  double rate_fraction = 0.9;               // a stream below this fraction of nominal is bad
  double min_duration_for_rate_s = 0.5;     // shorter episodes skip the rate check
};

struct HealthVerdict {
  bool ok = true;
  std::vector<std::string> reasons;  // human-readable, one per problem
  std::vector<std::string> codes;    // compact, no spaces: "lost:3", "rate:sa/camera/left/image:21.0<27.0"
  uint64_t lost = 0;

  // "ok" or "bad: lost 3 samples (sa/follower/joint_state 3); stale_input x1"
  std::string text() const;
  // "ok" or the codes joined by ',' (fits key=value event details).
  std::string compact() const;
};

HealthVerdict judge_health(const HealthInput& in);

// The metadata of a committed episode (MCAP Metadata record named "episode"): system keys
// index, source, opened_ns, closed_ns, duration_s, end_reason, health, health_codes, lost,
// deadline_misses, events, plus every tag (tags never override system keys).
std::map<std::string, std::string> episode_metadata(uint32_t index, EpisodeSource source, const KeyValues& tags,
                                                    int64_t opened_ns, int64_t closed_ns, std::string_view end_reason,
                                                    const HealthVerdict& verdict, const HealthInput& health);

}  // namespace sa::logger

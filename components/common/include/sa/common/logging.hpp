#pragma once
// One spdlog logger per process, named after the component or tool. Per-tick data
// never goes to the text log; it goes on topics.
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace sa {

// Creates (or replaces) the process default logger writing to stderr.
// Level from SA_LOG_LEVEL (trace|debug|info|warn|error), default info.
std::shared_ptr<spdlog::logger> init_logging(const std::string& name);

// A named child logger sharing the process sink (e.g. one per component).
std::shared_ptr<spdlog::logger> make_logger(const std::string& name);

}  // namespace sa

// A plugin whose static constructor crashes while the library is being loaded (before any
// entry point is looked up): the process that dlopens it dies unless that is a child.
#include <csignal>

#include "sa/skill_library/skill.hpp"

namespace {

struct Boom {
  Boom() { std::raise(SIGABRT); }
} g_boom;

void register_nothing(sa::skill_library::SkillSink&) {}

}  // namespace

SA_SKILL_PLUGIN(register_nothing)

// A plugin whose registration function crashes (a null write), for the checked load:
// `sa skill list` must survive it and report it.
#include "sa/skill_library/skill.hpp"

namespace {

int* volatile g_nowhere = nullptr;  // volatile: the compiler cannot see that it is null

void register_crash(sa::skill_library::SkillSink&) { *g_nowhere = 1; }

}  // namespace

SA_SKILL_PLUGIN(register_crash)

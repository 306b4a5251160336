// A plugin built against another skill ABI: the library must refuse it with a reason.
extern "C" __attribute__((visibility("default"))) int sa_skill_plugin_abi() { return 999; }
extern "C" __attribute__((visibility("default"))) void sa_register_skills(void*) {}

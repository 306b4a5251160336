// A shared library named like a plugin that exports no entry points.
extern "C" __attribute__((visibility("default"))) int sa_something_else() { return 1; }

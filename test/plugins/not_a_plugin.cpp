// A shared library without the entry points of ast/plugin.h.
extern "C" __attribute__((visibility("default"))) int some_other_library_function(int x) { return x + 1; }

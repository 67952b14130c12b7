// A valid shared library without the mavplan entry points.
extern "C" __attribute__((visibility("default"))) int mavplan_test_not_a_plugin_answer() { return 42; }

// A plugin that needs a function no library defines, e.g. one built against a newer
// dependency. dlopen(RTLD_NOW) fails with "undefined symbol: mavplan_test_undefined_function".
#include <mavplan/plugin.hpp>

extern "C" int mavplan_test_undefined_function(int);

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (undefined symbol)";
  return manifest;
}

}  // namespace

extern "C" MAVPLAN_PLUGIN_EXPORT int mavplan_test_uses_undefined(int x) {
  return mavplan_test_undefined_function(x);
}

MAVPLAN_DECLARE_PLUGIN(makeManifest)

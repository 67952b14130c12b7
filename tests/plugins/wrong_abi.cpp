// Claims a future plugin ABI. The loader must refuse it from the plain-C ABI record alone and
// never call the manifest function (whose C++ types would not match).
#include <cstdlib>
#include <mavplan/plugin.hpp>

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan_plugin_abi_info* mavplan_plugin_abi() {
  static const mavplan_plugin_abi_info info{MAVPLAN_PLUGIN_ABI_VERSION + 100, "99.0.0",
                                            MAVPLAN_OMPL_VERSION_STRING, _GLIBCXX_USE_CXX11_ABI};
  return &info;
}

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan::PluginManifest* mavplan_plugin_manifest() {
  std::abort();  // reading the manifest of an incompatible library is the bug under test
}

// Claims to be built against another OMPL: OMPL's classes may differ in layout, so the loader
// must refuse it before calling the manifest function.
#include <cstdlib>
#include <mavplan/plugin.hpp>

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan_plugin_abi_info* mavplan_plugin_abi() {
  static const mavplan_plugin_abi_info info{MAVPLAN_PLUGIN_ABI_VERSION, MAVPLAN_VERSION_STRING, "0.0.1",
                                            _GLIBCXX_USE_CXX11_ABI};
  return &info;
}

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan::PluginManifest* mavplan_plugin_manifest() { std::abort(); }

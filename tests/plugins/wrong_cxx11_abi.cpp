// Claims the other libstdc++ std::string ABI (_GLIBCXX_USE_CXX11_ABI): every std::string in
// the manifest would be misread, so the loader must refuse it before calling the manifest.
#include <cstdlib>
#include <mavplan/plugin.hpp>

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan_plugin_abi_info* mavplan_plugin_abi() {
  static const mavplan_plugin_abi_info info{MAVPLAN_PLUGIN_ABI_VERSION, MAVPLAN_VERSION_STRING,
                                            MAVPLAN_OMPL_VERSION_STRING, _GLIBCXX_USE_CXX11_ABI ? 0u : 1u};
  return &info;
}

extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan::PluginManifest* mavplan_plugin_manifest() { std::abort(); }

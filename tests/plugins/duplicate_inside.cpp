// Offers test::DupInside twice in one library.
#include "dup_sampler.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (duplicate inside)";
  manifest.classes.push_back(mavplan_test::dupSampler("test::DupInside", "first"));
  manifest.classes.push_back(mavplan_test::dupSampler("test::DupInside", "second"));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

// Offers test::DupSampler, like duplicate_a.cpp: a catalog over both is ambiguous.
#include "dup_sampler.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (duplicate b)";
  manifest.classes.push_back(mavplan_test::dupSampler("test::DupSampler", "duplicate b"));
  manifest.classes.push_back(mavplan_test::dupSampler("test::OnlyInB", "unique to duplicate b"));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

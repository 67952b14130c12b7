// Offers test::DupSampler, like duplicate_b.cpp: a catalog over both is ambiguous.
#include "dup_sampler.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (duplicate a)";
  manifest.classes.push_back(mavplan_test::dupSampler("test::DupSampler", "duplicate a"));
  manifest.classes.push_back(mavplan_test::dupSampler("test::OnlyInA", "unique to duplicate a"));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

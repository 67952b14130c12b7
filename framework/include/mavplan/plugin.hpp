#pragma once
// What a plugin library offers, declared by the library itself (the binary is its own
// manifest, as in tesseract's loader), so no separate description file can drift.
//
// A plugin library defines a function returning its PluginManifest and names it once:
//
//   static mavplan::PluginManifest makeManifest() { ... }
//   MAVPLAN_DECLARE_PLUGIN(makeManifest)
//
// The macro exports two C symbols: `mavplan_plugin_abi` (plain C data, safe to read from a
// library built against any version) and `mavplan_plugin_manifest` (C++ types, read only
// after the ABI check passed). Nothing runs at dlopen time: the manifest is built on first
// call, never by static initialisation. See docs/plugins.md.
#include <mavplan/params.hpp>
#include <mavplan/planning_context.hpp>
#include <mavplan/version.hpp>

#include <ompl/config.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

// OMPL's version as "major.minor.patch", from the numeric macros of <ompl/config.h>: some
// distributions (Debian's OMPL 1.5.2) ship OMPL_VERSION as "", which would make every OMPL
// look the same to the loader.
#define MAVPLAN_DETAIL_STR2(x) #x
#define MAVPLAN_DETAIL_STR(x) MAVPLAN_DETAIL_STR2(x)
#define MAVPLAN_OMPL_VERSION_STRING      \
  MAVPLAN_DETAIL_STR(OMPL_MAJOR_VERSION) \
  "." MAVPLAN_DETAIL_STR(OMPL_MINOR_VERSION) "." MAVPLAN_DETAIL_STR(OMPL_PATCH_VERSION)

namespace ompl::base {
class Planner;
class SpaceInformation;
class StateSampler;
class StateSpace;
}  // namespace ompl::base

namespace mavplan {

class ObstacleMap;
class DroneInterface;

enum class PluginKind { Planner, Sampler, Map, Drone };
const char* toString(PluginKind kind);

using PlannerFactory = std::function<std::shared_ptr<ompl::base::Planner>(
    const std::shared_ptr<ompl::base::SpaceInformation>& si, const PlanningContext& context)>;
using StateSamplerAllocatorFn =
    std::function<std::shared_ptr<ompl::base::StateSampler>(const ompl::base::StateSpace*)>;
using SamplerFactory =
    std::function<StateSamplerAllocatorFn(const ParamValues& params, const PlanningContext& context)>;
using MapFactory = std::function<std::unique_ptr<ObstacleMap>(const ParamValues& params)>;
using DroneFactory = std::function<std::unique_ptr<DroneInterface>(const ParamValues& params)>;

// One type a library offers. Exactly the factory matching `kind` is set.
struct PluginClass {
  PluginKind kind = PluginKind::Planner;
  std::string type;         // e.g. "ompl::geometric::RRTstar", "mavplan::UniformSampler"
  std::string description;  // one line
  // Sampler, map and drone parameters. Planners declare theirs through OMPL's ParamSet
  // (declareParam), which the framework reads from a planner instance.
  std::vector<ParamSpec> params;
  PlannerFactory make_planner;
  SamplerFactory make_sampler;
  MapFactory make_map;
  DroneFactory make_drone;
};

struct PluginManifest {
  std::string library;  // a short human name, e.g. "OMPL geometric planners"
  std::vector<PluginClass> classes;
};

}  // namespace mavplan

extern "C" {
// Plain C so it can be read from a library of any version before trusting its C++ types.
struct mavplan_plugin_abi_info {
  std::uint32_t abi_version;      // MAVPLAN_PLUGIN_ABI_VERSION the library was built with
  const char* framework_version;  // MAVPLAN_VERSION_STRING the library was built with
  const char* ompl_version;       // MAVPLAN_OMPL_VERSION_STRING the library was built with
  std::uint32_t cxx11_abi;        // _GLIBCXX_USE_CXX11_ABI (std::string layout)
};
}

#define MAVPLAN_PLUGIN_EXPORT __attribute__((visibility("default")))

#define MAVPLAN_DECLARE_PLUGIN(make_manifest_function)                                              \
  extern "C" MAVPLAN_PLUGIN_EXPORT const mavplan_plugin_abi_info* mavplan_plugin_abi() {            \
    static const mavplan_plugin_abi_info info{MAVPLAN_PLUGIN_ABI_VERSION, MAVPLAN_VERSION_STRING,   \
                                              MAVPLAN_OMPL_VERSION_STRING, _GLIBCXX_USE_CXX11_ABI}; \
    return &info;                                                                                   \
  }                                                                                                 \
  extern "C" MAVPLAN_PLUGIN_EXPORT const ::mavplan::PluginManifest* mavplan_plugin_manifest() {     \
    static const ::mavplan::PluginManifest manifest = make_manifest_function();                     \
    return &manifest;                                                                               \
  }

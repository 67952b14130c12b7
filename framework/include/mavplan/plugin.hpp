#pragma once
// What a plugin library offers, declared by the library itself (the binary is its own
// manifest, as in tesseract's loader), so no separate description file can drift.
//
// A plugin library declares what it offers in one statement:
//
//   MAVPLAN_PLUGIN("lattice A*", mavplan::plannerClass<mavplan::AStar>("mavplan::AStar", "A* over ..."))
//
// (one class helper per kind below; several classes are separated by commas). A library that
// builds its class list in code defines a function returning its PluginManifest instead:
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
#include <type_traits>
#include <utility>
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

// ---- One-line class declarations, one per kind (used inside MAVPLAN_PLUGIN).

namespace detail {
inline PluginClass pluginClass(PluginKind kind, std::string type, std::string description,
                               std::vector<ParamSpec> params = {}) {
  PluginClass c;
  c.kind = kind;
  c.type = std::move(type);
  c.description = std::move(description);
  c.params = std::move(params);
  return c;
}
}  // namespace detail

// A planner type P, built as P(si, context), or P(si) when it takes no context. Its parameters
// are the ones it declares through OMPL's ParamSet (declareParam), read from an instance.
template <class P>
PluginClass plannerClass(std::string type, std::string description) {
  PluginClass c = detail::pluginClass(PluginKind::Planner, std::move(type), std::move(description));
  c.make_planner = [](const std::shared_ptr<ompl::base::SpaceInformation>& si,
                      const PlanningContext& context) -> std::shared_ptr<ompl::base::Planner> {
    if constexpr (std::is_constructible_v<P, const std::shared_ptr<ompl::base::SpaceInformation>&,
                                          const PlanningContext&>)
      return std::make_shared<P>(si, context);
    else
      return std::make_shared<P>(si);
  };
  return c;
}

// A sampler: `make` is called once per query with the validated params and returns the
// allocator the planner calls for each sampler it needs.
inline PluginClass samplerClass(std::string type, std::string description, std::vector<ParamSpec> params,
                                SamplerFactory make) {
  PluginClass c =
      detail::pluginClass(PluginKind::Sampler, std::move(type), std::move(description), std::move(params));
  c.make_sampler = std::move(make);
  return c;
}

// A sampler type S without parameters, built as S(space).
template <class S>
PluginClass samplerClass(std::string type, std::string description) {
  return samplerClass(
      std::move(type), std::move(description), {}, [](const ParamValues&, const PlanningContext&) {
        return StateSamplerAllocatorFn(
            [](const ompl::base::StateSpace* space) -> std::shared_ptr<ompl::base::StateSampler> {
              return std::make_shared<S>(space);
            });
      });
}

// A map: `make` builds one from the validated params.
inline PluginClass mapClass(std::string type, std::string description, std::vector<ParamSpec> params,
                            MapFactory make) {
  PluginClass c =
      detail::pluginClass(PluginKind::Map, std::move(type), std::move(description), std::move(params));
  c.make_map = std::move(make);
  return c;
}

// A drone type D, built as D(params).
template <class D>
PluginClass droneClass(std::string type, std::string description, std::vector<ParamSpec> params) {
  PluginClass c =
      detail::pluginClass(PluginKind::Drone, std::move(type), std::move(description), std::move(params));
  c.make_drone = [](const ParamValues& values) -> std::unique_ptr<DroneInterface> {
    return std::make_unique<D>(values);
  };
  return c;
}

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

// The whole declaration of a plugin library: its human name and its classes (helpers above).
#define MAVPLAN_PLUGIN(library_name, ...)                                                             \
  static ::mavplan::PluginManifest mavplan_detail_make_manifest() {                                   \
    return ::mavplan::PluginManifest{library_name, std::vector<::mavplan::PluginClass>{__VA_ARGS__}}; \
  }                                                                                                   \
  MAVPLAN_DECLARE_PLUGIN(mavplan_detail_make_manifest)

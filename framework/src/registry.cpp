#include <mavplan/registry.hpp>

#include <mavplan/config.hpp>
#include <mavplan/solve.hpp>

#include "probe_space.hpp"
#include "sampler_usage.hpp"

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace mavplan {

namespace fs = std::filesystem;

namespace {

// OMPL range suggestions: "min:step:max" or "min:max" for numbers, "a,b,c" for choices.
std::string checkRangeSuggestion(const std::string& suggestion, const std::string& value) {
  // OMPL parses numbers with lexical_cast, which takes "nan" and "inf": no planner parameter
  // means anything by them (a NaN range is never "out of range" either), so they are refused
  // whether or not the parameter declares a range.
  {
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (!value.empty() && *end == '\0' && !std::isfinite(v))
      return "expected a finite number, got '" + value + "'";
  }
  if (suggestion.empty()) return "";
  std::vector<std::string> parts;
  const char sep = suggestion.find(':') != std::string::npos ? ':' : ',';
  std::stringstream in(suggestion);
  for (std::string part; std::getline(in, part, sep);) parts.push_back(part);
  if (sep == ',') {
    for (const auto& p : parts)
      if (p == value) return "";
    return "unknown value '" + value + "'; accepted: " + joinList(parts);
  }
  if (parts.size() < 2) return "";
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0') return "expected a number, got '" + value + "'";
  const double lo = std::strtod(parts.front().c_str(), nullptr);
  const double hi = std::strtod(parts.back().c_str(), nullptr);
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << "value " << value << " out of range; accepted: [" << lo << ", " << hi
        << "] (OMPL's declared range)";
    return msg.str();
  }
  return "";
}

// Some OMPL planners (the informed ones: InformedRRTstar, SORRTstar, BITstar, ABITstar,
// AITstar, RRTstar with informed_sampling or sample_rejection) draw from OMPL's informed sampler
// and silently ignore the space's sampler allocator. A pairing that would be ignored is an
// error: one short probe solve in an empty unit cube shows whether the sampler is drawn from.
std::string samplerBypassed(const PlannerInstance& planner, const SamplerInstance& sampler) {
  auto si = makeProbeSpace();
  PlanningContext context;
  context.start = Vec3::Constant(0.1);
  context.goal = Vec3::Constant(0.9);
  context.bounds = Aabb{Vec3::Zero(), Vec3::Ones()};
  context.target_trajectory = {context.start, context.goal};
  auto samples = std::make_shared<std::uint64_t>(0);
  si->getStateSpace()->setStateSamplerAllocator(
      countingAllocator(makeSamplerAllocator(sampler.entry, sampler.params, context), samples));
  ConfiguredPlanner probe{makePlanner(planner.entry, si, context), &planner, {sampler.id, samples}};
  if (!applyOmplParams(*probe.planner, planner.params).empty()) return "";  // reported elsewhere
  // Stops at the first sample drawn, an exact solution (an informed planner solves the empty
  // cube at once without our sampler) or 2 s. Not a short time limit: on a loaded machine a
  // 50 ms probe was sometimes preempted before its first iteration and refused a valid pairing.
  SolveRequest request;
  request.time_limit_s = 2.0;
  request.stop_when = [samples] { return *samples > 0; };
  request.smooth = false;
  solve(probe, context, request);
  if (*samples > 0) return "";
  return "planner type '" + planner.type + "' never draws from sampler '" + sampler.id +
         "' (OMPL's informed planners use their own informed sampler); pair the sampler with a planner that "
         "uses the space's sampler (RRTstar without informed_sampling, RRTConnect, RRT, PRMstar, FMT, ...) "
         "or "
         "remove 'sampler:'";
}

}  // namespace

ompl::base::SpaceInformationPtr makeProbeSpace() {
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker([](const ompl::base::State*) { return true; });
  si->setup();
  return si;
}

std::string applyOmplParams(ompl::base::Planner& planner, const std::map<std::string, std::string>& params) {
  ompl::base::ParamSet& set = planner.params();
  for (const auto& [key, raw] : params) {
    if (!set.hasParam(key)) {
      std::vector<std::string> names;
      set.getParamNames(names);
      return "unknown parameter '" + key + "' for " + planner.getName() + "; valid: " + joinList(names);
    }
    ompl::base::GenericParam& param = set[key];
    std::string value = raw;
    const std::string suggestion = param.getRangeSuggestion();
    // OMPL's bool parameters parse "0"/"1"; YAML users write true/false.
    if (suggestion == "0,1") {
      if (value == "true") value = "1";
      if (value == "false") value = "0";
    }
    // A range suggestion is OMPL's declared range, but some planners' own defaults lie outside
    // it (SPARStwo's max_failures): writing the default explicitly must stay possible.
    const bool is_default = value == param.getValue();
    if (auto err = checkRangeSuggestion(suggestion, value); !err.empty() && !is_default)
      return key + ": " + err;
    if (!param.setValue(value)) return key + ": OMPL rejected value '" + raw + "'";
  }
  return "";
}

std::string PlannerRegistry::defaultFile() {
  if (const char* env = std::getenv("MAVPLAN_PLANNERS")) return env;
  // Installed: <prefix>/lib/libmavplan_framework.so -> <prefix>/share/mavplan/config/planners.yaml
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&PlannerRegistry::defaultFile), &info) && info.dli_fname) {
    std::error_code ec;
    const fs::path installed =
        fs::canonical(info.dli_fname, ec).parent_path().parent_path() / "share/mavplan/config/planners.yaml";
    if (!ec && fs::exists(installed, ec)) return installed.string();
  }
  return std::string(MAVPLAN_SOURCE_CONFIG_DIR) + "/planners.yaml";
}

PlannerRegistry PlannerRegistry::fromFile(const std::string& path,
                                          std::shared_ptr<const PluginCatalog> catalog) {
  return fromNode(ConfigNode::loadFile(path), std::move(catalog));
}

PlannerRegistry PlannerRegistry::fromNode(const ConfigNode& root,
                                          std::shared_ptr<const PluginCatalog> catalog) {
  if (!root.isMap()) root.fail("expected a map with 'samplers' and 'planners'");
  root.allowOnly({"plugin_path", "default_planner", "samplers", "planners"});
  PlannerRegistry registry;
  registry.source_ = root.file();

  if (!catalog) {
    std::vector<std::string> dirs;
    if (auto paths = root.optional("plugin_path"))
      for (const auto& p : paths->elements()) dirs.push_back(p.resolvePath(p.asString()));
    try {
      catalog = std::make_shared<PluginCatalog>(PluginCatalog::searchPath(dirs));
    } catch (const DuplicatePluginTypeError& e) {
      throw ConfigError(root.file() + ": " + e.what());
    }
  }
  registry.catalog_ = catalog;

  if (auto samplers = root.optional("samplers")) {
    for (const auto& [id, node] : samplers->items()) {
      node.allowOnly({"type", "params", "description"});
      SamplerInstance inst;
      inst.id = id;
      const ConfigNode type_node = node.required("type");
      inst.type = type_node.asString();
      try {
        inst.entry = catalog->find(PluginKind::Sampler, inst.type);
      } catch (const PluginError& e) {
        type_node.fail(e.what());
      }
      inst.params = readPluginParams(node.optional("params"), inst.entry.cls->params);
      registry.samplers_.push_back(std::move(inst));
    }
  }

  const ConfigNode planners = root.required("planners");
  const auto validation_si = makeProbeSpace();
  for (const auto& [id, node] : planners.items()) {
    node.allowOnly({"type", "sampler", "params", "termination", "smooth", "description"});
    PlannerInstance inst;
    inst.id = id;
    const ConfigNode type_node = node.required("type");
    inst.type = type_node.asString();
    try {
      inst.entry = catalog->find(PluginKind::Planner, inst.type);
    } catch (const PluginError& e) {
      type_node.fail(e.what());
    }
    inst.description = node.getString("description", inst.entry.cls->description);
    if (auto sampler = node.optional("sampler")) {
      inst.sampler_id = sampler->asString();
      bool known = false;
      for (const auto& s : registry.samplers_) known = known || s.id == inst.sampler_id;
      if (!known)
        sampler->fail("unknown sampler id '" + inst.sampler_id +
                      "'; valid: " + joinList(registry.samplerIds()));
    }
    if (auto termination = node.optional("termination"))
      inst.termination = termination->asChoice({"first_solution", "time_limit"}) == "first_solution"
                             ? Termination::FirstSolution
                             : Termination::TimeLimit;
    if (auto smooth = node.optional("smooth")) {
      const std::string method = smooth->asChoice({"bspline", "shortcut", "shortcut_bspline", "none"});
      inst.smoothing = method == "bspline"            ? Smoothing::BSpline
                       : method == "shortcut"         ? Smoothing::Shortcut
                       : method == "shortcut_bspline" ? Smoothing::ShortcutBSpline
                                                      : Smoothing::None;
    }
    if (auto params = node.optional("params")) {
      // Validate each value on a real instance, so errors point at the exact line.
      PlanningContext context;
      auto probe = mavplan::makePlanner(inst.entry, validation_si, context);
      for (const auto& [key, value] : params->items()) {
        const std::string text = value.scalarText();
        if (auto err = applyOmplParams(*probe, {{key, text}}); !err.empty()) value.fail(err);
        inst.params[key] = text;
      }
    }
    if (!inst.sampler_id.empty()) {
      const std::string problem = samplerBypassed(inst, registry.sampler(inst.sampler_id));
      if (!problem.empty()) node.required("sampler").fail(problem);
    }
    registry.planners_.push_back(std::move(inst));
  }
  if (registry.planners_.empty()) planners.fail("no planners defined");

  if (auto def = root.optional("default_planner")) {
    registry.default_planner_ = def->asString();
    bool known = false;
    for (const auto& p : registry.planners_) known = known || p.id == registry.default_planner_;
    if (!known)
      def->fail("unknown planner id '" + registry.default_planner_ +
                "'; valid: " + joinList(registry.plannerIds()));
  } else {
    registry.default_planner_ = registry.planners_.front().id;
  }
  return registry;
}

std::vector<std::string> PlannerRegistry::plannerIds() const {
  std::vector<std::string> ids;
  for (const auto& p : planners_) ids.push_back(p.id);
  return ids;
}

std::vector<std::string> PlannerRegistry::samplerIds() const {
  std::vector<std::string> ids;
  for (const auto& s : samplers_) ids.push_back(s.id);
  return ids;
}

const PlannerInstance& PlannerRegistry::planner(const std::string& id) const {
  for (const auto& p : planners_)
    if (p.id == id) return p;
  throw ConfigError("unknown planner id '" + id + "' (in " + source_ + "); valid: " + joinList(plannerIds()));
}

const SamplerInstance& PlannerRegistry::sampler(const std::string& id) const {
  for (const auto& s : samplers_)
    if (s.id == id) return s;
  throw ConfigError("unknown sampler id '" + id + "' (in " + source_ + "); valid: " + joinList(samplerIds()));
}

ConfiguredPlanner PlannerRegistry::makePlanner(const std::string& id,
                                               const std::shared_ptr<ompl::base::SpaceInformation>& si,
                                               const PlanningContext& context) const {
  const PlannerInstance& inst = planner(id);
  ConfiguredPlanner out;
  out.instance = &inst;
  if (!inst.sampler_id.empty()) {
    const SamplerInstance& sampler = this->sampler(inst.sampler_id);
    out.sampler_usage.sampler_id = sampler.id;
    out.sampler_usage.samples = std::make_shared<std::uint64_t>(0);
    si->getStateSpace()->setStateSamplerAllocator(countingAllocator(
        makeSamplerAllocator(sampler.entry, sampler.params, context), out.sampler_usage.samples));
  }
  out.planner = mavplan::makePlanner(inst.entry, si, context);
  if (auto err = applyOmplParams(*out.planner, inst.params); !err.empty())
    throw ConfigError(source_ + ": planners." + id + ".params." + err);
  return out;
}

}  // namespace mavplan

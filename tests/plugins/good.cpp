// A well-formed plugin: one sampler with declared parameters and one planner.
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateSpace.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <mavplan/plugin.hpp>
#include <memory>

namespace {

// Draws from the space's default sampler; "gaussian" mode draws around the centre instead.
// Defined here (not in OMPL) so its code lives in this library, as a real plugin's would.
class GoodSampler : public ompl::base::StateSampler {
 public:
  GoodSampler(const ompl::base::StateSpace* space, double scale, bool gaussian)
      : StateSampler(space), inner_(space->allocDefaultStateSampler()), scale_(scale), gaussian_(gaussian) {}

  void sampleUniform(ompl::base::State* state) override {
    if (gaussian_) {
      ompl::base::State* centre = space_->allocState();
      inner_->sampleUniform(centre);
      inner_->sampleGaussian(state, centre, scale_);
      space_->freeState(centre);
    } else {
      inner_->sampleUniform(state);
    }
  }
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override {
    inner_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override {
    inner_->sampleGaussian(state, mean, stdDev);
  }

 private:
  ompl::base::StateSamplerPtr inner_;
  double scale_;
  bool gaussian_;
};

// RRTConnect under another name, again so the planner's code lives in this library.
class GoodPlanner : public ompl::geometric::RRTConnect {
 public:
  explicit GoodPlanner(const ompl::base::SpaceInformationPtr& si) : RRTConnect(si) { setName("GoodPlanner"); }
};

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (good)";

  mavplan::PluginClass sampler;
  sampler.kind = mavplan::PluginKind::Sampler;
  sampler.type = "test::GoodSampler";
  sampler.description = "test sampler with declared parameters";
  mavplan::ParamSpec scale;
  scale.name = "scale_m";
  scale.type = mavplan::ParamType::Double;
  scale.default_value = "1.5";
  scale.unit = "m";
  scale.description = "standard deviation in gaussian mode";
  scale.min = 0.0;
  scale.max = 10.0;
  mavplan::ParamSpec enabled;
  enabled.name = "enabled";
  enabled.type = mavplan::ParamType::Bool;
  enabled.default_value = "true";
  enabled.description = "unused switch";
  mavplan::ParamSpec mode;
  mode.name = "mode";
  mode.type = mavplan::ParamType::String;
  mode.default_value = "uniform";
  mode.description = "uniform or gaussian";
  mode.choices = {"uniform", "gaussian"};
  mavplan::ParamSpec tries;
  tries.name = "tries";
  tries.type = mavplan::ParamType::Int;
  tries.default_value = "3";
  tries.description = "unused count";
  tries.min = 1;
  tries.max = 100;
  sampler.params = {scale, enabled, mode, tries};
  sampler.make_sampler = [](const mavplan::ParamValues& params,
                            const mavplan::PlanningContext&) -> mavplan::StateSamplerAllocatorFn {
    const double scale_m = params.getDouble("scale_m");
    const bool gaussian = params.getString("mode") == "gaussian";
    return [scale_m, gaussian](const ompl::base::StateSpace* space) {
      return std::make_shared<GoodSampler>(space, scale_m, gaussian);
    };
  };
  manifest.classes.push_back(std::move(sampler));

  mavplan::PluginClass planner;
  planner.kind = mavplan::PluginKind::Planner;
  planner.type = "test::GoodPlanner";
  planner.description = "RRTConnect, renamed";
  planner.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext&) {
    return std::make_shared<GoodPlanner>(si);
  };
  manifest.classes.push_back(std::move(planner));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

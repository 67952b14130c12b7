// The planner registry: instances by id, strict validation at load time, parameters applied.
#include <mavplan/ompl_collision.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>

#include <ompl/base/Planner.h>

#include "test_helpers.hpp"

using namespace mavplan;
using mavplan::test::messageOf;
using mavplan::test::writeTestFile;

namespace {

PlannerRegistry registryFrom(const std::string& name, const std::string& text) {
  return PlannerRegistry::fromFile(writeTestFile(name, text));
}

std::string registryError(const std::string& name, const std::string& text) {
  return messageOf<ConfigError>([&] { registryFrom(name, text); });
}

}  // namespace

TEST(Registry, DefaultFileListsEveryStockPlanner) {
  const PlannerRegistry registry = PlannerRegistry::fromFile(mavplan::test::sourceConfig("planners.yaml"));
  for (const char* id : {"rrtconnect", "rrt", "rrtstar", "informed_rrtstar", "sorrtstar", "bitstar",
                         "prmstar", "lazyprmstar", "fmtstar", "rrtstar_uniform"})
    EXPECT_NO_THROW(registry.planner(id)) << id;
  EXPECT_EQ(registry.defaultPlannerId(), "rrtconnect");
  EXPECT_EQ(registry.planner("rrtstar_uniform").sampler_id, "uniform");
  EXPECT_EQ(registry.sampler("uniform").type, "mavplan::UniformSampler");
}

TEST(Registry, OneTypeRunsAsSeveralDifferentlyTunedInstances) {
  const PlannerRegistry registry =
      registryFrom("two_instances.yaml",
                   "planners:\n"
                   "  short: {type: ompl::geometric::RRTstar, params: {range: 0.5}}\n"
                   "  long:  {type: ompl::geometric::RRTstar, params: {range: 2.5, "
                   "delay_collision_checking: false}}\n");
  auto world = std::make_shared<FclWorld>(0.1);
  auto si = makeSpaceInformation(Aabb{Vec3::Zero(), Vec3::Constant(10)}, world, RobotBody::sphere(0.2));
  std::string value;
  auto a = registry.makePlanner("short", si, PlanningContext{});
  ASSERT_TRUE(a.planner->params().getParam("range", value));
  EXPECT_DOUBLE_EQ(std::stod(value), 0.5);
  auto b = registry.makePlanner("long", si, PlanningContext{});
  ASSERT_TRUE(b.planner->params().getParam("range", value));
  EXPECT_DOUBLE_EQ(std::stod(value), 2.5);
  ASSERT_TRUE(b.planner->params().getParam("delay_collision_checking", value));
  EXPECT_EQ(value, "0");
}

TEST(Registry, UnknownKeyInAnInstanceIsAnError) {
  const std::string msg = registryError("bad_key.yaml",
                                        "planners:\n"
                                        "  rrtstar:\n"
                                        "    type: ompl::geometric::RRTstar\n"
                                        "    prams: {range: 1.0}\n");
  EXPECT_CONTAINS(msg,
                  "bad_key.yaml:4:5: planners.rrtstar.prams: unknown key; accepted: type, sampler, params");
}

TEST(Registry, UnknownPlannerParameterListsTheValidOnes) {
  const std::string msg = registryError("bad_param.yaml",
                                        "planners:\n"
                                        "  rrtstar: {type: ompl::geometric::RRTstar, params: {rang: 1.0}}\n");
  EXPECT_CONTAINS(msg, "bad_param.yaml:2");
  EXPECT_CONTAINS(msg, "planners.rrtstar.params.rang");
  EXPECT_CONTAINS(msg, "unknown parameter 'rang'");
  EXPECT_CONTAINS(msg, "range");
  EXPECT_CONTAINS(msg, "goal_bias");
}

TEST(Registry, WrongTypeAndOutOfRangeParameterValues) {
  std::string msg = registryError("bad_value.yaml",
                                  "planners:\n"
                                  "  rrtstar: {type: ompl::geometric::RRTstar, params: {range: far}}\n");
  EXPECT_CONTAINS(msg, "planners.rrtstar.params.range");
  EXPECT_CONTAINS(msg, "expected a number, got 'far'");
  msg = registryError("bad_range.yaml",
                      "planners:\n"
                      "  rrt: {type: ompl::geometric::RRT, params: {goal_bias: 1.5}}\n");
  EXPECT_CONTAINS(msg, "goal_bias: value 1.5 out of range; accepted: [0, 1]");
  msg = registryError(
      "bad_bool.yaml",
      "planners:\n"
      "  rrtstar: {type: ompl::geometric::RRTstar, params: {delay_collision_checking: maybe}}\n");
  EXPECT_CONTAINS(msg, "unknown value 'maybe'");
}

// lexical_cast takes "nan" and "inf", and a NaN is never outside a range: both are refused for
// every numeric OMPL parameter, ranged or not.
TEST(Registry, NonFiniteParameterValuesAreRefused) {
  for (const char* value : {"nan", "NaN", "-nan", "inf", "-inf", "infinity"}) {
    for (const char* key : {"goal_bias", "range"}) {
      const std::string msg = registryError(
          "non_finite.yaml", std::string("planners:\n  rrt: {type: ompl::geometric::RRT, params: {") + key +
                                 ": " + value + "}}\n");
      EXPECT_CONTAINS(msg, std::string(key) + ": expected a finite number, got '" + value + "'");
    }
  }
}

TEST(Registry, UnknownTypeListsKnownTypes) {
  const std::string msg = registryError("bad_type.yaml", "planners:\n  x: {type: ompl::geometric::RRTstr}\n");
  EXPECT_CONTAINS(msg, "bad_type.yaml:2:");
  EXPECT_CONTAINS(msg, "unknown planner type 'ompl::geometric::RRTstr'");
  EXPECT_CONTAINS(msg, "ompl::geometric::RRTstar");
  const std::string kind =
      registryError("wrong_kind.yaml", "planners:\n  x: {type: mavplan::UniformSampler}\n");
  EXPECT_CONTAINS(kind, "is a sampler");
  EXPECT_CONTAINS(kind, "not a planner");
}

TEST(Registry, UnknownIdsListTheValidIds) {
  std::string msg = registryError("bad_sampler.yaml",
                                  "samplers:\n  uniform: {type: mavplan::UniformSampler}\n"
                                  "planners:\n  r: {type: ompl::geometric::RRTstar, sampler: ellipse}\n");
  EXPECT_CONTAINS(msg, "unknown sampler id 'ellipse'; valid: uniform");
  msg = registryError("bad_default.yaml",
                      "default_planner: nope\nplanners:\n  r: {type: ompl::geometric::RRT}\n");
  EXPECT_CONTAINS(msg, "bad_default.yaml:1:18: default_planner: unknown planner id 'nope'; valid: r");
  const PlannerRegistry registry = registryFrom("ids.yaml",
                                                "planners:\n  a: {type: ompl::geometric::RRT}\n"
                                                "  b: {type: ompl::geometric::RRTConnect}\n");
  msg = messageOf<ConfigError>([&] { registry.planner("c"); });
  EXPECT_CONTAINS(msg, "unknown planner id 'c'");
  EXPECT_CONTAINS(msg, "valid: a, b");
}

TEST(Registry, MissingFileAndBadTermination) {
  EXPECT_CONTAINS(messageOf<ConfigError>([] { PlannerRegistry::fromFile("/nonexistent/planners.yaml"); }),
                  "/nonexistent/planners.yaml: file not found");
  EXPECT_CONTAINS(
      registryError("bad_term.yaml", "planners:\n  r: {type: ompl::geometric::RRT, termination: never}\n"),
      "unknown value 'never'; accepted: first_solution, time_limit");
  EXPECT_CONTAINS(registryError("no_planners.yaml", "samplers: {}\n"), "missing required key 'planners'");
}

TEST(Registry, SamplerParametersAreValidatedAgainstTheirDeclaration) {
  // The uniform sampler declares no parameters: any key is unknown.
  const std::string msg =
      registryError("sampler_param.yaml",
                    "samplers:\n  u: {type: mavplan::UniformSampler, params: {sigma: 1}}\n"
                    "planners:\n  r: {type: ompl::geometric::RRT}\n");
  EXPECT_CONTAINS(msg, "samplers.u.params.sigma: unknown key");
}

TEST(Registry, PairingASamplerWithAPlannerThatIgnoresItIsAnError) {
  // OMPL's informed planners draw from their own informed sampler, never the space's.
  for (const char* type : {"ompl::geometric::InformedRRTstar", "ompl::geometric::BITstar"}) {
    const std::string msg =
        registryError("ignored_sampler.yaml", std::string("samplers:\n  u: {type: mavplan::UniformSampler}\n"
                                                          "planners:\n  p: {type: ") +
                                                  type + ", sampler: u}\n");
    EXPECT_CONTAINS(msg, "ignored_sampler.yaml:4:");
    EXPECT_CONTAINS(msg, "never draws from sampler 'u'");
  }
  // RRT* with informed sampling switched on too; without it the pairing is fine.
  EXPECT_CONTAINS(
      registryError("ignored_sampler2.yaml",
                    "samplers:\n  u: {type: mavplan::UniformSampler}\nplanners:\n"
                    "  p: {type: ompl::geometric::RRTstar, sampler: u, params: {informed_sampling: true}}\n"),
      "never draws from sampler");
  EXPECT_NO_THROW(registryFrom("used_sampler.yaml",
                               "samplers:\n  u: {type: mavplan::UniformSampler}\nplanners:\n"
                               "  p: {type: ompl::geometric::RRTstar, sampler: u}\n"));
}

// Perception configs (pipeline_config.hpp): any text is a config or a mavplan::Error, and a
// pipeline made from an accepted one processes a scan with NaN, infinite and huge points.
#include "fuzz_common.hpp"

#include <mavplan/config.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>

#include <cmath>
#include <limits>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::optional<mavplan::perception::PipelineConfig> config;
  try {
    const mavplan::ConfigNode root = mavplan::ConfigNode::parse(mavplan::fuzz::text(data, size));
    config = mavplan::perception::readPipelineConfig(root.isMap() && root.optional("perception")
                                                         ? *root.optional("perception")
                                                         : root);
  } catch (const mavplan::Error&) {
    return 0;
  }
  mavplan::perception::CloudPipeline pipeline(*config);
  mavplan::PointCloud scan;
  const float inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 200; ++i)
    scan.points.emplace_back(0.05f * i - 3.0f, std::sin(0.3f * i) * 2.0f, 0.01f * i - 0.5f);
  scan.points.emplace_back(std::nanf(""), 1.0f, 1.0f);
  scan.points.emplace_back(inf, 0.0f, 0.0f);
  scan.points.emplace_back(3e38f, -3e38f, 1.0f);
  mavplan::Pose pose;
  pose.position = mavplan::Vec3(0, 0, 1);
  try {
    for (int k = 0; k < 3; ++k) pipeline.process(scan, pose);
  } catch (const mavplan::Error&) {
  }
  return 0;
}

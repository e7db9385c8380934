#include "tools/web/actor_json.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "tools/picture/stick_figure.hpp"

namespace kata::web {

std::string actor_json(const Tables& tables) {
  const picture::StickModel model = picture::StickModel::for_actor(tables);
  nlohmann::json motions = nlohmann::json::array();
  for (const MotionTable& motion : tables.motions) {
    nlohmann::json primitives = nlohmann::json::array();
    for (const PrimitiveTable& p : motion.primitives) {
      primitives.push_back({{"name", p.name}, {"start", p.actor_start}, {"end", p.actor_end}});
    }
    nlohmann::json positions = nlohmann::json::array();
    for (const float value : motion.actor_positions) {
      // 0.1 mm is below any marker's noise and keeps the file a third of full precision.
      if (std::isfinite(value)) {
        positions.push_back(std::round(static_cast<double>(value) * 10.0) / 10.0);
      } else {
        positions.push_back(nullptr);
      }
    }
    motions.push_back({{"name", motion.name},
                       {"frames", motion.actor_frames},
                       {"primitives", std::move(primitives)},
                       {"positions", std::move(positions)}});
  }
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& [a, b] : model.bones()) bones.push_back({a, b});
  const nlohmann::json document{{"schema", kActorJsonSchema},
                                {"rate_hz", tables.rate_hz},
                                {"markers", tables.actor_markers},
                                {"groups", model.group_markers()},
                                {"group_names", model.group_names()},
                                {"bones", std::move(bones)},
                                {"head", model.head()},
                                {"motions", std::move(motions)}};
  return document.dump();
}

}  // namespace kata::web

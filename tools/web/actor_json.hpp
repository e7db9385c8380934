#pragma once
// /actor.json of the reference web display (docs/display.md): what the page draws from,
// taken from the tables once at start. Schema "kata-actor-1":
//   {"schema": "kata-actor-1", "rate_hz": 30,
//    "markers": ["LFHD", ...],                 the actor's markers
//    "groups": [[0, 1, 2], ...],               marker indices of each body group
//    "group_names": ["head", ...],
//    "bones": [[0, 1], ...],                   group index pairs to draw a line between
//    "head": 0,                                the group drawn as a disc (-1: none)
//    "motions": [{"name": "kick", "frames": 120,
//                 "primitives": [{"name": "p0", "start": 10, "end": 50}, ...],
//                 "positions": [x, y, z, ...]}]}   frames x markers x 3, mm (kata's axes,
//                                                  Z up), 0.1 mm, null where invalid
// The figure is the one `kata display` draws (tools/picture/stick_figure.hpp): bones
// between the centres (mean of the valid markers) of the groups.
#include <string>

#include "engine/tables/tables.hpp"

namespace kata::web {

inline constexpr const char* kActorJsonSchema = "kata-actor-1";

std::string actor_json(const Tables& tables);

}  // namespace kata::web

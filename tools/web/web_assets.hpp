#pragma once
// The reference web display's files (tools/web/index.html, kata-display.js), compiled
// into kata (embed_web_assets.cmake) and served by the WebSocket sink's HTTP server:
// "/" is index.html. The .deb also installs them in /usr/share/kata/web for reading.
#include <vector>

#include "hal/web/web_display_server.hpp"

namespace kata::web {

std::vector<Asset> web_assets();

}  // namespace kata::web

#include "tools/display/display_window.hpp"

#include <SDL.h>

#include <stdexcept>
#include <string>

namespace kata::display {

struct DisplayWindow::Sdl {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  int texture_w = 0, texture_h = 0;
  ~Sdl() {
    if (texture != nullptr) SDL_DestroyTexture(texture);
    if (renderer != nullptr) SDL_DestroyRenderer(renderer);
    if (window != nullptr) SDL_DestroyWindow(window);
    SDL_Quit();
  }
};

namespace {

[[noreturn]] void fail(const char* what) {
  throw std::runtime_error(std::string("display window: ") + what + ": " + SDL_GetError());
}

}  // namespace

DisplayWindow::DisplayWindow(const char* title, int width, int height, bool fullscreen) {
  // kata's stop signals end the display; SDL must not take SIGINT/SIGTERM over.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  if (SDL_Init(SDL_INIT_VIDEO) != 0) {
    const std::string message = SDL_GetError();
    SDL_Quit();
    throw std::runtime_error("display window: cannot start SDL video (" + message +
                             "); without a display server use --headless --out DIR");
  }
  sdl_ = std::make_unique<Sdl>();
  const Uint32 flags =
      SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI | (fullscreen ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0);
  sdl_->window = SDL_CreateWindow(title, SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, flags);
  if (sdl_->window == nullptr) fail("cannot open a window");
  sdl_->renderer = SDL_CreateRenderer(sdl_->window, -1, SDL_RENDERER_PRESENTVSYNC);
  if (sdl_->renderer == nullptr) sdl_->renderer = SDL_CreateRenderer(sdl_->window, -1, 0);
  if (sdl_->renderer == nullptr) fail("cannot create a renderer");
  if (fullscreen) SDL_ShowCursor(SDL_DISABLE);
  SDL_DisplayMode mode{};
  const int display = SDL_GetWindowDisplayIndex(sdl_->window);
  if (display >= 0 && SDL_GetCurrentDisplayMode(display, &mode) == 0 && mode.refresh_rate > 0) {
    refresh_hz_ = mode.refresh_rate;
  }
  if (SDL_GetRendererOutputSize(sdl_->renderer, &width_, &height_) != 0) fail("cannot read the window size");
}

DisplayWindow::~DisplayWindow() = default;

const char* DisplayWindow::driver() const noexcept {
  const char* name = SDL_GetCurrentVideoDriver();
  return name != nullptr ? name : "?";
}

WindowEvents DisplayWindow::poll_events() {
  WindowEvents events;
  SDL_Event e;
  while (SDL_PollEvent(&e) != 0) {
    if (e.type == SDL_QUIT) events.quit = true;
    if (e.type == SDL_KEYDOWN && (e.key.keysym.sym == SDLK_ESCAPE || e.key.keysym.sym == SDLK_q)) events.quit = true;
    if (e.type == SDL_WINDOWEVENT) {
      if (e.window.event == SDL_WINDOWEVENT_EXPOSED) events.exposed = true;
      if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED) events.exposed = true;
    }
  }
  int w = 0, h = 0;
  if (SDL_GetRendererOutputSize(sdl_->renderer, &w, &h) == 0 && (w != width_ || h != height_) && w > 0 && h > 0) {
    width_ = w;
    height_ = h;
    events.resized = true;
  }
  return events;
}

void DisplayWindow::present(const picture::Canvas& canvas) {
  if (sdl_->texture == nullptr || sdl_->texture_w != canvas.width() || sdl_->texture_h != canvas.height()) {
    if (sdl_->texture != nullptr) SDL_DestroyTexture(sdl_->texture);
    sdl_->texture = SDL_CreateTexture(sdl_->renderer, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING,
                                      canvas.width(), canvas.height());
    if (sdl_->texture == nullptr) fail("cannot create a texture");
    sdl_->texture_w = canvas.width();
    sdl_->texture_h = canvas.height();
  }
  if (SDL_UpdateTexture(sdl_->texture, nullptr, canvas.rgb().data(), canvas.width() * 3) != 0) fail("texture upload");
  SDL_RenderClear(sdl_->renderer);
  SDL_RenderCopy(sdl_->renderer, sdl_->texture, nullptr, nullptr);
  SDL_RenderPresent(sdl_->renderer);
}

}  // namespace kata::display
